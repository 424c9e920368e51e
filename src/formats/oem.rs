//! CCSDS Orbit Ephemeris Messages (CCSDS 502.0-B-3, OEM version 2.0) in
//! KVN: a header, one metadata block, then one data line per state.
//!
//! The states are SGP4's own, in TEME about the Earth's centre, time-tagged in
//! UTC: `REF_FRAME = TEME`, `CENTER_NAME = EARTH`, `TIME_SYSTEM = UTC`.
//! Positions are in km and velocities in km/s, the units the standard
//! prescribes, so the numbers are the JSON's `position_teme_km` and
//! `velocity_teme_km_s` as they are. Epochs are CCSDS ASCII time code A
//! (`2023-07-05T00:00:00.000`, the `Z` left to `TIME_SYSTEM`), with the
//! JSON's digits of the second.
//!
//! A KVN message is ASCII text: any other character of a name becomes `?`,
//! and so do control characters, which would end its line.
//!
//! # Example
//! ```
//! use satrack::formats::oem::{OemObject, ephemeris};
//! use satrack::propagate::StateVector;
//! use satrack::time::Instant;
//! let t = Instant::parse_rfc3339("2023-07-05T00:00:00Z")?;
//! let state = StateVector { position_km: [6778.0, 0.0, 0.0].into(), velocity_km_s: [0.0, 7.67, 0.0].into() };
//! let object = OemObject { name: "ISS (ZARYA)", id: "1998-067A", comment: "SGP4" };
//! let mut out = Vec::new();
//! ephemeris(&mut out, &object, t, "TEME", &[t], &[state])?;
//! let text = String::from_utf8(out)?;
//! assert!(text.starts_with("CCSDS_OEM_VERS = 2.0\n"));
//! assert!(text.ends_with("\n2023-07-05T00:00:00.000 6778.0 0.0 0.0 0.0 7.67 0.0\n"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::io::{self, Write};

use super::{push_display, push_f64};
use crate::propagate::StateVector;
use crate::time::Instant;

/// The object a message is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OemObject<'a> {
    /// `OBJECT_NAME`: the satellite's name.
    pub name: &'a str,
    /// `OBJECT_ID`: its international designator (`1998-067A`), the value
    /// the standard recommends, or what names it where that is not known.
    pub id: &'a str,
    /// A `COMMENT` on where the states come from (one line).
    pub comment: &'a str,
}

/// Writes an OEM of the `states` at `times` (as many, in increasing time
/// order as the standard has them) in `frame` (`TEME` or `GCRF`, the
/// standard's names), made at `created`.
///
/// `START_TIME` and `STOP_TIME` are the first and the last time; no times
/// write the header and metadata of an empty span at `created`.
///
/// # Errors
/// `out`'s.
pub fn ephemeris(
    out: &mut dyn Write,
    object: &OemObject<'_>,
    created: Instant,
    frame: &str,
    times: &[Instant],
    states: &[StateVector],
) -> io::Result<()> {
    let start = times.first().copied().unwrap_or(created);
    let stop = times.last().copied().unwrap_or(start);
    let mut text = Vec::with_capacity(1024);
    text.extend_from_slice(b"CCSDS_OEM_VERS = 2.0\n");
    keyword_free(&mut text, "COMMENT", |t| ascii(t, object.comment));
    keyword(&mut text, "CREATION_DATE", |t| epoch(t, created));
    text.extend_from_slice(b"ORIGINATOR = SATRACK\n\nMETA_START\n");
    keyword(&mut text, "OBJECT_NAME", |t| ascii(t, object.name));
    keyword(&mut text, "OBJECT_ID", |t| ascii(t, object.id));
    text.extend_from_slice(b"CENTER_NAME = EARTH\n");
    keyword(&mut text, "REF_FRAME", |t| ascii(t, frame));
    text.extend_from_slice(b"TIME_SYSTEM = UTC\n");
    keyword(&mut text, "START_TIME", |t| epoch(t, start));
    keyword(&mut text, "STOP_TIME", |t| epoch(t, stop));
    text.extend_from_slice(b"META_STOP\n\n");
    out.write_all(&text)?;
    for (&time, state) in times.iter().zip(states) {
        text.clear();
        epoch(&mut text, time);
        for x in state.position_km.iter().chain(state.velocity_km_s.iter()) {
            text.push(b' ');
            push_f64(&mut text, *x);
        }
        text.push(b'\n');
        out.write_all(&text)?;
    }
    Ok(())
}

/// A line of `name`, a space and `value` (a comment has no `=`).
fn keyword_free(text: &mut Vec<u8>, name: &str, value: impl FnOnce(&mut Vec<u8>)) {
    text.extend_from_slice(name.as_bytes());
    text.push(b' ');
    value(text);
    text.push(b'\n');
}

/// A KVN line: `name = value`.
pub(super) fn keyword(text: &mut Vec<u8>, name: &str, value: impl FnOnce(&mut Vec<u8>)) {
    text.extend_from_slice(name.as_bytes());
    text.extend_from_slice(b" = ");
    value(text);
    text.push(b'\n');
}

/// `time` as the JSON prints it, without its `Z`.
fn epoch(text: &mut Vec<u8>, time: Instant) {
    push_display(text, time);
    if text.last() == Some(&b'Z') {
        text.pop();
    }
}

/// `value` as KVN text: ASCII on one line, `UNKNOWN` when empty.
pub(super) fn ascii(text: &mut Vec<u8>, value: &str) {
    let value = value.trim();
    if value.is_empty() {
        text.extend_from_slice(b"UNKNOWN");
    }
    text.extend(value.chars().map(|c| if c.is_ascii() && !c.is_ascii_control() { c as u8 } else { b'?' }));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_ascii_on_one_line() {
        let mut text = Vec::new();
        ascii(&mut text, " Ünïcode\nname ");
        assert_eq!(text, b"?n?code?name");
    }

    #[test]
    fn an_empty_ephemeris_spans_its_creation() {
        let t = Instant::parse_rfc3339("2023-07-05T00:00:00Z").unwrap();
        let mut out = Vec::new();
        ephemeris(&mut out, &OemObject { name: "", id: "25544", comment: "" }, t, "TEME", &[], &[]).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert!(text.contains("\nOBJECT_NAME = UNKNOWN\n"), "{text}");
        assert!(
            text.contains("\nSTART_TIME = 2023-07-05T00:00:00.000\nSTOP_TIME = 2023-07-05T00:00:00.000\n"),
            "{text}"
        );
    }
}
