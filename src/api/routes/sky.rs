//! `POST /v1/sky` and `POST /v1/terminator`: the Sun and the Moon, and the
//! night side of the Earth. Neither takes an element set.

use axum::extract::State;
use axum::response::Response;
use geojson::Feature;
use serde::{Deserialize, Serialize};
use serde_json::json;
use utoipa::ToSchema;
use utoipa_axum::{router::OpenApiRouter, routes};

use crate::api::AppState;
use crate::api::http::body::ApiJson;
use crate::api::http::geojson::{
    Area, FeatureCollectionType, FeatureType, LazyFeatureCollection, Pole, area_geometry, properties,
};
use crate::api::http::problem::{ApiError, InputError};
use crate::api::request::source::{Observer, parse_time};
use crate::api::routes::attitude::LatLon;
use crate::api::runtime::compute::{Encoded, Pool, compute};
use crate::frames::{Earth, Site, Vector, ecef_to_geodetic, position_teme_to_ecef};
use crate::geo::footprint::MAX_VERTICES;
use crate::light::sky::{self, Body, CHECKED_YEARS};
use crate::light::terminator::night;
use crate::time::Instant;
use crate::work::Work;

/// An RFC 3339 time for the Sun and the Moon alone: with no element set to
/// bound it, it must lie in the years the series are checked over.
///
/// # Errors
/// 422 at `pointer`.
fn sky_time(text: &str, pointer: &str) -> Result<Instant, ApiError> {
    let time = parse_time(text, pointer)?;
    let (year, _) = time.year_and_day();
    if !CHECKED_YEARS.contains(&year) {
        return Err(ApiError::invalid(InputError::at(
            pointer,
            format!(
                "must lie in the years {}-{} (the span the Sun and Moon series are checked over), found {year}",
                CHECKED_YEARS.start(),
                CHECKED_YEARS.end()
            ),
        )));
    }
    Ok(time)
}

fn default_points() -> usize {
    256
}

/// A night-side request.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"time": "2023-06-21T12:00:00Z", "twilight": true}))]
pub struct TerminatorRequest {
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
/// to ECEF by GMST (UT1 = UTC). Each feature's properties: time, subsolar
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
        let sun = position_teme_to_ecef(&sky::sun(time).position_teme_km, time.gmst_rad());
        let subsolar = ecef_to_geodetic(&sun);
        let header = json!({
            "time": time.to_string(),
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
    /// The Sun's centre stands below this elevation in the region, degrees.
    pub sun_elevation_below_deg: f64,
    /// The dark poles the region contains, if any.
    #[schema(required = true)]
    pub pole: Option<Pole>,
    /// Vertices of the boundary.
    pub vertices: u64,
}

/// A Sun and Moon request.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"time": "2023-07-05T03:00:00Z", "observer": {"lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10}}))]
pub struct SkyRequest {
    /// The time (RFC 3339), in the years 1950–2050.
    pub time: String,
    /// A ground observer (WGS84): adds each body's azimuth and elevation.
    #[serde(default)]
    pub observer: Option<Observer>,
}

impl SkyRequest {
    /// Checks the time and the observer.
    fn check(&self) -> Result<(Instant, Option<Site>), ApiError> {
        let time = sky_time(&self.time, "/time")?;
        if let Some(observer) = &self.observer {
            observer.validate("/observer")?;
        }
        Ok((time, self.observer.map(|o| o.site(Earth::Wgs84))))
    }
}

/// The Sun or the Moon, geocentric and apparent.
#[derive(Debug, Serialize, ToSchema)]
pub struct SkyBody {
    /// Position in TEME (true equator, mean equinox of date), km.
    pub position_teme_km: [f64; 3],
    /// Distance from the Earth's centre, km.
    pub distance_km: f64,
    /// Apparent right ascension, true equator and equinox of date, degrees in [0, 360).
    pub right_ascension_deg: f64,
    /// Apparent declination, true equator of date, degrees.
    pub declination_deg: f64,
    /// The point of the WGS84 surface with the body at its zenith (geodetic).
    pub subpoint: LatLon,
    /// With an observer: azimuth from north through east, degrees in [0, 360).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub azimuth_deg: Option<f64>,
    /// With an observer: elevation of the body's centre, topocentric and
    /// geometric (WGS84 up vector, no refraction), degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub elevation_deg: Option<f64>,
}

impl SkyBody {
    fn new(body: &Body, time: Instant, site: Option<&Site>) -> Self {
        let ecef = position_teme_to_ecef(&body.position_teme_km, time.gmst_rad());
        let subpoint = ecef_to_geodetic(&ecef);
        let look = site.map(|site| site.look_angles(&ecef, &Vector::zeros()));
        Self {
            position_teme_km: body.position_teme_km.into(),
            distance_km: body.distance_km,
            right_ascension_deg: body.right_ascension_deg,
            declination_deg: body.declination_deg,
            subpoint: LatLon { lat_deg: subpoint.lat_deg, lon_deg: subpoint.lon_deg },
            azimuth_deg: look.map(|l| l.azimuth_deg),
            elevation_deg: look.map(|l| l.elevation_deg),
        }
    }
}

/// The Moon, with its phase.
#[derive(Debug, Serialize, ToSchema)]
pub struct SkyMoon {
    /// Its position, as the Sun's.
    #[serde(flatten)]
    pub body: SkyBody,
    /// The angle at the Moon between the Sun and the Earth, degrees in [0, 180]
    /// (0 at full Moon).
    pub phase_angle_deg: f64,
    /// The illuminated fraction of the disc, (1 + cos phase angle) / 2 (Meeus ch. 48).
    pub illuminated_fraction: f64,
}

/// The Sun and the Moon at one time.
#[derive(Debug, Serialize, ToSchema)]
pub struct SkyResponse {
    /// The time, RFC 3339.
    #[schema(format = DateTime)]
    pub time: String,
    /// The Sun.
    pub sun: SkyBody,
    /// The Moon.
    pub moon: SkyMoon,
}

/// Compute the Sun and the Moon.
///
/// Geocentric apparent positions (Meeus: VSOP87 for the Sun, ELP-2000/82 for
/// the Moon; within 0.0002° and 0.0033° of JPL DE421 over 1950–2050), in TEME
/// and as right ascension and declination of date; the points below them; the
/// Moon's phase; and, with an observer, azimuth and elevation.
#[utoipa::path(post, path = "/v1/sky", tag = "sky", operation_id = "compute_sky",
    request_body = SkyRequest, responses((status = 200, description = "The Sun and the Moon", body = SkyResponse)))]
pub async fn compute_sky(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<SkyRequest>,
) -> Result<Response, ApiError> {
    compute(&state, Pool::Own, move |job| {
        let (time, site) = request.check()?;
        job.admit(Work::evaluations(2), 0, "/time", "")?;
        let (sun, moon) = (sky::sun(time), sky::moon(time));
        let (phase_angle_deg, illuminated_fraction) = sky::moon_phase(&moon, &sun);
        Ok(Encoded::json(SkyResponse {
            time: time.to_string(),
            sun: SkyBody::new(&sun, time, site.as_ref()),
            moon: SkyMoon { body: SkyBody::new(&moon, time, site.as_ref()), phase_angle_deg, illuminated_fraction },
        }))
    })
    .await
}

/// The routes of these resources.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(compute_terminator)).routes(routes!(compute_sky))
}
