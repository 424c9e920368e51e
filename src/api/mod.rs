//! The HTTP shell: routing, middleware and documentation around the library.
//!
//! [`app`] builds the whole service as an axum `Router`, so tests drive it with
//! `tower::ServiceExt::oneshot` and no socket. Each resource module exposes a
//! `router()`; they are merged here, where the limits, the problem documents and
//! the OpenAPI document are put in place.

pub mod http;
pub mod routes;
pub mod runtime;
pub mod shared;

use std::sync::Arc;
use std::time::Duration;

use axum::Router;
use axum::extract::DefaultBodyLimit;
use axum::http::{HeaderValue, Method, StatusCode};
use axum::response::IntoResponse;
use tower_http::catch_panic::CatchPanicLayer;
use tower_http::cors::{AllowOrigin, CorsLayer};
use tower_http::trace::{DefaultMakeSpan, DefaultOnResponse, TraceLayer};
use utoipa::OpenApi;
use utoipa_axum::router::OpenApiRouter;
use utoipa_swagger_ui::SwaggerUi;

use crate::config::{Config, Limits};
use http::problem::ApiError;

pub use runtime::compute::AppState;

fn routes() -> OpenApiRouter<AppState> {
    OpenApiRouter::with_openapi(http::openapi::ApiDoc::openapi())
        .merge(routes::elements::router())
        .merge(routes::ephemeris::router())
        .merge(routes::fit::router())
        .merge(routes::ground_track::router())
        .merge(routes::footprint::router())
        .merge(routes::orbit::router())
        .merge(routes::attitude::router())
        .merge(routes::passes::router())
        .merge(routes::positions::router())
        .merge(routes::catalog_passes::router())
        .merge(routes::conjunctions::router())
        .merge(routes::sky::router())
        .merge(routes::terminator::router())
        .merge(routes::eclipses::router())
        .merge(routes::track_stream::router())
}

/// The OpenAPI document of a server with these limits, pretty-printed (the
/// committed `openapi/openapi.json` is this for the default limits).
pub fn openapi_document(limits: &Limits) -> String {
    let document = routes().merge(routes::service::router()).merge(http::metrics::router()).into_openapi();
    let mut text = serde_json::to_string_pretty(&http::openapi::finish(document, limits)).unwrap_or_default();
    text.push('\n');
    text
}

fn cors(origins: &[String]) -> Option<CorsLayer> {
    if origins.is_empty() {
        return None;
    }
    let allow = if origins.iter().any(|o| o == "*") {
        AllowOrigin::any()
    } else {
        AllowOrigin::list(origins.iter().filter_map(|o| HeaderValue::from_str(o).ok()))
    };
    Some(
        CorsLayer::new()
            .allow_origin(allow)
            .allow_methods([Method::GET, Method::POST])
            .allow_headers([axum::http::header::CONTENT_TYPE, axum::http::header::CONTENT_ENCODING])
            // A browser hides every response header outside the CORS safelist
            // unless it is exposed; a map page backing off on a 503 needs this one.
            .expose_headers([axum::http::header::RETRY_AFTER]),
    )
}

/// The layers every route gets: body limits (size, declared size, read time
/// and rate, memory; gzip bodies are read by [`http::body::ApiJson`]), panic
/// catching (500), CORS, request tracing, metrics, compression, and problem
/// documents for every error response.
pub fn finish(router: Router, config: &Config) -> Router {
    let bounds = http::body::BodyBounds {
        max_bytes: config.max_body_bytes,
        read_timeout: Duration::from_secs(config.body_read_timeout_s),
        min_rate_bytes_s: config.min_body_rate_bytes_s,
        memory: Arc::new(tokio::sync::Semaphore::new(
            usize::try_from(config.body_memory_mib * 1024)
                .unwrap_or(usize::MAX)
                .min(tokio::sync::Semaphore::MAX_PERMITS),
        )),
        limits: config.limits(),
    };
    let router = router
        .layer(DefaultBodyLimit::max(usize::try_from(config.max_body_bytes).unwrap_or(usize::MAX)))
        .layer(CatchPanicLayer::custom(|_| ApiError::internal().into_response()))
        .layer(axum::middleware::from_fn_with_state(bounds, http::body::request_bounds))
        .layer(axum::middleware::from_fn(runtime::compression::negotiate));
    let router = match cors(&config.cors_origins) {
        Some(cors) => router.layer(cors),
        None => router,
    };
    router
        .layer(
            TraceLayer::new_for_http()
                .make_span_with(DefaultMakeSpan::new().level(tracing::Level::INFO))
                .on_response(DefaultOnResponse::new().level(tracing::Level::INFO)),
        )
        .layer(axum::middleware::from_fn(http::metrics::record))
        // Inside the problem documents: the 406 it gives a client that refuses
        // every encoding (identity included) becomes one.
        .layer(runtime::compression::layer())
        .layer(axum::middleware::from_fn(http::problem::problem_responses))
}

/// Connections the admin listener serves at once: probes and scrapes, a few
/// at a time.
pub const ADMIN_CONNECTIONS: usize = 64;

/// The admin listener's service (`--admin-bind`): `GET /healthz` and
/// `GET /metrics`, and a 404 problem for anything else. It has no body to
/// read and no work to do, so none of the compute layers.
pub fn admin_app(config: &Config) -> Router {
    http::metrics::install();
    Router::new()
        .route("/healthz", axum::routing::get(routes::service::get_health))
        .route("/metrics", axum::routing::get(http::metrics::get_metrics))
        .fallback(|uri: axum::http::Uri| async move {
            ApiError::status(
                StatusCode::NOT_FOUND,
                format!("the admin port serves /healthz and /metrics, not {}", uri.path()),
            )
        })
        .layer(axum::Extension(routes::service::Health::of(config)))
        .layer(axum::middleware::from_fn(http::problem::problem_responses))
}

/// The whole service.
pub fn app(config: &Config) -> Router {
    let state = AppState::new(config, Arc::from(openapi_document(&config.limits())));
    let (compute, _) = routes().split_for_parts();
    let (system, _) = routes::service::router().merge(http::metrics::router()).split_for_parts();
    http::metrics::install();
    let docs = SwaggerUi::new("/docs")
        .config(utoipa_swagger_ui::Config::new(["/openapi.json"]).validator_url("none").try_it_out_enabled(true));
    let router = compute.merge(system).merge(docs).merge(http::page::router()).with_state(state).fallback(
        |uri: axum::http::Uri| async move {
            ApiError::status(StatusCode::NOT_FOUND, format!("no resource at {}; see /docs for the API", uri.path()))
        },
    );
    finish(router.layer(axum::Extension(routes::service::Health::of(config))), config)
}
