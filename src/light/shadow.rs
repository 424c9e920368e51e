//! The Earth's shadow: how much of the Sun a satellite sees.
//!
//! The model is the conical umbra and penumbra of the Earth and a spherical
//! Sun (R☉ = [`SUN_RADIUS_KM`]), seen from the satellite (Montenbruck & Gill,
//! *Satellite Orbits*, 2000, §3.4.2). From the satellite the Sun is a disc of
//! angular radius a = asin(R☉ / |s − r|) and the Earth one of radius b, their
//! centres c apart (r the satellite's and s the Sun's geocentric positions).
//! The sunlit fraction ν is the part of the Sun's disc the Earth's does not
//! cover, both taken as flat discs:
//! * c ≥ a + b: ν = 1 (sunlit);
//! * c ≤ b − a: ν = 0 (umbra);
//! * c ≤ a − b (an Earth smaller than the Sun, beyond the umbra's tip):
//!   ν = 1 − b²/a²;
//! * otherwise the discs overlap by
//!   A = a² acos(x/a) + b² acos((c − x)/b) − c y, with x = (c² + a² − b²)/(2c)
//!   and y = √(a² − x²), and ν = 1 − A/(π a²) (penumbra).
//!
//! The Earth's radius b is that of its limb toward the Sun ([`EarthShadow`]):
//! for the WGS84 ellipsoid, the angle at the satellite between the Earth's
//! centre and the point where a line from the satellite touches the ellipsoid
//! in the plane of the centre, the satellite and the Sun, on the Sun's side
//! (the limb Orekit's `OccultationEngine` finds); for the sphere,
//! asin(R / |r|) with R = [`EARTH_RADIUS_KM`], the equatorial radius.
//!
//! The same quantity decides what an observer sees: a satellite counts as lit
//! for visual passes while ν ≥ 0.5, the Sun's centre above the Earth's limb as
//! the satellite sees it.

use crate::constants::{EARTH_RADIUS_KM, SUN_RADIUS_KM, WGS84_A_KM, WGS84_B_KM};
use crate::frames::{Earth, EarthOrientation, EarthRotation, Vector};
use crate::geo::track::TrackSample;
use crate::light::sky::SunTrack;
use crate::propagate::{PropagationError, Propagator};
use crate::time::Instant;

/// How a satellite is lit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Illumination {
    /// The whole solar disc is in view (ν = 1).
    Sunlit,
    /// Part of it is (0 < ν < 1).
    Penumbra,
    /// None of it is (ν = 0).
    Umbra,
}

impl Illumination {
    /// The state of a sunlit fraction.
    pub fn of(fraction: f64) -> Self {
        if fraction >= 1.0 {
            Self::Sunlit
        } else if fraction <= 0.0 {
            Self::Umbra
        } else {
            Self::Penumbra
        }
    }
}

/// The body whose shadow the satellite is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EarthShadow {
    /// The WGS84 ellipsoid, its axis the TEME pole (within the polar motion
    /// and the pole's offsets, microradians: millimetres of limb).
    #[default]
    Ellipsoid,
    /// A sphere of the equatorial radius, [`EARTH_RADIUS_KM`]: the shadow
    /// up to 21 km too wide over the poles, eclipses seconds too long.
    Sphere,
}

impl EarthShadow {
    /// The Earth's angular radius b seen from a satellite at `satellite_km`
    /// toward the Sun at `sun_km` (both geocentric, TEME), radians; π/2 inside
    /// the Earth.
    ///
    /// # Example
    /// ```
    /// use satrack::{frames::Vector, light::shadow::EarthShadow};
    /// // Over the pole the ellipsoid is 21 km narrower than the sphere.
    /// let (satellite, sun) = (Vector::new(0.0, 0.0, 7_000.0), Vector::new(1.496e8, 0.0, 0.0));
    /// let ellipsoid = EarthShadow::Ellipsoid.limb_radius(&satellite, &sun);
    /// let sphere = EarthShadow::Sphere.limb_radius(&satellite, &sun);
    /// assert!(ellipsoid < sphere && sphere - ellipsoid < 0.01);
    /// ```
    pub fn limb_radius(self, satellite_km: &Vector, sun_km: &Vector) -> f64 {
        match self {
            Self::Sphere => (EARTH_RADIUS_KM / satellite_km.norm().max(EARTH_RADIUS_KM)).asin(),
            Self::Ellipsoid => ellipsoid_limb_radius(satellite_km, sun_km),
        }
    }

    /// The fraction of the solar disc that a satellite at `satellite_km` sees
    /// past the Earth, with the Sun at `sun_km` (both geocentric, TEME).
    ///
    /// # Example
    /// ```
    /// use satrack::{frames::Vector, light::shadow::EarthShadow};
    /// let sun = Vector::new(1.496e8, 0.0, 0.0);
    /// let shadow = EarthShadow::Ellipsoid;
    /// assert_eq!(shadow.sunlit_fraction(&Vector::new(7_000.0, 0.0, 0.0), &sun), 1.0); // Sun side
    /// assert_eq!(shadow.sunlit_fraction(&Vector::new(-7_000.0, 0.0, 0.0), &sun), 0.0); // behind the Earth
    /// ```
    pub fn sunlit_fraction(self, satellite_km: &Vector, sun_km: &Vector) -> f64 {
        const RS2: f64 = SUN_RADIUS_KM * SUN_RADIUS_KM;
        // The ellipsoid lies between the spheres of its polar and equatorial
        // radii: lit past the larger is lit, dark behind the smaller is dark.
        let (outer, inner) = match self {
            Self::Sphere => (EARTH_RADIUS_KM, EARTH_RADIUS_KM),
            Self::Ellipsoid => (WGS84_A_KM, WGS84_B_KM),
        };
        let to_sun = sun_km - satellite_km;
        let (r2, d2) = (satellite_km.norm_squared(), to_sun.norm_squared());
        if r2 <= inner * inner || (self == Self::Ellipsoid && inside_ellipsoid(satellite_km)) {
            return 0.0;
        }
        // Most satellites are wholly lit (c ≥ a + b) or wholly in the umbra
        // (b > a, c ≤ b − a), with the discs' radii a = asin(Rs/d), b = asin(R/r)
        // and their separation c, r and d the distances to the Earth's centre and
        // the Sun. Both are decided with no root, division or trigonometric
        // function (a third of a catalog's overhead otherwise): cos is decreasing
        // on [0, π], r d cos c = −r·(s − r), and r d cos(a ± b) = √P ∓ Rs R with
        // P = (d² − Rs²)(r² − R²), so each test compares r d cos c ± Rs R with
        // √P, squared where both sides are non-negative.
        if d2 > RS2 {
            let rd_cos_c = -satellite_km.dot(&to_sun);
            let lit = rd_cos_c + SUN_RADIUS_KM * outer;
            if r2 > outer * outer && (lit <= 0.0 || lit * lit <= (d2 - RS2) * (r2 - outer * outer)) {
                return 1.0;
            }
            let dark = rd_cos_c - SUN_RADIUS_KM * inner;
            if inner * inner * d2 > RS2 * r2 && dark >= 0.0 && dark * dark >= (d2 - RS2) * (r2 - inner * inner) {
                return 0.0;
            }
        }
        let (a, b, c) = self.discs(satellite_km, sun_km);
        disc_fraction(a, b, c)
    }

    /// How far a satellite at `satellite_km` is from the 0.5 crossing of its
    /// sunlit fraction, with the Sun at `sun_km` (both geocentric, TEME):
    /// ν − 0.5 inside the penumbra, and outside it continued linearly in the
    /// angle c with the slope 1/(2a), ν's mean slope across a penumbra of
    /// width 2a.
    ///
    /// Non-negative exactly when [`EarthShadow::sunlit_fraction`] ≥ 0.5.
    /// Unlike the fraction, which is flat at 0 and 1, the margin is continuous
    /// and strictly monotone in c, so its sign changes can be bracketed and
    /// root-found, and its local extrema stand out on a grid however deep in
    /// the umbra or far in the light they lie. (The 0.5 crossing is not
    /// exactly at c = b: ν is not symmetric about it, by ~0.3 s for a GEO
    /// satellite.)
    ///
    /// # Example
    /// ```
    /// use satrack::{frames::Vector, light::shadow::EarthShadow};
    /// let sun = Vector::new(1.496e8, 0.0, 0.0);
    /// for shadow in [EarthShadow::Ellipsoid, EarthShadow::Sphere] {
    ///     for y in [6_000.0, 6_380.0, 6_400.0, 7_000.0] {
    ///         let satellite = Vector::new(-7_000.0, y, 0.0);
    ///         let fraction = shadow.sunlit_fraction(&satellite, &sun);
    ///         assert_eq!(shadow.margin(&satellite, &sun) >= 0.0, fraction >= 0.5);
    ///     }
    /// }
    /// ```
    pub fn margin(self, satellite_km: &Vector, sun_km: &Vector) -> f64 {
        let (a, b, c) = self.discs(satellite_km, sun_km);
        let slope = 0.5 / a;
        let (inner, outer) = ((b - a).abs(), a + b);
        if c >= outer {
            0.5 + slope * (c - outer)
        } else if c <= inner {
            disc_fraction(a, b, inner) - 0.5 - slope * (inner - c)
        } else {
            disc_fraction(a, b, c) - 0.5
        }
    }

    /// The penumbra's and the umbra's margins, radians: c − (a + b) and
    /// c − (b − a), negative inside each.
    pub fn edges(self, satellite_km: &Vector, sun_km: &Vector) -> (f64, f64) {
        let (a, b, c) = self.discs(satellite_km, sun_km);
        (c - (a + b), c - (b - a))
    }

    /// The Sun's angular radius a, the Earth's b and their centres'
    /// separation c, radians, seen from the satellite.
    fn discs(self, satellite_km: &Vector, sun_km: &Vector) -> (f64, f64, f64) {
        let to_sun = sun_km - satellite_km;
        let a = (SUN_RADIUS_KM / to_sun.norm()).min(1.0).asin();
        // The angle between the directions to the Earth's centre (−r) and the Sun.
        let c = (-satellite_km).angle(&to_sun);
        (a, self.limb_radius(satellite_km, sun_km), c)
    }
}

/// Whether `r_km` (geocentric, TEME) is inside the WGS84 ellipsoid.
fn inside_ellipsoid(r_km: &Vector) -> bool {
    let k = WGS84_A_KM / WGS84_B_KM;
    r_km.x * r_km.x + r_km.y * r_km.y + (k * r_km.z) * (k * r_km.z) <= WGS84_A_KM * WGS84_A_KM
}

/// The WGS84 ellipsoid's limb radius toward the Sun ([`EarthShadow::limb_radius`]).
///
/// Stretching z by k = a/b turns the ellipsoid into the sphere of radius a,
/// and lines and planes into lines and planes, tangents into tangents. There
/// the satellite s′ and the Sun p′ span a plane through the centre, in which
/// the tangent from s′ on the Sun's side touches the sphere at
/// a (cos θ u + sin θ w), with u = s′/|s′|, w the unit vector across u toward
/// p′, and cos θ = a/|s′|. Squeezed back, that point is the limb's.
fn ellipsoid_limb_radius(satellite_km: &Vector, sun_km: &Vector) -> f64 {
    let k = WGS84_A_KM / WGS84_B_KM;
    let (s, p) = (
        Vector::new(satellite_km.x, satellite_km.y, k * satellite_km.z),
        Vector::new(sun_km.x, sun_km.y, k * sun_km.z),
    );
    let d = s.norm();
    if d <= WGS84_A_KM {
        return std::f64::consts::FRAC_PI_2;
    }
    let u = s / d;
    // With the Sun straight ahead or behind, any direction across will do.
    let w = (p - u * p.dot(&u)).try_normalize(1e-12 * p.norm()).unwrap_or_else(|| {
        let across = u.cross(&Vector::z());
        across.try_normalize(1e-12).unwrap_or_else(Vector::x)
    });
    let cos = WGS84_A_KM / d;
    let touch = (u * cos + w * (1.0 - cos * cos).max(0.0).sqrt()) * WGS84_A_KM;
    let limb = Vector::new(touch.x, touch.y, touch.z / k);
    (-satellite_km).angle(&(limb - satellite_km))
}

/// The part of a disc of angular radius `a` left uncovered by one of radius
/// `b` whose centre is `c` away (all in radians, small enough to take the
/// discs as flat).
fn disc_fraction(a: f64, b: f64, c: f64) -> f64 {
    if c >= a + b {
        return 1.0;
    }
    if c <= b - a {
        return 0.0;
    }
    if c <= a - b {
        return 1.0 - (b * b) / (a * a);
    }
    let x = (c * c + a * a - b * b) / (2.0 * c);
    let y = (a * a - x * x).max(0.0).sqrt();
    let overlap = a * a * (x / a).clamp(-1.0, 1.0).acos() + b * b * ((c - x) / b).clamp(-1.0, 1.0).acos() - c * y;
    (1.0 - overlap / (std::f64::consts::PI * a * a)).clamp(0.0, 1.0)
}

/// The sub-satellite points at `times`, as [`crate::geo::track::ground_track`], each with the
/// fraction of the solar disc the satellite sees under `shadow`
/// ([`EarthShadow::sunlit_fraction`]); the Sun is a [`SunTrack`] over the
/// times' span.
///
/// # Errors
/// The first [`PropagationError`] met.
pub fn lit_ground_track(
    propagator: &Propagator,
    times: &[Instant],
    earth: Earth,
    orientation: EarthOrientation,
    shadow: EarthShadow,
) -> Result<Vec<(TrackSample, f64)>, PropagationError> {
    let states = propagator.states(times)?;
    let (Some(&first), Some(&last)) = (times.iter().min(), times.iter().max()) else { return Ok(Vec::new()) };
    let sun = SunTrack::new(first, last);
    Ok(times
        .iter()
        .zip(states)
        .map(|(&time, state)| {
            let point = earth.subpoint_of_teme(&state.position_km, &EarthRotation::at(time, orientation));
            let sample = TrackSample { time, lat_deg: point.lat_deg, lon_deg: point.lon_deg, alt_km: point.alt_km };
            (sample, shadow.sunlit_fraction(&state.position_km, &sun.at(time)))
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    const AU_KM: f64 = 149_597_870.7;

    /// The shortcuts for the wholly lit and the umbra cases (squared, with no
    /// root or division) give what the angles themselves give, for the sphere
    /// and the ellipsoid, around a LEO, a GEO and a lunar-distance orbit
    /// through the shadow (tilted, so that the LEO crosses it near a pole),
    /// except within rounding of the edges.
    #[test]
    fn the_shortcuts_agree_with_the_angles() {
        let sun = Vector::new(AU_KM, 2.0e7, -1.0e7);
        for shadow in [EarthShadow::Sphere, EarthShadow::Ellipsoid] {
            let (mut lit, mut umbra) = (0, 0);
            for radius in [6_778.0, 42_164.0, 384_400.0] {
                for k in 0..100_000 {
                    let theta = std::f64::consts::TAU * f64::from(k) / 100_000.0;
                    let r = Vector::new(radius * theta.cos(), radius * theta.sin() * 0.3, radius * theta.sin() * 0.9);
                    let r = r * (radius / r.norm());
                    let to_sun = sun - r;
                    let a = (SUN_RADIUS_KM / to_sun.norm()).asin();
                    let b = shadow.limb_radius(&r, &sun);
                    let full = disc_fraction(a, b, (-r).angle(&to_sun));
                    let fraction = shadow.sunlit_fraction(&r, &sun);
                    assert!((fraction - full).abs() < 1e-9, "{shadow:?} {r:?}: {fraction} against {full}");
                    lit += usize::from(fraction == 1.0);
                    umbra += usize::from(fraction == 0.0);
                }
            }
            assert!(lit > 200_000 && umbra > 10_000, "{shadow:?}: {lit} lit, {umbra} in the umbra");
        }
    }

    /// The ellipsoid's limb radius is the widest angle from the Earth's
    /// centre, seen from the satellite, of the points of the ellipsoid's
    /// section by the plane of the centre, the satellite and the Sun, on the
    /// Sun's side: found here by walking that section in 20,000 steps and
    /// refining the widest by golden sections, for satellites from 6,500 km to
    /// the Moon's distance, above the equator, the poles and between.
    #[test]
    fn the_ellipsoid_limb_is_the_widest_point_of_its_section() {
        use crate::constants::{WGS84_A_KM, WGS84_B_KM};
        let sun = Vector::new(AU_KM, 3.0e7, 2.0e7);
        let mut compared = 0;
        for radius in [6_500.0, 7_000.0, 26_560.0, 42_164.0, 384_400.0] {
            for latitude_deg in [-90.0, -60.0, -30.0, 0.0, 10.0, 45.0, 80.0, 90.0] {
                for longitude_deg in [0.0, 100.0, 170.0, 200.0, 300.0] {
                    let (lat, lon) = (f64::to_radians(latitude_deg), f64::to_radians(longitude_deg));
                    let r = Vector::new(lat.cos() * lon.cos(), lat.cos() * lon.sin(), lat.sin()) * radius;
                    // The section's plane: e1 along r, e2 across it toward the Sun.
                    let e1 = r.normalize();
                    let e2 = (sun - e1 * sun.dot(&e1)).normalize();
                    let point = |phi: f64| {
                        let d = e1 * phi.cos() + e2 * phi.sin();
                        let rho = 1.0
                            / ((d.x * d.x + d.y * d.y) / (WGS84_A_KM * WGS84_A_KM)
                                + d.z * d.z / (WGS84_B_KM * WGS84_B_KM))
                                .sqrt();
                        d * rho
                    };
                    // On the Sun's side: φ in (0, π).
                    let angle = |phi: f64| (-r).angle(&(point(phi) - r));
                    let n = 20_000;
                    let (widest, _) = (1..n)
                        .map(|k| std::f64::consts::PI * k as f64 / n as f64)
                        .map(|phi| (phi, angle(phi)))
                        .max_by(|a, b| a.1.total_cmp(&b.1))
                        .unwrap();
                    let step = std::f64::consts::PI / n as f64;
                    let (mut lo, mut hi) = (widest - step, widest + step);
                    for _ in 0..60 {
                        let (m1, m2) = (lo + (hi - lo) * 0.382, lo + (hi - lo) * 0.618);
                        if angle(m1) < angle(m2) { lo = m1 } else { hi = m2 }
                    }
                    let brute = angle(0.5 * (lo + hi));
                    let ours = EarthShadow::Ellipsoid.limb_radius(&r, &sun);
                    assert!(
                        (ours - brute).abs() < 1e-10,
                        "{radius} km at {latitude_deg}°, {longitude_deg}°: {ours} against {brute}"
                    );
                    let sphere = EarthShadow::Sphere.limb_radius(&r, &sun);
                    let polar = (WGS84_B_KM / radius).asin();
                    assert!(ours <= sphere + 1e-15 && ours >= polar - 1e-15);
                    compared += 1;
                }
            }
        }
        assert_eq!(compared, 200);
    }

    /// The same fraction by counting points of a fine grid over the solar disc
    /// that fall outside the Earth's disc: an independent check of the
    /// overlap formula.
    fn counted(a: f64, b: f64, c: f64) -> f64 {
        let n = 1_000;
        let (mut inside, mut lit) = (0u64, 0u64);
        for i in 0..n {
            for j in 0..n {
                let (x, y) =
                    (a * (2.0 * (i as f64 + 0.5) / n as f64 - 1.0), a * (2.0 * (j as f64 + 0.5) / n as f64 - 1.0));
                if x * x + y * y > a * a {
                    continue;
                }
                inside += 1;
                if (x - c) * (x - c) + y * y > b * b {
                    lit += 1;
                }
            }
        }
        lit as f64 / inside as f64
    }

    #[test]
    fn the_overlap_formula_matches_a_count_over_the_disc() {
        let a = 0.267_f64.to_radians();
        let mut compared = 0;
        for b_deg in [0.1, 0.2, 30.0, 70.0] {
            let b = f64::to_radians(b_deg);
            for k in 0..=20 {
                let c = (b - a).abs() + (a + b - (b - a).abs()) * k as f64 / 20.0;
                let (formula, count) = (disc_fraction(a, b, c), counted(a, b, c));
                assert!((formula - count).abs() < 2e-3, "a {a} b {b} c {c}: {formula} against {count}");
                compared += 1;
            }
        }
        assert_eq!(compared, 84);
    }

    #[test]
    fn boundaries_of_the_penumbra_give_one_a_half_and_zero() {
        // A satellite at 7,000 km in the plane of the Sun, with the Sun along +x;
        // its angle θ from the anti-Sun direction decides how much it sees.
        let sun = Vector::new(AU_KM, 0.0, 0.0);
        let r = 7_000.0;
        let at = |theta: f64| Vector::new(-r * theta.cos(), r * theta.sin(), 0.0);
        let fraction = |theta: f64| EarthShadow::Sphere.sunlit_fraction(&at(theta), &sun);
        // Behind the Earth: umbra; beside it: sunlit.
        assert_eq!(fraction(0.0), 0.0);
        assert_eq!(fraction(std::f64::consts::FRAC_PI_2), 1.0);
        // Through the penumbra the fraction rises monotonically from 0 to 1,
        // crossing 0.5 where the Sun's centre meets the Earth's limb (c = b).
        // At 7,000 km the Earth's disc has b = 65.7°: the penumbra is θ in b ± a.
        let thetas: Vec<f64> = (0..=4_000).map(|k| 1.10 + 0.1 * k as f64 / 4_000.0).collect();
        let values: Vec<f64> = thetas.iter().map(|&t| fraction(t)).collect();
        assert!(values.windows(2).all(|w| w[0] <= w[1]));
        assert_eq!(values[0], 0.0);
        assert_eq!(*values.last().unwrap(), 1.0);
        let half = thetas[values.partition_point(|&v| v < 0.5)];
        let limb = {
            let p = at(half);
            let b = (EARTH_RADIUS_KM / p.norm()).asin();
            let c = (-p).angle(&(sun - p));
            (c - b).abs()
        };
        // Within one step of the scan (0.1 rad / 4000).
        assert!(limb < 1e-4, "the 0.5 crossing is {limb} rad from the limb");
        assert_eq!(Illumination::of(fraction(0.0)), Illumination::Umbra);
        assert_eq!(Illumination::of(fraction(half)), Illumination::Penumbra);
        assert_eq!(Illumination::of(fraction(1.2)), Illumination::Sunlit);
    }

    #[test]
    fn the_shadow_margin_is_continuous_monotone_and_signs_the_half_fraction() {
        // A satellite at 7,000 km swept from behind the Earth to beside it:
        // the margin rises steadily through the umbra, the penumbra and the
        // light, and is non-negative exactly where the fraction is ≥ 0.5.
        let sun = Vector::new(AU_KM, 0.0, 0.0);
        let at = |theta: f64| Vector::new(-7_000.0 * theta.cos(), 7_000.0 * theta.sin(), 0.0);
        let thetas: Vec<f64> = (0..=20_000).map(|k| 0.6 + 0.8 * k as f64 / 20_000.0).collect();
        let margins: Vec<f64> = thetas.iter().map(|&t| EarthShadow::Sphere.margin(&at(t), &sun)).collect();
        assert!(margins.windows(2).all(|w| w[1] > w[0]), "strictly increasing");
        // A step of 4e-5 rad moves the margin by at most the slope 1/(2a) times it.
        let a = (SUN_RADIUS_KM / AU_KM).asin();
        assert!(margins.windows(2).all(|w| w[1] - w[0] < 2.0 * 4e-5 / (2.0 * a)), "continuous");
        let mut penumbra = 0;
        for (&theta, &margin) in thetas.iter().zip(&margins) {
            let fraction = EarthShadow::Sphere.sunlit_fraction(&at(theta), &sun);
            assert_eq!(margin >= 0.0, fraction >= 0.5, "θ {theta}: margin {margin}, fraction {fraction}");
            if fraction > 0.0 && fraction < 1.0 {
                assert!((margin - (fraction - 0.5)).abs() < 1e-12);
                penumbra += 1;
            }
        }
        assert!(penumbra > 100, "{penumbra} samples in the penumbra");
        assert!(margins[0] < -0.5 && *margins.last().unwrap() > 0.5);
    }

    #[test]
    fn far_beyond_the_umbra_the_earth_is_an_annulus_on_the_sun() {
        // At 3 million km behind the Earth (past the umbra's tip at about
        // 1.38 million km) the Earth covers only a part of the centred Sun.
        let sun = Vector::new(AU_KM, 0.0, 0.0);
        let fraction = EarthShadow::Sphere.sunlit_fraction(&Vector::new(-3.0e6, 0.0, 0.0), &sun);
        let a = (SUN_RADIUS_KM / (AU_KM + 3.0e6)).asin();
        let b = (EARTH_RADIUS_KM / 3.0e6).asin();
        assert!((fraction - (1.0 - b * b / (a * a))).abs() < 1e-12 && fraction > 0.0 && fraction < 1.0);
    }
}
