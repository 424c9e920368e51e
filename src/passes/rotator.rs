//! Rotator commands for a pass's tracking table: what an azimuth-elevation
//! rotator is told at each sample so that it follows the satellite without
//! hitting its stops, and how well it can.
//!
//! A rotator's azimuth turns over a range [min, max] at least 360° and at
//! most 540° wide ([0, 360], [−180, 180], [0, 450]); its elevation over
//! [0, 90], or [0, 180] on a *flip* mount, whose dish can tip past the zenith
//! and so look at azimuth A and elevation e as (A + 180°, 180° − e). Each pass
//! is given one mode:
//!
//! * **normal**: the satellite's own direction, its azimuth unwrapped
//!   continuously through the pass (each step the shorter way round) plus a
//!   multiple of 360° (`wrap_deg`) that keeps every command inside the range;
//! * **flip** (flip mounts): (A + 180° + `wrap_deg`, 180° − e), when that stays
//!   inside the range and no normal wrap does (a pass that crosses the stop of
//!   a [0, 360] rotator in normal mode does not in flip mode);
//! * **overhead** (flip mounts, passes whose highest elevation reaches
//!   `overhead_above_deg`): the azimuth held at one value A_f for the whole
//!   pass and the elevation the satellite's direction projected on the
//!   vertical half-plane through A_f and the zenith,
//!   θ = atan2(sin e, cos e cos(A − A_f)), 0° at the horizon at A_f and 180°
//!   at the opposite horizon. The satellite is then out of the plane by
//!   asin(cos e |sin(A − A_f)|), and A_f minimises the largest of those over
//!   the pass: about 90° − the highest elevation, without the azimuth spin a
//!   near-zenith pass asks of a normal mount.
//!
//! Where no mode keeps the pass inside the ranges, it is normal with
//! `crosses_stop`: the command jumps by 360° at the stop, and the pass is not
//! feasible. Among the wraps that fit, the one whose first command is nearest
//! (by the larger axis travel) to where the rotator starts (its park, or the
//! previous pass's last command) is chosen; with neither, the least |wrap|
//! and, for overhead, the half-plane whose elevation starts below 90°.
//!
//! With rates, a simulated rotator starts at the first command and at each
//! sample moves each axis toward the command by at most rate × step; the
//! largest angle between it and the satellite is the pass's lag. The slew to
//! the first command, from park or the previous pass, takes the larger of the
//! two axes' travel over their rates.

use crate::time::Instant;

/// Why a rotator's description is refused: the offending field and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct RotatorError {
    /// The field: `azimuth_range_deg`, `elevation_range_deg`, `max_rate_deg_s`,
    /// `park`, `tolerance_deg` or `overhead_above_deg`.
    pub field: &'static str,
    /// What is wrong with it.
    pub message: String,
}

/// The bounds of an azimuth range's ends, degrees: a range inside
/// [−540, 540] holds every wrap a rotator has.
pub const AZIMUTH_LIMIT_DEG: f64 = 540.0;

/// The fastest rate taken, degrees per second.
pub const MAX_RATE_DEG_S: f64 = 360.0;

/// An azimuth-elevation rotator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rotator {
    /// The azimuth's stops [min, max], degrees.
    pub azimuth_range_deg: [f64; 2],
    /// The elevation's stops: [0, 90], or [0, 180] for a flip mount.
    pub elevation_range_deg: [f64; 2],
    /// The fastest each axis turns, [azimuth, elevation] degrees per second.
    pub max_rate_deg_s: Option<[f64; 2]>,
    /// Where it rests between passes, [azimuth, elevation] degrees.
    pub park: Option<[f64; 2]>,
    /// The largest lag at which a pass is still tracked, degrees.
    pub tolerance_deg: f64,
    /// A flip mount's passes at least this high are tracked in overhead mode, degrees.
    pub overhead_above_deg: f64,
}

impl Rotator {
    /// The default tolerance, degrees.
    pub const DEFAULT_TOLERANCE_DEG: f64 = 2.0;
    /// The default height above which a flip mount tracks overhead, degrees.
    pub const DEFAULT_OVERHEAD_ABOVE_DEG: f64 = 75.0;

    /// A rotator, checked: the azimuth range 360° to 540° wide inside
    /// [−540, 540]; the elevation range [0, 90] or [0, 180]; rates positive and
    /// at most 360°/s; the park inside the ranges; the tolerance in (0, 180];
    /// `overhead_above_deg` in [0, 90].
    ///
    /// # Errors
    /// A [`RotatorError`] naming the field.
    ///
    /// # Example
    /// ```
    /// use satrack::passes::Rotator;
    /// let rotator = Rotator::new([0.0, 450.0], [0.0, 90.0], Some([6.0, 6.0]), Some([0.0, 90.0]), 2.0, 75.0)?;
    /// assert!(!rotator.flips());
    /// assert!(Rotator::new([0.0, 300.0], [0.0, 90.0], None, None, 2.0, 75.0).is_err());
    /// # Ok::<(), satrack::passes::RotatorError>(())
    /// ```
    pub fn new(
        azimuth_range_deg: [f64; 2],
        elevation_range_deg: [f64; 2],
        max_rate_deg_s: Option<[f64; 2]>,
        park: Option<[f64; 2]>,
        tolerance_deg: f64,
        overhead_above_deg: f64,
    ) -> Result<Self, RotatorError> {
        let refuse = |field: &'static str, message: String| Err(RotatorError { field, message });
        let [min, max] = azimuth_range_deg;
        let width = max - min;
        if !(min >= -AZIMUTH_LIMIT_DEG && max <= AZIMUTH_LIMIT_DEG && (360.0..=540.0).contains(&width)) {
            return refuse(
                "azimuth_range_deg",
                format!(
                    "[min, max] must be 360° to 540° wide inside [−{AZIMUTH_LIMIT_DEG}, {AZIMUTH_LIMIT_DEG}] \
                     (e.g. [0, 360], [−180, 180], [0, 450]); found [{min}, {max}]"
                ),
            );
        }
        if elevation_range_deg != [0.0, 90.0] && elevation_range_deg != [0.0, 180.0] {
            return refuse(
                "elevation_range_deg",
                format!(
                    "must be [0, 90], or [0, 180] for a flip mount; found [{}, {}]",
                    elevation_range_deg[0], elevation_range_deg[1]
                ),
            );
        }
        if let Some(rates) = max_rate_deg_s.filter(|r| r.iter().any(|&x| !(x > 0.0 && x <= MAX_RATE_DEG_S))) {
            return refuse(
                "max_rate_deg_s",
                format!(
                    "[azimuth, elevation] rates must be positive and at most {MAX_RATE_DEG_S}°/s; found [{}, {}]",
                    rates[0], rates[1]
                ),
            );
        }
        if let Some([az, el]) = park {
            let [el_min, el_max] = elevation_range_deg;
            if !((min..=max).contains(&az) && (el_min..=el_max).contains(&el)) {
                return refuse("park", format!("[{az}, {el}] must lie inside the azimuth and elevation ranges"));
            }
        }
        if !(tolerance_deg > 0.0 && tolerance_deg <= 180.0) {
            return refuse("tolerance_deg", format!("must be in (0, 180] degrees, found {tolerance_deg}"));
        }
        if !(0.0..=90.0).contains(&overhead_above_deg) {
            return refuse("overhead_above_deg", format!("must be in [0, 90] degrees, found {overhead_above_deg}"));
        }
        Ok(Self { azimuth_range_deg, elevation_range_deg, max_rate_deg_s, park, tolerance_deg, overhead_above_deg })
    }

    /// Whether the elevation tips past the zenith, to 180°.
    pub fn flips(&self) -> bool {
        self.elevation_range_deg[1] > 90.0
    }

    /// Whether `command` lies inside the ranges.
    pub fn holds(&self, command: [f64; 2]) -> bool {
        let ([a0, a1], [e0, e1]) = (self.azimuth_range_deg, self.elevation_range_deg);
        (a0..=a1).contains(&command[0]) && (e0..=e1).contains(&command[1])
    }

    /// A walk through successive passes, from the park.
    pub fn walk(&self) -> RotatorWalk {
        RotatorWalk { rotator: *self, from: self.park }
    }

    /// The commands of one pass, whose samples are `samples` (in time order)
    /// and whose highest elevation is `highest_deg`, for a rotator that
    /// starts at `from` (its park, or where the previous pass left it).
    pub fn plan(&self, samples: &[Pointing], highest_deg: f64, from: Option<[f64; 2]>) -> RotatorPlan {
        let Some(first) = samples.first() else {
            return RotatorPlan::empty();
        };
        let (mode, wrap_deg, crosses_stop, commands) = if self.flips() && highest_deg >= self.overhead_above_deg {
            self.overhead(samples, from)
        } else {
            let unwrapped = unwrap(samples);
            if let Some(wrap) = self.nearest_wrap(&unwrapped, 0.0, from, |u| self.elevation(u, samples, false)) {
                (Mode::Normal, wrap, false, self.direct(samples, &unwrapped, wrap, false))
            } else if let Some(wrap) = self
                .flips()
                .then(|| self.nearest_wrap(&unwrapped, 180.0, from, |u| self.elevation(u, samples, true)))
                .flatten()
            {
                (Mode::Flip, wrap, false, self.direct(samples, &unwrapped, 180.0 + wrap, true))
            } else {
                let (wrap, commands) = self.across_the_stop(samples, &unwrapped, from);
                (Mode::Normal, wrap, true, commands)
            }
        };
        let max_pointing_error_deg = commands.iter().map(|c| c.pointing_error_deg).fold(0.0, f64::max);
        let start = [commands[0].azimuth_deg, commands[0].elevation_deg];
        let slew_s = match (self.max_rate_deg_s, from) {
            (Some([rate_az, rate_el]), Some([az, el])) => {
                ((start[0] - az).abs() / rate_az).max((start[1] - el).abs() / rate_el)
            }
            _ => 0.0,
        };
        let max_lag_deg = match self.max_rate_deg_s {
            Some(rates) => lag(samples, &commands, rates),
            None => max_pointing_error_deg,
        };
        RotatorPlan {
            mode,
            wrap_deg,
            crosses_stop,
            max_pointing_error_deg,
            slew_s,
            slew_start: first.time.checked_add_seconds(-slew_s).unwrap_or(first.time),
            max_lag_deg,
            feasible: max_lag_deg <= self.tolerance_deg && !crosses_stop,
            commands,
        }
    }

    /// A sample's elevation command in normal (or, `flipped`, flip) mode:
    /// inside the ranges (an AOS root-found a hair below the horizon is
    /// commanded at it).
    fn elevation(&self, index: usize, samples: &[Pointing], flipped: bool) -> f64 {
        let e = samples[index].elevation_deg.clamp(0.0, 90.0);
        if flipped { 180.0 - e } else { e }
    }

    /// The wrap (a multiple of 360°) that keeps `unwrapped` + `offset` + wrap
    /// inside the azimuth range, nearest `from` (the first command's travel,
    /// its elevation `first_elevation(0)`); the least |wrap| without `from`.
    fn nearest_wrap(
        &self,
        unwrapped: &[f64],
        offset: f64,
        from: Option<[f64; 2]>,
        first_elevation: impl Fn(usize) -> f64,
    ) -> Option<f64> {
        let [min, max] = self.azimuth_range_deg;
        let (lo, hi) = unwrapped.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &u| (lo.min(u), hi.max(u)));
        let (lo, hi) = (lo + offset, hi + offset);
        let first = ((min - lo) / 360.0).ceil() as i64;
        let last = ((max - hi) / 360.0).floor() as i64;
        let elevation = first_elevation(0);
        (first..=last).map(|n| n as f64 * 360.0).min_by(|a, b| {
            let key = |wrap: f64| match from {
                Some(from) => travel(from, [unwrapped[0] + offset + wrap, elevation]),
                None => wrap.abs(),
            };
            key(*a).total_cmp(&key(*b))
        })
    }

    /// The commands of a pass in normal or flip mode: the unwrapped azimuth
    /// plus `shift` (the wrap, and 180° for a flip), the elevation (flipped).
    fn direct(&self, samples: &[Pointing], unwrapped: &[f64], shift: f64, flipped: bool) -> Vec<Command> {
        (0..samples.len())
            .map(|k| Command::toward(&samples[k], [unwrapped[k] + shift, self.elevation(k, samples, flipped)]))
            .collect()
    }

    /// Normal mode across the stop: the first command inside the range and
    /// nearest `from`, then the unwrapped azimuth, shifted by 360° whenever it
    /// would leave the range.
    fn across_the_stop(&self, samples: &[Pointing], unwrapped: &[f64], from: Option<[f64; 2]>) -> (f64, Vec<Command>) {
        let [min, max] = self.azimuth_range_deg;
        let first = unwrapped[0];
        let wrap = self.nearest_wrap(&[first], 0.0, from, |k| self.elevation(k, samples, false)).unwrap_or(0.0);
        let mut shift = wrap;
        let commands = (0..samples.len())
            .map(|k| {
                let mut azimuth = unwrapped[k] + shift;
                while azimuth > max {
                    shift -= 360.0;
                    azimuth -= 360.0;
                }
                while azimuth < min {
                    shift += 360.0;
                    azimuth += 360.0;
                }
                Command::toward(&samples[k], [azimuth, self.elevation(k, samples, false)])
            })
            .collect();
        (wrap, commands)
    }

    /// Overhead mode: the held azimuth whose half-plane leaves the pass's
    /// largest out-of-plane angle least, its half and wrap nearest `from`.
    fn overhead(&self, samples: &[Pointing], from: Option<[f64; 2]>) -> (Mode, f64, bool, Vec<Command>) {
        let axis = best_plane(samples);
        let [min, max] = self.azimuth_range_deg;
        let mut best: Option<(f64, f64, f64, Vec<Command>)> = None;
        for held in [axis, axis + 180.0] {
            let commands: Vec<Command> =
                samples.iter().map(|s| Command::toward(s, [held, projected_elevation(s, held)])).collect();
            let first = ((min - held) / 360.0).ceil() as i64;
            let last = ((max - held) / 360.0).floor() as i64;
            for n in first..=last {
                let wrap = n as f64 * 360.0;
                let start = [held + wrap, commands[0].elevation_deg];
                let key = match from {
                    Some(from) => travel(from, start),
                    // Start low (the pass rises toward the held azimuth's side), then the least wrap.
                    None => wrap.abs() + if start[1] <= 90.0 { 0.0 } else { 1e6 },
                };
                if best.as_ref().is_none_or(|b| key < b.0) {
                    let shifted =
                        commands.iter().map(|c| Command { azimuth_deg: c.azimuth_deg + wrap, ..*c }).collect();
                    best = Some((key, held, wrap, shifted));
                }
            }
        }
        // The range is at least 360° wide, so each half has a wrap inside it.
        let (_, _, wrap, commands) = best.expect("a range 360° wide holds every azimuth");
        (Mode::Overhead, wrap, false, commands)
    }
}

/// The larger of the two axes' travel from `from` to `to`, degrees.
fn travel(from: [f64; 2], to: [f64; 2]) -> f64 {
    (to[0] - from[0]).abs().max((to[1] - from[1]).abs())
}

/// The samples' azimuths unwrapped: the first in [0, 360), each next the
/// shorter way round from the one before.
fn unwrap(samples: &[Pointing]) -> Vec<f64> {
    let mut previous = samples[0].azimuth_deg;
    let mut unwrapped = previous;
    samples
        .iter()
        .map(|s| {
            unwrapped += (s.azimuth_deg - previous + 180.0).rem_euclid(360.0) - 180.0;
            previous = s.azimuth_deg;
            unwrapped
        })
        .collect()
}

/// The elevation of `sample` projected on the vertical half-plane through
/// azimuth `held` and the zenith, degrees in [0, 180].
fn projected_elevation(sample: &Pointing, held: f64) -> f64 {
    let (e, a) = (sample.elevation_deg.to_radians(), (sample.azimuth_deg - held).to_radians());
    let theta = e.sin().atan2(e.cos() * a.cos()).to_degrees();
    // A sample a hair below the horizon behind the plane is at 180°, not −180°.
    let theta = if theta < -90.0 { theta + 360.0 } else { theta };
    theta.clamp(0.0, 180.0)
}

/// The largest out-of-plane sine cos e |sin(A − `held`)| of `samples`.
fn out_of_plane(samples: &[Pointing], held: f64) -> f64 {
    samples
        .iter()
        .map(|s| s.elevation_deg.to_radians().cos() * (s.azimuth_deg - held).to_radians().sin().abs())
        .fold(0.0, f64::max)
}

/// The plane's azimuth in [0, 180) that leaves the samples' largest
/// out-of-plane angle least: a scan at 0.5°, refined by Brent's search on the
/// bracket around the best point to 1e-6°.
fn best_plane(samples: &[Pointing]) -> f64 {
    const SCAN_DEG: f64 = 0.5;
    let best = (0..360)
        .map(|k| k as f64 * SCAN_DEG)
        .min_by(|a, b| out_of_plane(samples, *a).total_cmp(&out_of_plane(samples, *b)))
        .unwrap_or(0.0);
    let refined = crate::search::brent_maximum(
        |held| Ok::<f64, std::convert::Infallible>(-out_of_plane(samples, held)),
        best - SCAN_DEG,
        best + SCAN_DEG,
        1e-6,
    );
    let held = match refined {
        Ok((held, value)) if -value <= out_of_plane(samples, best) => held,
        _ => best,
    };
    held.rem_euclid(180.0)
}

/// The unit vector (east, north, up) of azimuth `az` and elevation `el`,
/// degrees; an elevation past 90° looks back over the zenith.
fn direction([az, el]: [f64; 2]) -> [f64; 3] {
    let (a, e) = (az.to_radians(), el.to_radians());
    [e.cos() * a.sin(), e.cos() * a.cos(), e.sin()]
}

/// The angle between two directions, degrees, accurate at small angles too.
pub fn angle_between_deg(a: [f64; 2], b: [f64; 2]) -> f64 {
    let (u, v) = (direction(a), direction(b));
    let cross = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
    let sine = (cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2]).sqrt();
    let cosine = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    sine.atan2(cosine).to_degrees()
}

/// The largest angle between the satellite and a rotator that starts at the
/// first command and at each sample moves each axis toward the command by at
/// most `rates` × the step.
fn lag(samples: &[Pointing], commands: &[Command], [rate_az, rate_el]: [f64; 2]) -> f64 {
    let mut at = [commands[0].azimuth_deg, commands[0].elevation_deg];
    let mut worst = angle_between_deg(samples[0].direction(), at);
    for k in 1..samples.len() {
        let dt = samples[k].time.seconds_since(samples[k - 1].time);
        let toward = |from: f64, to: f64, rate: f64| from + (to - from).clamp(-rate * dt, rate * dt);
        at = [toward(at[0], commands[k].azimuth_deg, rate_az), toward(at[1], commands[k].elevation_deg, rate_el)];
        worst = worst.max(angle_between_deg(samples[k].direction(), at));
    }
    worst
}

/// Where the satellite is at one sample of a pass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pointing {
    /// The sample's time.
    pub time: Instant,
    /// The satellite's azimuth, degrees in [0, 360).
    pub azimuth_deg: f64,
    /// Its elevation, degrees (the apparent one, with refraction: what an
    /// antenna points at).
    pub elevation_deg: f64,
}

/// A rotator through a station's passes in time order: each pass starts
/// where the previous one left it, the first at the park.
#[derive(Debug, Clone, Copy)]
pub struct RotatorWalk {
    rotator: Rotator,
    from: Option<[f64; 2]>,
}

impl RotatorWalk {
    /// The commands of the next pass ([`Rotator::plan`]), from where the
    /// walk stands; the walk then stands at its last command.
    pub fn plan(&mut self, samples: &[Pointing], highest_deg: f64) -> RotatorPlan {
        let plan = self.rotator.plan(samples, highest_deg, self.from);
        self.from = plan.commands.last().map(|c| [c.azimuth_deg, c.elevation_deg]).or(self.from);
        plan
    }
}

impl Pointing {
    /// Where an antenna points to see `look` at `time`: the elevation bent
    /// by `refraction`.
    pub fn seen(time: Instant, look: &crate::frames::LookAngles, refraction: crate::passes::Refraction) -> Self {
        Self { time, azimuth_deg: look.azimuth_deg, elevation_deg: refraction.apparent_deg(look.elevation_deg) }
    }

    fn direction(&self) -> [f64; 2] {
        [self.azimuth_deg, self.elevation_deg]
    }
}

/// How a pass is tracked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// The satellite's direction, the azimuth wrapped into the range.
    Normal,
    /// Over the zenith: (A + 180°, 180° − e).
    Flip,
    /// The azimuth held, the elevation across the sky.
    Overhead,
}

/// One rotator command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// The azimuth command, degrees inside the azimuth range.
    pub azimuth_deg: f64,
    /// The elevation command, degrees inside the elevation range.
    pub elevation_deg: f64,
    /// The angle between the satellite and the command, degrees.
    pub pointing_error_deg: f64,
}

impl Command {
    fn toward(sample: &Pointing, command: [f64; 2]) -> Self {
        Self {
            azimuth_deg: command[0],
            elevation_deg: command[1],
            pointing_error_deg: angle_between_deg(sample.direction(), command),
        }
    }
}

/// A pass's rotator commands and how well they track it.
#[derive(Debug, Clone, PartialEq)]
pub struct RotatorPlan {
    /// The mode.
    pub mode: Mode,
    /// The multiple of 360° added to the azimuth (normal and flip: to the
    /// unwrapped azimuth, and 180° more for a flip; overhead: to the held azimuth).
    pub wrap_deg: f64,
    /// The command jumps by 360° at the stop.
    pub crosses_stop: bool,
    /// The largest angle between the satellite and the command, degrees.
    pub max_pointing_error_deg: f64,
    /// The slew to the first command from park or the previous pass, seconds
    /// (0 without rates or a start).
    pub slew_s: f64,
    /// When the slew starts: AOS − `slew_s`.
    pub slew_start: Instant,
    /// The largest angle between the satellite and the simulated rotator,
    /// degrees (`max_pointing_error_deg` without rates).
    pub max_lag_deg: f64,
    /// `max_lag_deg` within the tolerance and no stop crossed.
    pub feasible: bool,
    /// One command per sample.
    pub commands: Vec<Command>,
}

impl RotatorPlan {
    fn empty() -> Self {
        Self {
            mode: Mode::Normal,
            wrap_deg: 0.0,
            crosses_stop: false,
            max_pointing_error_deg: 0.0,
            slew_s: 0.0,
            slew_start: Instant::from_unix_nanos(0),
            max_lag_deg: 0.0,
            feasible: true,
            commands: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pass(points: &[(f64, f64)]) -> Vec<Pointing> {
        points
            .iter()
            .enumerate()
            .map(|(k, &(azimuth_deg, elevation_deg))| Pointing {
                time: Instant::from_unix_nanos(k as i64 * 1_000_000_000),
                azimuth_deg,
                elevation_deg,
            })
            .collect()
    }

    fn rotator(azimuth: [f64; 2], elevation: [f64; 2]) -> Rotator {
        Rotator::new(azimuth, elevation, None, None, 2.0, 75.0).unwrap()
    }

    /// A pass across north: a [0, 360] mount crosses its stop, a [0, 450]
    /// one wraps past it, a [0, 180] flip mount flips.
    #[test]
    fn a_pass_across_north_wraps_flips_or_crosses_the_stop() {
        let samples = pass(&[(340.0, 0.0), (350.0, 20.0), (0.0, 40.0), (10.0, 20.0), (20.0, 0.0)]);
        let plain = rotator([0.0, 360.0], [0.0, 90.0]).plan(&samples, 40.0, None);
        assert_eq!((plain.mode, plain.crosses_stop, plain.feasible), (Mode::Normal, true, false));
        let azimuths: Vec<f64> = plain.commands.iter().map(|c| c.azimuth_deg).collect();
        assert_eq!(azimuths, [340.0, 350.0, 360.0, 10.0, 20.0]);
        let wide = rotator([0.0, 450.0], [0.0, 90.0]).plan(&samples, 40.0, None);
        assert_eq!((wide.mode, wide.wrap_deg, wide.crosses_stop), (Mode::Normal, 0.0, false));
        assert_eq!(wide.commands[4].azimuth_deg, 380.0);
        let flip = rotator([0.0, 360.0], [0.0, 180.0]).plan(&samples, 40.0, None);
        assert_eq!((flip.mode, flip.wrap_deg), (Mode::Flip, -360.0));
        assert_eq!(flip.commands[0].azimuth_deg, 160.0);
        assert_eq!(flip.commands[0].elevation_deg, 180.0);
        assert!(flip.max_pointing_error_deg < 1e-12);
    }

    /// Overhead: the azimuth is held across the pass's plane, the elevation
    /// sweeps 0 to 180, and the error is about 90° − the highest elevation.
    #[test]
    fn an_overhead_pass_holds_the_azimuth() {
        let samples = pass(&[(100.0, 0.0), (100.0, 40.0), (190.0, 80.0), (280.0, 40.0), (280.0, 0.0)]);
        let plan = rotator([-180.0, 180.0], [0.0, 180.0]).plan(&samples, 80.0, None);
        assert_eq!(plan.mode, Mode::Overhead);
        assert!(plan.commands.iter().all(|c| (c.azimuth_deg - plan.commands[0].azimuth_deg).abs() < 1e-12));
        assert!(plan.commands[0].elevation_deg.abs() < 1e-9 && (plan.commands[4].elevation_deg - 180.0).abs() < 1e-9);
        // The best plane tilts δ off 100° until the ends' error sin δ meets the
        // top's cos 80° cos δ: tan δ = cos 80°.
        let tilt = 80f64.to_radians().cos().atan().to_degrees();
        assert!((plan.max_pointing_error_deg - tilt).abs() < 1e-4, "{}", plan.max_pointing_error_deg);
        let off = (plan.commands[0].azimuth_deg - 100.0).abs();
        assert!((off - tilt).abs() < 1e-4, "{:?}", plan.commands[0]);
    }

    /// The wrap nearest the park is chosen; the slew is the slower axis'.
    #[test]
    fn the_wrap_nearest_the_park_is_chosen() {
        let samples = pass(&[(10.0, 0.0), (20.0, 30.0), (30.0, 0.0)]);
        let rotator = Rotator::new([0.0, 450.0], [0.0, 90.0], Some([3.0, 2.0]), Some([400.0, 0.0]), 2.0, 75.0).unwrap();
        let plan = rotator.plan(&samples, 30.0, rotator.park);
        assert_eq!(plan.wrap_deg, 360.0);
        assert!((plan.slew_s - 30.0 / 3.0).abs() < 1e-12);
        assert_eq!(plan.slew_start, Instant::from_unix_nanos(-10_000_000_000));
    }

    #[test]
    fn the_angle_between_directions_is_exact_when_small() {
        assert!((angle_between_deg([10.0, 30.0], [10.0, 30.0 + 1e-10]) - 1e-10).abs() < 1e-13);
        assert!((angle_between_deg([10.0, 30.0], [190.0, 150.0])).abs() < 1e-12);
    }
}
