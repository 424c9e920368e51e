//! A station's live track as a stream of events: a sample at every tick,
//! AOS and LOS, and the radio's retune commands, in time order.
//!
//! Ticks fall at start + k / rate, above the horizon or below it. The passes
//! of the stream's window are found first (with the station's horizon), and
//! for each the rotator's commands (at AOS, at every tick inside the pass,
//! and at LOS, so that the rotator's modes and wraps are those of a track at
//! the stream's ticks) and the retune commands. The events are then made one
//! at a time, each propagated as it is asked for, so a stream of any length
//! takes the memory of its passes' plans alone. At one time, AOS comes first,
//! then the retune commands, the tick, and LOS.

use crate::doppler::Link;
use crate::frames::{LookAngles, Site};
use crate::passes::{Command, Pass, Pointing, Refraction, RetuneCommand, Rotator, RotatorPlan, retune};
use crate::propagate::{OwnedSampler, PropagationError, Propagator};
use crate::time::Instant;

/// The least and greatest tick rates, Hz.
pub const RATE_RANGE_HZ: std::ops::RangeInclusive<f64> = 0.1..=20.0;

/// The longest stream, seconds: a day.
pub const MAX_STREAM_S: f64 = 86_400.0;

/// The `k`th tick's time from `start` at `rate_hz`: to the nanosecond, from
/// its index, so that no rounding accumulates.
pub fn tick_time(start: Instant, rate_hz: f64, k: u64) -> Instant {
    Instant::from_unix_nanos(start.unix_nanos().saturating_add((k as f64 * 1e9 / rate_hz).round() as i64))
}

/// The ticks from `start` to `stop` at `rate_hz`, both included when a tick
/// falls on `stop`.
pub fn tick_count(start: Instant, stop: Instant, rate_hz: f64) -> u64 {
    let span_s = stop.seconds_since(start).max(0.0);
    // A tick within a nanosecond of the end is at it.
    (span_s * rate_hz + 1e-9 * rate_hz).floor() as u64 + 1
}

/// The times of a pass's rotator commands in a stream from `start` at
/// `rate_hz`: AOS, every tick strictly inside the pass, and LOS.
pub fn pass_times(pass: &Pass, start: Instant, rate_hz: f64) -> Vec<Instant> {
    let (first, last) = inside_ticks(pass, start, rate_hz);
    let mut times = Vec::with_capacity((last.saturating_sub(first) + 2) as usize);
    times.push(pass.aos);
    times.extend((first..last).map(|k| tick_time(start, rate_hz, k)).filter(|&t| t > pass.aos && t < pass.los));
    if pass.los > pass.aos {
        times.push(pass.los);
    }
    times
}

/// How many times [`pass_times`] gives, without making them.
pub fn pass_time_count(pass: &Pass, start: Instant, rate_hz: f64) -> u64 {
    let (first, last) = inside_ticks(pass, start, rate_hz);
    last.saturating_sub(first) + 2
}

/// The ticks around a pass: [first, last) covers every tick inside it.
fn inside_ticks(pass: &Pass, start: Instant, rate_hz: f64) -> (u64, u64) {
    let index = |t: Instant| (t.seconds_since(start).max(0.0) * rate_hz).max(0.0);
    (index(pass.aos).floor() as u64, index(pass.los).ceil() as u64 + 1)
}

/// One pass of a stream, with what its events carry.
#[derive(Debug, Clone)]
pub struct StreamPass {
    /// The pass.
    pub pass: Pass,
    /// With a rotator: the times of its commands ([`pass_times`]) and the plan.
    pub rotator: Option<(Vec<Instant>, RotatorPlan)>,
    /// The retune commands.
    pub retune: Vec<RetuneCommand>,
}

/// What a station needs to follow a stream.
#[derive(Debug, Clone, Copy)]
pub struct Station<'a> {
    /// Where it is.
    pub site: &'a Site,
    /// How its elevations are bent.
    pub refraction: Refraction,
    /// Its rotator.
    pub rotator: Option<&'a Rotator>,
    /// Its radio links.
    pub links: &'a [Link],
    /// Their retune step, Hz.
    pub retune_hz: Option<f64>,
}

/// The passes `passes` (in time order) of a stream from `start` at
/// `rate_hz`, each with its rotator plan (the first from park, each next from
/// where the previous left the rotator) and its retune commands.
///
/// # Errors
/// A [`PropagationError`] met while sampling.
pub fn stream_passes(
    propagator: &Propagator,
    station: &Station<'_>,
    passes: Vec<Pass>,
    start: Instant,
    rate_hz: f64,
) -> Result<Vec<StreamPass>, PropagationError> {
    let mut walk = station.rotator.map(Rotator::walk);
    let mut sampler = propagator.sampler();
    passes
        .into_iter()
        .map(|pass| {
            let rotator = match walk.as_mut() {
                Some(walk) => {
                    let times = pass_times(&pass, start, rate_hz);
                    let pointing = times
                        .iter()
                        .map(|&time| {
                            let state = sampler.at(time)?;
                            let (r, v) =
                                station.site.rotation(time).teme_to_ecef(&state.position_km, &state.velocity_km_s);
                            Ok(Pointing::seen(time, &station.site.look_angles(&r, &v), station.refraction))
                        })
                        .collect::<Result<Vec<_>, PropagationError>>()?;
                    let plan = walk.plan(&pointing, pass.max_elevation_deg);
                    Some((times, plan))
                }
                None => None,
            };
            let retune = match station.retune_hz {
                Some(step) if !station.links.is_empty() => {
                    retune(propagator, station.site, pass.aos, pass.los, station.links, step)?
                }
                _ => Vec::new(),
            };
            Ok(StreamPass { pass, rotator, retune })
        })
        .collect()
}

/// What an event is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventKind {
    /// A tick.
    Tick,
    /// A pass's AOS.
    Aos,
    /// A pass's LOS.
    Los,
}

/// A sample of the stream: at a tick, AOS or LOS.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StreamSample {
    /// Which.
    pub kind: EventKind,
    /// Its time.
    pub time: Instant,
    /// What the station sees (geometric elevation).
    pub look: LookAngles,
    /// The elevation with the station's refraction, degrees.
    pub elevation_deg: f64,
    /// Inside a pass: its index in [`Events::passes`].
    pub pass: Option<usize>,
    /// Inside a pass, with a rotator: its command.
    pub command: Option<Command>,
}

/// One event of a stream.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StreamEvent {
    /// A sample.
    Sample(StreamSample),
    /// A retune command.
    Retune(RetuneCommand),
}

/// The events of a stream, in time order: an iterator that propagates each
/// as it is asked for.
pub struct Events {
    sampler: OwnedSampler,
    site: Site,
    refraction: Refraction,
    start: Instant,
    stop: Instant,
    rate_hz: f64,
    ticks: u64,
    next_tick: u64,
    passes: Vec<StreamPass>,
    /// The pass under way or next, and where its events are.
    pass: usize,
    started: bool,
    next_retune: usize,
    failed: bool,
}

impl Events {
    /// The events of a stream from `start` to `stop` at `rate_hz` over `site`,
    /// with the passes `passes` ([`stream_passes`]), sampled by `sampler`.
    pub fn new(
        sampler: OwnedSampler,
        site: Site,
        refraction: Refraction,
        (start, stop): (Instant, Instant),
        rate_hz: f64,
        passes: Vec<StreamPass>,
    ) -> Self {
        Self {
            sampler,
            site,
            refraction,
            start,
            stop,
            rate_hz,
            ticks: tick_count(start, stop, rate_hz),
            next_tick: 0,
            passes,
            pass: 0,
            started: false,
            next_retune: 0,
            failed: false,
        }
    }

    /// The time of the next tick, if any is left.
    pub fn next_tick_time(&self) -> Option<Instant> {
        (self.next_tick < self.ticks).then(|| tick_time(self.start, self.rate_hz, self.next_tick))
    }

    /// The time of the next event, if any is left.
    pub fn next_time(&self) -> Option<Instant> {
        self.next_kind().map(|(time, _)| time)
    }

    /// The next event's time and which it is: 0 AOS, 1 retune, 2 tick, 3 LOS.
    fn next_kind(&self) -> Option<(Instant, u8)> {
        let mut best: Option<(Instant, u8)> = self.next_tick_time().map(|t| (t, 2));
        let mut consider = |candidate: (Instant, u8)| {
            if best.is_none_or(|b| candidate < b) {
                best = Some(candidate);
            }
        };
        if let Some(current) = self.passes.get(self.pass) {
            if !self.started {
                consider((current.pass.aos, 0));
            } else {
                if let Some(command) = current.retune.get(self.next_retune) {
                    consider((command.time, 1));
                }
                consider((current.pass.los, 3));
            }
        }
        best
    }

    fn sample(&mut self, kind: EventKind, time: Instant) -> Result<StreamSample, PropagationError> {
        let state = self.sampler.at(time)?;
        let (r, v) = self.site.rotation(time).teme_to_ecef(&state.position_km, &state.velocity_km_s);
        let look = self.site.look_angles(&r, &v);
        let inside = self.passes.get(self.pass).filter(|p| self.started && time >= p.pass.aos && time <= p.pass.los);
        let command = match self.passes.get(self.pass) {
            Some(StreamPass { pass, rotator: Some((times, plan)), .. })
                if self.started && time >= pass.aos && time <= pass.los =>
            {
                let index = times.partition_point(|&t| t < time).min(plan.commands.len() - 1);
                Some(plan.commands[index])
            }
            _ => None,
        };
        Ok(StreamSample {
            kind,
            time,
            look,
            elevation_deg: self.refraction.apparent_deg(look.elevation_deg),
            pass: inside.map(|_| self.pass),
            command,
        })
    }

    /// The passes of the stream.
    pub fn passes(&self) -> &[StreamPass] {
        &self.passes
    }

    /// Whether an event failed, which ended the stream early.
    pub fn failed(&self) -> bool {
        self.failed
    }

    /// The stream's end.
    pub fn stop(&self) -> Instant {
        self.stop
    }
}

impl Iterator for Events {
    type Item = Result<StreamEvent, PropagationError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.failed {
            return None;
        }
        let (time, which) = self.next_kind()?;
        let event = match which {
            0 => {
                self.started = true;
                self.next_retune = 0;
                self.sample(EventKind::Aos, time).map(StreamEvent::Sample)
            }
            1 => {
                let command = self.passes[self.pass].retune[self.next_retune];
                self.next_retune += 1;
                Ok(StreamEvent::Retune(command))
            }
            2 => {
                self.next_tick += 1;
                self.sample(EventKind::Tick, time).map(StreamEvent::Sample)
            }
            _ => {
                let sample = self.sample(EventKind::Los, time).map(StreamEvent::Sample);
                self.pass += 1;
                self.started = false;
                sample
            }
        };
        self.failed = event.is_err();
        Some(event)
    }
}
