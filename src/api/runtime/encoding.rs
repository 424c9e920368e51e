//! What an answer is written as: its [`Format`] (media type and file
//! extension), and the file name it is saved as.

/// An encoding of an answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// JSON (or GeoJSON, where the endpoint answers with it).
    Json,
    /// RFC 4180 CSV with a header row.
    Csv,
    /// CCSDS OEM 2.0 in KVN (CCSDS 502.0-B-3).
    Oem,
    /// RFC 5545 iCalendar.
    Ics,
    /// OGC KML 2.2, as Google Earth reads it.
    Kml,
    /// CesiumJS' CZML, a JSON document of packets.
    Czml,
    /// CCSDS CDM 1.0 in KVN (CCSDS 508.0-B-1), one message per conjunction.
    Cdm,
}

impl Format {
    /// The `Content-Type` of an answer in this format.
    ///
    /// OEM and CDM: IANA's registry has no media type for CCSDS messages and
    /// CCSDS 502.0-B-3 and 508.0-B-1 name none, so `application/ccsds-oem` would be a name of our
    /// own making in the standards tree, which RFC 6838 §3.1 keeps for
    /// registered types. A KVN message is lines of ASCII text, which is what
    /// `text/plain; charset=us-ascii` says, and every tool can show it.
    pub fn media_type(self) -> &'static str {
        match self {
            Self::Json => "application/json",
            Self::Czml => crate::formats::czml::MEDIA_TYPE,
            // RFC 4180 §3 and RFC 7111: `header` says whether a header row comes first.
            Self::Csv => "text/csv; charset=utf-8; header=present",
            Self::Oem | Self::Cdm => "text/plain; charset=us-ascii",
            Self::Ics => "text/calendar; charset=utf-8",
            Self::Kml => "application/vnd.google-earth.kml+xml",
        }
    }

    /// The extension of a file in this format, without its dot.
    pub fn extension(self) -> &'static str {
        match self {
            Self::Json => "json",
            Self::Csv => "csv",
            Self::Oem => "oem",
            Self::Ics => "ics",
            Self::Kml => "kml",
            Self::Czml => "czml",
            Self::Cdm => "cdm",
        }
    }
}

/// The file name an answer in `format` is saved as: `stem` (letters, digits,
/// `.`, `_` and `-`; anything else becomes `_`) and the format's extension.
pub fn filename(stem: &str, format: Format) -> String {
    let stem: String =
        stem.chars().map(|c| if c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-') { c } else { '_' }).collect();
    format!("{stem}.{}", format.extension())
}

/// `time` to the second in RFC 3339's basic form (`20230705T000000Z`), for a
/// file name.
pub fn file_stamp(time: crate::time::Instant) -> String {
    time.to_datetime().format("%Y%m%dT%H%M%SZ").to_string()
}

/// The time now, to the millisecond: when a document is made (an OEM's
/// CREATION_DATE, a calendar's DTSTAMP).
pub fn now() -> crate::time::Instant {
    let since_1970 = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
    crate::time::Instant::from_unix_nanos(i64::try_from(since_1970.as_millis()).unwrap_or(0).saturating_mul(1_000_000))
}
