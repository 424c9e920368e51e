//! Helpers shared by the test modules.

use std::path::PathBuf;

use axum::Router;
use axum::body::Body;
use axum::http::{Request, StatusCode, header};
use http_body_util::BodyExt;
use serde_json::Value;
use tower::ServiceExt;

use satrack::config::Config;

thread_local! {
    /// The service of this test (libtest runs each on a thread of its own):
    /// its requests share one server state, as a client's do.
    static APP: Router = satrack::api::app(&Config::default());
}

/// The service with the default configuration, the same one for every
/// request of a test.
pub fn app() -> Router {
    APP.with(Router::clone)
}

/// A response: status, content type and body.
pub struct Reply {
    pub status: StatusCode,
    pub content_type: String,
    pub headers: axum::http::HeaderMap,
    pub body: Vec<u8>,
}

impl Reply {
    pub fn json(&self) -> Value {
        serde_json::from_slice(&self.body)
            .unwrap_or_else(|e| panic!("not JSON ({e}): {}", String::from_utf8_lossy(&self.body)))
    }
}

pub async fn send(request: Request<Body>) -> Reply {
    send_to(app(), request).await
}

/// `request` to a service of its own configuration.
pub async fn send_to(app: Router, request: Request<Body>) -> Reply {
    let response = app.oneshot(request).await.expect("the router is infallible");
    let status = response.status();
    let headers = response.headers().clone();
    let content_type = headers.get(header::CONTENT_TYPE).and_then(|v| v.to_str().ok()).unwrap_or_default().to_owned();
    let body = response.into_body().collect().await.expect("body").to_bytes().to_vec();
    Reply { status, content_type, headers, body }
}

pub async fn post_raw(path: &str, content_type: &str, body: impl Into<Body>) -> Reply {
    send(Request::post(path).header(header::CONTENT_TYPE, content_type).body(body.into()).unwrap()).await
}

pub async fn post(path: &str, body: &Value) -> Reply {
    post_raw(path, "application/json", body.to_string()).await
}

/// A JSON POST to a service of its own configuration.
pub async fn post_to(app: Router, path: &str, body: &Value) -> Reply {
    let request =
        Request::post(path).header(header::CONTENT_TYPE, "application/json").body(Body::from(body.to_string()));
    send_to(app, request.unwrap()).await
}

pub async fn get(path: &str) -> Reply {
    send(Request::get(path).body(Body::empty()).unwrap()).await
}

pub fn fixture_path(relative: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(relative)
}

pub fn fixture_text(relative: &str) -> String {
    std::fs::read_to_string(fixture_path(relative)).unwrap_or_else(|e| panic!("{relative}: {e}"))
}

pub fn fixture_json(relative: &str) -> Value {
    serde_json::from_str(&fixture_text(relative)).unwrap_or_else(|e| panic!("{relative}: {e}"))
}

pub fn f(value: &Value) -> f64 {
    value.as_f64().unwrap_or_else(|| panic!("not a number: {value}"))
}

pub fn vec3(value: &Value) -> [f64; 3] {
    [f(&value[0]), f(&value[1]), f(&value[2])]
}

pub fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Smallest difference between two angles in degrees, modulo 360.
pub fn angle_diff_deg(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    d.min(360.0 - d)
}

/// The first 68 characters of `line` and its NORAD checksum digit.
pub fn with_checksum(line: &str) -> String {
    let body: String = line.chars().take(68).collect();
    format!("{body}{}", satrack::elements::tle_checksum(body.as_bytes()))
}

/// The thesis' eight hand-written sets, (name, three-line text).
pub fn thesis_sets() -> Vec<(String, String)> {
    let text = fixture_text("thesis.tle");
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    lines.chunks(3).map(|c| (c[0].trim().to_owned(), c.join("\n"))).collect()
}

/// Asserts a problem document with this status and returns it.
pub fn assert_problem(reply: &Reply, status: StatusCode) -> Value {
    assert_eq!(reply.status, status, "body: {}", String::from_utf8_lossy(&reply.body));
    assert_eq!(reply.content_type, "application/problem+json");
    let problem = reply.json();
    assert_eq!(problem["status"], status.as_u16());
    assert!(problem["type"].is_string() && problem["title"].is_string() && problem["detail"].is_string(), "{problem}");
    problem
}

/// The ISS's set of 2023-07-05.
pub const ISS_2023: &str = "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
                            2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";

/// The ISS of 2023-07-05 with its epoch moved to now, so that a live
/// stream (on the server's clock) propagates near the epoch.
pub fn iss_now() -> String {
    let now = satrack::api::runtime::encoding::now();
    let year: i32 = now.to_string()[..4].parse().unwrap();
    let new_year = satrack::time::Instant::parse_rfc3339(&format!("{year}-01-01T00:00:00Z")).unwrap();
    let day = now.seconds_since(new_year) / 86_400.0 + 1.0;
    let lines: Vec<&str> = ISS_2023.lines().map(str::trim).collect();
    let line1 = format!("{}{:02}{:012.8}{}", &lines[0][..18], year % 100, day, &lines[0][32..]);
    format!("{}\n{}", with_checksum(&line1), lines[1])
}

/// The events of a Server-Sent Events text: (event name, data).
pub fn events(text: &str) -> Vec<(String, Value)> {
    text.split("\n\n")
        .filter(|block| !block.trim().is_empty())
        .map(|block| {
            let mut name = "data".to_owned();
            let mut data = Value::Null;
            for line in block.lines() {
                if let Some(rest) = line.strip_prefix("event: ") {
                    name = rest.to_owned();
                } else if let Some(rest) = line.strip_prefix("data: ") {
                    data = serde_json::from_str(rest).unwrap_or_else(|e| panic!("{e}: {rest}"));
                }
            }
            (name, data)
        })
        .collect()
}
