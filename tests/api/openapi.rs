//! The OpenAPI document is pinned, served as committed, and documented in full;
//! the Swagger UI loads from the binary alone.

use axum::http::StatusCode;

use satrack::config::Limits;

use crate::common::*;

fn committed_path() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("openapi/openapi.json")
}

#[test]
fn committed_spec_is_current() {
    let generated = satrack::api::openapi_document(&Limits::DEFAULT);
    if std::env::var_os("UPDATE_OPENAPI").is_some() {
        std::fs::write(committed_path(), &generated).unwrap();
    }
    let committed = std::fs::read_to_string(committed_path()).unwrap_or_default();
    assert!(
        committed == generated,
        "openapi/openapi.json is out of date: run `UPDATE_OPENAPI=1 cargo test committed_spec_is_current` and commit it"
    );
}

#[tokio::test]
async fn served_spec_is_the_committed_file() {
    let reply = get("/openapi.json").await;
    assert_eq!(reply.status, StatusCode::OK);
    assert_eq!(reply.content_type, "application/json");
    let committed = std::fs::read(committed_path()).unwrap();
    assert!(reply.body == committed, "GET /openapi.json differs from openapi/openapi.json");
}

#[tokio::test]
async fn every_operation_is_documented_with_its_errors() {
    let spec = get("/openapi.json").await.json();
    assert_eq!(spec["openapi"].as_str().unwrap().get(..3), Some("3.1"));
    assert_eq!(spec["x-satrack-limits"]["max_body_bytes"], 16 * 1024 * 1024);
    assert_eq!(spec["components"]["schemas"]["EphemerisRequest"]["properties"]["times"]["maxItems"], 100_000);
    let paths = spec["paths"].as_object().unwrap();
    for path in ["/v1/elements", "/v1/ephemeris", "/healthz", "/openapi.json"] {
        assert!(paths.contains_key(path), "{path} is not documented");
    }
    for (path, item) in paths {
        for (method, operation) in item.as_object().unwrap() {
            let id = operation["operationId"].as_str().unwrap();
            assert!(id.contains('_'), "{method} {path}: operation id {id} is not <verb>_<resource>");
            assert!(operation["tags"].as_array().is_some_and(|t| !t.is_empty()), "{method} {path}: no tag");
            assert!(
                operation["summary"].is_string() && operation["description"].is_string(),
                "{method} {path}: no docs"
            );
            let responses = operation["responses"].as_object().unwrap();
            // What the connection layer answers any request, and what a body may cause.
            let mut expected = vec!["200", "400", "408", "413", "414", "431", "500", "503"];
            if method == "post" {
                expected.extend(["415", "422"]);
            }
            for status in expected {
                assert!(responses.contains_key(status), "{method} {path}: no {status} response");
            }
            assert!(responses.keys().any(|s| s.starts_with('4')), "{method} {path}: no 4xx");
            assert_eq!(
                responses["503"]["headers"]["Retry-After"]["schema"]["type"], "integer",
                "{method} {path}: the 503's Retry-After is not declared"
            );
            if method == "post" {
                let body = &operation["requestBody"]["content"]["application/json"]["schema"]["$ref"];
                let name = body.as_str().unwrap().rsplit('/').next().unwrap();
                assert!(spec["components"]["schemas"][name]["example"].is_object(), "{path}: no example request");
            }
        }
    }
}

#[tokio::test]
async fn servers_security_and_license_are_declared() {
    let spec = get("/openapi.json").await.json();
    let servers: Vec<&str> = spec["servers"].as_array().unwrap().iter().map(|s| s["url"].as_str().unwrap()).collect();
    // The relative one first: Swagger UI and tools that read the document from a
    // deployed server call that server, not this machine.
    assert_eq!(servers, ["/", "http://127.0.0.1:8080"]);
    assert_eq!(spec["security"], serde_json::json!([]), "no authentication, said at the root");
    assert_eq!(spec["info"]["license"]["identifier"], env!("CARGO_PKG_LICENSE"));
}

#[tokio::test]
async fn documented_examples_are_accepted() {
    let spec = get("/openapi.json").await.json();
    let mut posted = Vec::new();
    for (path, item) in spec["paths"].as_object().unwrap() {
        for (method, operation) in item.as_object().unwrap() {
            let Some(body) = operation.get("requestBody") else { continue };
            assert_eq!(method, "post", "{method} {path}: a request body on a method the test cannot send");
            let media = &body["content"]["application/json"];
            let example = match media["schema"]["$ref"].as_str() {
                Some(reference) => &spec["components"]["schemas"][reference.rsplit('/').next().unwrap()]["example"],
                None => &media["schema"]["example"],
            };
            assert!(example.is_object(), "{path}: no example request");
            let reply = post(path, example).await;
            assert_eq!(reply.status, StatusCode::OK, "{path}: {}", String::from_utf8_lossy(&reply.body));
            posted.push(path.as_str());
        }
    }
    // Every compute endpoint takes a body; fewer would mean the walk above missed some.
    assert!(posted.len() >= 9, "only {posted:?} have a documented request example");
}

#[tokio::test]
async fn swagger_ui_loads_without_external_urls() {
    let reply = get("/docs/").await;
    assert_eq!(reply.status, StatusCode::OK);
    let html = String::from_utf8(reply.body).unwrap();
    let initializer = String::from_utf8(get("/docs/swagger-initializer.js").await.body).unwrap();
    for text in [&html, &initializer] {
        assert!(
            !text.contains("http://") && !text.contains("https://") && !text.contains("//cdn"),
            "external URL in {text}"
        );
    }
    assert!(initializer.contains("\"/openapi.json\""), "{initializer}");
    assert!(initializer.contains("\"validatorUrl\": \"none\""), "the validator badge would call an external service");
    let assets: Vec<&str> =
        html.split(['"', '\'']).filter(|s| s.ends_with(".js") || s.ends_with(".css") || s.ends_with(".png")).collect();
    assert!(assets.len() >= 4, "{assets:?}");
    for asset in assets {
        let path = format!("/docs/{}", asset.trim_start_matches("./"));
        assert_eq!(get(&path).await.status, StatusCode::OK, "{path}");
    }
}

#[tokio::test]
async fn health() {
    let reply = get("/healthz").await;
    assert_eq!(reply.status, StatusCode::OK);
    let health = reply.json();
    assert_eq!(health["status"], "ok");
    assert_eq!(health["earth_orientation"], "iers");
    let series = satrack::eop::built_in();
    let day = |t: satrack::time::Instant| t.to_string()[..10].to_owned();
    assert_eq!(health["eop_series"]["last_measured_day"], day(series.last_measured_day()));
    assert_eq!(health["eop_series"]["last_predicted_day"], day(series.last_day()));
}

#[test]
fn schema_bounds_follow_the_configured_limits() {
    let limits = satrack::config::Config { max_samples: 1_234, max_pass_days: 3, ..Default::default() }.limits();
    let spec: serde_json::Value = serde_json::from_str(&satrack::api::openapi_document(&limits)).unwrap();
    let schemas = &spec["components"]["schemas"];
    assert_eq!(schemas["EphemerisRequest"]["properties"]["times"]["maxItems"], 1_234);
    assert_eq!(schemas["OrbitRequest"]["properties"]["points"]["maximum"], 1_234);
    assert_eq!(schemas["PassesRequest"]["properties"]["duration_s"]["maximum"], 3 * 86_400);
    assert_eq!(spec["x-satrack-limits"]["max_work"], limits.max_work);
    assert_eq!(spec["x-satrack-limits"]["memory_budget_mib"], limits.memory_budget_mib);
}
