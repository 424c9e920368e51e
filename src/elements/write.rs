//! Writing an element set: as a TLE's two lines and as a CelesTrak OMM JSON
//! object, the forms every tracker reads (a fit's answer).

use super::{ElementSet, tle_checksum};
use crate::time::Instant;

/// The set as TLE lines 1 and 2 with their checksums; `None` when a value
/// does not fit the columns: a NORAD number above 99999, a mean motion of
/// 100 rev/day or more, an epoch outside 1957–2056, or B* of 1 or more.
///
/// The TLE's columns round: the epoch to 1e-8 day, the angles to 1e-4°, the
/// eccentricity to 1e-7, the mean motion to 1e-8 rev/day and B* to five
/// digits, which moves a LEO position by some metres; the OMM keeps them all.
///
/// # Example
/// ```
/// use satrack::elements::{parse_tle, write::tle_lines};
/// let text = "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
///             2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";
/// let [line1, line2] = tle_lines(&parse_tle(text, true)?).unwrap();
/// assert_eq!(format!("{line1}\n{line2}"), text);
/// # Ok::<(), satrack::elements::ElementsError>(())
/// ```
pub fn tle_lines(set: &ElementSet) -> Option<[String; 2]> {
    let e = &set.elements;
    if e.norad_id > 99_999 || !(0.0..100.0).contains(&e.mean_motion) || !(1957..=2056).contains(&set.epoch_year) {
        return None;
    }
    let classification = match e.classification {
        sgp4::Classification::Unclassified => 'U',
        sgp4::Classification::Classified => 'C',
        sgp4::Classification::Secret => 'S',
    };
    let designator = e.international_designator.as_deref().map_or_else(String::new, tle_designator);
    // The epoch to the column's 1e-8 day (864 µs) first, so that a rounding
    // into the next day or year carries into the year too.
    const STEP_NANOS: i64 = 864_000;
    let nanos = set.epoch.unix_nanos();
    let rounded = Instant::from_unix_nanos((nanos + STEP_NANOS / 2).div_euclid(STEP_NANOS) * STEP_NANOS);
    let (year, day) = rounded.year_and_day();
    let day = format!("{day:012.8}");
    let line1 = format!(
        "1 {:05}{} {:<8} {:02}{} {} {} {} {} {:>4}",
        e.norad_id,
        classification,
        designator,
        year % 100,
        day,
        first_derivative(e.mean_motion_dot)?,
        exponent(e.mean_motion_ddot)?,
        exponent(e.drag_term)?,
        e.ephemeris_type,
        e.element_set_number % 10_000,
    );
    let eccentricity = format!("{:.7}", e.eccentricity);
    let line2 = format!(
        "2 {:05} {:>8} {:>8} {} {:>8} {:>8} {:>11}{:>5}",
        e.norad_id,
        angle(e.inclination, 180.0),
        angle(e.right_ascension, 360.0),
        eccentricity.get(2..)?,
        angle(e.argument_of_perigee, 360.0),
        angle(e.mean_anomaly, 360.0),
        format!("{:.8}", e.mean_motion),
        e.revolution_number % 100_000,
    );
    let with_checksum = |line: String| format!("{line}{}", tle_checksum(line.as_bytes()));
    Some([with_checksum(line1), with_checksum(line2)])
}

/// An angle to four decimals, wrapped into [0, `range`) but for the
/// inclination's closed range.
fn angle(degrees: f64, range: f64) -> String {
    let text = format!("{degrees:.4}");
    if range == 360.0 && text == "360.0000" { "0.0000".into() } else { text }
}

/// `1998-067A` as columns 10–17 take it, `98067A`; another designator as it is.
fn tle_designator(designator: &str) -> String {
    let bytes = designator.as_bytes();
    if designator.len() >= 9 && bytes[4] == b'-' && designator[..4].bytes().all(|b| b.is_ascii_digit()) {
        format!("{}{}", &designator[2..4], &designator[5..])
    } else {
        designator.to_owned()
    }
}

/// ṅ/2 in columns 34–43: a sign and eight decimals without the leading 0.
fn first_derivative(value: f64) -> Option<String> {
    let text = format!("{:.8}", value.abs());
    let digits = text.strip_prefix('0')?;
    Some(format!("{}{digits}", if value < 0.0 { '-' } else { ' ' }))
}

/// A value as the TLE's assumed-decimal exponent fields write it, ±DDDDD±E
/// for ±0.DDDDD × 10^±E; below 1e-10 (its smallest) written as zero.
fn exponent(value: f64) -> Option<String> {
    let sign = if value < 0.0 { '-' } else { ' ' };
    if value.abs() < 1e-10 {
        return Some(" 00000+0".into());
    }
    // value = 0.DDDDD × 10^p with the mantissa's five digits rounded.
    let mut p = value.abs().log10().floor() as i32 + 1;
    let mut mantissa = (value.abs() / 10f64.powi(p - 5)).round() as u64;
    if mantissa >= 100_000 {
        (mantissa, p) = (mantissa / 10, p + 1);
    }
    if !(-9..=9).contains(&p) {
        return None;
    }
    Some(format!("{sign}{mantissa:05}{}{}", if p < 0 { '-' } else { '+' }, p.abs()))
}

/// The set as a CelesTrak OMM JSON object (the keys satrack reads, the
/// values unrounded).
pub fn omm_json(set: &ElementSet) -> serde_json::Value {
    let e = &set.elements;
    serde_json::json!({
        "OBJECT_NAME": e.object_name.clone().unwrap_or_default(),
        "OBJECT_ID": e.international_designator.clone().unwrap_or_default(),
        "EPOCH": set.epoch.to_datetime().naive_utc().format("%Y-%m-%dT%H:%M:%S%.6f").to_string(),
        "MEAN_MOTION": e.mean_motion,
        "ECCENTRICITY": e.eccentricity,
        "INCLINATION": e.inclination,
        "RA_OF_ASC_NODE": e.right_ascension,
        "ARG_OF_PERICENTER": e.argument_of_perigee,
        "MEAN_ANOMALY": e.mean_anomaly,
        "EPHEMERIS_TYPE": e.ephemeris_type,
        "CLASSIFICATION_TYPE": match e.classification {
            sgp4::Classification::Unclassified => "U",
            sgp4::Classification::Classified => "C",
            sgp4::Classification::Secret => "S",
        },
        "NORAD_CAT_ID": e.norad_id,
        "ELEMENT_SET_NO": e.element_set_number,
        "REV_AT_EPOCH": e.revolution_number,
        "BSTAR": e.drag_term,
        "MEAN_MOTION_DOT": e.mean_motion_dot,
        "MEAN_MOTION_DDOT": e.mean_motion_ddot,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::parse_tle;

    /// Every set of the 2023 active catalog (CelesTrak's lines) written back
    /// gives its own two lines, but where the catalog writes a zero exponent
    /// field as `00000-0` (this writer's is `00000+0`, with its checksum).
    #[test]
    fn the_catalogs_sets_write_back_as_their_lines() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/catalog/active-2023-07-04.txt");
        let text = std::fs::read_to_string(path).unwrap();
        let lines: Vec<&str> = text.lines().map(str::trim_end).collect();
        let (mut compared, mut differ) = (0, Vec::new());
        for set in lines.chunks(3) {
            let [name, line1, line2] = set else { continue };
            let parsed = parse_tle(&format!("{name}\n{line1}\n{line2}"), true).unwrap();
            let [ours1, ours2] = tle_lines(&parsed).unwrap();
            let canonical = |line: &str| {
                let body = line[..68].replace(" 00000-0", " 00000+0");
                format!("{body}{}", tle_checksum(body.as_bytes()))
            };
            if ours1 != canonical(line1) || ours2 != canonical(line2) {
                differ.push(format!("{line1}\n{ours1}\n{line2}\n{ours2}"));
            }
            compared += 1;
        }
        assert_eq!(compared, 8_109);
        assert!(differ.is_empty(), "{} differ, e.g.\n{}", differ.len(), differ[0]);
    }
}
