//! KML and CZML answers: their headers, their structure, and their values read
//! back against the JSON (or GeoJSON) answer to the same request, to the
//! precision they print (1e-7° and 1 mm).

use axum::http::StatusCode;
use quick_xml::events::Event;
use serde_json::{Value, json};

use crate::common::*;

const ISS: &str = "ISS (ZARYA)\n1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
                   2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";
const KML: &str = "application/vnd.google-earth.kml+xml";
/// Half the last printed decimal of a degree, and a little for the binary.
const DEG: f64 = 0.5e-7 + 1e-12;
/// Half the last printed decimal of a metre.
const MM: f64 = 0.5e-3 + 1e-9;

/// An XML element read back: its name, attributes, text and children.
#[derive(Debug, Default)]
struct Element {
    name: String,
    attributes: Vec<(String, String)>,
    text: String,
    children: Vec<Element>,
}

impl Element {
    /// Parses a whole document with quick-xml, checking it is well-formed.
    fn parse(body: &[u8]) -> Element {
        let text = std::str::from_utf8(body).expect("KML is UTF-8");
        let mut reader = quick_xml::Reader::from_str(text);
        reader.config_mut().check_end_names = true;
        let mut stack = vec![Element::default()];
        loop {
            match reader.read_event().unwrap_or_else(|e| panic!("not well-formed ({e}): {text}")) {
                Event::Start(e) => {
                    let attributes = e
                        .attributes()
                        .map(|a| {
                            let a = a.unwrap();
                            let value = a.normalized_value(quick_xml::XmlVersion::Explicit1_0).unwrap().into_owned();
                            (a.key.as_ref().to_owned(), value)
                        })
                        .collect();
                    let name = e.name().as_ref().to_owned();
                    stack.push(Element { name, attributes, ..Element::default() });
                }
                Event::End(_) => {
                    let done = stack.pop().unwrap();
                    stack.last_mut().unwrap().children.push(done);
                }
                Event::Text(t) => stack.last_mut().unwrap().text.push_str(&t.xml10_content()),
                Event::GeneralRef(r) => {
                    let c = quick_xml::escape::resolve_predefined_entity(&r).expect("a predefined entity");
                    stack.last_mut().unwrap().text.push_str(c);
                }
                Event::Eof => break,
                _ => {}
            }
        }
        assert_eq!(stack.len(), 1, "every element closed");
        stack.pop().unwrap().children.pop().expect("a root element")
    }

    fn all<'a>(&'a self, name: &str) -> Vec<&'a Element> {
        let mut found = Vec::new();
        for child in &self.children {
            if child.name == name {
                found.push(child);
            }
            found.extend(child.all(name));
        }
        found
    }

    fn child(&self, name: &str) -> &Element {
        self.children.iter().find(|c| c.name == name).unwrap_or_else(|| panic!("no <{name}> in <{}>", self.name))
    }

    /// The `<value>` of `<Data name="key">` in this feature's ExtendedData.
    fn data(&self, key: &str) -> Option<String> {
        let data = self.children.iter().find(|c| c.name == "ExtendedData")?;
        data.children
            .iter()
            .find(|d| d.attributes.iter().any(|(k, v)| k == "name" && v == key))
            .map(|d| d.child("value").text.clone())
    }
}

/// The numbers of a KML `<coordinates>` text: tuples split at whitespace, then at commas.
fn tuples(text: &str) -> Vec<Vec<f64>> {
    text.split_whitespace().map(|t| t.split(',').map(|n| n.parse().unwrap()).collect()).collect()
}

fn assert_lon_lat(got: &[f64], want: &Value, context: &str) {
    assert!((got[0] - f(&want[0])).abs() <= DEG, "{context}: longitude {got:?} against {want}");
    assert!((got[1] - f(&want[1])).abs() <= DEG, "{context}: latitude {got:?} against {want}");
}

fn assert_download(reply: &Reply, content_type: &str, filename: &str) {
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
    assert_eq!(reply.content_type, content_type);
    let disposition = reply.headers.get("content-disposition").expect("a download").to_str().unwrap();
    assert_eq!(disposition, format!("attachment; filename=\"{filename}\""));
}

fn with_format(mut body: Value, format: &str) -> Value {
    body["format"] = json!(format);
    body
}

fn ephemeris_request() -> Value {
    json!({"tle": ISS, "start": "2023-07-05T00:00:00Z", "stop": "2023-07-05T01:40:00Z", "step_s": 30})
}

#[tokio::test]
async fn an_ephemeris_in_kml_is_a_gx_track_of_the_json_points() {
    let json = post("/v1/ephemeris", &ephemeris_request()).await.json();
    let points = json["points"].as_array().unwrap();
    let reply = post("/v1/ephemeris", &with_format(ephemeris_request(), "kml")).await;
    assert_download(&reply, KML, "ephemeris-25544.kml");
    let kml = Element::parse(&reply.body);
    assert_eq!(kml.name, "kml");
    assert!(kml.attributes.contains(&("xmlns".into(), "http://www.opengis.net/kml/2.2".into())));
    let placemarks = kml.all("Placemark");
    assert_eq!(placemarks.len(), 1);
    assert_eq!(placemarks[0].child("name").text, "ISS (ZARYA)");
    assert_eq!(placemarks[0].data("norad_id").as_deref(), Some("25544"));
    let span = placemarks[0].child("TimeSpan");
    assert_eq!(span.child("begin").text, points[0]["time"].as_str().unwrap());
    assert_eq!(span.child("end").text, points.last().unwrap()["time"].as_str().unwrap());
    let track = placemarks[0].child("gx:Track");
    assert_eq!(track.child("altitudeMode").text, "absolute");
    let whens: Vec<&str> = track.all("when").iter().map(|w| w.text.as_str()).collect();
    let coords = track.all("gx:coord");
    assert_eq!(whens.len(), points.len());
    assert_eq!(coords.len(), points.len());
    for ((point, when), coord) in points.iter().zip(whens).zip(coords) {
        assert_eq!(when, point["time"]);
        let c: Vec<f64> = coord.text.split(' ').map(|n| n.parse().unwrap()).collect();
        assert_eq!(c.len(), 3, "longitude, latitude, height: {}", coord.text);
        assert_lon_lat(&c, &json!([point["lon_deg"], point["lat_deg"]]), when);
        assert!(
            (c[2] - f(&point["alt_km"]) * 1e3).abs() <= MM,
            "{when}: height {} m against {}",
            c[2],
            point["alt_km"]
        );
    }
}

#[tokio::test]
async fn an_ephemeris_in_czml_samples_the_json_ecef_positions_in_metres() {
    // Times out of order come back sorted, as a track is drawn, and each once.
    let times = ["2023-07-05T00:10:00Z", "2023-07-05T00:00:00Z", "2023-07-05T00:01:00Z", "2023-07-05T00:05:30.25Z"];
    let mut repeated = times.to_vec();
    repeated.push("2023-07-05T00:01:00.000Z");
    let request = json!({"tle": ISS, "times": times});
    let json = post("/v1/ephemeris", &request).await.json();
    let reply = post("/v1/ephemeris", &json!({"tle": ISS, "times": repeated, "format": "czml"})).await;
    assert_download(&reply, "application/vnd.cesium.czml+json", "ephemeris-25544.czml");
    let packets = reply.json();
    let packets = packets.as_array().expect("CZML is an array of packets");
    assert_eq!(packets.len(), 2);
    assert_eq!(packets[0]["id"], "document");
    assert_eq!(packets[0]["version"], "1.0");
    assert_eq!(packets[0]["clock"]["interval"], "2023-07-05T00:00:00.000Z/2023-07-05T00:10:00.000Z");
    let satellite = &packets[1];
    assert_eq!(satellite["id"], "satellite/25544");
    assert_eq!(satellite["name"], "ISS (ZARYA)");
    assert_eq!(satellite["label"]["text"], "ISS (ZARYA)");
    assert!(satellite["path"].is_object());
    assert_eq!(satellite["availability"], packets[0]["clock"]["interval"]);
    assert_eq!(satellite["properties"]["norad_id"], 25544);
    let position = &satellite["position"];
    assert_eq!(position["epoch"], "2023-07-05T00:00:00.000Z");
    assert_eq!(position["referenceFrame"], "FIXED");
    assert_eq!(position["interpolationAlgorithm"], "LAGRANGE");
    assert_eq!(position["interpolationDegree"], 3);
    let samples: Vec<f64> = position["cartesian"].as_array().unwrap().iter().map(f).collect();
    assert_eq!(samples.len(), 4 * times.len());
    let mut by_time: Vec<&Value> = json["points"].as_array().unwrap().iter().collect();
    by_time.sort_by_key(|p| p["time"].as_str().unwrap().to_owned());
    let offsets = [0.0, 60.0, 330.25, 600.0];
    for ((sample, point), offset) in samples.chunks(4).zip(by_time).zip(offsets) {
        assert_eq!(sample[0], offset);
        let ecef = vec3(&point["position_ecef_km"]);
        for axis in 0..3 {
            assert!((sample[1 + axis] - ecef[axis] * 1e3).abs() <= MM, "{sample:?} against {ecef:?} km");
        }
    }
}

fn track_request() -> Value {
    // A revolution and a half: the track crosses ±180° at least once.
    json!({"tle": ISS, "start": "2023-07-05T00:00:00Z", "duration_s": 8400, "step_s": 60, "points": true})
}

/// The parts of a GeoJSON MultiLineString feature.
fn parts(feature: &Value) -> Vec<Vec<Value>> {
    assert_eq!(feature["geometry"]["type"], "MultiLineString");
    let parts = feature["geometry"]["coordinates"].as_array().unwrap();
    parts.iter().map(|p| p.as_array().unwrap().clone()).collect()
}

#[tokio::test]
async fn a_ground_track_in_kml_has_the_geojson_parts_cut_at_the_antimeridian() {
    let geojson = post("/v1/ground-track", &track_request()).await.json();
    let features = geojson["features"].as_array().unwrap();
    let want = parts(&features[0]);
    assert!(want.len() >= 2, "the request crosses the antimeridian");
    let reply = post("/v1/ground-track", &with_format(track_request(), "kml")).await;
    assert_download(&reply, KML, "ground-track-25544.kml");
    let kml = Element::parse(&reply.body);
    let placemarks = kml.all("Placemark");
    assert_eq!(placemarks.len(), features.len(), "the track, then a Point per sample");
    let track = placemarks[0];
    assert_eq!(track.child("name").text, "ISS (ZARYA)");
    assert_eq!(track.data("samples"), Some(features[0]["properties"]["samples"].to_string()));
    let lines = track.all("LineString");
    assert_eq!(lines.len(), want.len());
    for (line, part) in lines.iter().zip(&want) {
        assert_eq!(line.child("altitudeMode").text, "clampToGround");
        assert_eq!(line.child("tessellate").text, "1");
        let got = tuples(&line.child("coordinates").text);
        assert_eq!(got.len(), part.len());
        for (g, w) in got.iter().zip(part) {
            assert_lon_lat(g, w, "track");
        }
    }
    let ends: Vec<f64> = lines
        .iter()
        .flat_map(|l| {
            let t = tuples(&l.child("coordinates").text);
            [t[0][0], t[t.len() - 1][0]]
        })
        .collect();
    assert!(ends.contains(&180.0) && ends.contains(&-180.0), "{ends:?}");
    for (placemark, feature) in placemarks[1..].iter().zip(&features[1..]) {
        let time = feature["properties"]["time"].as_str().unwrap();
        assert_eq!(placemark.child("TimeStamp").child("when").text, time);
        let point = tuples(&placemark.child("Point").child("coordinates").text);
        assert_lon_lat(&point[0], &feature["geometry"]["coordinates"], time);
    }
}

#[tokio::test]
async fn a_ground_track_split_by_illumination_is_a_placemark_per_state() {
    let mut request = json!({"tle": ISS, "start": "2023-07-05T00:00:00Z", "duration_s": 5400, "step_s": 60});
    request["split_by_illumination"] = json!(true);
    let geojson = post("/v1/ground-track", &request).await.json();
    let features = geojson["features"].as_array().unwrap();
    assert!(features.len() >= 2, "an orbit has day and night");
    let kml = Element::parse(&post("/v1/ground-track", &with_format(request.clone(), "kml")).await.body);
    let placemarks = kml.all("Placemark");
    assert_eq!(placemarks.len(), features.len());
    for (placemark, feature) in placemarks.iter().zip(features) {
        let state = feature["properties"]["illumination"].as_str().unwrap();
        assert_eq!(placemark.data("illumination").as_deref(), Some(state));
        assert_eq!(placemark.child("styleUrl").text, format!("#{state}"));
        assert_eq!(placemark.all("LineString").len(), parts(feature).len());
    }
    let packets = post("/v1/ground-track", &with_format(request, "czml")).await.json();
    let lines: Vec<&Value> = packets.as_array().unwrap().iter().filter(|p| p.get("polyline").is_some()).collect();
    assert_eq!(lines.len(), features.iter().map(|f| parts(f).len()).sum::<usize>());
}

#[tokio::test]
async fn a_ground_track_in_czml_is_a_polyline_per_part() {
    let mut request = track_request();
    request["points"] = json!(false);
    let geojson = post("/v1/ground-track", &request).await.json();
    let want = parts(&geojson["features"][0]);
    let reply = post("/v1/ground-track", &with_format(request, "czml")).await;
    assert_download(&reply, "application/vnd.cesium.czml+json", "ground-track-25544.czml");
    let packets = reply.json();
    let packets = packets.as_array().unwrap();
    assert_eq!(packets[0]["id"], "document");
    assert_eq!(packets[1]["id"], "ground-track/25544");
    let lines = &packets[2..];
    assert_eq!(lines.len(), want.len());
    for (packet, part) in lines.iter().zip(&want) {
        assert_eq!(packet["parent"], "ground-track/25544");
        assert_eq!(packet["polyline"]["clampToGround"], true);
        let degrees: Vec<f64> =
            packet["polyline"]["positions"]["cartographicDegrees"].as_array().unwrap().iter().map(f).collect();
        assert_eq!(degrees.len(), 3 * part.len());
        for (g, w) in degrees.chunks(3).zip(part) {
            assert_lon_lat(g, w, "polyline");
            assert_eq!(g[2], 0.0);
        }
    }
}

/// A time at which the ISS is near the antimeridian, so that its footprint is cut there.
async fn time_near_the_antimeridian() -> String {
    let request =
        json!({"tle": ISS, "start": "2023-07-05T00:00:00Z", "duration_s": 8400, "step_s": 60, "points": true});
    let track = post("/v1/ground-track", &request).await.json();
    let near = track["features"].as_array().unwrap()[1..]
        .iter()
        .find(|p| f(&p["geometry"]["coordinates"][0]).abs() > 175.0)
        .expect("the track crosses the antimeridian");
    near["properties"]["time"].as_str().unwrap().to_owned()
}

#[tokio::test]
async fn footprints_in_kml_and_czml_are_the_geojson_rings_on_the_ground() {
    for (time, cut) in [("2023-07-05T03:00:00Z".to_owned(), false), (time_near_the_antimeridian().await, true)] {
        let request = json!({"tle": ISS, "time": time, "min_elevation_deg": 10});
        let geojson = post("/v1/footprint", &request).await.json();
        let rings: Vec<Value> = match geojson["geometry"]["type"].as_str().unwrap() {
            "Polygon" => vec![geojson["geometry"]["coordinates"][0].clone()],
            "MultiPolygon" => {
                geojson["geometry"]["coordinates"].as_array().unwrap().iter().map(|p| p[0].clone()).collect()
            }
            other => panic!("{other}"),
        };
        assert_eq!(rings.len() > 1, cut, "{time}: {}", geojson["geometry"]["type"]);
        let reply = post("/v1/footprint", &with_format(request.clone(), "kml")).await;
        assert_download(&reply, KML, "footprint-25544.kml");
        let kml = Element::parse(&reply.body);
        let placemark = kml.all("Placemark")[0];
        assert_eq!(placemark.child("TimeStamp").child("when").text, geojson["properties"]["time"].as_str().unwrap());
        assert_eq!(placemark.data("min_elevation_deg").as_deref(), Some("10.0"));
        let polygons = placemark.all("Polygon");
        assert_eq!(polygons.len(), rings.len(), "{time}");
        for (polygon, ring) in polygons.iter().zip(&rings) {
            assert_eq!(polygon.child("altitudeMode").text, "clampToGround");
            let got = tuples(&polygon.child("outerBoundaryIs").child("LinearRing").child("coordinates").text);
            let ring = ring.as_array().unwrap();
            assert_eq!(got.len(), ring.len());
            assert_eq!(got.first(), got.last(), "closed");
            for (g, w) in got.iter().zip(ring) {
                assert_lon_lat(g, w, &time);
            }
        }
        let reply = post("/v1/footprint", &with_format(request, "czml")).await;
        assert_download(&reply, "application/vnd.cesium.czml+json", "footprint-25544.czml");
        let packets = reply.json();
        let polygons: Vec<&Value> = packets.as_array().unwrap().iter().filter(|p| p.get("polygon").is_some()).collect();
        assert_eq!(polygons.len(), rings.len());
        for (packet, ring) in polygons.iter().zip(&rings) {
            let degrees: Vec<f64> =
                packet["polygon"]["positions"]["cartographicDegrees"].as_array().unwrap().iter().map(f).collect();
            for (g, w) in degrees.chunks(3).zip(ring.as_array().unwrap()) {
                assert_lon_lat(g, w, &time);
            }
        }
    }
}

#[tokio::test]
async fn positions_in_kml_are_a_placemark_per_set_at_its_height() {
    let catalog = format!("{ISS}\nBROKEN\n1 00001U\n2 00001");
    let request = json!({"tle": catalog, "time": "2023-07-05T00:00:00Z"});
    let geojson = post("/v1/positions", &request).await.json();
    let features = geojson["features"].as_array().unwrap();
    let reply = post("/v1/positions", &with_format(request, "kml")).await;
    assert_download(&reply, KML, "positions-20230705T000000Z.kml");
    let kml = Element::parse(&reply.body);
    let document = kml.child("Document");
    assert_eq!(document.data("count").as_deref(), Some("1"));
    let errors: Value = serde_json::from_str(&document.data("errors").unwrap()).unwrap();
    assert_eq!(errors, geojson["errors"]);
    let placemarks = kml.all("Placemark");
    assert_eq!(placemarks.len(), features.len());
    let (placemark, feature) = (placemarks[0], &features[0]);
    assert_eq!(placemark.child("name").text, "ISS (ZARYA)");
    assert_eq!(placemark.child("description").text, "NORAD catalog number 25544");
    assert_eq!(placemark.data("norad_id").as_deref(), Some("25544"));
    assert_eq!(placemark.child("TimeStamp").child("when").text, "2023-07-05T00:00:00.000Z");
    let point = placemark.child("Point");
    assert_eq!(point.child("altitudeMode").text, "absolute");
    let c = &tuples(&point.child("coordinates").text)[0];
    assert_lon_lat(c, &feature["geometry"]["coordinates"], "ISS");
    assert!((c[2] - f(&feature["properties"]["alt_km"]) * 1e3).abs() <= MM);
}

#[tokio::test]
async fn names_are_escaped_in_kml_and_czml() {
    let name = "<b>R&D \"one\"</b>";
    let tle = ISS.replacen("ISS (ZARYA)", name, 1);
    let track = json!({"tle": tle, "duration_s": 600, "format": "kml"});
    let reply = post("/v1/ground-track", &track).await;
    let text = String::from_utf8(reply.body.clone()).unwrap();
    assert!(!text.contains("<b>"), "{text}");
    let kml = Element::parse(&reply.body);
    assert_eq!(kml.all("Placemark")[0].child("name").text, name);
    let catalog = json!({"tle": tle, "time": "2023-07-05T00:00:00Z", "format": "kml"});
    let kml = Element::parse(&post("/v1/positions", &catalog).await.body);
    assert_eq!(kml.all("Placemark")[0].child("name").text, name);
    let ephemeris = json!({"tle": tle, "times": ["2023-07-05T00:00:00Z"], "format": "czml"});
    let packets = post("/v1/ephemeris", &ephemeris).await.json();
    assert_eq!(packets[1]["name"], name);
    assert_eq!(packets[1]["label"]["text"], name);
}

#[tokio::test]
async fn positions_offer_no_czml_and_errors_stay_problems() {
    let reply = post("/v1/positions", &json!({"tle": ISS, "time": "2023-07-05T00:00:00Z", "format": "czml"})).await;
    let problem = assert_problem(&reply, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(problem["errors"][0]["pointer"], "/format");
    // A bad request in KML is the same problem+json as in JSON, not a KML document.
    let reply = post("/v1/ephemeris", &json!({"tle": ISS, "times": ["nope"], "format": "kml"})).await;
    let problem = assert_problem(&reply, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(problem["errors"][0]["pointer"], "/times/0");
}

#[tokio::test]
async fn kml_and_czml_are_admitted_and_refused_as_json_is() {
    use crate::formats::largest_ephemeris;
    // The defaults, a memory budget too small for 100,000 samples, and too little work.
    let configs = [
        satrack::config::Config::default(),
        satrack::config::Config { memory_budget_mib: 12, ..satrack::config::Config::default() },
        satrack::config::Config { max_work: 50_000, ..satrack::config::Config::default() },
    ];
    for (k, config) in configs.into_iter().enumerate() {
        for extra in [0, 1] {
            let mut answers = Vec::new();
            for format in ["json", "kml", "czml"] {
                let request = axum::http::Request::post("/v1/ephemeris")
                    .header("content-type", "application/json")
                    .body(axum::body::Body::from(largest_ephemeris(format, extra).to_string()))
                    .unwrap();
                let response = tower::ServiceExt::oneshot(satrack::api::app(&config), request).await.unwrap();
                let status = response.status();
                let body = http_body_util::BodyExt::collect(response.into_body()).await.unwrap().to_bytes();
                let detail = if status == StatusCode::OK {
                    let end: &[u8] = if format == "kml" {
                        b"</kml>"
                    } else if format == "czml" {
                        b"]\n"
                    } else {
                        b"}"
                    };
                    assert!(body.ends_with(end), "{format}: a whole document");
                    assert!(body.len() > 4_000_000, "{format}: {} bytes", body.len());
                    String::new()
                } else {
                    serde_json::from_slice::<Value>(&body).unwrap()["detail"].to_string()
                };
                answers.push((status, detail));
            }
            let admitted = k == 0 && extra == 0;
            assert_eq!(answers[0].0, if admitted { StatusCode::OK } else { StatusCode::UNPROCESSABLE_ENTITY });
            assert!(answers.iter().all(|a| *a == answers[0]), "{answers:?}");
        }
    }
}

#[test]
fn the_largest_kml_and_czml_answers_stream_in_bounded_memory() {
    // Twelve of the largest ephemerides at once, half KML and half CZML: some
    // 90 MB of documents, were they built before they are sent.
    crate::formats::largest_answers_stream_in_bounded_memory(&["kml", "czml"], 12, 4_000_000, 6);
}
