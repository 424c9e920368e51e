//! Pointing the boresight (body X) at a ground target (the thesis'
//! Attitude_Estimation).
//!
//! Frames (docs/conventions.md §2, normative): LVLH is the thesis' orbital frame, O3 = −r/|r|
//! (towards the Earth's centre), O2 = −(r × v)/|r × v| (opposite the orbit
//! normal), O1 = O2 × O3 (≈ the velocity on a circular orbit), the CCSDS LVLH.
//! The zero attitude is nadir pointing: body X = O3, Y = O1, Z = O2, whose
//! body→LVLH matrix C0 has the columns (0,0,1), (1,0,0), (0,1,0). The solution is
//! the shortest-arc rotation S taking body X from nadir to the unit vector d from
//! the satellite to the target, C = S·C0; quaternions are Hamilton, scalar first,
//! w ≥ 0, with v_ref = q v_body q*. The thesis' angles decompose the same C as
//! C = C0·Rx(x)·Rz(z)·Ry(y): intrinsic rotations about body X, the new Z, the
//! newest Y.

use nalgebra::{Matrix3, Rotation3, Unit, UnitQuaternion};

use crate::frames::{Earth, EarthRotation, Geodetic, Site, Vector};
use crate::propagate::StateVector;

/// A ground target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// Latitude, degrees (geodetic on WGS84, geocentric on the sphere).
    pub lat_deg: f64,
    /// Longitude, degrees east.
    pub lon_deg: f64,
    /// Height above the model surface, m.
    pub alt_m: f64,
}

/// The attitude that points body X at a visible target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pointing {
    /// Body → LVLH rotation.
    pub body_to_lvlh: UnitQuaternion<f64>,
    /// Body → TEME rotation.
    pub body_to_teme: UnitQuaternion<f64>,
    /// Body X, Y and Z axes in TEME.
    pub body_axes_teme: [Vector; 3],
    /// The thesis' angles [x, z, y], degrees, applied in that order.
    pub xzy_deg: [f64; 3],
    /// Angle between the target direction and the body X rebuilt from the three
    /// angles, degrees (the thesis' check).
    pub pointing_error_deg: f64,
}

/// An attitude request's answer: visibility, the geometry, and the pointing when
/// the target is in view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeSolution {
    /// Whether the target sees the satellite at or above the mask.
    pub visible: bool,
    /// Elevation of the satellite seen from the target, degrees.
    pub target_elevation_deg: f64,
    /// Azimuth of the satellite seen from the target, degrees in [0, 360).
    pub target_azimuth_deg: f64,
    /// Angle at the Earth's centre between the satellite and the target, degrees.
    pub central_angle_deg: f64,
    /// The largest central angle at which a point at the target's distance from
    /// the centre sees the satellite at the mask, spherical formula
    /// λ = acos(ρ cos ε / r) − ε, degrees (on the sphere at height 0: the thesis' λ).
    pub max_central_angle_deg: f64,
    /// The sub-satellite point.
    pub subpoint: Geodetic,
    /// Distance from the satellite to the target, km.
    pub slant_range_km: f64,
    /// Angle between nadir and the target direction, degrees (= the slew angle).
    pub off_nadir_deg: f64,
    /// The pointing, when visible.
    pub pointing: Option<Pointing>,
}

/// The zero attitude's body → LVLH matrix: body X = O3, Y = O1, Z = O2.
pub fn zero_attitude() -> Rotation3<f64> {
    Rotation3::from_matrix_unchecked(Matrix3::new(0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0))
}

/// The LVLH → TEME rotation (columns O1, O2, O3) of a TEME state.
pub fn lvlh_to_teme(state: &StateVector) -> Rotation3<f64> {
    let o3 = -state.position_km.normalize();
    let o2 = -state.position_km.cross(&state.velocity_km_s).normalize();
    let o1 = o2.cross(&o3);
    Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[o1, o2, o3]))
}

/// Angle between two vectors in radians, by atan2 (exact near 0 and π).
pub fn angle_between(a: &Vector, b: &Vector) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

/// C0·Rx(x)·Rz(z)·Ry(y) for angles in degrees: the body → LVLH rotation of the
/// thesis' sequence.
pub fn from_xzy_deg(xzy_deg: [f64; 3]) -> Rotation3<f64> {
    let [x, z, y] = xzy_deg.map(f64::to_radians);
    zero_attitude()
        * Rotation3::from_axis_angle(&Vector::x_axis(), x)
        * Rotation3::from_axis_angle(&Vector::z_axis(), z)
        * Rotation3::from_axis_angle(&Vector::y_axis(), y)
}

/// The thesis' angles [x, z, y] in degrees of a body → LVLH rotation, z in
/// [−90°, 90°]. At z = ±90° (the sequence's singularity) x is set to 0 and y takes
/// the whole rotation about the then-common axis.
pub fn to_xzy_deg(body_to_lvlh: &Rotation3<f64>) -> [f64; 3] {
    // M = C0ᵀ C = Rx(x) Rz(z) Ry(y) = [[cz cy, −sz, cz sy], [·, cx cz, ·], [·, sx cz, ·]].
    let m = zero_attitude().inverse() * body_to_lvlh;
    let m = m.matrix();
    let z = (-m[(0, 1)]).clamp(-1.0, 1.0).asin();
    let (x, y) = if z.cos() > 1e-12 {
        (m[(2, 1)].atan2(m[(1, 1)]), m[(0, 2)].atan2(m[(0, 0)]))
    } else {
        (0.0, (-m[(2, 0)]).atan2(m[(2, 2)]))
    };
    [x.to_degrees(), z.to_degrees(), y.to_degrees()]
}

/// The canonical sign: w ≥ 0.
fn canonical(q: UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    if q.w < 0.0 { Unit::new_unchecked(-q.into_inner()) } else { q }
}

/// Solves the attitude that points body X at `target` from the TEME `state`, the
/// Earth turned by `rotation` (TEME → ECEF at the state's time), with
/// visibility by elevation ≥ `min_elevation_deg` on `earth`.
///
/// # Example
/// The hand-worked case of docs/conventions.md, "Attitude frames": a satellite at (7000, 0, 0) km moving along +Y,
/// GMST = 0, a target at 10°N 0°E on the sphere. The shortest arc turns body X by
/// θ about O1 = body Y, so the thesis' angles are (0, 0, θ).
/// ```
/// use nalgebra::{Quaternion, UnitQuaternion, Vector3};
/// use satrack::{attitude::{attitude, Target}, frames::{Earth, EarthRotation, Vector}, propagate::StateVector};
/// let state = StateVector { position_km: Vector::new(7000.0, 0.0, 0.0), velocity_km_s: Vector::new(0.0, 7.5, 0.0) };
/// let solution = attitude(&state, &EarthRotation::new(0.0), Target { lat_deg: 10.0, lon_deg: 0.0, alt_m: 0.0 }, Earth::Sphere, 0.0);
/// let (s, c) = 10f64.to_radians().sin_cos();
/// let theta = (6378.137 * s).atan2(7000.0 - 6378.137 * c);
/// assert!((theta.to_degrees() - 57.02).abs() < 0.005);
/// assert!((solution.off_nadir_deg - theta.to_degrees()).abs() < 1e-12);
/// let pointing = solution.pointing.expect("in view");
/// let [x, z, y] = pointing.xzy_deg;
/// assert!(x.abs() < 1e-12 && z.abs() < 1e-12 && (y - theta.to_degrees()).abs() < 1e-12);
/// let q0 = UnitQuaternion::from_quaternion(Quaternion::new(0.5, -0.5, -0.5, -0.5));
/// let slew = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), theta);
/// assert!(pointing.body_to_lvlh.angle_to(&(slew * q0)) < 1e-12);
/// assert!(pointing.pointing_error_deg < 1e-12);
/// ```
pub fn attitude(
    state: &StateVector,
    rotation: &EarthRotation,
    target: Target,
    earth: Earth,
    min_elevation_deg: f64,
) -> AttitudeSolution {
    let (r_ecef, v_ecef) = rotation.teme_to_ecef(&state.position_km, &state.velocity_km_s);
    let site = Site::new(earth, target.lat_deg, target.lon_deg, target.alt_m);
    let look = site.look_angles(&r_ecef, &v_ecef);
    let target_teme = rotation.position_in_teme(&site.position_km);
    let r = state.position_km;
    let line_of_sight = target_teme - r;
    let d = line_of_sight.normalize();
    let lvlh = lvlh_to_teme(state);
    let d_lvlh = lvlh.inverse() * d;
    let nadir = Vector::z(); // O3 in LVLH components
    let off_nadir = angle_between(&nadir, &d_lvlh);
    let target_radius = site.position_km.norm();
    let mask = min_elevation_deg.to_radians();
    let max_central = (target_radius * mask.cos() / r.norm()).clamp(-1.0, 1.0).acos() - mask;
    let visible = look.elevation_deg >= min_elevation_deg;
    let pointing = visible.then(|| {
        let axis = nadir.cross(&d_lvlh);
        let slew = if axis.norm() < 1e-15 {
            UnitQuaternion::identity()
        } else {
            UnitQuaternion::from_axis_angle(&Unit::new_normalize(axis), off_nadir)
        };
        let body_to_lvlh = slew * UnitQuaternion::from_rotation_matrix(&zero_attitude());
        let body_to_teme = UnitQuaternion::from_rotation_matrix(&lvlh) * body_to_lvlh;
        let xzy_deg = to_xzy_deg(&body_to_lvlh.to_rotation_matrix());
        let rebuilt = from_xzy_deg(xzy_deg) * Vector::x();
        Pointing {
            body_to_lvlh: canonical(body_to_lvlh),
            body_to_teme: canonical(body_to_teme),
            body_axes_teme: [body_to_teme * Vector::x(), body_to_teme * Vector::y(), body_to_teme * Vector::z()],
            xzy_deg,
            pointing_error_deg: angle_between(&rebuilt, &d_lvlh).to_degrees(),
        }
    });
    AttitudeSolution {
        visible,
        target_elevation_deg: look.elevation_deg,
        target_azimuth_deg: look.azimuth_deg,
        central_angle_deg: angle_between(&r_ecef, &site.position_km).to_degrees(),
        max_central_angle_deg: max_central.to_degrees(),
        subpoint: earth.subpoint(&r_ecef),
        slant_range_km: line_of_sight.norm(),
        off_nadir_deg: off_nadir.to_degrees(),
        pointing,
    }
}
