//! CCSDS Orbit Ephemeris Messages (CCSDS 502.0-B-3, OEM version 2.0) in
//! KVN: a header, one metadata block, then one data line per state; and
//! [`read`], which reads the states of any OEM, KVN or XML.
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
use crate::frames::Vector;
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

/// One state an OEM gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OemState {
    /// The epoch, as UTC.
    pub time: Instant,
    /// Position, km, in the message's frame.
    pub position_km: Vector,
    /// Velocity, km/s.
    pub velocity_km_s: Vector,
}

/// The states of an OEM, all its segments in one frame about the Earth.
#[derive(Debug, Clone, PartialEq)]
pub struct OemStates {
    /// `REF_FRAME`, as written.
    pub frame: String,
    /// The states, in the message's order.
    pub states: Vec<OemState>,
}

/// Why an OEM could not be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum OemReadError {
    /// A line of a KVN message (1-based).
    #[error("line {line}: {message}")]
    Line {
        /// The line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The message as a whole (or an XML message).
    #[error("{0}")]
    Message(String),
}

/// Reads an OEM (CCSDS 502.0-B, versions 1.0 to 3.0) in KVN or, when it
/// starts with `<`, in XML (CCSDS 505.0-B): every segment's states, which
/// must share one `REF_FRAME` about `CENTER_NAME = EARTH`, with epochs in
/// `TIME_SYSTEM` UTC, TAI, TT or GPS (turned into UTC) written as
/// `YYYY-MM-DDThh:mm:ss[.f]` or `YYYY-DDDThh:mm:ss[.f]`. Accelerations and
/// covariance blocks are passed over.
///
/// # Errors
/// [`OemReadError`] naming the line (KVN) or the element (XML).
///
/// # Example
/// ```
/// use satrack::formats::oem::read;
/// let text = "CCSDS_OEM_VERS = 2.0\nCREATION_DATE = 2023-07-05T00:00:00\nORIGINATOR = ME\n\
///             META_START\nOBJECT_NAME = X\nOBJECT_ID = 1998-067A\nCENTER_NAME = EARTH\n\
///             REF_FRAME = GCRF\nTIME_SYSTEM = UTC\nSTART_TIME = 2023-186T00:00:00\n\
///             STOP_TIME = 2023-186T00:01:00\nMETA_STOP\n\
///             2023-186T00:00:00 6778 0 0 0 7.67 0\n2023-07-05T00:01:00.5 6777 460 0 -0.5 7.6 0\n";
/// let oem = read(text)?;
/// assert_eq!((oem.frame.as_str(), oem.states.len()), ("GCRF", 2));
/// assert_eq!(oem.states[1].time.to_string(), "2023-07-05T00:01:00.500Z");
/// # Ok::<(), satrack::formats::oem::OemReadError>(())
/// ```
pub fn read(text: &str) -> Result<OemStates, OemReadError> {
    if text.trim_start().starts_with('<') {
        return read_xml(text);
    }
    let mut reader = Segments::default();
    let mut block = Block::Header;
    for (index, raw) in text.lines().enumerate() {
        let line_number = index + 1;
        let line = raw.trim();
        let error = |message: String| OemReadError::Line { line: line_number, message };
        if line.is_empty() || line.starts_with("COMMENT") {
            continue;
        }
        match (block, line) {
            (_, "META_START") => {
                reader.start().map_err(error)?;
                block = Block::Metadata;
            }
            (Block::Metadata, "META_STOP") => {
                reader.check_metadata().map_err(error)?;
                block = Block::Data;
            }
            (Block::Data, "COVARIANCE_START") => block = Block::Covariance,
            (Block::Covariance, "COVARIANCE_STOP") => block = Block::Data,
            (Block::Covariance, _) => {}
            (Block::Header, _) => {
                if reader.version.is_none() {
                    let version = line.strip_prefix("CCSDS_OEM_VERS").map(|rest| rest.trim_start_matches([' ', '=']));
                    reader.version =
                        Some(version.ok_or_else(|| error("an OEM starts with CCSDS_OEM_VERS".into()))?.to_owned());
                }
            }
            (Block::Metadata, _) => {
                let (key, value) = line.split_once('=').ok_or_else(|| error("expected KEY = VALUE".into()))?;
                reader.metadata(key.trim(), value.trim());
            }
            (Block::Data, _) => {
                let mut fields = line.split_whitespace();
                let epoch = fields.next().unwrap_or_default();
                let numbers: Vec<f64> = fields
                    .map(|f| f.parse::<f64>().ok().filter(|x| x.is_finite()))
                    .collect::<Option<_>>()
                    .ok_or_else(|| error("a state's values are numbers".into()))?;
                if numbers.len() != 6 && numbers.len() != 9 {
                    return Err(error(format!("a state is an epoch and 6 (or 9) numbers, found {}", numbers.len())));
                }
                reader.state(epoch, &numbers[..6]).map_err(error)?;
            }
        }
    }
    if block == Block::Metadata || block == Block::Covariance {
        return Err(OemReadError::Message("the message ends inside a metadata or covariance block".into()));
    }
    reader.finish()
}

/// Where a KVN reader is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Block {
    Header,
    Metadata,
    Data,
    Covariance,
}

/// The segments read so far.
#[derive(Debug, Default)]
struct Segments {
    version: Option<String>,
    frame: Option<String>,
    center: Option<String>,
    time_system: Option<String>,
    /// The first segment's frame, which every other must share.
    first_frame: Option<String>,
    states: Vec<OemState>,
}

impl Segments {
    fn start(&mut self) -> Result<(), String> {
        if self.version.is_none() {
            return Err("an OEM starts with CCSDS_OEM_VERS".into());
        }
        (self.frame, self.center, self.time_system) = (None, None, None);
        Ok(())
    }

    fn metadata(&mut self, key: &str, value: &str) {
        let slot = match key {
            "REF_FRAME" => &mut self.frame,
            "CENTER_NAME" => &mut self.center,
            "TIME_SYSTEM" => &mut self.time_system,
            _ => return,
        };
        *slot = Some(value.to_owned());
    }

    fn check_metadata(&mut self) -> Result<(), String> {
        let frame = self.frame.clone().ok_or("the metadata has no REF_FRAME")?;
        match self.center.as_deref() {
            Some(center) if center.eq_ignore_ascii_case("EARTH") => {}
            other => return Err(format!("CENTER_NAME must be EARTH, found {other:?}")),
        }
        match self.time_system.as_deref() {
            Some("UTC" | "TAI" | "TT" | "GPS") => {}
            other => return Err(format!("TIME_SYSTEM must be UTC, TAI, TT or GPS, found {other:?}")),
        }
        match &self.first_frame {
            Some(first) if *first != frame => Err(format!("a segment in {frame} after one in {first}: one frame")),
            _ => {
                self.first_frame = Some(frame);
                Ok(())
            }
        }
    }

    fn state(&mut self, epoch: &str, numbers: &[f64]) -> Result<(), String> {
        let time = epoch_utc(epoch, self.time_system.as_deref().unwrap_or("UTC"))?;
        self.states.push(OemState {
            time,
            position_km: Vector::new(numbers[0], numbers[1], numbers[2]),
            velocity_km_s: Vector::new(numbers[3], numbers[4], numbers[5]),
        });
        Ok(())
    }

    fn finish(self) -> Result<OemStates, OemReadError> {
        match (self.first_frame, self.states.is_empty()) {
            (Some(frame), false) => Ok(OemStates { frame, states: self.states }),
            _ => Err(OemReadError::Message("the message has no states".into())),
        }
    }
}

/// An OEM epoch in `time_system` as a UTC instant.
fn epoch_utc(text: &str, time_system: &str) -> Result<Instant, String> {
    let bad = || format!("epoch {text:?}: expected YYYY-MM-DDThh:mm:ss[.f] or YYYY-DDDThh:mm:ss[.f]");
    let text = text.strip_suffix('Z').unwrap_or(text);
    let (date, clock) = text.split_once('T').ok_or_else(bad)?;
    let date = match date.split('-').collect::<Vec<_>>()[..] {
        [year, month, day] => chrono::NaiveDate::from_ymd_opt(
            year.parse().map_err(|_| bad())?,
            month.parse().map_err(|_| bad())?,
            day.parse().map_err(|_| bad())?,
        ),
        [year, day] => {
            chrono::NaiveDate::from_yo_opt(year.parse().map_err(|_| bad())?, day.parse().map_err(|_| bad())?)
        }
        _ => None,
    }
    .ok_or_else(bad)?;
    let time = chrono::NaiveTime::parse_from_str(clock, "%H:%M:%S%.f").map_err(|_| bad())?;
    let given = Instant::from_datetime(&date.and_time(time)).ok_or_else(bad)?;
    // TT and GPS to TAI, then TAI to UTC by the leap seconds then in force.
    let tai_offset_s = match time_system {
        "UTC" => return Ok(given),
        "TAI" => 0.0,
        "TT" => -crate::time::TT_MINUS_TAI_S,
        _ => 19.0,
    };
    let tai = given.checked_add_seconds(tai_offset_s).ok_or_else(bad)?;
    let utc = tai.checked_add_seconds(-f64::from(crate::time::tai_minus_utc_s(tai))).ok_or_else(bad)?;
    // Across a leap second the offset is the UTC instant's.
    tai.checked_add_seconds(-f64::from(crate::time::tai_minus_utc_s(utc))).ok_or_else(bad)
}

/// The text of `node`'s child `name`, trimmed.
fn child_text<'a>(node: roxmltree::Node<'a, '_>, name: &str) -> Option<&'a str> {
    node.children().find(|c| c.has_tag_name(name)).and_then(|c| c.text()).map(str::trim)
}

/// An XML OEM's states (CCSDS 505.0-B: `segment`s of `metadata` and
/// `data` with `stateVector`s).
fn read_xml(text: &str) -> Result<OemStates, OemReadError> {
    let document = roxmltree::Document::parse(text).map_err(|e| OemReadError::Message(format!("XML: {e}")))?;
    let message = |m: String| OemReadError::Message(m);
    let mut reader = Segments { version: Some("xml".into()), ..Segments::default() };
    for (k, segment) in document.descendants().filter(|n| n.has_tag_name("segment")).enumerate() {
        let at = |m: String| message(format!("segment {}: {m}", k + 1));
        reader.start().map_err(at)?;
        let metadata =
            segment.children().find(|c| c.has_tag_name("metadata")).ok_or_else(|| at("no metadata".into()))?;
        for key in ["REF_FRAME", "CENTER_NAME", "TIME_SYSTEM"] {
            if let Some(value) = child_text(metadata, key) {
                reader.metadata(key, value);
            }
        }
        reader.check_metadata().map_err(at)?;
        for (i, state) in segment.descendants().filter(|n| n.has_tag_name("stateVector")).enumerate() {
            let at = |m: String| message(format!("segment {}, stateVector {}: {m}", k + 1, i + 1));
            let epoch = child_text(state, "EPOCH").ok_or_else(|| at("no EPOCH".into()))?;
            let mut numbers = [0.0; 6];
            for (slot, key) in numbers.iter_mut().zip(["X", "Y", "Z", "X_DOT", "Y_DOT", "Z_DOT"]) {
                *slot = child_text(state, key)
                    .and_then(|t| t.parse::<f64>().ok())
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| at(format!("{key} is no number")))?;
            }
            reader.state(epoch, &numbers).map_err(at)?;
        }
    }
    reader.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What this module writes reads back: the states, the frame, the
    /// epochs to the microsecond the KVN prints.
    #[test]
    fn a_written_oem_reads_back() {
        let t = Instant::parse_rfc3339("2023-07-05T00:00:00.25Z").unwrap();
        let u = t.checked_add_seconds(60.0).unwrap();
        let states = [
            StateVector { position_km: Vector::new(6778.0, 1.5, -2.0), velocity_km_s: Vector::new(0.1, 7.67, 0.2) },
            StateVector { position_km: Vector::new(6777.0, 460.0, 3.0), velocity_km_s: Vector::new(-0.5, 7.6, 0.0) },
        ];
        let mut out = Vec::new();
        let object = OemObject { name: "X", id: "1998-067A", comment: "a comment" };
        ephemeris(&mut out, &object, t, "GCRF", &[t, u], &states).unwrap();
        let oem = read(std::str::from_utf8(&out).unwrap()).unwrap();
        assert_eq!(oem.frame, "GCRF");
        assert_eq!(oem.states.iter().map(|s| s.time).collect::<Vec<_>>(), [t, u]);
        for (read, written) in oem.states.iter().zip(&states) {
            assert_eq!((read.position_km, read.velocity_km_s), (written.position_km, written.velocity_km_s));
        }
    }

    /// XML, two segments, TAI and GPS epochs (37 s and 18 s from UTC in
    /// 2023), a covariance block passed over; and what is refused.
    #[test]
    fn xml_time_systems_and_refusals() {
        let xml = r#"<?xml version="1.0" encoding="UTF-8"?>
<oem id="CCSDS_OEM_VERS" version="2.0"><header><CREATION_DATE>2023-07-05T00:00:00</CREATION_DATE>
<ORIGINATOR>ME</ORIGINATOR></header><body><segment><metadata><OBJECT_NAME>X</OBJECT_NAME>
<OBJECT_ID>1998-067A</OBJECT_ID><CENTER_NAME>EARTH</CENTER_NAME><REF_FRAME>EME2000</REF_FRAME>
<TIME_SYSTEM>TAI</TIME_SYSTEM></metadata><data><stateVector><EPOCH>2023-07-05T00:00:37</EPOCH>
<X>6778</X><Y>0</Y><Z>0</Z><X_DOT>0</X_DOT><Y_DOT>7.67</Y_DOT><Z_DOT>0</Z_DOT></stateVector></data></segment>
<segment><metadata><CENTER_NAME>EARTH</CENTER_NAME><REF_FRAME>EME2000</REF_FRAME><TIME_SYSTEM>GPS</TIME_SYSTEM>
</metadata><data><stateVector><EPOCH>2023-186T00:01:18</EPOCH><X>6777</X><Y>460</Y><Z>0</Z>
<X_DOT>-0.5</X_DOT><Y_DOT>7.6</Y_DOT><Z_DOT>0</Z_DOT></stateVector></data></segment></body></oem>"#;
        let oem = read(xml).unwrap();
        assert_eq!(oem.frame, "EME2000");
        let times: Vec<String> = oem.states.iter().map(|s| s.time.to_string()).collect();
        assert_eq!(times, ["2023-07-05T00:00:00.000Z", "2023-07-05T00:01:00.000Z"]);

        let kvn = "CCSDS_OEM_VERS = 2.0\nMETA_START\nCENTER_NAME = EARTH\nREF_FRAME = TEME\nTIME_SYSTEM = TT\n\
                   META_STOP\n2023-07-05T00:01:09.184 6778 0 0 0 7.67 0\nCOVARIANCE_START\n1 2 3\nCOVARIANCE_STOP\n";
        assert_eq!(read(kvn).unwrap().states[0].time.to_string(), "2023-07-05T00:00:00.000Z");
        for (text, why) in [
            (kvn.replace("EARTH", "MOON"), "CENTER_NAME"),
            (kvn.replace("TT\n", "TDB\n"), "TIME_SYSTEM"),
            (kvn.replace(" 7.67 0\n", " 7.67\n"), "6 (or 9)"),
            (kvn.replace("6778", "x"), "numbers"),
            (kvn.replace("CCSDS_OEM_VERS = 2.0\n", ""), "CCSDS_OEM_VERS"),
            (kvn.replace("META_STOP\n2023-07-05T00:01:09.184 6778 0 0 0 7.67 0\n", "META_STOP\n"), "no states"),
            (
                format!("{kvn}META_START\nCENTER_NAME = EARTH\nREF_FRAME = GCRF\nTIME_SYSTEM = UTC\nMETA_STOP\n"),
                "one frame",
            ),
            (kvn.replace("2023-07-05T00:01:09.184", "2023-13-05T00:01:09"), "epoch"),
        ] {
            let error = read(&text).unwrap_err().to_string();
            assert!(error.contains(why), "{why}: {error}");
        }
        assert!(read("<oem><unclosed>").is_err());
    }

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
