//! `POST /v1/terminator`: the night side of the Earth and its twilight bands.

use axum::extract::State;
use axum::response::Response;
use geojson::Feature;
use serde::Deserialize;
use serde_json::json;
use utoipa::ToSchema;
use utoipa_axum::{router::OpenApiRouter, routes};

use crate::api::AppState;
use crate::api::http::body::ApiJson;
use crate::api::http::geojson::{Area, FeatureCollectionType, FeatureType, Pole};
use crate::api::http::problem::{ApiError, InputError};
use crate::api::runtime::compute::{Encoded, Pool, compute};
use crate::api::shared::observer::LatLon;
use crate::api::shared::orientation::OrientationUsed;
use crate::api::shared::request::request;
use crate::api::shared::time::sky_time;
use crate::formats::geojson::LazyFeatureCollection;
use crate::formats::geojson::area_geometry;
use crate::formats::geojson::properties;
use crate::frames::{EarthRotation, ecef_to_geodetic};
use crate::geo::footprint::MAX_VERTICES;
use crate::light::sky::{self};
use crate::light::terminator::night;
use crate::time::Instant;
use crate::work::Work;

fn default_points() -> usize {
    256
}

request! {
    /// A night-side request.
    #[derive(Debug, Deserialize, ToSchema)]
    #[schema(example = json!({"time": "2023-06-21T12:00:00Z", "twilight": true}))]
    pub struct TerminatorRequest {
        source: none,
        groups: [orientation],
        /// The time (RFC 3339), in the years 1950–2050.
        pub time: String,
        /// Add the regions where the Sun's centre is below −6°, −12° and −18°
        /// (the ends of civil, nautical and astronomical twilight).
        #[serde(default)]
        pub twilight: bool,
        /// Boundary azimuths of each region before densification, [3, 4096].
        #[serde(default = "default_points")]
        #[schema(default = 256, minimum = 3, maximum = 4096)]
        pub points: usize,
    }
}

/// The Sun elevations bounding the regions, degrees: night, then the ends of
/// civil, nautical and astronomical twilight.
const DEPTHS_DEG: [f64; 4] = [0.0, -6.0, -12.0, -18.0];

impl TerminatorRequest {
    /// Checks the number of azimuths and the time.
    fn check(&self) -> Result<Instant, ApiError> {
        if !(3..=4096).contains(&self.points) {
            return Err(ApiError::invalid(InputError::at(
                "/points",
                format!("must be in [3, 4096], found {}", self.points),
            )));
        }
        sky_time(&self.time, "/time")
    }
}

/// Compute the night side of the Earth.
///
/// An RFC 7946 FeatureCollection. Its first feature is the night side: where
/// the Sun's centre stands below 0° (geometric, no refraction) on the WGS84
/// surface. With `twilight: true` three more follow, where it stands below
/// −6°, −12° and −18°; each region lies inside the one before, so drawing them
/// stacked with some opacity shades the twilight bands. Each is a Polygon, or a
/// MultiPolygon when cut at ±180°, containing the dark pole when the region
/// holds one (closed along that pole's latitude); exterior rings are
/// counter-clockwise; every solved vertex sees the Sun's centre at the
/// region's elevation to 1e-4°. For 18 min around each equinox the night holds
/// both poles (the Sun's parallax makes it more than a hemisphere; `pole` is
/// "both"): it is then the map less the day side, one Polygon with the day as
/// its hole (clockwise), or with the day's halves cut out of the map's east and
/// west edges when the day crosses ±180°. The Sun is the apparent one, turned from TEME
/// to the Earth-fixed frame of `earth_orientation` (the ITRF with `iers`, GMST at
/// UTC alone with `none`). Each feature's properties: time, subsolar
/// {lat_deg, lon_deg} (geodetic: where the Sun is at the zenith),
/// sun_elevation_below_deg, pole ("north", "south", "both" or null), vertices; the
/// collection carries time and subsolar too.
#[utoipa::path(post, path = "/v1/terminator", tag = "sky", operation_id = "compute_terminator",
    request_body = TerminatorRequest,
    responses((status = 200, description = "The night side", content_type = "application/geo+json", body = Terminator)))]
pub async fn compute_terminator(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<TerminatorRequest>,
) -> Result<Response, ApiError> {
    let orientation = state.orientation(request.earth_orientation);
    compute(&state, Pool::Own, move |job| {
        let time = request.check()?;
        let depths = if request.twilight { &DEPTHS_DEG[..] } else { &DEPTHS_DEG[..1] };
        let regions = depths.len() as u64;
        // Each region: `points` azimuths, densified, a few solver steps each.
        job.admit(
            Work::evaluations(8 * request.points as u64 * regions),
            regions * MAX_VERTICES as u64 * 48,
            "/points",
            "ask for fewer points",
        )?;
        let sun = EarthRotation::at(time, orientation).position(&sky::sun(time).position_teme_km);
        let subsolar = ecef_to_geodetic(&sun);
        let used = OrientationUsed::over(orientation, time, time);
        let header = json!({
            "time": time.to_string(),
            "earth_orientation": used.earth_orientation,
            "eop": used.eop,
            "subsolar": {"lat_deg": subsolar.lat_deg, "lon_deg": subsolar.lon_deg},
        });
        let features: Vec<Feature> = depths
            .iter()
            .map(|&depth| {
                let area = night(&sun, depth, request.points);
                let mut own = header.clone();
                own["sun_elevation_below_deg"] = json!(depth);
                own["pole"] = json!(area.pole.map(crate::geo::footprint::Pole::name));
                own["vertices"] = json!(area.boundary.len());
                Feature { geometry: area_geometry(&area.polygons), properties: properties(own), ..Feature::default() }
            })
            .collect();
        let foreign = properties(header).unwrap_or_default();
        Ok(Encoded::geojson(LazyFeatureCollection::new(features.into_iter(), foreign)))
    })
    .await
}

// The shape of the answer, for the OpenAPI document: the handler writes it
// with the geojson crate.

/// The night side: an RFC 7946 FeatureCollection of [`NightFeature`]s, with
/// the time and the subsolar point.
#[derive(ToSchema)]
pub struct Terminator {
    /// Always "FeatureCollection".
    pub r#type: FeatureCollectionType,
    /// The night side, then with `twilight` the regions below −6°, −12° and −18°.
    pub features: Vec<NightFeature>,
    /// The time, RFC 3339.
    #[schema(format = DateTime)]
    pub time: String,
    /// Where the Sun is at the zenith (geodetic).
    pub subsolar: LatLon,
    /// The Earth orientation of the regions.
    #[serde(flatten)]
    pub orientation: OrientationUsed,
}

/// Where the Sun's centre stands below an elevation.
#[derive(ToSchema)]
pub struct NightFeature {
    /// Always "Feature".
    pub r#type: FeatureType,
    /// The region, or null when it is empty.
    #[schema(required = true)]
    pub geometry: Option<Area>,
    /// Which region.
    pub properties: NightProperties,
}

/// The properties of a [`NightFeature`].
#[derive(ToSchema)]
pub struct NightProperties {
    /// The time, RFC 3339.
    #[schema(format = DateTime)]
    pub time: String,
    /// Where the Sun is at the zenith (geodetic).
    pub subsolar: LatLon,
    /// The Earth orientation of the region.
    #[serde(flatten)]
    pub orientation: OrientationUsed,
    /// The Sun's centre stands below this elevation in the region, degrees.
    pub sun_elevation_below_deg: f64,
    /// The dark poles the region contains, if any.
    #[schema(required = true)]
    pub pole: Option<Pole>,
    /// Vertices of the boundary.
    pub vertices: u64,
}

/// The routes of this resource.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(compute_terminator))
}
