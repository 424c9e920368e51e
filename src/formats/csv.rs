//! CSV (RFC 4180): a header row whose names carry the units, then one record
//! per sample, pass or satellite, every record ended by CRLF.
//!
//! The columns of a document depend on the request only, never on the data:
//! a column the request asked for is there in every record, empty where JSON
//! has `null` (a magnitude in the umbra). Text fields are quoted only where
//! RFC 4180 needs it (a comma, a double quote, CR or LF), with `""` for `"`.
//! A text field that a spreadsheet would run as a formula (one that begins
//! with `=`, `+`, `-`, `@`, a tab or a CR: a satellite's name or a station's
//! id is the client's own text) is written as text, with a `'` before it and
//! quoted (OWASP's rule against CSV injection, CWE-1236); numbers are numbers
//! and are written as they are.
//!
//! Records are written by hand into one reused buffer, each number with the
//! formatter serde_json uses, and handed to the output a record at a time:
//! 100,000 ephemeris points take 0.76× their JSON's time this way, and 1.17×
//! through the `csv` crate's `Writer` (the `ephemeris_encoding_100k` bench).
//!
//! # Example
//! ```
//! use satrack::formats::csv::CsvWriter;
//! let mut out = Vec::new();
//! let mut csv = CsvWriter::new(&mut out, &["name", "alt_km"])?;
//! csv.text("ISS, ZARYA");
//! csv.number(417.5);
//! csv.end_record()?;
//! assert_eq!(out, b"name,alt_km\r\n\"ISS, ZARYA\",417.5\r\n");
//! # Ok::<(), std::io::Error>(())
//! ```

use std::io::{self, Write};

use super::{illumination_name, push_display, push_f64, visibility_name};
use crate::catalog::{CatalogFailure, CatalogPosition, CatalogSighting};
use crate::doppler::Doppler;
use crate::ephemeris::{EphemerisPoint, Lighting, StateFrames};
use crate::frames::LookAngles;
use crate::light::shadow::Illumination;
use crate::passes::{Pass, Refraction};
use crate::propagate::StateVector;
use crate::time::Instant;

/// A CSV document being written, one record at a time.
pub struct CsvWriter<'a> {
    out: &'a mut dyn Write,
    record: Vec<u8>,
    fields: usize,
}

impl<'a> CsvWriter<'a> {
    /// A document on `out` whose header row, written now, is `header`.
    ///
    /// # Errors
    /// `out`'s.
    pub fn new(out: &'a mut dyn Write, header: &[&str]) -> io::Result<Self> {
        let mut csv = Self { out, record: Vec::with_capacity(512), fields: 0 };
        for name in header {
            csv.text(name);
        }
        csv.end_record()?;
        Ok(csv)
    }

    fn separate(&mut self) {
        if self.fields > 0 {
            self.record.push(b',');
        }
        self.fields += 1;
    }

    /// A text field, quoted where RFC 4180 needs it, and made text where a
    /// spreadsheet would run it (see the module documentation).
    pub fn text(&mut self, text: &str) {
        self.separate();
        let formula = text.starts_with(['=', '+', '-', '@', '\t', '\r']);
        if formula || text.bytes().any(|b| matches!(b, b',' | b'"' | b'\r' | b'\n')) {
            self.record.push(b'"');
            if formula {
                self.record.push(b'\'');
            }
            for piece in text.split_inclusive('"') {
                self.record.extend_from_slice(piece.as_bytes());
                if piece.ends_with('"') {
                    self.record.push(b'"');
                }
            }
            self.record.push(b'"');
        } else {
            self.record.extend_from_slice(text.as_bytes());
        }
    }

    /// A number as JSON prints it; empty if it is not finite.
    pub fn number(&mut self, value: f64) {
        self.separate();
        push_f64(&mut self.record, value);
    }

    /// A number, or an empty field for `None`.
    pub fn optional(&mut self, value: Option<f64>) {
        match value {
            Some(value) => self.number(value),
            None => self.empty(),
        }
    }

    /// An integer.
    pub fn integer(&mut self, value: u64) {
        self.separate();
        push_display(&mut self.record, value);
    }

    /// `true` or `false`.
    pub fn boolean(&mut self, value: bool) {
        self.text(if value { "true" } else { "false" });
    }

    /// A time as the JSON answers print it: RFC 3339 in UTC, milliseconds at least.
    pub fn time(&mut self, time: Instant) {
        self.separate();
        push_display(&mut self.record, time);
    }

    /// An empty field.
    pub fn empty(&mut self) {
        self.separate();
    }

    /// Ends the record (CRLF) and writes it.
    ///
    /// # Errors
    /// `out`'s.
    pub fn end_record(&mut self) -> io::Result<()> {
        self.record.extend_from_slice(b"\r\n");
        self.out.write_all(&self.record)?;
        self.record.clear();
        self.fields = 0;
        Ok(())
    }
}

/// The columns of an ephemeris besides those every one has.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EphemerisColumns {
    /// Look angles and the observer's Sun elevation and phase angle.
    pub observer: bool,
    /// The visual magnitude (with an observer).
    pub magnitude: bool,
    /// The Doppler of a link at this frequency, Hz (with an observer).
    pub frequency_hz: Option<f64>,
    /// Which states: TEME, ECEF, GCRF.
    pub frames: StateFrames,
    /// The observer's refraction: with one, `elevation_deg` is the apparent
    /// elevation and `geometric_elevation_deg` follows the look angles.
    pub refraction: Refraction,
}

/// The columns of a state in TEME, ECEF and GCRF.
const TEME: [&str; 6] = ["x_teme_km", "y_teme_km", "z_teme_km", "vx_teme_km_s", "vy_teme_km_s", "vz_teme_km_s"];
const ECEF: [&str; 6] = ["x_ecef_km", "y_ecef_km", "z_ecef_km", "vx_ecef_km_s", "vy_ecef_km_s", "vz_ecef_km_s"];
const GCRF: [&str; 6] = ["x_gcrf_km", "y_gcrf_km", "z_gcrf_km", "vx_gcrf_km_s", "vy_gcrf_km_s", "vz_gcrf_km_s"];
const LOOK: [&str; 4] = ["azimuth_deg", "elevation_deg", "range_km", "range_rate_km_s"];
const DOPPLER: [&str; 4] = ["doppler_factor", "doppler_shift_hz", "received_frequency_hz", "uplink_frequency_hz"];

/// Writes an ephemeris, one record per point with its lighting, in the order given.
///
/// The columns are those of the JSON points: `time_utc`, the states in the
/// frames asked (`x_teme_km` … `vz_teme_km_s`, `x_ecef_km` …, `x_gcrf_km` …;
/// a point's GCRF state is the third of its item), `lat_deg`, `lon_deg`, `alt_km`; with
/// an observer `azimuth_deg`, `elevation_deg`, `range_km`, `range_rate_km_s`
/// (and `geometric_elevation_deg` with refraction);
/// `illumination`, `sunlit_fraction`; with an observer `sun_elevation_deg`,
/// `phase_angle_deg`, then `magnitude` and the Doppler columns as `columns` asks.
///
/// # Errors
/// `out`'s.
pub fn ephemeris(
    out: &mut dyn Write,
    columns: EphemerisColumns,
    points: impl Iterator<Item = (EphemerisPoint, Lighting, Option<StateVector>)>,
) -> io::Result<()> {
    let frames = columns.frames;
    let mut header = vec!["time_utc"];
    for (asked, names) in [(frames.teme, TEME), (frames.ecef, ECEF), (frames.gcrf, GCRF)] {
        if asked {
            header.extend(names);
        }
    }
    header.extend(["lat_deg", "lon_deg", "alt_km"]);
    let refracted = columns.refraction != Refraction::None;
    if columns.observer {
        header.extend(LOOK);
        if refracted {
            header.push("geometric_elevation_deg");
        }
    }
    header.extend(["illumination", "sunlit_fraction"]);
    if columns.observer {
        header.extend(["sun_elevation_deg", "phase_angle_deg"]);
        if columns.magnitude {
            header.push("magnitude");
        }
        if columns.frequency_hz.is_some() {
            header.extend(DOPPLER);
        }
    }
    let mut csv = CsvWriter::new(out, &header)?;
    for (point, lit, gcrf) in points {
        csv.time(point.time);
        let states = [(frames.teme, Some(point.teme)), (frames.ecef, Some(point.ecef)), (frames.gcrf, gcrf)];
        for state in states.iter().filter_map(|&(asked, state)| state.filter(|_| asked)) {
            for x in state.position_km.iter().chain(state.velocity_km_s.iter()) {
                csv.number(*x);
            }
        }
        csv.number(point.subpoint.lat_deg);
        csv.number(point.subpoint.lon_deg);
        csv.number(point.subpoint.alt_km);
        let look = point.look.filter(|_| columns.observer);
        if let Some(look) = look {
            let (elevation_deg, geometric) = columns.refraction.reported_deg(look.elevation_deg);
            look_fields(&mut csv, &LookAngles { elevation_deg, ..look });
            if let Some(geometric) = geometric {
                csv.number(geometric);
            }
        }
        csv.text(illumination_name(lit.illumination));
        csv.number(lit.sunlit_fraction);
        if let (Some(seen), Some(look)) = (lit.seen.filter(|_| columns.observer), look) {
            csv.number(seen.sun_elevation_deg);
            csv.number(seen.phase_angle_deg);
            if columns.magnitude {
                csv.optional(seen.magnitude);
            }
            doppler_fields(&mut csv, columns.frequency_hz, look.range_rate_km_s);
        }
        csv.end_record()?;
    }
    Ok(())
}

fn look_fields(csv: &mut CsvWriter<'_>, look: &LookAngles) {
    csv.number(look.azimuth_deg);
    csv.number(look.elevation_deg);
    csv.number(look.range_km);
    csv.number(look.range_rate_km_s);
}

fn doppler_fields(csv: &mut CsvWriter<'_>, frequency_hz: Option<f64>, range_rate_km_s: f64) {
    if let Some(f) = frequency_hz {
        let d = Doppler::new(f, range_rate_km_s);
        csv.number(d.factor);
        csv.number(d.shift_hz);
        csv.number(d.received_frequency_hz);
        csv.number(d.uplink_frequency_hz);
    }
}

/// The columns of a pass schedule besides those every one has.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PassColumns {
    /// A catalog's schedule: the set's `index` first, and the sets that
    /// failed as records of their own at the end (`error_line`, `error`).
    pub catalog: bool,
    /// Several stations: each pass's `station_id`.
    pub station: bool,
    /// A standard magnitude was given: each pass's `brightest_magnitude`.
    pub magnitude: bool,
}

/// One pass of a schedule, with the satellite and the station it belongs to.
#[derive(Debug, Clone, PartialEq)]
pub struct PassRecord {
    /// 0-based index of the set in the catalog (a catalog's schedule only).
    pub index: Option<usize>,
    /// The satellite's name, if known.
    pub name: Option<String>,
    /// NORAD catalog number.
    pub norad_id: u64,
    /// The station's id (several stations only).
    pub station_id: Option<String>,
    /// The pass.
    pub pass: Pass,
}

/// Writes a pass schedule, one record per pass in the order given, then (a
/// catalog's) one per failed set.
///
/// The columns: `index` (a catalog), `name`, `norad_id`, `station_id`
/// (several stations), `aos_utc`, `tca_utc`, `los_utc` (to 0.1 ms, as the
/// JSON), `max_elevation_deg`, `aos_azimuth_deg`, `tca_azimuth_deg`,
/// `los_azimuth_deg`, `duration_s`, `aos_at_window_start`,
/// `los_at_window_end`, then the visibility: `visibility` (visible, daylight
/// or eclipsed), `sun_elevation_aos_deg`, `sun_elevation_tca_deg`,
/// `sun_elevation_los_deg`, `visible_windows` (how many), `visible_start_utc`
/// (the first window's start) and `visible_end_utc` (the last one's end),
/// `shadow_entry_utc`, `shadow_exit_utc`, `brightest_magnitude` (the least of
/// the windows', with a standard magnitude); a catalog's `error_line` and
/// `error` last.
///
/// # Errors
/// `out`'s.
pub fn passes(
    out: &mut dyn Write,
    columns: PassColumns,
    passes: impl Iterator<Item = PassRecord>,
    failures: &[CatalogFailure],
) -> io::Result<()> {
    let mut header: Vec<&str> = Vec::with_capacity(28);
    if columns.catalog {
        header.push("index");
    }
    header.extend(["name", "norad_id"]);
    if columns.station {
        header.push("station_id");
    }
    header.extend(PASS);
    if columns.magnitude {
        header.push("brightest_magnitude");
    }
    if columns.catalog {
        header.extend(["error_line", "error"]);
    }
    let width = header.len();
    let mut csv = CsvWriter::new(out, &header)?;
    for record in passes {
        if columns.catalog {
            csv.integer(record.index.unwrap_or_default() as u64);
        }
        csv.text(record.name.as_deref().unwrap_or_default());
        csv.integer(record.norad_id);
        if columns.station {
            csv.text(record.station_id.as_deref().unwrap_or_default());
        }
        pass_fields(&mut csv, &record.pass, columns.magnitude);
        if columns.catalog {
            csv.empty();
            csv.empty();
        }
        csv.end_record()?;
    }
    failure_records(&mut csv, width, failures)
}

/// The columns of every pass, after the satellite's and the station's.
const PASS: [&str; 19] = [
    "aos_utc",
    "tca_utc",
    "los_utc",
    "max_elevation_deg",
    "aos_azimuth_deg",
    "tca_azimuth_deg",
    "los_azimuth_deg",
    "duration_s",
    "aos_at_window_start",
    "los_at_window_end",
    "visibility",
    "sun_elevation_aos_deg",
    "sun_elevation_tca_deg",
    "sun_elevation_los_deg",
    "visible_windows",
    "visible_start_utc",
    "visible_end_utc",
    "shadow_entry_utc",
    "shadow_exit_utc",
];

fn pass_fields(csv: &mut CsvWriter<'_>, pass: &Pass, magnitude: bool) {
    let time = |csv: &mut CsvWriter<'_>, t: Option<Instant>| match t {
        Some(t) => csv.text(&t.to_rfc3339_tenth_millis()),
        None => csv.empty(),
    };
    time(csv, Some(pass.aos));
    time(csv, Some(pass.tca));
    time(csv, Some(pass.los));
    csv.number(pass.max_elevation_deg);
    csv.number(pass.aos_azimuth_deg);
    csv.number(pass.tca_azimuth_deg);
    csv.number(pass.los_azimuth_deg);
    csv.number(pass.los.seconds_since(pass.aos));
    csv.boolean(pass.aos_at_window_start);
    csv.boolean(pass.los_at_window_end);
    match &pass.visibility {
        Some(v) => {
            csv.text(visibility_name(v.kind));
            csv.number(v.sun_elevation_aos_deg);
            csv.number(v.sun_elevation_tca_deg);
            csv.number(v.sun_elevation_los_deg);
            csv.integer(v.windows.len() as u64);
            time(csv, v.windows.first().map(|w| w.start));
            time(csv, v.windows.last().map(|w| w.end));
            time(csv, v.shadow_entry);
            time(csv, v.shadow_exit);
            if magnitude {
                csv.optional(v.windows.iter().filter_map(|w| w.brightest_magnitude).reduce(f64::min));
            }
        }
        None => {
            for _ in 0..PASS.len() - 10 + usize::from(magnitude) {
                csv.empty();
            }
        }
    }
}

/// One record per failed set: its index, its line and reason in the last two
/// columns, the rest empty.
fn failure_records(csv: &mut CsvWriter<'_>, width: usize, failures: &[CatalogFailure]) -> io::Result<()> {
    failure_records_at(csv, width, 0, failures)
}

/// [`failure_records`] with the index in column `index_column` (0-based).
fn failure_records_at(
    csv: &mut CsvWriter<'_>,
    width: usize,
    index_column: usize,
    failures: &[CatalogFailure],
) -> io::Result<()> {
    for failure in failures {
        for _ in 0..index_column {
            csv.empty();
        }
        csv.integer(failure.index as u64);
        for _ in index_column + 1..width - 2 {
            csv.empty();
        }
        match failure.line {
            Some(line) => csv.integer(line as u64),
            None => csv.empty(),
        }
        csv.text(&failure.reason);
        csv.end_record()?;
    }
    Ok(())
}

/// The columns of a catalog's positions besides those every one has.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PositionColumns {
    /// Look angles, sunlit fraction and illumination from a station.
    pub observer: bool,
    /// The Doppler of a link at this frequency, Hz (with an observer).
    pub frequency_hz: Option<f64>,
    /// `geometric_elevation_deg` after the look angles (a station with refraction).
    pub refracted: bool,
}

/// A satellite of a catalog, where it is and, from a station, how it is seen.
#[derive(Debug, Clone, Copy)]
pub enum PositionRecord<'a> {
    /// Where it is.
    Position(&'a CatalogPosition),
    /// As a station sees it.
    Sighting(&'a CatalogSighting),
}

impl<'a> PositionRecord<'a> {
    /// Where the satellite is, and how the station sees it if it is a sighting.
    pub fn parts(self) -> (&'a CatalogPosition, Option<&'a CatalogSighting>) {
        match self {
            PositionRecord::Position(position) => (position, None),
            PositionRecord::Sighting(seen) => (&seen.position, Some(seen)),
        }
    }
}

/// Writes a catalog's positions, one record per satellite in the order
/// given, then one per failed set.
///
/// The columns: `index`, `name`, `norad_id`, `lat_deg`, `lon_deg`, `alt_km`;
/// from a station `azimuth_deg`, `elevation_deg`, `range_km`,
/// `range_rate_km_s`, `sunlit_fraction`, `illumination` and the Doppler
/// columns as `columns` asks; `error_line` and `error` last.
///
/// # Errors
/// `out`'s.
pub fn positions<'a>(
    out: &mut dyn Write,
    columns: PositionColumns,
    records: impl Iterator<Item = PositionRecord<'a>>,
    failures: &[CatalogFailure],
) -> io::Result<()> {
    let mut header = vec!["index", "name", "norad_id", "lat_deg", "lon_deg", "alt_km"];
    if columns.observer {
        header.extend(LOOK);
        if columns.refracted {
            header.push("geometric_elevation_deg");
        }
        header.extend(["sunlit_fraction", "illumination"]);
        if columns.frequency_hz.is_some() {
            header.extend(DOPPLER);
        }
    }
    header.extend(["error_line", "error"]);
    let width = header.len();
    let mut csv = CsvWriter::new(out, &header)?;
    for record in records {
        let (position, seen) = record.parts();
        csv.integer(position.index as u64);
        csv.text(position.name.as_deref().unwrap_or_default());
        csv.integer(position.norad_id);
        csv.number(position.subpoint.lat_deg);
        csv.number(position.subpoint.lon_deg);
        csv.number(position.subpoint.alt_km);
        if let Some(seen) = seen.filter(|_| columns.observer) {
            look_fields(&mut csv, &seen.look);
            if columns.refracted {
                csv.optional(seen.geometric_elevation_deg);
            }
            csv.number(seen.sunlit_fraction);
            csv.text(illumination_name(Illumination::of(seen.sunlit_fraction)));
            doppler_fields(&mut csv, columns.frequency_hz, seen.look.range_rate_km_s);
        }
        csv.empty();
        csv.empty();
        csv.end_record()?;
    }
    failure_records(&mut csv, width, failures)
}

/// The header of [`conjunctions`].
const CONJUNCTION_HEADER: [&str; 28] = [
    "tca",
    "miss_distance_km",
    "relative_speed_km_s",
    "miss_r_km",
    "miss_i_km",
    "miss_c_km",
    "probability",
    "max_probability",
    "primary_index",
    "primary_norad_id",
    "primary_name",
    "secondary_index",
    "secondary_norad_id",
    "secondary_name",
    "primary_x_km",
    "primary_y_km",
    "primary_z_km",
    "primary_vx_km_s",
    "primary_vy_km_s",
    "primary_vz_km_s",
    "secondary_x_km",
    "secondary_y_km",
    "secondary_z_km",
    "secondary_vx_km_s",
    "secondary_vy_km_s",
    "secondary_vz_km_s",
    "line",
    "reason",
];

/// A screening's conjunctions, one record each (TEME states), then one
/// record per failed set: its index in `primary_index`, its line and reason
/// in the last two columns, the rest empty.
///
/// # Errors
/// `out`'s.
pub fn conjunctions<'a>(
    out: &mut dyn Write,
    assessments: impl Iterator<Item = &'a crate::conjunction::Assessment>,
    failures: &[CatalogFailure],
) -> io::Result<()> {
    let mut csv = CsvWriter::new(out, &CONJUNCTION_HEADER)?;
    for a in assessments {
        csv.text(&a.tca.to_rfc3339_tenth_millis());
        for value in [a.miss_km, a.relative_speed_km_s] {
            csv.number(value);
        }
        for value in a.miss_ric_km.iter() {
            csv.number(*value);
        }
        csv.number(a.probability);
        csv.number(a.max_probability);
        for party in [&a.primary, &a.secondary] {
            csv.integer(party.index as u64);
            csv.integer(party.norad_id);
            csv.text(party.name.as_deref().unwrap_or(""));
        }
        for party in [&a.primary, &a.secondary] {
            for value in party.state.position_km.iter().chain(party.state.velocity_km_s.iter()) {
                csv.number(*value);
            }
        }
        csv.empty();
        csv.empty();
        csv.end_record()?;
    }
    failure_records_at(&mut csv, CONJUNCTION_HEADER.len(), 8, failures)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(write: impl FnOnce(&mut CsvWriter<'_>)) -> String {
        let mut out = Vec::new();
        let mut csv = CsvWriter::new(&mut out, &["a"]).unwrap();
        write(&mut csv);
        csv.end_record().unwrap();
        String::from_utf8(out).unwrap().strip_prefix("a\r\n").unwrap().to_owned()
    }

    #[test]
    fn text_is_quoted_only_where_rfc_4180_needs_it() {
        assert_eq!(record(|c| c.text("ISS (ZARYA)")), "ISS (ZARYA)\r\n");
        assert_eq!(record(|c| c.text("a,b")), "\"a,b\"\r\n");
        assert_eq!(record(|c| c.text("say \"hi\"")), "\"say \"\"hi\"\"\"\r\n");
        assert_eq!(record(|c| c.text("\"")), "\"\"\"\"\r\n");
        assert_eq!(record(|c| c.text("two\r\nlines")), "\"two\r\nlines\"\r\n");
        assert_eq!(record(|c| c.text("")), "\r\n");
    }

    #[test]
    fn text_a_spreadsheet_would_run_is_written_as_text() {
        assert_eq!(record(|c| c.text("=HYPERLINK(\"x\")")), "\"'=HYPERLINK(\"\"x\"\")\"\r\n");
        for start in ["+", "-", "@", "\t", "\r"] {
            assert_eq!(record(|c| c.text(&format!("{start}1"))), format!("\"'{start}1\"\r\n"));
        }
        // Inside a name, and numbers, they are what they are.
        assert_eq!(record(|c| c.text("SL-16 R/B")), "SL-16 R/B\r\n");
        assert_eq!(record(|c| c.number(-51.2177)), "-51.2177\r\n");
    }

    #[test]
    fn numbers_are_printed_as_json_prints_them() {
        for x in [0.1, -51.2177, 1e-7, 6378.137, 1.0, 12345678901234567.0, f64::MIN_POSITIVE] {
            assert_eq!(record(|c| c.number(x)), format!("{}\r\n", serde_json::to_string(&x).unwrap()));
        }
        assert_eq!(record(|c| c.number(f64::NAN)), "\r\n");
        assert_eq!(record(|c| c.optional(None)), "\r\n");
    }
}
