//! The `format` field and the encodings it picks: media types, file names,
//! structure, and the formats an endpoint does not offer.

use axum::http::StatusCode;
use serde_json::{Value, json};

use crate::common::*;

const ISS: &str = "ISS (ZARYA)\n1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
                   2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";
const STATION: &str = r#"{"lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10}"#;

fn station() -> Value {
    serde_json::from_str(STATION).unwrap()
}

/// A request to each endpoint of the formats table, without its `format`.
fn requests() -> Vec<(&'static str, Value)> {
    vec![
        (
            "/v1/ephemeris",
            json!({"tle": ISS, "start": "2023-07-05T00:00:00Z", "stop": "2023-07-05T00:10:00Z", "step_s": 60}),
        ),
        (
            "/v1/passes",
            json!({"tle": ISS, "observer": station(), "start": "2023-07-05T00:00:00Z", "duration_s": 86400}),
        ),
        (
            "/v1/catalog-passes",
            json!({"tle": ISS, "observer": station(), "start": "2023-07-05T00:00:00Z", "duration_s": 86400}),
        ),
        ("/v1/positions", json!({"tle": ISS, "time": "2023-07-05T00:00:00Z"})),
        ("/v1/ground-track", json!({"tle": ISS, "duration_s": 600})),
        ("/v1/footprint", json!({"tle": ISS})),
    ]
}

fn with(mut body: Value, key: &str, value: Value) -> Value {
    body[key] = value;
    body
}

#[tokio::test]
async fn json_is_the_default_and_can_be_asked_for() {
    for (path, body) in requests() {
        let default = post(path, &body).await;
        let asked = post(path, &with(body, "format", json!("json"))).await;
        assert_eq!(default.status, StatusCode::OK, "{path}");
        assert_eq!(asked.status, StatusCode::OK, "{path}");
        assert_eq!(asked.content_type, default.content_type, "{path}");
        assert_eq!(asked.json(), default.json(), "{path}");
        assert!(default.headers.get("content-disposition").is_none(), "{path}: JSON is not a download");
    }
}

#[tokio::test]
async fn an_unknown_format_is_a_422_at_format_listing_the_endpoints_formats() {
    for (path, body) in requests() {
        for format in [json!("xml"), json!("JSON"), json!(""), json!(1)] {
            let reply = post(path, &with(body.clone(), "format", format.clone())).await;
            let problem = assert_problem(&reply, StatusCode::UNPROCESSABLE_ENTITY);
            let error = &problem["errors"][0];
            assert_eq!(error["pointer"], "/format", "{path} {format}: {problem}");
            if format.is_string() {
                let message = error["message"].as_str().unwrap();
                assert!(message.contains(&format!("unknown value {format}")), "{path}: {message}");
                assert!(message.contains("json"), "{path}: the formats offered are listed: {message}");
            }
        }
    }
}
