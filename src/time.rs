//! UTC instants, Julian dates and Greenwich mean sidereal time.
//!
//! An [`Instant`] counts nanoseconds since 1970-01-01T00:00:00Z on the UTC time
//! scale without leap seconds (POSIX time), which is the scale TLE epochs are
//! written in. Differences between instants are therefore exact to the
//! nanosecond, which keeps minutes-since-epoch exact far below the 1 µs that a
//! 1 cm position tolerance on a LEO needs.
//!
//! Sidereal time follows the IAU-82 expression that SGP4 itself uses (Vallado,
//! *Fundamentals of Astrodynamics and Applications*, 4th ed., Eq. 3-47,
//! `gstime`), evaluated with UT1 = UTC. |UT1 − UTC| is kept below 0.9 s by leap
//! seconds, so this leaves at most 0.9 s × 7.29e-5 rad/s ≈ 0.0038° of Earth
//! rotation, about 420 m on the equator; clients that need better apply UT1 − UTC
//! themselves.

use std::fmt;
use std::str::FromStr;

use chrono::{DateTime, Datelike, NaiveDateTime, SecondsFormat, Timelike, Utc};

const NANOS_PER_SECOND: i64 = 1_000_000_000;
const NANOS_PER_DAY: i64 = 86_400 * NANOS_PER_SECOND;
/// Julian date of the Unix epoch, 1970-01-01T00:00:00Z.
const JD_UNIX_EPOCH: f64 = 2_440_587.5;

/// A UTC instant with nanosecond resolution (leap seconds not counted).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Instant {
    unix_nanos: i64,
}

/// An instant that could not be read or represented.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TimeError {
    /// The text is not an RFC 3339 timestamp.
    #[error("expected an RFC 3339 UTC timestamp such as 2009-11-24T00:00:00Z, found {found:?}")]
    NotRfc3339 {
        /// The offending text, shortened.
        found: String,
    },
    /// The instant lies outside the years 1677–2262 that nanosecond counts cover.
    #[error("timestamp {found:?} is outside the supported range (years 1677-2262)")]
    OutOfRange {
        /// The offending text, shortened.
        found: String,
    },
}

impl Instant {
    /// The instant `unix_nanos` nanoseconds after 1970-01-01T00:00:00Z.
    pub const fn from_unix_nanos(unix_nanos: i64) -> Self {
        Self { unix_nanos }
    }

    /// Nanoseconds since 1970-01-01T00:00:00Z.
    pub const fn unix_nanos(self) -> i64 {
        self.unix_nanos
    }

    /// Parses an RFC 3339 timestamp; any offset is converted to UTC.
    ///
    /// # Errors
    /// [`TimeError`] when the text is not RFC 3339 or lies outside 1677–2262.
    ///
    /// # Example
    /// ```
    /// let t = satrack::time::Instant::parse_rfc3339("2009-11-24T00:00:00Z")?;
    /// assert_eq!(t.to_string(), "2009-11-24T00:00:00.000Z");
    /// # Ok::<(), satrack::time::TimeError>(())
    /// ```
    pub fn parse_rfc3339(text: &str) -> Result<Self, TimeError> {
        let parsed = DateTime::parse_from_rfc3339(text).map_err(|_| TimeError::NotRfc3339 { found: shorten(text) })?;
        Self::from_datetime(&parsed.naive_utc()).ok_or_else(|| TimeError::OutOfRange { found: shorten(text) })
    }

    /// The instant of a naive UTC date-time, or `None` outside 1677–2262.
    pub fn from_datetime(datetime: &NaiveDateTime) -> Option<Self> {
        datetime.and_utc().timestamp_nanos_opt().map(Self::from_unix_nanos)
    }

    /// This instant as a chrono UTC date-time.
    pub fn to_datetime(self) -> DateTime<Utc> {
        DateTime::from_timestamp_nanos(self.unix_nanos)
    }

    /// The instant `seconds` later, or `None` if that leaves the representable range
    /// or `seconds` is not finite.
    pub fn checked_add_seconds(self, seconds: f64) -> Option<Self> {
        let nanos = seconds * 1e9;
        if !nanos.is_finite() || nanos.abs() > 9.0e18 {
            return None;
        }
        self.unix_nanos.checked_add(nanos.round() as i64).map(Self::from_unix_nanos)
    }

    /// RFC 3339 in UTC rounded to the nearest 0.1 ms, always with four decimals of
    /// a second: the resolution pass times are solved to.
    ///
    /// # Example
    /// ```
    /// let t = satrack::time::Instant::parse_rfc3339("2023-07-05T12:33:21.44295Z")?;
    /// assert_eq!(t.to_rfc3339_tenth_millis(), "2023-07-05T12:33:21.4430Z");
    /// let t = satrack::time::Instant::parse_rfc3339("1969-12-31T23:59:59.99996Z")?;
    /// assert_eq!(t.to_rfc3339_tenth_millis(), "1970-01-01T00:00:00.0000Z");
    /// # Ok::<(), satrack::time::TimeError>(())
    /// ```
    pub fn to_rfc3339_tenth_millis(self) -> String {
        const TENTH_MS: i64 = 100_000;
        let rounded = self.unix_nanos.saturating_add(TENTH_MS / 2).div_euclid(TENTH_MS) * TENTH_MS;
        let datetime = DateTime::from_timestamp_nanos(rounded);
        let tenths = datetime.timestamp_subsec_nanos() / TENTH_MS as u32;
        format!("{}.{tenths:04}Z", datetime.format("%Y-%m-%dT%H:%M:%S"))
    }

    /// Seconds from `earlier` to `self` (negative when `self` is earlier).
    #[inline]
    pub fn seconds_since(self, earlier: Instant) -> f64 {
        // The difference is exact in integers; only the final conversion rounds.
        match self.unix_nanos.checked_sub(earlier.unix_nanos) {
            Some(nanos) => nanos as f64 * 1e-9,
            None => (i128::from(self.unix_nanos) - i128::from(earlier.unix_nanos)) as f64 / 1e9,
        }
    }

    /// The Julian date in two parts, `(whole, fraction)`: `whole` is the Julian date
    /// of the preceding midnight (…​.5) and `fraction` the day fraction in [0, 1).
    pub fn julian_date(self) -> (f64, f64) {
        let days = self.unix_nanos.div_euclid(NANOS_PER_DAY);
        let rest = self.unix_nanos.rem_euclid(NANOS_PER_DAY);
        (JD_UNIX_EPOCH + days as f64, rest as f64 / NANOS_PER_DAY as f64)
    }

    /// Greenwich mean sidereal time in radians, [0, 2π), by IAU-82 with UT1 = UTC.
    ///
    /// Vallado's `gstime`:
    /// θ = 67310.54841 s + (876600 h + 8640184.812866 s) T + 0.093104 s T² − 6.2e-6 s T³,
    /// T in Julian centuries of UT1 from J2000. The 876600 h · T term is exactly the
    /// seconds elapsed since J2000, so it is taken modulo one day from the integer
    /// day count, which keeps the full f64 precision for any date.
    ///
    /// # Example
    /// ```
    /// use satrack::time::Instant;
    /// // Vallado's Example 3-5: 1992-08-20 12:14 UT1 gives GMST = 152.578788°.
    /// let t = Instant::parse_rfc3339("1992-08-20T12:14:00Z")?;
    /// assert!((t.gmst_rad().to_degrees() - 152.578788).abs() < 1e-6);
    /// # Ok::<(), satrack::time::TimeError>(())
    /// ```
    #[inline]
    pub fn gmst_rad(self) -> f64 {
        let days = self.unix_nanos.div_euclid(NANOS_PER_DAY);
        let rest = self.unix_nanos.rem_euclid(NANOS_PER_DAY);
        // Days since J2000 = (days − 10957) − 0.5 + rest/day; split to keep precision.
        let whole_days_since_j2000 = (days - 10_957) as f64;
        let day_fraction = rest as f64 / NANOS_PER_DAY as f64 - 0.5;
        let t = (whole_days_since_j2000 + day_fraction) / 36_525.0;
        let seconds_of_day = 86_400.0 * day_fraction; // the 876600 h · T term, mod 1 day
        let theta_s = 67_310.548_41 + seconds_of_day + t * (8_640_184.812_866 + t * (0.093_104 - t * 6.2e-6));
        // Reduce in sidereal seconds with floor (`%` would call the much slower fmod).
        let theta_s = theta_s - 86_400.0 * libm::floor(theta_s / 86_400.0);
        let theta = theta_s * (std::f64::consts::TAU / 86_400.0);
        if theta >= std::f64::consts::TAU { 0.0 } else { theta }
    }

    /// The calendar year (four digits) and day of year with fraction (1.0 = January 1, 0h).
    pub fn year_and_day(self) -> (i32, f64) {
        let datetime = self.to_datetime();
        let seconds = f64::from(datetime.num_seconds_from_midnight()) + f64::from(datetime.nanosecond()) / 1e9;
        (datetime.year(), f64::from(datetime.ordinal()) + seconds / 86_400.0)
    }
}

/// Why a time grid was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GridError {
    /// The step is zero, negative or not finite.
    #[error("the step must be a positive number of seconds, found {step_s}")]
    BadStep {
        /// The step, s.
        step_s: f64,
    },
    /// The grid ends before it starts.
    #[error("stop {stop} is before start {start}")]
    StopBeforeStart {
        /// Start of the grid.
        start: Instant,
        /// End of the grid.
        stop: Instant,
    },
    /// The grid has more samples than allowed.
    #[error("{count} samples requested; the limit is {max}")]
    TooManySamples {
        /// Samples the grid would have (saturated).
        count: u64,
        /// The limit.
        max: usize,
    },
}

/// The instants start, start + step, … up to and including `stop` when it falls
/// on the grid (docs/conventions.md §2: 2 h at 60 s is 121 samples). Each instant is computed
/// from its index, so no rounding accumulates along the grid.
///
/// # Errors
/// [`GridError`] for a non-positive step, a stop before the start, or more than
/// `max_samples` samples (checked before anything is allocated).
///
/// # Example
/// ```
/// use satrack::time::{time_grid, Instant};
/// let start = Instant::parse_rfc3339("2009-11-24T00:00:00Z")?;
/// let stop = Instant::parse_rfc3339("2009-11-24T02:00:00Z")?;
/// assert_eq!(time_grid(start, stop, 60.0, 100_000)?.len(), 121);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn time_grid(start: Instant, stop: Instant, step_s: f64, max_samples: usize) -> Result<Vec<Instant>, GridError> {
    if !(step_s.is_finite() && step_s > 0.0) {
        return Err(GridError::BadStep { step_s });
    }
    if stop < start {
        return Err(GridError::StopBeforeStart { start, stop });
    }
    let span_ns = (i128::from(stop.unix_nanos) - i128::from(start.unix_nanos)) as f64;
    let step_ns = step_s * 1e9;
    // A stop within 1 ns of a grid point counts as on the grid.
    let intervals = ((span_ns + 1.0) / step_ns).floor();
    if intervals + 1.0 > max_samples as f64 {
        return Err(GridError::TooManySamples {
            count: (intervals + 1.0).min(u64::MAX as f64) as u64,
            max: max_samples,
        });
    }
    Ok((0..=intervals as u64)
        .map(|k| Instant::from_unix_nanos(start.unix_nanos + (k as f64 * step_ns).round() as i64))
        .collect())
}

impl fmt::Display for Instant {
    /// RFC 3339 in UTC with `Z`, milliseconds at least, more digits only when present.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let sub_ms = self.unix_nanos.rem_euclid(1_000_000);
        let format = if sub_ms == 0 {
            SecondsFormat::Millis
        } else if sub_ms % 1_000 == 0 {
            SecondsFormat::Micros
        } else {
            SecondsFormat::Nanos
        };
        f.write_str(&self.to_datetime().to_rfc3339_opts(format, true))
    }
}

impl FromStr for Instant {
    type Err = TimeError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::parse_rfc3339(s)
    }
}

/// Cuts user text to a length that is safe to echo in an error message.
pub(crate) fn shorten(text: &str) -> String {
    const MAX: usize = 40;
    if text.chars().count() <= MAX {
        text.to_owned()
    } else {
        let head: String = text.chars().take(MAX).collect();
        format!("{head}… ({} bytes)", text.len())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn julian_date_of_j2000() {
        let t = Instant::parse_rfc3339("2000-01-01T12:00:00Z").unwrap();
        assert_eq!(t.julian_date(), (2_451_544.5, 0.5));
    }

    #[test]
    fn display_keeps_sub_millisecond_digits_only_when_present() {
        let t = Instant::parse_rfc3339("2023-07-04T06:17:23.5Z").unwrap();
        assert_eq!(t.to_string(), "2023-07-04T06:17:23.500Z");
        let t = Instant::parse_rfc3339("2023-07-04T06:17:23.000250Z").unwrap();
        assert_eq!(t.to_string(), "2023-07-04T06:17:23.000250Z");
    }

    #[test]
    fn offsets_are_converted_to_utc() {
        let t = Instant::parse_rfc3339("2009-11-23T21:00:00-03:00").unwrap();
        assert_eq!(t.to_string(), "2009-11-24T00:00:00.000Z");
    }

    #[test]
    fn year_and_day_of_a_tle_epoch() {
        let t = Instant::parse_rfc3339("2009-11-10T12:00:00Z").unwrap();
        assert_eq!(t.year_and_day(), (2009, 314.5));
    }
}
