//! UTC instants, Julian dates and Greenwich mean sidereal time.
//!
//! An [`Instant`] counts nanoseconds since 1970-01-01T00:00:00Z on the UTC time
//! scale without leap seconds (POSIX time), which is the scale TLE epochs are
//! written in. Differences between instants are therefore exact to the
//! nanosecond, which keeps minutes-since-epoch exact far below the 1 µs that a
//! 1 cm position tolerance on a LEO needs.
//!
//! UTC's leap seconds are not counted, as in POSIX time: a 60th second is
//! accepted only where one happened (23:59:60 UTC on a day in
//! [`TAI_MINUS_UTC`]), and `23:59:60.f` is the same instant as the next day's
//! `00:00:00.f`, as chrono and POSIX count it. So differences across a leap
//! second come out one second short, and the leap second itself shares its
//! instants with the second after it.
//!
//! TAI and TT follow from UTC through the whole leap-second table
//! ([`TAI_MINUS_UTC`], [`tt_minus_utc_s`]); [`Instant::tt_julian_centuries`] is the
//! time argument of the Sun and Moon series, which take TDB as TT.
//!
//! Sidereal time follows the IAU-82 expression that SGP4 itself uses (Vallado,
//! *Fundamentals of Astrodynamics and Applications*, 4th ed., Eq. 3-47,
//! `gstime`), at UT1: [`Instant::gmst_ut1_rad`] takes UT1 − UTC (from
//! [`crate::eop`]), [`Instant::gmst_rad`] UT1 = UTC, which leaves up to 0.9 s
//! of Earth rotation (0.0038°, about 420 m on the equator).

use std::fmt;
use std::str::FromStr;

use chrono::{DateTime, Datelike, NaiveDate, NaiveDateTime, SecondsFormat, Timelike, Utc};

const NANOS_PER_SECOND: i64 = 1_000_000_000;
const NANOS_PER_DAY: i64 = 86_400 * NANOS_PER_SECOND;
/// Julian date of the Unix epoch, 1970-01-01T00:00:00Z.
const JD_UNIX_EPOCH: f64 = 2_440_587.5;

/// TAI − UTC in whole seconds from the first day (0h UTC) of each month listed:
/// `(year, month, seconds)`, from 1972-01-01, when UTC began to step by whole
/// leap seconds, to the last leap second, inserted at the end of 2016-12-31.
/// Every entry after the first follows a leap second at 23:59:60 UTC on the last
/// day of the month before.
///
/// Source: IERS Bulletin C (Earth Orientation Center of IERS, Paris Observatory),
/// complete as of Bulletin C 67 (8 January 2024), which keeps TAI − UTC = 37 s
/// "from 2017 January 1, 0h UTC, until further notice". A new bulletin that
/// announces a leap second adds one entry here.
pub const TAI_MINUS_UTC: [(i32, u32, i32); 28] = [
    (1972, 1, 10),
    (1972, 7, 11),
    (1973, 1, 12),
    (1974, 1, 13),
    (1975, 1, 14),
    (1976, 1, 15),
    (1977, 1, 16),
    (1978, 1, 17),
    (1979, 1, 18),
    (1980, 1, 19),
    (1981, 7, 20),
    (1982, 7, 21),
    (1983, 7, 22),
    (1985, 7, 23),
    (1988, 1, 24),
    (1990, 1, 25),
    (1991, 1, 26),
    (1992, 7, 27),
    (1993, 7, 28),
    (1994, 7, 29),
    (1996, 1, 30),
    (1997, 7, 31),
    (1999, 1, 32),
    (2006, 1, 33),
    (2009, 1, 34),
    (2012, 7, 35),
    (2015, 7, 36),
    (2017, 1, 37),
];

/// TAI − UTC at `time`, seconds, from [`TAI_MINUS_UTC`]: 37 from 2017 on.
///
/// Before 1972 UTC ran at offset rates and fractional steps; this gives the
/// 1972 value, 10 s, there (the true offset fell from 9.9 s at the end of 1971
/// to 1.4 s in 1961). A leap second's own instants (see the module
/// documentation) get the value after it.
///
/// # Example
/// ```
/// use satrack::time::{Instant, tai_minus_utc_s};
/// let t = Instant::parse_rfc3339("2009-11-24T00:00:00Z")?;
/// assert_eq!(tai_minus_utc_s(t), 34);
/// # Ok::<(), satrack::time::TimeError>(())
/// ```
pub fn tai_minus_utc_s(time: Instant) -> i32 {
    let date = time.to_datetime();
    let month = (date.year(), date.month());
    TAI_MINUS_UTC.iter().rev().find(|&&(y, m, _)| month >= (y, m)).map_or(TAI_MINUS_UTC[0].2, |&(_, _, s)| s)
}

/// TT − TAI, seconds: the fixed offset by which Terrestrial Time continues
/// Ephemeris Time (IAU 1991 Resolution A4).
pub const TT_MINUS_TAI_S: f64 = 32.184;

/// TT − UTC at `time`, seconds: [`tai_minus_utc_s`] + [`TT_MINUS_TAI_S`], so
/// 69.184 from 2017 on (and 42.184 before 1972, see [`tai_minus_utc_s`]).
///
/// TDB differs from TT by at most 1.7 ms, periodically; the Sun and Moon series
/// take TT for TDB, which moves the Moon by under 0.001″.
///
/// # Example
/// ```
/// use satrack::time::{Instant, tt_minus_utc_s};
/// let t = Instant::parse_rfc3339("2024-03-20T03:06:00Z")?;
/// assert_eq!(tt_minus_utc_s(t), 69.184);
/// # Ok::<(), satrack::time::TimeError>(())
/// ```
pub fn tt_minus_utc_s(time: Instant) -> f64 {
    f64::from(tai_minus_utc_s(time)) + TT_MINUS_TAI_S
}

/// Whether a UTC day ended with a leap second (a 23:59:60 happened on it).
pub fn ends_with_leap_second(date: NaiveDate) -> bool {
    let Some(next) = date.succ_opt() else { return false };
    next.day() == 1 && TAI_MINUS_UTC[1..].iter().any(|&(y, m, _)| (next.year(), next.month()) == (y, m))
}

/// Whether a date-time, in UTC, is valid as to leap seconds: chrono accepts a 60th
/// second at any minute of any day (it stores it as second 59 with a nanosecond
/// count of a second or more), but only 23:59:60 of [`ends_with_leap_second`] days
/// ever happened.
pub fn leap_second_exists(utc: &NaiveDateTime) -> bool {
    utc.nanosecond() < 1_000_000_000
        || ((utc.hour(), utc.minute(), utc.second()) == (23, 59, 59) && ends_with_leap_second(utc.date()))
}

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
    /// A 60th second where UTC had none.
    #[error(
        "timestamp {found:?} has a 60th second, which UTC had only at 23:59:60 on days that ended with a leap \
         second (the last: 2016-12-31)"
    )]
    NoLeapSecond {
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
    /// The last instant there is: 2262-04-11T23:47:16.854775807Z, `i64::MAX`
    /// nanoseconds after 1970.
    pub const MAX: Instant = Instant { unix_nanos: i64::MAX };

    /// The instant `unix_nanos` nanoseconds after 1970-01-01T00:00:00Z.
    pub const fn from_unix_nanos(unix_nanos: i64) -> Self {
        Self { unix_nanos }
    }

    /// Nanoseconds since 1970-01-01T00:00:00Z.
    pub const fn unix_nanos(self) -> i64 {
        self.unix_nanos
    }

    /// Parses an RFC 3339 timestamp; any offset is converted to UTC. A 60th
    /// second must be a real leap second (23:59:60 UTC at the end of a day in
    /// [`TAI_MINUS_UTC`]) and is the same instant as the next day's first second.
    ///
    /// # Errors
    /// [`TimeError`] when the text is not RFC 3339, has a 60th second where UTC had
    /// none, or lies outside 1677–2262.
    ///
    /// # Example
    /// ```
    /// let t = satrack::time::Instant::parse_rfc3339("2009-11-24T00:00:00Z")?;
    /// assert_eq!(t.to_string(), "2009-11-24T00:00:00.000Z");
    /// # Ok::<(), satrack::time::TimeError>(())
    /// ```
    pub fn parse_rfc3339(text: &str) -> Result<Self, TimeError> {
        let parsed = DateTime::parse_from_rfc3339(text).map_err(|_| TimeError::NotRfc3339 { found: shorten(text) })?;
        if !leap_second_exists(&parsed.naive_utc()) {
            return Err(TimeError::NoLeapSecond { found: shorten(text) });
        }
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

    /// This instant rounded to the nearest 0.1 ms: the instant
    /// [`Instant::to_rfc3339_tenth_millis`] prints, so that what is computed at
    /// it is what a client gets by asking for the printed time.
    pub fn rounded_to_tenth_millis(self) -> Self {
        Self::from_unix_nanos(self.unix_nanos.saturating_add(TENTH_MS / 2).div_euclid(TENTH_MS) * TENTH_MS)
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
        let datetime = DateTime::from_timestamp_nanos(self.rounded_to_tenth_millis().unix_nanos);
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

    /// Greenwich mean sidereal time in radians, [0, 2π), by IAU-82 with UT1 = UTC
    /// ([`Instant::gmst_ut1_rad`] with 0).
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
        self.gmst_ut1_rad(0.0)
    }

    /// [`Instant::gmst_rad`] at UT1 = this UTC instant + `ut1_minus_utc_s`
    /// (|UT1 − UTC| < 1 s), the sidereal angle of an Earth orientation series.
    #[inline]
    pub fn gmst_ut1_rad(self, ut1_minus_utc_s: f64) -> f64 {
        let days = self.unix_nanos.div_euclid(NANOS_PER_DAY);
        let rest = self.unix_nanos.rem_euclid(NANOS_PER_DAY);
        // Days since J2000 = (days − 10957) − 0.5 + rest/day; split to keep precision.
        let whole_days_since_j2000 = (days - 10_957) as f64;
        let day_fraction = (rest as f64 + ut1_minus_utc_s * NANOS_PER_SECOND as f64) / NANOS_PER_DAY as f64 - 0.5;
        let t = (whole_days_since_j2000 + day_fraction) / 36_525.0;
        let seconds_of_day = 86_400.0 * day_fraction; // the 876600 h · T term, mod 1 day
        let theta_s = 67_310.548_41 + seconds_of_day + t * (8_640_184.812_866 + t * (0.093_104 - t * 6.2e-6));
        // Reduce in sidereal seconds with floor (`%` would call the much slower fmod).
        let theta_s = theta_s - 86_400.0 * libm::floor(theta_s / 86_400.0);
        let theta = theta_s * (std::f64::consts::TAU / 86_400.0);
        if theta >= std::f64::consts::TAU { 0.0 } else { theta }
    }

    /// TT seconds since J2000.0 (2000-01-01T12:00:00 TT), from this UTC instant
    /// through [`tt_minus_utc_s`].
    ///
    /// # Example
    /// ```
    /// use satrack::time::Instant;
    /// // J2000.0 itself is 64.184 s before noon UTC (TAI − UTC was 32 s then).
    /// let t = Instant::parse_rfc3339("2000-01-01T11:58:55.816Z")?;
    /// assert!(t.tt_seconds_since_j2000().abs() < 1e-9);
    /// # Ok::<(), satrack::time::TimeError>(())
    /// ```
    pub fn tt_seconds_since_j2000(self) -> f64 {
        // 2000-01-01T12:00:00 as a POSIX count. The integer difference is exact; the
        // offset is added after it so that the seconds keep f64's full precision.
        const J2000_UNIX_S: i64 = 946_728_000;
        let since = self.seconds_since(Instant::from_unix_nanos(J2000_UNIX_S * NANOS_PER_SECOND));
        since + tt_minus_utc_s(self)
    }

    /// TT Julian centuries (36525 days) since J2000.0, the `T` of Meeus'
    /// *Astronomical Algorithms* (Eq. 22.1) and of the IAU series.
    ///
    /// # Example
    /// ```
    /// use satrack::time::Instant;
    /// // Meeus' Example 22.a: 1987-04-10 0h TD is T = −0.127296372348; TD − UT
    /// // was 55.184 s then (23 leap seconds + 32.184 s).
    /// let t = Instant::parse_rfc3339("1987-04-09T23:59:04.816Z")?;
    /// assert!((t.tt_julian_centuries() - -0.127_296_372_348).abs() < 1e-12);
    /// # Ok::<(), satrack::time::TimeError>(())
    /// ```
    pub fn tt_julian_centuries(self) -> f64 {
        self.tt_seconds_since_j2000() / (36_525.0 * 86_400.0)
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
    #[error("{} samples requested; the limit is {max}", sample_count_text(*count))]
    TooManySamples {
        /// Samples the grid would have (infinite for a step too small for
        /// the count to be a number).
        count: f64,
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
    // A stop within 1 ns of a grid point counts as on the grid (within half
    // a step, for a step under 2 ns: a grid of no length is one sample).
    let intervals = ((span_ns + step_ns.min(2.0) / 2.0) / step_ns).floor();
    if intervals + 1.0 > max_samples as f64 {
        return Err(GridError::TooManySamples { count: intervals + 1.0, max: max_samples });
    }
    Ok((0..=intervals as u64)
        .map(|k| Instant::from_unix_nanos(start.unix_nanos + (k as f64 * step_ns).round() as i64))
        .collect())
}

/// A number of samples as an error gives it: whole up to 10^15, past that
/// as a power of ten.
fn sample_count_text(count: f64) -> String {
    match count {
        c if c < 1e15 => format!("{c:.0}"),
        c if c.is_finite() => format!("about {c:.1e}"),
        _ => "more than 1e308".to_owned(),
    }
}

/// 0.1 ms in nanoseconds: the resolution pass times are solved to and printed at.
const TENTH_MS: i64 = 100_000;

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
    if text.chars().nth(MAX).is_none() {
        text.to_owned()
    } else {
        let head: String = text.chars().take(MAX).collect();
        format!("{head}… ({} bytes)", text.len())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A step too small for the count of its samples to be a number, and a
    /// grid of no length, which is one sample whatever its step.
    #[test]
    fn grids_of_tiny_steps_say_how_many_samples_and_one_of_no_length_is_one() {
        let start = Instant::parse_rfc3339("2023-07-05T00:00:00Z").unwrap();
        let day = start.checked_add_seconds(86_400.0).unwrap();
        assert_eq!(time_grid(start, start, 5e-324, 100).unwrap(), vec![start]);
        assert_eq!(time_grid(start, start, 1e-12, 100).unwrap(), vec![start]);
        let message = |step_s: f64| time_grid(start, day, step_s, 100_000).unwrap_err().to_string();
        assert_eq!(message(5e-324), "more than 1e308 samples requested; the limit is 100000");
        assert_eq!(message(1e-300), "about 8.6e304 samples requested; the limit is 100000");
        assert_eq!(message(0.5), "172801 samples requested; the limit is 100000");
    }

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
    fn a_60th_second_only_where_a_leap_second_was() {
        let leap = Instant::parse_rfc3339("2016-12-31T23:59:60.5Z").unwrap();
        assert_eq!(leap, Instant::parse_rfc3339("2017-01-01T00:00:00.5Z").unwrap());
        // The same second, written with an offset.
        assert_eq!(Instant::parse_rfc3339("2016-12-31T20:59:60.5-03:00").unwrap(), leap);
        assert!(Instant::parse_rfc3339("1972-06-30T23:59:60Z").is_ok());
        assert!(Instant::parse_rfc3339("2015-06-30T23:59:60Z").is_ok());
        for text in [
            "2009-11-24T23:59:60Z",
            "2016-12-31T12:34:60Z",
            "2016-12-30T23:59:60Z",
            "2017-06-30T23:59:60Z",
            "1971-12-31T23:59:60Z",
            "2016-12-31T23:59:60+01:00",
        ] {
            let error = Instant::parse_rfc3339(text).unwrap_err();
            assert!(matches!(error, TimeError::NoLeapSecond { .. }), "{text}: {error}");
        }
    }

    #[test]
    fn tai_minus_utc_steps_after_each_leap_second() {
        let at = |text: &str| tai_minus_utc_s(Instant::parse_rfc3339(text).unwrap());
        assert_eq!(at("1960-01-01T00:00:00Z"), 10);
        assert_eq!(at("1972-06-30T23:59:59.999Z"), 10);
        assert_eq!(at("1972-07-01T00:00:00Z"), 11);
        assert_eq!(at("2016-12-31T23:59:59Z"), 36);
        assert_eq!(at("2016-12-31T23:59:60Z"), 37);
        assert_eq!(at("2025-01-01T00:00:00Z"), 37);
        // One leap second per entry, so the count rises by one each time.
        for pair in TAI_MINUS_UTC.windows(2) {
            assert_eq!(pair[1].2, pair[0].2 + 1, "{pair:?}");
            assert!((pair[1].0, pair[1].1) > (pair[0].0, pair[0].1), "{pair:?}");
            assert!([1, 7].contains(&pair[1].1), "leap seconds so far all ended June or December: {pair:?}");
        }
        let leap_days = (1960..2030)
            .flat_map(|year| (1..=366).filter_map(move |day| NaiveDate::from_yo_opt(year, day)))
            .filter(|&date| ends_with_leap_second(date))
            .count();
        assert_eq!(leap_days, 27);
    }

    #[test]
    fn year_and_day_of_a_tle_epoch() {
        let t = Instant::parse_rfc3339("2009-11-10T12:00:00Z").unwrap();
        assert_eq!(t.year_and_day(), (2009, 314.5));
    }
}
