//! Propagation: SGP4/SDP4 and the thesis' two-body model behind one interface.
//!
//! * [`Model::Sgp4`] is the `sgp4` crate with WGS72 constants in AFSPC
//!   compatibility mode, the configuration of Vallado's verification output and
//!   of python-sgp4. The crate's default (`from_elements`) uses WGS84 and drifts
//!   from the reference by up to ~1 km within days, so it is not used.
//! * [`Model::Kepler`] is the thesis' model: the TLE's mean elements taken as
//!   osculating two-body elements, μ = 398600.4418 km³/s², no perturbations.
//!
//! Both return TEME position and velocity. Both are guarded: a time further than
//! the configured span from the epoch is refused before any work is done (the
//! SDP4 resonance integrator steps 720 min at a time from the epoch, so the span
//! bounds its cost), and a position inside the Earth (|r| < 6378.135 km, where
//! Vallado's code sets error 6) is a decay error — the crate checks neither.
//! So is a position beyond the Earth's Hill sphere ([`HILL_RADIUS_KM`]) an error,
//! and the kepler model refuses outright an orbit whose apogee lies beyond it.

use crate::cancel::{CHECK_EVERY, Cancel};
use crate::constants::{DECAY_RADIUS_KM, MU_KM3_S2};
use crate::elements::ElementSet;
use crate::frames::Vector;
use crate::time::Instant;
use crate::work::Work;

/// Default bound on |t − epoch|, days.
pub const DEFAULT_MAX_DAYS_FROM_EPOCH: f64 = 3_650.0;
/// Radius of the Earth's Hill sphere, km: 1 au × (M⊕ / 3M☉)^(1/3) ≈ 1.4965e6 km,
/// rounded up. Beyond it the Sun's pull dominates the Earth's, so neither a
/// two-body Earth orbit nor SGP4's perturbations of one describe the motion.
pub const HILL_RADIUS_KM: f64 = 1.5e6;
/// Kepler's equation is solved to this |ΔE|, rad.
const KEPLER_TOLERANCE_RAD: f64 = 1e-12;

/// The propagation model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Model {
    /// SGP4/SDP4, WGS72, AFSPC compatibility mode.
    #[default]
    Sgp4,
    /// The thesis' two-body model.
    Kepler,
}

/// SGP4's operation mode, as Vallado's `opsmode`. The two differ only for
/// Lyddane deep-space orbits (period ≥ 225 min, inclination < 0.2 rad) whose
/// perturbed node crosses 0: AFSPC code adds 2π to a negative node there.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Opsmode {
    /// `'a'`, AFSPC compatibility: what operational AFSPC software computes.
    #[default]
    Afspc,
    /// `'i'`, improved: the mode Vallado's published verification output
    /// (tcppver.out) was made with, and python-sgp4's default.
    Improved,
}

/// Position and velocity in TEME.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateVector {
    /// Position, km.
    pub position_km: Vector,
    /// Velocity, km/s.
    pub velocity_km_s: Vector,
}

/// Why a state could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PropagationError {
    /// The model cannot be initialised from these elements.
    #[error("the {model} model cannot use these elements: {reason}")]
    Elements {
        /// "sgp4" or "kepler".
        model: &'static str,
        /// The model's reason.
        reason: String,
    },
    /// The satellite is inside the Earth at `time`.
    #[error("satellite decayed: |r| = {radius_km:.3} km < {DECAY_RADIUS_KM} km at {time}")]
    Decayed {
        /// The first time found below the decay radius.
        time: Instant,
        /// |r| at that time, km.
        radius_km: f64,
    },
    /// SGP4 diverged (eccentricity out of range, negative semi-latus rectum).
    #[error("propagation failed at {time}: {reason}")]
    Diverged {
        /// The time that failed.
        time: Instant,
        /// The model's reason.
        reason: String,
    },
    /// The time is further from the epoch than the configured span.
    #[error("{time} is {days_from_epoch:.1} days from the element set's epoch {epoch}; the limit is {max_days} days")]
    TooFarFromEpoch {
        /// The requested time.
        time: Instant,
        /// The epoch.
        epoch: Instant,
        /// |t − epoch| in days.
        days_from_epoch: f64,
        /// The limit in days.
        max_days: f64,
    },
    /// The work was stopped through its [`Cancel`] token (a deadline passed, or
    /// whoever asked for it went away).
    #[error("the computation was stopped before it finished")]
    Cancelled,
}

/// The thesis' two-body orbit, precomputed for fast evaluation.
#[derive(Debug, Clone)]
struct TwoBody {
    a_km: f64,
    e: f64,
    mean_motion_rad_s: f64,
    mean_anomaly_0_rad: f64,
    /// Perifocal P (to perigee) and Q axes in TEME.
    p: Vector,
    q: Vector,
}

impl TwoBody {
    /// # Errors
    /// The reason, when the orbit reaches beyond the Hill sphere.
    fn new(set: &ElementSet) -> Result<Self, String> {
        let apogee_km = set.semi_major_axis_km() * (1.0 + set.elements.eccentricity);
        if apogee_km > HILL_RADIUS_KM {
            return Err(format!(
                "the apogee radius a(1 + e) = {apogee_km:.4e} km lies beyond the Earth's Hill sphere \
                 ({HILL_RADIUS_KM:.1e} km), where the Sun's pull dominates: the mean motion \
                 {} rev/day describes no two-body Earth orbit",
                set.elements.mean_motion
            ));
        }
        let e = &set.elements;
        let (raan, i, argp) =
            (e.right_ascension.to_radians(), e.inclination.to_radians(), e.argument_of_perigee.to_radians());
        // PQW → IJK = R3(−Ω) R1(−i) R3(−ω) (Vallado Eq. 2-100), the thesis' rotations
        // by RAAN about Z, i about the new X and ω about the new Z.
        let (so, co) = raan.sin_cos();
        let (si, ci) = i.sin_cos();
        let (sw, cw) = argp.sin_cos();
        Ok(Self {
            a_km: set.semi_major_axis_km(),
            e: e.eccentricity,
            mean_motion_rad_s: e.mean_motion * std::f64::consts::TAU / 86_400.0,
            mean_anomaly_0_rad: e.mean_anomaly.to_radians(),
            p: Vector::new(co * cw - so * sw * ci, so * cw + co * sw * ci, sw * si),
            q: Vector::new(-co * sw - so * cw * ci, -so * sw + co * cw * ci, cw * si),
        })
    }

    /// State `dt_s` seconds after the epoch. M = M₀ + n Δt; E − e sin E = M by
    /// Newton to |ΔE| < 1e-12 rad; r = a(cos E − e) P + a√(1−e²) sin E Q,
    /// v = √(μa)/r (−sin E P + √(1−e²) cos E Q).
    fn state(&self, dt_s: f64) -> StateVector {
        let m = (self.mean_anomaly_0_rad + self.mean_motion_rad_s * dt_s).rem_euclid(std::f64::consts::TAU);
        let e = self.e;
        let mut big_e = if e < 0.8 { m } else { std::f64::consts::PI };
        // Newton converges from these starts for every e < 1 in a handful of steps;
        // the cap only bounds the work.
        for _ in 0..64 {
            let (s, c) = big_e.sin_cos();
            let delta = (big_e - e * s - m) / (1.0 - e * c);
            big_e -= delta;
            if delta.abs() < KEPLER_TOLERANCE_RAD {
                break;
            }
        }
        let (s, c) = big_e.sin_cos();
        let root = (1.0 - e * e).sqrt();
        let r = self.a_km * (1.0 - e * c);
        let speed = (MU_KM3_S2 * self.a_km).sqrt() / r;
        StateVector {
            position_km: self.p * (self.a_km * (c - e)) + self.q * (self.a_km * root * s),
            velocity_km_s: self.p * (-speed * s) + self.q * (speed * root * c),
        }
    }
}

#[derive(Debug, Clone)]
enum Engine {
    Sgp4(Box<sgp4::Constants>),
    Kepler(TwoBody),
}

/// A propagator for one element set.
#[derive(Debug, Clone)]
pub struct Propagator {
    engine: Engine,
    epoch: Instant,
    max_days_from_epoch: f64,
    opsmode: Opsmode,
    cancel: Option<Cancel>,
}

impl Propagator {
    /// Steps of the resonance integrator from the epoch to `time` (none for orbits
    /// without resonance, and for the Kepler model).
    pub fn resonance_steps(&self, time: Instant) -> u64 {
        if !self.sampler().carries_state() {
            return 0;
        }
        let minutes = time.seconds_since(self.epoch()).abs() / 60.0;
        (minutes / crate::work::RESONANCE_STEP_MIN).ceil().min(u64::MAX as f64) as u64
    }

    /// The work of evaluating the propagator at `count` times lying between `first`
    /// and `last` (in any order) with [`Propagator::states`]: one evaluation each,
    /// and the resonance integrator's steps out to the farthest time on each side
    /// of the epoch.
    pub fn sampling_work(&self, count: u64, first: Instant, last: Instant) -> Work {
        let epoch = self.epoch();
        let (first, last) = if first <= last { (first, last) } else { (last, first) };
        let steps = if first >= epoch || last <= epoch {
            self.resonance_steps(first).max(self.resonance_steps(last))
        } else {
            self.resonance_steps(first) + self.resonance_steps(last)
        };
        Work::evaluations(count) + Work::resonance_steps(steps)
    }

    /// Initialises `model` from `set`, bounded to ±3650 days around the epoch.
    ///
    /// # Errors
    /// [`PropagationError::Elements`] when SGP4 rejects the elements (e.g. a
    /// negative Brouwer mean motion), or for the kepler model an apogee beyond
    /// the Earth's Hill sphere.
    ///
    /// # Example
    /// ```
    /// use satrack::{elements::parse_tle, propagate::{Model, Propagator}};
    /// let set = parse_tle("1 00005U 58002B   00179.78495062  .00000023  00000-0  28098-4 0  4753\n\
    ///                      2 00005  34.2682 348.7242 1859667 331.7664  19.3264 10.82419157413667", true)?;
    /// let state = Propagator::new(&set, Model::Sgp4)?.at(set.epoch)?;
    /// // Vallado's tcppver.out, case 00005 at t = 0.
    /// assert!((state.position_km.x - 7022.46529266).abs() < 1e-6);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(set: &ElementSet, model: Model) -> Result<Self, PropagationError> {
        let engine = match model {
            Model::Sgp4 => Engine::Sgp4(Box::new(
                sgp4::Constants::from_elements_afspc_compatibility_mode(&set.elements)
                    .map_err(|error| PropagationError::Elements { model: "sgp4", reason: error.to_string() })?,
            )),
            Model::Kepler => Engine::Kepler(
                TwoBody::new(set).map_err(|reason| PropagationError::Elements { model: "kepler", reason })?,
            ),
        };
        Ok(Self {
            engine,
            epoch: set.epoch,
            max_days_from_epoch: DEFAULT_MAX_DAYS_FROM_EPOCH,
            opsmode: Opsmode::Afspc,
            cancel: None,
        })
    }

    /// The same propagator in another SGP4 operation mode (no effect on Kepler).
    pub fn with_opsmode(mut self, opsmode: Opsmode) -> Self {
        self.opsmode = opsmode;
        self
    }

    /// The same propagator with another bound on |t − epoch| in days.
    pub fn with_max_days_from_epoch(mut self, days: f64) -> Self {
        self.max_days_from_epoch = days;
        self
    }

    /// The same propagator, stopping with [`PropagationError::Cancelled`] once
    /// `cancel` is raised (checked every [`CHECK_EVERY`] evaluations of each sampler).
    pub fn with_cancel(mut self, cancel: Cancel) -> Self {
        self.cancel = Some(cancel);
        self
    }

    /// The propagator without its cancel token, for work that outlives the
    /// job that built it (a live stream, stopped by its client instead).
    pub fn without_cancel(mut self) -> Self {
        self.cancel = None;
        self
    }

    /// The element set's epoch.
    pub fn epoch(&self) -> Instant {
        self.epoch
    }

    /// The state at `time`, from scratch (see [`Sampler`] for time grids).
    ///
    /// # Errors
    /// [`PropagationError`] when the time is out of the allowed span, SGP4
    /// diverges, the satellite has decayed, or it is beyond the Hill sphere.
    pub fn at(&self, time: Instant) -> Result<StateVector, PropagationError> {
        self.sampler().at(time)
    }

    /// A sampler that carries the SDP4 resonance integrator from one time to the
    /// next: for times moving away from the epoch it avoids re-integrating from
    /// the epoch at every sample (the crate's `propagate` does, so its cost grows
    /// with |t − epoch|).
    pub fn sampler(&self) -> Sampler<'_> {
        Sampler { propagator: self, resonance: self.initial_resonance(), countdown: CHECK_EVERY }
    }

    /// The states at `times`, in their order. For an orbit whose resonance
    /// integrator carries state, they are evaluated outward from the epoch on
    /// each side (the integrator then walks out once per side, whatever the
    /// order of `times`), and put back in the order asked for.
    ///
    /// # Errors
    /// The error met nearest the epoch on each side (the first decayed time of a
    /// grid); of the two, the one for the earlier entry of `times`.
    ///
    /// # Example
    /// ```
    /// use satrack::{elements::parse_tle, propagate::{Model, Propagator}};
    /// let set = parse_tle("1 40296U 14069A   23185.47041009 -.00000155  00000+0  00000+0 0  9995\n\
    ///                      2 40296  63.6127 339.5984 7126346 273.6989  14.7283  2.00604662 63585", true)?;
    /// let propagator = Propagator::new(&set, Model::Sgp4)?;
    /// let year = |n: f64| set.epoch.checked_add_seconds(n * 365.25 * 86_400.0).unwrap();
    /// // Alternating between −9 and +9 years: two walks of the integrator, not one per time.
    /// let times: Vec<_> = (0..1_000).map(|k| year(if k % 2 == 0 { -9.0 } else { 9.0 })).collect();
    /// let states = propagator.states(&times)?;
    /// assert_eq!(states[2], propagator.at(times[2])?);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn states(&self, times: &[Instant]) -> Result<Vec<StateVector>, PropagationError> {
        let mut sampler = self.sampler();
        if !sampler.carries_state() || is_outward(self.epoch, times) {
            return times.iter().map(|&time| sampler.at(time)).collect();
        }
        // Outward from the epoch: after it by increasing time, then before it by
        // decreasing time.
        let key = |time: Instant| {
            let offset = i128::from(time.unix_nanos()) - i128::from(self.epoch.unix_nanos());
            (offset < 0, offset.abs())
        };
        let mut order: Vec<usize> = (0..times.len()).collect();
        order.sort_by_key(|&i| key(times[i]));
        let mut states = vec![None; times.len()];
        let mut failed: Option<(usize, PropagationError)> = None;
        let mut failed_side: Option<bool> = None;
        for i in order {
            let side = key(times[i]).0;
            if failed_side == Some(side) {
                continue;
            }
            match sampler.at(times[i]) {
                Ok(state) => states[i] = Some(state),
                Err(PropagationError::Cancelled) => return Err(PropagationError::Cancelled),
                Err(error) => {
                    if failed.as_ref().is_none_or(|(first, _)| i < *first) {
                        failed = Some((i, error));
                    }
                    if failed_side.is_some() {
                        break;
                    }
                    failed_side = Some(side);
                }
            }
        }
        match failed {
            Some((_, error)) => Err(error),
            None => Ok(states.into_iter().flatten().collect()),
        }
    }

    fn initial_resonance(&self) -> Option<sgp4::ResonanceState> {
        match &self.engine {
            Engine::Sgp4(constants) => constants.initial_state(),
            Engine::Kepler(_) => None,
        }
    }
}

/// Evaluates a [`Propagator`] at successive times, reusing the resonance state.
#[derive(Clone)]
pub struct Sampler<'a> {
    propagator: &'a Propagator,
    resonance: Option<sgp4::ResonanceState>,
    /// Evaluations left before the next look at the propagator's [`Cancel`].
    countdown: u32,
}

/// A [`Sampler`] that owns its propagator, for a walk that outlives the
/// scope that built the propagator (a live stream's, tick after tick).
#[derive(Clone)]
pub struct OwnedSampler {
    propagator: Propagator,
    resonance: Option<sgp4::ResonanceState>,
    countdown: u32,
}

impl Propagator {
    /// The propagator as an [`OwnedSampler`].
    pub fn into_sampler(self) -> OwnedSampler {
        let resonance = self.initial_resonance();
        OwnedSampler { propagator: self, resonance, countdown: CHECK_EVERY }
    }
}

impl OwnedSampler {
    /// The state at `time`, as [`Sampler::at`].
    ///
    /// # Errors
    /// As [`Propagator::at`].
    pub fn at(&mut self, time: Instant) -> Result<StateVector, PropagationError> {
        let mut sampler =
            Sampler { propagator: &self.propagator, resonance: self.resonance.take(), countdown: self.countdown };
        let state = sampler.at(time);
        (self.resonance, self.countdown) = (sampler.resonance, sampler.countdown);
        state
    }

    /// The propagator it samples.
    pub fn propagator(&self) -> &Propagator {
        &self.propagator
    }
}

/// Whether `times` already move outward from `epoch` (the sampler never resets).
fn is_outward(epoch: Instant, times: &[Instant]) -> bool {
    let after = times.iter().position(|&t| t < epoch).unwrap_or(times.len());
    times[..after].windows(2).all(|w| w[0] <= w[1])
        && times[after..].windows(2).all(|w| w[1] <= w[0])
        && times[after..].iter().all(|&t| t < epoch)
}

impl Sampler<'_> {
    /// Whether the sampler carries state from one time to the next (SDP4's
    /// resonance integrator); without it every sampler of the propagator is alike.
    pub fn carries_state(&self) -> bool {
        self.resonance.is_some()
    }

    /// The state at `time`. Any order of times is allowed: the integrator state is
    /// reset when `time` is not further from the epoch (on the same side) than the
    /// state, the one case the crate would panic on.
    ///
    /// # Errors
    /// As [`Propagator::at`].
    #[inline(always)]
    pub fn at(&mut self, time: Instant) -> Result<StateVector, PropagationError> {
        let propagator = self.propagator;
        if let Some(cancel) = &propagator.cancel {
            self.countdown -= 1;
            if self.countdown == 0 {
                self.countdown = CHECK_EVERY;
                if cancel.is_cancelled() {
                    return Err(PropagationError::Cancelled);
                }
            }
        }
        let seconds = time.seconds_since(propagator.epoch);
        // `seconds` is finite (it comes from integer nanoseconds), so `>` is complete.
        if seconds.abs() > propagator.max_days_from_epoch * 86_400.0 {
            return Err(PropagationError::TooFarFromEpoch {
                time,
                epoch: propagator.epoch,
                days_from_epoch: seconds.abs() / 86_400.0,
                max_days: propagator.max_days_from_epoch,
            });
        }
        let state = match &propagator.engine {
            Engine::Kepler(orbit) => orbit.state(seconds),
            Engine::Sgp4(constants) => {
                let minutes = seconds * (1.0 / 60.0);
                if let Some(state) = &self.resonance {
                    let t = state.t();
                    if (t != 0.0 && t.is_sign_positive() != minutes.is_sign_positive()) || minutes.abs() < t.abs() {
                        self.resonance = constants.initial_state();
                    }
                }
                let prediction = constants
                    .propagate_from_state(
                        sgp4::MinutesSinceEpoch(minutes),
                        self.resonance.as_mut(),
                        propagator.opsmode == Opsmode::Afspc,
                    )
                    .map_err(|error| PropagationError::Diverged { time, reason: error.to_string() })?;
                StateVector {
                    position_km: Vector::from(prediction.position),
                    velocity_km_s: Vector::from(prediction.velocity),
                }
            }
        };
        // A NaN or infinity anywhere makes these sums non-finite.
        let radius_squared = state.position_km.norm_squared();
        if !(radius_squared + state.velocity_km_s.sum()).is_finite() {
            return Err(PropagationError::Diverged { time, reason: "the model produced non-finite values".into() });
        }
        if radius_squared < DECAY_RADIUS_KM * DECAY_RADIUS_KM {
            return Err(PropagationError::Decayed { time, radius_km: radius_squared.sqrt() });
        }
        // SGP4 accepts mean motions that put the satellite millions of km out.
        if radius_squared > HILL_RADIUS_KM * HILL_RADIUS_KM {
            return Err(PropagationError::Diverged {
                time,
                reason: format!(
                    "the satellite is {:.4e} km from the Earth's centre, beyond its Hill sphere ({HILL_RADIUS_KM:.1e} km): \
                     the elements describe no Earth orbit",
                    radius_squared.sqrt()
                ),
            });
        }
        Ok(state)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::parse_tle;

    const MERIDIAN_7: &str = "1 40296U 14069A   23185.47041009 -.00000155  00000+0  00000+0 0  9995\n\
                              2 40296  63.6127 339.5984 7126346 273.6989  14.7283  2.00604662 63585";
    const ISS: &str = "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
                       2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";

    #[test]
    fn resonance_steps_count_720_minute_steps_from_the_epoch() {
        let set = parse_tle(MERIDIAN_7, true).unwrap();
        let propagator = Propagator::new(&set, Model::Sgp4).unwrap();
        let ten_years = set.epoch.checked_add_seconds(3_650.0 * 86_400.0).unwrap();
        assert_eq!(propagator.resonance_steps(ten_years), 7_300);
        assert_eq!(propagator.resonance_steps(set.epoch), 0);
        let before = set.epoch.checked_add_seconds(-3_650.0 * 86_400.0).unwrap();
        // Both sides of the epoch: two walks out.
        assert_eq!(propagator.sampling_work(2, before, ten_years), Work(2) + Work::resonance_steps(14_600));
        assert_eq!(propagator.sampling_work(2, set.epoch, ten_years), Work(2) + Work::resonance_steps(7_300));
    }

    #[test]
    fn orbits_without_resonance_cost_their_samples() {
        let set = parse_tle(ISS, true).unwrap();
        let propagator = Propagator::new(&set, Model::Sgp4).unwrap();
        let far = set.epoch.checked_add_seconds(3_000.0 * 86_400.0).unwrap();
        assert_eq!(propagator.sampling_work(10, set.epoch, far), Work(10));
    }
}
