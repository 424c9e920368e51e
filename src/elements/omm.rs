//! CelesTrak OMM JSON objects (the `FORMAT=json` GP data), one object per set.
//!
//! Keys follow CCSDS 502.0-B-3 as CelesTrak writes them. Numbers may be JSON
//! numbers or numeric strings. Errors name the key; the HTTP layer turns that into
//! a JSON pointer (`/omm/MEAN_MOTION`).
//!
//! Keys this parser does not read are accepted: CelesTrak adds keys over time and
//! Space-Track's GP objects carry some 40 (`TLE_LINE1`, `DECAY_DATE`, …), so
//! refusing them would break real objects. A key within two edits (ignoring
//! case) of a key this parser reads that the object lacks is refused instead, as
//! a misspelling: `MEAN_MOTION_DOTT` would otherwise leave ṅ at its default 0.

use std::borrow::Cow;

use super::{ElementSet, ElementsError, Place, check_values};
use crate::time::shorten;

/// Every key [`parse_omm`] reads.
pub(super) const KEYS: [&str; 21] = [
    "CENTER_NAME",
    "REF_FRAME",
    "TIME_SYSTEM",
    "MEAN_ELEMENT_THEORY",
    "OBJECT_NAME",
    "OBJECT_ID",
    "EPOCH",
    "MEAN_MOTION",
    "ECCENTRICITY",
    "INCLINATION",
    "RA_OF_ASC_NODE",
    "ARG_OF_PERICENTER",
    "MEAN_ANOMALY",
    "EPHEMERIS_TYPE",
    "CLASSIFICATION_TYPE",
    "NORAD_CAT_ID",
    "ELEMENT_SET_NO",
    "REV_AT_EPOCH",
    "BSTAR",
    "MEAN_MOTION_DOT",
    "MEAN_MOTION_DDOT",
];

/// How many keys [`parse_omm`] reads.
pub(super) const KEY_COUNT: usize = KEYS.len();

/// The position of `key` among the keys [`parse_omm`] reads.
pub(super) fn key_index(key: &str) -> Option<usize> {
    // A match, which compiles to a switch on the length and a comparison or
    // two, where a search along KEYS compared most of them: every value of a
    // text record is looked up here twice. `key_index_is_the_place_in_keys`
    // holds the two together.
    Some(match key {
        "CENTER_NAME" => 0,
        "REF_FRAME" => 1,
        "TIME_SYSTEM" => 2,
        "MEAN_ELEMENT_THEORY" => 3,
        "OBJECT_NAME" => 4,
        "OBJECT_ID" => 5,
        "EPOCH" => 6,
        "MEAN_MOTION" => 7,
        "ECCENTRICITY" => 8,
        "INCLINATION" => 9,
        "RA_OF_ASC_NODE" => 10,
        "ARG_OF_PERICENTER" => 11,
        "MEAN_ANOMALY" => 12,
        "EPHEMERIS_TYPE" => 13,
        "CLASSIFICATION_TYPE" => 14,
        "NORAD_CAT_ID" => 15,
        "ELEMENT_SET_NO" => 16,
        "REV_AT_EPOCH" => 17,
        "BSTAR" => 18,
        "MEAN_MOTION_DOT" => 19,
        "MEAN_MOTION_DDOT" => 20,
        _ => return None,
    })
}

/// The largest catalog number read from OMM: nine digits, the width
/// Space-Track reserves for the catalog past the TLE's five (Alpha-5) digits.
const MAX_NORAD_ID: u64 = 999_999_999;

/// Edits (ignoring case) within which an unknown key counts as a misspelling.
const MISSPELLING_EDITS: usize = 2;

/// Keys of the CCSDS OMM that carry nothing SGP4 needs: never misspellings.
const UNREAD_CCSDS_KEYS: [&str; 5] = ["CCSDS_OMM_VERS", "CREATION_DATE", "ORIGINATOR", "MESSAGE_ID", "COMMENT"];

/// A value as a record holds it: JSON, or text from KVN, XML or CSV.
#[derive(Debug, Clone, Copy)]
pub(super) enum Raw<'a> {
    /// A JSON number, as written.
    Number(&'a str),
    /// A JSON string's text, or a text value (trimmed as it was read).
    Text(&'a str),
    /// Another JSON value (true, an array, an object), as written.
    Other(&'a str),
}

/// The values of one OMM record, whatever its encoding.
pub(super) trait Fields {
    /// The value of `key`; `None` when the record lacks it (or it is JSON null).
    fn value(&self, key: &str) -> Option<Raw<'_>>;
    /// The record's unknown keys that may be misspellings.
    fn near_misses(&self) -> &NearMisses<'_>;
}

/// The longest key [`parse_omm`] reads, in characters.
const LONGEST_KEY: usize = 19;

/// The unknown keys of a record that are within [`MISSPELLING_EDITS`] of a
/// key this parser reads, kept as they come: for each read key, the first
/// unknown key near it, in the record's order, and where it stands. That is
/// all the misspelling check needs once the record is read (which read keys it
/// lacks), so a record of a million unknown keys holds at most [`KEY_COUNT`]
/// of them, and each costs a comparison of at most 21 characters with the keys
/// of a length near its own (a longer key is no near miss of any).
#[derive(Debug)]
pub(super) struct NearMisses<'a> {
    first: [Option<NearMiss<'a>>; KEY_COUNT],
    seen: u32,
}

/// An unknown key near a key [`parse_omm`] reads.
#[derive(Debug, Clone)]
struct NearMiss<'a> {
    /// Its place among the record's unknown keys.
    order: u32,
    key: Cow<'a, str>,
    /// Where it stands in the text.
    place: Option<usize>,
}

impl Default for NearMisses<'_> {
    fn default() -> Self {
        Self { first: [const { None }; KEY_COUNT], seen: 0 }
    }
}

impl<'a> NearMisses<'a> {
    /// Notes an unknown `key` standing at `place`.
    pub(super) fn note(&mut self, key: Cow<'a, str>, place: Option<usize>) {
        if UNREAD_CCSDS_KEYS.contains(&key.as_ref()) {
            return;
        }
        let mut folded = ['\0'; LONGEST_KEY + MISSPELLING_EDITS];
        let mut length = 0;
        for c in key.chars() {
            if length == folded.len() {
                return;
            }
            folded[length] = c.to_ascii_uppercase();
            length += 1;
        }
        let word = &folded[..length];
        let letters = letter_set(word.iter().copied());
        let order = self.seen;
        self.seen = self.seen.saturating_add(1);
        for ((slot, known), known_letters) in self.first.iter_mut().zip(KEYS).zip(*KEY_LETTERS) {
            // Each letter of the word that the key lacks takes an edit of its
            // own: more such letters than edits, and no distance is needed.
            let lacking = (letters & !known_letters).count_ones() as usize;
            if slot.is_none() && lacking <= MISSPELLING_EDITS && within_edits(word, known.as_bytes(), MISSPELLING_EDITS)
            {
                *slot = Some(NearMiss { order, key: key.clone(), place });
            }
        }
    }

    /// Forgets what was noted, for the next record.
    pub(super) fn clear(&mut self) {
        if self.seen > 0 {
            *self = Self::default();
        }
    }

    /// Where the unknown `key` stands, if it was noted.
    pub(super) fn place_of(&self, key: &str) -> Option<usize> {
        self.first.iter().flatten().find(|noted| noted.key == key).and_then(|noted| noted.place)
    }

    /// The first noted key near a read key the record lacks, as an error.
    fn check(&self, object: &impl Fields) -> Result<(), ElementsError> {
        let absent = |index: usize| object.value(KEYS[index]).is_none();
        let first = self
            .first
            .iter()
            .enumerate()
            .filter_map(|(index, noted)| noted.as_ref().filter(|_| absent(index)))
            .min_by_key(|noted| noted.order);
        let Some(NearMiss { key, .. }) = first else {
            return Ok(());
        };
        let lacking = KEYS.iter().enumerate().filter(|&(index, _)| absent(index)).map(|(_, known)| *known);
        let known = super::closest_name(key, lacking).map_or("", |(known, _)| known);
        Err(error(
            key,
            "a key this parser does not read",
            format!("{known}, which the object lacks (unknown keys are ignored, but this looks like a misspelling)"),
        ))
    }
}

/// The letters of an upper-cased key, a bit each: `A`–`Z`, `0`–`9` and `_`,
/// and one bit for any other character.
fn letter_set(word: impl Iterator<Item = char>) -> u64 {
    word.fold(0, |set, c| {
        let bit = match c {
            'A'..='Z' => c as u32 - 'A' as u32,
            '0'..='9' => 26 + c as u32 - '0' as u32,
            '_' => 36,
            _ => 37,
        };
        set | 1 << bit
    })
}

/// The letters of each key [`parse_omm`] reads, in the order of [`KEYS`].
static KEY_LETTERS: std::sync::LazyLock<[u64; KEY_COUNT]> =
    std::sync::LazyLock::new(|| KEYS.map(|key| letter_set(key.chars())));

/// Whether the upper-cased `word` is within `edits` insertions, deletions and
/// substitutions of `known` (upper-case ASCII): Levenshtein's distance by rows,
/// given up once a whole row is past `edits`.
fn within_edits(word: &[char], known: &[u8], edits: usize) -> bool {
    if word.len().abs_diff(known.len()) > edits {
        return false;
    }
    let mut previous = [0usize; LONGEST_KEY + MISSPELLING_EDITS + 1];
    let mut current = [0usize; LONGEST_KEY + MISSPELLING_EDITS + 1];
    for (j, cell) in previous.iter_mut().enumerate().take(known.len() + 1) {
        *cell = j;
    }
    for (i, &c) in word.iter().enumerate() {
        current[0] = i + 1;
        let mut least = current[0];
        for (j, &k) in known.iter().enumerate() {
            let substitution = previous[j] + usize::from(c != char::from(k));
            current[j + 1] = substitution.min(previous[j + 1] + 1).min(current[j] + 1);
            least = least.min(current[j + 1]);
        }
        if least > edits {
            return false;
        }
        std::mem::swap(&mut previous, &mut current);
    }
    previous[known.len()] <= edits
}

/// A value of a key [`parse_omm`] reads, in a JSON object.
#[derive(Debug)]
enum JsonValue<'a> {
    Number(&'a str),
    /// A string, borrowed from the text unless it had escapes.
    Text(Cow<'a, str>),
    Other(&'a str),
}

/// One OMM JSON object as read from its text: the values of the keys this
/// parser reads, as they are written (strings decoded), and the unknown keys
/// that may be misspellings; the other values are skipped unread.
#[derive(Debug)]
pub(super) struct JsonRecord<'a> {
    values: [Option<JsonValue<'a>>; KEY_COUNT],
    /// The keys given (null or not), a bit each.
    given: u32,
    /// The first key given twice.
    twice: Option<usize>,
    near: NearMisses<'a>,
}

impl Fields for JsonRecord<'_> {
    fn value(&self, key: &str) -> Option<Raw<'_>> {
        self.values[key_index(key)?].as_ref().map(|value| match value {
            JsonValue::Number(text) => Raw::Number(text),
            JsonValue::Text(text) => Raw::Text(text),
            JsonValue::Other(text) => Raw::Other(text),
        })
    }

    fn near_misses(&self) -> &NearMisses<'_> {
        &self.near
    }
}

/// A JSON string borrowed from the text where it has no escapes.
struct JsonText<'a>(Cow<'a, str>);

impl<'de> serde::Deserialize<'de> for JsonText<'de> {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Text;
        impl<'de> serde::de::Visitor<'de> for Text {
            type Value = JsonText<'de>;
            fn expecting(&self, formatter: &mut std::fmt::Formatter) -> std::fmt::Result {
                formatter.write_str("a string")
            }
            fn visit_borrowed_str<E>(self, text: &'de str) -> Result<Self::Value, E> {
                Ok(JsonText(Cow::Borrowed(text)))
            }
            fn visit_str<E>(self, text: &str) -> Result<Self::Value, E> {
                Ok(JsonText(Cow::Owned(text.to_owned())))
            }
        }
        deserializer.deserialize_str(Text)
    }
}

impl<'a> JsonRecord<'a> {
    /// Reads the JSON object `text`.
    ///
    /// # Errors
    /// An `omm` error when `text` is not a JSON object.
    pub(super) fn read(text: &'a str) -> Result<Self, ElementsError> {
        let not_an_object = |found: String| error("omm", found, "a CelesTrak OMM JSON object");
        if !text.trim_start().starts_with('{') {
            return Err(not_an_object(shorten(text.trim())));
        }
        let not_json =
            |e: serde_json::Error| not_an_object(format!("JSON that does not parse ({})", shorten(&e.to_string())));
        let mut deserializer = serde_json::Deserializer::from_str(text);
        let record = serde::Deserializer::deserialize_map(&mut deserializer, JsonRecordVisitor).map_err(not_json)?;
        deserializer.end().map_err(not_json)?;
        Ok(record)
    }

    /// The first key given twice, as an error.
    pub(super) fn check_twice(&self) -> Result<(), ElementsError> {
        match self.twice {
            Some(index) => Err(error(
                KEYS[index],
                format!("duplicate key `{}`", KEYS[index]),
                "each key once (which of two values is meant cannot be told)",
            )),
            None => Ok(()),
        }
    }
}

struct JsonRecordVisitor;

impl<'de> serde::de::Visitor<'de> for JsonRecordVisitor {
    type Value = JsonRecord<'de>;

    fn expecting(&self, formatter: &mut std::fmt::Formatter) -> std::fmt::Result {
        formatter.write_str("a CelesTrak OMM JSON object")
    }

    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        use serde::de::IgnoredAny;
        use serde_json::value::RawValue;
        let mut record =
            JsonRecord { values: [const { None }; KEY_COUNT], given: 0, twice: None, near: NearMisses::default() };
        while let Some(JsonText(key)) = map.next_key::<JsonText<'de>>()? {
            let Some(index) = key_index(&key) else {
                record.near.note(key, None);
                map.next_value::<IgnoredAny>()?;
                continue;
            };
            if record.given & (1 << index) != 0 {
                record.twice.get_or_insert(index);
                map.next_value::<IgnoredAny>()?;
                continue;
            }
            record.given |= 1 << index;
            let raw: &'de RawValue = map.next_value()?;
            let text = raw.get();
            record.values[index] = match text.as_bytes().first() {
                Some(b'n') => None,
                Some(b'"') => Some(JsonValue::Text(
                    serde_json::from_str::<JsonText<'de>>(text).map_err(serde::de::Error::custom)?.0,
                )),
                Some(b'-' | b'0'..=b'9') => Some(JsonValue::Number(text)),
                _ => Some(JsonValue::Other(text)),
            };
        }
        Ok(record)
    }
}

/// Earliest and latest epoch years accepted from OMM (TLE years cover 1957–2056).
const YEARS: std::ops::RangeInclusive<i32> = 1957..=2100;

fn error(key: &str, found: impl Into<String>, expected: impl Into<String>) -> ElementsError {
    ElementsError::new(None, None, key, found, expected)
}

fn describe(value: Raw<'_>) -> String {
    match value {
        Raw::Number(text) | Raw::Other(text) => shorten(text),
        Raw::Text(text) => format!("{:?}", shorten(text)),
    }
}

/// `text` as [`str::trim`] cuts it. A text that starts and ends with an ASCII
/// byte that is not white space, as nearly every value does, is the same
/// trimmed: it is kept without the two searches for Unicode white space.
fn trim(text: &str) -> &str {
    let solid = |byte: Option<&u8>| byte.is_some_and(|&b| b.is_ascii() && !char::from(b).is_whitespace());
    match solid(text.as_bytes().first()) && solid(text.as_bytes().last()) {
        true => text,
        false => text.trim(),
    }
}

/// The text of a JSON string or a text value, trimmed (which costs nothing
/// for a text value, trimmed as it was read).
fn as_text(value: Raw<'_>) -> Option<&str> {
    match value {
        Raw::Text(s) => Some(trim(s)),
        Raw::Number(_) | Raw::Other(_) => None,
    }
}

fn number(object: &impl Fields, key: &str, default: Option<f64>) -> Result<f64, ElementsError> {
    let expected = "a finite number (or a string holding one)";
    let Some(value) = object.value(key) else {
        return default.ok_or_else(|| error(key, "nothing", format!("{expected}: {key} is required")));
    };
    // A JSON number's text is one Rust reads as it is, correctly rounded.
    let parsed = match value {
        Raw::Number(n) => n.parse::<f64>().ok(),
        other => as_text(other).and_then(|s| s.parse::<f64>().ok()),
    };
    parsed.filter(|v| v.is_finite()).ok_or_else(|| error(key, describe(value), expected))
}

fn integer(object: &impl Fields, key: &str, default: Option<u64>, max: u64) -> Result<u64, ElementsError> {
    let expected = || format!("a whole number from 0 to {max} (or a string holding one)");
    let Some(value) = object.value(key) else {
        return default.ok_or_else(|| error(key, "nothing", format!("{}: {key} is required", expected())));
    };
    let parsed = match value {
        Raw::Number(n) => n.parse::<u64>().ok(),
        other => as_text(other).and_then(|s| s.parse::<u64>().ok()),
    };
    parsed.filter(|v| *v <= max).ok_or_else(|| error(key, describe(value), expected()))
}

fn text<'a>(object: &'a impl Fields, key: &str) -> Result<Option<&'a str>, ElementsError> {
    match object.value(key) {
        None => Ok(None),
        Some(value) => as_text(value).map(Some).ok_or_else(|| error(key, describe(value), "a string")),
    }
}

/// Parses one CelesTrak OMM JSON object.
///
/// Required: `EPOCH`, `MEAN_MOTION`, `ECCENTRICITY`, `INCLINATION`,
/// `RA_OF_ASC_NODE`, `ARG_OF_PERICENTER`, `MEAN_ANOMALY`, `NORAD_CAT_ID`, `BSTAR`.
/// Optional, with their defaults: `OBJECT_NAME`, `OBJECT_ID`,
/// `CLASSIFICATION_TYPE` (U), `EPHEMERIS_TYPE` (0), `ELEMENT_SET_NO` (0),
/// `REV_AT_EPOCH` (0), `MEAN_MOTION_DOT` (0), `MEAN_MOTION_DDOT` (0).
/// Where given, `CENTER_NAME` must be EARTH, `REF_FRAME` TEME, `TIME_SYSTEM`
/// UTC and `MEAN_ELEMENT_THEORY` SGP4. `NORAD_CAT_ID` may have up to nine
/// digits: OMM, unlike the TLE, has room past Alpha-5's 339999.
/// `EPOCH` is UTC, `YYYY-MM-DDThh:mm:ss[.ffffff]` with an optional `Z`. Other
/// keys are ignored unless one is a near miss of a key the object lacks (see the
/// module documentation).
///
/// # Errors
/// An [`ElementsError`] whose `field` is the offending key.
///
/// # Example
/// ```
/// let omm = serde_json::json!({
///     "OBJECT_NAME": "ISS (ZARYA)", "OBJECT_ID": "1998-067A",
///     "EPOCH": "2008-09-20T12:25:40.104192", "MEAN_MOTION": 15.72125391,
///     "ECCENTRICITY": 0.0006703, "INCLINATION": 51.6416, "RA_OF_ASC_NODE": 247.4627,
///     "ARG_OF_PERICENTER": 130.536, "MEAN_ANOMALY": 325.0288, "NORAD_CAT_ID": 25544,
///     "BSTAR": -1.1606e-5, "MEAN_MOTION_DOT": -2.182e-5, "MEAN_MOTION_DDOT": 0
/// });
/// let set = satrack::elements::parse_omm(&omm.to_string())?;
/// assert_eq!(set.norad_id(), 25544);
/// assert_eq!(set.epoch_year, 2008);
/// # Ok::<(), satrack::elements::ElementsError>(())
/// ```
pub fn parse_omm(json: &str) -> Result<ElementSet, ElementsError> {
    let record = JsonRecord::read(json)?;
    record.check_twice()?;
    parse_fields(&record)
}

/// The metadata values SGP4 elements must have, where a record gives them:
/// SGP4's mean elements are TEME, geocentric, and UTC.
const METADATA: [(&str, &str, &str); 4] = [
    ("CENTER_NAME", "EARTH", "EARTH: SGP4 elements are geocentric"),
    ("REF_FRAME", "TEME", "TEME: the frame of SGP4's mean elements"),
    ("TIME_SYSTEM", "UTC", "UTC: the time system of SGP4 epochs"),
    (
        "MEAN_ELEMENT_THEORY",
        "SGP4",
        "SGP4: the only theory this service propagates (SGP4-XP elements need the XP propagator, and \
         SGP or Brouwer elements their own)",
    ),
];

/// Parses one OMM record whose values are JSON numbers or strings, keyed as
/// CelesTrak and CCSDS name them (what every encoding is read into).
pub(super) fn parse_fields(object: &impl Fields) -> Result<ElementSet, ElementsError> {
    object.near_misses().check(object)?;
    for (key, wanted, expected) in METADATA {
        if let Some(found) = text(object, key)?
            && !trim(found).eq_ignore_ascii_case(wanted)
        {
            return Err(error(key, format!("{:?}", shorten(found)), expected));
        }
    }
    let epoch_text = text(object, "EPOCH")?.ok_or_else(|| {
        error("EPOCH", "nothing", "a UTC date-time such as 2023-07-04T11:36:21.893472: EPOCH is required")
    })?;
    // `FromStr` reads `%Y-%m-%dT%H:%M:%S%.f` without parsing a format string
    // for every record of a catalog.
    let epoch = trim(epoch_text);
    let epoch = epoch.strip_suffix('Z').unwrap_or(epoch);
    let datetime = fixed_width_datetime(epoch)
        .or_else(|| epoch.parse::<chrono::NaiveDateTime>().ok())
        .filter(|d| YEARS.contains(&chrono::Datelike::year(d)) && crate::time::leap_second_exists(d))
        .ok_or_else(|| {
            error(
                "EPOCH",
                format!("{:?}", shorten(epoch_text)),
                format!(
                    "a UTC date-time such as 2023-07-04T11:36:21.893472 in the years {}-{} (a 60th second only \
                 where UTC had a leap second)",
                    YEARS.start(),
                    YEARS.end()
                ),
            )
        })?;
    let classification = match text(object, "CLASSIFICATION_TYPE")? {
        None | Some("U") => sgp4::Classification::Unclassified,
        Some("C") => sgp4::Classification::Classified,
        Some("S") => sgp4::Classification::Secret,
        Some(other) => return Err(error("CLASSIFICATION_TYPE", format!("{other:?}"), "U, C or S")),
    };
    let elements = sgp4::Elements {
        object_name: text(object, "OBJECT_NAME")?.map(|s| trim(s).to_owned()),
        international_designator: text(object, "OBJECT_ID")?.map(trim).filter(|s| !s.is_empty()).map(str::to_owned),
        norad_id: integer(object, "NORAD_CAT_ID", None, MAX_NORAD_ID)?,
        classification,
        datetime,
        mean_motion_dot: number(object, "MEAN_MOTION_DOT", Some(0.0))?,
        mean_motion_ddot: number(object, "MEAN_MOTION_DDOT", Some(0.0))?,
        drag_term: number(object, "BSTAR", None)?,
        element_set_number: integer(object, "ELEMENT_SET_NO", Some(0), 9_999)?,
        inclination: number(object, "INCLINATION", None)?,
        right_ascension: number(object, "RA_OF_ASC_NODE", None)?,
        eccentricity: number(object, "ECCENTRICITY", None)?,
        argument_of_perigee: number(object, "ARG_OF_PERICENTER", None)?,
        mean_anomaly: number(object, "MEAN_ANOMALY", None)?,
        mean_motion: number(object, "MEAN_MOTION", None)?,
        revolution_number: integer(object, "REV_AT_EPOCH", Some(0), 99_999)?,
        ephemeris_type: integer(object, "EPHEMERIS_TYPE", Some(0), 9)? as u8,
    };
    check_values(&elements, |_| Place { line: None, columns: None }).map_err(|mut e| {
        e.field = omm_key(&e.field).to_owned();
        e
    })?;
    let day = {
        use chrono::{Datelike, Timelike};
        f64::from(datetime.ordinal())
            + (f64::from(datetime.num_seconds_from_midnight()) + f64::from(datetime.nanosecond()) / 1e9) / 86_400.0
    };
    ElementSet::new(elements, day).map_err(|message| error("EPOCH", message, "an epoch within 1677-2262"))
}

/// `text` as [`chrono::NaiveDateTime`]'s `FromStr` reads it, when it has the
/// shape of nearly every epoch, `YYYY-MM-DDThh:mm:ss` with one to nine
/// decimals of the second or none: read by position, where chrono's parser of
/// any format took a twentieth of an XML catalog's parse. `None` for any other
/// text, a leap second or a date or time out of range, which `FromStr` reads
/// (or refuses) instead.
fn fixed_width_datetime(text: &str) -> Option<chrono::NaiveDateTime> {
    let (whole, fraction) = text.as_bytes().split_at_checked(19)?;
    let number =
        |digits: &[u8]| digits.iter().try_fold(0u32, |n, &d| d.is_ascii_digit().then(|| n * 10 + u32::from(d - b'0')));
    let separators = [(4, b'-'), (7, b'-'), (10, b'T'), (13, b':'), (16, b':')];
    if separators.iter().any(|&(at, separator)| whole[at] != separator) {
        return None;
    }
    let nanosecond = match fraction {
        [] => 0,
        [b'.', decimals @ ..] if (1..=9).contains(&decimals.len()) => {
            number(decimals)? * 10u32.pow(9 - decimals.len() as u32)
        }
        _ => return None,
    };
    let date = chrono::NaiveDate::from_ymd_opt(
        i32::try_from(number(&whole[..4])?).ok()?,
        number(&whole[5..7])?,
        number(&whole[8..10])?,
    )?;
    // Seconds from 0 to 59: a 60th is a leap second, which chrono's own
    // reading keeps as it does.
    let time = chrono::NaiveTime::from_hms_nano_opt(
        number(&whole[11..13])?,
        number(&whole[14..16])?,
        number(&whole[17..19])?,
        nanosecond,
    )?;
    Some(chrono::NaiveDateTime::new(date, time))
}

/// The OMM key of a value-check field name.
fn omm_key(field: &str) -> &str {
    match field {
        "inclination" => "INCLINATION",
        "raan" => "RA_OF_ASC_NODE",
        "arg_perigee" => "ARG_OF_PERICENTER",
        "mean_anomaly" => "MEAN_ANOMALY",
        "eccentricity" => "ECCENTRICITY",
        "mean_motion" => "MEAN_MOTION",
        "mean_motion_dot" => "MEAN_MOTION_DOT",
        "mean_motion_ddot" => "MEAN_MOTION_DDOT",
        "bstar" => "BSTAR",
        "ephemeris_type" => "EPHEMERIS_TYPE",
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_index_is_the_place_in_keys() {
        for (index, key) in KEYS.iter().enumerate() {
            assert_eq!(key_index(key), Some(index), "{key}");
        }
        for other in ["", "EPOCHS", "epoch", "MEAN_MOTION_DDDOT", "CCSDS_OMM_VERS"] {
            assert_eq!(key_index(other), None, "{other}");
        }
    }

    #[test]
    fn fixed_width_datetimes_are_what_chrono_reads() {
        let common = [
            "2023-07-04T11:36:21.893472",
            "2023-07-04T11:36:21",
            "2023-07-04T11:36:21.8",
            "2023-07-04T11:36:21.123456789",
            "2024-02-29T00:00:00.0",
            "0000-01-01T00:00:00",
            "9999-12-31T23:59:59.999999999",
        ];
        for text in common {
            assert!(fixed_width_datetime(text).is_some(), "{text}");
        }
        let others = [
            "2016-12-31T23:59:60",
            "2016-12-31T23:59:60.5",
            "2023-02-29T00:00:00",
            "2023-13-01T00:00:00",
            "2023-00-10T00:00:00",
            "2023-07-32T00:00:00",
            "2023-07-04T24:00:00",
            "2023-07-04T11:60:00",
            "2023-07-04T11:36:21.",
            "2023-07-04T11:36:21.1234567891",
            "2023-07-04T11:36:21,5",
            "2023-07-04 11:36:21",
            "2023-07-04t11:36:21",
            "2023-7-04T11:36:21.5",
            "+2023-07-04T11:36:21",
            "02023-07-04T11:36:21",
            "2023-07-04T11:36:21 ",
            "2023-07-04T11:36:2",
            "2023-07-04T11:36:21.5x",
            "2023-07-04T1:36:21.50",
            "",
        ];
        // Every text above, and each with one byte changed at every place.
        let mut texts: Vec<String> = common.iter().chain(&others).map(|t| t.to_string()).collect();
        for text in common {
            for at in 0..text.len() {
                for byte in [b'0', b'9', b'-', b':', b'.', b'T', b' ', b'+', b'a'] {
                    let mut bytes = text.as_bytes().to_vec();
                    bytes[at] = byte;
                    texts.push(String::from_utf8(bytes).unwrap());
                }
            }
        }
        for text in &texts {
            let chrono = text.parse::<chrono::NaiveDateTime>().ok();
            if let Some(fixed) = fixed_width_datetime(text) {
                assert_eq!(Some(fixed), chrono, "{text}");
            }
        }
        for text in others {
            assert_eq!(fixed_width_datetime(text), None, "{text}");
        }
    }

    #[test]
    fn trim_cuts_what_str_trim_cuts() {
        for text in [
            "",
            " ",
            "a",
            "ab",
            " a",
            "a ",
            "\u{b}a",
            "a\u{b}",
            "\u{c}a\r\n",
            "\u{a0}ISS",
            "ISS\u{a0}",
            "\u{85}x",
            "x\u{3000}",
            "\u{2028}",
            "é",
            "éa",
            "aé",
            "a\u{1f}",
            "\u{0}a",
            "2023-07-04T11:36:21.893472",
        ] {
            assert_eq!(trim(text), text.trim(), "{text:?}");
        }
    }

    /// Numbers in JSON strings are read with the white space around them
    /// (Space-Track's GP objects hold every number as a string), and the same
    /// as JSON numbers.
    #[test]
    fn numbers_in_json_strings_are_trimmed() {
        let mut object = serde_json::json!({
            "OBJECT_NAME": "ISS (ZARYA)", "OBJECT_ID": "1998-067A", "EPOCH": "2023-07-04T11:36:21.893472",
            "MEAN_MOTION": " 15.49533251 ", "ECCENTRICITY": "0.0000584\t", "INCLINATION": 51.6388,
            "RA_OF_ASC_NODE": "239.6867", "ARG_OF_PERICENTER": "94.6274", "MEAN_ANOMALY": "310.4783",
            "NORAD_CAT_ID": " 25544", "BSTAR": "-0.0021640", "MEAN_MOTION_DOT": "-0.00120065", "MEAN_MOTION_DDOT": "0"
        });
        let padded = parse_omm(&object.to_string()).unwrap();
        object["MEAN_MOTION"] = serde_json::json!(15.49533251);
        object["ECCENTRICITY"] = serde_json::json!(0.0000584);
        object["NORAD_CAT_ID"] = serde_json::json!(25544);
        let plain = parse_omm(&object.to_string()).unwrap();
        assert_eq!(padded.norad_id(), 25544);
        assert_eq!(format!("{padded:?}"), format!("{plain:?}"));
    }
}
