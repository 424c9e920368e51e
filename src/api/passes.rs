//! `POST /v1/passes`: the passes of one satellite over a station.

use axum::extract::State;
use axum::response::Response;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;
use utoipa_axum::{router::OpenApiRouter, routes};

use super::AppState;
use super::compute::{Encoded, Pool, compute};
use super::error::{ApiError, ApiJson};
use super::source::{EarthName, HasOrbitSource, ISS_2023, Observer, Window, orbit_request};
use crate::config::Limits;
use crate::frames::Site;
use crate::passes::{Pass, passes, search_samples, search_work};

orbit_request! {
    /// A pass search.
    #[derive(Debug, Deserialize, ToSchema)]
    #[schema(example = json!({
        "tle": ISS_2023,
        "observer": {"lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10},
        "start": "2023-07-05T00:00:00Z", "duration_s": 86400, "min_elevation_deg": 10
    }))]
    pub struct PassesRequest {
        /// The ground station.
        pub observer: Observer,
        /// Start of the window (RFC 3339); the element set's epoch when absent.
        #[serde(default)]
        pub start: Option<String>,
        /// Length of the window, seconds, at most max_pass_days (14 days by default).
        #[serde(default = "crate::api::source::default_duration")]
        #[schema(default = 86400.0, minimum = 0.0, maximum = 1209600.0)]
        pub duration_s: f64,
        /// Elevation mask, degrees in [0, 90].
        #[serde(default = "crate::api::source::default_min_elevation")]
        #[schema(default = 0.0, minimum = 0.0, maximum = 90.0)]
        pub min_elevation_deg: f64,
        /// Earth model for the station's vertical.
        #[serde(default)]
        pub earth: EarthName,
    }
}

/// A [`PassesRequest`] whose fields are checked.
struct CheckedPasses {
    site: Site,
    window: Window,
}

impl PassesRequest {
    /// Checks the station, the mask and the window against `limits`.
    fn check(&self, limits: &Limits) -> Result<CheckedPasses, ApiError> {
        let site = self.observer.station(self.earth, self.min_elevation_deg)?;
        let window = Window::check(self.start.as_deref(), self.duration_s, limits.max_pass_days)?;
        Ok(CheckedPasses { site, window })
    }
}

/// Working memory per sample of a pass search's grid, bytes: its offset, its
/// look and (for resonant orbits) the integrator state before it.
const SEARCH_SAMPLE_BYTES: u64 = 192;

/// One pass.
#[derive(Debug, Serialize, ToSchema)]
pub struct PassDto {
    /// Acquisition of signal (elevation rising through the mask), RFC 3339 to
    /// 0.1 ms (four decimals of a second), as are `tca` and `los`; the window
    /// start for a pass in progress then.
    pub aos: String,
    /// Time of the greatest elevation.
    pub tca: String,
    /// Loss of signal (elevation falling through the mask); the window end for a
    /// pass still in progress then.
    pub los: String,
    /// The greatest elevation, degrees.
    pub max_elevation_deg: f64,
    /// Azimuth at AOS, degrees from north through east.
    pub aos_azimuth_deg: f64,
    /// Azimuth at TCA, degrees.
    pub tca_azimuth_deg: f64,
    /// Azimuth at LOS, degrees.
    pub los_azimuth_deg: f64,
    /// LOS − AOS, seconds.
    pub duration_s: f64,
    /// The pass was already in progress at the window start.
    pub aos_at_window_start: bool,
    /// The pass was still in progress at the window end.
    pub los_at_window_end: bool,
}

impl From<&Pass> for PassDto {
    fn from(p: &Pass) -> Self {
        Self {
            aos: p.aos.to_rfc3339_tenth_millis(),
            tca: p.tca.to_rfc3339_tenth_millis(),
            los: p.los.to_rfc3339_tenth_millis(),
            max_elevation_deg: p.max_elevation_deg,
            aos_azimuth_deg: p.aos_azimuth_deg,
            tca_azimuth_deg: p.tca_azimuth_deg,
            los_azimuth_deg: p.los_azimuth_deg,
            duration_s: p.los.seconds_since(p.aos),
            aos_at_window_start: p.aos_at_window_start,
            los_at_window_end: p.los_at_window_end,
        }
    }
}

/// The passes in the window.
#[derive(Debug, Serialize, ToSchema)]
pub struct PassesResponse {
    /// The satellite's name, if known.
    pub name: Option<String>,
    /// NORAD catalog number.
    pub norad_id: u64,
    /// Window start.
    pub start: String,
    /// Window end.
    pub stop: String,
    /// The elevation mask, degrees.
    pub min_elevation_deg: f64,
    /// The passes, in time order.
    pub passes: Vec<PassDto>,
}

/// Predict passes over a station.
///
/// AOS and LOS by root finding on the elevation to 1e-4 s, TCA (greatest
/// elevation) by Brent's search to 1e-3 s, on a search grid derived from the orbit
/// (two degrees of true anomaly at perigee) with every local extremum checked, so
/// short grazing passes and multi-peaked Molniya passes are found. A pass in
/// progress at `start` begins at `start`, and one in progress at the end ends
/// there; both say so.
#[utoipa::path(post, path = "/v1/passes", tag = "propagation", operation_id = "compute_passes",
    request_body = PassesRequest, responses((status = 200, description = "The passes", body = PassesResponse)))]
pub async fn compute_passes(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<PassesRequest>,
) -> Result<Response, ApiError> {
    compute(&state, Pool::Own, move |job| {
        let checked = request.check(job.limits())?;
        let (set, propagator) = request.source().propagator(job)?;
        let (start, stop) = checked.window.bounds(set.epoch)?;
        job.admit(
            search_work(&set, &propagator, start, stop),
            search_samples(&set, checked.window.duration_s()) as u64 * SEARCH_SAMPLE_BYTES,
            "/duration_s",
            "ask for a shorter window, or one nearer the epoch",
        )?;
        let found = passes(&set, &propagator, &checked.site, start, stop, request.min_elevation_deg)
            .map_err(|e| ApiError::propagation(&e, "/start"))?;
        Ok(Encoded::json(PassesResponse {
            name: set.name().map(str::to_owned),
            norad_id: set.norad_id(),
            start: start.to_string(),
            stop: stop.to_string(),
            min_elevation_deg: request.min_elevation_deg,
            passes: found.iter().map(PassDto::from).collect(),
        }))
    })
    .await
}

/// The routes of this resource.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(compute_passes))
}
