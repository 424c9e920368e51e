//! `POST /v1/attitude`: the thesis' Attitude_Estimation.

use axum::extract::State;
use axum::response::Response;
use nalgebra::UnitQuaternion;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;
use utoipa_axum::{router::OpenApiRouter, routes};

use crate::api::AppState;
use crate::api::http::body::ApiJson;
use crate::api::http::problem::ApiError;
use crate::api::runtime::compute::{Encoded, Pool, compute};
use crate::api::shared::header::SatelliteHeader;
use crate::api::shared::observer::LatLon;
use crate::api::shared::observer::{Location, elevation_mask};
use crate::api::shared::orientation::OrientationUsed;
use crate::api::shared::request::request;
use crate::api::shared::source::{EarthName, HasOrbitSource, state_at};
use crate::api::shared::time::optional_time;
use crate::attitude::{Target, attitude};
use crate::frames::EarthRotation;
use crate::time::Instant;
use crate::work::Work;

request! {
    /// An attitude request: point body X at a ground target.
    #[derive(Debug, Deserialize, ToSchema)]
    #[schema(example = json!({
        "tle": "Figure 26\n1 99999U 06001A 09314.00000000 -.00000000 00000-0 00000+0 0 0015\n2 99999 45.0000 000.0000 6000000 000.0000 000.0000 1.40273000 0018",
        "strict": false, "model": "kepler", "earth": "sphere",
        "time": "2009-11-10T02:00:00Z", "target": {"lat_deg": 40.0, "lon_deg": 60.0, "alt_m": 0}
    }))]
    pub struct AttitudeRequest {
        source: orbit,
        groups: [orientation],
        /// The time (RFC 3339); the element set's epoch when absent.
        #[serde(default)]
        pub time: Option<String>,
        /// The ground target.
        pub target: Location,
        /// Elevation mask at the target, degrees in [0, 90].
        #[serde(default = "crate::api::shared::observer::default_min_elevation")]
        #[schema(default = 0.0, minimum = 0.0, maximum = 90.0)]
        pub min_elevation_deg: f64,
        /// Earth model: visibility by the WGS84 vertical, or on the sphere the
        /// thesis' central-angle test (the geocentric vertical).
        #[serde(default)]
        pub earth: EarthName,
    }
}

impl AttitudeRequest {
    /// Checks the target and the mask; the time, if given.
    fn check(&self) -> Result<(Target, Option<Instant>), ApiError> {
        self.target.validate("/target")?;
        elevation_mask(self.min_elevation_deg, "/min_elevation_deg")?;
        let time = optional_time(self.time.as_deref(), "/time")?;
        let Location { lat_deg, lon_deg, alt_m } = self.target;
        Ok((Target { lat_deg, lon_deg, alt_m }, time))
    }
}

/// A Hamilton unit quaternion, scalar first, w ≥ 0, v_ref = q v_body q*.
#[derive(Debug, Serialize, ToSchema)]
pub struct Quaternion {
    /// Scalar part, ≥ 0.
    pub w: f64,
    /// Vector part, x.
    pub x: f64,
    /// Vector part, y.
    pub y: f64,
    /// Vector part, z.
    pub z: f64,
}

impl From<UnitQuaternion<f64>> for Quaternion {
    fn from(q: UnitQuaternion<f64>) -> Self {
        Self { w: q.w, x: q.i, y: q.j, z: q.k }
    }
}

/// The thesis' rotation sequence.
#[derive(Debug, Serialize, ToSchema)]
pub struct Rotations {
    /// Always "XZY": about body X, then the new Z, then the newest Y.
    pub sequence: String,
    /// First rotation, about body X, degrees.
    pub x_deg: f64,
    /// Second rotation, about the new Z, degrees in [−90, 90].
    pub z_deg: f64,
    /// Third rotation, about the newest Y, degrees.
    pub y_deg: f64,
}

/// The body axes in TEME.
#[derive(Debug, Serialize, ToSchema)]
pub struct BodyAxes {
    /// Body X (the boresight).
    pub x: [f64; 3],
    /// Body Y.
    pub y: [f64; 3],
    /// Body Z.
    pub z: [f64; 3],
}

/// The attitude solution.
#[derive(Debug, Serialize, ToSchema)]
pub struct AttitudeResponse {
    /// Which satellite.
    #[serde(flatten)]
    pub satellite: SatelliteHeader,
    /// The Earth orientation of the target's place in TEME.
    #[serde(flatten)]
    pub orientation: OrientationUsed,
    /// The time, RFC 3339.
    #[schema(format = DateTime)]
    pub time: String,
    /// Whether the target sees the satellite at or above the mask.
    pub visible: bool,
    /// When not visible: why.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// Elevation of the satellite seen from the target, degrees.
    pub target_elevation_deg: f64,
    /// Azimuth of the satellite seen from the target, degrees from north through east.
    pub target_azimuth_deg: f64,
    /// Angle at the Earth's centre between the satellite and the target, degrees.
    pub central_angle_deg: f64,
    /// λ = acos(ρ cos ε / r) − ε for the target's distance ρ from the centre and the
    /// mask ε, degrees: on the sphere the thesis' access-area radius.
    pub max_central_angle_deg: f64,
    /// The sub-satellite point.
    pub subpoint: LatLon,
    /// Distance from the satellite to the target, km.
    pub slant_range_km: f64,
    /// Angle between nadir and the target direction, degrees: the slew of the
    /// minimum-slew solution.
    pub off_nadir_deg: f64,
    /// When visible: the thesis' angles decomposing the solution, C = C0·Rx(x)·Rz(z)·Ry(y).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotations: Option<Rotations>,
    /// When visible: body → LVLH.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub quaternion_body_to_lvlh: Option<Quaternion>,
    /// When visible: body → TEME.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub quaternion_body_to_teme: Option<Quaternion>,
    /// When visible: the body axes as TEME unit vectors.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub body_axes_teme: Option<BodyAxes>,
    /// When visible: angle between the target direction and the body X axis rebuilt
    /// from the three angles, degrees (the thesis' check).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pointing_error_deg: Option<f64>,
}

/// Point the boresight at a target (Attitude_Estimation).
///
/// Decides whether the target sees the satellite (elevation ≥ `min_elevation_deg`;
/// on the sphere this is the thesis' central-angle test). If it does, returns the
/// minimum-slew rotation that takes body X from nadir onto the target.
///
/// Frames: LVLH is the thesis' orbital frame, O3 = −r/|r|, O2 = −(r × v)/|r × v|,
/// O1 = O2 × O3 (CCSDS LVLH). The zero attitude is nadir pointing: body X = O3,
/// Y = O1, Z = O2. Quaternions are Hamilton, scalar first, w ≥ 0, with
/// v_ref = q v_body q*. `rotations` decomposes the same rotation as the thesis'
/// sequence, C = C0·Rx(x)·Rz(z)·Ry(y). A target out of view is a 200 with
/// `visible: false`, the numbers that say why and a `reason`.
#[utoipa::path(post, path = "/v1/attitude", tag = "attitude", operation_id = "compute_attitude",
    request_body = AttitudeRequest, responses((status = 200, description = "The solution", body = AttitudeResponse)))]
pub async fn compute_attitude(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<AttitudeRequest>,
) -> Result<Response, ApiError> {
    let orientation = state.orientation(request.earth_orientation);
    compute(&state, Pool::Own, move |job| {
        let (target, time) = request.check()?;
        let (set, propagator) = request.source().propagator(job)?;
        let time = time.unwrap_or(set.epoch);
        let teme = state_at(job, &propagator, time, Work::default())?;
        let rotation = EarthRotation::at(time, orientation);
        let solution = attitude(&teme, &rotation, target, request.earth.into(), request.min_elevation_deg);
        let reason = (!solution.visible).then(|| {
            format!(
                "the target sees the satellite at {:.3}° elevation, below the {}° mask (central angle {:.3}° against at most {:.3}°)",
                solution.target_elevation_deg,
                request.min_elevation_deg,
                solution.central_angle_deg,
                solution.max_central_angle_deg
            )
        });
        let pointing = solution.pointing;
        Ok(Encoded::json(AttitudeResponse {
            satellite: SatelliteHeader::of(&set),
            orientation: OrientationUsed::over(orientation, time, time),
            time: time.to_string(),
            visible: solution.visible,
            reason,
            target_elevation_deg: solution.target_elevation_deg,
            target_azimuth_deg: solution.target_azimuth_deg,
            central_angle_deg: solution.central_angle_deg,
            max_central_angle_deg: solution.max_central_angle_deg,
            subpoint: LatLon { lat_deg: solution.subpoint.lat_deg, lon_deg: solution.subpoint.lon_deg },
            slant_range_km: solution.slant_range_km,
            off_nadir_deg: solution.off_nadir_deg,
            rotations: pointing.map(|p| Rotations {
                sequence: "XZY".to_owned(),
                x_deg: p.xzy_deg[0],
                z_deg: p.xzy_deg[1],
                y_deg: p.xzy_deg[2],
            }),
            quaternion_body_to_lvlh: pointing.map(|p| p.body_to_lvlh.into()),
            quaternion_body_to_teme: pointing.map(|p| p.body_to_teme.into()),
            body_axes_teme: pointing.map(|p| BodyAxes {
                x: p.body_axes_teme[0].into(),
                y: p.body_axes_teme[1].into(),
                z: p.body_axes_teme[2].into(),
            }),
            pointing_error_deg: pointing.map(|p| p.pointing_error_deg),
        }))
    })
    .await
}

/// The routes of this resource.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(compute_attitude))
}
