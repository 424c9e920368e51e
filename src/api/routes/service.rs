//! Service endpoints: health, the OpenAPI document and its Swagger UI.

use axum::extract::State;
use axum::http::header;
use axum::response::IntoResponse;
use axum::{Extension, Json};
use serde::Serialize;
use utoipa::ToSchema;
use utoipa_axum::{router::OpenApiRouter, routes};

use crate::api::AppState;
use crate::config::{Config, EarthOrientationName};

/// Liveness and readiness, and the Earth orientation series served.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct Health {
    /// Always "ok" when the process serves requests.
    #[schema(example = "ok")]
    pub status: &'static str,
    /// The Earth orientation of requests without `earth_orientation`.
    pub earth_orientation: EarthOrientationName,
    /// The IERS series of UT1 − UTC and polar motion.
    pub eop_series: EopSeriesDto,
}

/// The days an Earth orientation series covers.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct EopSeriesDto {
    /// `built-in` (compiled in) or `file` (`--eop-file`).
    #[schema(example = "built-in")]
    pub source: &'static str,
    /// Its first day (0h UTC), YYYY-MM-DD.
    #[schema(example = "1973-01-02")]
    pub first_day: String,
    /// Its last day of measured values; predictions follow.
    #[schema(example = "2026-12-03")]
    pub last_measured_day: String,
    /// Its last day of predicted values: past it the last values are held
    /// and answers say `"eop": "extrapolated"`.
    #[schema(example = "2027-12-10")]
    pub last_predicted_day: String,
}

impl Health {
    /// The health of a server with this configuration.
    pub fn of(config: &Config) -> Self {
        // `Config::validate` has read the file at start; a library user who
        // skipped it gets the series compiled in, as AppState does, and is told so.
        let (source, series) = match config.eop_series() {
            Ok(series) if config.eop_file.is_some() => ("file", series),
            _ => ("built-in", crate::eop::built_in()),
        };
        let day = |t: crate::time::Instant| t.to_string()[..10].to_owned();
        Self {
            status: "ok",
            earth_orientation: config.earth_orientation,
            eop_series: EopSeriesDto {
                source,
                first_day: day(series.first_day()),
                last_measured_day: day(series.last_measured_day()),
                last_predicted_day: day(series.last_day()),
            },
        }
    }
}

/// Health check.
///
/// 200 while the process serves requests; for liveness and readiness probes.
/// The answer also says which Earth orientation series the server holds and
/// the days it covers: measured up to `last_measured_day`, predicted to
/// `last_predicted_day`. Give a newer IERS file with `--eop-file` before
/// answers past it say `"eop": "extrapolated"`.
#[utoipa::path(get, path = "/healthz", tag = "service", operation_id = "get_health",
    responses((status = 200, description = "Serving", body = Health)))]
pub async fn get_health(Extension(health): Extension<Health>) -> Json<Health> {
    Json(health)
}

/// The OpenAPI 3.1 document.
///
/// The same document as `openapi/openapi.json` in the repository, with this
/// server's limits in `x-satrack-limits` and in the schemas.
#[utoipa::path(get, path = "/openapi.json", tag = "service", operation_id = "get_openapi",
    responses((status = 200, description = "The OpenAPI document", content_type = "application/json", body = Object)))]
pub async fn get_openapi(State(state): State<AppState>) -> impl IntoResponse {
    ([(header::CONTENT_TYPE, "application/json")], state.openapi.to_string())
}

/// The routes of this resource.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(get_health)).routes(routes!(get_openapi))
}
