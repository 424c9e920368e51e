//! Ephemerides: the full chain from a propagator to Earth-fixed positions,
//! latitude, longitude and height, and look angles from a ground site.

use crate::frames::{Earth, Geodetic, LookAngles, Site, teme_to_ecef};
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
    /// GMST at `time`, rad.
    pub gmst_rad: f64,
    /// Sub-satellite point and height over the chosen Earth model.
    pub subpoint: Geodetic,
    /// Look angles from the site, when one was given.
    pub look: Option<LookAngles>,
}

/// Evaluates the full chain at `time`: propagate, GMST, TEME → ECEF, geodetic (or
/// spherical) coordinates, and look angles from `site`.
///
/// # Errors
/// The propagator's [`PropagationError`].
#[inline(always)]
pub fn point(
    sampler: &mut Sampler<'_>,
    time: Instant,
    earth: Earth,
    site: Option<&Site>,
) -> Result<EphemerisPoint, PropagationError> {
    Ok(point_from_state(time, sampler.at(time)?, earth, site))
}

/// The rest of the chain for a state already propagated to `time`: GMST,
/// TEME → ECEF, geodetic (or spherical) coordinates, and look angles from `site`.
#[inline(always)]
pub fn point_from_state(time: Instant, teme: StateVector, earth: Earth, site: Option<&Site>) -> EphemerisPoint {
    let gmst_rad = time.gmst_rad();
    let (position_km, velocity_km_s) = teme_to_ecef(&teme.position_km, &teme.velocity_km_s, gmst_rad);
    EphemerisPoint {
        time,
        teme,
        ecef: StateVector { position_km, velocity_km_s },
        gmst_rad,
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
/// let points = ephemeris(&propagator, &[set.epoch], Earth::Wgs84, None)?;
/// assert!((points[0].subpoint.alt_km - 350.0).abs() < 30.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn ephemeris(
    propagator: &Propagator,
    times: &[Instant],
    earth: Earth,
    site: Option<&Site>,
) -> Result<Vec<EphemerisPoint>, PropagationError> {
    let states = propagator.states(times)?;
    Ok(times.iter().zip(states).map(|(&time, teme)| point_from_state(time, teme, earth, site)).collect())
}
