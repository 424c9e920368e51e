//! Conjunction screening: every close approach between the objects of a
//! catalog within a window, all against all or primaries against the rest.
//!
//! A conjunction is a local minimum in time of the distance d(t) between two
//! objects' SGP4 positions, at most the threshold D, strictly inside the
//! window. The screening has three stages.
//!
//! 1. **Knots.** Every object is propagated at knots [`KNOT_STEP_S`] apart
//!    (the last one at the window's end), a block of [`BLOCK_INTERVALS`]
//!    intervals at a time, each object's sampler carrying SDP4's resonance
//!    state from block to block. An object whose propagation fails anywhere in
//!    the window (decay, divergence) is listed as failed and not screened.
//! 2. **Sieve.** Between two knots an object's path leaves the chord between
//!    them by at most δ = a·H²/8, where H is the interval and a bounds |p̈| (the
//!    error of linear interpolation of a C² function). SGP4's |p̈| is gravity's
//!    μ/r² within J2's 0.5 %, so a = [`ACCELERATION_MARGIN`]·μ/r², with r the
//!    lowest radius the object can reach: its mean perigee less
//!    [`PERIGEE_MARGIN_KM`] (SGP4's short-period terms move the radius by
//!    about 10 km), and never below the decay radius, under which the
//!    propagator fails. So over the interval the object lies in the chord's
//!    bounding box grown by δ, and the pair (i, j) is at distance
//!    d(t) ≥ |c(t)| − δᵢ − δⱼ, where c(t) is the difference of the chords (linear
//!    in t, its minimum over the interval in closed form). Each box, grown by
//!    D/2 more, is put in every cell of a grid of [`CELL_KM`] cubes it meets; a
//!    pair that shares no cell has boxes more than D apart, and one whose
//!    min |c| exceeds D + δᵢ + δⱼ stays farther than D: neither can hold a
//!    conjunction in the interval, and every other pair is a candidate. The
//!    test `the_chord_bound_holds_on_the_whole_catalog` measures the real
//!    deviation against δ over every object of the 2023 catalog.
//! 3. **Refinement.** A candidate interval is cut in two at a point of the
//!    [`SCAN_STEP_S`] grid, and each half is tested as the sieve tests an
//!    interval, with δ scaled by the square of its length (δ = a·h²/8 holds
//!    for any h); a half that can still come within D is cut again, down to
//!    single scan steps. A step that holds a minimum at most D stands, since
//!    its bound is at most that minimum. Each run of standing steps is
//!    scanned at [`SCAN_STEP_S`] (on the window's grid of that step), one
//!    step beyond each end, and each sample not above its neighbours brackets
//!    a minimum, found by Brent's method to [`TCA_TOLERANCE_S`]. A minimum is
//!    kept when it is at most D, in the interval's [t₀, t₁) (so an interval
//!    owns it once), strictly inside the window, and not on a stretch where d
//!    is constant (two copies of one element set never approach).
//!
//! What can fall through is what falls through a scan at the same step with
//! refinement: two minima of one pair less than a scan step apart. Between
//! them d² would have to be concave, and (d²)'' = 2(|ċ|² + c·c̈), where c̈ is
//! the difference of the two objects' gravity, at most 3μ|c|/r³ for objects
//! near each other: so it needs a relative speed under √(3μ/r³)·d, 0.1 km/s at
//! 50 km in low orbit, with which the distance changes by under 2 % over the
//! step. Such pairs (formations, objects just separated) have one minimum per
//! step found, the lower one.
//!
//! The knots' work ([`knots_work`]) and the memory
//! ([`screening_memory_bytes`]) are known before the screening starts. The
//! pairs the sieve tests and the candidates it refines are not: objects that
//! crowd together (thousands of copies of one set under other ids) make
//! many. The screening is given a [`Budget`] for them and stops with
//! [`ScreenError::TooDense`] when it would pass it, rather than run past its
//! estimate. The [`Cancel`] token stops every stage.

pub mod probability;

use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;

use crate::cancel::Cancel;
use crate::constants::{DECAY_RADIUS_KM, MU_KM3_S2};
use crate::elements::ElementSet;
use crate::frames::Vector;
use crate::propagate::{PropagationError, Propagator, Sampler, StateVector};
use crate::time::Instant;
use crate::work::Work;

/// Seconds between knots, the interval of the sieve.
pub const KNOT_STEP_S: f64 = 60.0;
/// The step of the scan of a candidate interval, seconds (a divisor of
/// [`KNOT_STEP_S`], so that the scan lies on the window's grid of this step).
pub const SCAN_STEP_S: f64 = 10.0;
/// Intervals whose knots are held at once.
pub const BLOCK_INTERVALS: usize = 60;
/// The edge of a cell of the sieve's grid, km: about an interval's chord in
/// low orbit, so that a box meets a few cells.
pub const CELL_KM: f64 = 500.0;
/// The tolerance of a time of closest approach, seconds.
pub const TCA_TOLERANCE_S: f64 = 1e-5;
/// |p̈| of an SGP4 path over μ/r² at most (J2 adds 0.5 % at the surface).
pub const ACCELERATION_MARGIN: f64 = 1.02;
/// How far below its mean perigee an SGP4 path may dip within the window, km.
pub const PERIGEE_MARGIN_KM: f64 = 200.0;
/// The most conjunctions one screening reports.
pub const MAX_CONJUNCTIONS: usize = 100_000;
/// The most candidates one interval may hold: the 2023 catalog has about 90
/// an interval, a few hundred at most.
pub const MAX_INTERVAL_CANDIDATES: usize = 16_000;
/// The most candidates one block of intervals may hold.
pub const MAX_BLOCK_CANDIDATES: usize = MAX_INTERVAL_CANDIDATES * BLOCK_INTERVALS;
/// The work of one pair test of the sieve, in propagations (its share of the
/// grid's building included): 58 ns against 340 ns for a propagation, the
/// 2023 catalog's day on this project's CI machine, rounded up.
pub const PAIR_TEST_WORK: f64 = 0.2;
/// The work of one conjunction's two probabilities, in propagations: about
/// 30 µs, 90 propagations, for the service's default assumptions, and more
/// for a hard body large against σ (up to [`probability::MAX_PANELS`]
/// panels); this allows 2,000.
pub const PROBABILITY_WORK: u64 = 2_000;
/// The share of a screening's budget beyond its knots that the sieve's pair
/// tests may take; the refinement may take the rest.
const SIEVE_SHARE: f64 = 0.6;

/// One object to screen.
#[derive(Debug, Clone)]
pub struct Object {
    /// The NORAD catalog number.
    pub norad_id: u64,
    /// Launch year and number, from the international designator.
    pub launch: Option<(u16, u16)>,
    /// The lowest radius its path is taken to reach, km.
    pub lowest_radius_km: f64,
    /// Its propagator (with the job's token).
    pub propagator: Propagator,
}

impl Object {
    /// The object of `set`, propagated by `propagator`.
    pub fn new(set: &ElementSet, propagator: Propagator) -> Self {
        let perigee_km = set.semi_major_axis_km() * (1.0 - set.elements.eccentricity);
        Self {
            norad_id: set.norad_id(),
            launch: set.elements.international_designator.as_deref().and_then(launch),
            lowest_radius_km: (perigee_km - PERIGEE_MARGIN_KM).max(DECAY_RADIUS_KM),
            propagator,
        }
    }

    /// How far the path may leave the chord over `interval_s`, km.
    fn chord_deviation_km(&self, interval_s: f64) -> f64 {
        ACCELERATION_MARGIN * MU_KM3_S2 / self.lowest_radius_km.powi(2) * interval_s * interval_s / 8.0
    }
}

/// The launch year and number of an international designator, `1998-067A`
/// or the TLE's `98067A` (years 57–99 are 19xx).
pub fn launch(designator: &str) -> Option<(u16, u16)> {
    let designator = designator.trim();
    let (year, number) = match designator.as_bytes().get(4) {
        Some(b'-') => (designator.get(..4)?.parse::<u16>().ok()?, designator.get(5..8)?),
        _ => {
            let year = designator.get(..2)?.parse::<u16>().ok()?;
            (if year >= 57 { 1900 + year } else { 2000 + year }, designator.get(2..5)?)
        }
    };
    Some((year, number.trim().parse().ok()?))
}

/// What to screen.
#[derive(Debug, Clone)]
pub struct Screening {
    /// The window's start.
    pub start: Instant,
    /// The window's length, seconds.
    pub duration_s: f64,
    /// The largest miss distance reported, km.
    pub threshold_km: f64,
    /// Which objects are primaries (by position); `None`: all against all.
    pub primaries: Option<Vec<bool>>,
    /// Skip pairs launched together.
    pub exclude_same_launch: bool,
    /// What the probabilities assume.
    pub assumptions: Assumptions,
    /// What it may spend beyond its knots.
    pub budget: Budget,
    /// Stops the screening.
    pub cancel: Cancel,
}

/// A close approach.
#[derive(Debug, Clone, PartialEq)]
pub struct Conjunction {
    /// The primary's position among the objects.
    pub primary: usize,
    /// The secondary's.
    pub secondary: usize,
    /// The time of closest approach.
    pub tca: Instant,
    /// The miss distance, km.
    pub miss_km: f64,
    /// The primary's TEME state at TCA.
    pub primary_state: StateVector,
    /// The secondary's.
    pub secondary_state: StateVector,
    /// Foster's probability of collision ([`probability::probability`]).
    pub probability: f64,
    /// Alfano's maximum probability ([`probability::max_probability`]).
    pub max_probability: f64,
}

impl Conjunction {
    /// |v₂ − v₁|, km/s.
    pub fn relative_speed_km_s(&self) -> f64 {
        (self.secondary_state.velocity_km_s - self.primary_state.velocity_km_s).norm()
    }

    /// The secondary relative to the primary in the primary's radial,
    /// in-track, cross-track frame, km.
    pub fn miss_ric_km(&self) -> Vector {
        let frame = ric_frame(&self.primary_state);
        frame * (self.secondary_state.position_km - self.primary_state.position_km)
    }
}

/// The rotation from TEME to the radial, in-track, cross-track frame of
/// `state` (its rows are the three unit vectors).
pub fn ric_frame(state: &StateVector) -> nalgebra::Matrix3<f64> {
    let radial = state.position_km.normalize();
    let cross = state.position_km.cross(&state.velocity_km_s).normalize();
    let in_track = cross.cross(&radial);
    nalgebra::Matrix3::from_rows(&[radial.transpose(), in_track.transpose(), cross.transpose()])
}

/// What a screening found.
#[derive(Debug, Clone)]
pub struct Screened {
    /// The conjunctions, by TCA.
    pub conjunctions: Vec<Conjunction>,
    /// The objects not screened (by position), and why.
    pub failed: Vec<(usize, PropagationError)>,
    /// The pair tests the sieve made.
    pub pair_tests: u64,
    /// The candidate intervals it refined.
    pub candidates: u64,
    /// The propagations the refinement took.
    pub refinement: u64,
}

/// Why a screening stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScreenError {
    /// The token was raised.
    #[error("the screening was cancelled")]
    Cancelled,
    /// The sieve or the refinement would pass its budget.
    #[error(
        "the catalog is denser than the screening's budget allows ({pair_tests} pair tests and {refinement} \
         propagations to refine candidates): objects crowd together (copies of one element set?)"
    )]
    TooDense {
        /// The pair tests allowed.
        pair_tests: u64,
        /// The refinement's propagations allowed.
        refinement: u64,
    },
    /// More conjunctions than one answer holds.
    #[error("more than {limit} conjunctions")]
    TooMany {
        /// [`MAX_CONJUNCTIONS`].
        limit: usize,
    },
}

/// The number of intervals of a window of `duration_s`.
pub fn intervals(duration_s: f64) -> u64 {
    (duration_s / KNOT_STEP_S).ceil().max(1.0) as u64
}

/// What a screening may spend beyond its knots: the sieve's pair tests, and
/// the propagations that refine its candidates. The number of candidates
/// is not known before the sieve has run (objects that crowd together make
/// many), so the screening is given a budget and stops with
/// [`ScreenError::TooDense`] at its end rather than run past it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Budget {
    /// Pair tests.
    pub pair_tests: u64,
    /// Propagations.
    pub refinement: u64,
}

impl Budget {
    /// `work` shared between the sieve and the refinement.
    pub fn from_work(work: Work) -> Self {
        let work = work.propagations() as f64;
        Self {
            pair_tests: (work * SIEVE_SHARE / PAIR_TEST_WORK) as u64,
            refinement: (work * (1.0 - SIEVE_SHARE)) as u64,
        }
    }

    /// No bound.
    pub fn unbounded() -> Self {
        Self { pair_tests: u64::MAX, refinement: u64::MAX }
    }
}

/// The work of [`screen`]'s knots: every object at every knot.
///
/// The knots are walked forward in time. After an object's epoch that walk
/// moves away from it, and SDP4's resonance integrator walks out once; before
/// the epoch it moves towards it, and the integrator restarts from the epoch
/// at every knot, so each of those knots costs its own steps.
pub fn knots_work(objects: &[Object], start: Instant, duration_s: f64) -> Work {
    let stop = start.checked_add_seconds(duration_s).unwrap_or(Instant::MAX);
    let count = intervals(duration_s) + 1;
    let knot = |k: u64| start.checked_add_seconds((k as f64 * KNOT_STEP_S).min(duration_s)).unwrap_or(stop);
    objects
        .iter()
        .map(|o| {
            let p = &o.propagator;
            let epoch = p.epoch();
            if start >= epoch || p.resonance_steps(start) == 0 {
                return p.sampling_work(count, start, stop);
            }
            let before: u64 = (0..count).map(knot).filter(|&t| t < epoch).map(|t| p.resonance_steps(t)).sum();
            Work::evaluations(count) + Work::resonance_steps(before) + p.sampling_work(0, epoch, stop.max(epoch))
        })
        .sum()
}

/// The memory of [`screen`], bytes, at most: a block's knots, the grids of
/// `threads` threads, the samplers, a block's candidates and the
/// conjunctions.
pub fn screening_memory_bytes(objects: usize, threads: usize) -> u64 {
    let n = objects as u64;
    let knots = n * (BLOCK_INTERVALS as u64 + 1) * std::mem::size_of::<Vector>() as u64;
    // Up to 27 cells a box, 16 bytes a cell, and a box.
    let grids = threads as u64 * n * (27 * 16 + 4 * std::mem::size_of::<Vector>() as u64);
    let samplers = n * std::mem::size_of::<Option<Sampler<'_>>>() as u64;
    let candidates = (MAX_BLOCK_CANDIDATES * std::mem::size_of::<Candidate>()) as u64;
    // Found before two copies of one on a knot are merged: twice as many.
    let conjunctions = (2 * MAX_CONJUNCTIONS * std::mem::size_of::<Conjunction>()) as u64;
    knots + grids + samplers + candidates + conjunctions
}

/// A candidate: an interval and a pair (primary first).
#[derive(Debug, Clone, Copy)]
struct Candidate {
    interval: u32,
    primary: u32,
    secondary: u32,
}

/// Screens `objects` as `screening` asks.
///
/// # Errors
/// [`ScreenError::Cancelled`] once the token is raised;
/// [`ScreenError::TooDense`] when the sieve or the refinement would pass
/// the budget, or a block holds more than [`MAX_BLOCK_CANDIDATES`];
/// [`ScreenError::TooMany`] past [`MAX_CONJUNCTIONS`].
pub fn screen(objects: &[Object], screening: &Screening) -> Result<Screened, ScreenError> {
    let cancel = &screening.cancel;
    let n = objects.len();
    let count = intervals(screening.duration_s) as usize;
    let deviation: Vec<f64> = objects.iter().map(|o| o.chord_deviation_km(KNOT_STEP_S)).collect();
    let budget = screening.budget;
    let too_dense = || ScreenError::TooDense { pair_tests: budget.pair_tests, refinement: budget.refinement };
    let (tests, spent) = (AtomicU64::new(0), AtomicU64::new(0));
    let threads = rayon::current_num_threads().max(1) as u64;
    let sieve = Sieve { objects, screening, deviation: &deviation };

    let mut samplers: Vec<Option<Sampler<'_>>> = objects.iter().map(|o| Some(o.propagator.sampler())).collect();
    let mut failed: Vec<Option<PropagationError>> = vec![None; n];
    let stride = BLOCK_INTERVALS + 1;
    let mut knots = vec![Vector::zeros(); n * stride];
    let mut conjunctions: Vec<Conjunction> = Vec::new();
    let mut candidates_refined = 0;
    for first in (0..count).step_by(BLOCK_INTERVALS) {
        let last = (first + BLOCK_INTERVALS).min(count);
        // Knots first..=last of every object.
        knots.par_chunks_mut(stride).zip(samplers.par_iter_mut()).zip(failed.par_iter_mut()).for_each(
            |((row, sampler), failure)| {
                let Some(walk) = sampler else { return };
                for (m, knot) in row.iter_mut().enumerate().take(last - first + 1) {
                    match walk.at(sieve.knot_time(first + m)) {
                        Ok(state) => *knot = state.position_km,
                        Err(error) => {
                            *failure = Some(error);
                            *sampler = None;
                            return;
                        }
                    }
                }
            },
        );
        if cancel.is_cancelled() || failed.iter().flatten().any(|e| *e == PropagationError::Cancelled) {
            return Err(ScreenError::Cancelled);
        }
        let live: Vec<bool> = failed.iter().map(Option::is_none).collect();
        let knot = |object: usize, k: usize| knots[object * stride + k - first];
        let found: Result<Vec<Vec<Candidate>>, ScreenError> = (first..last)
            .into_par_iter()
            .map(|k| {
                if cancel.is_cancelled() {
                    return Err(ScreenError::Cancelled);
                }
                // What is left of the budget, shared by the threads.
                let left = budget.pair_tests.saturating_sub(tests.load(Ordering::Relaxed)) / threads;
                let Some(found) = sieve.interval(k, &live, |i| (knot(i, k), knot(i, k + 1)), left) else {
                    return Err(if cancel.is_cancelled() { ScreenError::Cancelled } else { too_dense() });
                };
                if tests.fetch_add(found.tests, Ordering::Relaxed) + found.tests > budget.pair_tests {
                    return Err(too_dense());
                }
                Ok(found.candidates)
            })
            .collect();
        let candidates: Vec<Candidate> = found?.into_iter().flatten().collect();
        if candidates.len() > MAX_BLOCK_CANDIDATES {
            return Err(too_dense());
        }
        candidates_refined += candidates.len() as u64;
        let refined: Result<Vec<Vec<Conjunction>>, ScreenError> = candidates
            .par_iter()
            .map(|candidate| {
                if cancel.is_cancelled() {
                    return Err(ScreenError::Cancelled);
                }
                let k = candidate.interval as usize;
                let ends = |object: u32| (knot(object as usize, k), knot(object as usize, k + 1));
                let (found, cost) = sieve.refine(candidate, ends(candidate.primary), ends(candidate.secondary))?;
                if spent.fetch_add(cost, Ordering::Relaxed) + cost > budget.refinement {
                    return Err(too_dense());
                }
                Ok(found)
            })
            .collect();
        conjunctions.extend(refined?.into_iter().flatten());
        if conjunctions.len() > 2 * MAX_CONJUNCTIONS {
            return Err(ScreenError::TooMany { limit: MAX_CONJUNCTIONS });
        }
    }
    // A pair with an object that failed is not screened.
    conjunctions.retain(|c| failed[c.primary].is_none() && failed[c.secondary].is_none());
    // An interval owns a minimum in [t₀, t₁); one on a knot, found from both
    // sides within the tolerance, is kept once.
    conjunctions.sort_by_key(|c| (c.primary, c.secondary, c.tca));
    conjunctions.dedup_by(|later, earlier| {
        later.primary == earlier.primary
            && later.secondary == earlier.secondary
            && later.tca.seconds_since(earlier.tca) < 1e-3
    });
    if conjunctions.len() > MAX_CONJUNCTIONS {
        return Err(ScreenError::TooMany { limit: MAX_CONJUNCTIONS });
    }
    conjunctions.sort_by_key(|c| (c.tca, c.primary, c.secondary));
    let assessing = conjunctions.len() as u64 * PROBABILITY_WORK;
    if spent.fetch_add(assessing, Ordering::Relaxed) + assessing > budget.refinement {
        return Err(too_dense());
    }
    let assumptions = screening.assumptions;
    conjunctions.par_iter_mut().for_each(|c| {
        let encounter = probability::Encounter::new(
            &c.primary_state,
            &c.secondary_state,
            assumptions.sigma_ric_km,
            assumptions.hard_body_radius_km,
        );
        c.probability = probability::probability(&encounter);
        c.max_probability = probability::max_probability(&encounter).0;
    });
    Ok(Screened {
        conjunctions,
        failed: failed.into_iter().enumerate().filter_map(|(i, e)| e.map(|e| (i, e))).collect(),
        pair_tests: tests.into_inner(),
        candidates: candidates_refined,
        refinement: spent.into_inner(),
    })
}

/// The sieve of one screening.
struct Sieve<'a> {
    objects: &'a [Object],
    screening: &'a Screening,
    deviation: &'a [f64],
}

/// What the sieve found in one interval.
struct IntervalCandidates {
    candidates: Vec<Candidate>,
    tests: u64,
}

impl Sieve<'_> {
    /// Whether the pair (i, j) is screened at all, and which is the primary.
    fn pair(&self, i: usize, j: usize) -> Option<(usize, usize)> {
        let (a, b) = (&self.objects[i], &self.objects[j]);
        // Two sets of one object (two epochs) are not two objects.
        if a.norad_id == b.norad_id {
            return None;
        }
        if self.screening.exclude_same_launch && a.launch.is_some() && a.launch == b.launch {
            return None;
        }
        let by_id = if a.norad_id < b.norad_id { (i, j) } else { (j, i) };
        match &self.screening.primaries {
            None => Some(by_id),
            Some(primary) => match (primary[i], primary[j]) {
                (true, true) => Some(by_id),
                (true, false) => Some((i, j)),
                (false, true) => Some((j, i)),
                (false, false) => None,
            },
        }
    }

    /// The candidates of interval `k`, whose knots (start, end) `chord` gives
    /// for each object that is `live`.
    ///
    /// It stops, and answers `None`, past `max_tests` pair tests or
    /// [`MAX_INTERVAL_CANDIDATES`] candidates, or when the token is raised.
    fn interval(
        &self,
        k: usize,
        live: &[bool],
        chord: impl Fn(usize) -> (Vector, Vector),
        max_tests: u64,
    ) -> Option<IntervalCandidates> {
        let margin = 0.5 * self.screening.threshold_km;
        let mut boxes = Vec::with_capacity(self.objects.len());
        let mut cells: Vec<(u64, u32)> = Vec::with_capacity(self.objects.len() * 4);
        for (i, &alive) in live.iter().enumerate() {
            let (p0, p1) = chord(i);
            let grow = self.deviation[i] + margin;
            let low = p0.inf(&p1).add_scalar(-grow);
            let high = p0.sup(&p1).add_scalar(grow);
            boxes.push((low, high, p0, p1));
            if !alive {
                continue;
            }
            let (l, h) = (cell(&low), cell(&high));
            for x in l[0]..=h[0] {
                for y in l[1]..=h[1] {
                    for z in l[2]..=h[2] {
                        cells.push((key([x, y, z]), i as u32));
                    }
                }
            }
        }
        radsort::sort_by_key(&mut cells, |&(key, object)| (key, object));
        let mut found = IntervalCandidates { candidates: Vec::new(), tests: 0 };
        for run in cells.chunk_by(|a, b| a.0 == b.0) {
            for (m, &(here, i)) in run.iter().enumerate() {
                for &(_, j) in &run[m + 1..] {
                    found.tests += 1;
                    if found.tests > max_tests
                        || found.candidates.len() > MAX_INTERVAL_CANDIDATES
                        || (found.tests.is_multiple_of(65_536) && self.screening.cancel.is_cancelled())
                    {
                        return None;
                    }
                    let (i, j) = (i as usize, j as usize);
                    let (a, b) = (&boxes[i], &boxes[j]);
                    // The boxes meet in this cell only once: at the cell of
                    // their overlap's lowest corner.
                    let overlap = a.0.sup(&b.0);
                    if key(cell(&overlap)) != here || (0..3).any(|axis| a.0[axis] > b.1[axis] || b.0[axis] > a.1[axis])
                    {
                        continue;
                    }
                    let Some((primary, secondary)) = self.pair(i, j) else { continue };
                    let closest = segment_minimum(&(b.2 - a.2), &(b.3 - a.3));
                    if closest <= self.screening.threshold_km + self.deviation[i] + self.deviation[j] {
                        found.candidates.push(Candidate {
                            interval: k as u32,
                            primary: primary as u32,
                            secondary: secondary as u32,
                        });
                    }
                }
            }
        }
        Some(found)
    }
}

/// The grid cell holding `point`.
fn cell(point: &Vector) -> [i64; 3] {
    [0, 1, 2].map(|axis| (point[axis] / CELL_KM).floor() as i64)
}

/// One key per cell: 21 bits an axis, offset to be positive (the Hill sphere
/// is 3,000 cells across).
fn key(cell: [i64; 3]) -> u64 {
    let axis = |c: i64| ((c + (1 << 20)) as u64) & ((1 << 21) - 1);
    (axis(cell[0]) << 42) | (axis(cell[1]) << 21) | axis(cell[2])
}

/// min over s ∈ [0, 1] of |c₀ + s(c₁ − c₀)|.
fn segment_minimum(c0: &Vector, c1: &Vector) -> f64 {
    let change = c1 - c0;
    let length = change.norm_squared();
    let s = if length > 0.0 { (-c0.dot(&change) / length).clamp(0.0, 1.0) } else { 0.0 };
    (c0 + change * s).norm()
}

impl Sieve<'_> {
    /// The time of knot `k`: the start plus k steps, the last at the end.
    fn knot_time(&self, k: usize) -> Instant {
        self.offset_time((k as f64 * KNOT_STEP_S).min(self.screening.duration_s))
    }

    /// The time `offset` seconds into the window.
    fn offset_time(&self, offset: f64) -> Instant {
        let start = self.screening.start;
        start.checked_add_seconds(offset).unwrap_or(start)
    }

    /// The conjunctions of one candidate interval, whose knots are `primary`'s
    /// and `secondary`'s ends, and the propagations it took.
    ///
    /// The interval is cut in two at a point of the scan's grid, and each
    /// half is tested as the sieve tests an interval, with δ scaled by the
    /// square of its length; a half that could come within the threshold is
    /// cut again, down to single scan steps. The steps left standing are
    /// scanned for minima as [`minima`] does; every step that holds a
    /// minimum at most the threshold stands (its bound is at most that
    /// minimum).
    fn refine(
        &self,
        candidate: &Candidate,
        primary: (Vector, Vector),
        secondary: (Vector, Vector),
    ) -> Result<(Vec<Conjunction>, u64), ScreenError> {
        let (i, j) = (candidate.primary as usize, candidate.secondary as usize);
        let (p, s) = (&self.objects[i].propagator, &self.objects[j].propagator);
        let cost = std::cell::Cell::new(0u64);
        let states = |offset: f64| -> Result<(StateVector, StateVector), PropagationError> {
            let at = self.offset_time(offset);
            cost.set(cost.get() + (p.sampling_work(1, at, at) + s.sampling_work(1, at, at)).propagations());
            Ok((p.at(at)?, s.at(at)?))
        };
        let relative = |offset: f64| -> Result<Vector, PropagationError> {
            let (a, b) = states(offset)?;
            Ok(b.position_km - a.position_km)
        };
        let distance = |offset: f64| relative(offset).map(|c| c.norm());
        let k = candidate.interval as usize;
        let (from, to) = (k as f64 * KNOT_STEP_S, ((k + 1) as f64 * KNOT_STEP_S).min(self.screening.duration_s));
        let deviation = self.deviation[i] + self.deviation[j];
        let threshold = self.screening.threshold_km;
        // Pieces (from, to, c(from), c(to)) still to test, and the scan steps
        // left standing.
        let mut pieces = vec![(from, to, secondary.0 - primary.0, secondary.1 - primary.1)];
        let mut standing: Vec<(f64, f64)> = Vec::new();
        let outcome = (|| {
            while let Some((a, b, ca, cb)) = pieces.pop() {
                let shrink = ((b - a) / KNOT_STEP_S).powi(2);
                if segment_minimum(&ca, &cb) - deviation * shrink > threshold {
                    continue;
                }
                if b - a <= SCAN_STEP_S * (1.0 + 1e-9) {
                    standing.push((a, b));
                    continue;
                }
                let middle = (a + ((b - a) / 2.0 / SCAN_STEP_S).round().max(1.0) * SCAN_STEP_S).min(b);
                let cm = relative(middle)?;
                pieces.push((a, middle, ca, cm));
                pieces.push((middle, b, cm, cb));
            }
            standing.sort_by(|x, y| x.0.total_cmp(&y.0));
            let mut found = Vec::new();
            // Each run of adjacent standing steps is scanned as one.
            for run in standing.chunk_by(|x, y| x.1 >= y.0) {
                found.extend(minima(self.screening, &distance, run[0].0, run[run.len() - 1].1)?);
            }
            found
                .into_iter()
                .map(|(tca, miss)| {
                    let (a, b) = states(tca)?;
                    Ok(Conjunction {
                        primary: i,
                        secondary: j,
                        tca: self.offset_time(tca),
                        miss_km: miss,
                        primary_state: a,
                        secondary_state: b,
                        probability: f64::NAN,
                        max_probability: f64::NAN,
                    })
                })
                .collect::<Result<Vec<_>, PropagationError>>()
        })();
        match outcome {
            Ok(found) => Ok((found, cost.get())),
            Err(PropagationError::Cancelled) => Err(ScreenError::Cancelled),
            // The knots of both propagated, but a time between them may not
            // (a decay just past one): no minimum is found there.
            Err(_) => Ok((Vec::new(), cost.get())),
        }
    }
}

/// The minima (offset from the window's start, distance) of `distance` that
/// the interval [from, to) owns.
fn minima(
    screening: &Screening,
    distance: &impl Fn(f64) -> Result<f64, PropagationError>,
    from: f64,
    to: f64,
) -> Result<Vec<(f64, f64)>, PropagationError> {
    let window = screening.duration_s;
    let first = ((from / SCAN_STEP_S).floor() - 1.0).max(0.0);
    let last = ((to / SCAN_STEP_S).ceil() + 1.0).min((window / SCAN_STEP_S).ceil());
    let mut scan = Vec::new();
    let mut m = first;
    while m <= last {
        let offset = (m * SCAN_STEP_S).min(window);
        scan.push((offset, distance(offset)?));
        m += 1.0;
    }
    let mut found = Vec::new();
    for w in scan.windows(3) {
        let [(a, da), (_, db), (c, dc)] = [w[0], w[1], w[2]];
        if db > da || db > dc {
            continue;
        }
        let (tca, minus) = crate::search::brent_maximum(|x| distance(x).map(|d| -d), a, c, TCA_TOLERANCE_S)?;
        let miss = -minus;
        if miss > screening.threshold_km || tca < from || tca >= to {
            continue;
        }
        // Strictly inside the window, and a minimum of a d that moves: two
        // copies of one set are at one distance throughout. (A slow pair's d
        // is flat, within SGP4's rounding, over milliseconds about its
        // minimum, so a lower value a millisecond off is no reason to drop it.)
        if tca <= 2.0 * TCA_TOLERANCE_S || tca >= window - 2.0 * TCA_TOLERANCE_S {
            continue;
        }
        if da == db && db == dc {
            continue;
        }
        found.push((tca, miss));
    }
    Ok(found)
}

/// One object of an assessed conjunction, as the answers name it.
#[derive(Debug, Clone, PartialEq)]
pub struct Party {
    /// Its position among the catalog's entries.
    pub index: usize,
    /// The NORAD catalog number.
    pub norad_id: u64,
    /// Its name, if the set had one.
    pub name: Option<String>,
    /// Its international designator, if the set had one.
    pub designator: Option<String>,
    /// Its TEME state at TCA.
    pub state: StateVector,
}

/// A conjunction with its probabilities, as the answers report it.
#[derive(Debug, Clone, PartialEq)]
pub struct Assessment {
    /// The time of closest approach.
    pub tca: Instant,
    /// The miss distance, km.
    pub miss_km: f64,
    /// |v₂ − v₁|, km/s.
    pub relative_speed_km_s: f64,
    /// The secondary relative to the primary in the primary's radial,
    /// in-track, cross-track frame, km.
    pub miss_ric_km: Vector,
    /// The secondary's velocity relative to the primary's in that frame, km/s.
    pub relative_velocity_ric_km_s: Vector,
    /// Foster's probability of collision.
    pub probability: f64,
    /// Alfano's maximum probability.
    pub max_probability: f64,
    /// The primary.
    pub primary: Party,
    /// The secondary.
    pub secondary: Party,
}

/// The assumptions under which conjunctions are assessed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Assumptions {
    /// Each object's 1-σ position error, radial, in-track, cross-track, km.
    pub sigma_ric_km: [f64; 3],
    /// The pair's combined hard-body radius, km.
    pub hard_body_radius_km: f64,
}

impl Assessment {
    /// `conjunction` as the answers report it, its objects named by `party`
    /// (from the object's position and its state).
    pub fn new(conjunction: &Conjunction, party: impl Fn(usize, StateVector) -> Party) -> Self {
        let frame = ric_frame(&conjunction.primary_state);
        Self {
            tca: conjunction.tca,
            miss_km: conjunction.miss_km,
            relative_speed_km_s: conjunction.relative_speed_km_s(),
            miss_ric_km: conjunction.miss_ric_km(),
            relative_velocity_ric_km_s: frame
                * (conjunction.secondary_state.velocity_km_s - conjunction.primary_state.velocity_km_s),
            probability: conjunction.probability,
            max_probability: conjunction.max_probability,
            primary: party(conjunction.primary, conjunction.primary_state),
            secondary: party(conjunction.secondary, conjunction.secondary_state),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::{ReadLimits, read_catalog};
    use crate::propagate::Model;

    fn catalog() -> Vec<ElementSet> {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/catalog/active-2023-07-04.txt");
        let text = std::fs::read_to_string(path).unwrap();
        let entries = read_catalog(&text, true, ReadLimits::unbounded()).unwrap();
        entries.into_iter().map(|e| e.result.unwrap()).collect()
    }

    fn objects(sets: &[ElementSet]) -> Vec<Object> {
        sets.iter().map(|set| Object::new(set, Propagator::new(set, Model::Sgp4).unwrap())).collect()
    }

    fn start() -> Instant {
        Instant::parse_rfc3339("2023-07-04T12:00:00Z").unwrap()
    }

    fn screening(duration_s: f64, primaries: Option<Vec<bool>>) -> Screening {
        Screening {
            start: start(),
            duration_s,
            threshold_km: 5.0,
            primaries,
            exclude_same_launch: false,
            assumptions: Assumptions { sigma_ric_km: [0.1, 0.3, 0.1], hard_body_radius_km: 0.02 },
            budget: Budget::unbounded(),
            cancel: Cancel::new(),
        }
    }

    #[test]
    fn launches_from_both_designator_forms() {
        assert_eq!(launch("1998-067A"), Some((1998, 67)));
        assert_eq!(launch("98067A"), Some((1998, 67)));
        assert_eq!(launch("23067BZ"), Some((2023, 67)));
        assert_eq!(launch("57001B"), Some((1957, 1)));
        assert_eq!(launch(""), None);
        assert_eq!(launch("UNKNOWN"), None);
    }

    /// The sieve's soundness rests on δ: over every object of the catalog and
    /// intervals spread over the day, the path sampled each second never
    /// leaves its chord by more than δ.
    #[test]
    fn the_chord_bound_holds_on_the_whole_catalog() {
        let sets = catalog();
        let objects = objects(&sets);
        let worst: f64 = objects
            .par_iter()
            .map(|object| {
                let delta = object.chord_deviation_km(KNOT_STEP_S);
                let mut worst: f64 = 0.0;
                for k in [0, 97, 401, 1_013] {
                    let t0 = start().checked_add_seconds(k as f64 * KNOT_STEP_S).unwrap();
                    let at = |s: f64| object.propagator.at(t0.checked_add_seconds(s).unwrap()).unwrap().position_km;
                    let (p0, p1) = (at(0.0), at(KNOT_STEP_S));
                    for s in 1..KNOT_STEP_S as usize {
                        let f = s as f64 / KNOT_STEP_S;
                        let chord = p0 + (p1 - p0) * f;
                        worst = worst.max((at(s as f64) - chord).norm() / delta);
                    }
                }
                worst
            })
            .reduce(|| 0.0, f64::max);
        // δ is a bound, and not a loose one: the worst path comes near it.
        assert!(worst <= 1.0, "a path leaves its chord by {worst} δ");
        assert!(worst > 0.3, "δ is {} times the worst deviation", 1.0 / worst);
    }

    /// The local minima of the distance between `primary` and `secondary`
    /// under the threshold, by a scan at 10 s over the window and a
    /// golden-section search of each sample not above its neighbours: the
    /// brute force, written apart from the screening's code.
    fn brute_force(
        primary: &Propagator,
        secondary: &Propagator,
        duration_s: f64,
        threshold_km: f64,
    ) -> Vec<(f64, f64)> {
        let distance = |t: f64| {
            let at = start().checked_add_seconds(t).unwrap();
            (primary.at(at).unwrap().position_km - secondary.at(at).unwrap().position_km).norm()
        };
        let steps = (duration_s / 10.0) as usize;
        let scan: Vec<f64> = (0..=steps).map(|k| distance(k as f64 * 10.0)).collect();
        let mut found = Vec::new();
        for k in 1..steps {
            // A sample is at most 5 s from the minimum, at up to 16 km/s.
            if scan[k] > scan[k - 1] || scan[k] > scan[k + 1] || scan[k] > threshold_km + 80.0 {
                continue;
            }
            let (mut a, mut b) = ((k - 1) as f64 * 10.0, (k + 1) as f64 * 10.0);
            let ratio = (5f64.sqrt() - 1.0) / 2.0;
            while b - a > 1e-6 {
                let (x, y) = (b - ratio * (b - a), a + ratio * (b - a));
                if distance(x) < distance(y) {
                    b = y;
                } else {
                    a = x;
                }
            }
            let t = 0.5 * (a + b);
            let d = distance(t);
            if d <= threshold_km && t > 0.0 && t < duration_s && !(scan[k - 1] == scan[k] && scan[k] == scan[k + 1]) {
                found.push((t, d));
            }
        }
        found
    }

    /// Recall and accuracy against the brute force for `primaries` (NORAD
    /// ids) against every object whose radius range can meet theirs.
    ///
    /// With `near_only` the screening is given only the objects whose radius
    /// ranges can meet a primary's (the brute force's own filter below): the
    /// others cannot approach a primary, so its conjunctions are the same,
    /// for a fraction of the knots.
    fn against_brute_force(ids: &[u64], duration_s: f64, near_only: bool) {
        let mut sets = catalog();
        if near_only {
            let range = |set: &ElementSet| {
                let a = set.semi_major_axis_km();
                (a * (1.0 - set.elements.eccentricity) - 100.0, a * (1.0 + set.elements.eccentricity) + 100.0)
            };
            let primaries: Vec<(f64, f64)> = sets.iter().filter(|s| ids.contains(&s.norad_id())).map(range).collect();
            sets.retain(|s| {
                let (lo, hi) = range(s);
                primaries.iter().any(|&(p_lo, p_hi)| lo <= p_hi + 5.0 && p_lo <= hi + 5.0)
            });
        }
        let objects = objects(&sets);
        let primaries: Vec<bool> = objects.iter().map(|o| ids.contains(&o.norad_id)).collect();
        assert_eq!(primaries.iter().filter(|&&p| p).count(), ids.len());
        let screened = screen(&objects, &screening(duration_s, Some(primaries.clone()))).unwrap();
        // Radius ranges from the mean elements, 100 km wider each side than
        // SGP4's short-period terms move them.
        let range = |set: &ElementSet| {
            let a = set.semi_major_axis_km();
            (a * (1.0 - set.elements.eccentricity) - 100.0, a * (1.0 + set.elements.eccentricity) + 100.0)
        };
        let mut expected: Vec<(usize, usize, f64, f64)> = (0..objects.len())
            .filter(|&p| primaries[p])
            .flat_map(|p| (0..objects.len()).map(move |s| (p, s)))
            .filter(|&(p, s)| {
                let ((lo_p, hi_p), (lo_s, hi_s)) = (range(&sets[p]), range(&sets[s]));
                s != p
                    && objects[p].norad_id != objects[s].norad_id
                    && lo_s <= hi_p + 5.0
                    && lo_p <= hi_s + 5.0
                    && !(primaries[s] && objects[s].norad_id < objects[p].norad_id)
            })
            .collect::<Vec<_>>()
            .par_iter()
            .flat_map_iter(|&(p, s)| {
                brute_force(&objects[p].propagator, &objects[s].propagator, duration_s, 5.0)
                    .into_iter()
                    .map(move |(t, d)| (p, s, t, d))
            })
            .collect();
        expected.sort_by(|a, b| (a.0, a.1, a.2).partial_cmp(&(b.0, b.1, b.2)).unwrap());
        assert!(!expected.is_empty());
        let mut answer: Vec<(usize, usize, f64, f64)> = screened
            .conjunctions
            .iter()
            .map(|c| {
                let (p, s) = if primaries[c.primary]
                    && (!primaries[c.secondary] || objects[c.primary].norad_id < objects[c.secondary].norad_id)
                {
                    (c.primary, c.secondary)
                } else {
                    (c.secondary, c.primary)
                };
                (p, s, c.tca.seconds_since(start()), c.miss_km)
            })
            .collect();
        answer.sort_by(|a, b| (a.0, a.1, a.2).partial_cmp(&(b.0, b.1, b.2)).unwrap());
        // TCA to 1 ms; but a slow pair's distance is flat to within SGP4's
        // rounding (1e-9 km) over √(2d·1e-9)/w about its minimum, and no
        // search can place it closer than that.
        let speeds: std::collections::HashMap<(usize, usize), f64> = screened
            .conjunctions
            .iter()
            .map(|c| ((c.primary.min(c.secondary), c.primary.max(c.secondary)), c.relative_speed_km_s()))
            .collect();
        let tolerance = |p: usize, s: usize, d: f64| {
            let w = speeds.get(&(p.min(s), p.max(s))).copied().unwrap_or(f64::INFINITY);
            1e-3f64.max(4.0 * (2.0 * d.max(1e-3) * 1e-9).sqrt() / w)
        };
        for &(p, s, t, d) in &expected {
            let hit = answer.iter().find(|a| a.0 == p && a.1 == s && (a.2 - t).abs() < tolerance(p, s, d));
            let hit = hit
                .unwrap_or_else(|| panic!("missed {} / {} at {t} s, {d} km", objects[p].norad_id, objects[s].norad_id));
            assert!(
                (hit.3 - d).abs() < 1e-3,
                "{} / {}: miss {} km against {d}",
                objects[p].norad_id,
                objects[s].norad_id,
                hit.3
            );
        }
        for a in &answer {
            assert!(
                expected.iter().any(|e| e.0 == a.0 && e.1 == a.1 && (e.2 - a.2).abs() < tolerance(a.0, a.1, a.3)),
                "{} / {} at {} s ({} km) is not confirmed",
                objects[a.0].norad_id,
                objects[a.1].norad_id,
                a.2,
                a.3
            );
        }
        eprintln!("{} conjunctions of {ids:?}, all confirmed", expected.len());
    }

    #[test]
    fn an_o3b_finds_what_a_brute_force_finds() {
        against_brute_force(&[43234], 86_400.0, true);
    }

    /// The ISS (with its docked vehicles), two Starlinks, the objects with
    /// the most conjunctions in the day (a rideshare deployment, 2023-047C
    /// and ORBWEAVER 1), an Iridium, a OneWeb raising its orbit, a GPS, a GEO
    /// and a Molniya (whose orbit crosses every other) against the whole
    /// catalog for a day.
    #[test]
    #[ignore = "exhaustive (a few minutes): .ci/run runs it"]
    fn a_sample_of_primaries_finds_what_a_brute_force_finds() {
        against_brute_force(&[25544, 44714, 56155, 43795, 45045, 41925, 55802, 32711, 41866, 40296], 86_400.0, false);
    }

    #[test]
    fn all_against_all_is_each_pair_once_with_the_lower_id_primary() {
        let sets = catalog();
        let objects = objects(&sets[..2_000]);
        let screened = screen(&objects, &screening(6.0 * 3_600.0, None)).unwrap();
        assert!(screened.conjunctions.len() > 10, "{}", screened.conjunctions.len());
        for c in &screened.conjunctions {
            assert!(objects[c.primary].norad_id < objects[c.secondary].norad_id);
            assert!(c.miss_km <= 5.0);
            assert!(c.probability.is_finite() && c.max_probability >= c.probability);
        }
        assert!(screened.conjunctions.windows(2).all(|w| w[0].tca <= w[1].tca));
    }

    #[test]
    fn copies_of_one_set_never_approach_and_a_crowd_stops_at_its_budget() {
        let sets = catalog();
        let iss = sets.iter().find(|s| s.norad_id() == 25544).unwrap().clone();
        // Copies with one NORAD id are one object.
        let copies = objects(&vec![iss.clone(); 50]);
        let screened = screen(&copies, &screening(3_600.0, None)).unwrap();
        assert!(screened.conjunctions.is_empty());
        // Copies under distinct ids sit at distance 0 all along: no minimum,
        // but a crowd the budget stops.
        let mut crowd = objects(&vec![iss; 400]);
        for (k, object) in crowd.iter_mut().enumerate() {
            object.norad_id = 90_000 + k as u64;
        }
        let mut tight = screening(3_600.0, None);
        tight.budget = Budget::from_work(Work(1_000_000));
        assert!(matches!(screen(&crowd, &tight), Err(ScreenError::TooDense { .. })));
    }

    #[test]
    fn knots_before_a_resonant_epoch_count_a_walk_each() {
        let sets = catalog();
        let molniya = sets.iter().find(|s| s.norad_id() == 40296).unwrap();
        let object = objects(std::slice::from_ref(molniya)).remove(0);
        let day_before = |days: f64| molniya.epoch.checked_add_seconds(-days * 86_400.0).unwrap();
        // A day starting 200 days before the epoch: 1,441 walks of about
        // 400 steps, a half propagation each.
        let work = knots_work(std::slice::from_ref(&object), day_before(200.0), 86_400.0).propagations();
        assert!(work >= 1_441 * 398 / 2, "{work}");
        // After the epoch one walk serves every knot.
        let after = knots_work(std::slice::from_ref(&object), molniya.epoch, 86_400.0).propagations();
        assert!(after < 1_441 + 10, "{after}");
    }

    #[test]
    fn a_raised_token_stops_the_screening() {
        let sets = catalog();
        let objects = objects(&sets[..500]);
        let s = screening(86_400.0, None);
        s.cancel.cancel();
        assert_eq!(screen(&objects, &s).unwrap_err(), ScreenError::Cancelled);
    }

    #[test]
    fn same_launch_pairs_are_skipped_when_asked() {
        let sets = catalog();
        let objects = objects(&sets[..3_000]);
        let all = screen(&objects, &screening(6.0 * 3_600.0, None)).unwrap();
        let same = |c: &Conjunction| {
            objects[c.primary].launch.is_some() && objects[c.primary].launch == objects[c.secondary].launch
        };
        assert!(all.conjunctions.iter().any(same), "no same-launch pair to skip");
        let mut apart = screening(6.0 * 3_600.0, None);
        apart.exclude_same_launch = true;
        let apart = screen(&objects, &apart).unwrap();
        assert!(!apart.conjunctions.iter().any(same));
        assert_eq!(apart.conjunctions.len(), all.conjunctions.iter().filter(|c| !same(c)).count());
    }
}
