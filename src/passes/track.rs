//! Tracking tables: a pass's look angles at a fixed step from AOS to LOS, both
//! ends included, for an antenna rotator, and the fastest its azimuth turns.
//!
//! The samples are the ephemeris' own look angles ([`crate::ephemeris::point_from_state`]'s
//! chain: TEME → ECEF by GMST, then [`Site::look_angles`]), so a table agrees with
//! `/v1/ephemeris` at the same times. The azimuth rate is analytic: with the line
//! of sight's east and north components e, n and their rates ė, ṅ (the satellite's
//! velocity relative to the rotating Earth),
//!
//! dA/dt = (n ė − e ṅ) / (e² + n²),
//!
//! which grows without bound as a pass nears the zenith (e² + n² → 0): an az-el
//! rotator cannot follow it there. Its largest magnitude over the pass comes
//! from the table, refined by Brent's search around the fastest sample and
//! around TCA (where a near-zenith pass turns fastest, in a peak that can be
//! narrower than the step), so it does not depend on the step.

use crate::frames::{LookAngles, Site};
use crate::propagate::{PropagationError, Propagator, Sampler};
use crate::search::brent_maximum;
use crate::time::Instant;
use crate::work::Work;

/// The least step of a tracking table, seconds: ten samples a second is past
/// what any rotator controller takes.
pub const MIN_TRACK_STEP_S: f64 = 0.1;

/// The fastest azimuth turn is refined to this many seconds.
const RATE_TOLERANCE_S: f64 = 1e-3;

/// The evaluations the two refinements of the azimuth rate take at most, per
/// pass: Brent's search over a bracket of up to 14 days to 1e-3 s stays well
/// under a hundred each.
pub const TRACK_REFINEMENT_EVALUATIONS: u64 = 256;

/// One sample of a tracking table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackSample {
    /// Its time.
    pub time: Instant,
    /// What the site sees then.
    pub look: LookAngles,
}

/// The tracking table of one pass.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// From AOS to LOS at the step, both included; the last interval is the
    /// shorter one when the pass is not a whole number of steps.
    pub samples: Vec<TrackSample>,
    /// The largest |dA/dt| over the pass, degrees per second.
    pub max_azimuth_rate_deg_s: f64,
}

/// How many samples the table from `aos` to `los` at `step_s` has: AOS, every
/// step after it strictly before LOS, and LOS (one sample when they coincide).
/// Computed without building the table, so that its cost can be admitted first;
/// saturates rather than overflows.
pub fn track_sample_count(aos: Instant, los: Instant, step_s: f64) -> u64 {
    let span_ns = (i128::from(los.unix_nanos()) - i128::from(aos.unix_nanos())) as f64;
    if span_ns <= 1.0 {
        return 1;
    }
    // The steps before LOS, k·step < span − 1 ns: a grid point within 1 ns of LOS is LOS.
    // At least AOS, even for a step so long that the quotient underflows.
    let before = ((span_ns - 1.0) / (step_s * 1e9)).ceil().max(1.0);
    (before + 1.0).min(u64::MAX as f64) as u64
}

/// The times of the table from `aos` to `los` at `step_s` (see [`track_sample_count`]).
pub fn track_times(aos: Instant, los: Instant, step_s: f64) -> Vec<Instant> {
    let count = track_sample_count(aos, los, step_s);
    let step_ns = step_s * 1e9;
    // Each time from its index, so no rounding accumulates along the table.
    let mut times: Vec<Instant> = (0..count.saturating_sub(1))
        .map(|k| Instant::from_unix_nanos(aos.unix_nanos() + (k as f64 * step_ns).round() as i64))
        .collect();
    times.push(los);
    times
}

/// The work of [`track`] for a pass from `aos` to `los` at `step_s`: its samples,
/// the refinements of the azimuth rate, and the resonance integrator's walks
/// from the epoch out to the pass (one per side, and one per refinement).
pub fn track_work(propagator: &Propagator, aos: Instant, los: Instant, step_s: f64) -> Work {
    let samples = track_sample_count(aos, los, step_s);
    propagator.sampling_work(samples, aos, los) + propagator.sampling_work(TRACK_REFINEMENT_EVALUATIONS, aos, los)
}

/// What `sampler` gives at `time`: the look angles and the azimuth rate.
#[inline]
fn sample(sampler: &mut Sampler<'_>, site: &Site, time: Instant) -> Result<(LookAngles, f64), PropagationError> {
    let state = sampler.at(time)?;
    let (r, v) = site.rotation(time).teme_to_ecef(&state.position_km, &state.velocity_km_s);
    Ok(site.look_angles_and_azimuth_rate(&r, &v))
}

/// The tracking table of the pass from `aos` to `los` (with its TCA `tca`)
/// over `site`, at `step_s` (at least [`MIN_TRACK_STEP_S`]).
///
/// The table is walked outward from the epoch (forward after it, backward
/// before it), with the propagator's state-carrying sampler, so SDP4's
/// resonance integrator walks out to the pass once per side; each refinement
/// starts from the integrator's state at the sample before its bracket.
///
/// # Errors
/// A [`PropagationError`] met while sampling.
///
/// # Example
/// ```
/// use satrack::{elements::parse_tle, frames::{Earth, Site}, propagate::{Model, Propagator}};
/// use satrack::passes::{Horizon, passes, track};
/// let set = parse_tle("1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
///                      2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577", true)?;
/// let propagator = Propagator::new(&set, Model::Sgp4)?;
/// let site = Site::new(Earth::Wgs84, -30.0346, -51.2177, 10.0);
/// let stop = set.epoch.checked_add_seconds(86_400.0).unwrap();
/// let pass = &passes(&set, &propagator, &site, set.epoch, stop, &Horizon::flat(10.0))?[0];
/// let table = track(&propagator, &site, pass.aos, pass.tca, pass.los, 10.0)?;
/// assert_eq!((table.samples[0].time, table.samples.last().unwrap().time), (pass.aos, pass.los));
/// assert!(table.max_azimuth_rate_deg_s > 0.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn track(
    propagator: &Propagator,
    site: &Site,
    aos: Instant,
    tca: Instant,
    los: Instant,
    step_s: f64,
) -> Result<Track, PropagationError> {
    let times = track_times(aos, los, step_s);
    let split = times.partition_point(|&t| t < propagator.epoch());
    let mut walk = Walk { site, times: &times, fastest: None, near_tca: None };
    let tca_bracket = (
        tca.checked_add_seconds(-step_s).unwrap_or(aos).max(aos),
        tca.checked_add_seconds(step_s).unwrap_or(los).min(los),
    );
    let after = walk.run(split..times.len(), propagator.sampler(), tca_bracket)?;
    let mut samples = walk.run((0..split).rev(), propagator.sampler(), tca_bracket)?;
    samples.reverse();
    samples.extend(after);
    let mut fastest = walk.fastest.as_ref().map_or(0.0, |f| f.rate_deg_s);
    let refine = |bracket: (Instant, Instant), sampler: Option<Sampler<'_>>| -> Result<f64, PropagationError> {
        let (a, b) = bracket;
        if b <= a {
            return Ok(0.0);
        }
        // A bracket across the epoch needs a fresh sampler, good on both sides,
        // and so does a walk that kept no state.
        let across = a < propagator.epoch() && b > propagator.epoch();
        let mut sampler = sampler.filter(|_| !across).unwrap_or_else(|| propagator.sampler());
        let rate = |t: f64| -> Result<f64, PropagationError> {
            Ok(sample(&mut sampler, site, a.checked_add_seconds(t).unwrap_or(a))?.1.abs())
        };
        Ok(brent_maximum(rate, 0.0, b.seconds_since(a), RATE_TOLERANCE_S)?.1)
    };
    if let Some(Fastest { index: i, sampler, .. }) = walk.fastest.take() {
        let bracket = (times[i.saturating_sub(1)], times[(i + 1).min(times.len() - 1)]);
        fastest = fastest.max(refine(bracket, sampler)?);
    }
    if let Some(sampler) = walk.near_tca.take() {
        fastest = fastest.max(refine(tca_bracket, sampler)?);
    }
    Ok(Track { samples, max_azimuth_rate_deg_s: fastest })
}

/// The fastest sample of a walk.
struct Fastest<'p> {
    index: usize,
    rate_deg_s: f64,
    /// A sampler valid around it (its state from before the sample walked
    /// before it); none when the propagator's samplers carry no state.
    sampler: Option<Sampler<'p>>,
}

/// A walk of a table's samples outward from the epoch.
struct Walk<'s, 'p> {
    site: &'s Site,
    times: &'s [Instant],
    fastest: Option<Fastest<'p>>,
    /// A sampler valid throughout the bracket around TCA (none when the
    /// propagator's samplers carry no state), once a walk has reached it.
    near_tca: Option<Option<Sampler<'p>>>,
}

impl<'p> Walk<'_, 'p> {
    /// Samples the table at `indices` with `sampler`, in that order: one
    /// direction, away from the epoch.
    fn run(
        &mut self,
        indices: impl ExactSizeIterator<Item = usize>,
        mut sampler: Sampler<'p>,
        tca_bracket: (Instant, Instant),
    ) -> Result<Vec<TrackSample>, PropagationError> {
        // Without state any sampler serves anywhere, and none need be kept.
        let stateful = sampler.carries_state();
        let keep = |s: &Sampler<'p>| stateful.then(|| s.clone());
        let mut samples = Vec::with_capacity(indices.len());
        // The states before the previous sample and before this one.
        let mut before_previous = keep(&sampler);
        for i in indices {
            let before = keep(&sampler);
            let time = self.times[i];
            let (look, rate) = sample(&mut sampler, self.site, time)?;
            samples.push(TrackSample { time, look });
            if self.fastest.as_ref().is_none_or(|f| rate.abs() > f.rate_deg_s) {
                self.fastest = Some(Fastest { index: i, rate_deg_s: rate.abs(), sampler: before_previous.clone() });
            }
            // At the walk's first sample inside the bracket, the state two samples back
            // lies nearer the epoch than all of the bracket.
            if self.near_tca.is_none() && (tca_bracket.0..=tca_bracket.1).contains(&time) {
                self.near_tca = Some(before_previous.clone());
            }
            before_previous = before;
        }
        Ok(samples)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::parse_tle;
    use crate::frames::Earth;
    use crate::propagate::Model;

    const ISS: &str = "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
                       2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";

    #[test]
    fn the_table_has_both_ends_and_a_shorter_last_step() {
        let aos = Instant::from_unix_nanos(1_000_000_000_000);
        let at = |s: f64| aos.checked_add_seconds(s).unwrap();
        assert_eq!(track_sample_count(aos, aos, 1.0), 1);
        assert_eq!(track_sample_count(aos, at(10.0), 1.0), 11);
        assert_eq!(track_sample_count(aos, at(10.5), 1.0), 12);
        let times = track_times(aos, at(10.5), 1.0);
        assert_eq!((times[0], times[10], times[11]), (aos, at(10.0), at(10.5)));
        // A grid point within a nanosecond of LOS is LOS.
        assert_eq!(track_times(aos, Instant::from_unix_nanos(aos.unix_nanos() + 3_000_000_001), 1.0).len(), 4);
        assert_eq!(track_sample_count(aos, at(86_400.0 * 14.0), f64::MIN_POSITIVE), u64::MAX);
        assert_eq!(track_times(aos, at(600.0), 1e300), [aos, at(600.0)]);
    }

    /// The analytic azimuth rate is the derivative of the azimuth, and the
    /// maximum over a pass does not depend on the step: a 60 s table finds what
    /// a 0.05 s scan does, over every ISS pass of three days at Porto Alegre,
    /// near-zenith ones included.
    #[test]
    fn the_fastest_azimuth_turn_is_found_between_samples() {
        let set = parse_tle(ISS, true).unwrap();
        let propagator = Propagator::new(&set, Model::Sgp4).unwrap();
        let mut highest: f64 = 0.0;
        for (lat, lon) in [(-30.0346, -51.2177), (-27.9, -40.9)] {
            let site = Site::new(Earth::Wgs84, lat, lon, 10.0);
            let stop = set.epoch.checked_add_seconds(3.0 * 86_400.0).unwrap();
            let found =
                super::super::passes(&set, &propagator, &site, set.epoch, stop, &super::super::Horizon::flat(0.0))
                    .unwrap();
            assert!(found.len() > 10);
            for pass in &found {
                highest = highest.max(pass.max_elevation_deg);
                let coarse = track(&propagator, &site, pass.aos, pass.tca, pass.los, 60.0).unwrap();
                let fine = track(&propagator, &site, pass.aos, pass.tca, pass.los, 0.05).unwrap();
                let scan = fine.samples.windows(2).map(|w| {
                    let d = w[1].look.azimuth_deg - w[0].look.azimuth_deg;
                    let d = d - 360.0 * (d / 360.0).round();
                    d.abs() / w[1].time.seconds_since(w[0].time)
                });
                let scanned = scan.fold(0.0, f64::max);
                let (a, b) = (coarse.max_azimuth_rate_deg_s, fine.max_azimuth_rate_deg_s);
                assert!((a - b).abs() <= 1e-6 * b, "{pass:?}: {a} at 60 s, {b} at 0.05 s");
                // The scan's finite differences average over 0.05 s, so they
                // fall a little short of the peak, never past it.
                assert!(scanned <= b * (1.0 + 1e-6) && scanned >= 0.99 * b, "{pass:?}: scanned {scanned}, {b}");
            }
        }
        assert!(highest > 85.0, "no near-zenith pass to test: {highest}");
    }
}
