//! `POST /v1/footprint`: the ground area that sees a satellite, the thesis'
//! View_IAA.

use axum::extract::State;
use axum::response::Response;
use geojson::Feature;
use serde::Deserialize;
use serde_json::json;
use utoipa::ToSchema;
use utoipa_axum::{router::OpenApiRouter, routes};

use crate::api::AppState;
use crate::api::http::body::ApiJson;
use crate::api::http::geojson::{Area, FeatureType, Pole};
use crate::api::http::problem::{ApiError, InputError};
use crate::api::runtime::compute::{Encoded, Pool, compute};
use crate::api::runtime::encoding::Format;
use crate::api::shared::format::{GeometryFormat, drawn};
use crate::api::shared::header::SatelliteHeader;
use crate::api::shared::observer::LatLon;
use crate::api::shared::observer::elevation_mask;
use crate::api::shared::orientation::OrientationUsed;
use crate::api::shared::request::request;
use crate::api::shared::source::{EarthName, HasOrbitSource, ISS_2023, state_at};
use crate::api::shared::time::optional_time;
use crate::formats::geojson::area_geometry;
use crate::formats::geojson::properties;
use crate::formats::{Satellite, czml, kml};
use crate::frames::EarthRotation;
use crate::geo::footprint::footprint;
use crate::time::Instant;
use crate::work::Work;

fn default_points() -> usize {
    256
}
request! {
    /// An access-area request.
    #[derive(Debug, Deserialize, ToSchema)]
    #[schema(example = json!({"tle": ISS_2023, "time": "2023-07-05T03:00:00Z", "min_elevation_deg": 10}))]
    pub struct FootprintRequest {
        source: orbit,
        groups: [orientation, format(GeometryFormat)],
        /// The time (RFC 3339); the element set's epoch when absent.
        #[serde(default)]
        pub time: Option<String>,
        /// Elevation mask, degrees in [0, 90] (0: the thesis' horizon circle).
        #[serde(default = "crate::api::shared::observer::default_min_elevation")]
        #[schema(default = 0.0, minimum = 0.0, maximum = 90.0)]
        pub min_elevation_deg: f64,
        /// Boundary azimuths before densification, [3, 4096].
        #[serde(default = "default_points")]
        #[schema(default = 256, minimum = 3, maximum = 4096)]
        pub points: usize,
        /// Earth model: WGS84 (boundary solved on the ellipsoid) or the thesis' sphere.
        #[serde(default)]
        pub earth: EarthName,
    }
}

impl FootprintRequest {
    /// Checks the mask and the number of azimuths; the time, if given.
    fn check(&self) -> Result<Option<Instant>, ApiError> {
        elevation_mask(self.min_elevation_deg, "/min_elevation_deg")?;
        if !(3..=4096).contains(&self.points) {
            return Err(ApiError::invalid(InputError::at(
                "/points",
                format!("must be in [3, 4096], found {}", self.points),
            )));
        }
        optional_time(self.time.as_deref(), "/time")
    }
}

/// Compute an access-area footprint (View_IAA).
///
/// The ground area that sees the satellite at or above `min_elevation_deg`, as an
/// RFC 7946 Feature: a Polygon, or a MultiPolygon when cut at ±180°; an area
/// containing a pole closes along that pole's latitude; exterior rings are
/// counter-clockwise. On WGS84 every solved vertex sees the satellite at the mask
/// to 1e-9°, with vertices added wherever a drawn edge strays more than 0.2°
/// from it. Properties: time, subpoint {lat_deg, lon_deg}, alt_km,
/// min_elevation_deg, earth_central_angle_deg, ground_radius_km, earth, pole
/// ("north", "south" or null), vertices, empty. When no ground point sees the
/// satellite (a 90° mask) the geometry is null and `empty` is true.
#[utoipa::path(post, path = "/v1/footprint", tag = "geometry", operation_id = "compute_footprint",
    request_body = FootprintRequest,
    responses((status = 200, description = "The access area, in the `format` asked for",
        headers(("Content-Disposition" = String, description = "With a format other than json: `attachment; filename=\"footprint-NORAD.kml\"` (or `.czml`)")),
        content(
        (Footprint = "application/geo+json"),
        (String = "application/vnd.google-earth.kml+xml", example = json!(crate::api::http::examples::footprint_kml())),
        (Vec<crate::api::http::examples::CzmlPacket> = "application/vnd.cesium.czml+json", example = json!(crate::api::http::examples::footprint_czml())),
    ))))]
pub async fn compute_footprint(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<FootprintRequest>,
) -> Result<Response, ApiError> {
    let orientation = state.orientation(request.earth_orientation);
    compute(&state, Pool::Own, move |job| {
        let time = request.check()?;
        let (set, propagator) = request.source().propagator(job)?;
        let time = time.unwrap_or(set.epoch);
        // The boundary: `points` azimuths, densified; a few solver steps each.
        let boundary = Work::evaluations(8 * request.points as u64);
        let state = state_at(job, &propagator, time, boundary)?;
        let r_ecef = EarthRotation::at(time, orientation).position(&state.position_km);
        let used = OrientationUsed::over(orientation, time, time);
        let area = footprint(&r_ecef, request.earth.into(), request.min_elevation_deg, request.points);
        let own = json!({
                "name": set.name(),
                "norad_id": set.norad_id(),
                "time": time.to_string(),
                "subpoint": {"lat_deg": area.subpoint.lat_deg, "lon_deg": area.subpoint.lon_deg},
                "alt_km": area.subpoint.alt_km,
                "min_elevation_deg": request.min_elevation_deg,
                "earth_central_angle_deg": area.earth_central_angle_deg,
                "ground_radius_km": area.ground_radius_km,
                "earth": request.earth,
                "earth_orientation": used.earth_orientation,
                "eop": used.eop,
                "pole": area.pole.map(crate::geo::footprint::Pole::name),
                "vertices": area.boundary.len(),
                "empty": area.polygons.is_empty(),
        });
        if let Some(format) = drawn(request.format) {
            let (name, norad_id) = (set.name().map(str::to_owned), set.norad_id());
            let data = properties(own).unwrap_or_default();
            return Ok(Encoded::file(format, &format!("footprint-{norad_id}"), move |out| {
                let satellite = Satellite { name: name.as_deref(), norad_id };
                if format == Format::Kml {
                    kml::footprint(out, satellite, &data, time, &area.polygons)
                } else {
                    czml::footprint(out, satellite, &data, time, &area.polygons)
                }
            }));
        }
        Ok(Encoded::geojson(Feature {
            geometry: area_geometry(&area.polygons),
            properties: properties(own),
            ..Feature::default()
        }))
    })
    .await
}

// The shape of the answer, for the OpenAPI document (as the ground track's).

/// An access area: an RFC 7946 Feature.
#[derive(ToSchema)]
pub struct Footprint {
    /// Always "Feature".
    pub r#type: FeatureType,
    /// The area, or null when no ground point sees the satellite.
    #[schema(required = true)]
    pub geometry: Option<Area>,
    /// What the area is of.
    pub properties: FootprintProperties,
}

/// The properties of a [`Footprint`].
#[derive(ToSchema)]
pub struct FootprintProperties {
    /// Which satellite.
    #[serde(flatten)]
    pub satellite: SatelliteHeader,
    /// The time, RFC 3339.
    #[schema(format = DateTime)]
    pub time: String,
    /// The sub-satellite point.
    pub subpoint: LatLon,
    /// The satellite's height above the Earth model, km.
    pub alt_km: f64,
    /// The elevation mask, degrees.
    pub min_elevation_deg: f64,
    /// The largest angle at the Earth's centre between the subpoint and a
    /// boundary point, degrees.
    pub earth_central_angle_deg: f64,
    /// The largest geodesic distance from the subpoint to the boundary, km.
    pub ground_radius_km: f64,
    /// The Earth model used.
    pub earth: EarthName,
    /// The Earth orientation of the subpoint and the area.
    #[serde(flatten)]
    pub orientation: OrientationUsed,
    /// The pole the area contains, if any.
    #[schema(required = true)]
    pub pole: Option<Pole>,
    /// Vertices of the boundary.
    pub vertices: u64,
    /// True when no ground point sees the satellite (the geometry is null).
    pub empty: bool,
}

/// The routes of this resource.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(compute_footprint))
}
