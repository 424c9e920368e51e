//! Earth orientation parameters: the IERS series of UT1 − UTC, polar motion
//! and length of day, and their values at any instant.
//!
//! The series compiled in is the IERS Rapid Service/Prediction Center's
//! `finals2000A.all` (Bulletin A), daily from 2 January 1973, measured and then
//! predicted a year ahead, kept as `data/eop/finals2000A.csv` by
//! `data/eop/build.py`. [`EopSeries::parse_finals`] reads a newer IERS file
//! (`finals2000A.all`, `finals2000A.data`, `finals.all`, …) itself.
//!
//! Between the daily values, UT1 − TAI (continuous across leap seconds, which
//! UT1 − UTC is not) and LOD are interpolated by Lagrange's polynomial through
//! four days, two either side, and the pole by cubic Hermite polynomials
//! between two days with rates from those cubics, as Orekit does. Before the series and
//! past it the first or last day's values are held, and the answer says
//! [`EopStatus::Extrapolated`].

use std::sync::OnceLock;

use crate::time::{Instant, tai_minus_utc_s};

/// Radians per arcsecond.
const RAD_PER_ARCSEC: f64 = std::f64::consts::PI / 648_000.0;

/// The Unix epoch's Modified Julian Date.
const UNIX_EPOCH_MJD: i64 = 40_587;

/// The series compiled into the library: `data/eop/finals2000A.csv`.
const BUILT_IN: &str = include_str!("../data/eop/finals2000A.csv");

/// One day's values, at 0h UTC.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Day {
    x_arcsec: f64,
    y_arcsec: f64,
    ut1_minus_utc_s: f64,
    /// UT1 − TAI, seconds: UT1 − UTC less TAI − UTC of the day.
    ut1_minus_tai_s: f64,
    /// TAI − UTC of the day, seconds.
    tai_minus_utc_s: f64,
    /// Length of day minus 86 400 s, seconds; where the file leaves it empty
    /// (the predictions), −dUT1/dt from the neighbouring days.
    lod_s: f64,
    /// The celestial pole offsets dX, dY from the IAU 2006/2000A model,
    /// milliarcseconds; 0 where the file leaves them empty.
    dx_mas: f64,
    dy_mas: f64,
}

/// One day's interpolants, each a cubic c₀ + c₁t + c₂t² + c₃t³ in the
/// day's fraction t ∈ [0, 1): UT1 − TAI (s), x_p and y_p (arcsec), LOD (s),
/// dX and dY (mas).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment {
    ut1_minus_tai_s: [f64; 4],
    x_arcsec: [f64; 4],
    y_arcsec: [f64; 4],
    lod_s: [f64; 4],
    dx_mas: [f64; 4],
    dy_mas: [f64; 4],
    /// TAI − UTC of the day (a leap second ends a day, so the whole of it).
    tai_minus_utc_s: f64,
}

/// c₀ + c₁t + c₂t² + c₃t³ by Horner's rule.
#[inline(always)]
fn cubic(c: &[f64; 4], t: f64) -> f64 {
    c[0] + t * (c[1] + t * (c[2] + t * c[3]))
}

/// The monomial coefficients of the cubic through (0, v₀), (1/3, v₁), (2/3, v₂), (1, v₃).
fn cubic_through(v: [f64; 4]) -> [f64; 4] {
    [
        v[0],
        (-11.0 * v[0] + 18.0 * v[1] - 9.0 * v[2] + 2.0 * v[3]) / 2.0,
        (18.0 * v[0] - 45.0 * v[1] + 36.0 * v[2] - 9.0 * v[3]) / 2.0,
        (-9.0 * v[0] + 27.0 * v[1] - 27.0 * v[2] + 9.0 * v[3]) / 2.0,
    ]
}

/// A daily series of Earth orientation parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct EopSeries {
    /// Modified Julian Date (UTC) of the first day.
    first_mjd: i64,
    /// One entry per day from `first_mjd`, without gaps.
    days: Vec<Day>,
    /// Each day's interpolants as cubics in the day's fraction, made once
    /// from `days` ([`EopSeries::interpolated`]): what [`EopSeries::at`] evaluates.
    segments: Vec<Segment>,
    /// The last day of measured (not predicted) values.
    last_measured_mjd: i64,
}

/// Why an IERS file was not read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EopError {
    /// A line does not have the columns of the finals format.
    #[error("line {line}: {message}")]
    Line {
        /// 1-based line number.
        line: usize,
        /// What is wrong with it.
        message: String,
    },
    /// The file has no day with a UT1 − UTC value.
    #[error("no day with a UT1-UTC value: not an IERS finals file")]
    Empty,
}

/// How an instant's values were found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum EopStatus {
    /// At or before the last measured day's 0h (the interpolation of its
    /// last two days reaches into the first predicted ones).
    Measured,
    /// After it, within the days the series predicts.
    Predicted,
    /// Before the series' first day or past its last: the nearest values held.
    Extrapolated,
}

impl EopStatus {
    /// The name answers give it: `measured`, `predicted` or `extrapolated`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Measured => "measured",
            Self::Predicted => "predicted",
            Self::Extrapolated => "extrapolated",
        }
    }
}

/// The Earth's orientation at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Orientation {
    /// UT1 − UTC, seconds.
    pub ut1_minus_utc_s: f64,
    /// The pole's x coordinate, radians.
    pub x_pole_rad: f64,
    /// The pole's y coordinate, radians.
    pub y_pole_rad: f64,
    /// Length of day minus 86 400 s, seconds.
    pub lod_s: f64,
    /// The celestial pole offset dX from the IAU 2006/2000A
    /// precession-nutation, radians.
    pub dx_rad: f64,
    /// The celestial pole offset dY, radians.
    pub dy_rad: f64,
    /// How the values were found.
    pub status: EopStatus,
}

impl Orientation {
    /// UT1 = UTC, no polar motion: the orientation of [`EarthOrientation::None`].
    pub const NONE: Self = Self {
        ut1_minus_utc_s: 0.0,
        x_pole_rad: 0.0,
        y_pole_rad: 0.0,
        lod_s: 0.0,
        dx_rad: 0.0,
        dy_rad: 0.0,
        status: EopStatus::Measured,
    };
}

/// Which Earth orientation Earth-fixed answers follow.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum EarthOrientation {
    /// UT1 = UTC and no polar motion: TEME rotated by GMST into a
    /// pseudo-Earth-fixed frame (Vallado's PEF).
    #[default]
    None,
    /// A series' UT1 − UTC and polar motion: ITRF (Vallado et al. 2006, §6).
    Iers(&'static EopSeries),
}

impl EarthOrientation {
    /// The orientation at `time`: [`Orientation::NONE`] for `None`.
    #[inline]
    pub fn at(self, time: Instant) -> Orientation {
        match self {
            Self::None => Orientation::NONE,
            Self::Iers(series) => series.at(time),
        }
    }
}

/// The series compiled into the library, read on first use.
pub fn built_in() -> &'static EopSeries {
    static SERIES: OnceLock<EopSeries> = OnceLock::new();
    SERIES.get_or_init(|| EopSeries::parse_csv(BUILT_IN).expect("the compiled-in EOP series reads"))
}

/// A number or an error naming the line and the column.
fn number(text: &str, line: usize, what: &str) -> Result<f64, EopError> {
    text.trim()
        .parse::<f64>()
        .ok()
        .filter(|value| value.is_finite())
        .ok_or_else(|| EopError::Line { line, message: format!("{what}: found {:?}, expected a number", text.trim()) })
}

impl EopSeries {
    /// Reads an IERS finals file (`finals2000A.all`, `finals.all`, their
    /// `.data` and `.daily` parts), every line that has a UT1 − UTC value: the
    /// Bulletin B values (columns 135–144 x_p, 145–154 y_p, 155–165 UT1 − UTC)
    /// where the line has them, as Orekit reads the file, else Bulletin A's
    /// (19–27 x_p, 38–46 y_p, 59–68 UT1 − UTC; the day predicted when the
    /// flag of 17 or 58 is P); and Bulletin A's LOD (80–86). Columns 8–15 are
    /// the MJD. The celestial pole offsets are read from a `finals2000A` file
    /// (`nutation_offsets`: B's 166–175 dX and 176–185 dY, else A's 98–106 and
    /// 117–125, mas); a `finals` file (IAU 1980) has dψ, dε there instead,
    /// which are not read (dX = dY = 0).
    ///
    /// # Errors
    /// [`EopError::Line`] for a line too short or with a value that is no
    /// number, or days out of order; [`EopError::Empty`] for a file without
    /// any UT1 − UTC value.
    pub fn parse_finals(text: &str, nutation_offsets: bool) -> Result<Self, EopError> {
        let mut builder = Builder::default();
        for (index, line) in text.lines().enumerate() {
            let number_of_line = index + 1;
            let columns = |first: usize, last: usize| line.get(first - 1..last.min(line.len())).unwrap_or("");
            if line.trim().is_empty() || columns(59, 68).trim().is_empty() {
                continue;
            }
            if line.len() < 68 {
                return Err(EopError::Line {
                    line: number_of_line,
                    message: "shorter than the 68 columns of a finals line with UT1-UTC".into(),
                });
            }
            let mjd = number(columns(8, 15), number_of_line, "MJD (columns 8-15)")?;
            let lod = columns(80, 86);
            let value = |first, last, what| number(columns(first, last), number_of_line, what);
            let final_values = !columns(155, 165).trim().is_empty();
            let (x_arcsec, y_arcsec, ut1_minus_utc_s) = if final_values {
                (
                    value(135, 144, "Bulletin B x_p (columns 135-144)")?,
                    value(145, 154, "Bulletin B y_p (columns 145-154)")?,
                    value(155, 165, "Bulletin B UT1-UTC (columns 155-165)")?,
                )
            } else {
                (
                    value(19, 27, "x_p (columns 19-27)")?,
                    value(38, 46, "y_p (columns 38-46)")?,
                    value(59, 68, "UT1-UTC (columns 59-68)")?,
                )
            };
            let offset = |first: usize, last: usize, what| {
                let text = columns(first, last);
                if !nutation_offsets || text.trim().is_empty() { Ok(0.0) } else { value(first, last, what) }
            };
            let (dx_mas, dy_mas) = if final_values {
                (
                    offset(166, 175, "Bulletin B dX (columns 166-175)")?,
                    offset(176, 185, "Bulletin B dY (columns 176-185)")?,
                )
            } else {
                (offset(98, 106, "dX (columns 98-106)")?, offset(117, 125, "dY (columns 117-125)")?)
            };
            builder.push(
                number_of_line,
                mjd,
                // A day is predicted when its pole (column 17) or its UT1
                // (column 58) is.
                !final_values && (columns(17, 17) == "P" || columns(58, 58) == "P"),
                Day {
                    x_arcsec,
                    y_arcsec,
                    ut1_minus_utc_s,
                    ut1_minus_tai_s: 0.0,
                    tai_minus_utc_s: 0.0,
                    lod_s: if lod.trim().is_empty() { f64::NAN } else { value(80, 86, "LOD (columns 80-86)")? / 1e3 },
                    dx_mas,
                    dy_mas,
                },
            )?;
        }
        builder.finish()
    }

    /// Reads the compiled-in form that `data/eop/build.py` writes: `#`
    /// comments, a header, then `mjd,flag,x_arcsec,y_arcsec,ut1_utc_s,lod_ms,…`.
    fn parse_csv(text: &str) -> Result<Self, EopError> {
        let mut builder = Builder::default();
        for (index, line) in text.lines().enumerate().filter(|(_, line)| !line.starts_with('#')).skip(1) {
            let line_number = index + 1;
            let fields: Vec<&str> = line.split(',').collect();
            let [mjd, flag, x, y, ut1, lod, dx, dy] = fields[..] else {
                return Err(EopError::Line { line: line_number, message: "expected 8 fields".into() });
            };
            let offset = |text: &str, what| if text.is_empty() { Ok(0.0) } else { number(text, line_number, what) };
            builder.push(
                line_number,
                number(mjd, line_number, "mjd")?,
                flag == "P",
                Day {
                    x_arcsec: number(x, line_number, "x_arcsec")?,
                    y_arcsec: number(y, line_number, "y_arcsec")?,
                    ut1_minus_utc_s: number(ut1, line_number, "ut1_utc_s")?,
                    ut1_minus_tai_s: 0.0,
                    tai_minus_utc_s: 0.0,
                    lod_s: if lod.is_empty() { f64::NAN } else { number(lod, line_number, "lod_ms")? / 1e3 },
                    dx_mas: offset(dx, "dx_mas")?,
                    dy_mas: offset(dy, "dy_mas")?,
                },
            )?;
        }
        builder.finish()
    }

    /// The first day's date, as an instant at 0h UTC.
    pub fn first_day(&self) -> Instant {
        mjd_instant(self.first_mjd)
    }

    /// The last day of measured values (0h UTC).
    pub fn last_measured_day(&self) -> Instant {
        mjd_instant(self.last_measured_mjd)
    }

    /// The last day of the series, measured or predicted (0h UTC).
    pub fn last_day(&self) -> Instant {
        mjd_instant(self.last_mjd())
    }

    fn last_mjd(&self) -> i64 {
        self.first_mjd + self.days.len() as i64 - 1
    }

    /// The orientation at `time`: four-point Lagrange interpolation of
    /// UT1 − TAI and LOD between the days around it, the pole's cubic Hermite
    /// interpolation between two days; the first or
    /// last day's values, [`EopStatus::Extrapolated`], outside the series.
    #[inline]
    pub fn at(&self, time: Instant) -> Orientation {
        let (mjd, fraction, within) = self.locate(time);
        if !within {
            return self.held(time, mjd);
        }
        let segment = &self.segments[(mjd - self.first_mjd) as usize];
        Orientation {
            ut1_minus_utc_s: cubic(&segment.ut1_minus_tai_s, fraction) + segment.tai_minus_utc_s,
            x_pole_rad: cubic(&segment.x_arcsec, fraction) * RAD_PER_ARCSEC,
            y_pole_rad: cubic(&segment.y_arcsec, fraction) * RAD_PER_ARCSEC,
            lod_s: cubic(&segment.lod_s, fraction),
            dx_rad: cubic(&segment.dx_mas, fraction) * RAD_PER_ARCSEC / 1e3,
            dy_rad: cubic(&segment.dy_mas, fraction) * RAD_PER_ARCSEC / 1e3,
            status: self.status_of(mjd, fraction),
        }
    }

    /// How [`EopSeries::at`] finds the values at `time`, without finding them.
    pub fn status(&self, time: Instant) -> EopStatus {
        match self.locate(time) {
            (mjd, fraction, true) => self.status_of(mjd, fraction),
            (_, _, false) => EopStatus::Extrapolated,
        }
    }

    /// The MJD of `time`'s day, the fraction of it gone, and whether the
    /// series covers it (its last day only at 0h).
    #[inline]
    fn locate(&self, time: Instant) -> (i64, f64, bool) {
        const NANOS_PER_DAY: i64 = 86_400_000_000_000;
        let nanos = time.unix_nanos();
        let mjd = nanos.div_euclid(NANOS_PER_DAY) + UNIX_EPOCH_MJD;
        let fraction = nanos.rem_euclid(NANOS_PER_DAY) as f64 / NANOS_PER_DAY as f64;
        let last_mjd = self.last_mjd();
        let within = mjd >= self.first_mjd && mjd <= last_mjd && !(mjd == last_mjd && fraction > 0.0);
        (mjd, fraction, within)
    }

    /// Measured up to the last measured day's 0h, predicted after it.
    #[inline]
    fn status_of(&self, mjd: i64, fraction: f64) -> EopStatus {
        if mjd > self.last_measured_mjd || (mjd == self.last_measured_mjd && fraction > 0.0) {
            EopStatus::Predicted
        } else {
            EopStatus::Measured
        }
    }

    /// Outside the series: before it, the first day's values (UT1 − UTC
    /// itself: UTC before 1972 had no whole leap seconds to carry UT1 − TAI
    /// across); past it, the last day's, UT1 − TAI held across any leap
    /// second the table adds later.
    #[cold]
    fn held(&self, time: Instant, mjd: i64) -> Orientation {
        let before = mjd < self.first_mjd;
        let day = if before { &self.days[0] } else { &self.days[self.days.len() - 1] };
        Orientation {
            ut1_minus_utc_s: if before {
                day.ut1_minus_utc_s
            } else {
                day.ut1_minus_tai_s + f64::from(tai_minus_utc_s(time))
            },
            x_pole_rad: day.x_arcsec * RAD_PER_ARCSEC,
            y_pole_rad: day.y_arcsec * RAD_PER_ARCSEC,
            lod_s: day.lod_s,
            dx_rad: day.dx_mas * RAD_PER_ARCSEC / 1e3,
            dy_rad: day.dy_mas * RAD_PER_ARCSEC / 1e3,
            status: EopStatus::Extrapolated,
        }
    }

    /// The interpolants at `fraction` of day `mjd` (within the series), as
    /// [`EopSeries::at`] describes them, evaluated from the days: what the
    /// day's [`Segment`] is made of. Returns UT1 − TAI (s), x_p and y_p
    /// (arcsec), LOD (s), dX and dY (mas, by the same Lagrange polynomial as LOD).
    fn interpolated(&self, mjd: i64, fraction: f64) -> [f64; 6] {
        let last_mjd = self.last_mjd();
        // Four days around the instant, the day before it to two after, or
        // the series' first or last four.
        let first = (mjd - 1).clamp(self.first_mjd, (last_mjd - 3).max(self.first_mjd));
        let points = self.days.len().min(4);
        let x = (mjd - first) as f64 + fraction;
        let from = (first - self.first_mjd) as usize;
        let days = &self.days[from..from + points];
        let weights = lagrange_weights(x, points);
        let (mut ut1_minus_tai_s, mut lod_s, mut dx_mas, mut dy_mas) = (0.0, 0.0, 0.0, 0.0);
        for (day, weight) in days.iter().zip(weights) {
            // UT1 − TAI is continuous across a leap second; UT1 − UTC is not.
            ut1_minus_tai_s += weight * day.ut1_minus_tai_s;
            lod_s += weight * day.lod_s;
            dx_mas += weight * day.dx_mas;
            dy_mas += weight * day.dy_mas;
        }
        let (x_arcsec, y_arcsec) = self.pole_arcsec(mjd, fraction);
        [ut1_minus_tai_s, x_arcsec, y_arcsec, lod_s, dx_mas, dy_mas]
    }
}

impl EopSeries {
    /// The pole at `fraction` of day `mjd` (within the series), arcseconds:
    /// the cubic Hermite polynomial between the day and the next, with each
    /// day's rate the derivative of the cubic through it, the day before and
    /// the two after (the series' first or last four at its ends), as Orekit
    /// interpolates the pole.
    #[inline]
    fn pole_arcsec(&self, mjd: i64, fraction: f64) -> (f64, f64) {
        let i = (mjd - self.first_mjd) as usize;
        let (this, Some(next)) = (&self.days[i], self.days.get(i + 1)) else {
            return (self.days[i].x_arcsec, self.days[i].y_arcsec);
        };
        let (rate_this, rate_next) = (self.pole_rate(i), self.pole_rate(i + 1));
        let t = fraction;
        let (t2, t3) = (t * t, t * t * t);
        let (h00, h10, h01, h11) = (2.0 * t3 - 3.0 * t2 + 1.0, t3 - 2.0 * t2 + t, 3.0 * t2 - 2.0 * t3, t3 - t2);
        (
            h00 * this.x_arcsec + h10 * rate_this.0 + h01 * next.x_arcsec + h11 * rate_next.0,
            h00 * this.y_arcsec + h10 * rate_this.1 + h01 * next.y_arcsec + h11 * rate_next.1,
        )
    }

    /// The pole's rate at day `i`, arcseconds a day: the derivative there of
    /// the cubic through days i − 1 to i + 2 (shifted at the series' ends).
    #[inline]
    fn pole_rate(&self, i: usize) -> (f64, f64) {
        let points = self.days.len().min(4);
        if points < 2 {
            return (0.0, 0.0);
        }
        let first = i.saturating_sub(1).min(self.days.len() - points);
        let weights = lagrange_derivative_weights((i - first) as f64, points);
        self.days[first..first + points]
            .iter()
            .zip(weights)
            .fold((0.0, 0.0), |(x, y), (day, w)| (x + w * day.x_arcsec, y + w * day.y_arcsec))
    }
}

/// The weights of the derivative at `x` of Lagrange's polynomial through the
/// `points` (2 to 4) nodes 0, 1, 2, 3: L′ⱼ(x) = Σₘ≠ⱼ 1/(j − m) Πₗ≠ⱼ,ₘ (x − l)/(j − l).
#[inline]
fn lagrange_derivative_weights(x: f64, points: usize) -> [f64; 4] {
    let mut weights = [0.0; 4];
    for (j, weight) in weights.iter_mut().enumerate().take(points) {
        *weight = (0..points)
            .filter(|&m| m != j)
            .map(|m| {
                let rest: f64 =
                    (0..points).filter(|&l| l != j && l != m).map(|l| (x - l as f64) / (j as f64 - l as f64)).product();
                rest / (j as f64 - m as f64)
            })
            .sum();
    }
    weights
}

/// The weights of Lagrange's polynomial through the `points` (1 to 4) nodes
/// 0, 1, 2, 3 at `x`.
#[inline]
fn lagrange_weights(x: f64, points: usize) -> [f64; 4] {
    let mut weights = [0.0; 4];
    for (k, weight) in weights.iter_mut().enumerate().take(points) {
        *weight = (0..points).filter(|&j| j != k).map(|j| (x - j as f64) / (k as f64 - j as f64)).product();
    }
    weights
}

/// 0h UTC of a Modified Julian Date.
fn mjd_instant(mjd: i64) -> Instant {
    Instant::from_unix_nanos((mjd - UNIX_EPOCH_MJD) * 86_400_000_000_000)
}

/// Days as a file lists them, checked to follow one another.
#[derive(Default)]
struct Builder {
    first_mjd: Option<i64>,
    days: Vec<Day>,
    last_measured_mjd: Option<i64>,
}

impl Builder {
    fn push(&mut self, line: usize, mjd: f64, predicted: bool, day: Day) -> Result<(), EopError> {
        let mjd_day = mjd as i64;
        if mjd.fract() != 0.0 || !(15_000.0..=150_000.0).contains(&mjd) {
            return Err(EopError::Line { line, message: format!("MJD {mjd}: expected a whole day in 15000-150000") });
        }
        let expected = self.first_mjd.map(|first| first + self.days.len() as i64);
        if let Some(expected) = expected
            && mjd_day != expected
        {
            return Err(EopError::Line { line, message: format!("MJD {mjd_day}: expected the next day, {expected}") });
        }
        self.first_mjd.get_or_insert(mjd_day);
        let tai_minus_utc_s = f64::from(tai_minus_utc_s(mjd_instant(mjd_day)));
        let day = Day { ut1_minus_tai_s: day.ut1_minus_utc_s - tai_minus_utc_s, tai_minus_utc_s, ..day };
        if !predicted {
            self.last_measured_mjd = Some(mjd_day);
        }
        self.days.push(day);
        Ok(())
    }

    fn finish(mut self) -> Result<EopSeries, EopError> {
        let first_mjd = self.first_mjd.ok_or(EopError::Empty)?;
        // A missing LOD: −d(UT1 − TAI)/dt, seconds a day, the derivative of
        // the cubic through the day before and the two after (shifted at the
        // ends), as Orekit fills it.
        let ut1: Vec<f64> = self.days.iter().map(|day| day.ut1_minus_tai_s).collect();
        let points = ut1.len().min(4);
        for (k, day) in self.days.iter_mut().enumerate().filter(|(_, day)| day.lod_s.is_nan()) {
            let first = k.saturating_sub(1).min(ut1.len() - points);
            let weights = lagrange_derivative_weights((k - first) as f64, points);
            let rate: f64 = ut1[first..first + points].iter().zip(weights).map(|(u, w)| u * w).sum();
            day.lod_s = if points < 2 { 0.0 } else { -rate };
        }
        let mut series = EopSeries {
            first_mjd,
            last_measured_mjd: self.last_measured_mjd.unwrap_or(first_mjd - 1),
            days: self.days,
            segments: Vec::new(),
        };
        series.segments = (0..series.days.len())
            .map(|i| {
                let mjd = first_mjd + i as i64;
                // Each interpolant is a cubic in the day's fraction: four
                // values fix it. The last day's is its value.
                let last = i + 1 == series.days.len();
                let at = |k: usize| series.interpolated(mjd, if last { 0.0 } else { k as f64 / 3.0 });
                let values = [at(0), at(1), at(2), at(3)];
                let of = |q: usize| cubic_through([values[0][q], values[1][q], values[2][q], values[3][q]]);
                Segment {
                    ut1_minus_tai_s: of(0),
                    x_arcsec: of(1),
                    y_arcsec: of(2),
                    lod_s: of(3),
                    dx_mas: of(4),
                    dy_mas: of(5),
                    tai_minus_utc_s: series.days[i].tai_minus_utc_s,
                }
            })
            .collect();
        Ok(series)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(text: &str) -> Instant {
        Instant::parse_rfc3339(text).unwrap()
    }

    #[test]
    fn the_built_in_series_spans_1973_to_its_predictions() {
        let series = built_in();
        assert_eq!(series.first_day(), at("1973-01-02T00:00:00Z"));
        assert!(series.last_measured_day() < series.last_day());
        assert_eq!(series.at(at("2009-11-24T12:00:00Z")).status, EopStatus::Measured);
        assert_eq!(series.at(series.last_day()).status, EopStatus::Predicted);
        let past = series.last_day().checked_add_seconds(1.0).unwrap();
        assert_eq!(series.at(past).status, EopStatus::Extrapolated);
        assert_eq!(series.at(at("1970-01-01T00:00:00Z")).status, EopStatus::Extrapolated);
        // Before the series (and before 1972's whole leap seconds) UT1 − UTC
        // is the first day's, not carried through TAI.
        assert_eq!(series.at(at("1965-01-01T00:00:00Z")).ut1_minus_utc_s, series.days[0].ut1_minus_utc_s);
    }

    #[test]
    fn daily_values_are_met_at_midnight_and_a_leap_second_is_no_jump() {
        let series = built_in();
        // The file's own line for 2017-01-01 (MJD 57754): UT1-UTC 0.5925... s after
        // the leap second at the end of 2016-12-31.
        let day = series.days[(57_754 - series.first_mjd) as usize];
        // Exact but for UT1 − TAI's rounding in the interpolation.
        assert!((series.at(at("2017-01-01T00:00:00Z")).ut1_minus_utc_s - day.ut1_minus_utc_s).abs() < 1e-14);
        // Just before the leap second UT1 − UTC is about 1 s less: UT1 − TAI
        // goes on smoothly.
        let before = series.at(at("2016-12-31T23:59:59Z")).ut1_minus_utc_s;
        assert!((before - (day.ut1_minus_utc_s - 1.0)).abs() < 1e-6, "{before} vs {}", day.ut1_minus_utc_s);
    }

    #[test]
    fn an_iers_file_reads_as_its_compiled_form() {
        // The first three lines of finals2000A.all and a prediction without LOD.
        let text = "\
73 1 2 41684.00 I  0.120733 0.009786  0.136966 0.015902  I 0.8084178 0.0002710  0.0000 0.1916  P    -0.766    0.199    -0.720    0.300   .143000   .137000   .8075000   -18.637    -3.667  \n\
73 1 3 41685.00 I  0.118980 0.011039  0.135656 0.013616  I 0.8056163 0.0002710  3.5563 0.1916  P    -0.751    0.199    -0.701    0.300   .141000   .134000   .8044000   -18.636    -3.571  \n\
73 1 4 41686.00 I  0.117227 0.011039  0.134348 0.013616  I 0.8027895 0.0002710  2.6599 0.1916  P    -0.738    0.199    -0.662    0.300   .139000   .131000   .8012000   -18.669    -3.621  \n\
73 1 5 41687.00 P  0.115800 0.011039  0.133000 0.013616  P 0.8000000 0.0002710                                                                                                      \n\
73 1 6 41688.00                                                                                                                                                                            \n";
        let series = EopSeries::parse_finals(text, true).unwrap();
        assert_eq!(series.days.len(), 4);
        // Bulletin B's values where the line has them, as the compiled-in series.
        assert_eq!(series.days[..2], built_in().days[..2]);
        assert_eq!(series.last_measured_mjd, 41_686);
        // Bulletin A where there is no B; a missing LOD from UT1's slope.
        assert_eq!(series.days[3].ut1_minus_utc_s, 0.8);
        // The cubic's derivative at its last node: weights −1/3, 3/2, −3, 11/6.
        let slope = [0.8075, 0.8044, 0.8012, 0.8].iter().zip([-1.0 / 3.0, 1.5, -3.0, 11.0 / 6.0]).map(|(u, w)| u * w);
        assert!((series.days[3].lod_s + slope.sum::<f64>()).abs() < 1e-12, "{}", series.days[3].lod_s);
        let broken = text.replace("41685.00", "41695.00");
        assert!(matches!(EopSeries::parse_finals(&broken, true), Err(EopError::Line { line: 2, .. })));
        assert_eq!(EopSeries::parse_finals("no data\n", true), Err(EopError::Empty));
        assert!(matches!(
            EopSeries::parse_finals(&text.replace(".8044000", ".80x4000"), true),
            Err(EopError::Line { .. })
        ));
    }
}

#[cfg(test)]
mod orekit {
    use super::*;

    /// The compiled-in series at 20 dates from 1990 to its predictions, across
    /// two leap seconds, against Orekit 13.1.9's `EOPHistory` of the same IERS
    /// file (`tests/fixtures/eop/generate.py`), two implementations of the
    /// same interpolation: UT1 − UTC, the pole and LOD within 1e-7 s, 1e-7″
    /// (3 µm) and 1e-7 s.
    #[test]
    fn the_series_gives_orekits_values() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/eop/orekit.json");
        let fixture: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let number = |value: &serde_json::Value, key: &str| value[key].as_f64().unwrap();
        let (mut ut1, mut pole, mut lod) = (0.0f64, 0.0f64, 0.0f64);
        let dates = fixture["eop"].as_array().unwrap();
        for date in dates {
            let time = Instant::parse_rfc3339(date["time"].as_str().unwrap()).unwrap();
            let got = built_in().at(time);
            assert_eq!(got.status == EopStatus::Predicted, date["predicted"].as_bool().unwrap(), "{time}");
            ut1 = ut1.max((got.ut1_minus_utc_s - number(date, "ut1_minus_utc_s")).abs());
            for (value, key) in [(got.x_pole_rad, "x_p_arcsec"), (got.y_pole_rad, "y_p_arcsec")] {
                pole = pole.max((value / RAD_PER_ARCSEC - number(date, key)).abs());
            }
            lod = lod.max((got.lod_s - number(date, "lod_s")).abs());
        }
        assert_eq!(dates.len(), 20);
        eprintln!("against Orekit: UT1-UTC {ut1:e} s, pole {pole:e} arcsec, LOD {lod:e} s");
        assert!(ut1 < 1e-7, "UT1-UTC off by {ut1:e} s");
        assert!(pole < 1e-7, "pole off by {pole:e} arcsec");
        assert!(lod < 1e-7, "LOD off by {lod:e} s");
    }
}

#[cfg(test)]
mod segments {
    use super::*;

    /// The cubics evaluated by [`EopSeries::at`] are the interpolants they
    /// were made from, at any time of any day.
    #[test]
    fn the_cubics_are_the_interpolants() {
        let series = built_in();
        let (mut ut1, mut pole, mut lod) = (0.0f64, 0.0f64, 0.0f64);
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..20_000 {
            state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            let day = (state >> 11) % (series.days.len() as u64 - 1);
            let fraction = ((state >> 20) % 86_400_000) as f64 / 86_400_000.0;
            let mjd = series.first_mjd + day as i64;
            let time =
                Instant::from_unix_nanos((mjd - UNIX_EPOCH_MJD) * 86_400_000_000_000 + (fraction * 86_400e9) as i64);
            let fraction = (time.unix_nanos().rem_euclid(86_400_000_000_000)) as f64 / 86_400e9;
            let [u, x, y, l, ..] = series.interpolated(mjd, fraction);
            let got = series.at(time);
            assert_eq!(series.status(time), got.status, "{time}");
            ut1 = ut1.max((got.ut1_minus_utc_s - (u + series.days[day as usize].tai_minus_utc_s)).abs());
            pole =
                pole.max((got.x_pole_rad / RAD_PER_ARCSEC - x).abs()).max((got.y_pole_rad / RAD_PER_ARCSEC - y).abs());
            lod = lod.max((got.lod_s - l).abs());
        }
        assert!(ut1 < 1e-12 && pole < 1e-12 && lod < 1e-12, "{ut1:e} s, {pole:e} arcsec, {lod:e} s");
    }
}
