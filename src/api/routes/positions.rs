//! `POST /v1/positions`: a whole catalog at one time, and what a station sees
//! of it.

use axum::extract::State;
use axum::response::Response;
use geojson::JsonObject;
use serde::{Deserialize, Serialize};
use serde_json::json;
use utoipa::ToSchema;
use utoipa_axum::{router::OpenApiRouter, routes};

use crate::api::AppState;
use crate::api::http::body::ApiJson;
use crate::api::http::geojson::{FeatureCollectionType, FeatureType, Point, PointType};
use crate::api::http::problem::{ApiError, InputError};
use crate::api::runtime::compute::{Encoded, Pool, compute};
use crate::api::runtime::encoding::{Format, file_stamp};
use crate::api::shared::format::offered_formats;
use crate::api::shared::lighting::IlluminationName;
use crate::api::shared::observer::{Observer, RefractionName};
use crate::api::shared::orientation::OrientationUsed;
use crate::api::shared::radio::{DopplerDto, check_frequency};
use crate::api::shared::request::request;
use crate::api::shared::source::{CATALOG_SET_BYTES, CatalogErrorDto};
use crate::api::shared::source::{EarthName, HasCatalogSource, ISS_2023, MERIDIAN_7_2023};
use crate::api::shared::time::parse_time;
use crate::catalog::{Catalog, CatalogFailure, CatalogPosition, Overhead};
use crate::eop::EarthOrientation;
use crate::formats::csv::{self, PositionColumns, PositionRecord};
use crate::formats::geojson::{features_json, features_json_bytes, write_positions};
use crate::formats::kml::{self, Mark};
use crate::frames::{Geodetic, Site};
use crate::light::shadow::Illumination;
use crate::passes::Horizon;
use crate::time::Instant;

request! {
    /// A whole catalog at one time, and optionally what a station sees of it.
    #[derive(Debug, Deserialize, ToSchema)]
    #[schema(example = json!({
        "tle": format!("{ISS_2023}\n{MERIDIAN_7_2023}"),
        "time": "2023-07-05T00:00:00Z"
    }))]
    pub struct PositionsRequest {
        source: catalog,
        groups: [orientation, shadow, radio, format(PositionsFormat)],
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
    horizon: Option<Horizon>,
}

impl PositionsRequest {
    /// Checks the time, the observer and the mask: the fields the catalog's own
    /// parse does not check.
    fn check(&self, orientation: EarthOrientation) -> Result<CheckedPositions, ApiError> {
        let time = parse_time(&self.time, "/time")?;
        let site = match &self.observer {
            Some(observer) => {
                observer.validate("/observer")?;
                Some(observer.site(self.earth.into()).with_orientation(orientation))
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
        let horizon = match &self.observer {
            Some(observer) => {
                if observer.rotator.is_some() {
                    return Err(ApiError::invalid(InputError::at(
                        "/observer/rotator",
                        "rotator commands come on a pass's track: ask /v1/passes, with track_step_s, for the satellite",
                    )));
                }
                let least = self.min_elevation_deg.unwrap_or(-90.0);
                (observer.horizon.is_some()
                    || self.min_elevation_deg.is_some()
                    || observer.refraction != RefractionName::None)
                    .then(|| observer.sky().horizon("/observer", least))
                    .transpose()?
            }
            None => None,
        };
        Ok(CheckedPositions { time, site, horizon })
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
            (String = "text/csv", example = json!(crate::api::http::examples::POSITIONS_CSV_EXAMPLE)),
            (String = "application/vnd.google-earth.kml+xml", example = json!(crate::api::http::examples::positions_kml())),
        ))))]
pub async fn compute_positions(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<PositionsRequest>,
) -> Result<Response, ApiError> {
    let orientation = state.orientation(request.earth_orientation);
    let shadow = state.shadow(request.earth_shadow);
    compute(&state, Pool::Catalog, move |job| {
        let CheckedPositions { time, site, horizon } = request.check(orientation)?;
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
                let results =
                    catalog.positions(time, earth, orientation).map_err(|e| ApiError::propagation(&e, "/time"))?;
                crate::api::http::metrics::propagations(results.len());
                Found::Positions(results)
            }
            Some(site) => {
                let overhead = catalog
                    .overhead(time, earth, &site, horizon.as_ref(), shadow)
                    .map_err(|e| ApiError::propagation(&e, "/time"))?;
                crate::api::http::metrics::propagations(catalog.len());
                Found::Overhead(overhead)
            }
        };
        let errors = found.failures();
        if request.format == PositionsFormat::Csv {
            let refracted = horizon.as_ref().is_some_and(|h| h.refraction != crate::passes::Refraction::None);
            let columns = PositionColumns { observer: site.is_some(), frequency_hz: request.frequency_hz, refracted };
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
        let used = OrientationUsed::over(orientation, time, time);
        foreign.insert("earth_orientation".into(), json!(used.earth_orientation));
        foreign.insert("eop".into(), json!(used.eop));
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
    /// The Earth orientation of the subpoints and look angles.
    #[serde(flatten)]
    pub orientation: OrientationUsed,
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
    /// Above the station's horizontal plane, degrees: the apparent one with
    /// the observer's `refraction`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub elevation_deg: Option<f64>,
    /// With the observer's `refraction`: the geometric elevation, degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub geometric_elevation_deg: Option<f64>,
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
    pub fn new(record: PositionRecord<'_>, frequency_hz: Option<f64>) -> Self {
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
                geometric_elevation_deg: seen.and_then(|s| s.geometric_elevation_deg),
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

/// The routes of this resource.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(compute_positions))
}
