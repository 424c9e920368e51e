//! Passes over a ground station: AOS, TCA and LOS by root finding on elevation.
//!
//! The elevation e(t) above the mask is sampled on a grid whose step comes from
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
use crate::frames::{Site, azimuth_deg, teme_to_ecef};
use crate::propagate::{PropagationError, Propagator, Sampler, StateVector};
use crate::time::Instant;
use crate::work::Work;

mod track;
mod visibility;
use crate::search::{bracketed_root, brent_maximum, search_step_s};
pub use track::{
    MIN_TRACK_STEP_S, TRACK_REFINEMENT_EVALUATIONS, Track, TrackSample, track, track_sample_count, track_times,
    track_work,
};
pub use visibility::{Lighting, Visibility, VisibilityType, VisibleWindow, visible_passes, visible_search_work};

/// AOS and LOS are refined to this many seconds.
const ROOT_TOLERANCE_S: f64 = 1e-4;
/// TCA is refined to this many seconds.
const MAXIMUM_TOLERANCE_S: f64 = 1e-3;

/// One pass of a satellite over a site.
#[derive(Debug, Clone, PartialEq)]
pub struct Pass {
    /// Acquisition of signal: the elevation rises through the mask (or the window start).
    pub aos: Instant,
    /// The time of greatest elevation.
    pub tca: Instant,
    /// Loss of signal: the elevation falls through the mask (or the window end).
    pub los: Instant,
    /// The greatest elevation, degrees.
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

/// What a site sees of the satellite at one time.
#[derive(Debug, Clone, Copy)]
struct Look {
    /// Elevation above the mask, degrees.
    above_deg: f64,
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
    mask_deg: f64,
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
        let (r, _) = teme_to_ecef(&state.position_km, &state.velocity_km_s, time.gmst_rad());
        // As in `Site::look_angles`, without the azimuth (most looks never report
        // it) and the range rate.
        let rho = self.site.east_north_up(&(r - self.site.position_km));
        Ok(Look {
            above_deg: libm::atan2(rho.z, (rho.x * rho.x + rho.y * rho.y).sqrt()).to_degrees() - self.mask_deg,
            east_north_km: (rho.x, rho.y),
            cos_central: r.dot(&self.site.position_km) / (r.norm() * self.site_radius_km),
            teme_km: state.position_km,
        })
    }

    /// The time in [a, b] where the elevation crosses the mask, given the
    /// elevations above it at both ends (of opposite signs).
    fn crossing(&self, sampler: &Sampler<'_>, a: (f64, f64), b: (f64, f64)) -> Result<f64, PropagationError> {
        let mut sampler = sampler.clone();
        bracketed_root(|t| Ok(self.look(&mut sampler, t)?.above_deg), a, b, ROOT_TOLERANCE_S)
    }

    /// The peak (`maximum`) or dip of the elevation in [a, b]: its time and look.
    fn extremum(&self, sampler: &Sampler<'_>, a: f64, b: f64, maximum: bool) -> Result<(f64, Look), PropagationError> {
        let mut sampler = sampler.clone();
        let sign = if maximum { 1.0 } else { -1.0 };
        let (t, _) = brent_maximum(|t| Ok(sign * self.look(&mut sampler, t)?.above_deg), a, b, MAXIMUM_TOLERANCE_S)?;
        Ok((t, self.look(&mut sampler, t)?))
    }
}

/// The passes of the satellite over `site` between `start` and `stop` with the
/// elevation at or above `min_elevation_deg`.
///
/// # Errors
/// A [`PropagationError`] met while sampling (e.g. the satellite decays).
pub fn passes(
    set: &ElementSet,
    propagator: &Propagator,
    site: &Site,
    start: Instant,
    stop: Instant,
    min_elevation_deg: f64,
) -> Result<Vec<Pass>, PropagationError> {
    search(set, propagator, site, start, stop, min_elevation_deg, None)
}

fn search(
    set: &ElementSet,
    propagator: &Propagator,
    site: &Site,
    start: Instant,
    stop: Instant,
    min_elevation_deg: f64,
    lighting: Option<&Lighting<'_>>,
) -> Result<Vec<Pass>, PropagationError> {
    let elevation = Elevation { site, site_radius_km: site.position_km.norm(), mask_deg: min_elevation_deg, start };
    let (near, out_of_view) = NearEnd::walk_out(propagator, site, start, stop, min_elevation_deg)?;
    let search = Search::sample(set, propagator, elevation, stop.seconds_since(start).max(0.0), near, &out_of_view)?;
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
            .max_by(|a, b| a.1.above_deg.total_cmp(&b.1.above_deg));
        if let Some((i, here)) = best {
            let (lo, hi) = (i.saturating_sub(1), (i + 1).min(last));
            let (a, b) = (self.grid[lo].max(aos), self.grid[hi].min(los));
            if b > a {
                candidates.push(self.elevation.extremum(self.state_between(lo, hi), a, b, true)?);
            }
            candidates.push((self.grid[i], here));
        } else if los > aos {
            let lo = self.grid.partition_point(|&g| g <= aos).saturating_sub(1);
            candidates.push(self.elevation.extremum(self.state_between(lo, (lo + 1).min(last)), aos, los, true)?);
        }
        let (tca, peak) =
            candidates.into_iter().max_by(|a, b| a.1.above_deg.total_cmp(&b.1.above_deg)).unwrap_or((aos, aos_look));
        let pass = Pass {
            aos: self.elevation.time(aos),
            tca: self.elevation.time(tca),
            los: self.elevation.time(los),
            max_elevation_deg: peak.above_deg + self.elevation.mask_deg,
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
