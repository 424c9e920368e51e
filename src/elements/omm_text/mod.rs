//! OMM catalogs: CelesTrak's JSON arrays, and text in CCSDS OMM KVN, CCSDS OMM
//! XML (one `<omm>`, or many in an `<ndm>` as CelesTrak serves them) or
//! CelesTrak's OMM CSV.
//!
//! Every encoding is read into the keys and string values of one record, which
//! [`super::omm::parse_fields`] turns into an element set, so a value means the
//! same whichever encoding carried it. A document that cannot be read at all
//! (XML not well-formed, an unknown root, a KVN line without `=`, a CSV row
//! with a missing column) is one error; a record whose values are wrong is that
//! record's error, and the others are still read.

use std::borrow::Cow;

mod xml;

pub use xml::MAX_XML_DEPTH;

use super::limits::{CatalogError, Collector, ReadLimits};
use super::omm::{Fields, JsonRecord, KEY_COUNT, KEYS, NearMisses, Raw, key_index, parse_fields};
use super::{CatalogEntry, ElementsError};
use crate::time::shorten;

/// What text in `omm` can be, for the error that finds none of them.
const ENCODINGS: &str = "CCSDS OMM KVN (KEY = value lines), CCSDS OMM XML (an <ndm> or <omm> root) or CelesTrak's \
                         OMM CSV (a header row of OMM keys)";

/// One record as read from its text: where it starts, and the values of the
/// keys SGP4 needs, each with where it is, borrowed from the text where they
/// can be. Keys this parser does not read are kept only as long as they may be
/// misspellings ([`NearMisses`]), so a record of any number of keys takes the
/// same memory.
///
/// A place is a line number in KVN and CSV; in XML it is a byte offset, made a
/// line only for the record's entry and its error, so that the lines of the
/// keys that are right are never counted.
#[derive(Debug)]
struct Record<'a> {
    line: Option<usize>,
    values: [Option<(Cow<'a, str>, Option<usize>)>; KEY_COUNT],
    /// The first key given a second time, and where.
    twice: Option<(usize, Option<usize>)>,
    near: NearMisses<'a>,
    empty: bool,
}

impl Fields for Record<'_> {
    fn value(&self, key: &str) -> Option<Raw<'_>> {
        self.values[key_index(key)?].as_ref().map(|(value, _)| Raw::Text(value))
    }

    fn near_misses(&self) -> &NearMisses<'_> {
        &self.near
    }
}

impl<'a> Record<'a> {
    fn new(line: Option<usize>) -> Self {
        Self { line, values: [const { None }; KEY_COUNT], twice: None, near: NearMisses::default(), empty: true }
    }

    fn push(&mut self, key: Cow<'a, str>, value: Cow<'a, str>, place: Option<usize>) {
        self.empty = false;
        match key_index(&key) {
            Some(slot) if self.values[slot].is_some() => _ = self.twice.get_or_insert((slot, place)),
            Some(slot) => self.values[slot] = Some((value, place)),
            None => self.near.note(key, place),
        }
    }

    fn is_empty(&self) -> bool {
        self.empty
    }

    /// Empties the record for the next, writing only what was set: most of
    /// a record's room is the keys it lacks.
    fn clear(&mut self) {
        self.line = None;
        for value in self.values.iter_mut().filter(|value| value.is_some()) {
            *value = None;
        }
        self.twice = None;
        self.near.clear();
        self.empty = true;
    }

    /// Where the key `field` stands, if the record has it.
    fn place_of(&self, field: &str) -> Option<usize> {
        match key_index(field) {
            Some(slot) => self.values[slot].as_ref().and_then(|(_, place)| *place),
            None => self.near.place_of(field),
        }
    }

    /// The element set of the record that is `index`-th in its catalog.
    /// `line_of` turns a place into its line.
    fn entry(&self, index: usize, line_of: &mut impl FnMut(usize) -> usize) -> CatalogEntry {
        let first_line = self.line.map(&mut *line_of);
        let result = match self.twice {
            Some((slot, place)) => Err(ElementsError::new(
                place.map(&mut *line_of),
                None,
                KEYS[slot],
                "the key a second time in one record",
                "each key once (a record of many OMMs starts at CCSDS_OMM_VERS in KVN, or at <omm> in XML)",
            )),
            None => parse_fields(self).map_err(|mut error| {
                error.line = self.place_of(&error.field).map(&mut *line_of).or(first_line);
                error
            }),
        };
        CatalogEntry {
            index,
            first_line,
            result: result.map_err(|mut error| {
                error.record = u32::try_from(index).ok();
                error
            }),
        }
    }
}

/// The entries of a catalog, numbered as its records are read, within the
/// read's limits.
type Entries = Collector;

impl Collector {
    /// Adds the entry of a record whose places are lines.
    fn push_record(&mut self, record: &Record<'_>) -> Result<(), CatalogError> {
        self.push_placed(record, &mut |line| line)
    }

    /// Adds the entry of a record whose places `line_of` turns into lines.
    fn push_placed(
        &mut self,
        record: &Record<'_>,
        line_of: &mut impl FnMut(usize) -> usize,
    ) -> Result<(), CatalogError> {
        self.room()?;
        let entry = record.entry(self.next_index(), line_of);
        self.push(entry);
        Ok(())
    }
}

/// A document-wide error at `line`.
fn unreadable(line: Option<usize>, found: impl Into<String>, expected: impl Into<String>) -> ElementsError {
    ElementsError::new(line, None, "omm", found, expected)
}

/// Parses the OMM records of `omm`, the JSON text of a CelesTrak OMM JSON
/// object (one record), a JSON array of them, or a JSON string holding KVN,
/// XML or CSV, told apart by its first non-blank character and line (`<`:
/// XML; a line with `=`: KVN; with `,`: CSV).
///
/// Each record becomes a [`CatalogEntry`] in document order, with the line it
/// starts on for text; a record whose values are refused is an entry whose
/// error names the record, the key and (for text) its line.
///
/// # Errors
/// An [`ElementsError`] whose `field` is `omm` when the document cannot be
/// read: JSON that is none of those, an unknown encoding, a KVN line without
/// `=`, XML that is not well-formed, nested deeper than [`MAX_XML_DEPTH`] or
/// whose root is neither `<ndm>` nor `<omm>`, a CSV row whose number of
/// columns differs from the header's.
///
/// # Example
/// ```
/// let kvn = "CCSDS_OMM_VERS = 2.0\n\
///     OBJECT_NAME = ISS (ZARYA)\nOBJECT_ID = 1998-067A\nMEAN_ELEMENT_THEORY = SGP4\n\
///     EPOCH = 2008-09-20T12:25:40.104192\nMEAN_MOTION = 15.72125391 [rev/day]\n\
///     ECCENTRICITY = 0.0006703\nINCLINATION = 51.6416 [deg]\nRA_OF_ASC_NODE = 247.4627 [deg]\n\
///     ARG_OF_PERICENTER = 130.536 [deg]\nMEAN_ANOMALY = 325.0288 [deg]\nNORAD_CAT_ID = 25544\n\
///     BSTAR = -1.1606e-5 [1/ER]\n";
/// let entries = satrack::elements::parse_omm_catalog(&serde_json::json!(kvn).to_string())?;
/// assert_eq!(entries.len(), 1);
/// assert_eq!(entries[0].result.as_ref().unwrap().norad_id(), 25544);
/// # Ok::<(), satrack::elements::ElementsError>(())
/// ```
pub fn parse_omm_catalog(omm: &str) -> Result<Vec<CatalogEntry>, ElementsError> {
    read_omm_catalog(omm, ReadLimits::unbounded()).map_err(|error| match error {
        CatalogError::Unreadable(error) => error,
        // Neither happens without limits or a token.
        other => unreadable(None, other.to_string(), "a catalog"),
    })
}

/// [`parse_omm_catalog`] within `limits`: at most `max_sets` records, the
/// token looked at as the records, lines and tags are read.
///
/// # Errors
/// [`CatalogError::Unreadable`] as [`parse_omm_catalog`];
/// [`CatalogError::TooManySets`] at the first record past the limit, before
/// it is parsed; [`CatalogError::Cancelled`] once the token is raised.
///
/// # Example
/// ```
/// use satrack::elements::{CatalogError, ReadLimits, read_omm_catalog};
/// let zeros = format!("[{}0]", "0,".repeat(1_000_000));
/// let limits = ReadLimits { max_sets: 20_000, ..ReadLimits::unbounded() };
/// assert_eq!(read_omm_catalog(&zeros, limits).err(), Some(CatalogError::TooManySets { limit: 20_000 }));
/// ```
pub fn read_omm_catalog(omm: &str, limits: ReadLimits) -> Result<Vec<CatalogEntry>, CatalogError> {
    match omm.trim_start().as_bytes().first() {
        Some(b'{') => read_omm(OmmSource::Object(omm), limits),
        Some(b'[') => {
            let mut entries = Collector::new(limits);
            read_json_array(omm, &mut entries)?;
            Ok(entries.finish())
        }
        Some(b'"') => {
            let text: String =
                serde_json::from_str(omm).map_err(|e| unreadable(None, shorten(&e.to_string()), "a JSON string"))?;
            read_omm(OmmSource::Text(&text), limits)
        }
        _ => read_omm(OmmSource::Other(omm), limits),
    }
}

/// An OMM catalog in the pieces a reader of its JSON has already told apart.
#[derive(Debug, Clone, Copy)]
pub enum OmmSource<'a> {
    /// The JSON text of one CelesTrak OMM object.
    Object(&'a str),
    /// The JSON texts of the items of an array of them.
    Items(&'a [Box<serde_json::value::RawValue>]),
    /// CCSDS OMM KVN, CCSDS OMM XML or CelesTrak's OMM CSV, as text.
    Text(&'a str),
    /// The JSON text of a value that is none of those (refused).
    Other(&'a str),
}

/// [`read_omm_catalog`] of a catalog whose JSON is already read into its
/// pieces: the one record of an object, an array's items, or the text of a
/// string.
///
/// # Errors
/// As [`read_omm_catalog`].
pub fn read_omm(source: OmmSource<'_>, limits: ReadLimits) -> Result<Vec<CatalogEntry>, CatalogError> {
    let mut entries = Collector::new(limits);
    match source {
        OmmSource::Object(object) => {
            entries.room()?;
            entries.push(json_entry(0, object, None));
        }
        OmmSource::Items(items) => {
            for item in items {
                entries.room()?;
                let index = entries.next_index();
                entries.push(json_entry(index, item.get(), u32::try_from(index).ok()));
            }
        }
        OmmSource::Text(text) => read_text(text, &mut entries)?,
        OmmSource::Other(json) => {
            return Err(CatalogError::Unreadable(unreadable(
                None,
                shorten(json.trim()),
                "a CelesTrak OMM JSON object, an array of them, or a string holding a catalog in CCSDS OMM KVN, \
                 XML or CSV",
            )));
        }
    }
    Ok(entries.finish())
}

/// The entry of the JSON object `text`, the `index`-th of its catalog
/// (`record` is set in an array).
fn json_entry(index: usize, text: &str, record: Option<u32>) -> CatalogEntry {
    let result = JsonRecord::read(text).and_then(|object| {
        object.check_twice()?;
        parse_fields(&object)
    });
    CatalogEntry {
        index,
        first_line: None,
        result: result.map_err(|mut error| {
            error.record = record;
            error
        }),
    }
}

/// The entries of a JSON array, one item at a time: each is delimited
/// (unread) before it is read as a record, and the one past the limit is
/// never read.
fn read_json_array(text: &str, entries: &mut Collector) -> Result<(), CatalogError> {
    use serde::de::{Error as _, SeqAccess, Visitor};
    use serde_json::value::RawValue;

    struct Items<'c> {
        entries: &'c mut Collector,
        stop: Option<CatalogError>,
    }
    impl<'de> Visitor<'de> for &mut Items<'_> {
        type Value = ();
        fn expecting(&self, formatter: &mut std::fmt::Formatter) -> std::fmt::Result {
            formatter.write_str("a JSON array")
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut items: A) -> Result<(), A::Error> {
            while let Some(item) = items.next_element::<&'de RawValue>()? {
                if let Err(stop) = self.entries.room() {
                    self.stop = Some(stop);
                    return Err(A::Error::custom("stopped"));
                }
                let index = self.entries.next_index();
                self.entries.push(json_entry(index, item.get(), u32::try_from(index).ok()));
            }
            Ok(())
        }
    }
    let mut items = Items { entries, stop: None };
    let mut deserializer = serde_json::Deserializer::from_str(text);
    let read = serde::Deserializer::deserialize_seq(&mut deserializer, &mut items).and_then(|()| deserializer.end());
    match (items.stop, read) {
        (Some(stop), _) => Err(stop),
        (None, Ok(())) => Ok(()),
        (None, Err(e)) => {
            Err(unreadable(None, shorten(&e.to_string()), "a JSON array of CelesTrak OMM objects").into())
        }
    }
}

/// The entries of a KVN, XML or CSV text.
fn read_text(text: &str, entries: &mut Entries) -> Result<(), CatalogError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let first = text
        .lines()
        .enumerate()
        .map(|(index, line)| (index + 1, line.trim()))
        .find(|(_, line)| !line.is_empty() && !is_kvn_comment(line));
    let Some((line, first)) = first else {
        return Err(unreadable(None, "no records", ENCODINGS).into());
    };
    if first.starts_with('<') {
        xml::read_xml(text, entries)
    } else if first.starts_with('{') || first.starts_with('[') {
        Err(unreadable(
            Some(line),
            "JSON inside a string",
            "the JSON object or array itself as the value of omm, not a string holding it",
        )
        .into())
    } else if first.contains('=') {
        read_kvn(text, entries)
    } else if first.contains(',') {
        read_csv(text, entries)
    } else {
        Err(unreadable(Some(line), format!("{:?}", shorten(first)), ENCODINGS).into())
    }
}

fn is_kvn_comment(line: &str) -> bool {
    line.strip_prefix("COMMENT").is_some_and(|rest| rest.is_empty() || rest.starts_with([' ', '\t']))
}

/// CCSDS 502.0-B-3 §6 KVN: `KEY = value [unit]` lines, `COMMENT` lines, and a
/// new record at each `CCSDS_OMM_VERS`.
fn read_kvn(text: &str, entries: &mut Entries) -> Result<(), CatalogError> {
    let mut record = Record::new(None);
    for (index, raw) in text.lines().enumerate() {
        entries.tick()?;
        let number = index + 1;
        let line = raw.trim();
        if line.is_empty() || is_kvn_comment(line) {
            continue;
        }
        let Some((key, value)) = line.split_once('=') else {
            return Err(unreadable(
                Some(number),
                format!("{:?}", shorten(line)),
                "a KVN line KEY = value (or a COMMENT line)",
            )
            .into());
        };
        let key = key.trim();
        if key == "CCSDS_OMM_VERS" && !record.is_empty() {
            entries.push_record(&record)?;
            record.clear();
        }
        // A unit in square brackets may follow a number (`51.6416 [deg]`);
        // after text it is the text's own (`COSMOS 2433 [GLONASS-M]`).
        let value = value.trim();
        let value = match value.strip_suffix(']').and_then(|v| v.rsplit_once('[')) {
            Some((number, _unit)) if number.trim().parse::<f64>().is_ok() => number.trim(),
            _ => value,
        };
        record.line.get_or_insert(number);
        record.push(Cow::Borrowed(key), Cow::Borrowed(value), Some(number));
    }
    if !record.is_empty() {
        entries.push_record(&record)?;
    }
    Ok(())
}

/// CelesTrak's `FORMAT=csv`: a header row of OMM keys, then one record a row
/// (RFC 4180 quoting); an empty cell is an absent key.
fn read_csv(text: &str, entries: &mut Entries) -> Result<(), CatalogError> {
    let mut reader =
        csv::ReaderBuilder::new().has_headers(true).trim(csv::Trim::All).flexible(false).from_reader(text.as_bytes());
    let headers = reader
        .headers()
        .map_err(|e| unreadable(e.position().map(|p| p.line() as usize), shorten(&e.to_string()), "a CSV header row"))?
        .clone();
    // The reader's own line count lags behind at CRLF ends, which CelesTrak
    // writes: lines are counted from the record's first byte instead.
    let mut lines = LineCounter { text: text.as_bytes(), offset: 0, line: 1 };
    let mut line_of =
        |position: Option<&csv::Position>| position.map(|p| lines.line_at(skip_line_ends(text, p.byte() as usize)));
    let mut row = csv::StringRecord::new();
    loop {
        let more = reader.read_record(&mut row).map_err(|e| {
            let line = line_of(e.position());
            match e.kind() {
                csv::ErrorKind::UnequalLengths { expected_len, len, .. } => unreadable(
                    line,
                    format!("a row of {len} columns"),
                    format!("{expected_len} columns, one for each name in the header row"),
                ),
                _ => unreadable(line, shorten(&e.to_string()), "RFC 4180 CSV"),
            }
        })?;
        if !more {
            return Ok(());
        }
        let line = line_of(row.position());
        let mut record = Record::new(line);
        for (key, value) in headers.iter().zip(row.iter()).filter(|(_, value)| !value.is_empty()) {
            record.push(Cow::Borrowed(key), Cow::Borrowed(value), line);
        }
        entries.push_record(&record)?;
    }
}

/// The first offset at or after `offset` that is not a line end.
fn skip_line_ends(text: &str, offset: usize) -> usize {
    let bytes = text.as_bytes();
    offset + bytes.get(offset..).unwrap_or_default().iter().take_while(|&&b| b == b'\r' || b == b'\n').count()
}

/// Counts lines up to byte offsets that only grow, so that finding every
/// key's line reads the text once.
struct LineCounter<'a> {
    text: &'a [u8],
    offset: usize,
    line: usize,
}

impl LineCounter<'_> {
    fn line_at(&mut self, offset: usize) -> usize {
        let offset = offset.min(self.text.len());
        if offset > self.offset {
            self.line += count_line_ends(&self.text[self.offset..offset]);
            self.offset = offset;
        }
        self.line
    }
}

/// The `\n` bytes in `bytes`, counted in runs into one byte each, which the
/// compiler turns into vector adds of 16 or 32 bytes at a time (counting
/// straight into a `usize` widens every byte to 64 bits). A run is 224 bytes:
/// at most 255 fit a byte's count, and a multiple of 32 leaves no tail for
/// every run to count four and then one byte at a time.
fn count_line_ends(bytes: &[u8]) -> usize {
    bytes.chunks(224).map(|run| usize::from(run.iter().fold(0u8, |n, &b| n + u8::from(b == b'\n')))).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn document_error(text: &str) -> ElementsError {
        parse_omm_catalog(&serde_json::Value::String(text.into()).to_string()).unwrap_err()
    }

    #[test]
    fn line_ends_are_counted_across_runs() {
        let text: String = (0..1000).map(|i| if i % 7 == 0 || i % 13 == 0 { '\n' } else { 'x' }).collect();
        for end in 0..=text.len() {
            let bytes = &text.as_bytes()[..end];
            assert_eq!(count_line_ends(bytes), bytes.iter().filter(|&&b| b == b'\n').count(), "{end}");
        }
    }

    #[test]
    fn unreadable_documents_name_their_line() {
        let kvn = document_error("CCSDS_OMM_VERS = 2.0\nOBJECT_NAME = X\nMEAN_MOTION 15.5\n");
        assert_eq!((kvn.field.as_str(), kvn.line), ("omm", Some(3)));
        let xml = document_error("<ndm>\n<omm>\n<body></omm>\n</ndm>");
        assert_eq!((xml.field.as_str(), xml.line), ("omm", Some(3)), "{xml}");
        let root = document_error("<?xml version=\"1.0\"?>\n<opm></opm>");
        assert_eq!(root.line, Some(2));
        assert!(root.found.contains("<opm>"), "{root}");
        let csv = document_error("OBJECT_NAME,NORAD_CAT_ID,EPOCH\nA,1,2020-01-01T00:00:00\nB,2\n");
        assert_eq!(csv.line, Some(3), "{csv}");
        assert!(csv.to_string().contains("2 columns"), "{csv}");
        assert!(document_error("1 25544U 98067A").expected.contains("KVN"));
    }
}
