//! What a computation costs, counted before it starts.
//!
//! [`Work`] counts a computation's cost in *propagations*: one evaluation of
//! the model with its frame chain. Each place that does work in bulk has a
//! function that estimates it from what really drives it, before any of it is
//! done: [`crate::propagate::Propagator::sampling_work`] for time grids and
//! lists, [`crate::passes::search_work`] for a pass search. A service compares
//! the estimate with its budget and refuses what does not fit; what has
//! started is stopped by a [`crate::cancel::Cancel`].
//!
//! The one cost that is not proportional to the number of samples is SDP4's
//! resonance integrator (12 h and 24 h orbits: GPS, Molniya, GEO). It steps
//! 720 minutes at a time from the epoch to every time asked for, unless it can
//! carry its state on from a time nearer the epoch on the same side. Ten years
//! from the epoch that is 7,300 steps for *one* sample.
//! [`crate::propagate::Propagator::sampling_work`] counts the steps of an
//! evaluation in the order [`crate::propagate::Propagator::states`] uses
//! (outward from the epoch on each side), which restarts the integrator at most
//! once per side.

/// The cost of one step of SDP4's resonance integrator (720 min), in
/// propagations: the ratio of the criterion benches `resonance_step` and
/// `per_sample` (benches/README.md), rounded up.
pub const RESONANCE_STEP: f64 = 0.5;

/// The cost of one TEME → GCRF rotation ([`crate::frames::GcrfRotation`]: the
/// IAU 2006/2000A series), in propagations: the ratio of the criterion bench
/// `gcrf_rotation`'s two figures (benches/README.md), rounded up.
pub const GCRF_ROTATION: f64 = 180.0;

/// Minutes per step of SDP4's resonance integrator.
pub const RESONANCE_STEP_MIN: f64 = 720.0;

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

    /// `count` TEME → GCRF rotations ([`GCRF_ROTATION`] propagations each).
    pub fn gcrf_rotations(count: u64) -> Self {
        Self((count as f64 * GCRF_ROTATION).ceil() as u64)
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
