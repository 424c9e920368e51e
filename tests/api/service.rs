//! Service behaviour around the handlers: load shedding, time-outs, panics.

use std::time::Duration;

use axum::Router;
use axum::body::Body;
use axum::http::{Request, StatusCode};
use axum::routing::get;
use http_body_util::BodyExt;
use tower::ServiceExt;

use satrack::api::runtime::compute::{Encoded, Pool, compute};
use satrack::api::{AppState, finish};
use satrack::config::Config;

/// Work that takes 1.5 s (stopping early when cancelled).
async fn slow(
    state: axum::extract::State<AppState>,
) -> Result<axum::response::Response, satrack::api::http::problem::ApiError> {
    compute(&state, Pool::Own, |job| {
        let cancel = job.cancel();
        let start = std::time::Instant::now();
        while start.elapsed() < Duration::from_millis(1_500) && !cancel.is_cancelled() {
            std::thread::sleep(Duration::from_millis(5));
        }
        Ok(Encoded::json("done"))
    })
    .await
}

async fn boom(
    state: axum::extract::State<AppState>,
) -> Result<axum::response::Response, satrack::api::http::problem::ApiError> {
    compute(&state, Pool::Own, |_| panic!("a bug in the work")).await
}

fn test_app(config: &Config) -> Router {
    let state = AppState::new(config, "{}".into());
    let router = Router::new().route("/slow", get(slow)).route("/boom", get(boom)).with_state(state);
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
    let (first, second) = tokio::join!(call(router.clone(), "/slow"), async {
        tokio::time::sleep(Duration::from_millis(200)).await;
        call(router.clone(), "/slow").await
    });
    assert_eq!(first.0, StatusCode::OK);
    assert_eq!(second.0, StatusCode::SERVICE_UNAVAILABLE);
    assert_eq!(second.1.get("retry-after").unwrap(), "2");
    assert_eq!(second.1.get("content-type").unwrap(), "application/problem+json");
    assert_eq!(second.2["type"], "urn:satrack:problem:overloaded");
    // Once the first is done, the next one is served.
    assert_eq!(call(router, "/slow").await.0, StatusCode::OK);
}

#[tokio::test]
async fn a_browser_may_read_retry_after_on_a_cross_origin_503() {
    let config =
        Config { concurrency_limit: 1, cors_origins: vec!["https://maps.example.org".into()], ..Config::default() };
    let router = test_app(&config);
    let from_the_map =
        || Request::get("/slow").header("origin", "https://maps.example.org").body(Body::empty()).unwrap();
    let (first, second) = tokio::join!(router.clone().oneshot(from_the_map()), async {
        tokio::time::sleep(Duration::from_millis(200)).await;
        router.clone().oneshot(from_the_map()).await
    });
    assert_eq!(first.unwrap().status(), StatusCode::OK);
    let shed = second.unwrap();
    assert_eq!(shed.status(), StatusCode::SERVICE_UNAVAILABLE);
    let headers = shed.headers();
    assert_eq!(headers.get("access-control-allow-origin").unwrap(), "https://maps.example.org");
    assert!(headers.contains_key("retry-after"));
    let exposed = headers.get("access-control-expose-headers").expect("no Access-Control-Expose-Headers");
    let exposed = exposed.to_str().unwrap().to_ascii_lowercase();
    assert!(exposed.split(',').any(|name| name.trim() == "retry-after"), "{exposed}");
}

#[tokio::test]
async fn slow_work_is_stopped_at_the_timeout_with_503() {
    let config = Config { request_timeout_s: 1, ..Config::default() };
    let started = std::time::Instant::now();
    let (status, headers, problem) = call(test_app(&config), "/slow").await;
    assert_eq!(status, StatusCode::SERVICE_UNAVAILABLE);
    assert!(headers.contains_key("retry-after"));
    assert!(problem["detail"].as_str().unwrap().contains("longer than 1 s"), "{problem}");
    assert!(started.elapsed() < Duration::from_millis(1_400), "answered when the work stopped, at the deadline");
}

#[tokio::test]
async fn a_panic_is_a_500_problem_and_the_service_keeps_serving() {
    let router = test_app(&Config::default());
    let (status, headers, problem) = call(router.clone(), "/boom").await;
    assert_eq!(status, StatusCode::INTERNAL_SERVER_ERROR);
    assert_eq!(headers.get("content-type").unwrap(), "application/problem+json");
    assert_eq!(problem["status"], 500);
    assert!(!problem["detail"].as_str().unwrap().contains("a bug in the work"), "panic messages stay in the log");
    assert_eq!(call(router, "/slow").await.0, StatusCode::OK);
}

#[tokio::test]
async fn metrics_count_requests_by_route_and_status_and_propagations() {
    let tle = "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";
    let body = serde_json::json!({"tle": tle, "times": ["2023-07-05T00:00:00Z", "2023-07-05T00:01:00Z"]});
    assert_eq!(crate::common::post("/v1/ephemeris", &body).await.status, StatusCode::OK);
    assert_eq!(
        crate::common::post("/v1/ephemeris", &serde_json::json!({})).await.status,
        StatusCode::UNPROCESSABLE_ENTITY
    );
    let reply = crate::common::get("/metrics").await;
    assert_eq!(reply.status, StatusCode::OK);
    assert!(reply.content_type.starts_with("text/plain"));
    let text = String::from_utf8(reply.body).unwrap();
    for needle in [
        "satrack_http_requests_total{route=\"/v1/ephemeris\",method=\"POST\",status=\"200\"}",
        "satrack_http_requests_total{route=\"/v1/ephemeris\",method=\"POST\",status=\"422\"}",
        "satrack_http_request_duration_seconds_bucket{route=\"/v1/ephemeris\",method=\"POST\",status=\"200\",le=\"0.1\"}",
        "satrack_http_requests_in_flight",
        "satrack_propagations_total",
    ] {
        assert!(text.contains(needle), "{needle} missing from\n{text}");
    }
}

async fn preflight(config: &Config, origin: &str) -> axum::http::HeaderMap {
    let request = Request::builder()
        .method("OPTIONS")
        .uri("/v1/elements")
        .header("origin", origin)
        .header("access-control-request-method", "POST")
        .header("access-control-request-headers", "content-type")
        .body(Body::empty())
        .unwrap();
    satrack::api::app(config).oneshot(request).await.unwrap().headers().clone()
}

#[tokio::test]
async fn cors_is_off_by_default_and_exact_when_configured() {
    let none = preflight(&Config::default(), "https://maps.example.org").await;
    assert!(none.get("access-control-allow-origin").is_none());

    let listed = Config { cors_origins: vec!["https://maps.example.org".into()], ..Config::default() };
    let allowed = preflight(&listed, "https://maps.example.org").await;
    assert_eq!(allowed.get("access-control-allow-origin").unwrap(), "https://maps.example.org");
    assert!(preflight(&listed, "https://evil.example").await.get("access-control-allow-origin").is_none());

    let any = Config { cors_origins: vec!["*".into()], ..Config::default() };
    let wildcard = preflight(&any, "https://anyone.example").await;
    assert_eq!(wildcard.get("access-control-allow-origin").unwrap(), "*");
    assert!(wildcard.get("access-control-allow-credentials").is_none(), "never credentials with a wildcard");
}

/// A log sink for the test below.
#[derive(Clone, Default)]
struct Sink(std::sync::Arc<std::sync::Mutex<Vec<u8>>>);

impl std::io::Write for Sink {
    fn write(&mut self, data: &[u8]) -> std::io::Result<usize> {
        self.0.lock().unwrap().extend_from_slice(data);
        Ok(data.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

#[tokio::test]
async fn a_panic_is_logged_with_its_message_in_the_configured_format() {
    let sink = Sink::default();
    let writer = sink.clone();
    // JSON lines, as `--log-format json` sets up; the only subscriber this test binary installs.
    let subscriber = tracing_subscriber::fmt().json().with_writer(move || writer.clone()).finish();
    tracing::subscriber::set_global_default(subscriber).expect("no other test installs a subscriber");
    let (status, _, _) = call(test_app(&Config::default()), "/boom").await;
    assert_eq!(status, StatusCode::INTERNAL_SERVER_ERROR);
    let logs = String::from_utf8(sink.0.lock().unwrap().clone()).unwrap();
    let line = logs.lines().find(|l| l.contains("a bug in the work")).unwrap_or_else(|| panic!("not logged:\n{logs}"));
    let record: serde_json::Value = serde_json::from_str(line).unwrap();
    assert_eq!(record["level"], "ERROR");
    assert_eq!(record["fields"]["panic"], "a bug in the work");
}

#[test]
fn the_defaults_are_the_flags_defaults() {
    let config = satrack::config::Config::default();
    assert_eq!(config.concurrency_limit, 64);
    assert_eq!(config.limits(), satrack::config::Limits::DEFAULT);
    assert_eq!(config.bind, std::net::SocketAddr::from(([127, 0, 0, 1], 8080)));
    assert_eq!((config.header_read_timeout_s, config.max_connections, config.catalog_threads), (10, 1_024, 0));
    assert!(config.cors_origins.is_empty() && config.command.is_none());
}
