//! `POST /v1/orbit`: one revolution in 3-D, the thesis' View_Orbit.

use axum::extract::State;
use axum::response::Response;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;
use utoipa_axum::{router::OpenApiRouter, routes};

use crate::api::AppState;
use crate::api::http::body::ApiJson;
use crate::api::http::problem::{ApiError, InputError};
use crate::api::runtime::compute::{Encoded, Pool, compute};
use crate::api::shared::header::SatelliteHeader;
use crate::api::shared::request::request;
use crate::api::shared::source::{HasOrbitSource, ISS_2023, ModelName};
use crate::api::shared::time::optional_time;
use crate::config::Limits;
use crate::orbit::orbit_geometry;
use crate::time::Instant;

fn default_points() -> usize {
    256
}
request! {
    /// An orbit-geometry request.
    #[derive(Debug, Deserialize, ToSchema)]
    #[schema(example = json!({"tle": ISS_2023, "points": 128}))]
    pub struct OrbitRequest {
        source: orbit,
        groups: [],
        /// The time (RFC 3339) of `position_km`, and where the sgp4 path starts; the
        /// element set's epoch when absent.
        #[serde(default)]
        pub time: Option<String>,
        /// Points over one revolution, [2, max_samples].
        #[serde(default = "default_points")]
        #[schema(default = 256, minimum = 2)]
        pub points: usize,
    }
}

impl OrbitRequest {
    /// Checks the number of points against `limits`; the time, if given.
    fn check(&self, limits: &Limits) -> Result<Option<Instant>, ApiError> {
        let max = usize::try_from(limits.max_samples).unwrap_or(usize::MAX);
        if !(2..=max).contains(&self.points) {
            return Err(ApiError::invalid(InputError::at(
                "/points",
                format!("must be in [2, {max}], found {}", self.points),
            )));
        }
        optional_time(self.time.as_deref(), "/time")
    }
}

/// One revolution in 3-D.
#[derive(Debug, Serialize, ToSchema)]
pub struct OrbitResponse {
    /// Which satellite.
    #[serde(flatten)]
    pub satellite: SatelliteHeader,
    /// Frame of every vector: "TEME".
    pub frame: String,
    /// The model used.
    pub model: ModelName,
    /// The time of `position_km`, RFC 3339.
    #[schema(format = DateTime)]
    pub time: String,
    /// Semi-major axis from the mean motion, km.
    pub semi_major_axis_km: f64,
    /// Points × [x, y, z] over one revolution, km: kepler samples the true anomaly
    /// evenly from perigee (as the thesis); sgp4 samples one period evenly in time from `time`.
    pub path_km: Vec<[f64; 3]>,
    /// The equatorial circle of the same semi-major axis, km.
    pub reference_circle_km: Vec<[f64; 3]>,
    /// Position at `time`, km.
    pub position_km: [f64; 3],
    /// Velocity at `time`, km/s.
    pub velocity_km_s: [f64; 3],
    /// Greenwich mean sidereal time at `time` (IAU-82, UT1 = UTC), degrees: the
    /// angle from TEME X to the Greenwich meridian, for drawing the Earth. It
    /// is not the ITRF's (the other routes' default `earth_orientation`),
    /// which turns by up to 0.9 s more or less and tilts by the polar motion.
    pub gmst_deg: f64,
}

/// Compute orbit geometry (View_Orbit).
///
/// One revolution of the orbit in TEME, the equatorial reference circle of the
/// same semi-major axis, the position at `time` and GMST, for a 3-D view.
#[utoipa::path(post, path = "/v1/orbit", tag = "geometry", operation_id = "compute_orbit",
    request_body = OrbitRequest, responses((status = 200, description = "The orbit", body = OrbitResponse)))]
pub async fn compute_orbit(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<OrbitRequest>,
) -> Result<Response, ApiError> {
    compute(&state, Pool::Own, move |job| {
        let time = request.check(job.limits())?;
        let (set, propagator) = request.source().propagator(job)?;
        let time = time.unwrap_or(set.epoch);
        let period_later = time.checked_add_seconds(set.period_min() * 60.0).unwrap_or(time);
        let n = request.points as u64;
        job.admit(propagator.sampling_work(n + 1, time, period_later), n * 64, "/points", "ask for fewer points")?;
        let state = propagator.at(time).map_err(|e| ApiError::propagation(&e, "/time"))?;
        let geometry = orbit_geometry(&set, &propagator, request.model.into(), time, request.points)
            .map_err(|e| ApiError::propagation(&e, "/time"))?;
        crate::api::http::metrics::propagations(geometry.path_km.len() + 1);
        Ok(Encoded::json(OrbitResponse {
            satellite: SatelliteHeader::of(&set),
            frame: "TEME".to_owned(),
            model: request.model,
            time: time.to_string(),
            semi_major_axis_km: set.semi_major_axis_km(),
            path_km: geometry.path_km.iter().map(|&v| v.into()).collect(),
            reference_circle_km: geometry.reference_circle_km.iter().map(|&v| v.into()).collect(),
            position_km: state.position_km.into(),
            velocity_km_s: state.velocity_km_s.into(),
            gmst_deg: time.gmst_rad().to_degrees(),
        }))
    })
    .await
}

/// The routes of this resource.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(compute_orbit))
}
