//! CZML, the JSON stream CesiumJS loads (`Cesium.CzmlDataSource`): an array of
//! packets, the first the document packet (`"id": "document"`, `"version":
//! "1.0"`), the others one entity each.
//!
//! Positions of an ephemeris are Earth-fixed (`referenceFrame` FIXED) cartesian
//! metres, which Lagrange interpolation follows smoothly where longitudes
//! would jump at ±180°; map geometry is `cartographicDegrees` [longitude,
//! latitude, height] on the ground. Metres are rounded to the millimetre and
//! degrees to 1e-7 (about 1 cm), the precision the KML answers print.

use std::cell::RefCell;
use std::io::{self, Write};

use serde::Serialize;
use serde::ser::SerializeSeq;
use serde_json::{Value, json};

use super::{Data, Satellite, TrackLine, illumination_name};
use crate::frames::Vector;
use crate::geo::LonLat;
use crate::geo::footprint::Polygon;
use crate::geo::track::TrackSample;
use crate::light::shadow::Illumination;
use crate::time::Instant;

/// The media type of a CZML answer. CZML has none registered (CesiumJS' own
/// server sends `.czml` as `application/json`); a vendor-tree name with the
/// `+json` suffix (RFC 6839 §3.1) lets JSON tools read it and lets the
/// OpenAPI document give it its own schema beside the endpoint's JSON answer,
/// which generated clients then type alone. (They take an operation's first
/// JSON media type, and the document lists them in order: `application/json`
/// and `application/geo+json` come before this one.)
pub const MEDIA_TYPE: &str = "application/vnd.cesium.czml+json";
/// The degree of the Lagrange interpolation between ephemeris samples, at most:
/// CesiumJS' satellite examples use 5, which follows a LEO orbit sampled every
/// minute to well under a metre.
pub const INTERPOLATION_DEGREE: usize = 5;

/// Writes an ephemeris: the document packet, with a clock over the samples'
/// span, then one packet for the satellite with its `availability` (that
/// span), a label, a point, a path and its `position`: samples at `times`
/// (sorted, the first the `epoch`) of `positions_ecef_km` in metres,
/// interpolated by Lagrange polynomials of degree up to
/// [`INTERPOLATION_DEGREE`]. `data` is the packet's `properties` (but its
/// null values).
///
/// # Errors
/// Those of `out`.
///
/// # Example
/// ```
/// use satrack::formats::{Data, Satellite, czml};
/// use satrack::frames::Vector;
/// use satrack::time::Instant;
/// let t = Instant::parse_rfc3339("2009-11-24T00:00:00Z").unwrap();
/// let mut out = Vec::new();
/// let satellite = Satellite { name: Some("SAT"), norad_id: 1 };
/// czml::ephemeris(&mut out, satellite, &Data::new(), &[t], [Vector::new(7000.0, 0.0, 0.0)].into_iter())?;
/// let packets: serde_json::Value = serde_json::from_slice(&out).unwrap();
/// assert_eq!(packets[0]["id"], "document");
/// assert_eq!(packets[1]["position"]["cartesian"], serde_json::json!([0.0, 7_000_000.0, 0.0, 0.0]));
/// # Ok::<(), std::io::Error>(())
/// ```
pub fn ephemeris(
    out: impl Write,
    satellite: Satellite<'_>,
    data: &Data,
    times: &[Instant],
    positions_ecef_km: impl Iterator<Item = Vector>,
) -> io::Result<()> {
    let label = satellite.label();
    let (Some(&first), Some(&last)) = (times.first(), times.last()) else {
        return Czml::start(out, &document(&label, None))?.finish();
    };
    let interval = format!("{first}/{last}");
    let mut czml = Czml::start(out, &document(&label, Some((first, last))))?;
    let samples = times.iter().zip(positions_ecef_km).map(|(time, r)| {
        // Exact in integers, then divided: no 60.00000000000001 s offsets.
        let nanos = time.unix_nanos().saturating_sub(first.unix_nanos());
        [nanos as f64 / 1e9, metres(r.x), metres(r.y), metres(r.z)]
    });
    czml.packet(&SatellitePacket {
        id: format!("satellite/{}", satellite.norad_id),
        name: &label,
        description: format!("NORAD catalog number {}", satellite.norad_id),
        availability: &interval,
        properties: &shown(data),
        label: json!({
            "text": label,
            "font": "12pt sans-serif",
            "horizontalOrigin": "LEFT",
            "pixelOffset": {"cartesian2": [10, 0]},
            "fillColor": {"rgba": [255, 255, 0, 255]},
        }),
        point: json!({"pixelSize": 8, "color": {"rgba": [255, 255, 0, 255]}}),
        path: json!({
            "width": 2,
            "material": {"solidColor": {"color": {"rgba": [255, 255, 0, 160]}}},
            // A vertex at least at every sample, as the interpolation draws it.
            "resolution": sample_step_s(times).clamp(1.0, 600.0),
        }),
        position: SampledPosition {
            epoch: first.to_string(),
            interpolation_algorithm: "LAGRANGE",
            interpolation_degree: INTERPOLATION_DEGREE.min(times.len() - 1),
            reference_frame: "FIXED",
            cartesian: Flat::new(samples),
        },
    })?;
    czml.finish()
}

/// Writes a ground track: the document packet, a packet for the track, then
/// under it one polyline packet per part of each line (the parts cut at
/// ±180° as the GeoJSON answer's, clamped to the ground, coloured by
/// illumination when the track is split by it), then one point packet per
/// sample of `points`. `data` is the track packet's `properties` (but its null
/// values).
///
/// # Errors
/// Those of `out`.
pub fn ground_track(
    out: impl Write,
    satellite: Satellite<'_>,
    data: &Data,
    span: (Instant, Instant),
    lines: &[TrackLine<'_>],
    points: impl Iterator<Item = (TrackSample, Option<f64>)>,
) -> io::Result<()> {
    let label = satellite.label();
    let parent = format!("ground-track/{}", satellite.norad_id);
    let mut czml = Czml::start(out, &document(&format!("{label} ground track"), Some(span)))?;
    czml.packet(&json!({"id": parent, "name": format!("{label} ground track"), "properties": shown(data)}))?;
    for line in lines {
        let state = line.illumination.map(illumination_name);
        let colour = match line.illumination {
            None | Some(Illumination::Sunlit) => [255, 255, 0, 255],
            Some(Illumination::Penumbra) => [255, 128, 0, 255],
            Some(Illumination::Umbra) => [64, 128, 255, 255],
        };
        for (k, part) in line.parts.iter().enumerate() {
            let id = match state {
                Some(state) => format!("{parent}/{state}/{k}"),
                None => format!("{parent}/{k}"),
            };
            czml.packet(&PolylinePacket {
                id,
                parent: &parent,
                name: match state {
                    Some(state) => format!("{label} ({state})"),
                    None => label.to_string(),
                },
                polyline: Polyline {
                    positions: Degrees { cartographic_degrees: OnGround(part) },
                    clamp_to_ground: true,
                    width: 2,
                    material: json!({"solidColor": {"color": {"rgba": colour}}}),
                },
            })?;
        }
    }
    for (i, (sample, fraction)) in points.enumerate() {
        let mut properties = json!({"time": sample.time.to_string(), "alt_km": sample.alt_km});
        if let Some(fraction) = fraction {
            properties["illumination"] = illumination_name(Illumination::of(fraction)).into();
            properties["sunlit_fraction"] = fraction.into();
        }
        czml.packet(&json!({
            "id": format!("{parent}/sample/{i}"),
            "parent": parent,
            "name": sample.time.to_string(),
            "position": {"cartographicDegrees": [degrees(sample.lon_deg), degrees(sample.lat_deg), 0.0]},
            "point": {"pixelSize": 4, "heightReference": {"heightReference": "CLAMP_TO_GROUND"}, "color": {"rgba": [255, 255, 255, 255]}},
            "properties": properties,
        }))?;
    }
    czml.finish()
}

/// Writes an access area at `time`: the document packet, a packet for the
/// area with `data` as its `properties` (but its null values), and under it
/// one polygon packet per polygon of the GeoJSON answer (cut at ±180°: its
/// exterior ring as the positions and its other rings as holes; rhumb-line
/// edges, which are the straight longitude/latitude edges GeoJSON means; on
/// the ground, translucent); no polygon when the area is empty.
///
/// # Errors
/// Those of `out`.
pub fn footprint(
    out: impl Write,
    satellite: Satellite<'_>,
    data: &Data,
    time: Instant,
    polygons: &[Polygon],
) -> io::Result<()> {
    let name = format!("{} access area", satellite.label());
    let parent = format!("footprint/{}", satellite.norad_id);
    let mut czml = Czml::start(out, &document(&name, Some((time, time))))?;
    czml.packet(&json!({"id": parent, "name": name, "properties": shown(data)}))?;
    for (k, rings) in polygons.iter().enumerate() {
        czml.packet(&PolygonPacket {
            id: format!("{parent}/{k}"),
            parent: &parent,
            name: &name,
            polygon: PolygonGraphics {
                positions: Degrees { cartographic_degrees: OnGround(&rings[0]) },
                holes: (rings.len() > 1)
                    .then(|| Holes { cartographic_degrees: rings[1..].iter().map(|ring| OnGround(ring)).collect() }),
                arc_type: "RHUMB",
                material: json!({"solidColor": {"color": {"rgba": [0, 255, 255, 64]}}}),
            },
        })?;
    }
    czml.finish()
}

/// `data` but its null values: CesiumJS cannot read a null custom property
/// (it stops loading the document), and an absent one says the same.
fn shown(data: &Data) -> Data {
    data.iter().filter(|(_, value)| !value.is_null()).map(|(key, value)| (key.clone(), value.clone())).collect()
}

/// The document packet, with a clock over `span` when the answer has times.
fn document(name: &str, span: Option<(Instant, Instant)>) -> Value {
    let mut packet = json!({"id": "document", "name": name, "version": "1.0"});
    if let Some((first, last)) = span {
        packet["clock"] = json!({
            "interval": format!("{first}/{last}"),
            "currentTime": first.to_string(),
            "multiplier": 60,
            "range": "LOOP_STOP",
            "step": "SYSTEM_CLOCK_MULTIPLIER",
        });
    }
    packet
}

/// The smallest step between neighbouring sorted times, seconds (60 when there
/// is none).
fn sample_step_s(times: &[Instant]) -> f64 {
    times.windows(2).map(|w| w[1].seconds_since(w[0])).filter(|&s| s > 0.0).fold(f64::INFINITY, f64::min).min(60.0)
}

/// Kilometres to metres, rounded to the millimetre.
fn metres(km: f64) -> f64 {
    (km * 1e6).round() / 1e3
}

/// Degrees rounded to 1e-7.
fn degrees(value: f64) -> f64 {
    (value * 1e7).round() / 1e7
}

/// A CZML array being written, one packet at a time.
struct Czml<W: Write> {
    out: W,
}

impl<W: Write> Czml<W> {
    fn start(mut out: W, document: &Value) -> io::Result<Self> {
        out.write_all(b"[")?;
        serde_json::to_writer(&mut out, document)?;
        Ok(Self { out })
    }

    fn packet(&mut self, packet: &impl Serialize) -> io::Result<()> {
        self.out.write_all(b",\n")?;
        serde_json::to_writer(&mut self.out, packet)?;
        Ok(())
    }

    fn finish(mut self) -> io::Result<()> {
        self.out.write_all(b"]\n")?;
        self.out.flush()
    }
}

#[derive(Serialize)]
#[serde(bound = "")]
struct SatellitePacket<'a, I: Iterator<Item = [f64; 4]>> {
    id: String,
    name: &'a str,
    description: String,
    availability: &'a str,
    properties: &'a Data,
    label: Value,
    point: Value,
    path: Value,
    position: SampledPosition<I>,
}

#[derive(Serialize)]
#[serde(bound = "", rename_all = "camelCase")]
struct SampledPosition<I: Iterator<Item = [f64; 4]>> {
    epoch: String,
    interpolation_algorithm: &'static str,
    interpolation_degree: usize,
    reference_frame: &'static str,
    cartesian: Flat<I>,
}

#[derive(Serialize)]
struct PolylinePacket<'a> {
    id: String,
    parent: &'a str,
    name: String,
    polyline: Polyline<'a>,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct Polyline<'a> {
    positions: Degrees<'a>,
    clamp_to_ground: bool,
    width: u32,
    material: Value,
}

#[derive(Serialize)]
struct PolygonPacket<'a> {
    id: String,
    parent: &'a str,
    name: &'a str,
    polygon: PolygonGraphics<'a>,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct PolygonGraphics<'a> {
    positions: Degrees<'a>,
    #[serde(skip_serializing_if = "Option::is_none")]
    holes: Option<Holes<'a>>,
    arc_type: &'static str,
    material: Value,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct Degrees<'a> {
    cartographic_degrees: OnGround<'a>,
}

/// A polygon's holes, a flat list of points each.
#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct Holes<'a> {
    cartographic_degrees: Vec<OnGround<'a>>,
}

/// Longitude/latitude points as CZML's flat [lon, lat, 0, lon, lat, 0, …].
struct OnGround<'a>(&'a [LonLat]);

impl Serialize for OnGround<'_> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut seq = serializer.serialize_seq(Some(self.0.len() * 3))?;
        for &[lon, lat] in self.0 {
            seq.serialize_element(&degrees(lon))?;
            seq.serialize_element(&degrees(lat))?;
            seq.serialize_element(&0.0)?;
        }
        seq.end()
    }
}

/// Samples as CZML's flat [t, x, y, z, t, x, y, z, …], written as the
/// iterator makes them.
struct Flat<I>(RefCell<Option<I>>);

impl<I> Flat<I> {
    fn new(samples: I) -> Self {
        Self(RefCell::new(Some(samples)))
    }
}

impl<I: Iterator<Item = [f64; 4]>> Serialize for Flat<I> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let samples =
            self.0.borrow_mut().take().ok_or_else(|| serde::ser::Error::custom("samples are written once"))?;
        let mut seq = serializer.serialize_seq(None)?;
        for sample in samples {
            for value in sample {
                seq.serialize_element(&value)?;
            }
        }
        seq.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t(text: &str) -> Instant {
        Instant::parse_rfc3339(text).unwrap()
    }

    fn packets(write: impl FnOnce(&mut Vec<u8>) -> io::Result<()>) -> Vec<Value> {
        let mut out = Vec::new();
        write(&mut out).unwrap();
        serde_json::from_slice(&out).unwrap()
    }

    #[test]
    fn an_ephemeris_is_a_document_then_a_sampled_satellite() {
        let times = [t("2020-01-01T00:00:00Z"), t("2020-01-01T00:01:00Z"), t("2020-01-01T00:02:00Z")];
        let positions =
            [Vector::new(6778.1234567, 0.0, 0.0), Vector::new(0.0, 6778.0, 0.0), Vector::new(0.0, 0.0, -6778.0)];
        let name = "\"quoted\"\n";
        let p = packets(|out| {
            ephemeris(out, Satellite { name: Some(name), norad_id: 25544 }, &Data::new(), &times, positions.into_iter())
        });
        assert_eq!(p.len(), 2);
        assert_eq!(p[0]["version"], "1.0");
        assert_eq!(p[0]["clock"]["interval"], "2020-01-01T00:00:00.000Z/2020-01-01T00:02:00.000Z");
        assert_eq!(p[1]["id"], "satellite/25544");
        assert_eq!(p[1]["name"], name, "names are JSON strings, escaped");
        assert_eq!(p[1]["label"]["text"], name);
        assert_eq!(p[1]["availability"], p[0]["clock"]["interval"]);
        let position = &p[1]["position"];
        assert_eq!(position["epoch"], "2020-01-01T00:00:00.000Z");
        assert_eq!(position["referenceFrame"], "FIXED");
        assert_eq!(position["interpolationAlgorithm"], "LAGRANGE");
        assert_eq!(position["interpolationDegree"], 2, "no higher than the samples allow");
        assert_eq!(
            position["cartesian"],
            json!([0.0, 6778123.457, 0.0, 0.0, 60.0, 0.0, 6778000.0, 0.0, 120.0, 0.0, 0.0, -6778000.0])
        );
        assert_eq!(p[1]["path"]["resolution"], 60.0);
    }

    #[test]
    fn ground_track_parts_are_polylines_under_the_track() {
        let parts = vec![vec![[170.0, 0.0], [180.0, 1.00000004]], vec![[-180.0, 1.0], [-170.0, 2.0]]];
        let lines = [TrackLine { illumination: None, parts: &parts }];
        let start = t("2020-01-01T00:00:00Z");
        let mut data = Data::new();
        data.insert("norad_id".into(), 7.into());
        let p = packets(|out| {
            ground_track(
                out,
                Satellite { name: Some("S"), norad_id: 7 },
                &data,
                (start, start),
                &lines,
                std::iter::empty(),
            )
        });
        assert_eq!(p.len(), 4);
        assert_eq!(p[1]["id"], "ground-track/7");
        assert_eq!(p[1]["properties"]["norad_id"], 7);
        assert_eq!(p[2]["parent"], "ground-track/7");
        assert_eq!(p[2]["polyline"]["clampToGround"], true);
        assert_eq!(p[2]["polyline"]["positions"]["cartographicDegrees"], json!([170.0, 0.0, 0.0, 180.0, 1.0, 0.0]));
        assert_eq!(p[3]["id"], "ground-track/7/1");
    }

    #[test]
    fn an_empty_footprint_has_no_polygon() {
        let time = t("2020-01-01T00:00:00Z");
        let sat = Satellite { name: None, norad_id: 9 };
        let mut data = Data::new();
        data.insert("pole".into(), Value::Null);
        data.insert("empty".into(), true.into());
        let p = packets(|out| footprint(out, sat, &data, time, &[]));
        assert_eq!(p.len(), 2);
        assert_eq!(p[1]["properties"], json!({"empty": true}), "null values are left out");
        assert_eq!(p[1]["name"], "NORAD 9 access area");
        let ring = vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 0.0]];
        let p = packets(|out| footprint(out, sat, &Data::new(), time, &[vec![ring.clone()]]));
        assert_eq!(p[2]["polygon"]["arcType"], "RHUMB");
        assert_eq!(p[2]["polygon"]["positions"]["cartographicDegrees"].as_array().unwrap().len(), 12);
        assert!(p[2]["polygon"].get("holes").is_none());
        // A hole: CZML's list of lists of positions.
        let exterior = vec![[-10.0, -10.0], [10.0, -10.0], [10.0, 10.0], [-10.0, 10.0], [-10.0, -10.0]];
        let hole: Vec<_> = ring.into_iter().rev().collect();
        let p = packets(|out| footprint(out, sat, &Data::new(), time, &[vec![exterior, hole]]));
        let holes = p[2]["polygon"]["holes"]["cartographicDegrees"].as_array().unwrap();
        assert_eq!(holes.len(), 1);
        assert_eq!(holes[0].as_array().unwrap().len(), 12);
    }
}
