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
use crate::api::request::format::{Format, now, offered_formats};
use crate::api::request::radio::{DopplerDto, check_frequency};
use crate::api::request::source::{EarthName, HasOrbitSource, ISS_2023, Observer, Window, orbit_request};
use crate::api::request::stations::{CheckedStation, Station, check_stations};
use crate::api::runtime::compute::{Encoded, Pool, compute};
use crate::catalog::CatalogFailure;
use crate::config::Limits;
use crate::formats::csv::{self, PassColumns, PassRecord};
use crate::formats::ics;
use crate::light::sky::SunTrack;
use crate::passes::{
    Lighting, MIN_TRACK_STEP_S, Pass, Track, Visibility, VisibilityType, VisibleWindow, search_samples, track,
    track_sample_count, track_work, visible_passes, visible_search_work,
};
use crate::time::Instant;
use crate::work::Work;

orbit_request! {
    /// A pass search.
    #[derive(Debug, Deserialize, ToSchema)]
    #[schema(example = json!({
        "tle": ISS_2023,
        "observer": {"lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10},
        "start": "2023-07-05T00:00:00Z", "duration_s": 86400, "min_elevation_deg": 10,
        "max_sun_elevation_deg": -6, "visible_only": false, "standard_magnitude": -1.8
    }))]
    pub struct PassesRequest {
        /// The ground station; or `observers` for several (exactly one of the two).
        #[serde(default)]
        pub observer: Option<Observer>,
        /// Several ground stations instead of `observer`, each with a unique
        /// `id` and optionally its own `min_elevation_deg`; at most
        /// max_stations (64 by default). The answer lists the passes of them
        /// all by AOS, each with its `station_id`, as separate single-station
        /// requests would give them.
        #[serde(default, deserialize_with = "crate::api::http::body::stations")]
        #[schema(min_items = 1)]
        pub observers: Option<Vec<Station>>,
        /// Start of the window (RFC 3339); the element set's epoch when absent.
        #[serde(default)]
        pub start: Option<String>,
        /// Length of the window, seconds, at most max_pass_days (14 days by default).
        #[serde(default = "crate::api::request::source::default_duration")]
        #[schema(default = 86400.0, minimum = 0.0, maximum = 1209600.0)]
        pub duration_s: f64,
        /// Elevation mask, degrees in [0, 90].
        #[serde(default = "crate::api::request::source::default_min_elevation")]
        #[schema(default = 0.0, minimum = 0.0, maximum = 90.0)]
        pub min_elevation_deg: f64,
        /// Earth model for the station's vertical.
        #[serde(default)]
        pub earth: EarthName,
        /// The highest observer's Sun elevation at which a pass counts as
        /// visible, degrees in [−90, 90]; −6 is the end of civil twilight.
        #[serde(default = "default_max_sun_elevation")]
        #[schema(default = -6.0, minimum = -90.0, maximum = 90.0)]
        pub max_sun_elevation_deg: f64,
        /// Return only the passes whose visibility type is "visible".
        #[serde(default)]
        #[schema(default = false)]
        pub visible_only: bool,
        /// The satellite's standard magnitude (at 1,000 km and 90° phase angle,
        /// as Heavens-Above and McCants' lists give it), in [−30, 30]; when
        /// given, each visible window has its brightest magnitude.
        #[serde(default)]
        #[schema(minimum = -30.0, maximum = 30.0, example = -1.8)]
        pub standard_magnitude: Option<f64>,
        /// The step of each pass's tracking table (`track`), seconds, at least
        /// 0.1: samples from AOS to LOS at this step, both included (the last
        /// interval the shorter). The tables' samples together count against
        /// max_samples (100,000 by default): past it, a 422 asks for a longer
        /// step or a shorter window.
        #[serde(default)]
        #[schema(minimum = 0.1, example = 10.0)]
        pub track_step_s: Option<f64>,
        /// With `track_step_s`: the link's nominal frequency, Hz, in (0, 1e12];
        /// every track sample then gets doppler_factor = 1 − ṙ/c,
        /// doppler_shift_hz = −f·ṙ/c, received_frequency_hz = f + shift (a
        /// downlink transmitted at f) and uplink_frequency_hz = f / (1 − ṙ/c)
        /// (what to transmit for the satellite to hear f), with ṙ =
        /// range_rate_km_s (the station's rotating frame, positive receding)
        /// and c = 299792.458 km/s. An approaching satellite (ṙ < 0) is
        /// received higher than it transmits, and is sent to lower.
        #[serde(default)]
        #[schema(exclusive_minimum = 0.0, maximum = 1e12, example = 437.025e6)]
        pub frequency_hz: Option<f64>,
        /// The encoding of the answer: `json` (the default) or another of
        /// the formats this endpoint offers.
        #[serde(default)]
        pub format: PassesFormat,
    }
}

offered_formats! {
    /// The encodings of a pass schedule (`/v1/passes` and `/v1/catalog-passes`).
    pub enum PassesFormat {
        /// CSV (RFC 4180), one record per pass, the units in the header's names.
        Csv = "csv",
        /// iCalendar (RFC 5545), one event per pass from AOS to LOS.
        Ics = "ics",
    }
}

/// The default Sun limit of a visible pass: civil twilight's end.
pub(crate) fn default_max_sun_elevation() -> f64 {
    -6.0
}

/// The bound on `standard_magnitude`: far beyond any satellite's (the ISS is
/// −1.8, the faintest catalogued a dozen or so), but finite.
const STANDARD_MAGNITUDE_LIMIT: f64 = 30.0;

/// Checks a pass request's `max_sun_elevation_deg` and `standard_magnitude`.
///
/// # Errors
/// 422 naming the field.
pub(crate) fn check_lighting(max_sun_elevation_deg: f64, standard_magnitude: Option<f64>) -> Result<(), ApiError> {
    if !(-90.0..=90.0).contains(&max_sun_elevation_deg) {
        return Err(ApiError::invalid(InputError::at(
            "/max_sun_elevation_deg",
            format!("must be in [-90, 90] degrees, found {max_sun_elevation_deg}"),
        )));
    }
    let limit = STANDARD_MAGNITUDE_LIMIT;
    match standard_magnitude {
        Some(m) if !(-limit..=limit).contains(&m) => Err(ApiError::invalid(InputError::at(
            "/standard_magnitude",
            format!("must be in [-{limit}, {limit}], found {m}"),
        ))),
        _ => Ok(()),
    }
}

/// A [`PassesRequest`] whose fields are checked.
struct CheckedPasses {
    stations: Vec<CheckedStation>,
    window: Window,
}

impl PassesRequest {
    /// Checks the stations, the masks, the window against `limits`, and the
    /// track's step and frequency.
    fn check(&self, limits: &Limits) -> Result<CheckedPasses, ApiError> {
        let stations = check_stations(
            self.observer.as_ref(),
            self.observers.as_deref(),
            self.earth,
            self.min_elevation_deg,
            limits.max_stations,
        )?;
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
        Ok(CheckedPasses { stations, window })
    }
}

impl PassesRequest {
    /// The request's lighting, with the Sun over the window.
    fn lighting<'a>(&self, sun: &'a SunTrack) -> Lighting<'a> {
        Lighting {
            sun,
            max_sun_elevation_deg: self.max_sun_elevation_deg,
            standard_magnitude: self.standard_magnitude,
            visible_only: self.visible_only,
        }
    }
}

/// Working memory per sample of a pass search's grid, bytes: its offset, its
/// look and (for resonant orbits) the integrator state before it.
const SEARCH_SAMPLE_BYTES: u64 = 192;
/// Working memory per track sample, bytes: the sample, and its answer with
/// the time as text.
const TRACK_SAMPLE_BYTES: u64 = 256;

/// One sample of a pass's tracking table.
#[derive(Debug, Serialize, ToSchema)]
pub struct TrackSampleDto {
    /// The time, RFC 3339 UTC: the first is the pass's `aos` and the last its
    /// `los`, the same text. Times on the 0.1 ms grid have four decimals of a
    /// second, as pass times; others all the digits they need.
    #[schema(format = DateTime)]
    pub time: String,
    /// Azimuth from north through east, degrees in [0, 360).
    pub azimuth_deg: f64,
    /// Elevation above the local horizontal, degrees.
    pub elevation_deg: f64,
    /// Distance, km.
    pub range_km: f64,
    /// Rate of change of the distance, km/s (positive receding).
    pub range_rate_km_s: f64,
    /// With `frequency_hz`: the Doppler of the link.
    #[serde(flatten)]
    pub doppler: DopplerDto,
}

/// One pass.
#[derive(Debug, Serialize, ToSchema)]
pub struct PassDto {
    /// With `observers`: the `id` of the station the pass is over.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub station_id: Option<String>,
    /// Acquisition of signal (elevation rising through the mask), RFC 3339 to
    /// 0.1 ms (four decimals of a second), as are `tca` and `los`; the window
    /// start for a pass in progress then.
    #[schema(format = DateTime)]
    pub aos: String,
    /// Time of the greatest elevation.
    #[schema(format = DateTime)]
    pub tca: String,
    /// Loss of signal (elevation falling through the mask); the window end for a
    /// pass still in progress then.
    #[schema(format = DateTime)]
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
    /// How it can be seen by eye (every pass of `/v1/passes` and
    /// `/v1/catalog-passes` has it).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(required = true, nullable = false)]
    pub visibility: Option<VisibilityDto>,
    /// With `track_step_s`: the largest |dA/dt| of the azimuth A over the pass,
    /// degrees per second. It is analytic, (n·ė − e·ṅ)/(e² + n²) from the line
    /// of sight's east and north components and their rates, and its maximum is
    /// refined between samples (Brent's search around the fastest sample and
    /// around TCA, to 1e-3 s), so it does not depend on the step. It grows
    /// without bound as a pass nears the zenith: an az-el rotator slewing
    /// slower than this loses the satellite there.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_azimuth_rate_deg_s: Option<f64>,
    /// With `track_step_s`: the tracking table, from `aos` to `los` at the
    /// step, both ends included (the last interval the shorter).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub track: Option<Vec<TrackSampleDto>>,
}

impl PassDto {
    /// The pass with its tracking table, the Doppler at `frequency_hz` on each sample.
    fn with_track(mut self, table: &Track, frequency_hz: Option<f64>) -> Self {
        self.max_azimuth_rate_deg_s = Some(table.max_azimuth_rate_deg_s);
        let sample = |s: &crate::passes::TrackSample| TrackSampleDto {
            // As the pass's own times where the instant allows, so that the
            // ends read as `aos` and `los` do.
            time: if s.time == s.time.rounded_to_tenth_millis() {
                s.time.to_rfc3339_tenth_millis()
            } else {
                s.time.to_string()
            },
            azimuth_deg: s.look.azimuth_deg,
            elevation_deg: s.look.elevation_deg,
            range_km: s.look.range_km,
            range_rate_km_s: s.look.range_rate_km_s,
            doppler: DopplerDto::new(frequency_hz, s.look.range_rate_km_s),
        };
        self.track = Some(table.samples.iter().map(sample).collect());
        self
    }
}

/// How a pass can be seen by eye (Heavens-Above's convention): above the
/// mask, lit (the sunlit fraction of the Sun's disc, as the satellite sees it,
/// at least 0.5) and the observer's Sun at or below `max_sun_elevation_deg`.
#[derive(Debug, Serialize, ToSchema)]
pub struct VisibilityDto {
    /// "visible": at least one window; "daylight": the observer's Sun is above
    /// the limit throughout; "eclipsed": the satellite is in shadow throughout
    /// the part of the pass the Sun allows.
    #[serde(rename = "type")]
    pub kind: VisibilityTypeDto,
    /// The observer's Sun elevation (topocentric, geometric, no refraction) at
    /// AOS, TCA and LOS, degrees.
    pub sun_elevation_deg: SunElevationsDto,
    /// The maximal intervals in which the satellite can be seen, in time order.
    pub windows: Vec<VisibleWindowDto>,
    /// The first time inside the pass the sunlit fraction falls through 0.5
    /// (Heavens-Above's "enters shadow", a few seconds before the umbra);
    /// null when none.
    #[schema(format = DateTime)]
    pub shadow_entry: Option<String>,
    /// The first time inside the pass the sunlit fraction rises through 0.5; null when none.
    #[schema(format = DateTime)]
    pub shadow_exit: Option<String>,
}

/// The visibility type of a pass.
#[derive(Debug, Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum VisibilityTypeDto {
    /// At least one window.
    Visible,
    /// The observer's Sun too high throughout.
    Daylight,
    /// In shadow throughout the part the Sun allows.
    Eclipsed,
}

/// The observer's Sun elevation at the three times of a pass, degrees.
#[derive(Debug, Serialize, ToSchema)]
pub struct SunElevationsDto {
    /// At AOS.
    pub aos: f64,
    /// At TCA.
    pub tca: f64,
    /// At LOS.
    pub los: f64,
}

/// A maximal interval of a pass in which the satellite can be seen; times
/// RFC 3339 to 0.1 ms, ends found to 0.01 s.
#[derive(Debug, Serialize, ToSchema)]
pub struct VisibleWindowDto {
    /// Its start.
    #[schema(format = DateTime)]
    pub start: String,
    /// The highest point inside it (TCA only when TCA is inside).
    #[schema(format = DateTime)]
    pub highest: String,
    /// Its end.
    #[schema(format = DateTime)]
    pub end: String,
    /// Elevation at the start, degrees.
    pub start_elevation_deg: f64,
    /// Elevation at the highest point, degrees.
    pub highest_elevation_deg: f64,
    /// Elevation at the end, degrees.
    pub end_elevation_deg: f64,
    /// Azimuth at the start, degrees from north through east.
    pub start_azimuth_deg: f64,
    /// Azimuth at the highest point, degrees.
    pub highest_azimuth_deg: f64,
    /// Azimuth at the end, degrees.
    pub end_azimuth_deg: f64,
    /// The least (brightest) visual magnitude inside the window; null without
    /// a `standard_magnitude`.
    pub brightest_magnitude: Option<f64>,
}

impl From<&VisibleWindow> for VisibleWindowDto {
    fn from(w: &VisibleWindow) -> Self {
        Self {
            start: w.start.to_rfc3339_tenth_millis(),
            highest: w.highest.to_rfc3339_tenth_millis(),
            end: w.end.to_rfc3339_tenth_millis(),
            start_elevation_deg: w.start_elevation_deg,
            highest_elevation_deg: w.highest_elevation_deg,
            end_elevation_deg: w.end_elevation_deg,
            start_azimuth_deg: w.start_azimuth_deg,
            highest_azimuth_deg: w.highest_azimuth_deg,
            end_azimuth_deg: w.end_azimuth_deg,
            brightest_magnitude: w.brightest_magnitude,
        }
    }
}

impl From<&Visibility> for VisibilityDto {
    fn from(v: &Visibility) -> Self {
        Self {
            kind: match v.kind {
                VisibilityType::Visible => VisibilityTypeDto::Visible,
                VisibilityType::Daylight => VisibilityTypeDto::Daylight,
                VisibilityType::Eclipsed => VisibilityTypeDto::Eclipsed,
            },
            sun_elevation_deg: SunElevationsDto {
                aos: v.sun_elevation_aos_deg,
                tca: v.sun_elevation_tca_deg,
                los: v.sun_elevation_los_deg,
            },
            windows: v.windows.iter().map(VisibleWindowDto::from).collect(),
            shadow_entry: v.shadow_entry.map(Instant::to_rfc3339_tenth_millis),
            shadow_exit: v.shadow_exit.map(Instant::to_rfc3339_tenth_millis),
        }
    }
}

impl From<&Pass> for PassDto {
    fn from(p: &Pass) -> Self {
        Self {
            station_id: None,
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
            visibility: p.visibility.as_ref().map(VisibilityDto::from),
            max_azimuth_rate_deg_s: None,
            track: None,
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
    #[schema(format = DateTime)]
    pub start: String,
    /// Window end.
    #[schema(format = DateTime)]
    pub stop: String,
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
/// too, the Doppler on every sample (approaching, ṙ < 0: received higher).
#[utoipa::path(post, path = "/v1/passes", tag = "propagation", operation_id = "compute_passes",
    request_body = PassesRequest,
    responses((status = 200, description = "The passes, in the `format` asked for",
        headers(("Content-Disposition" = String, description = "With a format other than json: `attachment; filename=\"passes-NORAD.csv\"` (or `.ics`)")),
        content(
            (PassesResponse = "application/json"),
            (String = "text/csv", example = json!(crate::api::request::format::PASSES_CSV_EXAMPLE)),
            (String = "text/calendar", example = json!(crate::api::request::format::PASSES_ICS_EXAMPLE)),
        ))))]
pub async fn compute_passes(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<PassesRequest>,
) -> Result<Response, ApiError> {
    compute(&state, Pool::Own, move |job| {
        let checked = request.check(job.limits())?;
        let (set, propagator) = request.source().propagator(job)?;
        let (start, stop) = checked.window.bounds(set.epoch)?;
        let stations = &checked.stations;
        // Each station has its own search.
        let search: Work = stations.iter().map(|_| visible_search_work(&set, &propagator, start, stop)).sum();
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
        let lighting = request.lighting(&sun);
        let mut found: Vec<(usize, Pass)> = Vec::new();
        for (k, station) in stations.iter().enumerate() {
            let passes =
                visible_passes(&set, &propagator, &station.site, start, stop, station.min_elevation_deg, &lighting)
                    .map_err(|e| ApiError::propagation(&e, "/start"))?;
            found.extend(passes.into_iter().map(|pass| (k, pass)));
        }
        // Stable: a tie keeps the stations' order.
        found.sort_by_key(|(_, pass)| pass.aos);
        let tracks = match request.track_step_s {
            Some(step_s) => Some(tracks(job, &propagator, stations, &found, step_s)?),
            None => None,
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
        let passes = found
            .iter()
            .enumerate()
            .map(|(i, (k, pass))| {
                let dto = PassDto { station_id: stations[*k].id.clone(), ..PassDto::from(pass) };
                match &tracks {
                    Some(tracks) => dto.with_track(&tracks[i], request.frequency_hz),
                    None => dto,
                }
            })
            .collect();
        Ok(Encoded::json(PassesResponse {
            name: set.name().map(str::to_owned),
            norad_id: set.norad_id(),
            start: start.to_string(),
            stop: stop.to_string(),
            min_elevation_deg: request.min_elevation_deg,
            passes,
        }))
    })
    .await
}

/// A pass schedule in a format other than JSON, saved as `stem`: the passes
/// `records`, then in CSV (a catalog's) the sets that failed; a calendar has
/// no place for them. (The handlers answer `json` themselves, with their own
/// shapes; it never comes here.)
pub(crate) fn pass_schedule(
    format: PassesFormat,
    stem: &str,
    columns: PassColumns,
    observer: Option<&Observer>,
    records: impl Iterator<Item = PassRecord> + Send + 'static,
    failures: Vec<CatalogFailure>,
) -> Encoded {
    match format {
        PassesFormat::Ics => {
            // The single observer has no id: its place names it.
            let station = observer.map(|o| format!("{},{}", o.lat_deg, o.lon_deg)).unwrap_or_default();
            Encoded::file(Format::Ics, stem, move |out| ics::passes(out, now(), &station, records))
        }
        PassesFormat::Json | PassesFormat::Csv => {
            Encoded::file(Format::Csv, stem, move |out| csv::passes(out, columns, records, &failures))
        }
    }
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

/// The routes of this resource.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(compute_passes))
}
