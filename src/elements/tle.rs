//! Two- and three-line element sets: grouping lines into sets, strict
//! column-exact validation (then the `sgp4` crate's own parser), and lenient
//! whitespace-separated reading for hand-written sets.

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
    /// 1-based line number of the set's first line (its name line for a 3LE).
    pub first_line: usize,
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

fn non_blank_lines(text: &str) -> Vec<Line<'_>> {
    text.split('\n')
        .enumerate()
        .map(|(index, raw)| Line {
            number: index + 1,
            text: raw.trim_end(),
            padded_len: raw.strip_suffix('\r').unwrap_or(raw).len(),
        })
        .filter(|line| !line.text.is_empty())
        .collect()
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
    let lines = non_blank_lines(text);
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
            format!("{} non-blank lines", lines.len()),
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
    let lines = non_blank_lines(text);
    let starts =
        |line: Option<&Line<'_>>, digit: u8| line.is_some_and(|line| line.text.as_bytes().first() == Some(&digit));
    let mut entries = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let index = entries.len();
        let (consumed, result) = if starts(lines.get(i), b'1') && starts(lines.get(i + 1), b'2') {
            (2, parse_set(None, lines[i], lines[i + 1], strict))
        } else if starts(lines.get(i + 1), b'1') && starts(lines.get(i + 2), b'2') {
            (3, parse_set(Some(lines[i]), lines[i + 1], lines[i + 2], strict))
        } else {
            let line = lines[i];
            (
                1,
                Err(ElementsError::new(
                    Some(line.number),
                    None,
                    "element set",
                    format!("{:?}", shorten(line.text)),
                    "a name line, or line 1 followed by line 2",
                )),
            )
        };
        entries.push(CatalogEntry { index, first_line: lines[i].number, result });
        i += consumed;
    }
    entries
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
        places
            .iter()
            .find(|(name, _)| *name == field)
            .map(|(_, place)| place.clone())
            .unwrap_or(Place { line: Some(line2.number), columns: None })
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

pub(crate) mod strict {
    //! Column-exact validation: every field is checked against its format here, so
    //! that the crate's parser, called last, only ever sees well-formed lines.

    use super::*;

    /// What a field must look like.
    #[derive(Clone, Copy)]
    enum Format {
        Char(u8),
        Space,
        Catalog,
        Classification,
        Designator,
        Digits,
        /// Right-aligned digits, leading blanks allowed.
        Number,
        /// Leading blanks, then a decimal number.
        Decimal,
        /// Sign or blank, then digits: the mantissa of an assumed-decimal field.
        Mantissa,
        /// Sign or blank, then one digit: the exponent of an assumed-decimal field.
        Exponent,
        /// A digit, or a blank read as 0 (older sets leave the ephemeris type empty).
        DigitOrBlank,
    }

    struct Field {
        name: &'static str,
        first: usize,
        last: usize,
        format: Format,
        expected: &'static str,
    }

    const fn field(name: &'static str, first: usize, last: usize, format: Format, expected: &'static str) -> Field {
        Field { name, first, last, format, expected }
    }

    const SPACE: &str = "a blank between fields";
    const DECIMAL: &str = "a decimal number such as 51.6416";
    const MANTISSA: &str = "a sign or blank and 5 digits with an assumed leading decimal point, e.g. -11606";
    const EXPONENT: &str = "a sign (or blank) and one exponent digit, e.g. -4";

    #[rustfmt::skip]
    const LINE1: &[Field] = &[
        field("line number", 1, 1, Format::Char(b'1'), "'1' (line 1 must come before line 2)"),
        field("separator", 2, 2, Format::Space, SPACE),
        field("catalog number", 3, 7, Format::Catalog, CATALOG_EXPECTED),
        field("classification", 8, 8, Format::Classification, "U, C or S"),
        field("separator", 9, 9, Format::Space, SPACE),
        field("international designator", 10, 17, Format::Designator,
              "launch year (2 digits), launch number (3 digits) and piece (1-3 letters), or blanks"),
        field("separator", 18, 18, Format::Space, SPACE),
        field("epoch year", 19, 20, Format::Digits, "2 digits (57-99 = 1957-1999, 00-56 = 2000-2056)"),
        field("epoch day", 21, 32, Format::Decimal, "the day of year with fraction, DDD.DDDDDDDD"),
        field("separator", 33, 33, Format::Space, SPACE),
        field("mean_motion_dot", 34, 43, Format::Decimal, "a decimal number such as -.00002182"),
        field("separator", 44, 44, Format::Space, SPACE),
        field("mean_motion_ddot", 45, 50, Format::Mantissa, MANTISSA),
        field("mean_motion_ddot", 51, 52, Format::Exponent, EXPONENT),
        field("separator", 53, 53, Format::Space, SPACE),
        field("bstar", 54, 59, Format::Mantissa, MANTISSA),
        field("bstar", 60, 61, Format::Exponent, EXPONENT),
        field("separator", 62, 62, Format::Space, SPACE),
        field("ephemeris type", 63, 63, Format::DigitOrBlank, "a digit"),
        field("separator", 64, 64, Format::Space, SPACE),
        field("element set number", 65, 68, Format::Number, "up to 4 digits, right-aligned"),
    ];

    #[rustfmt::skip]
    const LINE2: &[Field] = &[
        field("line number", 1, 1, Format::Char(b'2'), "'2' (line 2 must follow line 1)"),
        field("separator", 2, 2, Format::Space, SPACE),
        field("catalog number", 3, 7, Format::Catalog, CATALOG_EXPECTED),
        field("separator", 8, 8, Format::Space, SPACE),
        field("inclination", 9, 16, Format::Decimal, DECIMAL),
        field("separator", 17, 17, Format::Space, SPACE),
        field("raan", 18, 25, Format::Decimal, DECIMAL),
        field("separator", 26, 26, Format::Space, SPACE),
        field("eccentricity", 27, 33, Format::Digits, "7 digits with an assumed leading decimal point, e.g. 0006703"),
        field("separator", 34, 34, Format::Space, SPACE),
        field("arg_perigee", 35, 42, Format::Decimal, DECIMAL),
        field("separator", 43, 43, Format::Space, SPACE),
        field("mean_anomaly", 44, 51, Format::Decimal, DECIMAL),
        field("separator", 52, 52, Format::Space, SPACE),
        field("mean_motion", 53, 63, Format::Decimal, "revolutions per day, NN.NNNNNNNN"),
        field("revolution number", 64, 68, Format::Number, "up to 5 digits, right-aligned"),
    ];

    fn matches(format: Format, text: &str) -> bool {
        let bytes = text.as_bytes();
        let digits = |b: &[u8]| !b.is_empty() && b.iter().all(u8::is_ascii_digit);
        match format {
            Format::Char(c) => bytes == [c],
            Format::Space => bytes == b" ",
            Format::Catalog => parse_catalog_number(text.trim_start()).is_some(),
            Format::Classification => matches!(bytes, [b'U' | b'C' | b'S']),
            Format::Designator => {
                text.trim().is_empty()
                    || (digits(&bytes[..5])
                        && bytes[5].is_ascii_uppercase()
                        && bytes[6..].iter().all(|b| b.is_ascii_uppercase() || *b == b' '))
            }
            Format::Digits => digits(bytes),
            Format::Number => digits(text.trim_start().as_bytes()),
            Format::Decimal => is_decimal(text.trim_start()),
            Format::Mantissa => matches!(bytes[0], b' ' | b'+' | b'-') && digits(&bytes[1..]),
            Format::Exponent => matches!(bytes[0], b' ' | b'+' | b'-') && digits(&bytes[1..]),
            Format::DigitOrBlank => matches!(bytes, [b'0'..=b'9' | b' ']),
        }
    }

    /// Checks one line's characters, length, fields and checksum.
    fn check_line(line: Line<'_>, fields: &[Field]) -> Result<(), ElementsError> {
        check_characters(line, "character", printable_ascii, "printable ASCII only")?;
        let text = line.text;
        if text.len() == LINE_LENGTH - 1 && line.padded_len >= LINE_LENGTH {
            let computed = checksum(text.as_bytes());
            return Err(ElementsError::new(
                Some(line.number),
                Some((LINE_LENGTH, LINE_LENGTH)),
                "checksum",
                "' ' (a blank)",
                format!("the digit {computed}, the sum mod 10 of columns 1-68 (digits, '-' = 1)"),
            ));
        }
        if text.len() != LINE_LENGTH {
            // The columns that are missing, or the ones past column 69.
            let columns =
                if text.len() > LINE_LENGTH { (LINE_LENGTH + 1, text.len()) } else { (text.len() + 1, LINE_LENGTH) };
            return Err(ElementsError::new(
                Some(line.number),
                Some(columns),
                "line length",
                format!("{} characters", text.len()),
                format!("exactly {LINE_LENGTH} characters (use strict: false for hand-written sets)"),
            ));
        }
        for field in fields {
            let value = &text[field.first - 1..field.last];
            if !matches(field.format, value) {
                let hint = if field.name == "catalog number" && value.bytes().any(|b| b.is_ascii_lowercase()) {
                    " (Alpha-5 letters are capitals)"
                } else {
                    ""
                };
                return Err(ElementsError::new(
                    Some(line.number),
                    Some((field.first, field.last)),
                    field.name,
                    format!("{value:?}"),
                    format!("{}{hint}", field.expected),
                ));
            }
        }
        let found = text.as_bytes()[LINE_LENGTH - 1];
        let computed = checksum(&text.as_bytes()[..LINE_LENGTH - 1]);
        if !found.is_ascii_digit() {
            return Err(ElementsError::new(
                Some(line.number),
                Some((LINE_LENGTH, LINE_LENGTH)),
                "checksum",
                format!("{:?}", found as char),
                format!("the digit {computed}, the sum mod 10 of columns 1-68 (digits, '-' = 1)"),
            ));
        }
        if found - b'0' != computed {
            return Err(ElementsError::new(
                Some(line.number),
                Some((LINE_LENGTH, LINE_LENGTH)),
                "checksum",
                format!("{}", found as char),
                format!("{computed}, the computed sum mod 10 of columns 1-68 (digits, '-' = 1)"),
            ));
        }
        Ok(())
    }

    /// The NORAD checksum of columns 1–68: the sum of the digits, '-' counting 1
    /// and everything else 0, modulo 10 (thesis Table 2).
    pub fn checksum(columns: &[u8]) -> u8 {
        let sum: u32 = columns
            .iter()
            .map(|&b| match b {
                b'0'..=b'9' => u32::from(b - b'0'),
                b'-' => 1,
                _ => 0,
            })
            .sum();
        (sum % 10) as u8
    }

    pub(super) fn parse(name: Option<String>, line1: Line<'_>, line2: Line<'_>) -> Result<Parsed, ElementsError> {
        check_line(line1, LINE1)?;
        check_line(line2, LINE2)?;
        let catalog = |line: Line<'_>| parse_catalog_number(line.text[2..7].trim_start());
        if catalog(line1) != catalog(line2) {
            return Err(ElementsError::new(
                Some(line2.number),
                Some((3, 7)),
                "catalog number",
                format!("{:?}", &line2.text[2..7]),
                format!("{:?}, the catalog number of line 1", &line1.text[2..7]),
            ));
        }
        let year = full_year(line1.text[18..20].parse().unwrap_or_default());
        let day_text = line1.text[20..32].trim_start();
        // The format check above guarantees a decimal here.
        let epoch_day: f64 = day_text.parse().unwrap_or(f64::NAN);
        let datetime = epoch_datetime(year, day_text).ok_or_else(|| {
            ElementsError::new(
                Some(line1.number),
                Some((21, 32)),
                "epoch day",
                format!("{day_text:?}"),
                epoch_day_expected(year),
            )
        })?;
        let mut bytes1 = line1.text.as_bytes().to_vec();
        // A blank ephemeris type means 0; '0' adds nothing to the checksum.
        if bytes1[62] == b' ' {
            bytes1[62] = b'0';
        }
        let mut elements = sgp4::Elements::from_tle(name, &bytes1, line2.text.as_bytes()).map_err(|error| {
            ElementsError::new(
                Some(line1.number),
                None,
                "element set",
                error.to_string(),
                "a set the SGP4 parser accepts",
            )
        })?;
        // Exact to the nanosecond; the crate's own conversion may be 1 ns off.
        elements.datetime = datetime;
        let place = |line: Line<'_>, first, last| Place { line: Some(line.number), columns: Some((first, last)) };
        let places = vec![
            ("inclination", place(line2, 9, 16)),
            ("raan", place(line2, 18, 25)),
            ("eccentricity", place(line2, 27, 33)),
            ("arg_perigee", place(line2, 35, 42)),
            ("mean_anomaly", place(line2, 44, 51)),
            ("mean_motion", place(line2, 53, 63)),
            ("mean_motion_dot", place(line1, 34, 43)),
            ("mean_motion_ddot", place(line1, 45, 52)),
            ("bstar", place(line1, 54, 61)),
        ];
        Ok((elements, epoch_day, places))
    }
}

mod lenient {
    //! Whitespace-separated fields, checksums ignored. Every line is taken to end in
    //! its checksum digit, as TLE lines do, so the last token's last digit is not
    //! part of the element set number or revolution number.

    use super::*;

    /// A whitespace-separated token and its 1-based columns.
    #[derive(Clone, Copy)]
    struct Token<'a> {
        text: &'a str,
        first: usize,
        last: usize,
    }

    fn tokens(text: &str) -> Vec<Token<'_>> {
        let mut tokens = Vec::new();
        let mut start = None;
        for (index, c) in text.char_indices().chain([(text.len(), ' ')]) {
            match (c.is_whitespace(), start) {
                (false, None) => start = Some(index),
                (true, Some(first)) => {
                    tokens.push(Token { text: &text[first..index], first: first + 1, last: index });
                    start = None;
                }
                _ => {}
            }
        }
        tokens
    }

    struct Reader<'a> {
        line: Line<'a>,
        tokens: Vec<Token<'a>>,
        next: usize,
        places: Vec<(&'static str, Place)>,
    }

    impl<'a> Reader<'a> {
        fn new(line: Line<'a>) -> Result<Self, ElementsError> {
            let allowed = |c: char| c.is_ascii() && (!c.is_ascii_control() || c == '\t');
            check_characters(line, "character", allowed, "ASCII letters, digits, signs, points and blanks")?;
            Ok(Self { line, tokens: tokens(line.text), next: 0, places: Vec::new() })
        }

        fn error(&self, token: Option<Token<'_>>, field: &str, expected: &str) -> ElementsError {
            match token {
                Some(token) => ElementsError::new(
                    Some(self.line.number),
                    Some((token.first, token.last)),
                    field,
                    format!("{:?}", shorten(token.text)),
                    expected,
                ),
                None => ElementsError::new(Some(self.line.number), None, field, "the end of the line", expected),
            }
        }

        fn peek(&self) -> Option<Token<'a>> {
            self.tokens.get(self.next).copied()
        }

        fn take(&mut self, field: &'static str, expected: &str) -> Result<Token<'a>, ElementsError> {
            let token = self.peek().ok_or_else(|| self.error(None, field, expected))?;
            self.next += 1;
            self.places.push((field, Place { line: Some(self.line.number), columns: Some((token.first, token.last)) }));
            Ok(token)
        }

        fn decimal(&mut self, field: &'static str, expected: &str) -> Result<f64, ElementsError> {
            let token = self.take(field, expected)?;
            decimal_value(token.text).ok_or_else(|| self.error(Some(token), field, expected))
        }

        /// `±NNNNN±N` with an assumed leading decimal point, or a plain decimal.
        fn exponent(&mut self, field: &'static str) -> Result<f64, ElementsError> {
            let expected = "a mantissa and exponent such as -11606-4, or a decimal number";
            let token = self.take(field, expected)?;
            exponent_value(token.text).ok_or_else(|| self.error(Some(token), field, expected))
        }

        /// The trailing number-and-checksum token(s), all optional.
        fn remaining(&self) -> &[Token<'a>] {
            &self.tokens[self.next.min(self.tokens.len())..]
        }
    }

    fn decimal_value(text: &str) -> Option<f64> {
        is_decimal(text).then(|| text.parse().ok()).flatten()
    }

    fn exponent_value(text: &str) -> Option<f64> {
        if text.contains('.') {
            return decimal_value(text);
        }
        let split = text.len().checked_sub(2)?;
        let (mantissa, exponent) = text.split_at(split);
        let (sign, digits) = match mantissa.as_bytes().first()? {
            b'-' => (-1.0, &mantissa[1..]),
            b'+' => (1.0, &mantissa[1..]),
            _ => (1.0, mantissa),
        };
        if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        if !matches!(exponent.as_bytes(), [b'+' | b'-', b'0'..=b'9']) {
            return None;
        }
        let mantissa: f64 = format!("0.{digits}").parse().ok()?;
        let exponent: i32 = exponent.parse().ok()?;
        Some(sign * mantissa * 10f64.powi(exponent))
    }

    /// A number-and-checksum token: all its digits but the last, or 0.
    fn without_checksum(reader: &Reader<'_>, token: Token<'_>, field: &str) -> Result<u64, ElementsError> {
        let expected = "digits ending in the line's checksum digit";
        if token.text.is_empty() || !token.text.bytes().all(|b| b.is_ascii_digit()) {
            return Err(reader.error(Some(token), field, expected));
        }
        let number = &token.text[..token.text.len() - 1];
        if number.is_empty() { Ok(0) } else { number.parse().map_err(|_| reader.error(Some(token), field, expected)) }
    }

    fn line_number(reader: &mut Reader<'_>, digit: &'static str) -> Result<(), ElementsError> {
        let expected =
            if digit == "1" { "'1' (line 1 must come before line 2)" } else { "'2' (line 2 must follow line 1)" };
        let token = reader.take("line number", expected)?;
        if token.text != digit {
            return Err(reader.error(Some(token), "line number", expected));
        }
        Ok(())
    }

    pub(super) fn parse(name: Option<String>, line1: Line<'_>, line2: Line<'_>) -> Result<Parsed, ElementsError> {
        let mut r1 = Reader::new(line1)?;
        let mut r2 = Reader::new(line2)?;
        line_number(&mut r1, "1")?;
        line_number(&mut r2, "2")?;

        let token = r1.take("catalog number", CATALOG_EXPECTED)?;
        let (number, classification) = match token.text.as_bytes().last() {
            Some(b'U') => (&token.text[..token.text.len() - 1], sgp4::Classification::Unclassified),
            Some(b'C') => (&token.text[..token.text.len() - 1], sgp4::Classification::Classified),
            Some(b'S') => (&token.text[..token.text.len() - 1], sgp4::Classification::Secret),
            _ => (token.text, sgp4::Classification::Unclassified),
        };
        let norad_id =
            parse_catalog_number(number).ok_or_else(|| r1.error(Some(token), "catalog number", CATALOG_EXPECTED))?;

        let designator = match r1.peek() {
            Some(token) if !token.text.contains('.') => {
                r1.next += 1;
                let text = token.text;
                let year: Option<u32> = text.get(..2).and_then(|y| y.parse().ok());
                match (year, text.get(2..)) {
                    (Some(year), Some(rest)) if !rest.is_empty() => Some(format!("{}-{rest}", full_year(year))),
                    _ => {
                        return Err(r1.error(
                            Some(token),
                            "international designator",
                            "launch year (2 digits), launch number and piece, e.g. 98067A",
                        ));
                    }
                }
            }
            _ => None,
        };

        let epoch_expected = "the epoch as YYDDD.DDDDDDDD (2-digit year, day of year with fraction)";
        let token = r1.take("epoch", epoch_expected)?;
        let (whole, _) = token.text.split_once('.').unwrap_or((token.text, ""));
        if whole.len() != 5 || !is_decimal(token.text) || token.text.starts_with(['+', '-']) {
            return Err(r1.error(Some(token), "epoch", epoch_expected));
        }
        let year = full_year(whole[..2].parse().unwrap_or_default());
        let epoch_day: f64 = token.text[2..].parse().unwrap_or(f64::NAN);
        let datetime = epoch_datetime(year, &token.text[2..])
            .ok_or_else(|| r1.error(Some(token), "epoch day", &epoch_day_expected(year)))?;

        let mean_motion_dot = r1.decimal("mean_motion_dot", "a decimal number such as -.00002182")?;
        let mean_motion_ddot = r1.exponent("mean_motion_ddot")?;
        let drag_term = r1.exponent("bstar")?;
        let (ephemeris_type, element_set_number) = match *r1.remaining() {
            [] => (0, 0),
            [only] if only.text.len() == 1 => (only.text.parse().unwrap_or(0), 0),
            [only] => (0, without_checksum(&r1, only, "element set number")?),
            [kind, number] => {
                let kind = kind.text.parse::<u8>().map_err(|_| r1.error(Some(kind), "ephemeris type", "a digit"))?;
                (kind, without_checksum(&r1, number, "element set number")?)
            }
            [_, _, extra, ..] => {
                return Err(r1.error(Some(extra), "line 1", "no more fields after the element set number"));
            }
        };

        let token = r2.take("catalog number", CATALOG_EXPECTED)?;
        let norad_id_2 = parse_catalog_number(token.text)
            .ok_or_else(|| r2.error(Some(token), "catalog number", CATALOG_EXPECTED))?;
        if norad_id_2 != norad_id {
            return Err(r2.error(Some(token), "catalog number", &format!("{norad_id}, the catalog number of line 1")));
        }
        let degrees = "a decimal number of degrees";
        let inclination = r2.decimal("inclination", degrees)?;
        let right_ascension = r2.decimal("raan", degrees)?;
        let expected = "digits with an assumed leading decimal point (0006703), or a decimal";
        let token = r2.take("eccentricity", expected)?;
        let eccentricity = if token.text.contains('.') {
            decimal_value(token.text)
        } else if token.text.bytes().all(|b| b.is_ascii_digit()) {
            format!("0.{}", token.text).parse().ok()
        } else {
            None
        }
        .ok_or_else(|| r2.error(Some(token), "eccentricity", expected))?;
        let argument_of_perigee = r2.decimal("arg_perigee", degrees)?;
        let mean_anomaly = r2.decimal("mean_anomaly", degrees)?;

        // Column-exact lines run the revolution number into the mean motion
        // (columns 53-63 then 64-68): a mean motion has 8 decimals at most.
        let expected = "revolutions per day, NN.NNNNNNNN";
        let token = r2.take("mean_motion", expected)?;
        let (motion_text, rest) = match token.text.split_once('.') {
            Some((whole, fraction)) if fraction.len() > 8 => {
                let cut = whole.len() + 1 + 8;
                (
                    &token.text[..cut],
                    Some(Token { text: &token.text[cut..], first: token.first + cut, last: token.last }),
                )
            }
            _ => (token.text, None),
        };
        let mean_motion = decimal_value(motion_text).ok_or_else(|| r2.error(Some(token), "mean_motion", expected))?;
        let mut numbers = rest.into_iter().chain(r2.remaining().iter().copied());
        let revolution_number = match (numbers.next(), numbers.next()) {
            (None, _) => 0,
            (Some(number), None) => without_checksum(&r2, number, "revolution number")?,
            (Some(_), Some(extra)) => {
                return Err(r2.error(Some(extra), "line 2", "no more fields after the revolution number"));
            }
        };

        let mut places = r1.places;
        places.extend(r2.places);
        let elements = sgp4::Elements {
            object_name: name,
            international_designator: designator,
            norad_id,
            classification,
            datetime,
            mean_motion_dot,
            mean_motion_ddot,
            drag_term,
            element_set_number,
            inclination,
            right_ascension,
            eccentricity,
            argument_of_perigee,
            mean_anomaly,
            mean_motion,
            revolution_number,
            ephemeris_type,
        };
        Ok((elements, epoch_day, places))
    }
}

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
