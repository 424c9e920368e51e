//! Reference frames: TEME → ITRF (or the pseudo-Earth-fixed frame), ECEF ⇄
//! WGS84 geodetic, the thesis' spherical Earth, and topocentric look angles.
//!
//! ECEF is TEME rotated about Z by GMST (IAU-82) at UT1, then by the polar
//! motion into the ITRF: Vallado et al. 2006 (AIAA 2006-6753) §6, `teme2ecef`,
//! with the IERS values of [`crate::eop`]. With [`EarthOrientation::None`]
//! UT1 = UTC and the pole is not moved: the pseudo-Earth-fixed frame, whose
//! pole differs from the ITRF's by some tenths of an arcsecond and whose
//! longitudes by up to 0.9 s of rotation (docs/conventions.md, "Frames").
//!
//! The functions called once per sample take their sines and arctangents from
//! the `libm` crate (musl's algorithms, within 1 ulp) rather than from the
//! platform's libm: glibc's versions save and restore the rounding mode around
//! every call, which cost about 10 ns of a 280 ns ephemeris point.

use nalgebra::{Matrix3, Vector3};

use crate::constants::{EARTH_RADIUS_KM, EARTH_ROTATION_RAD_S, WGS84_A_KM, WGS84_B_KM, WGS84_E2};
pub use crate::eop::EarthOrientation;
use crate::time::Instant;

/// A 3-vector in km or km/s, in the frame its name says.
pub type Vector = Vector3<f64>;

/// The Earth model for latitudes, heights and the local vertical.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Earth {
    /// WGS84 ellipsoid: geodetic latitude and ellipsoidal height.
    #[default]
    Wgs84,
    /// The thesis' sphere of radius 6378.137 km: geocentric latitude.
    Sphere,
}

/// A point given by latitude, longitude and height over the Earth model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geodetic {
    /// Latitude in degrees: geodetic on WGS84, geocentric on the sphere.
    pub lat_deg: f64,
    /// Longitude in degrees, [−180, 180).
    pub lon_deg: f64,
    /// Height above the ellipsoid or sphere, km.
    pub alt_km: f64,
}

/// Rotates a TEME state into ECEF at sidereal angle `gmst_rad`.
///
/// r_ecef = R3(θ) r_teme; v_ecef = R3(θ) v_teme − ω × r_ecef, with
/// ω = 7.292115146706979e-5 rad/s (Vallado, `teme2ecef`, polar motion omitted).
#[inline]
pub fn teme_to_ecef(position_km: &Vector, velocity_km_s: &Vector, gmst_rad: f64) -> (Vector, Vector) {
    EarthRotation::new(gmst_rad).teme_to_ecef(position_km, velocity_km_s)
}

/// A TEME position alone in ECEF at sidereal angle `gmst_rad`: the rotation
/// of [`teme_to_ecef`], for what has no velocity asked of it (the Sun, the
/// Moon), and with −`gmst_rad`, an ECEF position in TEME.
#[inline]
pub fn position_teme_to_ecef(position_km: &Vector, gmst_rad: f64) -> Vector {
    EarthRotation::new(gmst_rad).position(position_km)
}

/// TEME → ECEF at one instant: the rotation by the sidereal angle, its sine
/// and cosine computed once for the many states of a catalog at one time, and
/// the polar motion where the Earth orientation has one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EarthRotation {
    angle_rad: f64,
    sin: f64,
    cos: f64,
    /// The Earth's rotation rate, rad/s: 7.292115146706979e-5 (1 − LOD/86400).
    rate_rad_s: f64,
    /// Wᵀ, PEF → ITRF, where the pole is moved.
    pole: Option<Matrix3<f64>>,
}

impl EarthRotation {
    /// The rotation at sidereal angle `gmst_rad`, with the nominal rotation
    /// rate and no polar motion.
    #[inline]
    pub fn new(gmst_rad: f64) -> Self {
        let (sin, cos) = libm::sincos(gmst_rad);
        Self { angle_rad: gmst_rad, sin, cos, rate_rad_s: EARTH_ROTATION_RAD_S, pole: None }
    }

    /// The rotation at `time` as `orientation` has it: GMST at UT1 = UTC +
    /// (UT1 − UTC), the rate corrected by the length of day, and the polar
    /// motion W = R2(x_p) R1(y_p) (IERS Conventions 2010, Eq. 5.3, s′
    /// neglected: 0.05 mas a century), r_ITRF = Wᵀ r_PEF.
    #[inline]
    pub fn at(time: Instant, orientation: EarthOrientation) -> Self {
        match orientation {
            EarthOrientation::None => Self::new(time.gmst_rad()),
            EarthOrientation::Iers(_) => {
                let eop = orientation.at(time);
                let (sx, cx) = small_sincos(eop.x_pole_rad);
                let (sy, cy) = small_sincos(eop.y_pole_rad);
                #[rustfmt::skip]
                let pole = Matrix3::new(
                    cx, 0.0, sx,
                    sx * sy, cy, -cx * sy,
                    -sx * cy, sy, cx * cy,
                );
                Self {
                    rate_rad_s: EARTH_ROTATION_RAD_S * (1.0 - eop.lod_s / 86_400.0),
                    pole: Some(pole),
                    ..Self::new(time.gmst_ut1_rad(eop.ut1_minus_utc_s))
                }
            }
        }
    }

    /// Whether the polar motion is applied: ITRF rather than the
    /// pseudo-Earth-fixed frame.
    #[inline]
    pub fn moves_the_pole(&self) -> bool {
        self.pole.is_some()
    }

    /// The sidereal angle at UT1, radians.
    #[inline]
    pub fn angle_rad(&self) -> f64 {
        self.angle_rad
    }

    /// A TEME state in ECEF: r = Wᵀ R3(θ) r_teme; v = Wᵀ (R3(θ) v_teme − ω × R3(θ) r_teme).
    #[inline]
    pub fn teme_to_ecef(&self, position_km: &Vector, velocity_km_s: &Vector) -> (Vector, Vector) {
        let r = self.spin(position_km);
        let v = self.spin(velocity_km_s) - Vector::new(-self.rate_rad_s * r.y, self.rate_rad_s * r.x, 0.0);
        match &self.pole {
            None => (r, v),
            Some(pole) => (pole * r, pole * v),
        }
    }

    /// A TEME position in ECEF.
    #[inline]
    pub fn position(&self, position_km: &Vector) -> Vector {
        let r = self.spin(position_km);
        match &self.pole {
            None => r,
            Some(pole) => pole * r,
        }
    }

    /// An ECEF position in TEME: the inverse of [`EarthRotation::position`].
    #[inline]
    pub fn position_in_teme(&self, position_km: &Vector) -> Vector {
        let r = match &self.pole {
            None => *position_km,
            Some(pole) => pole.transpose() * position_km,
        };
        self.unspin(&r)
    }

    /// An ECEF state in TEME: the inverse of [`EarthRotation::teme_to_ecef`].
    #[inline]
    pub fn state_in_teme(&self, position_km: &Vector, velocity_km_s: &Vector) -> (Vector, Vector) {
        let (r, v) = match &self.pole {
            None => (*position_km, *velocity_km_s),
            Some(pole) => (pole.transpose() * position_km, pole.transpose() * velocity_km_s),
        };
        let v = v + Vector::new(-self.rate_rad_s * r.y, self.rate_rad_s * r.x, 0.0);
        (self.unspin(&r), self.unspin(&v))
    }

    /// R3(−θ) r: PEF → TEME.
    #[inline]
    fn unspin(&self, r: &Vector) -> Vector {
        let (sin, cos) = (self.sin, self.cos);
        Vector::new(cos * r.x - sin * r.y, sin * r.x + cos * r.y, r.z)
    }

    /// R3(θ) r: TEME → PEF.
    #[inline]
    fn spin(&self, position_km: &Vector) -> Vector {
        let (sin, cos) = (self.sin, self.cos);
        Vector::new(
            cos * position_km.x + sin * position_km.y,
            -sin * position_km.x + cos * position_km.y,
            position_km.z,
        )
    }
}

/// TEME → GCRF at one instant.
///
/// TEME's pole is the celestial intermediate pole and its x axis the mean
/// equinox along TEME's equator, GMST's origin; the CIO, the origin of the
/// Earth rotation angle θ_ERA, lies on the same equator. So
/// r_CIRS = R3(a) r_TEME with a = θ_GMST − θ_ERA, both at UT1, and
/// r_GCRS = C(X + dX, Y + dY, s)ᵀ r_CIRS with X, Y, s of the IAU 2006/2000A
/// precession-nutation (SOFA's `xys06a` and `c2ixys`, from the `sofars`
/// crate) and the series' celestial pole offsets. This is the ITRF chain of
/// [`EarthRotation::at`] continued from the ITRF to the GCRS (IERS
/// Conventions 2010, Eq. 5.1), the polar motion cancelling on the way; with
/// [`EarthOrientation::None`], UT1 = UTC and dX = dY = 0. It lands within
/// 5 cm of the IAU-76/FK5 reduction (IAU 1976 precession, IAU 1980
/// nutation, the equation of the equinoxes) with the IERS's IAU 1980 offsets
/// dψ, dε, which the series does not carry.
///
/// TEME turns against the GCRF with the precession in right ascension,
/// ȧ = 7.1e-12 rad/s, which the velocity carries (0.05 mm/s at LEO); the
/// pole's own precession and nutation, a few 1e-12 rad/s, are left out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GcrfRotation {
    /// r_GCRS = Q r_TEME.
    q: Matrix3<f64>,
    /// ȧ, rad/s.
    spin_rad_s: f64,
}

impl GcrfRotation {
    /// The rotation at `time` under `orientation` (36 µs, the cost of about
    /// 180 propagations: [`GcrfTrack`] interpolates it for many samples).
    pub fn at(time: Instant, orientation: EarthOrientation) -> Self {
        Self::with_pole(time, orientation, celestial_pole(time))
    }

    /// The rotation with the pole's X, Y and the CIO locator s at `time` given.
    fn with_pole(time: Instant, orientation: EarthOrientation, [x, y, s]: [f64; 3]) -> Self {
        let eop = orientation.at(time);
        let c = sofars::pnp::c2ixys(x + eop.dx_rad, y + eop.dy_rad, s);
        let (whole, fraction) = time.julian_date();
        let era = sofars::erst::era00(whole, fraction + eop.ut1_minus_utc_s / 86_400.0);
        let (sin, cos) = libm::sincos(time.gmst_ut1_rad(eop.ut1_minus_utc_s) - era);
        #[rustfmt::skip]
        let spin = Matrix3::new(
            cos, sin, 0.0,
            -sin, cos, 0.0,
            0.0, 0.0, 1.0,
        );
        // GMST's rate less the ERA's: 8640184.812866 s + 0.186208 s T per
        // Julian century of 3 155 760 000 s, against 0.00273781191135448 turns a day.
        let t = time.tt_julian_centuries();
        let gmst_rate = 1.0 + (8_640_184.812_866 + 0.186_208 * t) / 3_155_760_000.0;
        let spin_rad_s = (gmst_rate - 1.002_737_811_911_354_5) * std::f64::consts::TAU / 86_400.0;
        Self { q: Matrix3::from_fn(|i, j| c[j][i]) * spin, spin_rad_s }
    }

    /// A TEME position in the GCRF.
    #[inline]
    pub fn position(&self, position_km: &Vector) -> Vector {
        self.q * position_km
    }

    /// A GCRF state in TEME: the inverse of [`GcrfRotation::state`].
    #[inline]
    pub fn state_in_teme(&self, position_km: &Vector, velocity_km_s: &Vector) -> (Vector, Vector) {
        let (r, v) = (self.q.transpose() * position_km, self.q.transpose() * velocity_km_s);
        (r, v + Vector::new(-self.spin_rad_s * r.y, self.spin_rad_s * r.x, 0.0))
    }

    /// A TEME state in the GCRF: r = Q r_TEME, v = Q (v_TEME − ȧ ẑ × r_TEME).
    #[inline]
    pub fn state(&self, position_km: &Vector, velocity_km_s: &Vector) -> (Vector, Vector) {
        let spun = Vector::new(-self.spin_rad_s * position_km.y, self.spin_rad_s * position_km.x, 0.0);
        (self.q * position_km, self.q * (velocity_km_s - spun))
    }
}

/// EME2000 → GCRF: the transpose of the frame bias B (IERS Conventions
/// 2003, SOFA's `bp00`), r_GCRF = Bᵀ r_EME2000; a rotation of 23 mas.
pub fn eme2000_to_gcrf() -> Matrix3<f64> {
    let (bias, _, _) = sofars::pnp::bp00(2_451_545.0, 0.0);
    Matrix3::from_fn(|i, j| bias[j][i])
}

/// X, Y of the celestial intermediate pole in the GCRS and the CIO locator
/// s at `time`, radians: IAU 2006/2000A, SOFA's `xys06a`.
fn celestial_pole(time: Instant) -> [f64; 3] {
    const J2000_JD: f64 = 2_451_545.0;
    let (x, y, s) = sofars::pnp::xys06a(J2000_JD, time.tt_seconds_since_j2000() / 86_400.0);
    [x, y, s]
}

/// [`GcrfRotation`]s over a span: the celestial pole's X, Y, s computed
/// every three hours and interpolated between by Lagrange's cubic through the
/// four nodes around each time (within 2 µas of the series: the shortest of
/// its terms above 0.1 mas have periods of 5 days and more), the rest exact.
#[derive(Debug, Clone, PartialEq)]
pub struct GcrfTrack {
    start: Instant,
    nodes: Vec<[f64; 3]>,
}

impl GcrfTrack {
    /// Seconds between nodes.
    pub const STEP_S: f64 = 10_800.0;

    /// A track covering `start` to `stop`.
    pub fn new(start: Instant, stop: Instant) -> Self {
        let first = start.checked_add_seconds(-Self::STEP_S).unwrap_or(start);
        let nodes = (0..Self::node_count(start, stop))
            .map_while(|k| first.checked_add_seconds(k as f64 * Self::STEP_S))
            .map(celestial_pole)
            .collect();
        Self { start: first, nodes }
    }

    /// How many nodes [`GcrfTrack::new`] computes for the span, each the cost
    /// of one [`GcrfRotation::at`]: one before `start`, two after `stop`.
    pub fn node_count(start: Instant, stop: Instant) -> u64 {
        (stop.seconds_since(start).max(0.0) / Self::STEP_S).ceil() as u64 + 4
    }

    /// The rotation at `time` under `orientation`: exact outside the track.
    pub fn at(&self, time: Instant, orientation: EarthOrientation) -> GcrfRotation {
        let offset = time.seconds_since(self.start) / Self::STEP_S;
        let i = offset.floor() - 1.0;
        if !(i >= 0.0 && i + 3.0 < self.nodes.len() as f64) {
            return GcrfRotation::at(time, orientation);
        }
        let (i, f) = (i as usize, offset - i);
        let nodes = &self.nodes[i..i + 4];
        // Lagrange's weights through the nodes 0, 1, 2, 3 at f ∈ [1, 2).
        let weights = [
            -(f - 1.0) * (f - 2.0) * (f - 3.0) / 6.0,
            f * (f - 2.0) * (f - 3.0) / 2.0,
            -f * (f - 1.0) * (f - 3.0) / 2.0,
            f * (f - 1.0) * (f - 2.0) / 6.0,
        ];
        let pole = std::array::from_fn(|q| nodes.iter().zip(weights).map(|(node, w)| w * node[q]).sum());
        GcrfRotation::with_pole(time, orientation, pole)
    }
}

/// The sine and cosine of an angle of some arcseconds, by their series to
/// x⁵ and x⁴ (exact in f64 below 1e-3 rad; the pole stays within 1e-5).
#[inline]
fn small_sincos(x: f64) -> (f64, f64) {
    let x2 = x * x;
    (x * (1.0 - x2 / 6.0 * (1.0 - x2 / 20.0)), 1.0 - x2 / 2.0 * (1.0 - x2 / 12.0))
}

/// Longitude of an ECEF vector in degrees, [−180, 180).
#[inline]
pub fn longitude_deg(r: &Vector) -> f64 {
    let lon = libm::atan2(r.y, r.x).to_degrees();
    if lon >= 180.0 { lon - 360.0 } else { lon }
}

/// Normalises any longitude in degrees to [−180, 180).
#[inline]
pub fn normalize_longitude_deg(lon_deg: f64) -> f64 {
    // floor rather than rem_euclid: the same result without a call to fmod.
    let lon = lon_deg - 360.0 * libm::floor((lon_deg + 180.0) / 360.0);
    if lon >= 180.0 { lon - 360.0 } else { lon }
}

/// WGS84 geodetic coordinates of an ECEF position.
///
/// One round of Bowring's method (Survey Review 23:323, 1976) from his 1985
/// starting value (Survey Review 28:202): tan β₀ = (b z / a p)(1 + e′² b / r),
/// then tan φ = (z + e′² b sin³β₀) / (p − e² a cos³β₀) and
/// h = p cos φ + z sin φ − a √(1 − e² sin²φ), which stays exact at the poles.
/// From 100 km below the ellipsoid to 2 000 000 km above it this leaves at most
/// 2e-11° in latitude and 1e-3 mm in height (checked by round trips through
/// [`geodetic_to_ecef`] in a unit test and a property test); further out the
/// starting value tends to the exact one. The classic start tan β₀ = a z / (b p)
/// would leave 5e-7° at 5000–36000 km after one round. The pairs are kept
/// unnormalised (only their ratios matter), so the round costs one square root
/// and no division, and the only transcendental function is the final arctangent.
///
/// # Example
/// ```
/// use satrack::frames::{ecef_to_geodetic, geodetic_to_ecef};
/// let r = geodetic_to_ecef(-30.0346, -51.2177, 0.010);
/// let g = ecef_to_geodetic(&r);
/// assert!((g.lat_deg + 30.0346).abs() < 1e-10 && (g.alt_km - 0.010).abs() < 1e-9);
/// ```
#[inline]
pub fn ecef_to_geodetic(r: &Vector) -> Geodetic {
    let (lat_deg, alt_km) = wgs84_latitude_height(r.x * r.x + r.y * r.y, r.z);
    Geodetic { lat_deg, lon_deg: longitude_deg(r), alt_km }
}

/// Geodetic latitude (degrees) and height (km) from the squared distance to the
/// polar axis `rho2` and the height `z` above the equatorial plane — the two
/// quantities the Earth's rotation leaves unchanged.
#[inline]
fn wgs84_latitude_height(rho2: f64, z: f64) -> (f64, f64) {
    const A: f64 = WGS84_A_KM;
    const B: f64 = WGS84_B_KM;
    const EP2: f64 = WGS84_E2 / (1.0 - WGS84_E2);
    let p = rho2.sqrt();
    let r = (rho2 + z * z).sqrt();
    // tan β₀ as the pair (s, c), i.e. both sides times a p r: finite at the poles.
    let (s, c) = (B * z * (r + EP2 * B), A * p * r);
    let n2 = s * s + c * c;
    let n3 = n2 * n2.sqrt();
    // tan φ as the pair (num, den), both sides times n³ = (s² + c²)^(3/2).
    let num = z * n3 + EP2 * B * s * s * s;
    let den = p * n3 - WGS84_E2 * A * c * c * c;
    let inverse_norm = 1.0 / (num * num + den * den).sqrt();
    let (sin_phi, cos_phi) = (num * inverse_norm, den * inverse_norm);
    // den > 0 off the axis, and num/den = ±∞ on it gives ±90°: atan suffices.
    (libm::atan(num / den).to_degrees(), p * cos_phi + z * sin_phi - A * (1.0 - WGS84_E2 * sin_phi * sin_phi).sqrt())
}

/// ECEF position of a WGS84 geodetic point (latitude and longitude in degrees,
/// height in km).
pub fn geodetic_to_ecef(lat_deg: f64, lon_deg: f64, alt_km: f64) -> Vector {
    let (sin_lat, cos_lat) = lat_deg.to_radians().sin_cos();
    let (sin_lon, cos_lon) = lon_deg.to_radians().sin_cos();
    let n = WGS84_A_KM / (1.0 - WGS84_E2 * sin_lat * sin_lat).sqrt();
    Vector::new(
        (n + alt_km) * cos_lat * cos_lon,
        (n + alt_km) * cos_lat * sin_lon,
        (n * (1.0 - WGS84_E2) + alt_km) * sin_lat,
    )
}

impl Earth {
    /// Latitude, longitude and height of an ECEF position over this Earth model.
    #[inline]
    pub fn subpoint(self, r: &Vector) -> Geodetic {
        match self {
            Earth::Wgs84 => ecef_to_geodetic(r),
            Earth::Sphere => Geodetic {
                lat_deg: libm::atan2(r.z, r.xy().norm()).to_degrees(),
                lon_deg: longitude_deg(r),
                alt_km: r.norm() - EARTH_RADIUS_KM,
            },
        }
    }

    /// The sub-satellite point of a TEME position under `rotation`: without
    /// polar motion, longitude = right ascension − GMST (the thesis'
    /// View_SSP), latitude and height from the distances to the axis and the
    /// equator, which the Earth's rotation does not change (the same as
    /// [`Earth::subpoint`] of the ECEF position, without rotating it); with
    /// it, [`Earth::subpoint`] of the ITRF position.
    #[inline]
    pub fn subpoint_of_teme(self, r_teme: &Vector, rotation: &EarthRotation) -> Geodetic {
        if rotation.pole.is_some() {
            return self.subpoint(&rotation.position(r_teme));
        }
        let gmst_rad = rotation.angle_rad;
        let lon_deg = normalize_longitude_deg((libm::atan2(r_teme.y, r_teme.x) - gmst_rad).to_degrees());
        let rho2 = r_teme.x * r_teme.x + r_teme.y * r_teme.y;
        let (lat_deg, alt_km) = match self {
            Earth::Wgs84 => wgs84_latitude_height(rho2, r_teme.z),
            Earth::Sphere => (libm::atan2(r_teme.z, rho2.sqrt()).to_degrees(), r_teme.norm() - EARTH_RADIUS_KM),
        };
        Geodetic { lat_deg, lon_deg, alt_km }
    }

    /// ECEF position of a point at `lat_deg`, `lon_deg`, `alt_km` over this model.
    pub fn to_ecef(self, lat_deg: f64, lon_deg: f64, alt_km: f64) -> Vector {
        match self {
            Earth::Wgs84 => geodetic_to_ecef(lat_deg, lon_deg, alt_km),
            Earth::Sphere => up_vector(lat_deg, lon_deg) * (EARTH_RADIUS_KM + alt_km),
        }
    }
}

/// The unit vector at latitude `lat_deg` and longitude `lon_deg` normal to the
/// model surface: the geodetic up on WGS84, the radial one on the sphere (where
/// the latitude is geocentric); both take the same form.
fn up_vector(lat_deg: f64, lon_deg: f64) -> Vector {
    let (sin_lat, cos_lat) = lat_deg.to_radians().sin_cos();
    let (sin_lon, cos_lon) = lon_deg.to_radians().sin_cos();
    Vector::new(cos_lat * cos_lon, cos_lat * sin_lon, sin_lat)
}

/// Azimuth, elevation, range and range rate of a satellite seen from a site.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LookAngles {
    /// Azimuth from north through east, degrees in [0, 360).
    pub azimuth_deg: f64,
    /// Elevation above the local horizontal plane, degrees.
    pub elevation_deg: f64,
    /// Distance from the site, km.
    pub range_km: f64,
    /// Rate of change of the range, km/s (positive receding).
    pub range_rate_km_s: f64,
}

/// Azimuth from north through east, degrees in [0, 360), of a direction with
/// components `east` and `north` in the local horizontal plane.
#[inline]
pub fn azimuth_deg(east: f64, north: f64) -> f64 {
    let azimuth = libm::atan2(east, north).to_degrees();
    // [−180°, 180°] to [0°, 360°) without fmod; a tiny negative angle would round
    // to 360°, which is north.
    let azimuth = if azimuth >= 0.0 { azimuth } else { azimuth + 360.0 };
    if azimuth >= 360.0 { 0.0 } else { azimuth }
}

/// Elevation in degrees of a line of sight with up component `up` and
/// horizontal length `horizontal` ≥ 0: atan(up / horizontal), which for a
/// non-negative denominator is what atan2 gives bit for bit (libm's atan2 is
/// this atan behind its quadrant logic, half its cost), and ±90° at the zenith
/// or nadir, where the quotient is infinite.
#[inline]
fn elevation_deg(up: f64, horizontal: f64) -> f64 {
    libm::atan(up / horizontal).to_degrees()
}

/// A ground site with its ECEF position and local east-north-up axes, computed
/// once so that look angles cost a few dot products per sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Site {
    /// ECEF position, km.
    pub position_km: Vector,
    east: Vector,
    north: Vector,
    up: Vector,
    /// The Earth orientation that carries satellites from TEME to the site's
    /// Earth-fixed frame.
    pub orientation: EarthOrientation,
}

impl Site {
    /// The site at `lat_deg`, `lon_deg` and `alt_m` (metres) over `earth`.
    pub fn new(earth: Earth, lat_deg: f64, lon_deg: f64, alt_m: f64) -> Self {
        let (sin_lat, cos_lat) = lat_deg.to_radians().sin_cos();
        let (sin_lon, cos_lon) = lon_deg.to_radians().sin_cos();
        Self {
            position_km: earth.to_ecef(lat_deg, lon_deg, alt_m / 1_000.0),
            east: Vector::new(-sin_lon, cos_lon, 0.0),
            north: Vector::new(-sin_lat * cos_lon, -sin_lat * sin_lon, cos_lat),
            up: up_vector(lat_deg, lon_deg),
            orientation: EarthOrientation::None,
        }
    }

    /// The same site, with satellites carried to it by `orientation`.
    pub fn with_orientation(self, orientation: EarthOrientation) -> Self {
        Self { orientation, ..self }
    }

    /// TEME → this site's Earth-fixed frame at `time`.
    #[inline]
    pub fn rotation(&self, time: Instant) -> EarthRotation {
        EarthRotation::at(time, self.orientation)
    }

    /// Elevation in degrees of an ECEF position seen from this site.
    pub fn elevation_deg(&self, r_ecef: &Vector) -> f64 {
        let rho = r_ecef - self.position_km;
        libm::asin((self.up.dot(&rho) / rho.norm()).clamp(-1.0, 1.0)).to_degrees()
    }

    /// The components of an ECEF vector along this site's east, north and up.
    #[inline]
    pub fn east_north_up(&self, v: &Vector) -> Vector {
        Vector::new(self.east.dot(v), self.north.dot(v), self.up.dot(v))
    }

    /// Look angles of a satellite with ECEF position and velocity.
    #[inline]
    pub fn look_angles(&self, r_ecef: &Vector, v_ecef: &Vector) -> LookAngles {
        let rho = r_ecef - self.position_km;
        let range = rho.norm();
        let enu = self.east_north_up(&rho);
        let (e, n, u) = (enu.x, enu.y, enu.z);
        LookAngles {
            azimuth_deg: azimuth_deg(e, n),
            elevation_deg: elevation_deg(u, (e * e + n * n).sqrt()),
            range_km: range,
            range_rate_km_s: rho.dot(v_ecef) / range,
        }
    }

    /// [`Site::look_angles`], computed the same way, and the azimuth's rate of
    /// change, degrees per second: with the line of sight's east and north
    /// components e, n and their rates ė, ṅ, dA/dt = (n ė − e ṅ) / (e² + n²).
    /// At the zenith itself the azimuth is undefined and its rate unbounded;
    /// the least positive horizontal distance keeps the rate finite there.
    #[inline]
    pub fn look_angles_and_azimuth_rate(&self, r_ecef: &Vector, v_ecef: &Vector) -> (LookAngles, f64) {
        let rho = r_ecef - self.position_km;
        let range = rho.norm();
        let enu = self.east_north_up(&rho);
        let (e, n, u) = (enu.x, enu.y, enu.z);
        let (e_dot, n_dot) = (self.east.dot(v_ecef), self.north.dot(v_ecef));
        let horizontal2 = e * e + n * n;
        let look = LookAngles {
            azimuth_deg: azimuth_deg(e, n),
            elevation_deg: elevation_deg(u, horizontal2.sqrt()),
            range_km: range,
            range_rate_km_s: rho.dot(v_ecef) / range,
        };
        (look, ((n * e_dot - e * n_dot) / horizontal2.max(f64::MIN_POSITIVE)).to_degrees())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poles_and_equator() {
        let north = ecef_to_geodetic(&Vector::new(0.0, 0.0, 6_356.752_314_245 + 1.0));
        assert!((north.lat_deg - 90.0).abs() < 1e-12 && (north.alt_km - 1.0).abs() < 1e-9);
        let equator = ecef_to_geodetic(&Vector::new(-42_164.0, 0.0, 0.0));
        assert_eq!(equator.lat_deg, 0.0);
        assert_eq!(equator.lon_deg, -180.0);
        assert!((equator.alt_km - (42_164.0 - WGS84_A_KM)).abs() < 1e-9);
    }

    /// The documented accuracy of the single Bowring round, on a grid of
    /// latitudes and of heights from 100 km below the ellipsoid to 2e6 km, against
    /// the closed-form forward transformation.
    #[test]
    fn one_bowring_round_is_accurate_from_below_ground_to_two_million_km() {
        let heights = [-100.0, -1.0, 0.0, 0.01, 1.0, 10.0, 100.0, 400.0, 1_000.0, 2_000.0, 5_000.0, 10_000.0]
            .into_iter()
            .chain([20_000.0, 36_000.0, 100_000.0, 400_000.0, 1_000_000.0, 2_000_000.0]);
        let (mut worst_lat_deg, mut worst_height_km) = (0.0f64, 0.0f64);
        for alt_km in heights {
            for k in 0..=360 {
                let lat_deg = -90.0 + 0.5 * f64::from(k);
                let back = ecef_to_geodetic(&geodetic_to_ecef(lat_deg, 10.0, alt_km));
                worst_lat_deg = worst_lat_deg.max((back.lat_deg - lat_deg).abs());
                worst_height_km = worst_height_km.max((back.alt_km - alt_km).abs());
            }
        }
        assert!(worst_lat_deg < 2e-11, "latitude off by {worst_lat_deg:e} deg");
        // 1e-9 km = 1e-3 mm; coordinates near 2e6 km are themselves rounded to 4e-10 km.
        assert!(worst_height_km < 1e-9, "height off by {worst_height_km:e} km");
    }

    /// The look angles that come with the azimuth rate are the plain ones, bit
    /// for bit, and the rate is the azimuth's derivative.
    #[test]
    fn the_azimuth_rate_comes_with_the_same_look_angles() {
        let site = Site::new(Earth::Wgs84, -30.0346, -51.2177, 10.0);
        let v = Vector::new(-2.1, 6.4, 3.3);
        let at = |t: f64| site.position_km + Vector::new(900.0, -300.0, 600.0) + v * t;
        let (look, rate) = site.look_angles_and_azimuth_rate(&at(0.0), &v);
        assert_eq!(look, site.look_angles(&at(0.0), &v));
        let h = 1e-3;
        let (a0, a1) = (site.look_angles(&at(-h), &v).azimuth_deg, site.look_angles(&at(h), &v).azimuth_deg);
        assert!(((a1 - a0) / (2.0 * h) - rate).abs() < 1e-6 * rate.abs(), "{rate}");
    }

    #[test]
    fn teme_to_ecef_removes_earth_rotation_of_a_co_rotating_point() {
        let r = Vector::new(42_164.0, 0.0, 0.0);
        let v = Vector::new(0.0, EARTH_ROTATION_RAD_S * 42_164.0, 0.0);
        let (_, v_ecef) = teme_to_ecef(&r, &v, 0.3);
        assert!(v_ecef.norm() < 1e-12);
    }
}

#[cfg(test)]
mod gcrf {
    use super::*;

    /// A JSON fixture under `tests/fixtures/`.
    fn fixture(name: &str) -> serde_json::Value {
        let path = format!("{}/tests/fixtures/{name}", env!("CARGO_MANIFEST_DIR"));
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
    }

    /// A fixture's array of three numbers.
    fn vector(v: &serde_json::Value) -> Vector {
        Vector::from_iterator(v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()))
    }

    /// TEME → GCRF against the chain of two independent tools
    /// (`tests/fixtures/eop/generate.py`): Skyfield's TEME → ITRF with
    /// Orekit's EOP, then Orekit's ITRF → GCRF (IERS 2010 conventions), for a
    /// LEO, a GEO and a Molniya set over a day: positions within 5 mm, and
    /// velocities within the rates left out, the pole's precession and
    /// nutation (under 1e-11 rad/s, times |r|). Under [`EarthOrientation::None`]
    /// only dX, dY are lost (UT1 − UTC turns GMST and the ERA alike): some cm.
    #[test]
    fn teme_to_gcrf_follows_skyfield_and_orekit() {
        let fixture = fixture("eop/gcrf.json");
        let iers = EarthOrientation::Iers(crate::eop::built_in());
        let mut compared = 0;
        for track in fixture["tracks"].as_array().unwrap() {
            let (mut dr, mut dv, mut spin, mut dr_none) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
            for sample in track["samples"].as_array().unwrap() {
                let time = Instant::parse_rfc3339(sample["time"].as_str().unwrap()).unwrap();
                let (r, v) = (vector(&sample["teme"]["position_km"]), vector(&sample["teme"]["velocity_km_s"]));
                let (rg, vg) = GcrfRotation::at(time, iers).state(&r, &v);
                dr = dr.max((rg - vector(&sample["gcrf"]["position_km"])).norm() * 1e3);
                let off = (vg - vector(&sample["gcrf"]["velocity_km_s"])).norm();
                (dv, spin) = (dv.max(off * 1e6), spin.max(off / r.norm()));
                dr_none = dr_none.max((GcrfRotation::at(time, EarthOrientation::None).position(&r) - rg).norm() * 1e3);
                compared += 1;
            }
            eprintln!(
                "{}: GCRF within {dr:.4} m, {dv:.4} mm/s ({spin:.1e} rad/s); none moves it {dr_none:.3} m",
                track["id"]
            );
            assert!(dr < 5e-3, "{}: GCRF position off by {dr} m", track["id"]);
            assert!(spin < 1e-11, "{}: GCRF velocity off by {dv} mm/s, {spin:e} rad/s", track["id"]);
            // dX, dY are below 1 mas: 0.25 m at 50,000 km.
            assert!(dr_none > 0.0 && dr_none < 0.25, "{}: {dr_none} m", track["id"]);
        }
        assert_eq!(compared, 3 * 145);
    }

    /// TEME → GCRF against the IAU-76/FK5 reduction with the IERS's IAU 1980
    /// celestial pole offsets dψ, dε (`tests/fixtures/eop/generate_fk5.py`:
    /// the IAU 1976 precession, the 106-term IAU 1980 nutation and the
    /// equation of the equinoxes, by ERFA and by Orekit's true-of-date frame
    /// with the offsets), for the same three orbits over a day: within 0.1 m
    /// of both (worst 4.6 cm at GEO, the two models' own difference). With
    /// the equation of the equinoxes without its kinematic terms (Vallado et
    /// al. 2006's TEME), within 0.1 m and those terms' 2.7 mas of turn. The
    /// same chain without the offsets is metres away: what they correct.
    #[test]
    fn teme_to_gcrf_is_the_fk5_reduction_with_the_iers_offsets() {
        let fixture = fixture("eop/fk5.json");
        let iers = EarthOrientation::Iers(crate::eop::built_in());
        let kinematic_terms_rad = (2.7e-3 / 3600.0f64).to_radians();
        let mut compared = 0;
        for track in fixture["tracks"].as_array().unwrap() {
            let (mut erfa, mut orekit, mut vallado, mut without) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
            for sample in track["samples"].as_array().unwrap() {
                let time = Instant::parse_rfc3339(sample["time"].as_str().unwrap()).unwrap();
                let r = vector(&sample["teme_km"]);
                let gcrf = GcrfRotation::at(time, iers).position(&r);
                let off = |key: &str| (gcrf - vector(&sample[key])).norm() * 1e3;
                erfa = erfa.max(off("gcrf_km"));
                orekit = orekit.max(off("orekit_gcrf_km"));
                let bound = 0.1 + r.norm() * 1e3 * kinematic_terms_rad;
                let vallado_off = off("gcrf_ee_without_kinematic_terms_km");
                assert!(vallado_off < bound, "{}: {vallado_off} m, bound {bound} m", track["id"]);
                vallado = vallado.max(vallado_off);
                without = without.max(off("gcrf_without_offsets_km"));
                compared += 1;
            }
            eprintln!(
                "{}: FK5 with the offsets within {erfa:.4} m (ERFA), {orekit:.4} m (Orekit), {vallado:.4} m \
                 (Vallado's equation of the equinoxes); without them {without:.2} m",
                track["id"]
            );
            assert!(erfa < 0.1 && orekit < 0.1, "{}: {erfa} m, {orekit} m", track["id"]);
            assert!(without > 1.0, "{}: the offsets move it only {without} m", track["id"]);
        }
        assert_eq!(compared, 3 * 145);
    }

    /// EME2000 → GCRF against Orekit's EME2000 → GCRF of five states
    /// (tests/fixtures/fit/generate.py): within 1 µm of the 0.7 m the bias
    /// moves a LEO position.
    #[test]
    fn the_frame_bias_is_orekits() {
        let fixture = fixture("fit/orekit.json");
        let bias = eme2000_to_gcrf();
        for check in fixture["frame_bias_check"].as_array().unwrap() {
            let (gcrf, eme) = (vector(&check["gcrf_km"]), vector(&check["eme2000_km"]));
            assert!((gcrf - eme).norm() > 5e-4, "the bias moves the state");
            assert!((bias * eme - gcrf).norm() < 1e-9, "{} km", (bias * eme - gcrf).norm());
        }
    }

    /// The track's interpolated rotations against the exact ones over 40
    /// days at 7 min 13 s: within 2 µas (0.4 mm at GEO).
    #[test]
    fn the_track_interpolates_the_celestial_pole() {
        let start = Instant::parse_rfc3339("2023-07-05T02:38:00Z").unwrap();
        let stop = start.checked_add_seconds(40.0 * 86_400.0).unwrap();
        let iers = EarthOrientation::Iers(crate::eop::built_in());
        let track = GcrfTrack::new(start, stop);
        assert_eq!(track.nodes.len() as u64, GcrfTrack::node_count(start, stop));
        let mut worst = 0.0f64;
        for k in 0..=8_000 {
            let time = start.checked_add_seconds(f64::from(k) * 433.0).unwrap().min(stop);
            let (a, b) = (track.at(time, iers), GcrfRotation::at(time, iers));
            let d = a.q * b.q.transpose();
            worst = worst.max((d - d.transpose()).norm() / 2.0_f64.sqrt() / 2.0);
        }
        let micro_arcsec = worst.to_degrees() * 3.6e9;
        eprintln!("track within {micro_arcsec:.3} µas");
        assert!(micro_arcsec < 2.0, "{micro_arcsec} µas");
        // Outside the track, the exact rotation.
        let outside = stop.checked_add_seconds(86_400.0).unwrap();
        assert_eq!(track.at(outside, iers), GcrfRotation::at(outside, iers));
    }
}
