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

mod roots;
use roots::{bracketed_root, brent_maximum};

/// AOS and LOS are refined to this many seconds.
const ROOT_TOLERANCE_S: f64 = 1e-4;
/// TCA is refined to this many seconds.
const MAXIMUM_TOLERANCE_S: f64 = 1e-3;

/// One pass of a satellite over a site.
#[derive(Debug, Clone, Copy, PartialEq)]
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

/// The search step for an orbit, seconds: two degrees of mean anomaly scaled down
/// by the perigee rate factor, within [1, 300] s.
pub fn search_step_s(set: &ElementSet) -> f64 {
    let e = set.elements.eccentricity;
    let perigee_rate_factor = (1.0 + e).powi(2) / (1.0 - e * e).powf(1.5);
    (set.period_min() * 60.0 / 180.0 / perigee_rate_factor).clamp(1.0, 300.0)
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
    crate::work::sampling(propagator, grid + grid / 4, start, stop)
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
    let span = stop.seconds_since(start).max(0.0);
    let step = search_step_s(set).min(span.max(1.0));
    let elevation = Elevation { site, site_radius_km: site.position_km.norm(), mask_deg: min_elevation_deg, start };
    let mut grid: Vec<f64> = (0..search_samples(set, span)).map(|k| (k as f64 * step).min(span)).collect();
    grid.dedup();

    // Sample outward from the epoch (forward after it, backward before it), so
    // that the resonance integrator only ever moves away from the epoch; keep each
    // sample's integrator state from before it was taken, for refinements between
    // it and its neighbour farther from the epoch.
    let epoch_offset = propagator.epoch().seconds_since(start);
    let split = grid.partition_point(|&t| t < epoch_offset);
    // The window's ends, nearer the epoch first, so that the resonance
    // integrator walks out to the window once; the grid's walk outward from the
    // epoch then starts where that one left off.
    let far_is_stop = stop.seconds_since(propagator.epoch()).abs() >= start.seconds_since(propagator.epoch()).abs();
    let (near, far) = if far_is_stop { (start, stop) } else { (stop, start) };
    let mut at_near = propagator.sampler();
    let near_state = at_near.at(near);
    let mut at_far = at_near.clone();
    let ends = near_state.and_then(|n| Ok(if far_is_stop { (n, at_far.at(far)?) } else { (at_far.at(far)?, n) }));
    // Grid points that the satellite provably cannot be seen from are skipped:
    // they keep −∞ (below the mask) and no extremum is looked for next to them.
    let out_of_view = OutOfView::new(ends, site, min_elevation_deg)?;
    // Only a sampler that carries state needs keeping: any other is a fresh one.
    let carries_state = propagator.sampler().carries_state();
    let mut states: Vec<Option<Sampler<'_>>> = vec![None; if carries_state { grid.len() } else { 0 }];
    let mut looks: Vec<Option<Look>> = vec![None; grid.len()];
    // `at_near` stands at the window's end nearer the epoch: where the walk
    // outward starts when the whole window lies on one side of the epoch.
    let mut forward = if split == 0 && far_is_stop { at_near.clone() } else { propagator.sampler() };
    let mut resume = f64::NEG_INFINITY;
    for i in split..grid.len() {
        if carries_state {
            states[i] = Some(forward.clone());
        }
        if grid[i] >= resume {
            let look = elevation.look(&mut forward, grid[i])?;
            resume = grid[i] + out_of_view.quiet_s(look.cos_central);
            looks[i] = Some(look);
        }
    }
    let mut backward = if split == grid.len() && !far_is_stop { at_near } else { propagator.sampler() };
    let mut resume = f64::INFINITY;
    for i in (0..split).rev() {
        if carries_state {
            states[i] = Some(backward.clone());
        }
        if grid[i] <= resume {
            let look = elevation.look(&mut backward, grid[i])?;
            resume = grid[i] - out_of_view.quiet_s(look.cos_central);
            looks[i] = Some(look);
        }
    }
    let fresh = propagator.sampler();
    // The state valid throughout [grid[i], grid[j]] (i ≤ j): the one taken at the
    // end nearer the epoch, or a fresh one when the interval straddles it.
    let state_between = |i: usize, j: usize| -> &Sampler<'_> {
        if i >= split {
            states.get(i).and_then(Option::as_ref).unwrap_or(&fresh)
        } else if j < split {
            states.get(j).and_then(Option::as_ref).unwrap_or(&fresh)
        } else {
            &fresh
        }
    };
    // The look at `t`: the grid's own where it has one, else a new one from the
    // state valid around `t`.
    let look_at = |t: f64| -> Result<Look, PropagationError> {
        let i = grid.partition_point(|&g| g <= t).saturating_sub(1);
        match looks[i] {
            Some(look) if grid[i] == t => Ok(look),
            _ => elevation.look(&mut state_between(i, (i + 1).min(grid.len() - 1)).clone(), t),
        }
    };

    // Crossings of the mask: (time, rising).
    let mut crossings: Vec<(f64, bool)> = Vec::new();
    for i in 0..grid.len().saturating_sub(1) {
        let (t0, t1) = (grid[i], grid[i + 1]);
        // Skipped samples are below the mask.
        let (f0, f1) = (looks[i].map_or(-1.0, |l| l.above_deg), looks[i + 1].map_or(-1.0, |l| l.above_deg));
        if (f0 >= 0.0) != (f1 >= 0.0) {
            // A skipped end needs its value for the root finder.
            let (f0, f1) = (look_at(t0)?.above_deg, look_at(t1)?.above_deg);
            crossings.push((elevation.crossing(state_between(i, i + 1), (t0, f0), (t1, f1))?, f1 >= 0.0));
        } else if let (true, Some(previous), Some(_), Some(_)) = (i > 0, looks[i.max(1) - 1], looks[i], looks[i + 1]) {
            // A local extremum at sample i on the same side of the mask as its
            // neighbours may still cross it between them.
            let (tp, fp) = (grid[i - 1], previous.above_deg);
            let is_max = f0 >= fp && f0 >= f1 && f0 < 0.0 && fp < 0.0;
            let is_min = f0 <= fp && f0 <= f1 && f0 >= 0.0 && fp >= 0.0;
            if is_max || is_min {
                let state = state_between(i - 1, i + 1);
                let (tm, turn) = elevation.extremum(state, tp, t1, is_max)?;
                let fm = turn.above_deg;
                if (fm >= 0.0) == is_max {
                    crossings.push((elevation.crossing(state, (tp, fp), (tm, fm))?, is_max));
                    crossings.push((elevation.crossing(state, (tm, fm), (t1, f1))?, !is_max));
                }
            }
        }
    }
    crossings.sort_by(|a, b| a.0.total_cmp(&b.0));

    // Intervals above the mask.
    let mut intervals: Vec<(f64, f64, bool, bool)> = Vec::new();
    let mut open = looks.first().copied().flatten().and_then(|l| (l.above_deg >= 0.0).then_some((0.0, true)));
    for (t, rising) in crossings {
        match (open, rising) {
            (None, true) => open = Some((t, false)),
            (Some((aos, cut)), false) => {
                intervals.push((aos, t, cut, false));
                open = None;
            }
            _ => {}
        }
    }
    if let Some((aos, cut)) = open {
        intervals.push((aos, span, cut, true));
    }

    intervals
        .into_iter()
        .map(|(aos, los, aos_cut, los_cut)| {
            // TCA is the highest of: the window's edges (for a pass cut by it),
            // the highest sample inside the pass, and the peak next to it — or,
            // for a pass shorter than a step, the peak between AOS and LOS.
            let mut candidates = vec![(aos, look_at(aos)?), (los, look_at(los)?)];
            let inside = grid.partition_point(|&g| g < aos)..grid.partition_point(|&g| g <= los);
            let best = inside
                .filter_map(|i| looks[i].map(|look| (i, look)))
                .max_by(|a, b| a.1.above_deg.total_cmp(&b.1.above_deg));
            if let Some((i, here)) = best {
                let (lo, hi) = (i.saturating_sub(1), (i + 1).min(grid.len() - 1));
                let (a, b) = (grid[lo].max(aos), grid[hi].min(los));
                if b > a {
                    candidates.push(elevation.extremum(state_between(lo, hi), a, b, true)?);
                }
                candidates.push((grid[i], here));
            } else if los > aos {
                let lo = grid.partition_point(|&g| g <= aos).saturating_sub(1);
                candidates.push(elevation.extremum(state_between(lo, (lo + 1).min(grid.len() - 1)), aos, los, true)?);
            }
            let (tca, peak) = candidates
                .iter()
                .copied()
                .max_by(|a, b| a.1.above_deg.total_cmp(&b.1.above_deg))
                .unwrap_or(candidates[0]);
            Ok(Pass {
                aos: elevation.time(aos),
                tca: elevation.time(tca),
                los: elevation.time(los),
                max_elevation_deg: peak.above_deg + min_elevation_deg,
                aos_azimuth_deg: candidates[0].1.azimuth_deg(),
                tca_azimuth_deg: peak.azimuth_deg(),
                los_azimuth_deg: candidates[1].1.azimuth_deg(),
                aos_at_window_start: aos_cut,
                los_at_window_end: los_cut,
            })
        })
        .collect()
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
