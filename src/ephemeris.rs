//! Ephemerides: the full chain from a propagator to Earth-fixed positions,
//! latitude, longitude and height, and look angles from a ground site; and
//! how each sample is lit ([`lighting`]).

use crate::frames::{Earth, EarthOrientation, EarthRotation, Geodetic, LookAngles, Site, Vector};

use crate::light::shadow::{EarthShadow, Illumination};
use crate::propagate::{PropagationError, Propagator, Sampler, StateVector};
use crate::time::Instant;

/// One sample of an ephemeris.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EphemerisPoint {
    /// The sample's time.
    pub time: Instant,
    /// State in TEME (km, km/s).
    pub teme: StateVector,
    /// State in ECEF (km, km/s; the velocity is relative to the rotating Earth).
    pub ecef: StateVector,
    /// TEME → ECEF at `time`.
    pub rotation: EarthRotation,
    /// Sub-satellite point and height over the chosen Earth model.
    pub subpoint: Geodetic,
    /// Look angles from the site, when one was given.
    pub look: Option<LookAngles>,
}

/// Which frames an ephemeris gives its states in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StateFrames {
    /// TEME, the propagator's.
    pub teme: bool,
    /// ECEF: the ITRF, or the pseudo-Earth-fixed frame.
    pub ecef: bool,
    /// GCRF ([`crate::frames::GcrfRotation`]).
    pub gcrf: bool,
}

impl Default for StateFrames {
    /// TEME and ECEF.
    fn default() -> Self {
        Self { teme: true, ecef: true, gcrf: false }
    }
}

/// Evaluates the full chain at `time`: propagate, TEME → ECEF (ITRF under
/// `orientation`'s IERS series), geodetic (or spherical) coordinates, and look
/// angles from `site`.
///
/// # Errors
/// The propagator's [`PropagationError`].
#[inline(always)]
pub fn point(
    sampler: &mut Sampler<'_>,
    time: Instant,
    earth: Earth,
    orientation: EarthOrientation,
    site: Option<&Site>,
) -> Result<EphemerisPoint, PropagationError> {
    Ok(point_from_state(time, sampler.at(time)?, earth, orientation, site))
}

/// The rest of the chain for a state already propagated to `time`: TEME →
/// ECEF, geodetic (or spherical) coordinates, and look angles from `site`.
#[inline(always)]
pub fn point_from_state(
    time: Instant,
    teme: StateVector,
    earth: Earth,
    orientation: EarthOrientation,
    site: Option<&Site>,
) -> EphemerisPoint {
    let rotation = EarthRotation::at(time, orientation);
    let (position_km, velocity_km_s) = rotation.teme_to_ecef(&teme.position_km, &teme.velocity_km_s);
    EphemerisPoint {
        time,
        teme,
        ecef: StateVector { position_km, velocity_km_s },
        rotation,
        subpoint: earth.subpoint(&position_km),
        look: site.map(|site| site.look_angles(&position_km, &velocity_km_s)),
    }
}

/// The ephemeris at each of `times`, in their order (propagated in the order
/// [`Propagator::states`] chooses, so any order of `times` costs the same).
///
/// # Errors
/// As [`Propagator::states`]: e.g. the first decayed time of a grid.
///
/// # Example
/// ```
/// use satrack::{elements::parse_tle, ephemeris::ephemeris, frames::Earth, propagate::{Model, Propagator}};
/// let set = parse_tle("1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  2927\n\
///                      2 25544  51.6416 247.4627 0006703 130.5360 325.0288 15.72125391563537", true)?;
/// let propagator = Propagator::new(&set, Model::Sgp4)?;
/// let points = ephemeris(&propagator, &[set.epoch], Earth::Wgs84, Default::default(), None)?;
/// assert!((points[0].subpoint.alt_km - 350.0).abs() < 30.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn ephemeris(
    propagator: &Propagator,
    times: &[Instant],
    earth: Earth,
    orientation: EarthOrientation,
    site: Option<&Site>,
) -> Result<Vec<EphemerisPoint>, PropagationError> {
    let states = propagator.states(times)?;
    Ok(times.iter().zip(states).map(|(&time, teme)| point_from_state(time, teme, earth, orientation, site)).collect())
}

/// How one sample is lit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lighting {
    /// The fraction of the solar disc the satellite sees past the Earth
    /// ([`EarthShadow::sunlit_fraction`]).
    pub sunlit_fraction: f64,
    /// Its state: sunlit, penumbra or umbra.
    pub illumination: Illumination,
    /// What the site sees, when one was given.
    pub seen: Option<SeenLighting>,
}

/// How a site sees a sample's lighting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeenLighting {
    /// The elevation of the Sun's centre at the site, topocentric and
    /// geometric (the site's up vector, no refraction), degrees.
    pub sun_elevation_deg: f64,
    /// The angle at the satellite between the Sun and the site, degrees.
    pub phase_angle_deg: f64,
    /// The visual magnitude ([`crate::light::magnitude::magnitude`]), when a standard magnitude was
    /// given and the satellite is not in the umbra.
    pub magnitude: Option<f64>,
}

/// How `point` is lit with the Sun at `sun_teme_km` (geocentric, TEME) in
/// the shadow of `shadow`, and
/// with a site (the one of `point`'s look angles) how the site sees it; the
/// magnitude from `standard_magnitude` (at 1,000 km and 90° phase).
///
/// # Example
/// ```
/// use satrack::{elements::parse_tle, ephemeris::{lighting, point}, frames::{Earth, Site}};
/// use satrack::{light::{shadow::{EarthShadow, Illumination}, sky::sun}, propagate::{Model, Propagator}};
/// let set = parse_tle("1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  2927\n\
///                      2 25544  51.6416 247.4627 0006703 130.5360 325.0288 15.72125391563537", true)?;
/// let propagator = Propagator::new(&set, Model::Sgp4)?;
/// let site = Site::new(Earth::Wgs84, -30.0346, -51.2177, 10.0);
/// let p = point(&mut propagator.sampler(), set.epoch, Earth::Wgs84, Default::default(), Some(&site))?;
/// let lit = lighting(&p, &sun(set.epoch).position_teme_km, EarthShadow::Ellipsoid, Some(&site), Some(-1.8));
/// let seen = lit.seen.unwrap();
/// assert!((0.0..=180.0).contains(&seen.phase_angle_deg));
/// assert_eq!(seen.magnitude.is_none(), lit.illumination == Illumination::Umbra);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[inline]
pub fn lighting(
    point: &EphemerisPoint,
    sun_teme_km: &Vector,
    shadow: EarthShadow,
    site: Option<&Site>,
    standard_magnitude: Option<f64>,
) -> Lighting {
    let satellite = &point.teme.position_km;
    let sunlit_fraction = shadow.sunlit_fraction(satellite, sun_teme_km);
    let illumination = Illumination::of(sunlit_fraction);
    let seen = site.map(|site| {
        let satellite = &point.ecef.position_km;
        let sun_ecef = point.rotation.position(sun_teme_km);
        let (to_sun, to_site) = (sun_ecef - satellite, site.position_km - satellite);
        let range_km = point.look.map_or_else(|| to_site.norm(), |look| look.range_km);
        // The phase angle φ as magnitude::phase_angle_deg has it; its cosine
        // and sine then serve the magnitude without two more trigonometric calls.
        let cos_phi = (to_sun.dot(&to_site) / (to_sun.norm() * range_km)).clamp(-1.0, 1.0);
        let phi = libm::acos(cos_phi);
        SeenLighting {
            sun_elevation_deg: site.elevation_deg(&sun_ecef),
            phase_angle_deg: phi.to_degrees(),
            magnitude: standard_magnitude
                .filter(|_| illumination != Illumination::Umbra)
                .map(|m| magnitude_of(m, range_km, phi, cos_phi)),
        }
    });
    Lighting { sunlit_fraction, illumination, seen }
}

/// [`magnitude`] with the phase angle's cosine at hand and the two logarithms
/// as one: m₀ + 2.5 log₁₀((ρ / 1000 km)² / ((π − φ) cos φ + sin φ)).
#[inline]
fn magnitude_of(standard_magnitude: f64, range_km: f64, phi: f64, cos_phi: f64) -> f64 {
    let sin_phi = (1.0 - cos_phi * cos_phi).max(0.0).sqrt();
    let distance = range_km / 1_000.0;
    let phase = (std::f64::consts::PI - phi) * cos_phi + sin_phi;
    standard_magnitude + 2.5 * libm::log10(distance * distance / phase)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shortcuts of the seen lighting give what the library's own
    /// functions give: the phase angle, the magnitude.
    #[test]
    fn the_seen_lighting_matches_the_plain_formulas() {
        use crate::frames::position_teme_to_ecef;
        use crate::light::magnitude::{magnitude, phase_angle_deg};
        let site = Site::new(Earth::Wgs84, -30.0346, -51.2177, 10.0);
        let sun = Vector::new(-2.0e7, 1.45e8, 6.0e7);
        let mut compared = 0;
        for k in 0..2_000 {
            let theta = f64::from(k) * 0.0031;
            let gmst = f64::from(k) * 0.7;
            let r = Vector::new(7_000.0 * theta.cos(), 6_000.0 * theta.sin(), 3_000.0 * (3.0 * theta).sin());
            let teme = StateVector { position_km: r, velocity_km_s: Vector::new(0.0, 7.5, 0.0) };
            let rotation = EarthRotation::new(gmst);
            let (position_km, velocity_km_s) = rotation.teme_to_ecef(&teme.position_km, &teme.velocity_km_s);
            let p = EphemerisPoint {
                time: Instant::from_unix_nanos(0),
                teme,
                ecef: StateVector { position_km, velocity_km_s },
                rotation,
                subpoint: Earth::Wgs84.subpoint(&position_km),
                look: Some(site.look_angles(&position_km, &velocity_km_s)),
            };
            let sun_ecef = position_teme_to_ecef(&sun, gmst);
            let lit = lighting(&p, &sun, EarthShadow::Ellipsoid, Some(&site), Some(-1.8));
            let seen = lit.seen.unwrap();
            let phase = phase_angle_deg(&position_km, &site.position_km, &sun_ecef);
            assert!((seen.phase_angle_deg - phase).abs() < 1e-9, "{k}");
            assert!((seen.sun_elevation_deg - site.elevation_deg(&sun_ecef)).abs() < 1e-9, "{k}");
            if let Some(m) = seen.magnitude {
                let range = (position_km - site.position_km).norm();
                assert!((m - magnitude(-1.8, range, phase)).abs() < 1e-9, "{k}");
                compared += 1;
            }
        }
        assert!(compared > 1_000, "{compared}");
    }
}
