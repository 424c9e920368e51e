//! The Earth's shadow: how much of the Sun a satellite sees.
//!
//! The model is the conical umbra and penumbra of a spherical Earth
//! (R = [`EARTH_RADIUS_KM`]) and a spherical Sun (R☉ = [`SUN_RADIUS_KM`]),
//! seen from the satellite (Montenbruck & Gill, *Satellite Orbits*, 2000,
//! §3.4.2). From the satellite the Sun is a disc of angular radius
//! a = asin(R☉ / |s − r|) and the Earth one of b = asin(R / |r|), their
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
//! The same quantity decides what an observer sees: a satellite counts as lit
//! for visual passes while ν ≥ 0.5, the Sun's centre above the Earth's limb as
//! the satellite sees it.

use crate::constants::{EARTH_RADIUS_KM, SUN_RADIUS_KM};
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

/// The fraction of the solar disc that a satellite at `satellite_km` sees past
/// the Earth, with the Sun at `sun_km` (both geocentric, in the same frame).
///
/// # Example
/// ```
/// use satrack::{frames::Vector, light::shadow::sunlit_fraction};
/// let sun = Vector::new(1.496e8, 0.0, 0.0);
/// assert_eq!(sunlit_fraction(&Vector::new(7_000.0, 0.0, 0.0), &sun), 1.0); // Sun side
/// assert_eq!(sunlit_fraction(&Vector::new(-7_000.0, 0.0, 0.0), &sun), 0.0); // behind the Earth
/// ```
pub fn sunlit_fraction(satellite_km: &Vector, sun_km: &Vector) -> f64 {
    const RE2: f64 = EARTH_RADIUS_KM * EARTH_RADIUS_KM;
    const RS2: f64 = SUN_RADIUS_KM * SUN_RADIUS_KM;
    const RS_RE: f64 = SUN_RADIUS_KM * EARTH_RADIUS_KM;
    let to_sun = sun_km - satellite_km;
    let (r2, d2) = (satellite_km.norm_squared(), to_sun.norm_squared());
    if r2 <= RE2 {
        return 0.0;
    }
    // Most satellites are wholly lit (c ≥ a + b) or wholly in the umbra
    // (b > a, c ≤ b − a), with the discs' radii a = asin(Rs/d), b = asin(Re/r)
    // and their separation c, r and d the distances to the Earth's centre and
    // the Sun. Both are decided with no root, division or trigonometric
    // function (a third of a catalog's overhead otherwise): cos is decreasing
    // on [0, π], r d cos c = −r·(s − r), and r d cos(a ± b) = √P ∓ Rs Re with
    // P = (d² − Rs²)(r² − Re²), so each test compares r d cos c ± Rs Re with
    // √P, squared where both sides are non-negative.
    if d2 > RS2 {
        let rd_cos_c = -satellite_km.dot(&to_sun);
        let p = (d2 - RS2) * (r2 - RE2);
        let lit = rd_cos_c + RS_RE;
        if lit <= 0.0 || lit * lit <= p {
            return 1.0;
        }
        let dark = rd_cos_c - RS_RE;
        if RE2 * d2 > RS2 * r2 && dark >= 0.0 && dark * dark >= p {
            return 0.0;
        }
    }
    let (a, b) = ((SUN_RADIUS_KM / d2.sqrt()).min(1.0).asin(), (EARTH_RADIUS_KM / r2.sqrt()).asin());
    // The angle between the directions to the Earth's centre (−r) and the Sun.
    let c = (-satellite_km).angle(&to_sun);
    disc_fraction(a, b, c)
}

/// How far a satellite at `satellite_km` is from the 0.5 crossing of its
/// sunlit fraction, with the Sun at `sun_km` (both geocentric, in one frame):
/// ν − 0.5 inside the penumbra, and outside it continued linearly in the
/// angle c with the slope 1/(2a), ν's mean slope across a penumbra of width 2a.
///
/// Non-negative exactly when [`sunlit_fraction`] ≥ 0.5. Unlike the fraction,
/// which is flat at 0 and 1, the margin is continuous and strictly monotone in
/// c, so its sign changes can be bracketed and root-found, and its local
/// extrema stand out on a grid however deep in the umbra or far in the light
/// they lie. (The 0.5 crossing is not exactly at c = b: ν is not symmetric
/// about it, by ~0.3 s for a GEO satellite.)
///
/// # Example
/// ```
/// use satrack::{frames::Vector, light::shadow::{shadow_margin, sunlit_fraction}};
/// let sun = Vector::new(1.496e8, 0.0, 0.0);
/// for y in [6_000.0, 6_380.0, 6_400.0, 7_000.0] {
///     let satellite = Vector::new(-7_000.0, y, 0.0);
///     assert_eq!(shadow_margin(&satellite, &sun) >= 0.0, sunlit_fraction(&satellite, &sun) >= 0.5);
/// }
/// ```
pub fn shadow_margin(satellite_km: &Vector, sun_km: &Vector) -> f64 {
    let to_sun = sun_km - satellite_km;
    let r = satellite_km.norm();
    let a = (SUN_RADIUS_KM / to_sun.norm()).min(1.0).asin();
    let b = (EARTH_RADIUS_KM / r.max(EARTH_RADIUS_KM)).asin();
    let c = (-satellite_km).angle(&to_sun);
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
/// fraction of the solar disc the satellite sees ([`sunlit_fraction`]); the
/// Sun is a [`SunTrack`] over the times' span.
///
/// # Errors
/// The first [`PropagationError`] met.
pub fn lit_ground_track(
    propagator: &Propagator,
    times: &[Instant],
    earth: Earth,
    orientation: EarthOrientation,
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
            (sample, sunlit_fraction(&state.position_km, &sun.at(time)))
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    const AU_KM: f64 = 149_597_870.7;

    /// The shortcuts for the wholly lit and the umbra cases (squared, with no
    /// root or division) give what the angles themselves give, around a LEO,
    /// a GEO and a lunar-distance orbit through the shadow, except within
    /// rounding of the edges.
    #[test]
    fn the_shortcuts_agree_with_the_angles() {
        let sun = Vector::new(AU_KM, 2.0e7, -1.0e7);
        let (mut lit, mut umbra) = (0, 0);
        for radius in [6_778.0, 42_164.0, 384_400.0] {
            for k in 0..100_000 {
                let theta = std::f64::consts::TAU * f64::from(k) / 100_000.0;
                let r = Vector::new(radius * theta.cos(), radius * theta.sin() * 0.9, radius * theta.sin() * 0.1);
                let r = r * (radius / r.norm());
                let to_sun = sun - r;
                let a = (SUN_RADIUS_KM / to_sun.norm()).asin();
                let b = (EARTH_RADIUS_KM / r.norm()).asin();
                let full = disc_fraction(a, b, (-r).angle(&to_sun));
                let fraction = sunlit_fraction(&r, &sun);
                assert!((fraction - full).abs() < 1e-9, "{r:?}: {fraction} against {full}");
                lit += usize::from(fraction == 1.0);
                umbra += usize::from(fraction == 0.0);
            }
        }
        assert!(lit > 200_000 && umbra > 10_000, "{lit} lit, {umbra} in the umbra");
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
        let fraction = |theta: f64| sunlit_fraction(&at(theta), &sun);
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
        let margins: Vec<f64> = thetas.iter().map(|&t| shadow_margin(&at(t), &sun)).collect();
        assert!(margins.windows(2).all(|w| w[1] > w[0]), "strictly increasing");
        // A step of 4e-5 rad moves the margin by at most the slope 1/(2a) times it.
        let a = (SUN_RADIUS_KM / AU_KM).asin();
        assert!(margins.windows(2).all(|w| w[1] - w[0] < 2.0 * 4e-5 / (2.0 * a)), "continuous");
        let mut penumbra = 0;
        for (&theta, &margin) in thetas.iter().zip(&margins) {
            let fraction = sunlit_fraction(&at(theta), &sun);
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
        let fraction = sunlit_fraction(&Vector::new(-3.0e6, 0.0, 0.0), &sun);
        let a = (SUN_RADIUS_KM / (AU_KM + 3.0e6)).asin();
        let b = (EARTH_RADIUS_KM / 3.0e6).asin();
        assert!((fraction - (1.0 - b * b / (a * a))).abs() < 1e-12 && fraction > 0.0 && fraction < 1.0);
    }
}
