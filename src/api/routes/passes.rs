//! `POST /v1/passes`: the passes of one satellite over a station or several,
//! with their tracking tables.

use axum::extract::State;
use axum::response::Response;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;
use utoipa_axum::{router::OpenApiRouter, routes};

use crate::api::AppState;
use crate::api::http::body::ApiJson;
use crate::api::http::problem::ApiError;
use crate::api::http::problem::InputError;
use crate::api::runtime::compute::{Encoded, Pool, compute};
use crate::api::shared::header::{SatelliteHeader, Span};
use crate::api::shared::lighting::check_lighting;
use crate::api::shared::orientation::OrientationUsed;
use crate::api::shared::passes::{PassDto, PassesFormat, pass_filter, pass_schedule};
use crate::api::shared::radio::{Links, admit_retunes, check_frequency, check_links, check_retune};
use crate::api::shared::request::request;
use crate::api::shared::source::{EarthName, HasOrbitSource, ISS_2023};
use crate::api::shared::stations::{CheckedStation, check_stations, refuse_rotators};
use crate::api::shared::time::Window;
use crate::config::Limits;
use crate::eop::EarthOrientation;
use crate::formats::csv::{PassColumns, PassRecord};
use crate::light::shadow::EarthShadow;
use crate::light::sky::SunTrack;
use crate::passes::{
    Lighting, MIN_TRACK_STEP_S, Pass, PassFilter, Pointing, RotatorPlan, Track, retune, revolutions, search_samples,
    track, track_sample_count, track_work, visible_passes, visible_search_work,
};
use crate::time::Instant;
use crate::work::Work;

request! {
    /// A pass search.
    #[derive(Debug, Deserialize, ToSchema)]
    #[schema(example = json!({
        "tle": ISS_2023,
        "observer": {"lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10},
        "start": "2023-07-05T00:00:00Z", "duration_s": 86400, "min_elevation_deg": 10,
        "max_sun_elevation_deg": -6, "visible_only": false, "standard_magnitude": -1.8
    }))]
    pub struct PassesRequest {
        source: orbit,
        groups: [stations, orientation, filters, visibility, shadow, magnitude, radio, links, retune, format(PassesFormat)],
        /// Start of the window (RFC 3339); the element set's epoch when absent.
        #[serde(default)]
        pub start: Option<String>,
        /// Length of the window, seconds, at most max_pass_days (14 days by default).
        #[serde(default = "crate::api::shared::time::default_duration")]
        #[schema(default = 86400.0, minimum = 0.0, maximum = 1209600.0)]
        pub duration_s: f64,
        /// Elevation mask, degrees in [0, 90].
        #[serde(default = "crate::api::shared::observer::default_min_elevation")]
        #[schema(default = 0.0, minimum = 0.0, maximum = 90.0)]
        pub min_elevation_deg: f64,
        /// Earth model for the station's vertical.
        #[serde(default)]
        pub earth: EarthName,
        /// The step of each pass's tracking table (`track`), seconds, at least
        /// 0.1: samples from AOS to LOS at this step, both included (the last
        /// interval the shorter). The tables' samples together count against
        /// max_samples (100,000 by default): past it, a 422 asks for a longer
        /// step or a shorter window.
        #[serde(default)]
        #[schema(minimum = 0.1, example = 10.0)]
        pub track_step_s: Option<f64>,
    }
}

/// A [`PassesRequest`] whose fields are checked.
struct CheckedPasses {
    stations: Vec<CheckedStation>,
    filter: PassFilter,
    window: Window,
    links: Option<Links>,
    retune_hz: Option<f64>,
}

impl PassesRequest {
    /// Checks the stations, the masks, the window against `limits`, and the
    /// track's step and frequency.
    fn check(&self, limits: &Limits, orientation: EarthOrientation) -> Result<CheckedPasses, ApiError> {
        let stations = check_stations(
            self.observer.as_ref(),
            self.observers.as_deref(),
            self.earth,
            orientation,
            self.min_elevation_deg,
            limits.max_stations,
        )?;
        let filter = pass_filter(self.min_max_elevation_deg, self.min_duration_s)?;
        check_lighting(self.max_sun_elevation_deg, self.standard_magnitude)?;
        let window = Window::check(self.start.as_deref(), self.duration_s, limits.max_pass_days)?;
        // JSON has no NaN, so a step is either at least the least or below it.
        if let Some(step) = self.track_step_s.filter(|&step| step < MIN_TRACK_STEP_S) {
            return Err(ApiError::invalid(InputError::at(
                "/track_step_s",
                format!("must be at least {MIN_TRACK_STEP_S} s, found {step}"),
            )));
        }
        check_frequency(self.frequency_hz, true)?;
        let links = check_links(self.links.as_deref(), self.frequency_hz, true)?;
        let retune_hz = check_retune(self.retune_hz, links.as_ref())?;
        if links.is_some() && self.track_step_s.is_none() && retune_hz.is_none() {
            return Err(ApiError::invalid(InputError::at(
                "/links",
                "the links' tunings come on each pass's track or as retune commands: give track_step_s or retune_hz",
            )));
        }
        if retune_hz.is_some() && self.format != PassesFormat::Json {
            return Err(ApiError::invalid(InputError::at(
                "/format",
                "the retune commands (retune_hz) come in the JSON answer only: drop retune_hz, or ask for json",
            )));
        }
        if self.track_step_s.is_none() {
            refuse_rotators(&stations, "rotator commands come on each pass's track: give track_step_s too")?;
        }
        if self.track_step_s.is_some() && self.format != PassesFormat::Json {
            return Err(ApiError::invalid(InputError::at(
                "/format",
                "the tracking tables (track_step_s) come in the JSON answer only: drop track_step_s, or ask for json",
            )));
        }
        if self.frequency_hz.is_some() && self.track_step_s.is_none() {
            return Err(ApiError::invalid(InputError::at(
                "/frequency_hz",
                "the Doppler is given along each pass's track: give track_step_s too",
            )));
        }
        Ok(CheckedPasses { stations, filter, window, links, retune_hz })
    }
}

impl PassesRequest {
    /// The request's lighting, with the Sun over the window.
    fn lighting<'a>(&self, sun: &'a SunTrack, shadow: EarthShadow) -> Lighting<'a> {
        Lighting {
            sun,
            max_sun_elevation_deg: self.max_sun_elevation_deg,
            standard_magnitude: self.standard_magnitude,
            visible_only: self.visible_only,
            shadow,
        }
    }
}

/// Working memory per sample of a pass search's grid, bytes: its offset, its
/// look and (for resonant orbits) the integrator state before it.
const SEARCH_SAMPLE_BYTES: u64 = 192;
/// Working memory per track sample, bytes: the sample, and its answer with
/// the time as text.
const TRACK_SAMPLE_BYTES: u64 = 256;

/// The passes in the window.
#[derive(Debug, Serialize, ToSchema)]
pub struct PassesResponse {
    /// Which satellite.
    #[serde(flatten)]
    pub satellite: SatelliteHeader,
    /// The window.
    #[serde(flatten)]
    pub window: Span,
    /// The Earth orientation of the look angles.
    #[serde(flatten)]
    pub orientation: OrientationUsed,
    /// The elevation mask, degrees (of the stations without their own).
    pub min_elevation_deg: f64,
    /// The passes, by AOS (with `observers`, of every station; those with the
    /// same AOS in the order of `observers`).
    pub passes: Vec<PassDto>,
}

/// Predict passes over a station, or several.
///
/// AOS and LOS by root finding on the elevation to 1e-4 s, TCA (greatest
/// elevation) by Brent's search to 1e-3 s, on a search grid derived from the orbit
/// (two degrees of true anomaly at perigee) with every local extremum checked, so
/// short grazing passes and multi-peaked Molniya passes are found. A pass in
/// progress at `start` begins at `start`, and one in progress at the end ends
/// there; both say so. Each pass has its `visibility`: the windows
/// where it can be seen by eye and the shadow crossings, by root finding to
/// 0.01 s; `visible_only` keeps the visible passes only. With `observers`
/// the passes over every station come in one list by AOS, each with its
/// `station_id`. With `track_step_s` each pass has its tracking table (`track`,
/// AOS to LOS at the step) and its fastest azimuth turn; with `frequency_hz`
/// too, the Doppler on every sample (approaching, ṙ < 0: received higher);
/// with a station's `rotator`, each sample's rotator commands (within its
/// stops, in normal, flip or overhead mode) and each pass's `rotator` summary.
#[utoipa::path(post, path = "/v1/passes", tag = "propagation", operation_id = "compute_passes",
    request_body = PassesRequest,
    responses((status = 200, description = "The passes, in the `format` asked for",
        headers(("Content-Disposition" = String, description = "With a format other than json: `attachment; filename=\"passes-NORAD.csv\"` (or `.ics`)")),
        content(
            (PassesResponse = "application/json"),
            (String = "text/csv", example = json!(crate::api::http::examples::PASSES_CSV_EXAMPLE)),
            (String = "text/calendar", example = json!(crate::api::http::examples::PASSES_ICS_EXAMPLE)),
        ))))]
pub async fn compute_passes(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<PassesRequest>,
) -> Result<Response, ApiError> {
    let orientation = state.orientation(request.earth_orientation);
    let shadow = state.shadow(request.earth_shadow);
    compute(&state, Pool::Own, move |job| {
        let checked = request.check(job.limits(), orientation)?;
        let (set, propagator) = request.source().propagator(job)?;
        let (start, stop) = checked.window.bounds(set.epoch)?;
        let stations = &checked.stations;
        // Each station has its own search.
        let bare = visible_search_work(&set, &propagator, start, stop);
        let revolutions = revolutions(&set, start, stop);
        let search: Work = stations.iter().map(|station| station.horizon.search_work(bare, revolutions)).sum();
        let search = search + Lighting::sun_work(start, stop);
        let search_bytes = search_samples(&set, checked.window.duration_s()) as u64 * SEARCH_SAMPLE_BYTES;
        let several = request.observers.is_some();
        job.admit(
            search,
            search_bytes,
            if several { "/observers" } else { "/duration_s" },
            if several {
                "ask for a shorter window, one nearer the epoch, or fewer stations"
            } else {
                "ask for a shorter window, or one nearer the epoch"
            },
        )?;
        let sun = SunTrack::new(start, stop);
        let lighting = request.lighting(&sun, shadow);
        let mut found: Vec<(usize, Pass)> = Vec::new();
        for (k, station) in stations.iter().enumerate() {
            let passes = visible_passes(&set, &propagator, &station.site, start, stop, &station.horizon, &lighting)
                .map_err(|e| ApiError::propagation(&e, "/start"))?;
            found.extend(passes.into_iter().filter(|pass| checked.filter.keeps(pass)).map(|pass| (k, pass)));
        }
        // Stable: a tie keeps the stations' order.
        found.sort_by_key(|(_, pass)| pass.aos);
        let tracks = match request.track_step_s {
            Some(step_s) => Some(tracks(job, &propagator, stations, &found, step_s)?),
            None => None,
        };
        let retunes = match (&checked.links, checked.retune_hz) {
            (Some(links), Some(step_hz)) => {
                Some(retunes(job, &propagator, set.period_min() * 60.0, stations, &found, links, step_hz)?)
            }
            _ => None,
        };
        if request.format != PassesFormat::Json {
            let (name, norad_id) = (set.name().map(str::to_owned), set.norad_id());
            let ids: Vec<Option<String>> = stations.iter().map(|s| s.id.clone()).collect();
            let records = found.into_iter().map(move |(k, pass)| PassRecord {
                index: None,
                name: name.clone(),
                norad_id,
                station_id: ids[k].clone(),
                pass,
            });
            let columns =
                PassColumns { catalog: false, station: several, magnitude: request.standard_magnitude.is_some() };
            let stem = format!("passes-{norad_id}");
            return Ok(pass_schedule(request.format, &stem, columns, request.observer.as_ref(), records, Vec::new()));
        }
        let plans = tracks.as_deref().map(|tracks| rotator_plans(stations, &found, tracks));
        let passes = found
            .iter()
            .enumerate()
            .map(|(i, (k, pass))| {
                let mut dto = PassDto { station_id: stations[*k].id.clone(), ..PassDto::from(pass) };
                if let (Some(retunes), Some(links)) = (&retunes, &checked.links) {
                    dto.retune = Some(retunes[i].iter().map(|c| links.command(c)).collect());
                }
                match (&tracks, &plans) {
                    (Some(tracks), Some(plans)) => dto.with_track(
                        &tracks[i],
                        request.frequency_hz,
                        checked.links.as_ref(),
                        stations[*k].horizon.refraction,
                        plans[i].as_ref(),
                    ),
                    _ => dto,
                }
            })
            .collect();
        Ok(Encoded::json(PassesResponse {
            satellite: SatelliteHeader::of(&set),
            window: Span::new(start, stop),
            orientation: OrientationUsed::over(orientation, start, stop),
            min_elevation_deg: request.min_elevation_deg,
            passes,
        }))
    })
    .await
}

/// The tracking tables of the passes `found` (each with its station's index),
/// once their samples are counted against the sample limit and their work and
/// memory admitted besides the search's: none of the tables' work is done
/// before.
///
/// Each table runs from the pass's AOS to its LOS as the answer gives them, to
/// 0.1 ms, so that its ends are the pass's own times.
///
/// # Errors
/// 422 at `/track_step_s` when the tables need too many samples, too much work
/// or memory; a propagation error at `/start`.
fn tracks(
    job: &mut crate::api::runtime::compute::Job,
    propagator: &crate::propagate::Propagator,
    stations: &[CheckedStation],
    found: &[(usize, Pass)],
    step_s: f64,
) -> Result<Vec<Track>, ApiError> {
    let ends = |pass: &Pass| (pass.aos.rounded_to_tenth_millis(), pass.los.rounded_to_tenth_millis());
    let samples = found.iter().fold(0u64, |sum, (_, pass)| {
        let (aos, los) = ends(pass);
        sum.saturating_add(track_sample_count(aos, los, step_s))
    });
    let max = job.limits().max_samples;
    let fit = "ask for a longer track_step_s or a shorter window";
    if samples > max {
        return Err(ApiError::invalid(InputError::at(
            "/track_step_s",
            format!("the tracks of the {} passes found need {samples} samples; the limit is {max}: {fit}", found.len()),
        )));
    }
    let work: Work = found
        .iter()
        .map(|(_, pass)| {
            let (aos, los) = ends(pass);
            track_work(propagator, aos, los, step_s)
        })
        .sum();
    job.admit(work, samples * TRACK_SAMPLE_BYTES, "/track_step_s", fit)?;
    found
        .iter()
        .map(|(k, pass)| {
            let (aos, los) = ends(pass);
            track(propagator, &stations[*k].site, aos, pass.tca, los, step_s)
        })
        .collect::<Result<_, _>>()
        .map_err(|e| ApiError::propagation(&e, "/start"))
}

/// The retune commands of the passes `found` (each with its station's index)
/// for `links` at `step_hz`, once admitted ([`admit_retunes`]): an orbit of
/// `period_s`. Each runs from AOS to LOS as the answer gives them, as the
/// tracks do.
///
/// # Errors
/// 422 at `/retune_hz` when the commands could be too many, or need too much
/// work or memory; a propagation error at `/start`.
fn retunes(
    job: &mut crate::api::runtime::compute::Job,
    propagator: &crate::propagate::Propagator,
    period_s: f64,
    stations: &[CheckedStation],
    found: &[(usize, Pass)],
    links: &Links,
    step_hz: f64,
) -> Result<Vec<Vec<crate::passes::RetuneCommand>>, ApiError> {
    let ends: Vec<(Instant, Instant)> = found
        .iter()
        .map(|(_, pass)| (pass.aos.rounded_to_tenth_millis(), pass.los.rounded_to_tenth_millis()))
        .collect();
    admit_retunes(job, propagator, period_s, &ends, links, step_hz)?;
    found
        .iter()
        .zip(&ends)
        .map(|((k, _), &(aos, los))| retune(propagator, &stations[*k].site, aos, los, &links.links, step_hz))
        .collect::<Result<_, _>>()
        .map_err(|e| ApiError::propagation(&e, "/start"))
}

/// The rotator commands of the passes `found` (each with its station's
/// index) along their `tracks`, for the stations with a rotator: each pass
/// starts where the station's previous one left its rotator, the first at its
/// park. The rotator points at the apparent elevation.
fn rotator_plans(stations: &[CheckedStation], found: &[(usize, Pass)], tracks: &[Track]) -> Vec<Option<RotatorPlan>> {
    let mut walks: Vec<_> = stations.iter().map(|s| s.rotator.map(|r| r.walk())).collect();
    found
        .iter()
        .zip(tracks)
        .map(|((k, pass), track)| {
            let walk = walks[*k].as_mut()?;
            let refraction = stations[*k].horizon.refraction;
            let pointing: Vec<Pointing> =
                track.samples.iter().map(|s| Pointing::seen(s.time, &s.look, refraction)).collect();
            Some(walk.plan(&pointing, pass.max_elevation_deg))
        })
        .collect()
}

/// The routes of this resource.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(compute_passes))
}
