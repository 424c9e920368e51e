//! Passes over a ground station: AOS, TCA and LOS by root finding on elevation.
//!
//! The elevation e(t) above the threshold (the station's [`Horizon`]: its
//! least elevation, its mask at the satellite's azimuth, and the refraction of
//! the elevation compared with them) is sampled on a grid whose step comes from
//! the orbit's geometry: two degrees of mean anomaly, divided by the ratio of
//! the angular rate at perigee to the mean rate, (1 + e)² / (1 − e²)^{3/2}, so
//! that even a Molniya's perigee passage is sampled every two degrees of true
//! anomaly. Then
//! * every sign change of e − mask is refined to a root (AOS, LOS);
//! * every local maximum below the mask is refined, and a grazing pass whose
//!   true maximum clears the mask between two samples is found; every local
//!   minimum above the mask likewise splits a pass whose dip below it falls
//!   between samples;
//! * the pass's highest local maximum is refined for TCA (time of greatest
//!   elevation) — Molniya passes can have several.
//!
//! Roots are found by the Illinois variant of false position, which keeps the
//! root bracketed and converges superlinearly on these smooth functions (5–7
//! evaluations where bisection takes 20); maxima by Brent's parabolic search
//! (about 6 where golden section takes 22).

use crate::constants::MU_KM3_S2;
use crate::elements::ElementSet;
use crate::frames::{Site, azimuth_deg};
use crate::propagate::{PropagationError, Propagator, Sampler, StateVector};
use crate::time::Instant;
use crate::work::Work;

mod horizon;
mod retune;
mod rotator;
pub mod stream;
mod track;
mod visibility;
use crate::search::{bracketed_root, brent_maximum, search_step_s};
pub use horizon::{
    Horizon, HorizonMask, LOWEST_REFRACTED_DEG, MASK_ELEVATION_RANGE_DEG, MAX_MASK_POINTS, MaskError, Refraction,
    VERTEX_EVALUATIONS,
};
pub use retune::{RETUNE_EVALUATIONS, RETUNE_GRID_S, RetuneCommand, retune, retune_bound, retune_work};
pub use rotator::{Command, Mode, Pointing, Rotator, RotatorError, RotatorPlan, RotatorWalk, angle_between_deg};
pub use track::{
    MIN_TRACK_STEP_S, TRACK_REFINEMENT_EVALUATIONS, Track, TrackSample, track, track_sample_count, track_times,
    track_work,
};
pub use visibility::{Lighting, Visibility, VisibilityType, VisibleWindow, visible_passes, visible_search_work};

/// AOS and LOS are refined to this many seconds.
const ROOT_TOLERANCE_S: f64 = 1e-4;
/// TCA is refined to this many seconds.
const MAXIMUM_TOLERANCE_S: f64 = 1e-3;
/// Mask points this far below the satellite's elevation at both ends of a
/// step, degrees, cannot hide it within the step, and are not sampled.
const MASK_NEAR_DEG: f64 = 2.0;

/// One pass of a satellite over a site.
#[derive(Debug, Clone, PartialEq)]
pub struct Pass {
    /// Acquisition of signal: the elevation rises through the threshold (or the window start).
    pub aos: Instant,
    /// The time of greatest elevation.
    pub tca: Instant,
    /// Loss of signal: the elevation falls through the threshold (or the window end).
    pub los: Instant,
    /// The greatest elevation, degrees (apparent, with refraction).
    pub max_elevation_deg: f64,
    /// Azimuth at AOS, degrees.
    pub aos_azimuth_deg: f64,
    /// Azimuth at TCA, degrees.
    pub tca_azimuth_deg: f64,
    /// Azimuth at LOS, degrees.
    pub los_azimuth_deg: f64,
    /// The pass was in progress at the window start (AOS is the start).
    pub aos_at_window_start: bool,
    /// The pass was still in progress at the window end (LOS is the end).
    pub los_at_window_end: bool,
    /// How it can be seen by eye: found by [`visible_passes`], `None` from [`passes`].
    pub visibility: Option<Visibility>,
}

/// Which passes to keep: those whose highest elevation reaches
/// `min_max_elevation_deg`, and that last at least `min_duration_s`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PassFilter {
    /// The least greatest elevation, degrees.
    pub min_max_elevation_deg: Option<f64>,
    /// The least LOS − AOS, seconds.
    pub min_duration_s: Option<f64>,
}

impl PassFilter {
    /// Whether `pass` is kept.
    pub fn keeps(&self, pass: &Pass) -> bool {
        self.min_max_elevation_deg.is_none_or(|least| pass.max_elevation_deg >= least)
            && self.min_duration_s.is_none_or(|least| pass.los.seconds_since(pass.aos) >= least)
    }
}

/// How long a satellite far from a site stays out of its view: it can only be
/// seen within the central angle `reach` of the site, and the angle between them
/// changes at most at `rate` (the satellite's angular rate at perigee plus the
/// Earth's rotation).
///
/// Both come from the osculating orbits at the two ends of the window, not from
/// the element set: lunisolar perturbations move a deep-space apogee by up to
/// 16% within three years of the epoch. Within a 14-day window, over the real
/// catalog at 0, 1, 3 and 8 years from the epoch, the distance stayed within
/// 0.4% (deep space) or 52 km (near Earth) of the larger osculating apogee, and
/// the angular rate within 0.8% of the larger osculating perigee rate; the
/// margins below are five times that.
struct OutOfView {
    reach_rad: f64,
    cos_reach: f64,
    rate_rad_s: f64,
}

impl OutOfView {
    fn new(
        ends: Result<(StateVector, StateVector), PropagationError>,
        site: &Site,
        mask_deg: f64,
    ) -> Result<Self, PropagationError> {
        let ((apogee_0, rate_0), (apogee_1, rate_1)) = match ends {
            Ok((first, last)) => (osculating(&first), osculating(&last)),
            Err(PropagationError::Cancelled) => return Err(PropagationError::Cancelled),
            // The search itself will meet the error; until then, skip nothing.
            Err(_) => return Ok(Self { reach_rad: std::f64::consts::PI, cos_reach: -1.0, rate_rad_s: f64::INFINITY }),
        };
        let farthest_km = 1.02 * apogee_0.max(apogee_1) + 100.0;
        let mask = mask_deg.to_radians();
        // The horizon of a sphere through the site; half a degree more for the
        // ellipsoid's vertical, which leans up to 0.19° from the radial one.
        let reach_rad =
            (site.position_km.norm() * mask.cos() / farthest_km).clamp(-1.0, 1.0).acos() - mask + 0.5f64.to_radians();
        Ok(Self {
            reach_rad,
            cos_reach: reach_rad.cos(),
            rate_rad_s: 1.05 * rate_0.max(rate_1) + crate::constants::EARTH_ROTATION_RAD_S,
        })
    }

    /// Seconds during which a satellite whose central angle from the site has
    /// the cosine `cos_central` certainly stays out of view.
    fn quiet_s(&self, cos_central: f64) -> f64 {
        if cos_central >= self.cos_reach {
            return 0.0;
        }
        ((libm::acos(cos_central.max(-1.0)) - self.reach_rad) / self.rate_rad_s).max(0.0)
    }
}

/// The apogee distance (km) and the angular rate at perigee (rad/s) of the
/// osculating two-body orbit through `state`: a = 1 / (2/r − v²/μ), the
/// eccentricity vector e = ((v² − μ/r) r − (r·v) v) / μ, apogee a (1 + e) and
/// perigee rate h / (a (1 − e))² with h = |r × v|. An open orbit has no apogee.
fn osculating(state: &StateVector) -> (f64, f64) {
    let (r, v) = (&state.position_km, &state.velocity_km_s);
    let (radius, speed2) = (r.norm(), v.norm_squared());
    let a = 1.0 / (2.0 / radius - speed2 / MU_KM3_S2);
    let e = (((speed2 - MU_KM3_S2 / radius) * r - r.dot(v) * v) / MU_KM3_S2).norm();
    if !(a > 0.0 && e < 1.0) {
        return (f64::INFINITY, f64::INFINITY);
    }
    let perigee = a * (1.0 - e);
    (a * (1.0 + e), r.cross(v).norm() / (perigee * perigee))
}

/// How many grid samples a search over `span_s` seconds takes at most (fewer
/// where the satellite is provably out of view): the measure of its work.
pub fn search_samples(set: &ElementSet, span_s: f64) -> usize {
    let span = span_s.max(0.0);
    (span / search_step_s(set).min(span.max(1.0))).ceil() as usize + 1
}

/// The work of a search over [`passes`] from `start` to `stop`, estimated before
/// it starts: its grid ([`search_samples`], counted whole although stretches out
/// of view are then skipped: over the real catalog the search makes about a
/// third of that), the refinements around each pass (a few dozen evaluations a
/// pass, at most a pass every hundred samples: a quarter more), and the
/// resonance integrator's walk from the epoch out to the window.
pub fn search_work(set: &ElementSet, propagator: &Propagator, start: Instant, stop: Instant) -> Work {
    let grid = search_samples(set, stop.seconds_since(start)) as u64;
    propagator.sampling_work(grid + grid / 4, start, stop)
}

/// The revolutions of the satellite from `start` to `stop`, rounded up, and
/// two more: a station sees it at most once a revolution, but for the passes
/// a Molniya's slow apogee splits in two.
pub fn revolutions(set: &ElementSet, start: Instant, stop: Instant) -> u64 {
    let span_min = stop.seconds_since(start).max(0.0) / 60.0;
    (span_min / set.period_min()).ceil() as u64 + 2
}

/// What a site sees of the satellite at one time.
#[derive(Debug, Clone, Copy)]
struct Look {
    /// Elevation above the threshold, degrees.
    above_deg: f64,
    /// The elevation (apparent, with refraction), degrees.
    elevation_deg: f64,
    /// East and north components of the line of sight, km (for the azimuth).
    east_north_km: (f64, f64),
    /// Cosine of the angle at the Earth's centre between the satellite and the site.
    cos_central: f64,
    /// The satellite's TEME position, km: kept so that the visibility of a
    /// pass reuses the grid's propagations, and meets the Sun in its frame.
    teme_km: crate::frames::Vector,
}

impl Look {
    fn azimuth_deg(&self) -> f64 {
        azimuth_deg(self.east_north_km.0, self.east_north_km.1)
    }
}

struct Elevation<'a> {
    site: &'a Site,
    site_radius_km: f64,
    horizon: &'a Horizon,
    /// The threshold when it is the same all round.
    flat_threshold_deg: Option<f64>,
    start: Instant,
}

impl Elevation<'_> {
    fn time(&self, offset_s: f64) -> Instant {
        self.start.checked_add_seconds(offset_s).unwrap_or(self.start)
    }

    /// What the site sees at `offset_s` after the window start.
    fn look(&self, sampler: &mut Sampler<'_>, offset_s: f64) -> Result<Look, PropagationError> {
        let time = self.time(offset_s);
        let state = sampler.at(time)?;
        // Only the position is needed: the velocity's rotation is left to the optimiser to drop.
        let (r, _) = self.site.rotation(time).teme_to_ecef(&state.position_km, &state.velocity_km_s);
        // As in `Site::look_angles`, without the azimuth (most looks never report
        // it) and the range rate.
        let rho = self.site.east_north_up(&(r - self.site.position_km));
        let geometric_deg = libm::atan2(rho.z, (rho.x * rho.x + rho.y * rho.y).sqrt()).to_degrees();
        let elevation_deg = self.horizon.refraction.apparent_deg(geometric_deg);
        let threshold_deg = match self.flat_threshold_deg {
            Some(threshold) => threshold,
            None => self.horizon.threshold_deg(azimuth_deg(rho.x, rho.y)),
        };
        Ok(Look {
            above_deg: elevation_deg - threshold_deg,
            elevation_deg,
            east_north_km: (rho.x, rho.y),
            cos_central: r.dot(&self.site.position_km) / (r.norm() * self.site_radius_km),
            teme_km: state.position_km,
        })
    }

    /// The time in [a, b] where the elevation crosses the threshold, given the
    /// elevations above it at both ends (of opposite signs).
    fn crossing(&self, sampler: &Sampler<'_>, a: (f64, f64), b: (f64, f64)) -> Result<f64, PropagationError> {
        let mut sampler = sampler.clone();
        bracketed_root(|t| Ok(self.look(&mut sampler, t)?.above_deg), a, b, ROOT_TOLERANCE_S)
    }

    /// The peak (`maximum`) or dip of the elevation above the threshold in
    /// [a, b]: its time and look.
    fn extremum(&self, sampler: &Sampler<'_>, a: f64, b: f64, maximum: bool) -> Result<(f64, Look), PropagationError> {
        let sign = if maximum { 1.0 } else { -1.0 };
        self.extremum_of(sampler, a, b, |look| sign * look.above_deg)
    }

    /// The peak of the elevation itself in [a, b]: its time and look.
    fn peak(&self, sampler: &Sampler<'_>, a: f64, b: f64) -> Result<(f64, Look), PropagationError> {
        self.extremum_of(sampler, a, b, |look| look.elevation_deg)
    }

    fn extremum_of(
        &self,
        sampler: &Sampler<'_>,
        a: f64,
        b: f64,
        key: impl Fn(&Look) -> f64,
    ) -> Result<(f64, Look), PropagationError> {
        let mut sampler = sampler.clone();
        let (t, _) = brent_maximum(|t| Ok(key(&self.look(&mut sampler, t)?)), a, b, MAXIMUM_TOLERANCE_S)?;
        Ok((t, self.look(&mut sampler, t)?))
    }
}

/// The passes of the satellite over `site` between `start` and `stop`: the
/// intervals in which its elevation is at or above the `horizon`'s threshold
/// at its azimuth.
///
/// # Errors
/// A [`PropagationError`] met while sampling (e.g. the satellite decays).
pub fn passes(
    set: &ElementSet,
    propagator: &Propagator,
    site: &Site,
    start: Instant,
    stop: Instant,
    horizon: &Horizon,
) -> Result<Vec<Pass>, PropagationError> {
    search(set, propagator, site, start, stop, horizon, None)
}

fn search(
    set: &ElementSet,
    propagator: &Propagator,
    site: &Site,
    start: Instant,
    stop: Instant,
    horizon: &Horizon,
    lighting: Option<&Lighting<'_>>,
) -> Result<Vec<Pass>, PropagationError> {
    let flat_threshold_deg = (!horizon.varies_with_azimuth()).then_some(horizon.min_elevation_deg);
    let elevation = Elevation { site, site_radius_km: site.position_km.norm(), horizon, flat_threshold_deg, start };
    let lowest = horizon.lowest_geometric_deg();
    let (near, out_of_view) = NearEnd::walk_out(propagator, site, start, stop, lowest)?;
    let mut search =
        Search::sample(set, propagator, elevation, stop.seconds_since(start).max(0.0), near, &out_of_view)?;
    if flat_threshold_deg.is_none() {
        search.sample_mask_vertices()?;
    }
    let crossings = search.crossings()?;
    let mut found = Vec::new();
    for interval in search.intervals(crossings) {
        let (mut pass, ends) = search.pass(&interval)?;
        if let Some(lighting) = lighting {
            match search.visibility(&ends, lighting)? {
                Some(visibility) => pass.visibility = Some(visibility),
                None => continue,
            }
        }
        found.push(pass);
    }
    Ok(found)
}

/// The window's end nearer the epoch, with the sampler that walked out to it.
struct NearEnd<'a> {
    sampler: Sampler<'a>,
    /// The nearer end is the window start (the window ends no nearer the epoch than it starts).
    is_start: bool,
}

impl<'a> NearEnd<'a> {
    /// Propagates to the window's ends, nearer the epoch first, so that the
    /// resonance integrator walks out to the window once (the grid's walk
    /// outward from the epoch then starts where that one left off), and bounds
    /// from the states there how long the satellite stays out of view.
    fn walk_out(
        propagator: &'a Propagator,
        site: &Site,
        start: Instant,
        stop: Instant,
        mask_deg: f64,
    ) -> Result<(Self, OutOfView), PropagationError> {
        let epoch = propagator.epoch();
        let is_start = stop.seconds_since(epoch).abs() >= start.seconds_since(epoch).abs();
        let (near, far) = if is_start { (start, stop) } else { (stop, start) };
        let mut sampler = propagator.sampler();
        let near_state = sampler.at(near);
        let mut at_far = sampler.clone();
        let ends = near_state.and_then(|n| Ok(if is_start { (n, at_far.at(far)?) } else { (at_far.at(far)?, n) }));
        Ok((Self { sampler, is_start }, OutOfView::new(ends, site, mask_deg)?))
    }
}

/// An interval above the mask, seconds from the window start.
struct Interval {
    aos: f64,
    los: f64,
    /// It was already open at the window start.
    aos_cut: bool,
    /// It was still open at the window end.
    los_cut: bool,
}

/// A pass's AOS, TCA and LOS, seconds from the window start, with their looks.
struct PassEnds {
    aos: (f64, Look),
    tca: (f64, Look),
    los: (f64, Look),
}

/// The grid of one search, sampled, and what refinements between its samples
/// need.
struct Search<'a> {
    /// The site, the mask and the window start the grid is laid from.
    elevation: Elevation<'a>,
    /// Seconds from the window start, increasing, the last at the window end.
    grid: Vec<f64>,
    /// The first sample at or after the epoch: the grid was walked forward from
    /// here and backward from the one before.
    split: usize,
    /// What each sample saw; `None` where the satellite was provably out of view.
    looks: Vec<Option<Look>>,
    /// Each sample's integrator state from before it was taken, for refinements
    /// between it and its neighbour farther from the epoch; empty for a
    /// propagator whose samplers carry no state.
    states: Vec<Sampler<'a>>,
    /// A sampler at the epoch: valid anywhere, cheap only near the epoch.
    fresh: Sampler<'a>,
    /// The window's length, seconds.
    span_s: f64,
}

impl<'a> Search<'a> {
    /// Samples the grid outward from the epoch (forward after it, backward
    /// before it), so that the resonance integrator only ever moves away from
    /// the epoch.
    fn sample(
        set: &ElementSet,
        propagator: &'a Propagator,
        elevation: Elevation<'a>,
        span_s: f64,
        near: NearEnd<'a>,
        out_of_view: &OutOfView,
    ) -> Result<Self, PropagationError> {
        let step = search_step_s(set).min(span_s.max(1.0));
        let mut grid: Vec<f64> = (0..search_samples(set, span_s)).map(|k| (k as f64 * step).min(span_s)).collect();
        grid.dedup();
        let epoch_offset = propagator.epoch().seconds_since(elevation.start);
        let split = grid.partition_point(|&t| t < epoch_offset);
        let fresh = propagator.sampler();
        let mut search =
            Self { elevation, looks: vec![None; grid.len()], grid, split, states: Vec::new(), fresh, span_s };
        // `near` stands at the window's end nearer the epoch: where the walk
        // outward starts when the whole window lies on one side of the epoch.
        let forward = if split == 0 && near.is_start { near.sampler.clone() } else { propagator.sampler() };
        let backward = if split == search.grid.len() && !near.is_start { near.sampler } else { propagator.sampler() };
        let after = search.walk(split..search.grid.len(), 1.0, forward, out_of_view)?;
        let mut before = search.walk((0..split).rev(), -1.0, backward, out_of_view)?;
        before.reverse();
        before.extend(after);
        search.states = before;
        Ok(search)
    }

    /// Samples the grid at `indices` with `sampler`, in the direction `sign`
    /// (+1 forward in time, −1 backward), and returns the sampler's state
    /// before each sample (none when it carries no state, since a fresh one
    /// then serves anywhere).
    ///
    /// Samples at which the satellite provably cannot be seen from the site are
    /// skipped: they keep no look (below the mask), and no extremum is looked
    /// for next to them.
    fn walk(
        &mut self,
        indices: impl Iterator<Item = usize>,
        sign: f64,
        mut sampler: Sampler<'a>,
        out_of_view: &OutOfView,
    ) -> Result<Vec<Sampler<'a>>, PropagationError> {
        let mut states = Vec::new();
        // In the walk's direction: the time negated when walking backward.
        let mut resume = f64::NEG_INFINITY;
        for i in indices {
            if sampler.carries_state() {
                states.push(sampler.clone());
            }
            let ahead = sign * self.grid[i];
            if ahead >= resume {
                let look = self.elevation.look(&mut sampler, self.grid[i])?;
                resume = ahead + out_of_view.quiet_s(look.cos_central);
                self.looks[i] = Some(look);
            }
        }
        Ok(states)
    }

    /// Adds to the grid, between two samples from which the satellite may be
    /// near the mask, a sample where its azimuth crosses each of the mask's
    /// points that stands within [`MASK_NEAR_DEG`] of its elevation there.
    /// Between two samples the threshold is then linear in azimuth, so the
    /// elevation above it is smooth, and the search treats its turns as it
    /// treats a bare horizon's: a hill that hides the satellite for less than
    /// a step is not stepped over.
    fn sample_mask_vertices(&mut self) -> Result<(), PropagationError> {
        let Some(mask) = self.elevation.horizon.mask.as_ref() else { return Ok(()) };
        let lowest = self.elevation.horizon.lowest_threshold_deg();
        let n = self.grid.len();
        let mut added: Vec<(usize, f64, Look)> = Vec::new();
        for i in 0..n.saturating_sub(1) {
            let (Some(a), Some(b)) = (self.looks[i], self.looks[i + 1]) else { continue };
            if a.elevation_deg.max(b.elevation_deg) < lowest - MASK_NEAR_DEG {
                continue;
            }
            let (az0, az1) = (a.azimuth_deg(), b.azimuth_deg());
            let sweep = (az1 - az0 + 540.0).rem_euclid(360.0) - 180.0;
            let low = a.elevation_deg.min(b.elevation_deg) - MASK_NEAR_DEG;
            let (t0, t1) = (self.grid[i], self.grid[i + 1]);
            let state = self.state_between(i, i + 1).clone();
            let mut here = Vec::new();
            for &(vertex, height) in mask.points() {
                let into =
                    if sweep >= 0.0 { (vertex - az0).rem_euclid(360.0) } else { (az0 - vertex).rem_euclid(360.0) };
                if height < low || into <= 0.0 || into >= sweep.abs() {
                    continue;
                }
                // The azimuth's signed distance past the vertex, continuous
                // over a step that sweeps less than half a turn.
                let past =
                    |look: &Look| ((look.azimuth_deg() - vertex + 540.0).rem_euclid(360.0) - 180.0) * sweep.signum();
                let mut sampler = state.clone();
                let t = bracketed_root(
                    |t| Ok(past(&self.elevation.look(&mut sampler, t)?)),
                    (t0, past(&a)),
                    (t1, past(&b)),
                    MAXIMUM_TOLERANCE_S,
                )?;
                if t > t0 && t < t1 {
                    here.push((i, t, self.elevation.look(&mut state.clone(), t)?));
                }
            }
            here.sort_by(|x, y| x.1.total_cmp(&y.1));
            here.dedup_by(|x, y| x.1 == y.1);
            added.extend(here);
        }
        if added.is_empty() {
            return Ok(());
        }
        let stateful = !self.states.is_empty();
        let mut grid = Vec::with_capacity(n + added.len());
        let mut looks = Vec::with_capacity(n + added.len());
        let mut states = Vec::with_capacity(if stateful { n + added.len() } else { 0 });
        let mut split = self.split;
        let mut next = added.into_iter().peekable();
        for i in 0..n {
            grid.push(self.grid[i]);
            looks.push(self.looks[i]);
            if stateful {
                states.push(self.states[i].clone());
            }
            while let Some(&(_, t, look)) = next.peek().filter(|x| x.0 == i) {
                // Before the epoch, or in the step across it (whose state is
                // a fresh one, good on both sides).
                if i < self.split {
                    split += 1;
                }
                grid.push(t);
                looks.push(Some(look));
                if stateful {
                    states.push(self.state_between(i, i + 1).clone());
                }
                next.next();
            }
        }
        (self.grid, self.looks, self.states, self.split) = (grid, looks, states, split);
        Ok(())
    }

    /// The state valid throughout [grid[i], grid[j]] (i ≤ j): the one taken at
    /// the end nearer the epoch, or a fresh one when the interval straddles it.
    fn state_between(&self, i: usize, j: usize) -> &Sampler<'a> {
        let nearer = if i >= self.split {
            i
        } else if j < self.split {
            j
        } else {
            return &self.fresh;
        };
        self.states.get(nearer).unwrap_or(&self.fresh)
    }

    /// The look at `t`: the grid's own where it has one, else a new one from
    /// the state valid around `t`.
    fn look_at(&self, t: f64) -> Result<Look, PropagationError> {
        let i = self.grid.partition_point(|&g| g <= t).saturating_sub(1);
        match self.looks[i] {
            Some(look) if self.grid[i] == t => Ok(look),
            _ => self.elevation.look(&mut self.state_between(i, (i + 1).min(self.grid.len() - 1)).clone(), t),
        }
    }

    /// The crossings of the mask, (time, rising), in time order: one wherever
    /// two neighbouring samples lie on opposite sides of it, and two around a
    /// local extremum whose turn crosses it unseen between samples.
    fn crossings(&self) -> Result<Vec<(f64, bool)>, PropagationError> {
        let mut crossings = Vec::new();
        // Skipped samples are below the mask.
        let above = |i: usize| self.looks[i].map_or(-1.0, |l: Look| l.above_deg);
        for i in 0..self.grid.len().saturating_sub(1) {
            let (f0, f1) = (above(i), above(i + 1));
            if (f0 >= 0.0) != (f1 >= 0.0) {
                let (t0, t1) = (self.grid[i], self.grid[i + 1]);
                // A skipped end needs its value for the root finder.
                let (f0, f1) = (self.look_at(t0)?.above_deg, self.look_at(t1)?.above_deg);
                crossings.push((self.elevation.crossing(self.state_between(i, i + 1), (t0, f0), (t1, f1))?, f1 >= 0.0));
            } else if i > 0 {
                crossings.extend(self.hidden_crossings(i)?.into_iter().flatten());
            }
        }
        crossings.sort_by(|a, b| a.0.total_cmp(&b.0));
        Ok(crossings)
    }

    /// The two crossings around sample i when it is a local maximum below the
    /// mask whose peak clears it, or a local minimum above it whose dip falls
    /// below: both neighbours then lie on the same side as the sample, so no
    /// sign change shows them. Next to a skipped sample the satellite is far
    /// out of view, and there is nothing to find.
    fn hidden_crossings(&self, i: usize) -> Result<Option<[(f64, bool); 2]>, PropagationError> {
        let (Some(previous), Some(here), Some(next)) = (self.looks[i - 1], self.looks[i], self.looks[i + 1]) else {
            return Ok(None);
        };
        let (tp, fp) = (self.grid[i - 1], previous.above_deg);
        let (t1, f1) = (self.grid[i + 1], next.above_deg);
        let f0 = here.above_deg;
        let is_max = f0 >= fp && f0 >= f1 && f0 < 0.0 && fp < 0.0;
        let is_min = f0 <= fp && f0 <= f1 && f0 >= 0.0 && fp >= 0.0;
        if !(is_max || is_min) {
            return Ok(None);
        }
        let state = self.state_between(i - 1, i + 1);
        let (tm, turn) = self.elevation.extremum(state, tp, t1, is_max)?;
        let fm = turn.above_deg;
        if (fm >= 0.0) != is_max {
            return Ok(None);
        }
        Ok(Some([
            (self.elevation.crossing(state, (tp, fp), (tm, fm))?, is_max),
            (self.elevation.crossing(state, (tm, fm), (t1, f1))?, !is_max),
        ]))
    }

    /// The intervals above the mask between `crossings` (in time order), from
    /// the window start when the first sample is above it and to the window end
    /// when the last crossing rises.
    fn intervals(&self, crossings: Vec<(f64, bool)>) -> Vec<Interval> {
        let mut intervals = Vec::new();
        let first = self.looks.first().copied().flatten();
        let mut open = first.and_then(|l| (l.above_deg >= 0.0).then_some((0.0, true)));
        for (t, rising) in crossings {
            match (open, rising) {
                (None, true) => open = Some((t, false)),
                (Some((aos, aos_cut)), false) => {
                    intervals.push(Interval { aos, los: t, aos_cut, los_cut: false });
                    open = None;
                }
                _ => {}
            }
        }
        if let Some((aos, aos_cut)) = open {
            intervals.push(Interval { aos, los: self.span_s, aos_cut, los_cut: true });
        }
        intervals
    }

    /// The pass over `interval`: its TCA and the azimuths at AOS, TCA and LOS,
    /// and the looks at the three.
    fn pass(&self, interval: &Interval) -> Result<(Pass, PassEnds), PropagationError> {
        let (aos, los) = (interval.aos, interval.los);
        // TCA is the highest of: the window's edges (for a pass cut by it), the
        // highest sample inside the pass, and the peak next to it — or, for a
        // pass shorter than a step, the peak between AOS and LOS.
        let (aos_look, los_look) = (self.look_at(aos)?, self.look_at(los)?);
        let mut candidates = vec![(aos, aos_look), (los, los_look)];
        let last = self.grid.len() - 1;
        let inside = self.grid.partition_point(|&g| g < aos)..self.grid.partition_point(|&g| g <= los);
        let best = inside
            .filter_map(|i| self.looks[i].map(|look| (i, look)))
            .max_by(|a, b| a.1.elevation_deg.total_cmp(&b.1.elevation_deg));
        if let Some((i, here)) = best {
            let (lo, hi) = (i.saturating_sub(1), (i + 1).min(last));
            let (a, b) = (self.grid[lo].max(aos), self.grid[hi].min(los));
            if b > a {
                candidates.push(self.elevation.peak(self.state_between(lo, hi), a, b)?);
            }
            candidates.push((self.grid[i], here));
        } else if los > aos {
            let lo = self.grid.partition_point(|&g| g <= aos).saturating_sub(1);
            candidates.push(self.elevation.peak(self.state_between(lo, (lo + 1).min(last)), aos, los)?);
        }
        let (tca, peak) = candidates
            .into_iter()
            .max_by(|a, b| a.1.elevation_deg.total_cmp(&b.1.elevation_deg))
            .unwrap_or((aos, aos_look));
        let pass = Pass {
            aos: self.elevation.time(aos),
            tca: self.elevation.time(tca),
            los: self.elevation.time(los),
            max_elevation_deg: peak.elevation_deg,
            aos_azimuth_deg: aos_look.azimuth_deg(),
            tca_azimuth_deg: peak.azimuth_deg(),
            los_azimuth_deg: los_look.azimuth_deg(),
            aos_at_window_start: interval.aos_cut,
            los_at_window_end: interval.los_cut,
            visibility: None,
        };
        Ok((pass, PassEnds { aos: (aos, aos_look), tca: (tca, peak), los: (los, los_look) }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ISS: &str = "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
                       2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";

    /// The mask at `azimuth`, written again here: linear between the points
    /// on either side, through north.
    fn mask_at(points: &[(f64, f64)], azimuth: f64) -> f64 {
        let mut sorted = points.to_vec();
        sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
        let n = sorted.len();
        for k in 0..n {
            let (a, b) = (sorted[k], sorted[(k + 1) % n]);
            let span = (b.0 - a.0).rem_euclid(360.0);
            let into = (azimuth - a.0).rem_euclid(360.0);
            if into < span || n == 1 {
                return a.1 + (b.1 - a.1) * into / span;
            }
        }
        unreachable!()
    }

    /// The passes of a 1 s scan of the apparent elevation less the
    /// threshold, each change of sign bisected to 1e-5 s: (AOS, LOS) in
    /// seconds from `start`, for passes that start and end inside the window.
    fn scanned(
        propagator: &Propagator,
        site: &Site,
        start: Instant,
        span_s: f64,
        horizon: &Horizon,
    ) -> Vec<(f64, f64)> {
        let points: Vec<(f64, f64)> = horizon.mask.as_ref().map(|m| m.points().to_vec()).unwrap_or_default();
        let margin = |t: f64| {
            let time = start.checked_add_seconds(t).unwrap();
            let state = propagator.at(time).unwrap();
            let (r, v) = site.rotation(time).teme_to_ecef(&state.position_km, &state.velocity_km_s);
            let look = site.look_angles(&r, &v);
            let mask = if points.is_empty() { f64::NEG_INFINITY } else { mask_at(&points, look.azimuth_deg) };
            horizon.refraction.apparent_deg(look.elevation_deg) - horizon.min_elevation_deg.max(mask)
        };
        let mut crossings = Vec::new();
        let mut previous = margin(0.0) >= 0.0;
        for k in 1..=span_s as usize {
            let t = k as f64;
            let now = margin(t) >= 0.0;
            if now != previous {
                let (mut a, mut b) = (t - 1.0, t);
                while b - a > 1e-5 {
                    let m = 0.5 * (a + b);
                    if (margin(m) >= 0.0) == previous { a = m } else { b = m }
                }
                crossings.push((0.5 * (a + b), now));
                previous = now;
            }
        }
        let first_rise = crossings.iter().position(|c| c.1).unwrap_or(crossings.len());
        crossings[first_rise..].chunks(2).filter(|pair| pair.len() == 2).map(|pair| (pair[0].0, pair[1].0)).collect()
    }

    /// The search's passes against [`scanned`]'s: the same ones, AOS and LOS
    /// within 10 ms.
    fn matches_the_scan(horizon: &Horizon, days: f64) -> Vec<Pass> {
        let set = crate::elements::parse_tle(ISS, true).unwrap();
        let propagator = Propagator::new(&set, crate::propagate::Model::Sgp4).unwrap();
        let site = Site::new(crate::frames::Earth::Wgs84, -30.0346, -51.2177, 10.0);
        let start = set.epoch;
        let stop = start.checked_add_seconds(days * 86_400.0).unwrap();
        let found = passes(&set, &propagator, &site, start, stop, horizon).unwrap();
        let inside: Vec<&Pass> = found.iter().filter(|p| !p.aos_at_window_start && !p.los_at_window_end).collect();
        let theirs = scanned(&propagator, &site, start, days * 86_400.0, horizon);
        assert_eq!(
            inside.len(),
            theirs.len(),
            "{:?} against {theirs:?}",
            inside.iter().map(|p| p.aos).collect::<Vec<_>>()
        );
        for (pass, (aos, los)) in inside.iter().zip(&theirs) {
            let (ours_aos, ours_los) = (pass.aos.seconds_since(start), pass.los.seconds_since(start));
            assert!((ours_aos - aos).abs() < 0.01, "AOS {ours_aos} against {aos}");
            assert!((ours_los - los).abs() < 0.01, "LOS {ours_los} against {los}");
        }
        found
    }

    #[test]
    fn masked_passes_match_a_scan_and_a_hill_splits_a_pass() {
        let bare = matches_the_scan(&Horizon::flat(5.0), 2.0);
        // A hill in front of a pass's culmination, higher than it: the pass
        // whose highest elevation is nearest 40°.
        let highest = bare
            .iter()
            .filter(|p| !p.aos_at_window_start && !p.los_at_window_end)
            .min_by(|a, b| (a.max_elevation_deg - 40.0).abs().total_cmp(&(b.max_elevation_deg - 40.0).abs()))
            .unwrap();
        let hill = highest.tca_azimuth_deg;
        let mut points: Vec<(f64, f64)> = (0..36)
            .map(|k| f64::from(k) * 10.0 + 5.0)
            .filter(|a| (a - hill).rem_euclid(360.0).min((hill - a).rem_euclid(360.0)) > 8.0)
            .map(|a| (a, 3.0 + 4.0 * (3.0 * a.to_radians()).sin()))
            .collect();
        points.extend([
            ((hill - 6.0).rem_euclid(360.0), 2.0),
            (hill, highest.max_elevation_deg + 10.0),
            ((hill + 6.0).rem_euclid(360.0), 2.0),
        ]);
        let mask = HorizonMask::new(&points).unwrap();
        let horizon = Horizon { min_elevation_deg: 5.0, mask: Some(mask), refraction: Refraction::None };
        let masked = matches_the_scan(&horizon, 2.0);
        // The highest pass is now two, one on either side of the hill.
        let within = |p: &&Pass| p.aos >= highest.aos && p.los <= highest.los;
        let split: Vec<&Pass> = masked.iter().filter(within).collect();
        assert_eq!(split.len(), 2, "{split:?}");
        assert!(split[0].los < highest.tca && split[1].aos > highest.tca);
        // The mask only ever takes time away.
        for pass in &masked {
            assert!(bare.iter().any(|b| b.aos <= pass.aos && pass.los <= b.los), "{pass:?}");
            assert!(pass.max_elevation_deg >= 5.0);
        }
        // With refraction, the same against the same scan.
        let refracted =
            Horizon { refraction: Refraction::Optical { pressure_hpa: 1010.0, temperature_c: 10.0 }, ..horizon };
        matches_the_scan(&refracted, 2.0);
    }

    /// With refraction a pass starts earlier and ends later, where the
    /// geometric elevation plus the formula's bending there is the threshold.
    #[test]
    fn refraction_moves_aos_earlier_by_what_the_formula_says() {
        let set = crate::elements::parse_tle(ISS, true).unwrap();
        let propagator = Propagator::new(&set, crate::propagate::Model::Sgp4).unwrap();
        let site = Site::new(crate::frames::Earth::Wgs84, -30.0346, -51.2177, 10.0);
        let (start, stop) = (set.epoch, set.epoch.checked_add_seconds(86_400.0).unwrap());
        let geometric = |time: Instant| {
            let state = propagator.at(time).unwrap();
            let (r, v) = site.rotation(time).teme_to_ecef(&state.position_km, &state.velocity_km_s);
            site.look_angles(&r, &v).elevation_deg
        };
        for (threshold, refraction) in [
            (0.0, Refraction::Optical { pressure_hpa: 1010.0, temperature_c: 10.0 }),
            (3.0, Refraction::Optical { pressure_hpa: 900.0, temperature_c: -20.0 }),
            (0.0, Refraction::Radio { height_km: 0.01 }),
        ] {
            let plain = passes(&set, &propagator, &site, start, stop, &Horizon::flat(threshold)).unwrap();
            let bent = Horizon { refraction, ..Horizon::flat(threshold) };
            let found = passes(&set, &propagator, &site, start, stop, &bent).unwrap();
            // Refraction may add grazing passes; every plain one is inside one of them.
            assert!(found.len() >= plain.len());
            for p in plain.iter().filter(|p| !p.aos_at_window_start && !p.los_at_window_end) {
                let r = found.iter().find(|r| r.aos <= p.tca && p.tca <= r.los).unwrap();
                assert!(r.aos < p.aos && r.los > p.los, "{refraction:?}: {r:?} against {p:?}");
                for (time, at) in [(r.aos, "AOS"), (r.los, "LOS")] {
                    let h = geometric(time);
                    // Within the 0.1 ms the root is found to, at ISS's rates.
                    assert!((refraction.apparent_deg(h) - threshold).abs() < 1e-4, "{at}: {h}° + R ≠ {threshold}°");
                }
                // Earlier by about the bending at the threshold over the rate of climb.
                let bending = refraction.apparent_deg(geometric(r.aos)) - geometric(r.aos);
                let rate = (geometric(p.aos.checked_add_seconds(0.5).unwrap())
                    - geometric(p.aos.checked_add_seconds(-0.5).unwrap()))
                    / 1.0;
                let predicted = bending / rate;
                let earlier = p.aos.seconds_since(r.aos);
                assert!((earlier - predicted).abs() < 0.05 * predicted, "{earlier} s earlier, predicted {predicted}");
                assert!(p.max_elevation_deg < r.max_elevation_deg);
            }
        }
    }

    /// The out-of-view bound's premise, on the real catalog: within a window, the
    /// distance and the angular rate stay under the margins put on the
    /// osculating orbits at its ends — near-Earth objects for 3 days from their
    /// epochs, deep-space ones for 14 days one and three years later.
    #[test]
    fn osculating_ends_bound_distance_and_angular_rate() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/catalog/active-2023-07-04.txt");
        let catalog = crate::elements::parse_catalog(&std::fs::read_to_string(path).unwrap(), true);
        let sets: Vec<&ElementSet> = catalog.iter().filter_map(|entry| entry.result.as_ref().ok()).collect();
        let near = sets.iter().filter(|s| s.elements.mean_motion >= 6.4).step_by(50).map(|s| (s, 0.0, 3.0, 60.0));
        let deep = sets.iter().filter(|s| s.elements.mean_motion < 6.4).step_by(8);
        let deep = deep.flat_map(|s| [(s, 365.0, 14.0, 300.0), (s, 1_095.0, 14.0, 300.0)]);
        let mut checked = 0;
        for (set, offset_days, days, step_s) in near.chain(deep) {
            let propagator = Propagator::new(set, crate::propagate::Model::Sgp4).unwrap();
            let start = set.epoch.checked_add_seconds(offset_days * 86_400.0).unwrap();
            let stop = start.checked_add_seconds(days * 86_400.0).unwrap();
            let (Ok(first), Ok(last)) = (propagator.at(start), propagator.at(stop)) else { continue };
            let ((apogee_0, rate_0), (apogee_1, rate_1)) = (osculating(&first), osculating(&last));
            let (farthest_km, fastest_rad_s) = (1.02 * apogee_0.max(apogee_1) + 100.0, 1.05 * rate_0.max(rate_1));
            let mut sampler = propagator.sampler();
            for k in 0..=(days * 86_400.0 / step_s) as usize {
                let Ok(state) = sampler.at(start.checked_add_seconds(step_s * k as f64).unwrap()) else { break };
                let (r, v) = (&state.position_km, &state.velocity_km_s);
                assert!(r.norm() <= farthest_km, "{}: {} km past {farthest_km} km", set.norad_id(), r.norm());
                let rate = r.cross(v).norm() / r.norm_squared();
                assert!(rate <= fastest_rad_s, "{}: {rate} rad/s past {fastest_rad_s}", set.norad_id());
            }
            checked += 1;
        }
        assert!(checked >= 250, "{checked} windows");
    }
}
