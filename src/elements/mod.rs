//! Element sets in, validated mean elements out.
//!
//! Two families of encodings are read: two-line sets (2LE), the same with a
//! name line (3LE, whose name may carry a `0 ` prefix), and CCSDS OMM in
//! CelesTrak's JSON objects or arrays, CCSDS KVN, CCSDS XML or CelesTrak's CSV
//! ([`parse_omm_catalog`] tells them apart from the text).
//! All of them become an [`ElementSet`]: the `sgp4` crate's [`sgp4::Elements`]
//! (which the propagators consume) plus the epoch as an [`Instant`] and the
//! values the crate does not keep.
//!
//! The column rules are those of the thesis (§4.5, Figure 8, Tables 1–2), which
//! are NORAD's: strict parsing enforces them, and every failure is an
//! [`ElementsError`] naming the line, the columns, the field, what was found and
//! what was expected. Lenient parsing (`strict: false`) reads whitespace-separated
//! fields and ignores checksums, for hand-written sets such as the thesis' own.
//! Both apply the same value checks: ranges, finiteness, matching catalog numbers.

mod limits;
mod omm;
mod omm_text;
mod tle;
pub mod write;

use std::fmt;

pub use limits::{
    CatalogError, ENTRY_BYTES, MIN_ENTRY_TEXT_BYTES, ReadLimits, TEXT_BYTES_PER_PROPAGATION, parse_memory_bytes,
    parse_work,
};
pub use omm::parse_omm;
pub use omm_text::{MAX_XML_DEPTH, OmmSource, parse_omm_catalog, read_omm, read_omm_catalog};
pub use tle::strict::checksum as tle_checksum;
pub use tle::{CatalogEntry, parse_catalog, parse_tle, read_catalog};

use crate::constants::{EARTH_RADIUS_KM, MU_KM3_S2};
use crate::time::Instant;

/// Orbits with a period at or above this many minutes are "deep space" (SDP4).
pub const DEEP_SPACE_PERIOD_MIN: f64 = 225.0;
/// The least mean motion accepted, rev/day: the least a TLE's mean-motion field
/// (`nn.nnnnnnnn`, columns 53–63 of line 2) can write. Physical orbits stay far
/// above it (the real catalog's least is 0.046, and an orbit reaching beyond the
/// Earth's Hill sphere needs less than 0.0047), but Vallado's verification case
/// 33334 (1e-5) must parse so that SGP4 can refuse it, as his code does.
pub const MIN_MEAN_MOTION_REV_PER_DAY: f64 = 1e-8;

/// A validated element set.
#[derive(Debug, Clone, PartialEq)]
pub struct ElementSet {
    /// The crate's elements: angles in degrees, mean motion in rev/day,
    /// `mean_motion_dot` in rev/day² (the TLE's ṅ/2), `mean_motion_ddot` in
    /// rev/day³ (n̈/6), `drag_term` (B*) in 1/Earth radii.
    pub elements: sgp4::Elements,
    /// The epoch; the same instant as `elements.datetime`.
    pub epoch: Instant,
    /// The epoch's four-digit year.
    pub epoch_year: i32,
    /// The epoch's day of year with fraction, 1.0 being January 1 at 0h UTC.
    pub epoch_day: f64,
}

impl ElementSet {
    fn new(elements: sgp4::Elements, epoch_day: f64) -> Result<Self, String> {
        let epoch = Instant::from_datetime(&elements.datetime)
            .ok_or_else(|| format!("epoch {} is out of range", elements.datetime))?;
        let (epoch_year, _) = epoch.year_and_day();
        Ok(Self { elements, epoch, epoch_year, epoch_day })
    }

    /// The satellite's name, if the set carried one.
    pub fn name(&self) -> Option<&str> {
        self.elements.object_name.as_deref()
    }

    /// The NORAD catalog number.
    pub fn norad_id(&self) -> u64 {
        self.elements.norad_id
    }

    /// Semi-major axis in km from the mean motion by Kepler's third law:
    /// a = (μ / (2πn/86400)²)^(1/3), μ = 398600.4418 km³/s² (thesis §4.5, docs/conventions.md §2).
    ///
    /// # Example
    /// ```
    /// let text = "Orbita1\n\
    ///     1 99999U 06001A 09314.00000000 -.00000000 00000-0 00000+0 0 0015\n\
    ///     2 99999 00.0000 000.0000 0000000 000.0000 000.0000 1.40273000 0018";
    /// let set = satrack::elements::parse_tle(text, false)?;
    /// assert!((set.semi_major_axis_km() - 33709.51).abs() < 0.01);
    /// # Ok::<(), satrack::elements::ElementsError>(())
    /// ```
    pub fn semi_major_axis_km(&self) -> f64 {
        semi_major_axis_km(self.elements.mean_motion)
    }

    /// Orbital period 1440/n in minutes.
    pub fn period_min(&self) -> f64 {
        1_440.0 / self.elements.mean_motion
    }

    /// Apogee altitude a(1 + e) − R in km.
    pub fn apogee_altitude_km(&self) -> f64 {
        self.semi_major_axis_km() * (1.0 + self.elements.eccentricity) - EARTH_RADIUS_KM
    }

    /// Perigee altitude a(1 − e) − R in km.
    pub fn perigee_altitude_km(&self) -> f64 {
        self.semi_major_axis_km() * (1.0 - self.elements.eccentricity) - EARTH_RADIUS_KM
    }

    /// Whether SGP4 treats the orbit as deep space (period ≥ 225 min, SDP4).
    pub fn deep_space(&self) -> bool {
        self.period_min() >= DEEP_SPACE_PERIOD_MIN
    }

    /// The thesis' Extract_Orbit vector KE = [a km, e, RAAN °, i °, ω °, M °,
    /// epoch year, epoch day], in its order.
    pub fn ke(&self) -> [f64; 8] {
        let e = &self.elements;
        [
            self.semi_major_axis_km(),
            e.eccentricity,
            e.right_ascension,
            e.inclination,
            e.argument_of_perigee,
            e.mean_anomaly,
            f64::from(self.epoch_year),
            self.epoch_day,
        ]
    }

    /// The classification letter: U, C or S.
    pub fn classification(&self) -> char {
        match self.elements.classification {
            sgp4::Classification::Unclassified => 'U',
            sgp4::Classification::Classified => 'C',
            sgp4::Classification::Secret => 'S',
        }
    }
}

/// Why an element set was refused, precise enough to fix it by hand.
///
/// `line` is 1-based in the submitted text, `columns` 1-based and inclusive.
/// For OMM input `field` is the OMM key, `record` the 0-based index of the
/// record in a catalog (not set for a lone JSON object), `line` the key's line in
/// KVN, CSV and XML text, and `columns` is not set.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct ElementsError {
    /// 0-based index of the OMM record in its catalog (32 bits keep the error
    /// small; catalogs are bounded far below that).
    pub record: Option<u32>,
    /// 1-based line number in the submitted text.
    pub line: Option<usize>,
    /// First and last 1-based column of the offending field.
    pub columns: Option<(usize, usize)>,
    /// The field: a TLE field name ("eccentricity", "checksum", …) or an OMM key.
    pub field: String,
    /// What was found, shortened when long.
    pub found: String,
    /// What was expected.
    pub expected: String,
}

impl ElementsError {
    pub(crate) fn new(
        line: Option<usize>,
        columns: Option<(usize, usize)>,
        field: impl Into<String>,
        found: impl Into<String>,
        expected: impl Into<String>,
    ) -> Self {
        Self { record: None, line, columns, field: field.into(), found: found.into(), expected: expected.into() }
    }
}

impl fmt::Display for ElementsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(record) = self.record {
            write!(f, "record {record}")?;
            f.write_str(if self.line.is_some() { ", " } else { ": " })?;
        }
        if let Some(line) = self.line {
            write!(f, "line {line}")?;
            if let Some((first, last)) = self.columns {
                if first == last {
                    write!(f, ", column {first}")?;
                } else {
                    write!(f, ", columns {first}-{last}")?;
                }
            }
            f.write_str(": ")?;
        }
        write!(f, "{}: found {}, expected {}", self.field, self.found, self.expected)
    }
}

/// The candidate closest to `word` by Levenshtein distance, ignoring case, with
/// that distance: what "did you mean" suggestions are made of. `None` when there
/// are no candidates.
///
/// # Example
/// ```
/// let best = satrack::elements::closest_name("MEAN_MOTOIN", ["BSTAR", "MEAN_MOTION"]);
/// assert_eq!(best, Some(("MEAN_MOTION", 2)));
/// ```
pub fn closest_name<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<(&'a str, usize)> {
    let word = word.to_ascii_lowercase();
    candidates
        .into_iter()
        .map(|candidate| (candidate, strsim::levenshtein(&word, &candidate.to_ascii_lowercase())))
        .min_by_key(|&(_, distance)| distance)
}

/// Where a value sits in the input, so that a range check can name it.
#[derive(Debug, Clone)]
pub(crate) struct Place {
    pub line: Option<usize>,
    pub columns: Option<(usize, usize)>,
}

impl Place {
    fn error(&self, field: &str, found: impl Into<String>, expected: impl Into<String>) -> ElementsError {
        ElementsError::new(self.line, self.columns, field, found, expected)
    }
}

/// A number as an error message shows it: `1e-300`, not 300 zeros.
fn number_text(value: f64) -> String {
    if value != 0.0 && value.is_finite() && !(1e-4..1e15).contains(&value.abs()) {
        format!("{value:e}")
    } else {
        format!("{value}")
    }
}

/// a = (μ / (2πn/86400)²)^(1/3) in km for a mean motion `n` in rev/day.
fn semi_major_axis_km(mean_motion_rev_per_day: f64) -> f64 {
    let n_rad_s = mean_motion_rev_per_day * std::f64::consts::TAU / 86_400.0;
    (MU_KM3_S2 / (n_rad_s * n_rad_s)).cbrt()
}

/// The ephemeris type of SGP4-XP element sets (TLE line 1 column 63, OMM
/// `EPHEMERIS_TYPE`): mean elements of a theory that is not public, which SGP4
/// reads without complaint and propagates wrong. Such sets are refused.
pub const SGP4_XP_EPHEMERIS_TYPE: u8 = 4;

/// The value checks that apply whatever the encoding: every number finite, angles
/// within their ranges, eccentricity in [0, 1), mean motion at least
/// [`MIN_MEAN_MOTION_REV_PER_DAY`], and an orbit that rises above the Earth: an
/// apogee radius a(1 + e) below the decay radius (6378.135 km, where SGP4 counts a
/// satellite decayed) puts every point of the orbit underground, so no model
/// could give one valid position. An SGP4-XP set
/// ([`SGP4_XP_EPHEMERIS_TYPE`]) is refused.
pub(crate) fn check_values(elements: &sgp4::Elements, place_of: impl Fn(&str) -> Place) -> Result<(), ElementsError> {
    let ranges: [(&str, f64, f64, bool, &str); 6] = [
        ("inclination", elements.inclination, 180.0, true, "degrees in [0, 180]"),
        ("raan", elements.right_ascension, 360.0, true, "degrees in [0, 360]"),
        ("arg_perigee", elements.argument_of_perigee, 360.0, true, "degrees in [0, 360]"),
        ("mean_anomaly", elements.mean_anomaly, 360.0, true, "degrees in [0, 360]"),
        ("eccentricity", elements.eccentricity, 1.0, false, "a number in [0, 1)"),
        (
            "mean_motion",
            elements.mean_motion,
            f64::INFINITY,
            false,
            "a positive number of revolutions per day, at least 1e-8 (the least a TLE can write)",
        ),
    ];
    for (field, value, max, max_included, expected) in ranges {
        let min = if field == "mean_motion" { MIN_MEAN_MOTION_REV_PER_DAY } else { 0.0 };
        let below = value < min;
        let above = if max_included { value > max } else { value >= max };
        if !value.is_finite() || below || above {
            return Err(place_of(field).error(field, number_text(value), expected));
        }
    }
    for (field, value) in [
        ("mean_motion_dot", elements.mean_motion_dot),
        ("mean_motion_ddot", elements.mean_motion_ddot),
        ("bstar", elements.drag_term),
    ] {
        if !value.is_finite() {
            return Err(place_of(field).error(field, number_text(value), "a finite number"));
        }
    }
    if elements.ephemeris_type == SGP4_XP_EPHEMERIS_TYPE {
        return Err(place_of("ephemeris_type").error(
            "ephemeris_type",
            "4",
            "0 (SGP4): ephemeris type 4 marks SGP4-XP elements, whose theory is not public and which SGP4 \
             propagates wrongly by kilometres",
        ));
    }
    let e = elements.eccentricity;
    let apogee_km = semi_major_axis_km(elements.mean_motion) * (1.0 + e);
    if apogee_km < crate::constants::DECAY_RADIUS_KM {
        // The mean motion whose apogee radius is exactly the decay radius.
        let a_km = crate::constants::DECAY_RADIUS_KM / (1.0 + e);
        let most = (MU_KM3_S2 / a_km.powi(3)).sqrt() * 86_400.0 / std::f64::consts::TAU;
        return Err(place_of("mean_motion").error(
            "mean_motion",
            number_text(elements.mean_motion),
            format!(
                "at most {most:.4} revolutions per day at eccentricity {e}: more puts the whole orbit inside the \
                 Earth (apogee radius {apogee_km:.1} km < {} km)",
                crate::constants::DECAY_RADIUS_KM
            ),
        ));
    }
    Ok(())
}

/// The UTC date-time of a TLE-style epoch: `year` with four digits and `day_text`
/// the day of year with fraction as written (1.0 = January 1, 0h). The fraction's
/// digits are converted with integer arithmetic, so `264.51782528` is exactly
/// 12:25:40.104192 rather than whatever a binary fraction rounds to.
pub(crate) fn epoch_datetime(year: i32, day_text: &str) -> Option<chrono::NaiveDateTime> {
    let (whole, fraction) = day_text.split_once('.').unwrap_or((day_text, ""));
    let day: u32 = whole.parse().ok()?;
    if fraction.len() > 20 || !fraction.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let start = chrono::NaiveDate::from_yo_opt(year, day)?.and_hms_opt(0, 0, 0)?;
    let digits: i128 = if fraction.is_empty() { 0 } else { fraction.parse().ok()? };
    let scale = 10i128.pow(fraction.len() as u32);
    let nanos = (digits * 86_400_000_000_000 + scale / 2) / scale;
    start.checked_add_signed(chrono::Duration::nanoseconds(i64::try_from(nanos).ok()?))
}

/// The expected-text for an epoch day in `year`.
pub(crate) fn epoch_day_expected(year: i32) -> String {
    let last = if chrono::NaiveDate::from_yo_opt(year, 366).is_some() { 366 } else { 365 };
    format!("a day of year from 1 to {last}.99999999 for {year}")
}
