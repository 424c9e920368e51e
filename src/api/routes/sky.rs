//! `POST /v1/sky`: the Sun and the Moon, with no element set.

use axum::extract::State;
use axum::response::Response;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;
use utoipa_axum::{router::OpenApiRouter, routes};

use crate::api::AppState;
use crate::api::http::body::ApiJson;
use crate::api::http::problem::ApiError;
use crate::api::runtime::compute::{Encoded, Pool, compute};
use crate::api::shared::observer::{LatLon, Viewpoint};
use crate::api::shared::orientation::OrientationUsed;
use crate::api::shared::request::request;
use crate::api::shared::time::sky_time;
use crate::eop::EarthOrientation;
use crate::frames::{Earth, EarthRotation, Site, Vector, ecef_to_geodetic};
use crate::light::sky::{self, Body};
use crate::passes::Refraction;
use crate::time::Instant;
use crate::work::Work;

request! {
    /// A Sun and Moon request.
    #[derive(Debug, Deserialize, ToSchema)]
    #[schema(example = json!({"time": "2023-07-05T03:00:00Z", "observer": {"lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10}}))]
    pub struct SkyRequest {
        source: none,
        groups: [orientation],
        /// The time (RFC 3339), in the years 1950–2050.
        pub time: String,
        /// A ground observer (WGS84): adds each body's azimuth and elevation.
        #[serde(default)]
        pub observer: Option<Viewpoint>,
    }
}

impl SkyRequest {
    /// Checks the time and the observer.
    fn check(&self, orientation: EarthOrientation) -> Result<(Instant, Option<(Site, Refraction)>), ApiError> {
        let time = sky_time(&self.time, "/time")?;
        let seen = self.observer.map(|o| o.site("/observer", Earth::Wgs84, orientation)).transpose()?;
        Ok((time, seen))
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
    /// With an observer: elevation of the body's centre, topocentric (WGS84
    /// up vector), degrees; the apparent one with the observer's `refraction`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub elevation_deg: Option<f64>,
    /// With an observer's `refraction`: the geometric elevation, degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub geometric_elevation_deg: Option<f64>,
}

impl SkyBody {
    fn new(body: &Body, rotation: &EarthRotation, seen: Option<&(Site, Refraction)>) -> Self {
        let ecef = rotation.position(&body.position_teme_km);
        let subpoint = ecef_to_geodetic(&ecef);
        let look = seen.map(|(site, _)| site.look_angles(&ecef, &Vector::zeros()));
        let elevations = seen.zip(look).map(|((_, refraction), l)| refraction.reported_deg(l.elevation_deg));
        Self {
            position_teme_km: body.position_teme_km.into(),
            distance_km: body.distance_km,
            right_ascension_deg: body.right_ascension_deg,
            declination_deg: body.declination_deg,
            subpoint: LatLon { lat_deg: subpoint.lat_deg, lon_deg: subpoint.lon_deg },
            azimuth_deg: look.map(|l| l.azimuth_deg),
            elevation_deg: elevations.map(|(apparent, _)| apparent),
            geometric_elevation_deg: elevations.and_then(|(_, geometric)| geometric),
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
    /// The Earth orientation of the subpoints and look angles.
    #[serde(flatten)]
    pub orientation: OrientationUsed,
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
/// Moon's phase; and, with an observer, azimuth and elevation (apparent, with
/// the geometric one beside it, when the observer has `refraction`).
#[utoipa::path(post, path = "/v1/sky", tag = "sky", operation_id = "compute_sky",
    request_body = SkyRequest, responses((status = 200, description = "The Sun and the Moon", body = SkyResponse)))]
pub async fn compute_sky(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<SkyRequest>,
) -> Result<Response, ApiError> {
    let orientation = state.orientation(request.earth_orientation);
    compute(&state, Pool::Own, move |job| {
        let (time, site) = request.check(orientation)?;
        let rotation = EarthRotation::at(time, orientation);
        job.admit(Work::evaluations(2), 0, "/time", "")?;
        let (sun, moon) = (sky::sun(time), sky::moon(time));
        let (phase_angle_deg, illuminated_fraction) = sky::moon_phase(&moon, &sun);
        Ok(Encoded::json(SkyResponse {
            time: time.to_string(),
            orientation: OrientationUsed::over(orientation, time, time),
            sun: SkyBody::new(&sun, &rotation, site.as_ref()),
            moon: SkyMoon {
                body: SkyBody::new(&moon, &rotation, site.as_ref()),
                phase_angle_deg,
                illuminated_fraction,
            },
        }))
    })
    .await
}

/// The routes of this resource.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(compute_sky))
}
