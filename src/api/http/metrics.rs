//! `GET /metrics`: Prometheus text — requests by route and status, their
//! latency, requests in flight, work in progress by pool, and propagations
//! computed.

use std::sync::OnceLock;
use std::time::Instant;

use axum::extract::{MatchedPath, Request};
use axum::http::{Method, StatusCode, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use metrics_exporter_prometheus::{Matcher, PrometheusBuilder, PrometheusHandle};
use utoipa_axum::{router::OpenApiRouter, routes};

use crate::api::AppState;

/// Request latency buckets, seconds.
const LATENCY_BUCKETS_S: &[f64] = &[0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0, 30.0];

/// The process-wide recorder (metrics are global by nature; every `app()` shares it).
fn handle() -> &'static PrometheusHandle {
    static HANDLE: OnceLock<PrometheusHandle> = OnceLock::new();
    HANDLE.get_or_init(|| {
        let recorder = PrometheusBuilder::new()
            .set_buckets_for_metric(Matcher::Full("satrack_http_request_duration_seconds".into()), LATENCY_BUCKETS_S)
            .map(PrometheusBuilder::build_recorder)
            .unwrap_or_else(|_| PrometheusBuilder::new().build_recorder());
        let handle = recorder.handle();
        // Another recorder may be installed already (a host embedding the library):
        // this handle then simply renders nothing of ours.
        let _ = metrics::set_global_recorder(recorder);
        handle
    })
}

/// Makes sure the recorder exists before the first request is counted.
pub fn install() {
    handle();
}

/// Counts `count` propagated samples.
pub fn propagations(count: usize) {
    metrics::counter!("satrack_propagations_total").increment(count as u64);
}

/// The method label: the methods the API knows, and "other" for any other
/// token, so that clients cannot create label values (and memory) at will.
fn method_label(method: &Method) -> &'static str {
    match *method {
        Method::GET => "GET",
        Method::HEAD => "HEAD",
        Method::POST => "POST",
        Method::PUT => "PUT",
        Method::DELETE => "DELETE",
        Method::PATCH => "PATCH",
        Method::OPTIONS => "OPTIONS",
        _ => "other",
    }
}

/// One request's work under way, counted in `satrack_work_in_progress` by its
/// pool ("own" or "catalog") while it lives: with the limits
/// (`--concurrency-limit`, `--catalog-concurrency`) it tells how close the
/// service is to refusing work.
#[derive(Debug)]
pub struct AtWork(&'static str);

impl AtWork {
    /// Counts one more request at work in `pool`.
    pub fn start(pool: &'static str) -> Self {
        metrics::gauge!("satrack_work_in_progress", "pool" => pool).increment(1.0);
        Self(pool)
    }
}

impl Drop for AtWork {
    fn drop(&mut self) {
        metrics::gauge!("satrack_work_in_progress", "pool" => self.0).decrement(1.0);
    }
}

/// The status label of a request whose client went away before its response.
pub const DISCONNECTED: &str = "disconnected";

/// One request in flight: counted in the gauge while it lives, and in the totals
/// when it ends, with its response's status or, when the client disconnected and
/// the request was dropped unanswered, [`DISCONNECTED`].
struct InFlight {
    route: String,
    method: &'static str,
    start: Instant,
    status: Option<StatusCode>,
}

impl Drop for InFlight {
    fn drop(&mut self) {
        metrics::gauge!("satrack_http_requests_in_flight").decrement(1.0);
        let status = self.status.map_or_else(|| DISCONNECTED.to_owned(), |s| s.as_u16().to_string());
        let labels =
            [("route", std::mem::take(&mut self.route)), ("method", self.method.to_owned()), ("status", status)];
        metrics::counter!("satrack_http_requests_total", &labels).increment(1);
        metrics::histogram!("satrack_http_request_duration_seconds", &labels)
            .record(self.start.elapsed().as_secs_f64());
    }
}

/// Records every request: count and latency by route (the matched route
/// template, or "unmatched"), method and status, and the number in flight.
pub async fn record(request: Request, next: Next) -> Response {
    let route = request.extensions().get::<MatchedPath>().map_or("unmatched", |p| p.as_str()).to_owned();
    metrics::gauge!("satrack_http_requests_in_flight").increment(1.0);
    let mut in_flight = InFlight { route, method: method_label(request.method()), start: Instant::now(), status: None };
    let response = next.run(request).await;
    in_flight.status = Some(response.status());
    response
}

/// Prometheus metrics.
///
/// `satrack_http_requests_total` and `satrack_http_request_duration_seconds`
/// (histogram) by route (template, or "unmatched"), method (GET, HEAD, POST,
/// PUT, DELETE, PATCH, OPTIONS or "other") and status (the code, or
/// "disconnected" when the client left before the answer);
/// `satrack_http_requests_in_flight`; `satrack_work_in_progress` by pool ("own"
/// or "catalog": the requests holding a slot, from admission to their last
/// chunk); `satrack_propagations_total` (samples propagated).
#[utoipa::path(get, path = "/metrics", tag = "service", operation_id = "get_metrics",
    responses((status = 200, description = "Prometheus text format", content_type = "text/plain", body = String)))]
pub async fn get_metrics() -> impl IntoResponse {
    ([(header::CONTENT_TYPE, "text/plain; version=0.0.4; charset=utf-8")], handle().render())
}

/// The routes of this resource.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(get_metrics))
}
