//! `POST /v1/passes` (passes over a station), `POST /v1/positions` (a whole
//! catalog at one time) and `POST /v1/catalog-passes` (a whole catalog's passes
//! over a station).

use axum::extract::State;
use axum::response::Response;
use geojson::{Feature, Geometry, GeometryValue, JsonObject};
use serde::{Deserialize, Serialize};
use serde_json::json;
use utoipa::ToSchema;
use utoipa_axum::{router::OpenApiRouter, routes};

use super::AppState;
use super::compute::{Encoded, Job, LazyFeatureCollection, LazySeq, Pool, compute};
use super::error::{ApiError, ApiJson, InputError};
use super::geometry::GeoJsonFeatureCollection;
use super::source::{
    EarthName, HasOrbitSource, ModelName, Observer, OpsmodeName, default_strict, elevation_mask, orbit_request,
    parse_time, time_or,
};
use crate::catalog::{Catalog, CatalogFailure, CatalogOptions};
use crate::config::Limits;
use crate::elements::{CatalogEntry, parse_catalog};
use crate::passes::{Pass, passes, search_samples, search_work};

fn default_duration() -> f64 {
    86_400.0
}

fn default_min_elevation() -> f64 {
    0.0
}

orbit_request! {
    /// A pass search.
    #[derive(Debug, Deserialize, ToSchema)]
    #[schema(example = json!({
        "tle": "ISS (ZARYA)\n1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577",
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
        #[serde(default = "default_duration")]
        #[schema(default = 86400.0, minimum = 0.0, maximum = 1209600.0)]
        pub duration_s: f64,
        /// Elevation mask, degrees in [0, 90].
        #[serde(default = "default_min_elevation")]
        #[schema(default = 0.0, minimum = 0.0, maximum = 90.0)]
        pub min_elevation_deg: f64,
        /// Earth model for the station's vertical.
        #[serde(default)]
        pub earth: EarthName,
    }
}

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
        request.observer.validate("/observer")?;
        elevation_mask(request.min_elevation_deg, "/min_elevation_deg")?;
        window_length(request.duration_s, job.limits().max_pass_days)?;
        let (set, propagator) = request.source().propagator(job)?;
        let start = time_or(request.start.as_deref(), "/start", set.epoch)?;
        let stop = start
            .checked_add_seconds(request.duration_s)
            .ok_or_else(|| ApiError::invalid(InputError::at("/duration_s", "too long")))?;
        job.admit(
            search_work(&set, &propagator, start, stop),
            search_samples(&set, request.duration_s) as u64 * SEARCH_SAMPLE_BYTES,
            "/duration_s",
            "ask for a shorter window, or one nearer the epoch",
        )?;
        let site = request.observer.site(request.earth.into());
        let found = passes(&set, &propagator, &site, start, stop, request.min_elevation_deg)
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

/// A whole catalog at one time.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({
    "tle": "ISS (ZARYA)\n1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577\nMERIDIAN 7\n1 40296U 14069A   23185.47041009 -.00000155  00000+0  00000+0 0  9995\n2 40296  63.6127 339.5984 7126346 273.6989  14.7283  2.00604662 63585",
    "time": "2023-07-05T00:00:00Z"
}))]
pub struct PositionsRequest {
    /// A catalog: any number of 2LE and 3LE sets, mixed (at most max_catalog_sets,
    /// 20000 by default).
    pub tle: String,
    /// The time, RFC 3339.
    pub time: String,
    /// The propagation model.
    #[serde(default)]
    pub model: ModelName,
    /// Strict column-exact parsing (see the other operations).
    #[serde(default = "default_strict")]
    #[schema(default = true)]
    pub strict: bool,
    /// SGP4 operation mode.
    #[serde(default)]
    pub opsmode: OpsmodeName,
    /// Earth model for the sub-satellite points.
    #[serde(default)]
    pub earth: EarthName,
}

/// Locate a whole catalog (Orbitron's 20 000 at once).
///
/// A GeoJSON FeatureCollection with one Point per satellite (properties: index,
/// name, norad_id, alt_km). Sets that fail — parse errors, decay, SGP4
/// divergence, a time too far from their epoch — are listed in the top-level
/// `errors` array with their index, line and reason; the rest are still answered.
#[utoipa::path(post, path = "/v1/positions", tag = "propagation", operation_id = "compute_positions",
    request_body = PositionsRequest,
    responses((status = 200, description = "The positions", content_type = "application/geo+json", body = GeoJsonFeatureCollection)))]
pub async fn compute_positions(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<PositionsRequest>,
) -> Result<Response, ApiError> {
    compute(&state, Pool::Catalog, move |job| {
        let time = parse_time(&request.time, "/time")?;
        let entries = catalog_entries(&request.tle, request.strict, job.limits())?;
        let options = catalog_options(job, request.model, request.opsmode);
        let catalog = Catalog::new(&entries, &options);
        job.admit(
            catalog.positions_work(time),
            catalog.len() as u64 * CATALOG_SET_BYTES,
            "/tle",
            "split the catalog, or ask for a time nearer its epochs",
        )?;
        let results = catalog.positions(time, request.earth.into()).map_err(|e| ApiError::propagation(&e, "/time"))?;
        super::metrics::propagations(results.len());
        let mut errors = Vec::new();
        let mut positions = Vec::with_capacity(results.len());
        for result in results {
            match result {
                Ok(position) => positions.push(position),
                Err(failure) => errors.push(json!(CatalogErrorDto::from(failure))),
            }
        }
        let mut foreign = JsonObject::new();
        foreign.insert("time".into(), json!(time.to_string()));
        foreign.insert("count".into(), json!(positions.len()));
        foreign.insert("errors".into(), serde_json::Value::Array(errors));
        let features = positions.into_iter().map(|p| {
            let mut properties = JsonObject::new();
            properties.insert("index".into(), json!(p.index));
            properties.insert("name".into(), json!(p.name));
            properties.insert("norad_id".into(), json!(p.norad_id));
            properties.insert("alt_km".into(), json!(p.subpoint.alt_km));
            Feature {
                geometry: Some(Geometry::new(GeometryValue::new_point([p.subpoint.lon_deg, p.subpoint.lat_deg]))),
                properties: Some(properties),
                ..Feature::default()
            }
        });
        Ok(Encoded::geojson(LazyFeatureCollection::new(features, foreign)))
    })
    .await
}

/// Checks a search window's length against its limit in days.
fn window_length(duration_s: f64, max_days: u64) -> Result<(), ApiError> {
    let max_s = max_days as f64 * 86_400.0;
    if (0.0..=max_s).contains(&duration_s) {
        return Ok(());
    }
    Err(ApiError::invalid(InputError::at(
        "/duration_s",
        format!("must be in [0, {max_s}] s ({max_days} days), found {duration_s}"),
    )))
}

/// What [`CatalogPassesResponse`] documents, written as its passes are.
#[derive(Serialize)]
#[serde(bound = "")]
struct CatalogPassesBody<I: Iterator<Item = CatalogPassDto>> {
    start: String,
    stop: String,
    min_elevation_deg: f64,
    passes: LazySeq<I>,
    errors: Vec<CatalogErrorDto>,
}

/// Working memory per sample of a pass search's grid, bytes: its offset, its
/// look and (for resonant orbits) the integrator state before it.
const SEARCH_SAMPLE_BYTES: u64 = 192;
/// Working memory per set of a catalog, bytes: its text, parsed set and propagator.
const CATALOG_SET_BYTES: u64 = 4 * 1024;
/// Working memory per pass found in a catalog, bytes.
const PASS_BYTES: u64 = 512;

fn catalog_options(job: &Job, model: ModelName, opsmode: OpsmodeName) -> CatalogOptions {
    CatalogOptions {
        model: model.into(),
        opsmode: opsmode.into(),
        max_days_from_epoch: job.limits().max_days_from_epoch as f64,
        cancel: job.cancel(),
    }
}

/// The sets of a catalog request, within the limit on their number.
fn catalog_entries(text: &str, strict: bool, limits: &Limits) -> Result<Vec<CatalogEntry>, ApiError> {
    let entries = parse_catalog(text, strict);
    let max = usize::try_from(limits.max_catalog_sets).unwrap_or(usize::MAX);
    if entries.len() > max {
        return Err(ApiError::invalid(InputError::at(
            "/tle",
            format!("{} element sets; the limit is {max}", entries.len()),
        )));
    }
    if entries.is_empty() {
        return Err(ApiError::invalid(InputError::at("/tle", "no element sets found")));
    }
    Ok(entries)
}

/// A set of a catalog that gave no answer.
#[derive(Debug, Serialize, ToSchema)]
pub struct CatalogErrorDto {
    /// 0-based index of the set in the catalog.
    pub index: usize,
    /// 1-based line of the set's first line in `tle`.
    pub line: usize,
    /// Why: the parse error, or the propagation error (decay, divergence, span).
    pub reason: String,
}

impl From<CatalogFailure> for CatalogErrorDto {
    fn from(failure: CatalogFailure) -> Self {
        Self { index: failure.index, line: failure.line, reason: failure.reason }
    }
}

/// A whole catalog's pass search over one station.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({
    "tle": "ISS (ZARYA)\n1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577\nMERIDIAN 7\n1 40296U 14069A   23185.47041009 -.00000155  00000+0  00000+0 0  9995\n2 40296  63.6127 339.5984 7126346 273.6989  14.7283  2.00604662 63585",
    "observer": {"lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10},
    "start": "2023-07-05T00:00:00Z", "duration_s": 86400, "min_elevation_deg": 10
}))]
pub struct CatalogPassesRequest {
    /// A catalog: any number of 2LE and 3LE sets, mixed (at most max_catalog_sets,
    /// 20000 by default).
    pub tle: String,
    /// The ground station.
    pub observer: Observer,
    /// Start of the window, RFC 3339.
    pub start: String,
    /// Length of the window, seconds, at most max_catalog_pass_days (1 day by default).
    #[serde(default = "default_duration")]
    #[schema(default = 86400.0, minimum = 0.0, maximum = 86400.0)]
    pub duration_s: f64,
    /// Elevation mask, degrees in [0, 90].
    #[serde(default = "default_min_elevation")]
    #[schema(default = 0.0, minimum = 0.0, maximum = 90.0)]
    pub min_elevation_deg: f64,
    /// The propagation model.
    #[serde(default)]
    pub model: ModelName,
    /// Strict column-exact parsing (see the other operations).
    #[serde(default = "default_strict")]
    #[schema(default = true)]
    pub strict: bool,
    /// SGP4 operation mode.
    #[serde(default)]
    pub opsmode: OpsmodeName,
    /// Earth model for the station's vertical.
    #[serde(default)]
    pub earth: EarthName,
}

/// One pass of one satellite of the catalog.
#[derive(Debug, Serialize, ToSchema)]
pub struct CatalogPassDto {
    /// 0-based index of the set in the catalog.
    pub index: usize,
    /// The satellite's name, if the set had one.
    pub name: Option<String>,
    /// NORAD catalog number.
    pub norad_id: u64,
    /// The pass.
    #[serde(flatten)]
    pub pass: PassDto,
}

/// Every pass of the catalog in the window.
#[derive(Debug, Serialize, ToSchema)]
pub struct CatalogPassesResponse {
    /// Window start.
    pub start: String,
    /// Window end.
    pub stop: String,
    /// The elevation mask, degrees.
    pub min_elevation_deg: f64,
    /// The passes of every satellite, by AOS (then by index).
    pub passes: Vec<CatalogPassDto>,
    /// The sets that gave no answer (parse errors, decay inside the window, a
    /// window too far from their epoch), by index.
    pub errors: Vec<CatalogErrorDto>,
}

/// Predict the passes of a whole catalog over a station.
///
/// The search of `/v1/passes` for every set, on all cores: the 8,109-object
/// catalog for a day takes about a second. The search grids of all the sets
/// together (each window divided by its set's search step, 1–300 s), with the
/// resonance integrator's walks out to the window, are bounded by max_work
/// before any search starts. Sets that fail are listed in `errors` with their
/// index, line and reason; the rest are still answered.
#[utoipa::path(post, path = "/v1/catalog-passes", tag = "propagation", operation_id = "compute_catalog_passes",
    request_body = CatalogPassesRequest,
    responses((status = 200, description = "The passes", body = CatalogPassesResponse)))]
pub async fn compute_catalog_passes(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<CatalogPassesRequest>,
) -> Result<Response, ApiError> {
    compute(&state, Pool::Catalog, move |job| {
        request.observer.validate("/observer")?;
        elevation_mask(request.min_elevation_deg, "/min_elevation_deg")?;
        window_length(request.duration_s, job.limits().max_catalog_pass_days)?;
        let start = parse_time(&request.start, "/start")?;
        let stop = start
            .checked_add_seconds(request.duration_s)
            .ok_or_else(|| ApiError::invalid(InputError::at("/duration_s", "too long")))?;
        let entries = catalog_entries(&request.tle, request.strict, job.limits())?;
        let options = catalog_options(job, request.model, request.opsmode);
        let catalog = Catalog::new(&entries, &options);
        job.admit(
            catalog.passes_work(start, stop),
            catalog.len() as u64 * CATALOG_SET_BYTES + catalog.passes_bound(start, stop) * PASS_BYTES,
            "/tle",
            "shorten the window, split the catalog, or drop the sets far from their epochs",
        )?;
        let site = request.observer.site(request.earth.into());
        let mut found = Vec::new();
        let mut errors = Vec::new();
        let results = catalog
            .passes(&site, start, stop, request.min_elevation_deg)
            .map_err(|e| ApiError::propagation(&e, "/start"))?;
        for result in results {
            match result {
                Ok(satellite) => found.extend(satellite.passes.iter().map(|pass| {
                    (pass.aos, satellite.index, satellite.name.clone(), satellite.norad_id, PassDto::from(pass))
                })),
                Err(failure) => errors.push(CatalogErrorDto::from(failure)),
            }
        }
        found.sort_by_key(|&(aos, index, ..)| (aos, index));
        let passes =
            found.into_iter().map(|(_, index, name, norad_id, pass)| CatalogPassDto { index, name, norad_id, pass });
        Ok(Encoded::json(CatalogPassesBody {
            start: start.to_string(),
            stop: stop.to_string(),
            min_elevation_deg: request.min_elevation_deg,
            passes: LazySeq::new(passes),
            errors,
        }))
    })
    .await
}

/// The routes of these resources.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new()
        .routes(routes!(compute_passes))
        .routes(routes!(compute_positions))
        .routes(routes!(compute_catalog_passes))
}
