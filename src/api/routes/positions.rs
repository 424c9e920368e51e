//! `POST /v1/positions` (a whole catalog at one time) and
//! `POST /v1/catalog-passes` (a whole catalog's passes over a station).

use std::io::Write;

use axum::extract::State;
use axum::response::Response;
use geojson::JsonObject;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::json;
use utoipa::ToSchema;
use utoipa_axum::{router::OpenApiRouter, routes};

use crate::api::AppState;
use crate::api::http::body::ApiJson;
use crate::api::http::geojson::{FeatureCollectionType, FeatureType, Point, PointType};
use crate::api::http::problem::{ApiError, InputError};
use crate::api::request::format::{Format, file_stamp, offered_formats};
use crate::api::request::radio::{DopplerDto, check_frequency};
use crate::api::request::source::{
    EarthName, HasCatalogSource, ISS_2023, MERIDIAN_7_2023, Observer, Window, catalog_request, parse_time,
};
use crate::api::request::stations::{CheckedStation, Station, check_stations};
use crate::api::routes::ephemeris::IlluminationName;
use crate::api::routes::passes::{PassDto, PassesFormat, check_lighting, pass_schedule};
use crate::api::runtime::compute::{Encoded, LazySeq, Pool, compute};
use crate::cancel::Cancel;
use crate::catalog::{Catalog, CatalogFailure, CatalogPosition, Overhead};
use crate::config::Limits;
use crate::doppler::Doppler;
use crate::elements::CatalogEntry;
use crate::formats::csv::{self, PassColumns, PassRecord, PositionColumns, PositionRecord};
use crate::formats::kml::{self, Mark};
use crate::formats::{illumination_name, push_f64};
use crate::frames::{Geodetic, Site};
use crate::light::shadow::Illumination;
use crate::light::sky::SunTrack;
use crate::passes::Lighting;
use crate::time::Instant;

/// Working memory per set of a catalog, bytes: its text, parsed set and propagator.
const CATALOG_SET_BYTES: u64 = 4 * 1024;
/// Working memory per pass found in a catalog, bytes: a pass with its
/// visibility and a window or two takes about 350, and the bound it multiplies
/// ([`Catalog::passes_bound`]) is 2.8 times the passes a day really has.
const PASS_BYTES: u64 = 512;

catalog_request! {
    /// A whole catalog at one time, and optionally what a station sees of it.
    #[derive(Debug, Deserialize, ToSchema)]
    #[schema(example = json!({
        "tle": format!("{ISS_2023}\n{MERIDIAN_7_2023}"),
        "time": "2023-07-05T00:00:00Z"
    }))]
    pub struct PositionsRequest {
        /// The time, RFC 3339.
        pub time: String,
        /// Earth model for the sub-satellite points (and the station's vertical).
        #[serde(default)]
        pub earth: EarthName,
        /// A ground station: every feature then has its look angles and
        /// illumination, and the features come highest first.
        #[serde(default)]
        pub observer: Option<Observer>,
        /// With `observer`: keep only the satellites at or above this
        /// elevation, degrees in [−90, 90] (a station aloft sees below its
        /// horizontal plane).
        #[serde(default)]
        #[schema(minimum = -90.0, maximum = 90.0, example = 10.0)]
        pub min_elevation_deg: Option<f64>,
        /// With `observer`: the satellites' transmit frequency, Hz in (0, 1e12];
        /// every feature then has the Doppler of that link.
        #[serde(default)]
        #[schema(exclusive_minimum = 0.0, maximum = 1e12, example = 437.8e6)]
        pub frequency_hz: Option<f64>,
        /// The encoding of the answer: `json` (the default) or another of
        /// the formats this endpoint offers.
        #[serde(default)]
        pub format: PositionsFormat,
    }
}

offered_formats! {
    /// The encodings of a catalog's positions (JSON is GeoJSON here).
    pub enum PositionsFormat {
        /// CSV (RFC 4180), one record per satellite, the units in the header's names.
        Csv = "csv",
        /// KML: a placemark per satellite, at its height, for Google Earth.
        Kml = "kml",
    }
}

/// A [`PositionsRequest`] whose fields are checked.
struct CheckedPositions {
    time: Instant,
    site: Option<Site>,
}

impl PositionsRequest {
    /// Checks the time, the observer and the mask: the fields the catalog's own
    /// parse does not check.
    fn check(&self) -> Result<CheckedPositions, ApiError> {
        let time = parse_time(&self.time, "/time")?;
        let site = match &self.observer {
            Some(observer) => {
                observer.validate("/observer")?;
                Some(observer.site(self.earth.into()))
            }
            None => None,
        };
        if let Some(mask) = self.min_elevation_deg {
            let pointer = "/min_elevation_deg";
            if site.is_none() {
                return Err(ApiError::invalid(InputError::at(
                    pointer,
                    "an elevation mask needs an observer: give observer {lat_deg, lon_deg, alt_m}, or drop min_elevation_deg",
                )));
            }
            if !(-90.0..=90.0).contains(&mask) {
                return Err(ApiError::invalid(InputError::at(
                    pointer,
                    format!("must be in [-90, 90] degrees, found {mask}"),
                )));
            }
        }
        check_frequency(self.frequency_hz, site.is_some())?;
        Ok(CheckedPositions { time, site })
    }
}

/// A set of a catalog that gave no answer.
#[derive(Debug, Serialize, ToSchema)]
pub struct CatalogErrorDto {
    /// 0-based index of the set in the catalog.
    pub index: usize,
    /// 1-based line of the set's first line in `tle` or in `omm` text (absent
    /// for a record of a JSON array).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub line: Option<usize>,
    /// Why: the parse error, or the propagation error (decay, divergence, span).
    pub reason: String,
}

impl From<CatalogFailure> for CatalogErrorDto {
    fn from(failure: CatalogFailure) -> Self {
        Self { index: failure.index, line: failure.line, reason: failure.reason }
    }
}

/// Locate a whole catalog (Orbitron's 20 000 at once), or see what is above a
/// station (N2YO's "above").
///
/// A GeoJSON FeatureCollection with one Point per satellite (properties: index,
/// name, norad_id, alt_km). Sets that fail — parse errors, decay, SGP4
/// divergence, a time too far from their epoch — are listed in the top-level
/// `errors` array with their index, line and reason; the rest are still answered.
///
/// With an `observer`, every feature also has azimuth_deg (from north through
/// east, [0, 360)), elevation_deg, range_km, range_rate_km_s (in the station's
/// rotating frame, positive receding), sunlit_fraction and illumination
/// ("sunlit", "penumbra" or "umbra", under the Sun of `time`), and the features
/// come by elevation, highest first (ties by index). With `min_elevation_deg`
/// only the satellites at or above it are kept. With `frequency_hz` too, every
/// feature has doppler_factor (1 − ṙ/c), doppler_shift_hz (−f·ṙ/c),
/// received_frequency_hz (f + shift: higher while approaching, ṙ < 0) and
/// uplink_frequency_hz (f / (1 − ṙ/c): what to transmit so the satellite hears f).
#[utoipa::path(post, path = "/v1/positions", tag = "propagation", operation_id = "compute_positions",
    request_body = PositionsRequest,
    responses((status = 200, description = "The positions, in the `format` asked for",
        headers(("Content-Disposition" = String, description = "With a format other than json: `attachment; filename=\"positions-TIME.csv\"` (or `.kml`)")),
        content(
            (PositionsResponse = "application/geo+json"),
            (String = "text/csv", example = json!(crate::api::request::format::POSITIONS_CSV_EXAMPLE)),
            (String = "application/vnd.google-earth.kml+xml", example = json!(crate::api::http::examples::positions_kml())),
        ))))]
pub async fn compute_positions(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<PositionsRequest>,
) -> Result<Response, ApiError> {
    compute(&state, Pool::Catalog, move |job| {
        let CheckedPositions { time, site } = request.check()?;
        let source = request.catalog_source();
        let entries = source.entries(job)?;
        let options = source.options(job);
        let catalog = Catalog::new(&entries, &options);
        // The JSON answer is held whole (features_json); the others stream.
        let answer_bytes = match request.format {
            PositionsFormat::Json => features_json_bytes(&entries),
            PositionsFormat::Csv | PositionsFormat::Kml => 0,
        };
        job.admit(
            catalog.positions_work(time),
            catalog.len() as u64 * CATALOG_SET_BYTES + answer_bytes,
            source.pointer(),
            "split the catalog, or ask for a time nearer its epochs",
        )?;
        let earth = request.earth.into();
        let found = match site {
            None => {
                let results = catalog.positions(time, earth).map_err(|e| ApiError::propagation(&e, "/time"))?;
                crate::api::http::metrics::propagations(results.len());
                Found::Positions(results)
            }
            Some(site) => {
                let overhead = catalog
                    .overhead(time, earth, &site, request.min_elevation_deg)
                    .map_err(|e| ApiError::propagation(&e, "/time"))?;
                crate::api::http::metrics::propagations(catalog.len());
                Found::Overhead(overhead)
            }
        };
        let errors = found.failures();
        if request.format == PositionsFormat::Csv {
            let columns = PositionColumns { observer: site.is_some(), frequency_hz: request.frequency_hz };
            let stem = format!("positions-{}", file_stamp(time));
            return Ok(Encoded::file(Format::Csv, &stem, move |out| {
                csv::positions(out, columns, found.records(), &errors)
            }));
        }
        let count = found.records().count();
        let frequency_hz = request.frequency_hz;
        let mut foreign = JsonObject::new();
        foreign.insert("time".into(), json!(time.to_string()));
        foreign.insert("count".into(), json!(count));
        foreign.insert("errors".into(), json!(errors.into_iter().map(CatalogErrorDto::from).collect::<Vec<_>>()));
        if request.format == PositionsFormat::Kml {
            return Ok(Encoded::file(Format::Kml, &format!("positions-{}", file_stamp(time)), move |out| {
                let marks = found.records().map(|record| PositionFeature::new(record, frequency_hz).mark());
                kml::positions(out, &format!("positions at {time}"), time, &foreign, marks)
            }));
        }
        let pieces = features_json(found.places(), |place| found.record(place), frequency_hz, &job.cancel());
        Ok(Encoded::geojson_written(move |out| write_positions(out, &pieces, &foreign)))
    })
    .await
}

/// What a positions request found, read where the library left it: every
/// set's position or failure in catalog order, or what a station sees of the
/// catalog, highest first.
enum Found {
    Positions(Vec<Result<CatalogPosition, CatalogFailure>>),
    Overhead(Overhead),
}

impl Found {
    /// How many places [`Found::record`] reads.
    fn places(&self) -> usize {
        match self {
            Found::Positions(results) => results.len(),
            Found::Overhead(overhead) => overhead.len(),
        }
    }

    /// The record at `place` (a set's index, or a sighting's rank), if it
    /// has one: a set that failed has none.
    fn record(&self, place: usize) -> Option<PositionRecord<'_>> {
        match self {
            Found::Positions(results) => results.get(place)?.as_ref().ok().map(PositionRecord::Position),
            Found::Overhead(overhead) => overhead.get(place).map(PositionRecord::Sighting),
        }
    }

    /// The records, in the order of the answer.
    fn records(&self) -> impl Iterator<Item = PositionRecord<'_>> {
        (0..self.places()).filter_map(|place| self.record(place))
    }

    /// The sets that failed, in catalog order.
    fn failures(&self) -> Vec<CatalogFailure> {
        match self {
            Found::Positions(results) => results.iter().filter_map(|result| result.as_ref().err()).cloned().collect(),
            Found::Overhead(overhead) => overhead.failures().cloned().collect(),
        }
    }
}

/// Where a catalog is: an RFC 7946 FeatureCollection of one [`PositionFeature`]
/// per satellite answered, with the time, the count and the sets that failed.
#[derive(ToSchema)]
pub struct PositionsResponse {
    /// Always "FeatureCollection".
    pub r#type: FeatureCollectionType,
    /// One Point per satellite answered (with an observer: highest first).
    pub features: Vec<PositionFeature>,
    /// The time of every position, RFC 3339.
    #[schema(format = DateTime)]
    pub time: String,
    /// How many features there are.
    pub count: u64,
    /// The sets that failed, by index.
    pub errors: Vec<CatalogErrorDto>,
}

// Written as it is, with no JSON map of its own: a map per feature cost more
// than the whole catalog's propagation.
/// One satellite of a catalog at the subpoint where it is.
#[derive(Serialize, ToSchema)]
pub struct PositionFeature {
    /// Always "Feature".
    pub r#type: FeatureType,
    /// The sub-satellite point.
    pub geometry: Point,
    /// Which satellite, its height, and what the observer sees of it.
    pub properties: PositionProperties,
}

/// The properties of a [`PositionFeature`]; the look angles, illumination and
/// Doppler are there with an `observer` (the Doppler with `frequency_hz`).
#[derive(Serialize, ToSchema)]
pub struct PositionProperties {
    /// The set's index in the catalog, from 0.
    pub index: u64,
    /// The element set's name, if it has one.
    #[schema(required = true)]
    pub name: Option<String>,
    /// The NORAD catalog number.
    pub norad_id: u64,
    /// Height above the Earth model, km.
    pub alt_km: f64,
    /// From north through east, degrees in [0, 360).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub azimuth_deg: Option<f64>,
    /// Above the station's horizontal plane, degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub elevation_deg: Option<f64>,
    /// From the station, km.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub range_km: Option<f64>,
    /// In the station's rotating frame, km/s, positive receding.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub range_rate_km_s: Option<f64>,
    /// The visible part of the solar disc, [0, 1].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sunlit_fraction: Option<f64>,
    /// The illumination state under the Sun of `time`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub illumination: Option<IlluminationName>,
    /// The Doppler of a link at `frequency_hz`.
    #[serde(flatten)]
    pub doppler: DopplerDto,
}

impl PositionFeature {
    /// The feature of a satellite where it is, or as a station sees it, with
    /// the Doppler of a link at `frequency_hz`.
    fn new(record: PositionRecord<'_>, frequency_hz: Option<f64>) -> Self {
        let (position, seen) = record.parts();
        let look = seen.map(|s| s.look);
        let Geodetic { lat_deg, lon_deg, alt_km } = position.subpoint;
        Self {
            r#type: FeatureType::Feature,
            geometry: Point { r#type: PointType::Point, coordinates: [lon_deg, lat_deg] },
            properties: PositionProperties {
                index: position.index as u64,
                name: position.name.clone(),
                norad_id: position.norad_id,
                alt_km,
                azimuth_deg: look.map(|l| l.azimuth_deg),
                elevation_deg: look.map(|l| l.elevation_deg),
                range_km: look.map(|l| l.range_km),
                range_rate_km_s: look.map(|l| l.range_rate_km_s),
                sunlit_fraction: seen.map(|s| s.sunlit_fraction),
                illumination: seen.map(|s| Illumination::of(s.sunlit_fraction).into()),
                doppler: look.map(|l| DopplerDto::new(frequency_hz, l.range_rate_km_s)).unwrap_or_default(),
            },
        }
    }

    /// The KML placemark of the same satellite, its properties as ExtendedData.
    fn mark(self) -> Mark {
        let [lon_deg, lat_deg] = self.geometry.coordinates;
        let data = match serde_json::to_value(&self.properties) {
            Ok(serde_json::Value::Object(data)) => data,
            _ => JsonObject::new(),
        };
        Mark {
            name: self.properties.name,
            norad_id: self.properties.norad_id,
            position: Geodetic { lat_deg, lon_deg, alt_km: self.properties.alt_km },
            data,
        }
    }
}

/// Features of a positions answer one catalog thread writes at a time:
/// pieces of 25–50 KB, 64 for the whole catalog.
const FEATURES_PER_PIECE: usize = 128;

/// An upper bound on a position feature's JSON but for its name's: its keys,
/// two integers of at most 20 characters and twelve numbers of at most 24
/// come to 643 bytes.
const FEATURE_JSON_BYTES: u64 = 1024;

/// At most the bytes [`features_json`] writes of `entries`: each feature's,
/// and its name escaped, at most six bytes for each of its bytes.
fn features_json_bytes(entries: &[CatalogEntry]) -> u64 {
    let name_bytes = |entry: &CatalogEntry| entry.result.as_ref().ok().and_then(|set| set.name()).map_or(0, str::len);
    entries.iter().map(|entry| FEATURE_JSON_BYTES + 6 * name_bytes(entry) as u64).sum()
}

/// The JSON of the features of `record(0..places)` (those that have one), on
/// the catalog's threads, each piece [`FEATURES_PER_PIECE`] places of the
/// answer, each feature preceded by a comma; none once `cancel` is raised.
///
/// Each feature is what serde_json writes of its [`PositionFeature`] but
/// with the keys and punctuation copied as the constants they are: serde's
/// key escaping and token writes, on the one thread that writes the answer,
/// cost the overhead answer (twice the fields) more than its look angles.
fn features_json<'a>(
    places: usize,
    record: impl Fn(usize) -> Option<PositionRecord<'a>> + Sync,
    frequency_hz: Option<f64>,
    cancel: &Cancel,
) -> Vec<Vec<u8>> {
    (0..places.div_ceil(FEATURES_PER_PIECE))
        .into_par_iter()
        .map(|piece| {
            if cancel.is_cancelled() {
                return Vec::new();
            }
            let mut json = Vec::with_capacity(FEATURES_PER_PIECE * 512);
            for place in piece * FEATURES_PER_PIECE..places.min((piece + 1) * FEATURES_PER_PIECE) {
                if let Some(record) = record(place) {
                    json.push(b',');
                    push_feature(&mut json, record, frequency_hz);
                }
            }
            json
        })
        .collect()
}

/// Writes the FeatureCollection of the features in `pieces`
/// ([`features_json`]) with `foreign` members, as serde_json writes a
/// [`LazyFeatureCollection`](crate::api::http::geojson::LazyFeatureCollection) of them.
fn write_positions(out: &mut dyn Write, pieces: &[Vec<u8>], foreign: &JsonObject) -> std::io::Result<()> {
    out.write_all(br#"{"type":"FeatureCollection","features":["#)?;
    let mut pieces = pieces.iter().filter(|piece| !piece.is_empty());
    if let Some(first) = pieces.next() {
        out.write_all(&first[1..])?;
    }
    for piece in pieces {
        out.write_all(piece)?;
    }
    let mut json = vec![b']'];
    for (key, value) in foreign {
        json.push(b',');
        push_json(&mut json, key);
        json.push(b':');
        push_json(&mut json, value);
    }
    json.push(b'}');
    out.write_all(&json)
}

/// Appends what serde_json writes of `PositionFeature::new(record, frequency_hz)`.
fn push_feature(json: &mut Vec<u8>, record: PositionRecord<'_>, frequency_hz: Option<f64>) {
    let (position, seen) = record.parts();
    let Geodetic { lat_deg, lon_deg, alt_km } = position.subpoint;
    json.extend_from_slice(br#"{"type":"Feature","geometry":{"type":"Point","coordinates":["#);
    push_number(json, lon_deg);
    json.push(b',');
    push_number(json, lat_deg);
    json.extend_from_slice(br#"]},"properties":{"index":"#);
    json.extend_from_slice(itoa::Buffer::new().format(position.index).as_bytes());
    json.extend_from_slice(br#","name":"#);
    push_json(json, &position.name);
    json.extend_from_slice(br#","norad_id":"#);
    json.extend_from_slice(itoa::Buffer::new().format(position.norad_id).as_bytes());
    push_field(json, br#","alt_km":"#, alt_km);
    if let Some(seen) = seen {
        let look = &seen.look;
        push_field(json, br#","azimuth_deg":"#, look.azimuth_deg);
        push_field(json, br#","elevation_deg":"#, look.elevation_deg);
        push_field(json, br#","range_km":"#, look.range_km);
        push_field(json, br#","range_rate_km_s":"#, look.range_rate_km_s);
        push_field(json, br#","sunlit_fraction":"#, seen.sunlit_fraction);
        json.extend_from_slice(br#","illumination":""#);
        json.extend_from_slice(illumination_name(Illumination::of(seen.sunlit_fraction)).as_bytes());
        json.push(b'"');
        if let Some(frequency_hz) = frequency_hz {
            let doppler = Doppler::new(frequency_hz, look.range_rate_km_s);
            push_field(json, br#","doppler_factor":"#, doppler.factor);
            push_field(json, br#","doppler_shift_hz":"#, doppler.shift_hz);
            push_field(json, br#","received_frequency_hz":"#, doppler.received_frequency_hz);
            push_field(json, br#","uplink_frequency_hz":"#, doppler.uplink_frequency_hz);
        }
    }
    json.extend_from_slice(b"}}");
}

/// Appends `key` (its comma, quotes and colon included) and `value`.
fn push_field(json: &mut Vec<u8>, key: &[u8], value: f64) {
    json.extend_from_slice(key);
    push_number(json, value);
}

/// Appends `value` as serde_json does: [`push_f64`]'s text, `null` for a
/// value that is not finite.
fn push_number(json: &mut Vec<u8>, value: f64) {
    if value.is_finite() {
        push_f64(json, value);
    } else {
        json.extend_from_slice(b"null");
    }
}

/// Appends `value` as serde_json writes it (strings escaped).
fn push_json(json: &mut Vec<u8>, value: &impl Serialize) {
    // A string, a name or a JSON value goes into a Vec without an error.
    let _ = serde_json::to_writer(json, value);
}

catalog_request! {
    /// A whole catalog's pass search over one station.
    #[derive(Debug, Deserialize, ToSchema)]
    #[schema(example = json!({
        "tle": format!("{ISS_2023}\n{MERIDIAN_7_2023}"),
        "observer": {"lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10},
        "start": "2023-07-05T00:00:00Z", "duration_s": 86400, "min_elevation_deg": 10,
        "max_sun_elevation_deg": -6, "visible_only": true
    }))]
    pub struct CatalogPassesRequest {
        /// The ground station; or `observers` for several (exactly one of the two).
        #[serde(default)]
        pub observer: Option<Observer>,
        /// Several ground stations instead of `observer`, as in `/v1/passes`:
        /// each with a unique `id` and optionally its own `min_elevation_deg`,
        /// at most max_stations (64 by default). The answer lists the passes
        /// over them all by AOS, each with its `station_id`, as separate
        /// single-station requests would give them.
        #[serde(default, deserialize_with = "crate::api::http::body::stations")]
        #[schema(min_items = 1)]
        pub observers: Option<Vec<Station>>,
        /// Start of the window, RFC 3339.
        pub start: String,
        /// Length of the window, seconds, at most max_catalog_pass_days (1 day by default).
        #[serde(default = "crate::api::request::source::default_duration")]
        #[schema(default = 86400.0, minimum = 0.0, maximum = 86400.0)]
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
        #[serde(default = "crate::api::routes::passes::default_max_sun_elevation")]
        #[schema(default = -6.0, minimum = -90.0, maximum = 90.0)]
        pub max_sun_elevation_deg: f64,
        /// Return only the passes whose visibility type is "visible".
        #[serde(default)]
        #[schema(default = false)]
        pub visible_only: bool,
        /// The standard magnitude (at 1,000 km and 90° phase angle) given to
        /// every satellite of the catalog, in [−30, 30]; when given, each
        /// visible window has its brightest magnitude.
        #[serde(default)]
        #[schema(minimum = -30.0, maximum = 30.0, example = -1.8)]
        pub standard_magnitude: Option<f64>,
        /// The encoding of the answer: `json` (the default) or another of
        /// the formats this endpoint offers.
        #[serde(default)]
        pub format: PassesFormat,
    }
}

/// A [`CatalogPassesRequest`] whose fields are checked.
struct CheckedCatalogPasses {
    stations: Vec<CheckedStation>,
    start: Instant,
    stop: Instant,
}

impl CatalogPassesRequest {
    /// Checks the stations, the masks and the window against `limits`.
    fn check(&self, limits: &Limits) -> Result<CheckedCatalogPasses, ApiError> {
        let stations = check_stations(
            self.observer.as_ref(),
            self.observers.as_deref(),
            self.earth,
            self.min_elevation_deg,
            limits.max_stations,
        )?;
        check_lighting(self.max_sun_elevation_deg, self.standard_magnitude)?;
        let (start, stop) = Window::check_from(&self.start, self.duration_s, limits.max_catalog_pass_days)?;
        Ok(CheckedCatalogPasses { stations, start, stop })
    }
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
    #[schema(format = DateTime)]
    pub start: String,
    /// Window end.
    #[schema(format = DateTime)]
    pub stop: String,
    /// The elevation mask, degrees.
    pub min_elevation_deg: f64,
    /// The passes of every satellite, by AOS (then by index).
    pub passes: Vec<CatalogPassDto>,
    /// The sets that gave no answer (parse errors, decay inside the window, a
    /// window too far from their epoch), by index; with `observers`, each set
    /// once, with the reason of the first station it failed over.
    pub errors: Vec<CatalogErrorDto>,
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

/// Predict the passes of a whole catalog over a station, or several.
///
/// The search of `/v1/passes` for every set, on all cores: the 8,109-object
/// catalog for a day takes about a second. The search grids of all the sets
/// together (each window divided by its set's search step, 1–300 s), with the
/// resonance integrator's walks out to the window, are bounded by max_work
/// before any search starts. Sets that fail are listed in `errors` with their
/// index, line and reason; the rest are still answered. Each pass has its
/// `visibility` as in `/v1/passes`, under one Sun track for the whole catalog;
/// with `visible_only`, daylight passes are dropped before any shadow work.
/// With `observers` (several stations, as in `/v1/passes`) every set is
/// searched over each station, the work bound counts each station's search,
/// and the passes over them all come in one list by AOS (then index, then the
/// order of `observers`), each with its `station_id`.
#[utoipa::path(post, path = "/v1/catalog-passes", tag = "propagation", operation_id = "compute_catalog_passes",
    request_body = CatalogPassesRequest,
    responses((status = 200, description = "The passes, in the `format` asked for",
        headers(("Content-Disposition" = String, description = "With a format other than json: `attachment; filename=\"catalog-passes-START.csv\"` (or `.ics`)")),
        content(
            (CatalogPassesResponse = "application/json"),
            (String = "text/csv", example = json!(crate::api::request::format::PASSES_CSV_EXAMPLE)),
            (String = "text/calendar", example = json!(crate::api::request::format::PASSES_ICS_EXAMPLE)),
        ))))]
pub async fn compute_catalog_passes(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<CatalogPassesRequest>,
) -> Result<Response, ApiError> {
    compute(&state, Pool::Catalog, move |job| {
        let CheckedCatalogPasses { stations, start, stop } = request.check(job.limits())?;
        let source = request.catalog_source();
        let entries = source.entries(job)?;
        let options = source.options(job);
        let catalog = Catalog::new(&entries, &options);
        // Each station has its own search of every set, and its own passes.
        let n = stations.len();
        job.admit(
            catalog.visible_passes_over_work(n, start, stop),
            catalog.len() as u64 * CATALOG_SET_BYTES
                + catalog.passes_bound(start, stop).saturating_mul(n as u64) * PASS_BYTES,
            source.pointer(),
            if request.observers.is_some() {
                "shorten the window, split the catalog or the stations, or drop the sets far from their epochs"
            } else {
                "shorten the window, split the catalog, or drop the sets far from their epochs"
            },
        )?;
        let mut found = Vec::new();
        let mut errors = std::collections::BTreeMap::new();
        let sun = SunTrack::new(start, stop);
        let lighting = Lighting {
            sun: &sun,
            max_sun_elevation_deg: request.max_sun_elevation_deg,
            standard_magnitude: request.standard_magnitude,
            visible_only: request.visible_only,
        };
        let sites: Vec<(Site, f64)> = stations.iter().map(|s| (s.site, s.min_elevation_deg)).collect();
        let results = catalog
            .visible_passes_over(&sites, start, stop, &lighting)
            .map_err(|e| ApiError::propagation(&e, "/start"))?;
        for (station, results) in stations.iter().zip(results) {
            for result in results {
                match result {
                    Ok(satellite) => found.extend(satellite.passes.into_iter().map(|pass| PassRecord {
                        index: Some(satellite.index),
                        name: satellite.name.clone(),
                        norad_id: satellite.norad_id,
                        station_id: station.id.clone(),
                        pass,
                    })),
                    Err(failure) => {
                        errors.entry(failure.index).or_insert(failure);
                    }
                }
            }
        }
        // Stable: a tie of AOS and index keeps the stations' order.
        found.sort_by_key(|record| (record.pass.aos, record.index));
        let errors: Vec<CatalogFailure> = errors.into_values().collect();
        if request.format != PassesFormat::Json {
            let columns = PassColumns {
                catalog: true,
                station: request.observers.is_some(),
                magnitude: request.standard_magnitude.is_some(),
            };
            let stem = format!("catalog-passes-{}", file_stamp(start));
            return Ok(pass_schedule(
                request.format,
                &stem,
                columns,
                request.observer.as_ref(),
                found.into_iter(),
                errors,
            ));
        }
        let passes = found.into_iter().map(|record| CatalogPassDto {
            index: record.index.unwrap_or_default(),
            name: record.name,
            norad_id: record.norad_id,
            pass: PassDto { station_id: record.station_id, ..PassDto::from(&record.pass) },
        });
        Ok(Encoded::json(CatalogPassesBody {
            start: start.to_string(),
            stop: stop.to_string(),
            min_elevation_deg: request.min_elevation_deg,
            passes: LazySeq::new(passes),
            errors: errors.into_iter().map(CatalogErrorDto::from).collect(),
        }))
    })
    .await
}

/// The routes of these resources.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(compute_positions)).routes(routes!(compute_catalog_passes))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::api::http::geojson::LazyFeatureCollection;
    use crate::catalog::{CatalogOptions, CatalogSighting};
    use crate::elements::parse_catalog;
    use crate::frames::{Earth, LookAngles};

    /// The hand-written collection and serde_json's of the same features,
    /// with the same foreign members.
    fn both_ways(records: &[PositionRecord<'_>], frequency_hz: Option<f64>) -> (String, String) {
        let places: Vec<_> = records.iter().copied().map(Some).collect();
        with_failures(&places, frequency_hz)
    }

    /// [`both_ways`] of places some of which, failures, have no feature.
    fn with_failures(places: &[Option<PositionRecord<'_>>], frequency_hz: Option<f64>) -> (String, String) {
        let mut foreign = JsonObject::new();
        foreign.insert("time".into(), json!("2023-07-05T12:00:00Z"));
        foreign.insert("count".into(), json!(places.len()));
        foreign.insert("errors".into(), json!([{"index": 7, "line": 22, "error": "decayed \"early\""}]));
        let pieces = features_json(places.len(), |place| places[place], frequency_hz, &Cancel::new());
        let mut written = Vec::new();
        write_positions(&mut written, &pieces, &foreign).unwrap();
        let features = places.iter().flatten().map(|&record| PositionFeature::new(record, frequency_hz));
        let serialized = serde_json::to_string(&LazyFeatureCollection::new(features, foreign)).unwrap();
        (String::from_utf8(written).unwrap(), serialized)
    }

    /// Every set of the catalog fixture's first thousand, where it is and as
    /// Porto Alegre sees it, with and without a frequency.
    #[test]
    fn the_written_positions_are_what_serde_json_writes_of_the_catalog() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/catalog/active-2023-07-04.txt");
        let text = std::fs::read_to_string(path).unwrap();
        let lines: Vec<&str> = text.lines().take(3_000).collect();
        let entries = parse_catalog(&lines.join("\n"), true);
        let catalog = Catalog::new(&entries, &CatalogOptions::default());
        let time = Instant::parse_rfc3339("2023-07-05T12:00:00Z").unwrap();
        let positions = catalog.positions(time, Earth::Wgs84).unwrap();
        let records: Vec<_> = positions.iter().filter_map(|p| p.as_ref().ok().map(PositionRecord::Position)).collect();
        assert_eq!(records.len(), 1_000);
        let (written, serialized) = both_ways(&records, None);
        assert_eq!(written, serialized);
        let site = Site::new(Earth::Wgs84, -30.0346, -51.2177, 10.0);
        let overhead = catalog.overhead(time, Earth::Wgs84, &site, None).unwrap();
        let records: Vec<_> = overhead.sightings().map(PositionRecord::Sighting).collect();
        assert_eq!(records.len(), 1_000);
        for frequency_hz in [None, Some(437.8e6)] {
            let (written, serialized) = both_ways(&records, frequency_hz);
            assert_eq!(written, serialized, "{frequency_hz:?}");
        }
        assert_eq!(both_ways(&[], None).0, both_ways(&[], None).1);
    }

    /// Names that need escaping or have none, numbers that are not finite or
    /// at the ends of the range, and every illumination state.
    #[test]
    fn the_written_positions_escape_names_and_write_what_is_not_finite_as_null() {
        let position = |index: usize, name: Option<&str>, subpoint: Geodetic| CatalogPosition {
            index,
            name: name.map(str::to_owned),
            norad_id: u64::MAX - index as u64,
            subpoint,
        };
        let here = Geodetic { lat_deg: -30.0346, lon_deg: -51.2177, alt_km: 1e-7 };
        let nowhere = Geodetic { lat_deg: f64::NAN, lon_deg: f64::INFINITY, alt_km: f64::NEG_INFINITY };
        let positions = [
            position(0, Some("say \"hi\"\\ \u{1}\n\t\u{7f} é 🛰"), here),
            position(1, None, nowhere),
            position(usize::MAX, Some(""), Geodetic { lat_deg: -0.0, lon_deg: f64::MIN_POSITIVE, alt_km: 1e300 }),
        ];
        let look =
            LookAngles { azimuth_deg: 359.999_999_999, elevation_deg: -0.0, range_km: 1e-300, range_rate_km_s: -7.5 };
        let sightings: Vec<_> = positions
            .iter()
            .zip([1.0, 0.5, 0.0])
            .map(|(position, sunlit_fraction)| CatalogSighting { position: position.clone(), look, sunlit_fraction })
            .chain([CatalogSighting {
                position: position(3, Some("LOST"), nowhere),
                look: LookAngles {
                    azimuth_deg: f64::NAN,
                    elevation_deg: f64::NAN,
                    range_km: f64::NAN,
                    range_rate_km_s: f64::NAN,
                },
                sunlit_fraction: f64::NAN,
            }])
            .collect();
        let records: Vec<_> = positions.iter().map(PositionRecord::Position).collect();
        let (written, serialized) = both_ways(&records, None);
        assert_eq!(written, serialized);
        let records: Vec<_> = sightings.iter().map(PositionRecord::Sighting).collect();
        for frequency_hz in [None, Some(1e9), Some(f64::MAX)] {
            let (written, serialized) = both_ways(&records, frequency_hz);
            assert_eq!(written, serialized, "{frequency_hz:?}");
        }
        // Failed sets: a whole first piece of them, and some further on.
        let places: Vec<_> = (0..3 * FEATURES_PER_PIECE)
            .map(|place| (place >= FEATURES_PER_PIECE && place % 5 != 0).then(|| records[place % records.len()]))
            .collect();
        let (written, serialized) = with_failures(&places, Some(437.8e6));
        assert_eq!(written, serialized);
        assert!(written.contains(r#""features":[{"type":"Feature""#), "{}", &written[..200]);
        let none = vec![None; 2 * FEATURES_PER_PIECE + 1];
        assert_eq!(with_failures(&none, None).0, with_failures(&none, None).1);
    }

    /// The memory admitted for a feature holds the longest there is: every
    /// number as long as an `f64` prints, the integers at their largest.
    #[test]
    fn the_longest_feature_is_within_its_bound() {
        let longest = -1.234_567_890_123_456_7e-300;
        assert_eq!(zmij::Buffer::new().format_finite(longest).len(), 24);
        let seen = CatalogSighting {
            position: CatalogPosition {
                index: usize::MAX,
                name: None,
                norad_id: u64::MAX,
                subpoint: Geodetic { lat_deg: longest, lon_deg: longest, alt_km: longest },
            },
            look: LookAngles {
                azimuth_deg: longest,
                elevation_deg: longest,
                range_km: longest,
                range_rate_km_s: longest,
            },
            sunlit_fraction: longest,
        };
        let mut json = vec![b','];
        push_feature(&mut json, PositionRecord::Sighting(&seen), Some(longest));
        assert!(json.len() as u64 <= FEATURE_JSON_BYTES, "{}", json.len());
        assert!(json.len() > 600, "{}", String::from_utf8_lossy(&json));
    }

    /// Once the request is abandoned no feature is written.
    #[test]
    fn abandoned_positions_write_no_feature() {
        let cancel = Cancel::new();
        cancel.cancel();
        let position = CatalogPosition {
            index: 0,
            name: None,
            norad_id: 25544,
            subpoint: Geodetic { lat_deg: 0.0, lon_deg: 0.0, alt_km: 400.0 },
        };
        let pieces = features_json(1_000, |_| Some(PositionRecord::Position(&position)), None, &cancel);
        assert!(pieces.iter().all(Vec::is_empty));
    }
}
