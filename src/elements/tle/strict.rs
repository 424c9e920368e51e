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
        ElementsError::new(Some(line1.number), None, "element set", error.to_string(), "a set the SGP4 parser accepts")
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
        ("ephemeris_type", place(line1, 63, 63)),
    ];
    Ok((elements, epoch_day, places))
}
