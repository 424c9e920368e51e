//! The problem kinds: each defined once, each documented, each answered with
//! its own status.

use axum::http::StatusCode;
use axum::response::IntoResponse;
use http_body_util::BodyExt;
use serde_json::Value;

use satrack::api::http::problem::{ApiError, InputError, ProblemKind};
use satrack::config::Limits;
use satrack::elements::parse_tle;
use satrack::propagate::PropagationError;
use satrack::time::{Instant, time_grid};

async fn answer(error: ApiError) -> (StatusCode, Value) {
    let response = error.into_response();
    let status = response.status();
    let body = response.into_body().collect().await.unwrap().to_bytes();
    (status, serde_json::from_slice(&body).unwrap())
}

#[tokio::test]
async fn every_constructor_answers_with_the_status_title_and_type_of_its_kind() {
    let time = Instant::parse_rfc3339("2023-07-05T00:00:00Z").unwrap();
    let tle_error = parse_tle("not a TLE", true).unwrap_err();
    let grid_error = time_grid(time, time, 0.0, 10).unwrap_err();
    let decayed = PropagationError::Decayed { time, radius_km: 6000.0 };
    let diverged = PropagationError::Diverged { time, reason: "e > 1".into() };
    let elements = PropagationError::Elements { model: "sgp4", reason: "bad".into() };
    let too_far = PropagationError::TooFarFromEpoch { time, epoch: time, days_from_epoch: 4000.0, max_days: 3650.0 };
    let cases = [
        (ApiError::invalid(InputError::at("/x", "bad")), ProblemKind::InvalidRequest),
        (ApiError::grid(&grid_error, "/step_s"), ProblemKind::InvalidRequest),
        (ApiError::element_set("/tle", &tle_error), ProblemKind::InvalidElementSet),
        (ApiError::propagation(&decayed, "/time"), ProblemKind::SatelliteDecayed),
        (ApiError::propagation(&too_far, "/time"), ProblemKind::TimeOutOfRange),
        (ApiError::propagation(&diverged, "/time"), ProblemKind::PropagationFailed),
        (ApiError::propagation(&elements, "/tle"), ProblemKind::PropagationFailed),
        (ApiError::propagation(&PropagationError::Cancelled, "/time"), ProblemKind::Overloaded),
        (ApiError::too_costly("/duration_s", "too much"), ProblemKind::TooMuchWork),
        (ApiError::malformed("not JSON"), ProblemKind::MalformedJson),
        (ApiError::request_timeout("slow"), ProblemKind::RequestTimeout),
        (ApiError::unsupported_media_type(), ProblemKind::UnsupportedMediaType),
        (ApiError::unavailable("busy", 2), ProblemKind::Overloaded),
        (ApiError::internal(), ProblemKind::Internal),
    ];
    for kind in ProblemKind::ALL {
        assert!(cases.iter().any(|(_, k)| *k == kind), "no constructor tested for {kind:?}");
    }
    for (error, kind) in cases {
        let (status, body) = answer(error).await;
        assert_eq!(status, kind.status(), "{kind:?}");
        assert_eq!(body["status"], kind.status().as_u16(), "{kind:?}");
        assert_eq!(body["type"], kind.uri(), "{kind:?}");
        assert_eq!(body["title"], kind.title(), "{kind:?}");
    }
    let (status, body) = answer(ApiError::too_large()).await;
    assert_eq!((status, body["type"].as_str()), (StatusCode::PAYLOAD_TOO_LARGE, Some("about:blank")));
}

#[test]
fn kinds_are_distinct() {
    for (i, a) in ProblemKind::ALL.iter().enumerate() {
        for b in &ProblemKind::ALL[i + 1..] {
            assert_ne!(a.slug(), b.slug());
            assert_ne!(a.title(), b.title());
        }
    }
}

#[test]
fn every_kind_is_in_the_openapi_document_and_the_docs() {
    let document: Value = serde_json::from_str(&satrack::api::openapi_document(&Limits::DEFAULT)).unwrap();
    let listed = document["x-satrack-problems"].as_array().expect("x-satrack-problems");
    assert_eq!(listed.len(), ProblemKind::ALL.len());
    let description =
        document.pointer("/components/schemas/Problem/properties/type/description").and_then(Value::as_str).unwrap();
    let docs = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/api.md")).unwrap();
    for kind in ProblemKind::ALL {
        let entry = serde_json::json!({"type": kind.uri(), "title": kind.title(), "status": kind.status().as_u16()});
        assert!(listed.contains(&entry), "{kind:?} not in x-satrack-problems");
        assert!(description.contains(&kind.uri()), "{kind:?} not in the Problem type's description");
        let row = format!("| `{}` | {} | {} |", kind.uri(), kind.status().as_u16(), kind.title());
        assert!(docs.contains(&row), "docs/api.md lacks the row {row}");
    }
}
