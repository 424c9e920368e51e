//! Text encodings of answers: CSV ([`csv`], RFC 4180), CCSDS OEM 2.0 in KVN
//! ([`oem`], CCSDS 502.0-B-3) and iCalendar ([`ics`], RFC 5545).
//!
//! Each encoder writes to a `&mut dyn Write` as its items come from an
//! iterator, so a document of any length takes the memory of one record.
//! Numbers are printed as JSON prints them: the shortest text that reads back
//! as the same `f64`, by [`zmij`], the formatter serde_json uses. A value read
//! back from any format is the JSON answer's to the last digit.

pub mod csv;
pub mod ics;
pub mod oem;

use std::io::Write;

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
pub(crate) fn illumination_name(state: crate::shadow::Illumination) -> &'static str {
    use crate::shadow::Illumination;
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
