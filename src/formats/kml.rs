//! KML 2.2 (OGC 07-147r2) with Google's `gx` extension for tracks, as Google
//! Earth reads it.
//!
//! Coordinates are printed to [`DEGREE_DECIMALS`] decimals of a degree (about
//! 1 cm on the ground) and heights to [`METRE_DECIMALS`] decimals of a metre;
//! times as the JSON answers print them. Text (names, values) is escaped, and
//! characters XML 1.0 cannot hold at all (most control characters) become
//! U+FFFD, so that no element-set name makes the document unreadable.

use std::borrow::Cow;
use std::io::{self, Write};

use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, BytesText, Event};

use super::{Data, Satellite, TrackLine, illumination_name};
use crate::frames::Geodetic;
use crate::geo::LonLat;
use crate::geo::footprint::Polygon;
use crate::geo::track::TrackSample;
use crate::light::shadow::Illumination;
use crate::time::Instant;

/// The media type of KML (registered by Google with IANA).
pub const MEDIA_TYPE: &str = "application/vnd.google-earth.kml+xml";
/// Decimals of a printed longitude or latitude, degrees: 1e-7° is about 1 cm.
pub const DEGREE_DECIMALS: usize = 7;
/// Decimals of a printed height, metres.
pub const METRE_DECIMALS: usize = 3;

const KML_NS: &str = "http://www.opengis.net/kml/2.2";
const GX_NS: &str = "http://www.google.com/kml/ext/2.2";

/// The styles every document defines: `(id, line colour, line width, fill)`,
/// colours as KML writes them (aabbggrr).
const STYLES: [(&str, &str, u32, Option<&str>); 5] = [
    ("track", "ff00ffff", 2, None),
    ("sunlit", "ff00ffff", 2, None),
    ("penumbra", "ff0080ff", 2, None),
    ("umbra", "ffff8040", 2, None),
    ("footprint", "ff00ffff", 2, Some("4000ffff")),
];

/// Writes an ephemeris as one Placemark holding a `gx:Track`: a `<when>` per
/// time, then a `<gx:coord>` (longitude, latitude in degrees, height in
/// metres) per position, in the same order, `altitudeMode` absolute. Google
/// Earth plays it on its time slider.
///
/// `times` and `positions` pair up one to one; `data` goes in the Placemark's
/// `ExtendedData`. The height is the one of the answer's Earth model (the
/// WGS84 ellipsoid by default), not above mean sea level as KML defines
/// absolute: they differ by at most about 100 m, the geoid's undulation.
///
/// # Errors
/// Those of `out`.
///
/// # Example
/// ```
/// use satrack::formats::{Data, Satellite, kml};
/// use satrack::frames::Geodetic;
/// use satrack::time::Instant;
/// let t = Instant::parse_rfc3339("2009-11-24T00:00:00Z").unwrap();
/// let here = Geodetic { lat_deg: 10.0, lon_deg: 20.0, alt_km: 400.0 };
/// let satellite = Satellite { name: Some("SAT & CO"), norad_id: 25544 };
/// let mut out = Vec::new();
/// kml::ephemeris(&mut out, satellite, &Data::new(), &[t], [here].into_iter())?;
/// let text = String::from_utf8(out).unwrap();
/// assert!(text.contains("<name>SAT &amp; CO</name>"));
/// assert!(text.contains("<when>2009-11-24T00:00:00.000Z</when>"));
/// assert!(text.contains("<gx:coord>20.0000000 10.0000000 400000.000</gx:coord>"));
/// # Ok::<(), std::io::Error>(())
/// ```
pub fn ephemeris(
    out: impl Write,
    satellite: Satellite<'_>,
    data: &Data,
    times: &[Instant],
    positions: impl Iterator<Item = Geodetic>,
) -> io::Result<()> {
    let label = satellite.label();
    let mut kml = Kml::start(out, &label)?;
    let span = times.first().zip(times.last()).map(|(&first, &last)| When::Span(first, last));
    kml.placemark_head(&label, &satellite, span, "track", data)?;
    kml.open_with("gx:Track", None)?;
    kml.text("altitudeMode", "absolute")?;
    for time in times {
        kml.text("when", &time.to_string())?;
    }
    for p in positions {
        kml.open_with("gx:coord", None)?;
        write!(
            kml.raw(),
            "{:.*} {:.*} {:.*}",
            DEGREE_DECIMALS,
            p.lon_deg,
            DEGREE_DECIMALS,
            p.lat_deg,
            METRE_DECIMALS,
            p.alt_km * 1e3
        )?;
        kml.close("gx:coord")?;
    }
    kml.close("gx:Track")?;
    kml.close("Placemark")?;
    kml.finish()
}

/// Writes a ground track: one Placemark per line (one line, or one per
/// illumination state), a MultiGeometry of LineStrings cut at ±180° as the
/// GeoJSON answer is, clamped to the ground and tessellated; then one Point
/// Placemark per sample of `points` (its time as its name and TimeStamp, its
/// height and, when known, its sunlit fraction and illumination in
/// ExtendedData).
///
/// `span` is the track's first and last time (a TimeSpan on each line);
/// `data` goes in each line's ExtendedData, with the line's illumination.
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
    let mut kml = Kml::start(out, &format!("{label} ground track"))?;
    for line in lines {
        let (name, style) = match line.illumination {
            Some(state) => (format!("{label} ({})", illumination_name(state)), illumination_name(state)),
            None => (label.to_string(), "track"),
        };
        let mut own = data.clone();
        if let Some(state) = line.illumination {
            own.insert("illumination".into(), illumination_name(state).into());
        }
        kml.placemark_head(&name, &satellite, Some(When::Span(span.0, span.1)), style, &own)?;
        if !line.parts.is_empty() {
            kml.open_with("MultiGeometry", None)?;
            for part in line.parts {
                kml.open_with("LineString", None)?;
                kml.text("tessellate", "1")?;
                kml.text("altitudeMode", "clampToGround")?;
                kml.coordinates(part)?;
                kml.close("LineString")?;
            }
            kml.close("MultiGeometry")?;
        }
        kml.close("Placemark")?;
    }
    for (sample, fraction) in points {
        let mut own = Data::new();
        own.insert("time".into(), sample.time.to_string().into());
        own.insert("alt_km".into(), sample.alt_km.into());
        if let Some(fraction) = fraction {
            own.insert("illumination".into(), illumination_name(Illumination::of(fraction)).into());
            own.insert("sunlit_fraction".into(), fraction.into());
        }
        let time = sample.time.to_string();
        kml.placemark_head(&time, &satellite, Some(When::At(sample.time)), "sample", &own)?;
        kml.open_with("Point", None)?;
        kml.text("altitudeMode", "clampToGround")?;
        kml.coordinates(&[[sample.lon_deg, sample.lat_deg]])?;
        kml.close("Point")?;
        kml.close("Placemark")?;
    }
    kml.finish()
}

/// Writes an access area at `time`: one Placemark with a Polygon, or a
/// MultiGeometry of Polygons for an area cut at ±180° (the GeoJSON answer's
/// rings: an outer boundary each, and inner ones for its holes), clamped to
/// the ground and tessellated; no geometry when the area is empty. `data`
/// goes in its ExtendedData.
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
    let mut kml = Kml::start(out, &name)?;
    kml.placemark_head(&name, &satellite, Some(When::At(time)), "footprint", data)?;
    let polygon = |kml: &mut Kml<_>, rings: &Polygon| -> io::Result<()> {
        kml.open_with("Polygon", None)?;
        kml.text("tessellate", "1")?;
        kml.text("altitudeMode", "clampToGround")?;
        for (k, ring) in rings.iter().enumerate() {
            let boundary = if k == 0 { "outerBoundaryIs" } else { "innerBoundaryIs" };
            kml.open_with(boundary, None)?;
            kml.open_with("LinearRing", None)?;
            kml.coordinates(ring)?;
            kml.close("LinearRing")?;
            kml.close(boundary)?;
        }
        kml.close("Polygon")
    };
    match polygons {
        [] => {}
        [rings] => polygon(&mut kml, rings)?,
        _ => {
            kml.open_with("MultiGeometry", None)?;
            for rings in polygons {
                polygon(&mut kml, rings)?;
            }
            kml.close("MultiGeometry")?;
        }
    }
    kml.close("Placemark")?;
    kml.finish()
}

/// A satellite of a catalog at one time.
#[derive(Debug, Clone, PartialEq)]
pub struct Mark {
    /// The satellite's name, if its set had one.
    pub name: Option<String>,
    /// NORAD catalog number.
    pub norad_id: u64,
    /// Where it is: the sub-satellite point and its height.
    pub position: Geodetic,
    /// What goes in its ExtendedData.
    pub data: Data,
}

/// Writes a catalog's positions at `time`: one Placemark per mark, named for
/// its satellite, with its catalog number in the description, a TimeStamp,
/// its data in ExtendedData, and a Point at its height (altitudeMode
/// absolute, extruded to the ground). `name` names the document, and `data`
/// goes in its ExtendedData.
///
/// # Errors
/// Those of `out`.
pub fn positions(
    out: impl Write,
    name: &str,
    time: Instant,
    data: &Data,
    marks: impl Iterator<Item = Mark>,
) -> io::Result<()> {
    let mut kml = Kml::start(out, name)?;
    kml.data(data)?;
    for mark in marks {
        let satellite = Satellite { name: mark.name.as_deref(), norad_id: mark.norad_id };
        kml.placemark_head(&satellite.label(), &satellite, Some(When::At(time)), "satellite", &mark.data)?;
        kml.open_with("Point", None)?;
        kml.text("extrude", "1")?;
        kml.text("altitudeMode", "absolute")?;
        kml.open_with("coordinates", None)?;
        let p = mark.position;
        write!(
            kml.raw(),
            "{:.*},{:.*},{:.*}",
            DEGREE_DECIMALS,
            p.lon_deg,
            DEGREE_DECIMALS,
            p.lat_deg,
            METRE_DECIMALS,
            p.alt_km * 1e3
        )?;
        kml.close("coordinates")?;
        kml.close("Point")?;
        kml.close("Placemark")?;
    }
    kml.finish()
}

/// A feature's time: an instant or a span.
enum When {
    At(Instant),
    Span(Instant, Instant),
}

/// A KML document being written.
struct Kml<W: Write> {
    xml: Writer<W>,
}

impl<W: Write> Kml<W> {
    /// Opens the document named `name`, with its styles.
    fn start(out: W, name: &str) -> io::Result<Self> {
        let mut kml = Self { xml: Writer::new(out) };
        kml.xml.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
        kml.open_with("kml", Some(&[("xmlns", KML_NS), ("xmlns:gx", GX_NS)]))?;
        kml.open_with("Document", None)?;
        kml.text("name", name)?;
        for (id, colour, width, fill) in STYLES {
            kml.open_with("Style", Some(&[("id", id)]))?;
            kml.open_with("LineStyle", None)?;
            kml.text("color", colour)?;
            kml.text("width", &width.to_string())?;
            kml.close("LineStyle")?;
            if let Some(fill) = fill {
                kml.open_with("PolyStyle", None)?;
                kml.text("color", fill)?;
                kml.close("PolyStyle")?;
            }
            kml.close("Style")?;
        }
        Ok(kml)
    }

    /// Opens a Placemark and writes what comes before its geometry, in the
    /// order the KML schema wants: name, description, time, style, data.
    fn placemark_head(
        &mut self,
        name: &str,
        satellite: &Satellite<'_>,
        when: Option<When>,
        style: &str,
        data: &Data,
    ) -> io::Result<()> {
        self.open_with("Placemark", None)?;
        self.text("name", name)?;
        self.text("description", &format!("NORAD catalog number {}", satellite.norad_id))?;
        match when {
            Some(When::At(time)) => {
                self.open_with("TimeStamp", None)?;
                self.text("when", &time.to_string())?;
                self.close("TimeStamp")?;
            }
            Some(When::Span(begin, end)) => {
                self.open_with("TimeSpan", None)?;
                self.text("begin", &begin.to_string())?;
                self.text("end", &end.to_string())?;
                self.close("TimeSpan")?;
            }
            None => {}
        }
        if STYLES.iter().any(|(id, ..)| *id == style) {
            self.text("styleUrl", &format!("#{style}"))?;
        }
        self.data(data)
    }

    /// `ExtendedData` holding `data`, but its null values; nothing if none is left.
    fn data(&mut self, data: &Data) -> io::Result<()> {
        let shown: Vec<_> = data.iter().filter(|(_, value)| !value.is_null()).collect();
        if !shown.is_empty() {
            self.open_with("ExtendedData", None)?;
            for (key, value) in shown {
                self.open_with("Data", Some(&[("name", key)]))?;
                let text = match value {
                    serde_json::Value::String(text) => Cow::Borrowed(text.as_str()),
                    other => Cow::Owned(other.to_string()),
                };
                self.text("value", &text)?;
                self.close("Data")?;
            }
            self.close("ExtendedData")?;
        }
        Ok(())
    }

    /// `<coordinates>` of longitude,latitude pairs, space separated.
    fn coordinates(&mut self, points: &[LonLat]) -> io::Result<()> {
        self.open_with("coordinates", None)?;
        for (i, [lon, lat]) in points.iter().enumerate() {
            let sep = if i == 0 { "" } else { " " };
            write!(self.raw(), "{sep}{lon:.*},{lat:.*}", DEGREE_DECIMALS, DEGREE_DECIMALS)?;
        }
        self.close("coordinates")
    }

    fn open_with(&mut self, tag: &str, attributes: Option<&[(&str, &str)]>) -> io::Result<()> {
        let mut start = BytesStart::new(tag);
        for &(key, value) in attributes.unwrap_or_default() {
            start.push_attribute((key, xml_chars(value).as_ref()));
        }
        self.xml.write_event(Event::Start(start))
    }

    fn close(&mut self, tag: &str) -> io::Result<()> {
        self.xml.write_event(Event::End(BytesEnd::new(tag)))
    }

    /// An element holding `text`, escaped.
    fn text(&mut self, tag: &str, text: &str) -> io::Result<()> {
        self.xml.create_element(tag).write_text_content(BytesText::new(&xml_chars(text)))?;
        Ok(())
    }

    /// The output itself, for numbers, which need no escaping.
    fn raw(&mut self) -> &mut W {
        self.xml.get_mut()
    }

    fn finish(mut self) -> io::Result<()> {
        self.close("Document")?;
        self.close("kml")?;
        self.xml.into_inner().flush()
    }
}

/// `text` with every character XML 1.0 cannot hold (its `Char` production:
/// control characters but tab, line feed and carriage return; U+FFFE and
/// U+FFFF) replaced by U+FFFD.
fn xml_chars(text: &str) -> Cow<'_, str> {
    let allowed = |c: char| matches!(c, '\t' | '\n' | '\r') || !(c < ' ' || c == '\u{FFFE}' || c == '\u{FFFF}');
    if text.chars().all(allowed) {
        Cow::Borrowed(text)
    } else {
        Cow::Owned(text.chars().map(|c| if allowed(c) { c } else { '\u{FFFD}' }).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t(text: &str) -> Instant {
        Instant::parse_rfc3339(text).unwrap()
    }

    fn text_of(write: impl FnOnce(&mut Vec<u8>) -> io::Result<()>) -> String {
        let mut out = Vec::new();
        write(&mut out).unwrap();
        String::from_utf8(out).unwrap()
    }

    /// Every element of `text` in document order, read back by quick-xml: a
    /// well-formedness check.
    fn elements(text: &str) -> Vec<String> {
        let mut reader = quick_xml::Reader::from_str(text);
        let mut names = Vec::new();
        loop {
            match reader.read_event().expect("well-formed XML") {
                Event::Start(e) | Event::Empty(e) => names.push(e.name().as_ref().to_owned()),
                Event::Eof => return names,
                _ => {}
            }
        }
    }

    #[test]
    fn names_are_escaped_and_control_characters_replaced() {
        let name = "<b>Evil & \"co\"</b>\u{1}\u{FFFF}";
        let satellite = Satellite { name: Some(name), norad_id: 1 };
        let mut data = Data::new();
        data.insert("name".into(), name.into());
        let text = text_of(|out| {
            footprint(
                out,
                satellite,
                &data,
                t("2020-01-01T00:00:00Z"),
                &[vec![vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]]],
            )
        });
        assert!(!text.contains("<b>"), "{text}");
        assert!(text.contains("&lt;b&gt;Evil &amp; &quot;co&quot;&lt;/b&gt;\u{FFFD}\u{FFFD} access area"), "{text}");
        let names = elements(&text);
        assert_eq!(names.iter().filter(|n| *n == "b").count(), 0);
        assert_eq!(names.iter().filter(|n| *n == "Polygon").count(), 1);
    }

    #[test]
    fn a_hole_is_an_inner_boundary() {
        let exterior = vec![[-180.0, -90.0], [180.0, -90.0], [180.0, 90.0], [-180.0, 90.0], [-180.0, -90.0]];
        let hole = vec![[0.0, 0.0], [0.0, 1.0], [1.0, 0.0], [0.0, 0.0]];
        let satellite = Satellite { name: None, norad_id: 1 };
        let text =
            text_of(|out| footprint(out, satellite, &Data::new(), t("2020-01-01T00:00:00Z"), &[vec![exterior, hole]]));
        let names = elements(&text);
        let count = |name: &str| names.iter().filter(|n| *n == name).count();
        assert_eq!((count("Polygon"), count("outerBoundaryIs"), count("innerBoundaryIs")), (1, 1, 1), "{text}");
        let inner = &text[text.find("<innerBoundaryIs>").unwrap()..];
        assert!(
            inner.contains("0.0000000,0.0000000 0.0000000,1.0000000 1.0000000,0.0000000 0.0000000,0.0000000"),
            "{inner}"
        );
    }

    #[test]
    fn a_track_has_a_when_and_a_coord_per_sample_in_order() {
        let times = [t("2020-01-01T00:00:00Z"), t("2020-01-01T00:01:00.5Z")];
        let points = [
            Geodetic { lat_deg: -1.5, lon_deg: 179.99999999, alt_km: 420.1234567 },
            Geodetic { lat_deg: 2.0, lon_deg: -179.5, alt_km: 421.0 },
        ];
        let text = text_of(|out| {
            ephemeris(out, Satellite { name: None, norad_id: 25544 }, &Data::new(), &times, points.into_iter())
        });
        let names = elements(&text);
        let track: Vec<&str> = names.iter().map(String::as_str).skip_while(|n| *n != "gx:Track").collect();
        assert_eq!(track, ["gx:Track", "altitudeMode", "when", "when", "gx:coord", "gx:coord"]);
        assert!(text.contains("<name>NORAD 25544</name>"));
        assert!(text.contains("<when>2020-01-01T00:01:00.500Z</when>"));
        assert!(text.contains("<gx:coord>180.0000000 -1.5000000 420123.457</gx:coord>"), "{text}");
        assert!(text.contains("<begin>2020-01-01T00:00:00.000Z</begin><end>2020-01-01T00:01:00.500Z</end>"));
    }

    #[test]
    fn a_ground_track_has_a_line_string_per_part_and_a_point_per_sample() {
        let parts = vec![vec![[170.0, 0.0], [180.0, 1.0]], vec![[-180.0, 1.0], [-170.0, 2.0]]];
        let lines = [TrackLine { illumination: Some(Illumination::Umbra), parts: &parts }];
        let start = t("2020-01-01T00:00:00Z");
        let sample = TrackSample { time: start, lat_deg: 0.0, lon_deg: 170.0, alt_km: 400.0 };
        let text = text_of(|out| {
            ground_track(
                out,
                Satellite { name: Some("S"), norad_id: 7 },
                &Data::new(),
                (start, start),
                &lines,
                [(sample, Some(0.0))].into_iter(),
            )
        });
        let names = elements(&text);
        assert_eq!(names.iter().filter(|n| *n == "LineString").count(), 2);
        assert_eq!(names.iter().filter(|n| *n == "Point").count(), 1);
        assert!(text.contains("<coordinates>170.0000000,0.0000000 180.0000000,1.0000000</coordinates>"));
        assert!(text.contains("<name>S (umbra)</name>"));
        assert!(text.contains("<styleUrl>#umbra</styleUrl>"));
        assert!(text.contains("<Data name=\"illumination\"><value>umbra</value></Data>"), "{text}");
    }

    #[test]
    fn positions_are_extruded_points_at_their_height() {
        let mut data = Data::new();
        data.insert("norad_id".into(), 25544.into());
        data.insert("nothing".into(), serde_json::Value::Null);
        let mark = Mark {
            name: Some("ISS (ZARYA)".into()),
            norad_id: 25544,
            position: Geodetic { lat_deg: 51.6, lon_deg: -0.1, alt_km: 410.5 },
            data,
        };
        let text =
            text_of(|out| positions(out, "positions", t("2020-01-01T00:00:00Z"), &Data::new(), [mark].into_iter()));
        assert!(text.contains("<coordinates>-0.1000000,51.6000000,410500.000</coordinates>"), "{text}");
        assert!(text.contains("<Data name=\"norad_id\"><value>25544</value></Data>"));
        assert!(!text.contains("nothing"), "null values are left out");
        assert_eq!(elements(&text).iter().filter(|n| *n == "Placemark").count(), 1);
    }
}
