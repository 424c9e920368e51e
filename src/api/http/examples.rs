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
