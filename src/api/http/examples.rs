//! How the OpenAPI document shows the KML and CZML answers: their schemas and
//! their examples, written by the encoders themselves so that they cannot
//! drift from what is served.

use serde_json::{Value, json};
use utoipa::ToSchema;

use crate::formats::kml::Mark;
use crate::formats::{Data, Satellite, TrackLine, czml, kml};
use crate::frames::{Geodetic, Vector};
use crate::geo::footprint::Polygon;
use crate::time::Instant;

/// A CZML packet (schema for documentation). A CZML document is an array of
/// them, the first the document packet (`id` "document", `version` "1.0",
/// and a `clock` when the scene has times); each other one is an entity.
#[derive(ToSchema)]
pub struct CzmlPacket {
    /// The entity's id ("document" for the document packet).
    pub id: String,
    /// Its name.
    pub name: Option<String>,
    /// The packet of the entity this one belongs to.
    pub parent: Option<String>,
    /// On the document packet: the CZML version, "1.0".
    pub version: Option<String>,
    /// What CesiumJS shows in the entity's info box.
    pub description: Option<String>,
    /// When the entity exists, an ISO 8601 interval.
    pub availability: Option<String>,
    /// On the document packet: the clock's interval, current time and rate.
    #[schema(value_type = Option<Object>)]
    pub clock: Option<Value>,
    /// The satellite's position: `epoch`, `interpolationAlgorithm`,
    /// `interpolationDegree`, `referenceFrame` FIXED and `cartesian` samples
    /// [seconds from the epoch, x, y, z metres, …].
    #[schema(value_type = Option<Object>)]
    pub position: Option<Value>,
    /// A ground track part: `positions.cartographicDegrees` [lon, lat, 0, …], on the ground.
    #[schema(value_type = Option<Object>)]
    pub polyline: Option<Value>,
    /// An access-area ring: `positions.cartographicDegrees` [lon, lat, 0, …].
    #[schema(value_type = Option<Object>)]
    pub polygon: Option<Value>,
    /// The entity's values, as the GeoJSON answer's properties.
    #[schema(value_type = Option<Object>)]
    pub properties: Option<Value>,
    /// The satellite's label: its name, with its font, colours and offset.
    #[schema(value_type = Option<Object>)]
    pub label: Option<Value>,
    /// The satellite's point (or a ground track sample's): size and colour.
    #[schema(value_type = Option<Object>)]
    pub point: Option<Value>,
    /// The satellite's path: the line it draws through its samples.
    #[schema(value_type = Option<Object>)]
    pub path: Option<Value>,
}

fn iss() -> Satellite<'static> {
    Satellite { name: Some("ISS (ZARYA)"), norad_id: 25544 }
}

fn at(text: &str) -> Instant {
    Instant::parse_rfc3339(text).expect("the examples' times are RFC 3339")
}

/// Two samples a minute apart, as the ephemeris request's example gives them.
fn samples() -> ([Instant; 2], [Geodetic; 2], [Vector; 2]) {
    (
        [at("2023-07-05T00:00:00Z"), at("2023-07-05T00:01:00Z")],
        [
            Geodetic { lat_deg: 21.0015425, lon_deg: 119.9067448, alt_km: 418.192705 },
            Geodetic { lat_deg: 18.0671581, lon_deg: 122.3619722, alt_km: 417.994139 },
        ],
        [Vector::new(-3164.757021, 5502.182186, 2421.431831), Vector::new(-3459.421636, 5459.18173, 2095.0856)],
    )
}

fn data() -> Data {
    let mut data = Data::new();
    data.insert("norad_id".into(), 25544.into());
    data
}

/// What `write` writes, as text.
fn text(write: impl FnOnce(&mut Vec<u8>) -> std::io::Result<()>) -> String {
    let mut out = Vec::new();
    write(&mut out).expect("writing to memory does not fail");
    String::from_utf8(out).expect("the encoders write UTF-8")
}

/// What `write` writes, as JSON.
fn parsed(write: impl FnOnce(&mut Vec<u8>) -> std::io::Result<()>) -> Value {
    serde_json::from_str(&text(write)).expect("the CZML encoder writes JSON")
}

/// A two-sample ephemeris in KML.
pub fn ephemeris_kml() -> Value {
    let (times, geodetic, _) = samples();
    json!(text(|out| kml::ephemeris(out, iss(), &data(), &times, geodetic.into_iter())))
}

/// A two-sample ephemeris in CZML.
pub fn ephemeris_czml() -> Value {
    let (times, _, ecef) = samples();
    parsed(|out| czml::ephemeris(out, iss(), &data(), &times, ecef.into_iter()))
}

/// A track crossing the antimeridian, cut there, as its GeoJSON is.
const PARTS: [[[f64; 2]; 2]; 2] = [[[175.2, 41.3], [180.0, 38.9]], [[-180.0, 38.9], [-176.1, 36.7]]];

fn track_lines() -> Vec<Vec<[f64; 2]>> {
    PARTS.iter().map(|part| part.to_vec()).collect()
}

/// A ground track in KML.
pub fn ground_track_kml() -> Value {
    let parts = track_lines();
    let lines = [TrackLine { illumination: None, parts: &parts }];
    let span = (at("2023-07-05T00:00:00Z"), at("2023-07-05T00:02:00Z"));
    json!(text(|out| kml::ground_track(out, iss(), &data(), span, &lines, std::iter::empty())))
}

/// A ground track in CZML.
pub fn ground_track_czml() -> Value {
    let parts = track_lines();
    let lines = [TrackLine { illumination: None, parts: &parts }];
    let span = (at("2023-07-05T00:00:00Z"), at("2023-07-05T00:02:00Z"));
    parsed(|out| czml::ground_track(out, iss(), &data(), span, &lines, std::iter::empty()))
}

/// A small access area (a 10° ring of a few vertices), closed.
fn polygons() -> Vec<Polygon> {
    vec![vec![vec![[55.9, 46.6], [45.9, 36.6], [55.9, 26.6], [65.9, 36.6], [55.9, 46.6]]]]
}

/// An access area in KML.
pub fn footprint_kml() -> Value {
    json!(text(|out| kml::footprint(out, iss(), &data(), at("2023-07-05T03:00:00Z"), &polygons())))
}

/// An access area in CZML.
pub fn footprint_czml() -> Value {
    parsed(|out| czml::footprint(out, iss(), &data(), at("2023-07-05T03:00:00Z"), &polygons()))
}

/// A catalog of one at one time, in KML.
pub fn positions_kml() -> Value {
    let mark = Mark {
        name: Some("ISS (ZARYA)".into()),
        norad_id: 25544,
        position: Geodetic { lat_deg: 36.645068, lon_deg: 55.9133328, alt_km: 420.503751 },
        data: data(),
    };
    let time = at("2023-07-05T03:00:00Z");
    json!(text(|out| kml::positions(
        out,
        "positions at 2023-07-05T03:00:00.000Z",
        time,
        &Data::new(),
        [mark].into_iter()
    )))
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
