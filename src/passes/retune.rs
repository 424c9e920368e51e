//! Retune commands: when, during a pass, a radio controller retunes each
//! link, by frequency step rather than by time.
//!
//! A link is commanded at AOS, then each time its receiver (`downlink_rx_hz`)
//! or its transmitter (`uplink_tx_hz`) has moved `step_hz` from the value last
//! commanded. Both are monotone functions of the range rate ṙ alone, so after
//! a command at ṙ₀ the next one is due exactly when ṙ leaves the band
//! [`Link::retune_band`] gives around ṙ₀. The range rate is sampled on a 1 s
//! grid from AOS to LOS; wherever the grid's differences change sign, ṙ's
//! extremum there is found by Brent's search and added to the grid, so that ṙ
//! is monotone between neighbouring points and leaves a band inside an
//! interval only if it is outside at the interval's end. Each exit is then
//! root-found to 1 ns, so a command's value is the step from the previous
//! one to well within 1e-3 Hz (ṙ changes by at most 0.2 km/s² on any pass:
//! 1e-9 s is 1e-5 Hz at 10 GHz).
//!
//! No command is missed but where ṙ has two extrema within two grid steps,
//! which no Earth orbit's range rate does at 1 s.

use crate::doppler::{Link, Tuning};
use crate::frames::Site;
use crate::propagate::{PropagationError, Propagator, Sampler};
use crate::search::{bracketed_root, brent_maximum};
use crate::time::Instant;
use crate::work::Work;

/// The range rate's grid, seconds.
pub const RETUNE_GRID_S: f64 = 1.0;

/// Each command's time is root-found to this, seconds.
const ROOT_TOLERANCE_S: f64 = 1e-9;

/// The evaluations one root or one extremum takes at most: the Illinois
/// search over a 2 s bracket to 1 ns is within three times bisection's 31.
pub const RETUNE_EVALUATIONS: u64 = 96;

/// The fastest a range rate can be, km/s: escape speed at the Earth's surface
/// and the station's own turn, rounded up.
const MAX_RANGE_RATE_KM_S: f64 = 12.0;

/// One retune command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RetuneCommand {
    /// When it is sent.
    pub time: Instant,
    /// Which link, its index.
    pub link: usize,
    /// What the link is tuned to then.
    pub tuning: Tuning,
}

/// The most commands the links `links` can take over a pass from `aos` to
/// `los` at `step_hz`, for an orbit of `period_s`: one at AOS, and one per
/// `step_hz` of the largest tuning's travel, ṙ moving at most 2 × 12 km/s
/// between extrema and having at most four extrema per revolution (or per
/// day, for slower orbits). Computed before the search, so its cost can be
/// admitted first; saturates rather than overflows.
pub fn retune_bound(links: &[Link], step_hz: f64, aos: Instant, los: Instant, period_s: f64) -> u64 {
    let span_s = los.seconds_since(aos).max(0.0);
    let segments = 1.0 + 4.0 * (span_s / period_s.min(86_400.0)).ceil();
    let travel_km_s = 2.0 * MAX_RANGE_RATE_KM_S * segments;
    links
        .iter()
        .map(|link| {
            // The transmitter's frequency moves at most 1/(1 − 12/c)² times the receiver's rate.
            let highest = link.downlink_hz.max(link.uplink_hz.unwrap_or(0.0) * 1.001);
            let steps = (highest * travel_km_s / crate::constants::SPEED_OF_LIGHT_KM_S / step_hz).ceil();
            (1.0 + steps).min(u64::MAX as f64) as u64
        })
        .fold(0u64, u64::saturating_add)
}

/// The grid's samples over a pass from `aos` to `los`.
fn grid_samples(aos: Instant, los: Instant) -> u64 {
    (los.seconds_since(aos).max(0.0) / RETUNE_GRID_S).ceil() as u64 + 1
}

/// The work of [`retune`] over a pass from `aos` to `los` that gives at most
/// `commands` commands (its [`retune_bound`]): the grid, a root per command
/// and an extremum per segment.
pub fn retune_work(propagator: &Propagator, aos: Instant, los: Instant, commands: u64, period_s: f64) -> Work {
    let segments = 1 + 4 * (los.seconds_since(aos).max(0.0) / period_s.min(86_400.0)).ceil() as u64;
    let refinements = commands.saturating_add(segments).saturating_mul(RETUNE_EVALUATIONS);
    propagator.sampling_work(grid_samples(aos, los).saturating_add(refinements), aos, los)
}

/// The range rate at `time` seen from `site`, km/s.
fn range_rate(sampler: &mut Sampler<'_>, site: &Site, time: Instant) -> Result<f64, PropagationError> {
    let state = sampler.at(time)?;
    let (r, v) = site.rotation(time).teme_to_ecef(&state.position_km, &state.velocity_km_s);
    Ok(site.look_angles(&r, &v).range_rate_km_s)
}

/// The retune commands of the links `links` over the pass from `aos` to `los`
/// over `site`, at `step_hz` (positive), in time order (those at the same
/// time in the links' order).
///
/// # Errors
/// A [`PropagationError`] met while sampling.
///
/// # Example
/// ```
/// use satrack::{doppler::Link, elements::parse_tle, frames::{Earth, Site}, propagate::{Model, Propagator}};
/// use satrack::passes::{Horizon, passes, retune};
/// let set = parse_tle("1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
///                      2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577", true)?;
/// let propagator = Propagator::new(&set, Model::Sgp4)?;
/// let site = Site::new(Earth::Wgs84, -30.0346, -51.2177, 10.0);
/// let stop = set.epoch.checked_add_seconds(86_400.0).unwrap();
/// let pass = &passes(&set, &propagator, &site, set.epoch, stop, &Horizon::flat(10.0))?[0];
/// let link = Link { downlink_hz: 437e6, uplink_hz: None };
/// let commands = retune(&propagator, &site, pass.aos, pass.los, &[link], 500.0)?;
/// assert_eq!(commands[0].time, pass.aos);
/// assert!(commands.len() > 10);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn retune(
    propagator: &Propagator,
    site: &Site,
    aos: Instant,
    los: Instant,
    links: &[Link],
    step_hz: f64,
) -> Result<Vec<RetuneCommand>, PropagationError> {
    let mut sampler = propagator.sampler();
    let grid = monotone_grid(&mut sampler, site, aos, los)?;
    let mut commands = Vec::new();
    for (index, link) in links.iter().enumerate() {
        let (t0, v0) = grid[0];
        commands.push(RetuneCommand { time: t0, link: index, tuning: link.tuning(v0) });
        let mut band = link.retune_band(v0, step_hz);
        for pair in grid.windows(2) {
            let (mut from, (end, v_end)) = (pair[0], pair[1]);
            // ṙ is monotone here: it leaves the band only if it is out at the end.
            while v_end > band.1 || v_end < band.0 {
                let bound = if v_end > band.1 { band.1 } else { band.0 };
                let (start, v_start) = from;
                let span = end.seconds_since(start);
                let at = |t: f64| start.checked_add_seconds(t).unwrap_or(start);
                let offset = bracketed_root(
                    |t| Ok(range_rate(&mut sampler, site, at(t))? - bound),
                    (0.0, v_start - bound),
                    (span, v_end - bound),
                    ROOT_TOLERANCE_S,
                )?;
                let time = at(offset).min(end).max(start);
                let v = range_rate(&mut sampler, site, time)?;
                commands.push(RetuneCommand { time, link: index, tuning: link.tuning(v) });
                band = link.retune_band(v, step_hz);
                from = (time, v);
            }
        }
    }
    // Stable: at the same time, the links' order.
    commands.sort_by_key(|c| c.time);
    Ok(commands)
}

/// The range rate on the grid from `aos` to `los`, with each extremum
/// between grid points found and added: (time, ṙ), monotone between
/// neighbours.
fn monotone_grid(
    sampler: &mut Sampler<'_>,
    site: &Site,
    aos: Instant,
    los: Instant,
) -> Result<Vec<(Instant, f64)>, PropagationError> {
    let count = grid_samples(aos, los);
    let mut grid = Vec::with_capacity(count as usize + 2);
    for k in 0..count {
        let time = aos.checked_add_seconds(k as f64 * RETUNE_GRID_S).unwrap_or(los).min(los);
        grid.push((time, range_rate(sampler, site, time)?));
    }
    if grid.last().is_some_and(|&(t, _)| t < los) {
        grid.push((los, range_rate(sampler, site, los)?));
    }
    grid.dedup_by_key(|p| p.0);
    let mut extrema = Vec::new();
    for k in 1..grid.len().saturating_sub(1) {
        let (before, here, after) = (grid[k - 1], grid[k], grid[k + 1]);
        if (here.1 - before.1) * (after.1 - here.1) < 0.0 {
            let sign = if here.1 > before.1 { 1.0 } else { -1.0 };
            let span = after.0.seconds_since(before.0);
            let at = |t: f64| before.0.checked_add_seconds(t).unwrap_or(before.0);
            let (offset, _) =
                brent_maximum(|t| Ok(sign * range_rate(sampler, site, at(t))?), 0.0, span, ROOT_TOLERANCE_S * 1e3)?;
            let time = at(offset);
            if time > before.0 && time < after.0 && time != here.0 {
                extrema.push((time, range_rate(sampler, site, time)?));
            }
        }
    }
    grid.extend(extrema);
    grid.sort_by_key(|p| p.0);
    grid.dedup_by_key(|p| p.0);
    Ok(grid)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::Earth;
    use crate::passes::{Horizon, passes};

    /// Every command is the step from the link's previous one, on the end
    /// that moved most; and a scan at 0.1 s finds no time at which a link
    /// has drifted past the step from its last command.
    fn commands_keep_every_link_within_the_step(
        tle: &str,
        site: &Site,
        days: f64,
        step_hz: f64,
        links: &[Link],
    ) -> (usize, usize) {
        let set = crate::elements::parse_tle(tle, true).unwrap();
        let propagator = Propagator::new(&set, crate::propagate::Model::Sgp4).unwrap();
        let stop = set.epoch.checked_add_seconds(days * 86_400.0).unwrap();
        let found = passes(&set, &propagator, site, set.epoch, stop, &Horizon::flat(5.0)).unwrap();
        let moved = |a: &Tuning, b: &Tuning| {
            let up = a.uplink_tx_hz.zip(b.uplink_tx_hz).map_or(0.0, |(x, y)| (x - y).abs());
            (a.downlink_rx_hz - b.downlink_rx_hz).abs().max(up)
        };
        let (mut total, mut turns) = (0, 0);
        for pass in &found {
            let grid = monotone_grid(&mut propagator.sampler(), site, pass.aos, pass.los).unwrap();
            turns += grid.len() - (grid_samples(pass.aos, pass.los) as usize + 1).min(grid.len());
            let commands = retune(&propagator, site, pass.aos, pass.los, links, step_hz).unwrap();
            let bound = retune_bound(links, step_hz, pass.aos, pass.los, set.period_min() * 60.0);
            assert!(commands.len() as u64 <= bound, "{} commands over a bound of {bound}", commands.len());
            total += commands.len();
            for (index, link) in links.iter().enumerate() {
                let mine: Vec<&RetuneCommand> = commands.iter().filter(|c| c.link == index).collect();
                assert_eq!(mine[0].time, pass.aos);
                for pair in mine.windows(2) {
                    let step = moved(&pair[1].tuning, &pair[0].tuning);
                    assert!((step - step_hz).abs() <= 1e-3, "{:?}: moved {step} Hz", pair[1]);
                }
                // The scan: between commands, within the step of the last.
                let span = pass.los.seconds_since(pass.aos);
                let mut next = 0;
                for k in 0..=(span / 0.1) as usize {
                    let time = pass.aos.checked_add_seconds(k as f64 * 0.1).unwrap();
                    while next + 1 < mine.len() && mine[next + 1].time <= time {
                        next += 1;
                    }
                    let state = propagator.at(time).unwrap();
                    let (r, v) = site.rotation(time).teme_to_ecef(&state.position_km, &state.velocity_km_s);
                    let tuning = link.tuning(site.look_angles(&r, &v).range_rate_km_s);
                    let drift = moved(&tuning, &mine[next].tuning);
                    assert!(drift <= step_hz + 1e-3, "{time}: {drift} Hz from the command at {}", mine[next].time);
                }
            }
        }
        (total, turns)
    }

    #[test]
    fn a_leo_is_retuned_at_every_step_and_never_past_it() {
        let iss = "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
                   2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";
        let links =
            [Link { downlink_hz: 437.8e6, uplink_hz: Some(145.99e6) }, Link { downlink_hz: 2.4e9, uplink_hz: None }];
        let (total, _) = commands_keep_every_link_within_the_step(
            iss,
            &Site::new(Earth::Wgs84, -30.0346, -51.2177, 10.0),
            1.0,
            250.0,
            &links,
        );
        assert!(total > 500, "{total}");
    }

    /// A Molniya's range rate turns within its ten-hour passes over a
    /// northern station: the extrema are found and no command is missed
    /// around them.
    #[test]
    fn a_molniya_whose_range_rate_turns_is_retuned_through_the_turn() {
        let molniya = "1 40296U 14069A   23185.47041009 -.00000155  00000+0  00000+0 0  9995\n\
                       2 40296  63.6127 339.5984 7126346 273.6989  14.7283  2.00604662 63585";
        let links = [Link { downlink_hz: 1.0e9, uplink_hz: Some(8.0e9) }];
        let (total, turns) = commands_keep_every_link_within_the_step(
            molniya,
            &Site::new(Earth::Wgs84, 60.0, 10.0, 10.0),
            1.0,
            2_000.0,
            &links,
        );
        assert!(total > 20 && turns > 0, "{total} commands, {turns} turns");
    }
}
