//! Pass schedules as iCalendar (RFC 5545): one `VEVENT` per pass, from AOS
//! to LOS.
//!
//! An iCalendar time has whole seconds, so an event starts at the second of
//! AOS (rounded down) and ends at the second after LOS (rounded up): it
//! covers the whole pass. Its `SUMMARY` names the satellite and the highest
//! elevation; its `DESCRIPTION` gives AOS, TCA and LOS with their azimuths,
//! the highest elevation, the station and how the pass can be seen by eye,
//! angles to 0.1° and times to the second.
//!
//! Each event's `UID` is made of the NORAD number, the station and the minute
//! of AOS, so a schedule downloaded again (or from newer elements, which
//! move AOS by seconds) updates the events a calendar has rather than adding
//! them twice. Two passes of one satellite over one station never start in
//! the same minute: they are an orbit apart.
//!
//! Lines end in CRLF, are folded at 75 octets (never inside a UTF-8
//! character), and text values escape `\`, `;`, `,` and line breaks.
//!
//! # Example
//! ```
//! use satrack::formats::ics::fold;
//! let mut out = Vec::new();
//! fold(&mut out, &format!("DESCRIPTION:{}", "x".repeat(80)));
//! assert_eq!(out.split(|&b| b == b'\n').next().unwrap().len(), 76); // 75 octets and CR
//! ```

use std::io::{self, Write};

use super::csv::PassRecord;
use super::visibility_name;
use crate::passes::{Pass, VisibilityType};
use crate::time::Instant;

/// The longest line, octets, without its CRLF (RFC 5545 §3.1).
const MAX_LINE_OCTETS: usize = 75;

/// Writes a calendar of the passes `records`, in the order given, made at
/// `created` (every event's `DTSTAMP`). `station` names the station of the
/// records that have no `station_id` (a single-station schedule), in their
/// UIDs and descriptions.
///
/// # Errors
/// `out`'s.
pub fn passes(
    out: &mut dyn Write,
    created: Instant,
    station: &str,
    records: impl Iterator<Item = PassRecord>,
) -> io::Result<()> {
    let mut text = Vec::with_capacity(2048);
    for line in [
        "BEGIN:VCALENDAR",
        "VERSION:2.0",
        "PRODID:-//satrack//pass schedule//EN",
        "CALSCALE:GREGORIAN",
        "METHOD:PUBLISH",
    ] {
        fold(&mut text, line);
    }
    out.write_all(&text)?;
    let stamp = basic(created);
    for record in records {
        text.clear();
        event(&mut text, &record, station, &stamp);
        out.write_all(&text)?;
    }
    out.write_all(b"END:VCALENDAR\r\n")
}

fn event(text: &mut Vec<u8>, record: &PassRecord, default_station: &str, stamp: &str) {
    let pass = &record.pass;
    let station = record.station_id.as_deref().unwrap_or(default_station);
    let satellite = match &record.name {
        Some(name) => name.clone(),
        None => format!("NORAD {}", record.norad_id),
    };
    let start = Instant::from_unix_nanos(pass.aos.unix_nanos().div_euclid(NANOS) * NANOS);
    let end = Instant::from_unix_nanos(pass.los.unix_nanos().div_euclid(NANOS) * NANOS);
    let end = if end == pass.los { end } else { Instant::from_unix_nanos(end.unix_nanos().saturating_add(NANOS)) };
    let minute = Instant::from_unix_nanos(pass.aos.unix_nanos().div_euclid(60 * NANOS) * 60 * NANOS);
    fold(text, "BEGIN:VEVENT");
    let uid = format!("{}-{}-{}@satrack", record.norad_id, uid_part(station), &basic(minute)[..13]);
    fold(text, &format!("UID:{}", escape(&uid)));
    fold(text, &format!("DTSTAMP:{stamp}"));
    fold(text, &format!("DTSTART:{}", basic(start)));
    fold(text, &format!("DTEND:{}", basic(end)));
    let summary = format!("{satellite} pass, max {:.1}°", pass.max_elevation_deg);
    fold(text, &format!("SUMMARY:{}", escape(&summary)));
    fold(text, &format!("DESCRIPTION:{}", escape(&description(pass, &satellite, record.norad_id, station))));
    // A pass takes no one's time: it shows as free.
    fold(text, "TRANSP:TRANSPARENT");
    fold(text, "END:VEVENT");
}

const NANOS: i64 = 1_000_000_000;

/// The lines of a pass's description.
fn description(pass: &Pass, satellite: &str, norad_id: u64, station: &str) -> String {
    let clock = |t: Instant| t.to_rfc3339_tenth_millis()[11..19].to_owned();
    let mut lines = vec![
        format!("{satellite} (NORAD {norad_id}) over {station}"),
        format!("Max elevation: {:.1}°", pass.max_elevation_deg),
        format!(
            "AOS: {} UTC, azimuth {:.1}°{}",
            clock(pass.aos),
            pass.aos_azimuth_deg,
            if pass.aos_at_window_start { " (in progress at the window start)" } else { "" }
        ),
        format!("TCA: {} UTC, azimuth {:.1}°", clock(pass.tca), pass.tca_azimuth_deg),
        format!(
            "LOS: {} UTC, azimuth {:.1}°{}",
            clock(pass.los),
            pass.los_azimuth_deg,
            if pass.los_at_window_end { " (still in progress at the window end)" } else { "" }
        ),
        format!("Duration: {:.0} s", pass.los.seconds_since(pass.aos)),
    ];
    if let Some(v) = &pass.visibility {
        lines.push(format!("Visibility: {}", visibility_name(v.kind)));
        if v.kind == VisibilityType::Visible {
            for w in &v.windows {
                let mut line = format!(
                    "Visible from {} UTC to {} UTC, highest {:.1}° at azimuth {:.1}°",
                    clock(w.start),
                    clock(w.end),
                    w.highest_elevation_deg,
                    w.highest_azimuth_deg
                );
                if let Some(m) = w.brightest_magnitude {
                    line.push_str(&format!(", magnitude {m:.1}"));
                }
                lines.push(line);
            }
        }
        if let Some(t) = v.shadow_entry {
            lines.push(format!("Enters shadow: {} UTC", clock(t)));
        }
        if let Some(t) = v.shadow_exit {
            lines.push(format!("Leaves shadow: {} UTC", clock(t)));
        }
    }
    lines.join("\n")
}

/// `time` in iCalendar's UTC form, `20230705T004610Z`, to the second (rounded down).
fn basic(time: Instant) -> String {
    time.to_datetime().format("%Y%m%dT%H%M%SZ").to_string()
}

/// A station's name as part of a UID: letters, digits, `-`, `_` and `.` as
/// they are, every other byte as `%XX`, so that two names never meet.
fn uid_part(station: &str) -> String {
    let mut part = String::with_capacity(station.len());
    for b in station.bytes() {
        if b.is_ascii_alphanumeric() || matches!(b, b'-' | b'_' | b'.') {
            part.push(char::from(b));
        } else {
            part.push_str(&format!("%{b:02X}"));
        }
    }
    part
}

/// `value` as an iCalendar TEXT value (RFC 5545 §3.3.11).
fn escape(value: &str) -> String {
    let mut text = String::with_capacity(value.len());
    let mut chars = value.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' => text.push_str("\\\\"),
            ';' => text.push_str("\\;"),
            ',' => text.push_str("\\,"),
            '\n' => text.push_str("\\n"),
            // CRLF is one line break; a lone CR is one too.
            '\r' => {
                chars.next_if_eq(&'\n');
                text.push_str("\\n");
            }
            c if c.is_control() => {}
            c => text.push(c),
        }
    }
    text
}

/// Appends the content line `line` and its CRLF, folded (RFC 5545 §3.1):
/// past 75 octets it goes on after a CRLF and a space, never inside a UTF-8
/// character.
pub fn fold(text: &mut Vec<u8>, line: &str) {
    let mut octets = 0;
    for c in line.chars() {
        let width = c.len_utf8();
        if octets + width > MAX_LINE_OCTETS {
            text.extend_from_slice(b"\r\n ");
            octets = 1;
        }
        let mut buffer = [0; 4];
        text.extend_from_slice(c.encode_utf8(&mut buffer).as_bytes());
        octets += width;
    }
    text.extend_from_slice(b"\r\n");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folded_lines_are_75_octets_at_most_and_unfold_to_the_line() {
        let line = format!("SUMMARY:{}", "é°x".repeat(40));
        let mut text = Vec::new();
        fold(&mut text, &line);
        let text = String::from_utf8(text).expect("never split inside a character");
        for physical in text.split("\r\n").filter(|l| !l.is_empty()) {
            assert!(physical.len() <= MAX_LINE_OCTETS, "{} octets: {physical}", physical.len());
        }
        assert_eq!(text.replace("\r\n ", "").trim_end(), line);
    }

    #[test]
    fn text_values_are_escaped() {
        assert_eq!(escape("a,b;c\\d\ne\r\nf\rg"), "a\\,b\\;c\\\\d\\ne\\nf\\ng");
        assert_eq!(escape("bell\u{7}"), "bell");
    }

    #[test]
    fn station_names_keep_uids_apart() {
        assert_eq!(uid_part("poa"), "poa");
        assert_eq!(uid_part("a b"), "a%20b");
        assert_ne!(uid_part("a b"), uid_part("a%20b"));
    }
}
