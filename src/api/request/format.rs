//! The `format` field: which encoding an answer is written in.
//!
//! Every endpoint that offers more than JSON has its own enum of the formats it
//! offers, made by `offered_formats!`, so that its OpenAPI schema lists exactly
//! those values and a format it does not offer is refused when the body is read
//! (a 422 at `/format` that lists the values it takes). Each converts into
//! [`Format`], which knows the media type and the file extension.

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
}

impl Format {
    /// The `Content-Type` of an answer in this format.
    ///
    /// OEM: IANA's registry has no media type for CCSDS messages and CCSDS
    /// 502.0-B-3 names none, so `application/ccsds-oem` would be a name of our
    /// own making in the standards tree, which RFC 6838 §3.1 keeps for
    /// registered types. A KVN message is lines of ASCII text, which is what
    /// `text/plain; charset=us-ascii` says, and every tool can show it.
    pub fn media_type(self) -> &'static str {
        match self {
            Self::Json => "application/json",
            Self::Czml => crate::formats::czml::MEDIA_TYPE,
            // RFC 4180 §3 and RFC 7111: `header` says whether a header row comes first.
            Self::Csv => "text/csv; charset=utf-8; header=present",
            Self::Oem => "text/plain; charset=us-ascii",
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
        }
    }
}

/// An example of an ephemeris in CSV (`/v1/ephemeris`, one point).
pub const EPHEMERIS_CSV_EXAMPLE: &str = "time_utc,x_teme_km,y_teme_km,z_teme_km,vx_teme_km_s,vy_teme_km_s,vz_teme_km_s,x_ecef_km,y_ecef_km,z_ecef_km,vx_ecef_km_s,vy_ecef_km_s,vz_ecef_km_s,lat_deg,lon_deg,alt_km,azimuth_deg,elevation_deg,range_km,range_rate_km_s,illumination,sunlit_fraction,sun_elevation_deg,phase_angle_deg\r\n\
2023-07-05T00:00:00.000Z,4669.100451984387,4299.906600968693,2421.431831469871,-1.9396786296822213,5.132113846039738,-5.350577419254927,-3164.7570213624235,5502.182185598019,2421.431831469871,-5.032240162186217,-0.5297464626189273,-5.350577419254927,21.00154252352509,119.9067448024127,418.19270454311936,137.29773863727232,-83.66834700049064,13093.955942389051,-0.13664024670516264,sunlit,1.0,-42.97374833971784,128.20667868639433\r\n";

/// An example of an ephemeris as an OEM (one state).
pub const EPHEMERIS_OEM_EXAMPLE: &str = "CCSDS_OEM_VERS = 2.0\n\
COMMENT SGP4 states in TEME from the element set of epoch 2023-07-05T02:37:56.372736Z\n\
CREATION_DATE = 2026-12-15T05:02:47.010\n\
ORIGINATOR = SATRACK\n\
\n\
META_START\n\
OBJECT_NAME = ISS (ZARYA)\n\
OBJECT_ID = 1998-067A\n\
CENTER_NAME = EARTH\n\
REF_FRAME = TEME\n\
TIME_SYSTEM = UTC\n\
START_TIME = 2023-07-05T00:00:00.000\n\
STOP_TIME = 2023-07-05T00:01:00.000\n\
META_STOP\n\
\n\
2023-07-05T00:00:00.000 4669.100451984387 4299.906600968693 2421.431831469871 -1.9396786296822213 5.132113846039738 -5.350577419254927\n\
2023-07-05T00:01:00.000 4542.12308004619 4597.758274437556 2095.085600307732 -2.291297333149908 4.79246395529679 -5.523479075225758\n";

/// An example of a pass schedule in CSV (one pass).
pub const PASSES_CSV_EXAMPLE: &str = "name,norad_id,aos_utc,tca_utc,los_utc,max_elevation_deg,aos_azimuth_deg,tca_azimuth_deg,los_azimuth_deg,duration_s,aos_at_window_start,los_at_window_end,visibility,sun_elevation_aos_deg,sun_elevation_tca_deg,sun_elevation_los_deg,visible_windows,visible_start_utc,visible_end_utc,shadow_entry_utc,shadow_exit_utc\r\n\
ISS (ZARYA),25544,2023-07-05T14:09:47.4289Z,2023-07-05T14:13:10.1756Z,2023-07-05T14:16:35.5053Z,80.210453045657,313.70525216227537,226.07906424664088,138.37846057156685,408.07635375300003,false,false,daylight,33.82876760600927,34.10035328591244,34.36469083861818,0,,,,\r\n";

/// An example of a pass schedule as a calendar (one pass).
pub const PASSES_ICS_EXAMPLE: &str = "BEGIN:VCALENDAR\r\n\
VERSION:2.0\r\n\
PRODID:-//satrack//pass schedule//EN\r\n\
CALSCALE:GREGORIAN\r\n\
METHOD:PUBLISH\r\n\
BEGIN:VEVENT\r\n\
UID:25544--30.0346%2C-51.2177-20230705T1409@satrack\r\n\
DTSTAMP:20261215T050251Z\r\n\
DTSTART:20230705T140947Z\r\n\
DTEND:20230705T141636Z\r\n\
SUMMARY:ISS (ZARYA) pass\\, max 80.2°\r\n\
DESCRIPTION:ISS (ZARYA) (NORAD 25544) over -30.0346\\,-51.2177\\nMax elevatio\r\n\
\x20n: 80.2°\\nAOS: 14:09:47 UTC\\, azimuth 313.7°\\nTCA: 14:13:10 UTC\\, azimut\r\n\
\x20h 226.1°\\nLOS: 14:16:35 UTC\\, azimuth 138.4°\\nDuration: 408 s\\nVisibilit\r\n\
\x20y: daylight\r\n\
TRANSP:TRANSPARENT\r\n\
END:VEVENT\r\n\
END:VCALENDAR\r\n";

/// An example of a catalog's positions in CSV (one satellite).
pub const POSITIONS_CSV_EXAMPLE: &str = "index,name,norad_id,lat_deg,lon_deg,alt_km,error_line,error\r\n\
0,ISS (ZARYA),25544,21.00154252352509,119.9067448024127,418.19270454311936,,\r\n";

/// Declares an endpoint's format enum: `json` (the default) and the variants
/// listed, each with its name, converting into [`Format`].
///
/// It reads from a string only, so that any other JSON value there is a 422
/// as well (serde_json reads a unit enum from a number as a syntax error).
macro_rules! offered_formats {
    ($(#[$meta:meta])* pub enum $name:ident { $($(#[$vmeta:meta])* $variant:ident = $text:literal),* $(,)? }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, Default, PartialEq, Eq, utoipa::ToSchema)]
        #[schema(rename_all = "lowercase")]
        pub enum $name {
            /// JSON, the default.
            #[default]
            Json,
            $($(#[$vmeta])* $variant),*
        }

        impl $name {
            const NAMES: &[&str] = &["json", $($text),*];
            const ALL: &[Self] = &[Self::Json, $(Self::$variant),*];
        }

        impl<'de> serde::Deserialize<'de> for $name {
            fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                let name = String::deserialize(deserializer)?;
                Self::NAMES
                    .iter()
                    .position(|&known| known == name)
                    .map(|i| Self::ALL[i])
                    .ok_or_else(|| serde::de::Error::unknown_variant(&name, Self::NAMES))
            }
        }

        impl From<$name> for $crate::api::request::format::Format {
            fn from(format: $name) -> Self {
                match format {
                    $name::Json => Self::Json,
                    $($name::$variant => Self::$variant),*
                }
            }
        }
    };
}
pub(crate) use offered_formats;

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_names_are_safe_in_a_quoted_header_parameter() {
        assert_eq!(filename("ephemeris-25544", Format::Csv), "ephemeris-25544.csv");
        assert_eq!(filename("passes \"x\"/..\\y", Format::Ics), "passes__x__.._y.ics");
    }
}
