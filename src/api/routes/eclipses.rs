//! `POST /v1/eclipses`: when a satellite enters and leaves the Earth's
//! penumbra and umbra.

use axum::extract::State;
use axum::response::Response;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;
use utoipa_axum::{router::OpenApiRouter, routes};

use crate::api::AppState;
use crate::api::http::body::ApiJson;
use crate::api::http::problem::ApiError;
use crate::api::runtime::compute::{Encoded, Pool, compute};
use crate::api::shared::header::{SatelliteHeader, Span};
use crate::api::shared::request::request;
use crate::api::shared::source::{HasOrbitSource, ISS_2023};
use crate::api::shared::time::Window;
use crate::config::Limits;
use crate::light::eclipse::{Eclipse, eclipses};
use crate::light::sky::SunTrack;
use crate::passes::search_samples;
use crate::time::Instant;
use crate::work::Work;

request! {
    /// An eclipse search.
    #[derive(Debug, Deserialize, ToSchema)]
    #[schema(example = json!({"tle": ISS_2023, "start": "2023-07-05T00:00:00Z", "duration_s": 86400}))]
    pub struct EclipsesRequest {
        source: orbit,
        groups: [shadow],
        /// Start of the window (RFC 3339); the element set's epoch when absent.
        #[serde(default)]
        pub start: Option<String>,
        /// Length of the window, seconds, at most max_pass_days (14 days by default).
        #[serde(default = "crate::api::shared::time::default_duration")]
        #[schema(default = 86400.0, minimum = 0.0, maximum = 1209600.0)]
        pub duration_s: f64,
    }
}

impl EclipsesRequest {
    /// Checks the window against `limits`.
    fn check(&self, limits: &Limits) -> Result<Window, ApiError> {
        Window::check(self.start.as_deref(), self.duration_s, limits.max_pass_days)
    }
}

/// Working memory per sample of the search grid, bytes: its time, state and
/// the two shadow margins.
const GRID_SAMPLE_BYTES: u64 = 128;

/// One eclipse.
#[derive(Debug, Serialize, ToSchema)]
pub struct EclipseDto {
    /// The satellite enters the penumbra (the Earth starts to cover the solar
    /// disc), RFC 3339 to 0.1 ms (events are solved to 0.01 s), as are the other
    /// times; null when it happened before the window (the window starts in shadow).
    #[schema(format = DateTime)]
    pub penumbra_entry: Option<String>,
    /// It enters the umbra (the whole disc is covered); null before the window,
    /// after it, or when there is no umbra (a graze through the penumbra).
    #[schema(format = DateTime)]
    pub umbra_entry: Option<String>,
    /// It leaves the umbra; null as `umbra_entry`.
    #[schema(format = DateTime)]
    pub umbra_exit: Option<String>,
    /// It leaves the penumbra (the whole disc is in view again); null when it
    /// happens after the window (the window ends in shadow).
    #[schema(format = DateTime)]
    pub penumbra_exit: Option<String>,
    /// umbra_exit − umbra_entry, seconds; 0 for a graze with no umbra (both
    /// penumbra events in the window and no umbra between them); null when the
    /// window cuts the umbra or the eclipse.
    pub umbra_duration_s: Option<f64>,
    /// penumbra_exit − penumbra_entry, seconds: the whole eclipse, umbra
    /// included; null when the window cuts it.
    pub penumbra_duration_s: Option<f64>,
}

impl From<&Eclipse> for EclipseDto {
    fn from(e: &Eclipse) -> Self {
        let text = |t: Option<Instant>| t.map(Instant::to_rfc3339_tenth_millis);
        let span = |from: Option<Instant>, to: Option<Instant>| Some(to?.seconds_since(from?));
        let penumbra_duration_s = span(e.penumbra_entry, e.penumbra_exit);
        let umbra_duration_s = match (e.umbra_entry, e.umbra_exit) {
            (None, None) => penumbra_duration_s.map(|_| 0.0),
            (entry, exit) => span(entry, exit),
        };
        Self {
            penumbra_entry: text(e.penumbra_entry),
            umbra_entry: text(e.umbra_entry),
            umbra_exit: text(e.umbra_exit),
            penumbra_exit: text(e.penumbra_exit),
            umbra_duration_s,
            penumbra_duration_s,
        }
    }
}

/// The eclipses in the window.
#[derive(Debug, Serialize, ToSchema)]
pub struct EclipsesResponse {
    /// Which satellite.
    #[serde(flatten)]
    pub satellite: SatelliteHeader,
    /// The window.
    #[serde(flatten)]
    pub window: Span,
    /// The eclipses, in time order; one in progress at either end of the
    /// window is cut there (its events outside are null).
    pub eclipses: Vec<EclipseDto>,
}

/// Find eclipses.
///
/// The conical umbra and penumbra of the WGS84 ellipsoid (or, with
/// `earth_shadow: sphere`, a sphere of R = 6378.137 km) and the Sun
/// (R = 695 700 km) seen from the satellite, with the apparent Sun. The
/// shadow margins are sampled on the pass search's grid (two degrees of true
/// anomaly at perigee, at most 300 s), every sign change is solved to 0.01 s and
/// every local minimum between samples is refined, so a graze shorter than a
/// step is still found; that holds from LEO to GEO (whose eclipses come only
/// near the equinoxes) and HEO.
#[utoipa::path(post, path = "/v1/eclipses", tag = "propagation", operation_id = "compute_eclipses",
    request_body = EclipsesRequest, responses((status = 200, description = "The eclipses", body = EclipsesResponse)))]
pub async fn compute_eclipses(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<EclipsesRequest>,
) -> Result<Response, ApiError> {
    let shadow = state.shadow(request.earth_shadow);
    compute(&state, Pool::Own, move |job| {
        let window = request.check(job.limits())?;
        let (set, propagator) = request.source().propagator(job)?;
        let (start, stop) = window.bounds(set.epoch)?;
        let grid = search_samples(&set, window.duration_s()) as u64;
        // The grid, the refinements (a dozen evaluations for each of the four
        // events of an eclipse and twice that for each margin's minimum, about
        // an orbit's 180 samples apart: a half more) and the Sun's nodes.
        job.admit(
            propagator.sampling_work(grid + grid / 2, start, stop)
                + Work::evaluations(SunTrack::node_count(start, stop)),
            grid * GRID_SAMPLE_BYTES,
            "/duration_s",
            "ask for a shorter window, or one nearer the epoch",
        )?;
        let sun = SunTrack::new(start, stop);
        let found = eclipses(&set, &propagator, |t| sun.at(t), start, stop, shadow)
            .map_err(|e| ApiError::propagation(&e, "/start"))?;
        Ok(Encoded::json(EclipsesResponse {
            satellite: SatelliteHeader::of(&set),
            window: Span::new(start, stop),
            eclipses: found.iter().map(EclipseDto::from).collect(),
        }))
    })
    .await
}

/// The routes of this resource.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(compute_eclipses))
}
