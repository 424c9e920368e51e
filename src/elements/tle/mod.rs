//! Two- and three-line element sets: grouping lines into sets, strict
//! column-exact validation (then the `sgp4` crate's own parser), and lenient
//! whitespace-separated reading for hand-written sets.

use super::limits::{CatalogError, Collector, ReadLimits};
use super::{ElementSet, ElementsError, Place, check_values, epoch_datetime, epoch_day_expected};
use crate::time::shorten;

/// Line length of a column-exact TLE line.
const LINE_LENGTH: usize = 69;

/// One element set of a catalog: its 0-based position among the sets, the line its
/// first line stands on, and the set or the reason it was refused.
#[derive(Debug, Clone)]
pub struct CatalogEntry {
    /// 0-based position of the set in the catalog.
    pub index: usize,
    /// 1-based line number of the set's first line (its name line for a 3LE),
    /// where the catalog is text.
    pub first_line: Option<usize>,
    /// The parsed set, or why it was refused.
    pub result: Result<ElementSet, ElementsError>,
}

/// What the strict and lenient readers return: the elements, the epoch day as
/// written, and where each value-checked field stands.
type Parsed = (sgp4::Elements, f64, Vec<(&'static str, Place)>);

/// A non-blank input line with trailing white space removed.
#[derive(Debug, Clone, Copy)]
struct Line<'a> {
    number: usize,
    text: &'a str,
    /// Length before trailing white space was removed (a CR excepted).
    padded_len: usize,
}

fn non_blank_lines(text: &str) -> impl Iterator<Item = Line<'_>> {
    text.split('\n')
        .enumerate()
        .map(|(index, raw)| Line {
            number: index + 1,
            text: raw.trim_end(),
            padded_len: raw.strip_suffix('\r').unwrap_or(raw).len(),
        })
        .filter(|line| !line.text.is_empty())
}

/// Parses exactly one element set: an optional name line, line 1 and line 2.
///
/// `strict` enforces the column rules and checksums; `false` reads
/// whitespace-separated fields (see the crate docs). Blank lines around the set,
/// CRLF line ends and trailing spaces are accepted in both modes.
///
/// # Errors
/// An [`ElementsError`] naming the line, columns, field, what was found and what was
/// expected: for missing or extra lines, a bad character, length, field format,
/// checksum, catalog number mismatch or out-of-range value.
///
/// # Example
/// ```
/// let iss = "ISS (ZARYA)\n\
///     1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  2927\n\
///     2 25544  51.6416 247.4627 0006703 130.5360 325.0288 15.72125391563537";
/// let set = satrack::elements::parse_tle(iss, true)?;
/// assert_eq!(set.norad_id(), 25544);
/// assert_eq!(set.name(), Some("ISS (ZARYA)"));
/// # Ok::<(), satrack::elements::ElementsError>(())
/// ```
pub fn parse_tle(text: &str, strict: bool) -> Result<ElementSet, ElementsError> {
    // Four lines are one too many: the rest are only counted.
    let mut all = non_blank_lines(text);
    let lines: Vec<Line<'_>> = all.by_ref().take(4).collect();
    let count = lines.len() + all.count();
    let expected = "one element set: an optional name line, then line 1 and line 2";
    match lines.as_slice() {
        [] => Err(ElementsError::new(None, None, "tle", "no lines", expected)),
        [only] => Err(ElementsError::new(
            Some(only.number),
            None,
            "element set",
            "a single line",
            format!("{expected} (line 2 is missing)"),
        )),
        [line1, line2] => parse_set(None, *line1, *line2, strict),
        [name, line1, line2] => parse_set(Some(*name), *line1, *line2, strict),
        [_, _, _, extra, ..] => Err(ElementsError::new(
            Some(extra.number),
            None,
            "element set",
            format!("{count} non-blank lines"),
            format!("{expected}; send catalogs to /v1/positions"),
        )),
    }
}

/// Splits a catalog of 2LE and 3LE sets (mixed freely) and parses every set.
///
/// A set is a line starting with `1` followed by a line starting with `2`, with the
/// line before them as its name when that line is neither. A line that belongs to
/// no set is reported as an entry of its own, and parsing goes on after it.
pub fn parse_catalog(text: &str, strict: bool) -> Vec<CatalogEntry> {
    read_catalog(text, strict, ReadLimits::unbounded()).unwrap_or_default()
}

/// [`parse_catalog`] within `limits`: at most `max_sets` entries (sets and
/// lines that are no set), the token looked at as the lines are read.
///
/// # Errors
/// [`CatalogError::TooManySets`] at the first entry past the limit, before it
/// is parsed; [`CatalogError::Cancelled`] once the token is raised.
///
/// # Example
/// ```
/// use satrack::elements::{CatalogError, ReadLimits, read_catalog};
/// let set = "1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  2927\n\
///            2 25544  51.6416 247.4627 0006703 130.5360 325.0288 15.72125391563537\n";
/// let limits = ReadLimits { max_sets: 2, ..ReadLimits::unbounded() };
/// assert_eq!(read_catalog(&set.repeat(2), true, limits.clone())?.len(), 2);
/// assert_eq!(read_catalog(&set.repeat(3), true, limits).err(), Some(CatalogError::TooManySets { limit: 2 }));
/// # Ok::<(), CatalogError>(())
/// ```
pub fn read_catalog(text: &str, strict: bool, limits: ReadLimits) -> Result<Vec<CatalogEntry>, CatalogError> {
    let starts =
        |line: Option<&Line<'_>>, digit: u8| line.is_some_and(|line| line.text.as_bytes().first() == Some(&digit));
    let mut lines = non_blank_lines(text);
    // The next three lines: a set is decided on them.
    let mut window: std::collections::VecDeque<Line<'_>> = lines.by_ref().take(3).collect();
    let mut collector = Collector::new(limits);
    while let Some(&first) = window.front() {
        collector.room()?;
        let index = collector.next_index();
        let (consumed, result) = if starts(window.front(), b'1') && starts(window.get(1), b'2') {
            (2, parse_set(None, window[0], window[1], strict))
        } else if starts(window.get(1), b'1') && starts(window.get(2), b'2') {
            (3, parse_set(Some(window[0]), window[1], window[2], strict))
        } else {
            (
                1,
                Err(ElementsError::new(
                    Some(first.number),
                    None,
                    "element set",
                    format!("{:?}", shorten(first.text)),
                    "a name line, or line 1 followed by line 2",
                )),
            )
        };
        collector.push(CatalogEntry { index, first_line: Some(first.number), result });
        window.drain(..consumed);
        window.extend(lines.by_ref().take(consumed));
    }
    Ok(collector.finish())
}

fn parse_set(
    name: Option<Line<'_>>,
    line1: Line<'_>,
    line2: Line<'_>,
    strict: bool,
) -> Result<ElementSet, ElementsError> {
    let name = name.map(|line| parse_name(line, strict)).transpose()?;
    let (elements, epoch_day, places) =
        if strict { strict::parse(name, line1, line2)? } else { lenient::parse(name, line1, line2)? };
    check_values(&elements, |field| {
        places.iter().find(|(name, _)| *name == field).map(|(_, place)| place.clone()).unwrap_or(Place {
            line: Some(if field == "ephemeris_type" { line1 } else { line2 }.number),
            columns: None,
        })
    })?;
    ElementSet::new(elements, epoch_day)
        .map_err(|message| ElementsError::new(Some(line1.number), None, "epoch", message, "an epoch within 1677-2262"))
}

fn parse_name(line: Line<'_>, strict: bool) -> Result<String, ElementsError> {
    if strict {
        check_characters(line, "name", printable_ascii, "printable ASCII only")?;
    }
    let name = line.text.strip_prefix("0 ").unwrap_or(line.text).trim();
    Ok(name.to_owned())
}

/// Every character of the line `allowed`, else an error naming the first other
/// one (a non-breaking space pasted from a web page is the usual culprit).
fn check_characters(
    line: Line<'_>,
    field: &str,
    allowed: impl Fn(char) -> bool,
    expected: &str,
) -> Result<(), ElementsError> {
    match line.text.chars().enumerate().find(|(_, c)| !allowed(*c)) {
        None => Ok(()),
        Some((index, c)) => Err(ElementsError::new(
            Some(line.number),
            Some((index + 1, index + 1)),
            field,
            format!("the character U+{:04X} {:?}", u32::from(c), c),
            expected,
        )),
    }
}

/// Strict lines: printable ASCII only, no control characters.
fn printable_ascii(c: char) -> bool {
    (' '..='~').contains(&c)
}

/// 2-digit TLE years: 57–99 are 1957–1999, 00–56 are 2000–2056.
fn full_year(two_digits: u32) -> i32 {
    if two_digits < 57 { 2000 + two_digits as i32 } else { 1900 + two_digits as i32 }
}

/// `[+-]?digits[.digits]` with at least one digit: no exponent, NaN or infinity.
fn is_decimal(text: &str) -> bool {
    let unsigned = text.strip_prefix(['+', '-']).unwrap_or(text);
    let (whole, fraction) = unsigned.split_once('.').unwrap_or((unsigned, ""));
    !(whole.is_empty() && fraction.is_empty())
        && whole.bytes().all(|b| b.is_ascii_digit())
        && fraction.bytes().all(|b| b.is_ascii_digit())
}

/// Alpha-5 catalog numbers: 5 digits, or a capital letter other than I and O
/// followed by 4 digits (A = 10, …, Z = 33: `T0000` is 270000).
fn parse_catalog_number(text: &str) -> Option<u64> {
    let bytes = text.as_bytes();
    let (first, rest) = bytes.split_first()?;
    if rest.is_empty() || !rest.iter().all(u8::is_ascii_digit) {
        return None;
    }
    if bytes.len() == 5 && first.is_ascii_uppercase() && !matches!(first, b'I' | b'O') {
        // A-H are 10-17, J-N 18-22, P-Z 23-33: the alphabet without I and O.
        let skipped = u64::from(*first > b'I') + u64::from(*first > b'O');
        let leading = u64::from(first - b'A') + 10 - skipped;
        Some(leading * 10_000 + text[1..].parse::<u64>().ok()?)
    } else if first.is_ascii_digit() {
        text.parse().ok()
    } else {
        None
    }
}

const CATALOG_EXPECTED: &str =
    "a catalog number: up to 5 digits, or Alpha-5 (a capital letter other than I and O, then 4 digits)";

pub(crate) mod strict;

mod lenient;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checksum_counts_minus_as_one() {
        let line = b"1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  292";
        assert_eq!(strict::checksum(line), 7);
    }

    #[test]
    fn alpha5_numbers() {
        assert_eq!(parse_catalog_number("T0000"), Some(270_000));
        assert_eq!(parse_catalog_number("A0001"), Some(100_001));
        assert_eq!(parse_catalog_number("Z9999"), Some(339_999));
        assert_eq!(parse_catalog_number("I0000"), None);
        assert_eq!(parse_catalog_number("O0000"), None);
        assert_eq!(parse_catalog_number("t0000"), None);
        assert_eq!(parse_catalog_number("25544"), Some(25_544));
    }

    #[test]
    fn lenient_splits_mean_motion_from_revolution_number() {
        let set = parse_tle(
            "1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  2927\n\
             2 25544  51.6416 247.4627 0006703 130.5360 325.0288 15.72125391563537",
            false,
        )
        .unwrap();
        assert_eq!(set.elements.mean_motion, 15.72125391);
        assert_eq!(set.elements.revolution_number, 56353);
        assert_eq!(set.elements.element_set_number, 292);
        assert_eq!(set.elements.drag_term, -0.11606e-4);
    }
}
