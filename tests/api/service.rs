//! Service behaviour around the handlers: load shedding, time-outs, panics.

use std::time::Duration;

use axum::Router;
use axum::body::Body;
use axum::http::{Request, StatusCode};
use axum::routing::get;
use http_body_util::BodyExt;
use tower::ServiceExt;

use satrack::api::{finish, guarded};
use satrack::config::Config;

async fn slow() -> &'static str {
    tokio::time::sleep(Duration::from_millis(1_500)).await;
    "done"
}

async fn boom() -> &'static str {
    panic!("a bug in a handler")
}

fn test_app(config: &Config) -> Router {
    let router = guarded(Router::new().route("/slow", get(slow)), config).route("/boom", get(boom));
    finish(router, config)
}

async fn call(router: Router, path: &str) -> (StatusCode, axum::http::HeaderMap, serde_json::Value) {
    let response = router.oneshot(Request::get(path).body(Body::empty()).unwrap()).await.unwrap();
    let status = response.status();
    let headers = response.headers().clone();
    let body = response.into_body().collect().await.unwrap().to_bytes();
    (status, headers, serde_json::from_slice(&body).unwrap_or(serde_json::Value::Null))
}

#[tokio::test]
async fn requests_past_the_concurrency_limit_are_shed_with_retry_after() {
    let config = Config { concurrency_limit: 1, ..Config::default() };
    let router = test_app(&config);
    let (first, second) = tokio::join!(call(router.clone(), "/slow"), call(router.clone(), "/slow"));
    assert_eq!(first.0, StatusCode::OK);
    assert_eq!(second.0, StatusCode::SERVICE_UNAVAILABLE);
    assert_eq!(second.1.get("retry-after").unwrap(), "1");
    assert_eq!(second.1.get("content-type").unwrap(), "application/problem+json");
    assert_eq!(second.2["type"], "urn:satrack:problem:overloaded");
    // Once the first is done, the next one is served.
    assert_eq!(call(router, "/slow").await.0, StatusCode::OK);
}

#[tokio::test]
async fn slow_requests_time_out_with_503() {
    let config = Config { request_timeout_s: 1, ..Config::default() };
    let (status, headers, problem) = call(test_app(&config), "/slow").await;
    assert_eq!(status, StatusCode::SERVICE_UNAVAILABLE);
    assert!(headers.contains_key("retry-after"));
    assert!(problem["detail"].as_str().unwrap().contains("longer than 1 s"));
}

#[tokio::test]
async fn a_panic_is_a_500_problem_and_the_service_keeps_serving() {
    let router = test_app(&Config::default());
    let (status, headers, problem) = call(router.clone(), "/boom").await;
    assert_eq!(status, StatusCode::INTERNAL_SERVER_ERROR);
    assert_eq!(headers.get("content-type").unwrap(), "application/problem+json");
    assert_eq!(problem["status"], 500);
    assert!(!problem["detail"].as_str().unwrap().contains("a bug in a handler"), "panic messages stay in the log");
    assert_eq!(call(router, "/slow").await.0, StatusCode::OK);
}
