//! Times on a request: RFC 3339 fields, spans and search windows.

use crate::api::http::problem::{ApiError, InputError};
use crate::light::sky::CHECKED_YEARS;
use crate::time::Instant;

/// The default length of a window or a track, seconds: a day.
pub(crate) fn default_duration() -> f64 {
    86_400.0
}

/// An optional RFC 3339 time field (the element set's epoch stands in for an
/// absent one once it is known).
///
/// # Errors
/// 422 at `pointer`.
pub fn optional_time(text: Option<&str>, pointer: &str) -> Result<Option<Instant>, ApiError> {
    text.map(|t| parse_time(t, pointer)).transpose()
}

/// `duration_s` after `start`.
///
/// # Errors
/// 422 at `/duration_s` when the end lies past the last representable time.
pub fn stop_after(start: Instant, duration_s: f64) -> Result<Instant, ApiError> {
    start.checked_add_seconds(duration_s).ok_or_else(|| {
        ApiError::invalid(InputError::at(
            "/duration_s",
            format!(
                "{start} + {duration_s} s lies past {}, the last time this service represents (nanoseconds \
                 since 1970 in 64 bits)",
                Instant::MAX
            ),
        ))
    })
}

/// A search window, `start` and `duration_s`, checked against its limit in days.
#[derive(Debug, Clone, Copy)]
pub struct Window {
    start: Option<Instant>,
    duration_s: f64,
}

impl Window {
    /// Checks the length against `max_days`, then parses `start` (at `/start`).
    ///
    /// # Errors
    /// 422 at `/duration_s` or `/start`.
    pub fn check(start: Option<&str>, duration_s: f64, max_days: u64) -> Result<Self, ApiError> {
        Self::check_length(duration_s, max_days)?;
        Ok(Self { start: optional_time(start, "/start")?, duration_s })
    }

    /// As [`Window::check`] for a window whose start is required: its start and stop.
    ///
    /// # Errors
    /// 422 at `/duration_s` or `/start`.
    pub fn check_from(start: &str, duration_s: f64, max_days: u64) -> Result<(Instant, Instant), ApiError> {
        Self::check_length(duration_s, max_days)?;
        let start = parse_time(start, "/start")?;
        Ok((start, stop_after(start, duration_s)?))
    }

    fn check_length(duration_s: f64, max_days: u64) -> Result<(), ApiError> {
        let max_s = max_days as f64 * 86_400.0;
        if (0.0..=max_s).contains(&duration_s) {
            return Ok(());
        }
        Err(ApiError::invalid(InputError::at(
            "/duration_s",
            format!("must be in [0, {max_s}] s ({max_days} days), found {duration_s}"),
        )))
    }

    /// The window's start and stop; `epoch` is the start when the request gave none.
    ///
    /// # Errors
    /// As [`stop_after`].
    pub fn bounds(&self, epoch: Instant) -> Result<(Instant, Instant), ApiError> {
        let start = self.start.unwrap_or(epoch);
        Ok((start, stop_after(start, self.duration_s)?))
    }

    /// The window's length, seconds.
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }
}

/// A time inside a pass as the answer writes it: as the pass's own times
/// (four decimals of a second) when it is on their 0.1 ms grid, so that AOS
/// and LOS read the same wherever they appear; else all the digits it needs.
pub fn pass_time(time: Instant) -> String {
    if time == time.rounded_to_tenth_millis() { time.to_rfc3339_tenth_millis() } else { time.to_string() }
}

/// Parses an RFC 3339 time field.
///
/// # Errors
/// 422 at `pointer`.
pub fn parse_time(text: &str, pointer: &str) -> Result<Instant, ApiError> {
    Instant::parse_rfc3339(text).map_err(|e| ApiError::invalid(InputError::at(pointer, e.to_string())))
}

/// An RFC 3339 time for the Sun and the Moon alone: with no element set to
/// bound it, it must lie in the years the series are checked over.
///
/// # Errors
/// 422 at `pointer`.
pub fn sky_time(text: &str, pointer: &str) -> Result<Instant, ApiError> {
    let time = parse_time(text, pointer)?;
    let (year, _) = time.year_and_day();
    if !CHECKED_YEARS.contains(&year) {
        return Err(ApiError::invalid(InputError::at(
            pointer,
            format!(
                "must lie in the years {}-{} (the span the Sun and Moon series are checked over), found {year}",
                CHECKED_YEARS.start(),
                CHECKED_YEARS.end()
            ),
        )));
    }
    Ok(time)
}
