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
    let norad_id_2 =
        parse_catalog_number(token.text).ok_or_else(|| r2.error(Some(token), "catalog number", CATALOG_EXPECTED))?;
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
            (&token.text[..cut], Some(Token { text: &token.text[cut..], first: token.first + cut, last: token.last }))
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
