//! The Doppler fields of a sample with look angles, and the `frequency_hz`
//! that asks for them; radio links, their tunings and retune commands.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::api::http::problem::{ApiError, InputError};
use crate::api::runtime::compute::Job;
use crate::doppler::{Doppler, Link, Tuning};
use crate::passes::{RetuneCommand, retune_bound, retune_work};
use crate::propagate::Propagator;
use crate::time::Instant;
use crate::work::Work;

/// Working memory per retune command, bytes: the command, and its answer
/// with the time and the link's name as text.
const RETUNE_COMMAND_BYTES: u64 = 256;

/// Admits the retune commands of the passes from AOS to LOS `passes` for
/// `links` at `step_hz`, an orbit of `period_s`: their most possible number
/// ([`retune_bound`]) against the sample limit, then their work and memory.
///
/// # Errors
/// 422 at `/retune_hz` when the commands could be too many, or need too much
/// work or memory; 503 when the memory is held by others now.
pub fn admit_retunes(
    job: &mut Job,
    propagator: &Propagator,
    period_s: f64,
    passes: &[(Instant, Instant)],
    links: &Links,
    step_hz: f64,
) -> Result<(), ApiError> {
    let bounds: Vec<u64> =
        passes.iter().map(|&(aos, los)| retune_bound(&links.links, step_hz, aos, los, period_s)).collect();
    let most = bounds.iter().fold(0u64, |sum, &b| sum.saturating_add(b));
    let max = job.limits().max_samples;
    let fit = "ask for a larger retune_hz, fewer links or a shorter window";
    if most > max {
        return Err(ApiError::invalid(InputError::at(
            "/retune_hz",
            format!(
                "the retune commands of the {} passes found could number {most}; the limit is {max}: {fit}",
                passes.len()
            ),
        )));
    }
    let work: Work = passes
        .iter()
        .zip(&bounds)
        .map(|(&(aos, los), &bound)| retune_work(propagator, aos, los, bound, period_s))
        .sum();
    job.admit(work, most * RETUNE_COMMAND_BYTES, "/retune_hz", fit)
}

/// The most links a request takes.
pub const MAX_LINKS: usize = 16;

/// The longest link name, characters.
pub const MAX_LINK_NAME_CHARS: usize = 64;

/// The least and the greatest `retune_hz`, Hz.
pub const RETUNE_HZ_RANGE: std::ops::RangeInclusive<f64> = 1.0..=1e9;

/// One radio link to the satellite.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"name": "u/v transponder", "downlink_hz": 435.8e6, "uplink_hz": 145.9e6}))]
pub struct LinkDto {
    /// The link's name, 1 to 64 characters, unique in the request: the
    /// `name` of its tunings and retune commands.
    #[schema(min_length = 1, max_length = 64)]
    pub name: String,
    /// What the satellite transmits, Hz in (0, 1e12].
    #[schema(exclusive_minimum = 0.0, maximum = 1e12)]
    pub downlink_hz: f64,
    /// What the satellite is to hear, Hz in (0, 1e12].
    #[serde(default)]
    #[schema(exclusive_minimum = 0.0, maximum = 1e12)]
    pub uplink_hz: Option<f64>,
}

/// What the station tunes one link to at a sample.
#[derive(Debug, Serialize, ToSchema)]
pub struct LinkTuningDto {
    /// The link's `name`.
    pub name: String,
    /// The receiver, f_d·(1 − ṙ/c), Hz: what the downlink is heard at.
    pub downlink_rx_hz: f64,
    /// With the link's `uplink_hz`: the transmitter, f_u / (1 − ṙ/c), Hz, so
    /// that the satellite hears f_u.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub uplink_tx_hz: Option<f64>,
}

impl LinkTuningDto {
    fn new(name: &str, tuning: Tuning) -> Self {
        Self { name: name.to_owned(), downlink_rx_hz: tuning.downlink_rx_hz, uplink_tx_hz: tuning.uplink_tx_hz }
    }
}

/// A request's links, checked: their names, and the links themselves.
#[derive(Debug, Clone, Default)]
pub struct Links {
    /// The names, in the request's order.
    pub names: Vec<String>,
    /// The links.
    pub links: Vec<Link>,
}

impl Links {
    /// Every link's tuning at range rate `range_rate_km_s`.
    pub fn tunings(&self, range_rate_km_s: f64) -> Vec<LinkTuningDto> {
        self.names
            .iter()
            .zip(&self.links)
            .map(|(name, link)| LinkTuningDto::new(name, link.tuning(range_rate_km_s)))
            .collect()
    }

    /// A retune command as the answer gives it.
    pub fn command(&self, command: &RetuneCommand) -> RetuneDto {
        RetuneDto {
            time: crate::api::shared::time::pass_time(command.time),
            name: self.names[command.link].clone(),
            downlink_rx_hz: command.tuning.downlink_rx_hz,
            uplink_tx_hz: command.tuning.uplink_tx_hz,
        }
    }
}

/// One retune command: what a radio controller sends, when.
#[derive(Debug, Serialize, ToSchema)]
pub struct RetuneDto {
    /// When, RFC 3339 to the nanosecond (AOS as the pass gives it), then each time one of the
    /// link's tunings has moved `retune_hz` from the value last commanded
    /// (root-found to 1 ns).
    #[schema(format = DateTime)]
    pub time: String,
    /// The link's `name`.
    pub name: String,
    /// The receiver's frequency then, Hz.
    pub downlink_rx_hz: f64,
    /// With the link's `uplink_hz`: the transmitter's frequency then, Hz.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub uplink_tx_hz: Option<f64>,
}

/// Checks a request's `links`: 1 to [`MAX_LINKS`], names 1 to
/// [`MAX_LINK_NAME_CHARS`] characters and unique, frequencies positive and at
/// most [`MAX_FREQUENCY_HZ`]; not with `frequency_hz`, and seen from an
/// observer (`has_observer`).
///
/// # Errors
/// 422 at the offending field.
pub fn check_links(
    links: Option<&[LinkDto]>,
    frequency_hz: Option<f64>,
    has_observer: bool,
) -> Result<Option<Links>, ApiError> {
    let Some(links) = links else { return Ok(None) };
    if frequency_hz.is_some() {
        return Err(ApiError::invalid(InputError::at(
            "/links",
            "give either frequency_hz (one link) or links, not both",
        )));
    }
    if links.is_empty() || links.len() > MAX_LINKS {
        return Err(ApiError::invalid(InputError::at(
            "/links",
            format!("give 1 to {MAX_LINKS} links, found {}", links.len()),
        )));
    }
    if !has_observer {
        return Err(ApiError::invalid(InputError::at(
            "/links",
            "a link's Doppler is seen from a station: give an observer too",
        )));
    }
    let mut checked = Links::default();
    for (i, link) in links.iter().enumerate() {
        let chars = link.name.chars().count();
        if link.name.trim().is_empty() || chars > MAX_LINK_NAME_CHARS {
            return Err(ApiError::invalid(InputError::at(
                format!("/links/{i}/name"),
                format!("a link's name has 1 to {MAX_LINK_NAME_CHARS} characters, not all blank; found {chars}"),
            )));
        }
        if let Some(first) = checked.names.iter().position(|n| *n == link.name) {
            return Err(ApiError::invalid(InputError::at(
                format!("/links/{i}/name"),
                format!("duplicate link name {:?}: /links/{first}/name has it already", link.name),
            )));
        }
        for (field, value) in [("downlink_hz", Some(link.downlink_hz)), ("uplink_hz", link.uplink_hz)] {
            if let Some(f) = value.filter(|&f| !(f > 0.0 && f <= MAX_FREQUENCY_HZ)) {
                return Err(ApiError::invalid(InputError::at(
                    format!("/links/{i}/{field}"),
                    format!("must be positive and at most {MAX_FREQUENCY_HZ:e} Hz, found {f}"),
                )));
            }
        }
        checked.names.push(link.name.clone());
        checked.links.push(Link { downlink_hz: link.downlink_hz, uplink_hz: link.uplink_hz });
    }
    Ok(Some(checked))
}

/// Checks a request's `retune_hz`: in [`RETUNE_HZ_RANGE`], with `links`.
///
/// # Errors
/// 422 at `/retune_hz`.
pub fn check_retune(retune_hz: Option<f64>, links: Option<&Links>) -> Result<Option<f64>, ApiError> {
    let Some(step) = retune_hz else { return Ok(None) };
    if !RETUNE_HZ_RANGE.contains(&step) {
        return Err(ApiError::invalid(InputError::at(
            "/retune_hz",
            format!("must be in [{}, {:e}] Hz, found {step}", RETUNE_HZ_RANGE.start(), RETUNE_HZ_RANGE.end()),
        )));
    }
    if links.is_none() {
        return Err(ApiError::invalid(InputError::at("/retune_hz", "retune commands are for links: give links too")));
    }
    Ok(Some(step))
}

/// The highest `frequency_hz` accepted, Hz: 1 THz, past every radio and
/// millimetre-wave link (optical links have no use for a Doppler table in Hz).
pub const MAX_FREQUENCY_HZ: f64 = 1e12;

/// Checks a request's `frequency_hz`: positive, at most [`MAX_FREQUENCY_HZ`],
/// and asked with an observer (`has_observer`) to see the Doppler from.
///
/// # Errors
/// 422 at `/frequency_hz`.
pub fn check_frequency(frequency_hz: Option<f64>, has_observer: bool) -> Result<(), ApiError> {
    let Some(f) = frequency_hz else { return Ok(()) };
    // JSON has no NaN or infinity; the bound keeps f·ṙ/c finite all the same.
    if !(f > 0.0 && f <= MAX_FREQUENCY_HZ) {
        return Err(ApiError::invalid(InputError::at(
            "/frequency_hz",
            format!("must be positive and at most {MAX_FREQUENCY_HZ:e} Hz, found {f}"),
        )));
    }
    if !has_observer {
        return Err(ApiError::invalid(InputError::at(
            "/frequency_hz",
            "a Doppler shift is seen from a station: give an observer too",
        )));
    }
    Ok(())
}

/// A sample's Doppler fields, present when the request gave `frequency_hz`.
#[derive(Debug, Default, Serialize, ToSchema)]
pub struct DopplerDto {
    /// With `frequency_hz`: 1 − ṙ/c, the factor the downlink is received with
    /// (above 1 while the satellite approaches, ṙ < 0).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub doppler_factor: Option<f64>,
    /// With `frequency_hz`: −f·ṙ/c, Hz; positive while the satellite approaches.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub doppler_shift_hz: Option<f64>,
    /// With `frequency_hz`: f + doppler_shift_hz, what the station receives of
    /// a downlink transmitted at f, Hz (higher while approaching).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub received_frequency_hz: Option<f64>,
    /// With `frequency_hz`: f / (1 − ṙ/c), what the station transmits so that
    /// the satellite hears f, Hz (lower while approaching).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub uplink_frequency_hz: Option<f64>,
}

impl DopplerDto {
    /// The fields at range rate `range_rate_km_s` for `frequency_hz`; none without one.
    pub fn new(frequency_hz: Option<f64>, range_rate_km_s: f64) -> Self {
        frequency_hz.map_or_else(Self::default, |f| Doppler::new(f, range_rate_km_s).into())
    }
}

impl From<Doppler> for DopplerDto {
    fn from(d: Doppler) -> Self {
        Self {
            doppler_factor: Some(d.factor),
            doppler_shift_hz: Some(d.shift_hz),
            received_frequency_hz: Some(d.received_frequency_hz),
            uplink_frequency_hz: Some(d.uplink_frequency_hz),
        }
    }
}
