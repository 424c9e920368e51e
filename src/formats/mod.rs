//! Text encodings of answers: CSV ([`csv`], RFC 4180), CCSDS OEM 2.0 in KVN
//! ([`oem`], CCSDS 502.0-B-3) and iCalendar ([`ics`], RFC 5545).
//!
//! Each encoder writes to a `&mut dyn Write` as its items come from an
//! iterator, so a document of any length takes the memory of one record.
//! Numbers are printed as JSON prints them: the shortest text that reads back
//! as the same `f64`, by [`zmij`], the formatter serde_json uses. A value read
//! back from any of these three is the JSON answer's to the last digit.
//!
//! GeoJSON answers ([`geojson`]) are written as their features are made.
//! Drawings for map tools: KML for Google Earth ([`kml`]) and CZML for
//! CesiumJS ([`czml`]). Their coordinates are printed to 1e-7° (about 1 cm)
//! and their heights and Earth-fixed positions to the millimetre, which map
//! tools resolve and which keeps the large ones small.

pub mod cdm;
pub mod csv;
pub mod czml;
pub mod geojson;
pub mod ics;
pub mod kml;
pub mod oem;

use std::borrow::Cow;
use std::io::Write;

use crate::light::shadow::Illumination;

/// Appends `value` as JSON would print it: the shortest text that reads back
/// as the same `f64`; nothing for a value that is not finite (JSON's `null`).
pub(crate) fn push_f64(buffer: &mut Vec<u8>, value: f64) {
    if value.is_finite() {
        let mut text = zmij::Buffer::new();
        buffer.extend_from_slice(text.format_finite(value).as_bytes());
    }
}

/// Appends `value` with `Display` (times, integers) without an intermediate string.
pub(crate) fn push_display(buffer: &mut Vec<u8>, value: impl std::fmt::Display) {
    // Writing to a Vec cannot fail.
    let _ = write!(buffer, "{value}");
}

/// The name JSON gives an illumination state.
pub(crate) fn illumination_name(state: Illumination) -> &'static str {
    match state {
        Illumination::Sunlit => "sunlit",
        Illumination::Penumbra => "penumbra",
        Illumination::Umbra => "umbra",
    }
}

/// The name JSON gives a visibility type.
pub(crate) fn visibility_name(kind: crate::passes::VisibilityType) -> &'static str {
    use crate::passes::VisibilityType;
    match kind {
        VisibilityType::Visible => "visible",
        VisibilityType::Daylight => "daylight",
        VisibilityType::Eclipsed => "eclipsed",
    }
}

/// The satellite an answer is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Satellite<'a> {
    /// Its name, if the element set had one.
    pub name: Option<&'a str>,
    /// NORAD catalog number.
    pub norad_id: u64,
}

impl Satellite<'_> {
    /// What to call it on a map: its name, or its catalog number when it has
    /// none (a two-line set).
    pub fn label(&self) -> Cow<'_, str> {
        match self.name {
            Some(name) if !name.trim().is_empty() => Cow::Borrowed(name),
            _ => Cow::Owned(format!("NORAD {}", self.norad_id)),
        }
    }
}

/// Named values shown beside a feature (KML `ExtendedData`, CZML
/// `properties`): the properties of the matching GeoJSON feature.
pub type Data = serde_json::Map<String, serde_json::Value>;

/// One line of a ground track: the parts of a path cut at ±180°, and the
/// illumination state of its samples when the track is split by it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackLine<'a> {
    /// The state, when the track is drawn one line per illumination state.
    pub illumination: Option<Illumination>,
    /// The parts, [longitude, latitude] degrees, each of two positions or more.
    pub parts: &'a [Vec<crate::geo::LonLat>],
}
