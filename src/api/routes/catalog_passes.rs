//! `POST /v1/catalog-passes`: a whole catalog's passes over a station.

use axum::extract::State;
use axum::response::Response;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;
use utoipa_axum::{router::OpenApiRouter, routes};

use crate::api::AppState;
use crate::api::http::body::ApiJson;
use crate::api::http::problem::ApiError;
use crate::api::runtime::compute::{Encoded, Pool, compute};
use crate::api::runtime::encoding::file_stamp;
use crate::api::shared::lighting::check_lighting;
use crate::api::shared::orientation::OrientationUsed;
use crate::api::shared::passes::{PassDto, PassesFormat, pass_filter, pass_schedule};
use crate::api::shared::request::request;
use crate::api::shared::source::{CATALOG_SET_BYTES, CatalogErrorDto};
use crate::api::shared::source::{EarthName, HasCatalogSource, ISS_2023, MERIDIAN_7_2023};
use crate::api::shared::stations::{CheckedStation, check_stations, refuse_rotators};
use crate::api::shared::time::Window;
use crate::catalog::{Catalog, CatalogFailure};
use crate::config::Limits;
use crate::eop::EarthOrientation;
use crate::formats::csv::{PassColumns, PassRecord};
use crate::formats::geojson::LazySeq;
use crate::frames::Site;
use crate::light::sky::SunTrack;
use crate::passes::{Horizon, Lighting, PassFilter};
use crate::time::Instant;

/// Working memory per pass found in a catalog, bytes: a pass with its
/// visibility and a window or two takes about 350, and the bound it multiplies
/// ([`Catalog::passes_bound`]) is 2.8 times the passes a day really has.
const PASS_BYTES: u64 = 512;
request! {
    /// A whole catalog's pass search over one station.
    #[derive(Debug, Deserialize, ToSchema)]
    #[schema(example = json!({
        "tle": format!("{ISS_2023}\n{MERIDIAN_7_2023}"),
        "observer": {"lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10},
        "start": "2023-07-05T00:00:00Z", "duration_s": 86400, "min_elevation_deg": 10,
        "max_sun_elevation_deg": -6, "visible_only": true
    }))]
    pub struct CatalogPassesRequest {
        source: catalog,
        groups: [stations, orientation, filters, visibility, shadow, magnitude, format(PassesFormat)],
        /// Start of the window, RFC 3339.
        pub start: String,
        /// Length of the window, seconds, at most max_catalog_pass_days (1 day by default).
        #[serde(default = "crate::api::shared::time::default_duration")]
        #[schema(default = 86400.0, minimum = 0.0, maximum = 86400.0)]
        pub duration_s: f64,
        /// Elevation mask, degrees in [0, 90].
        #[serde(default = "crate::api::shared::observer::default_min_elevation")]
        #[schema(default = 0.0, minimum = 0.0, maximum = 90.0)]
        pub min_elevation_deg: f64,
        /// Earth model for the station's vertical.
        #[serde(default)]
        pub earth: EarthName,
    }
}

/// A [`CatalogPassesRequest`] whose fields are checked.
struct CheckedCatalogPasses {
    stations: Vec<CheckedStation>,
    filter: PassFilter,
    start: Instant,
    stop: Instant,
}

impl CatalogPassesRequest {
    /// Checks the stations, the masks and the window against `limits`.
    fn check(&self, limits: &Limits, orientation: EarthOrientation) -> Result<CheckedCatalogPasses, ApiError> {
        let stations = check_stations(
            self.observer.as_ref(),
            self.observers.as_deref(),
            self.earth,
            orientation,
            self.min_elevation_deg,
            limits.max_stations,
        )?;
        refuse_rotators(
            &stations,
            "rotator commands come on a pass's track: ask /v1/passes, with track_step_s, for the satellite",
        )?;
        let filter = pass_filter(self.min_max_elevation_deg, self.min_duration_s)?;
        check_lighting(self.max_sun_elevation_deg, self.standard_magnitude)?;
        let (start, stop) = Window::check_from(&self.start, self.duration_s, limits.max_catalog_pass_days)?;
        Ok(CheckedCatalogPasses { stations, filter, start, stop })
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
    /// The Earth orientation of the look angles.
    #[serde(flatten)]
    pub orientation: OrientationUsed,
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
    #[serde(flatten)]
    orientation: OrientationUsed,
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
            (String = "text/csv", example = json!(crate::api::http::examples::PASSES_CSV_EXAMPLE)),
            (String = "text/calendar", example = json!(crate::api::http::examples::PASSES_ICS_EXAMPLE)),
        ))))]
pub async fn compute_catalog_passes(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<CatalogPassesRequest>,
) -> Result<Response, ApiError> {
    let orientation = state.orientation(request.earth_orientation);
    let shadow = state.shadow(request.earth_shadow);
    compute(&state, Pool::Catalog, move |job| {
        let CheckedCatalogPasses { stations, filter, start, stop } = request.check(job.limits(), orientation)?;
        let source = request.catalog_source();
        let entries = source.entries(job)?;
        let options = source.options(job);
        let catalog = Catalog::new(&entries, &options);
        // Each station has its own search of every set, and its own passes.
        let n = stations.len();
        let sites: Vec<(Site, Horizon)> = stations.iter().map(|s| (s.site, s.horizon.clone())).collect();
        job.admit(
            catalog.visible_passes_over_work(&sites, start, stop),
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
            shadow,
        };
        let results = catalog
            .visible_passes_over(&sites, start, stop, &lighting)
            .map_err(|e| ApiError::propagation(&e, "/start"))?;
        for (station, results) in stations.iter().zip(results) {
            for result in results {
                match result {
                    Ok(satellite) => {
                        found.extend(satellite.passes.into_iter().filter(|p| filter.keeps(p)).map(|pass| PassRecord {
                            index: Some(satellite.index),
                            name: satellite.name.clone(),
                            norad_id: satellite.norad_id,
                            station_id: station.id.clone(),
                            pass,
                        }))
                    }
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
            orientation: OrientationUsed::over(orientation, start, stop),
            min_elevation_deg: request.min_elevation_deg,
            passes: LazySeq::new(passes),
            errors: errors.into_iter().map(CatalogErrorDto::from).collect(),
        }))
    })
    .await
}

/// The routes of this resource.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(compute_catalog_passes))
}
