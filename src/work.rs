//! What a computation costs before it starts, and how to stop it once started.
//!
//! * [`Work`] counts a computation's cost in *propagations*: one evaluation of
//!   the model with its frame chain (about 0.3 µs on one core of the machine the
//!   README's benchmarks ran on). Each place that does work in bulk has a function
//!   that estimates it from what really drives it, before any of it is done:
//!   [`sampling`] for time grids and lists, [`crate::passes::search_work`] for a
//!   pass search. A service compares the estimate with its budget and refuses
//!   what does not fit.
//! * [`Cancel`] stops work that has started: a flag and an optional deadline,
//!   checked by every [`crate::propagate::Sampler`] built from a propagator that
//!   carries it, every [`CHECK_EVERY`] evaluations. Work that is cancelled ends
//!   with [`crate::propagate::PropagationError::Cancelled`] within a fraction of
//!   a millisecond.
//!
//! The one cost that is not proportional to the number of samples is SDP4's
//! resonance integrator (12 h and 24 h orbits: GPS, Molniya, GEO). It steps
//! 720 minutes at a time from the epoch to every time asked for, unless it can
//! carry its state on from a time nearer the epoch on the same side. Ten years
//! from the epoch that is 7,300 steps for *one* sample. [`sampling`] counts the
//! steps of an evaluation in the order [`crate::propagate::Propagator::states`]
//! uses (outward from the epoch on each side), which restarts the integrator at
//! most once per side.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::propagate::Propagator;
use crate::time::Instant;

/// Samplers check their [`Cancel`] once per this many evaluations (about 80 µs
/// of work).
pub const CHECK_EVERY: u32 = 256;

/// The cost of one step of SDP4's resonance integrator (720 min), in
/// propagations: one step is about 130 ns against about 300 ns for a
/// propagation with its frames (criterion benches `resonance_step` and
/// `per_sample`), rounded up.
pub const RESONANCE_STEP: f64 = 0.5;

/// Minutes per step of SDP4's resonance integrator.
const RESONANCE_STEP_MIN: f64 = 720.0;

/// An amount of work, in propagations.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, PartialOrd, Ord)]
pub struct Work(pub u64);

impl Work {
    /// `count` evaluations.
    pub fn evaluations(count: u64) -> Self {
        Self(count)
    }

    /// `steps` steps of the resonance integrator.
    pub fn resonance_steps(steps: u64) -> Self {
        Self((steps as f64 * RESONANCE_STEP).ceil() as u64)
    }

    /// The propagations, as a number.
    pub fn propagations(self) -> u64 {
        self.0
    }
}

impl std::ops::Add for Work {
    type Output = Work;
    fn add(self, other: Work) -> Work {
        Work(self.0.saturating_add(other.0))
    }
}

impl std::ops::AddAssign for Work {
    fn add_assign(&mut self, other: Work) {
        *self = *self + other;
    }
}

impl std::iter::Sum for Work {
    fn sum<I: Iterator<Item = Work>>(iter: I) -> Work {
        iter.fold(Work::default(), |a, b| a + b)
    }
}

impl std::fmt::Display for Work {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} propagations", self.0)
    }
}

/// Steps of the resonance integrator from the epoch to `time` (none for orbits
/// without resonance, and for the Kepler model).
pub fn resonance_steps(propagator: &Propagator, time: Instant) -> u64 {
    if !propagator.sampler().carries_state() {
        return 0;
    }
    let minutes = time.seconds_since(propagator.epoch()).abs() / 60.0;
    (minutes / RESONANCE_STEP_MIN).ceil().min(u64::MAX as f64) as u64
}

/// The work of evaluating `propagator` at `count` times lying between `first`
/// and `last` (in any order) with [`Propagator::states`]: one evaluation each,
/// and the resonance integrator's steps out to the farthest time on each side
/// of the epoch.
pub fn sampling(propagator: &Propagator, count: u64, first: Instant, last: Instant) -> Work {
    let epoch = propagator.epoch();
    let (first, last) = if first <= last { (first, last) } else { (last, first) };
    let steps = if first >= epoch || last <= epoch {
        resonance_steps(propagator, first).max(resonance_steps(propagator, last))
    } else {
        resonance_steps(propagator, first) + resonance_steps(propagator, last)
    };
    Work::evaluations(count) + Work::resonance_steps(steps)
}

/// A request to stop: a flag anyone holding a clone may raise, and an optional
/// deadline past which it counts as raised.
#[derive(Debug, Clone, Default)]
pub struct Cancel {
    raised: Arc<AtomicBool>,
    deadline: Option<std::time::Instant>,
}

impl Cancel {
    /// A token that is never raised unless [`Cancel::cancel`] is called.
    pub fn new() -> Self {
        Self::default()
    }

    /// A token that is also raised once `deadline` has passed.
    pub fn with_deadline(deadline: std::time::Instant) -> Self {
        Self { raised: Arc::default(), deadline: Some(deadline) }
    }

    /// Raises the flag: work checking this token (or a clone) stops.
    pub fn cancel(&self) {
        self.raised.store(true, Ordering::Relaxed);
    }

    /// Whether the work should stop: the flag is raised or the deadline passed.
    pub fn is_cancelled(&self) -> bool {
        if self.raised.load(Ordering::Relaxed) {
            return true;
        }
        if self.deadline.is_some_and(|deadline| std::time::Instant::now() >= deadline) {
            self.cancel();
            return true;
        }
        false
    }

    /// Whether the deadline (rather than [`Cancel::cancel`]) stopped the work.
    pub fn timed_out(&self) -> bool {
        self.deadline.is_some_and(|deadline| std::time::Instant::now() >= deadline)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::parse_tle;
    use crate::propagate::{Model, Propagator};

    const MERIDIAN_7: &str = "1 40296U 14069A   23185.47041009 -.00000155  00000+0  00000+0 0  9995\n\
                              2 40296  63.6127 339.5984 7126346 273.6989  14.7283  2.00604662 63585";
    const ISS: &str = "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
                       2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";

    #[test]
    fn resonance_steps_count_720_minute_steps_from_the_epoch() {
        let set = parse_tle(MERIDIAN_7, true).unwrap();
        let propagator = Propagator::new(&set, Model::Sgp4).unwrap();
        let ten_years = set.epoch.checked_add_seconds(3_650.0 * 86_400.0).unwrap();
        assert_eq!(resonance_steps(&propagator, ten_years), 7_300);
        assert_eq!(resonance_steps(&propagator, set.epoch), 0);
        let before = set.epoch.checked_add_seconds(-3_650.0 * 86_400.0).unwrap();
        // Both sides of the epoch: two walks out.
        assert_eq!(sampling(&propagator, 2, before, ten_years), Work(2) + Work::resonance_steps(14_600));
        assert_eq!(sampling(&propagator, 2, set.epoch, ten_years), Work(2) + Work::resonance_steps(7_300));
    }

    #[test]
    fn orbits_without_resonance_cost_their_samples() {
        let set = parse_tle(ISS, true).unwrap();
        let propagator = Propagator::new(&set, Model::Sgp4).unwrap();
        let far = set.epoch.checked_add_seconds(3_000.0 * 86_400.0).unwrap();
        assert_eq!(sampling(&propagator, 10, set.epoch, far), Work(10));
    }

    #[test]
    fn a_raised_or_expired_token_is_cancelled() {
        let token = Cancel::new();
        let clone = token.clone();
        assert!(!clone.is_cancelled());
        token.cancel();
        assert!(clone.is_cancelled());
        let expired = Cancel::with_deadline(std::time::Instant::now());
        assert!(expired.is_cancelled() && expired.timed_out());
        let later = Cancel::with_deadline(std::time::Instant::now() + std::time::Duration::from_secs(60));
        assert!(!later.is_cancelled() && !later.timed_out());
    }
}
