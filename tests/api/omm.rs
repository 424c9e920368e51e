//! OMM in every encoding: CelesTrak JSON (object or array), CCSDS KVN, CCSDS XML
//! and CelesTrak CSV, on the single-source operations and on the catalogs.
//!
//! The whole-catalog fixtures (tests/fixtures/omm/*.gz) were written from
//! tests/fixtures/catalog/active-2023-07-04.txt by python-sgp4's exporter,
//! ccsds-ndm and Python's json and csv modules (tests/fixtures/generate_omm.py).

use std::io::Read;

use axum::http::StatusCode;
use serde_json::{Value, json};

use satrack::elements::{CatalogEntry, parse_catalog, parse_omm_catalog};
use satrack::propagate::{Model, Propagator};
use satrack::time::Instant;

use crate::common::{assert_problem, fixture_path, fixture_text, post};

const ENCODINGS: [&str; 4] = ["json", "kvn", "xml", "csv"];

/// A fixture of the catalog in `encoding`, as the value `omm` takes.
fn catalog_omm(encoding: &str) -> Value {
    let path = fixture_path(&format!("omm/active-2023-07-04.{encoding}.gz"));
    let mut text = String::new();
    flate2::read::GzDecoder::new(std::fs::File::open(&path).unwrap()).read_to_string(&mut text).unwrap();
    if encoding == "json" { serde_json::from_str(&text).unwrap() } else { Value::String(text) }
}

fn catalog_tle() -> String {
    fixture_text("catalog/active-2023-07-04.txt")
}

/// The TEME position of every entry at `time`, km (None where it has none).
fn positions(entries: &[CatalogEntry], time: Instant) -> Vec<Option<[f64; 3]>> {
    entries
        .iter()
        .map(|entry| {
            let set = entry.result.as_ref().ok()?;
            let state = Propagator::new(set, Model::Sgp4).ok()?.at(time).ok()?;
            Some([state.position_km.x, state.position_km.y, state.position_km.z])
        })
        .collect()
}

#[test]
fn every_encoding_of_the_catalog_gives_the_ephemerides_of_its_tles() {
    let time = Instant::parse_rfc3339("2023-07-05T00:00:00Z").unwrap();
    let tle = parse_catalog(&catalog_tle(), true);
    assert_eq!(tle.len(), 8_109);
    let from_tle = positions(&tle, time);
    let mut first_omm: Option<Vec<Option<[f64; 3]>>> = None;
    for encoding in ENCODINGS {
        let entries = parse_omm_catalog(&catalog_omm(encoding).to_string()).unwrap();
        assert_eq!(entries.len(), tle.len(), "{encoding}");
        for (omm, tle) in entries.iter().zip(&tle) {
            let (omm, tle) = (omm.result.as_ref().unwrap(), tle.result.as_ref().unwrap());
            assert_eq!((omm.norad_id(), omm.name()), (tle.norad_id(), tle.name()), "{encoding}");
            assert_eq!(omm.elements.mean_motion, tle.elements.mean_motion, "{encoding} {}", tle.norad_id());
            assert_eq!(omm.elements.inclination, tle.elements.inclination);
            assert_eq!(omm.elements.eccentricity, tle.elements.eccentricity);
        }
        let found = positions(&entries, time);
        let mut worst_km: f64 = 0.0;
        for (index, (omm, tle)) in found.iter().zip(&from_tle).enumerate() {
            assert_eq!(omm.is_some(), tle.is_some(), "{encoding}: set {index}");
            if let (Some(omm), Some(tle)) = (omm, tle) {
                worst_km = worst_km.max(crate::common::distance(*omm, *tle));
            }
        }
        // The OMM epoch is the TLE's cut to the microsecond (python-sgp4 writes
        // six digits, truncated), which moves a satellite by less than 1 µs ×
        // its speed: 1.1 cm at 11 km/s, faster than any perigee in the catalog.
        assert!(worst_km < 1.1e-5, "{encoding}: {worst_km} km from the TLE's position");
        // The same decimal numbers, whatever carried them: the same bits.
        match &first_omm {
            None => first_omm = Some(found),
            Some(first) => assert_eq!(first, &found, "{encoding} differs from json"),
        }
    }
}

#[tokio::test]
async fn positions_of_the_catalog_in_every_omm_encoding_are_those_of_its_tles() {
    let time = "2023-07-05T00:00:00Z";
    let from_tle = post("/v1/positions", &json!({"tle": catalog_tle(), "time": time})).await;
    assert_eq!(from_tle.status, StatusCode::OK);
    let from_tle = from_tle.json();
    // KVN and XML too: the default body limit holds the whole catalog in any encoding.
    for encoding in ["csv", "json", "kvn", "xml"] {
        let reply = post("/v1/positions", &json!({"omm": catalog_omm(encoding), "time": time})).await;
        assert_eq!(reply.status, StatusCode::OK, "{encoding}: {}", String::from_utf8_lossy(&reply.body));
        let answer = reply.json();
        assert_eq!(answer["count"], from_tle["count"], "{encoding}");
        assert_eq!(answer["errors"].as_array().unwrap().len(), from_tle["errors"].as_array().unwrap().len());
        let features = answer["features"].as_array().unwrap();
        for (omm, tle) in features.iter().zip(from_tle["features"].as_array().unwrap()) {
            assert_eq!(omm["properties"]["norad_id"], tle["properties"]["norad_id"]);
            assert_eq!(omm["properties"]["name"], tle["properties"]["name"]);
            // Within the centimetre of the epochs' rounding (above): 1e-6° is 11 cm.
            let point = |feature: &Value| {
                crate::common::vec3(&json!([
                    feature["geometry"]["coordinates"][0],
                    feature["geometry"]["coordinates"][1],
                    0.0
                ]))
            };
            let ([lon_a, lat_a, _], [lon_b, lat_b, _]) = (point(omm), point(tle));
            let east = crate::common::angle_diff_deg(lon_a, lon_b) * lat_a.to_radians().cos();
            assert!(east.abs() < 1e-6 && (lat_a - lat_b).abs() < 1e-6, "{encoding}: {omm} against {tle}");
        }
    }
}

/// The ISS of September 2008 (Vallado's example set) as OMM fields.
const ISS: [(&str, &str); 17] = [
    ("OBJECT_NAME", "ISS (ZARYA)"),
    ("OBJECT_ID", "1998-067A"),
    ("EPOCH", "2008-09-20T12:25:40.104192"),
    ("MEAN_MOTION", "15.72125391"),
    ("ECCENTRICITY", "0.0006703"),
    ("INCLINATION", "51.6416"),
    ("RA_OF_ASC_NODE", "247.4627"),
    ("ARG_OF_PERICENTER", "130.536"),
    ("MEAN_ANOMALY", "325.0288"),
    ("EPHEMERIS_TYPE", "0"),
    ("CLASSIFICATION_TYPE", "U"),
    ("NORAD_CAT_ID", "25544"),
    ("ELEMENT_SET_NO", "292"),
    ("REV_AT_EPOCH", "56353"),
    ("BSTAR", "-1.1606e-5"),
    ("MEAN_MOTION_DOT", "-2.182e-5"),
    ("MEAN_MOTION_DDOT", "0"),
];
const ISS_TLE: &str = "ISS (ZARYA)\n1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  2927\n2 25544  51.6416 247.4627 0006703 130.5360 325.0288 15.72125391563537";

fn iss(changes: &[(&str, &str)]) -> Vec<(String, String)> {
    ISS.iter()
        .map(|&(key, value)| {
            let changed = changes.iter().find(|(k, _)| *k == key).map_or(value, |(_, v)| *v);
            (key.to_owned(), changed.to_owned())
        })
        .chain(
            changes
                .iter()
                .filter(|(k, _)| !ISS.iter().any(|(key, _)| key == k))
                .map(|(k, v)| (k.to_string(), v.to_string())),
        )
        .collect()
}

/// KVN as Space-Track writes it: the header, the metadata, the data with units.
fn kvn(records: &[Vec<(String, String)>]) -> String {
    let mut text = String::new();
    for fields in records {
        text.push_str("CCSDS_OMM_VERS = 2.0\nCOMMENT GENERATED VIA SPACE-TRACK.ORG API\nCREATION_DATE = 2023-07-04T12:00:00\nORIGINATOR = 18 SPCS\n");
        text.push_str("CENTER_NAME = EARTH\nREF_FRAME = TEME\nTIME_SYSTEM = UTC\n");
        for (key, value) in fields {
            let unit = match key.as_str() {
                "MEAN_MOTION" => " [rev/day]",
                "INCLINATION" | "RA_OF_ASC_NODE" | "ARG_OF_PERICENTER" | "MEAN_ANOMALY" => " [deg]",
                _ => "",
            };
            text.push_str(&format!("{key:<20} = {value}{unit}\n"));
        }
    }
    text
}

/// XML as CelesTrak writes it: an `<ndm>` of `<omm>`s.
fn xml(records: &[Vec<(String, String)>]) -> String {
    let mut text = String::from(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<ndm xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" xsi:noNamespaceSchemaLocation=\"https://sanaregistry.org/files/ndmxml_unqualified/ndmxml-3.0.0-master-3.0.xsd\">\n",
    );
    for fields in records {
        text.push_str("<omm id=\"CCSDS_OMM_VERS\" version=\"2.0\">\n<header><CREATION_DATE/><ORIGINATOR/></header>\n<body><segment><metadata>\n");
        for (key, value) in fields {
            let value = value.replace('&', "&amp;");
            text.push_str(&format!("<{key}>{value}</{key}>\n"));
        }
        text.push_str("</metadata></segment></body></omm>\n");
    }
    text.push_str("</ndm>\n");
    text
}

fn csv(records: &[Vec<(String, String)>]) -> String {
    let header: Vec<&str> = records[0].iter().map(|(k, _)| k.as_str()).collect();
    let mut text = header.join(",") + "\r\n";
    for fields in records {
        let row: Vec<String> =
            fields.iter().map(|(_, v)| if v.contains(',') { format!("\"{v}\"") } else { v.clone() }).collect();
        text.push_str(&(row.join(",") + "\r\n"));
    }
    text
}

fn object(fields: &[(String, String)]) -> Value {
    Value::Object(fields.iter().map(|(k, v)| (k.clone(), Value::String(v.clone()))).collect())
}

fn every_encoding(records: &[Vec<(String, String)>]) -> Vec<(&'static str, Value)> {
    vec![
        ("json", Value::Array(records.iter().map(|r| object(r)).collect())),
        ("kvn", Value::String(kvn(records))),
        ("xml", Value::String(xml(records))),
        ("csv", Value::String(csv(records))),
    ]
}

#[tokio::test]
async fn one_record_in_any_encoding_is_an_orbit_source() {
    let expected = post("/v1/elements", &json!({"tle": ISS_TLE})).await.json();
    for (encoding, omm) in every_encoding(&[iss(&[])]) {
        let reply = post("/v1/elements", &json!({"omm": omm})).await;
        assert_eq!(reply.status, StatusCode::OK, "{encoding}: {}", String::from_utf8_lossy(&reply.body));
        let got = reply.json();
        for key in
            ["name", "norad_id", "epoch", "mean_motion_rev_per_day", "eccentricity", "bstar", "semi_major_axis_km"]
        {
            assert_eq!(got[key], expected[key], "{encoding}: {key}");
        }
    }
}

#[tokio::test]
async fn more_than_one_record_is_refused_where_one_element_set_is_taken() {
    for (encoding, omm) in every_encoding(&[iss(&[]), iss(&[("NORAD_CAT_ID", "25545")])]) {
        let problem =
            assert_problem(&post("/v1/elements", &json!({"omm": omm})).await, StatusCode::UNPROCESSABLE_ENTITY);
        let error = &problem["errors"][0];
        assert_eq!(error["pointer"], "/omm", "{encoding}: {problem}");
        assert!(error["message"].as_str().unwrap().contains("2 OMM records"), "{encoding}: {problem}");
    }
}

#[tokio::test]
async fn six_digit_and_larger_catalog_numbers_go_through_omm_end_to_end() {
    for norad in ["270544", "999999999"] {
        let records = [iss(&[("NORAD_CAT_ID", norad)])];
        let expected: u64 = norad.parse().unwrap();
        for (encoding, omm) in every_encoding(&records) {
            let elements = post("/v1/elements", &json!({"omm": omm})).await;
            assert_eq!(elements.status, StatusCode::OK, "{encoding}: {}", String::from_utf8_lossy(&elements.body));
            assert_eq!(elements.json()["norad_id"], expected, "{encoding}");
            let ephemeris = post("/v1/ephemeris", &json!({"omm": omm, "times": ["2008-09-20T13:00:00Z"]})).await;
            assert_eq!(ephemeris.status, StatusCode::OK, "{encoding}");
            assert_eq!(ephemeris.json()["norad_id"], expected, "{encoding}");
            let positions = post("/v1/positions", &json!({"omm": omm, "time": "2008-09-20T13:00:00Z"})).await;
            assert_eq!(positions.json()["features"][0]["properties"]["norad_id"], expected, "{encoding}");
            let body = json!({"omm": omm, "observer": {"lat_deg": 51.5, "lon_deg": 0.0},
                "start": "2008-09-20T12:00:00Z", "duration_s": 86400});
            let passes = post("/v1/catalog-passes", &body).await.json();
            assert!(passes["passes"].as_array().unwrap().iter().all(|p| p["norad_id"] == expected), "{encoding}");
            assert!(!passes["passes"].as_array().unwrap().is_empty(), "{encoding}");
        }
    }
    let too_many = post("/v1/elements", &json!({"omm": object(&iss(&[("NORAD_CAT_ID", "1000000000")]))})).await;
    let problem = assert_problem(&too_many, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(problem["errors"][0]["pointer"], "/omm/NORAD_CAT_ID");
}

/// The first error of a 422 answer to `omm` on /v1/elements.
async fn refusal(omm: Value) -> Value {
    let problem = assert_problem(&post("/v1/elements", &json!({"omm": omm})).await, StatusCode::UNPROCESSABLE_ENTITY);
    problem["errors"][0].clone()
}

#[tokio::test]
async fn unreadable_documents_are_422_naming_the_line() {
    let mut no_equals = kvn(&[iss(&[])]);
    no_equals = no_equals.replace("ECCENTRICITY         = 0.0006703", "ECCENTRICITY 0.0006703");
    let error = refusal(json!(no_equals)).await;
    assert_eq!(
        (&error["pointer"], &error["line"], &error["field"]),
        (&json!("/omm"), &json!(12), &json!("omm")),
        "{error}"
    );
    assert!(error["message"].as_str().unwrap().contains("KEY = value"), "{error}");

    let unclosed = xml(&[iss(&[])]).replace("</MEAN_ANOMALY>", "</MEAN_ANOMALYX>");
    let error = refusal(json!(unclosed)).await;
    assert_eq!(error["line"], 14, "{error}");
    assert!(error["message"].as_str().unwrap().contains("well-formed XML"), "{error}");

    let root = "<?xml version=\"1.0\"?>\n<opm id=\"CCSDS_OPM_VERS\" version=\"3.0\"></opm>\n";
    let error = refusal(json!(root)).await;
    assert_eq!(error["line"], 2, "{error}");
    assert!(error["message"].as_str().unwrap().contains("a <opm> root"), "{error}");

    let short_row = csv(&[iss(&[]), iss(&[])]);
    let mut rows: Vec<&str> = short_row.split("\r\n").collect();
    let cut = rows[2].rsplit_once(',').unwrap().0.to_owned();
    rows[2] = &cut;
    let error = refusal(json!(rows.join("\r\n"))).await;
    assert_eq!(error["line"], 3, "{error}");
    assert!(error["message"].as_str().unwrap().contains("a row of 16 columns"), "{error}");

    // The same documents are refused as catalogs.
    for omm in [json!(no_equals), json!(root)] {
        let reply = post("/v1/positions", &json!({"omm": omm, "time": "2008-09-20T13:00:00Z"})).await;
        assert_problem(&reply, StatusCode::UNPROCESSABLE_ENTITY);
    }
}

#[tokio::test]
async fn only_sgp4_mean_elements_are_taken() {
    for theory in ["SGP4-XP", "DSST"] {
        let records = [iss(&[("MEAN_ELEMENT_THEORY", theory)])];
        for (encoding, omm) in every_encoding(&records) {
            let error = refusal(omm).await;
            assert_eq!(error["field"], "MEAN_ELEMENT_THEORY", "{encoding}: {error}");
            let message = error["message"].as_str().unwrap();
            assert!(message.contains(theory) && message.contains("SGP4"), "{encoding}: {error}");
            match encoding {
                "json" => assert_eq!(error["pointer"], "/omm/0/MEAN_ELEMENT_THEORY"),
                "kvn" => assert_eq!(error["line"], 25, "{error}"),
                "csv" => assert_eq!(error["line"], 2, "{error}"),
                _ => assert_eq!(error["pointer"], "/omm"),
            }
        }
    }
    let error = refusal(object(&iss(&[("MEAN_ELEMENT_THEORY", "SGP4-XP")]))).await;
    assert_eq!(error["pointer"], "/omm/MEAN_ELEMENT_THEORY");
}

#[tokio::test]
async fn a_catalog_record_that_is_wrong_is_listed_by_index_and_the_rest_answered() {
    let records =
        [iss(&[]), iss(&[("NORAD_CAT_ID", "25545"), ("ECCENTRICITY", "1.5")]), iss(&[("NORAD_CAT_ID", "25546")])];
    for (encoding, omm) in every_encoding(&records) {
        let reply = post("/v1/positions", &json!({"omm": omm, "time": "2008-09-20T13:00:00Z"})).await;
        assert_eq!(reply.status, StatusCode::OK, "{encoding}: {}", String::from_utf8_lossy(&reply.body));
        let answer = reply.json();
        assert_eq!(answer["count"], 2, "{encoding}");
        let failure = &answer["errors"][0];
        assert_eq!(failure["index"], 1, "{encoding}: {failure}");
        let reason = failure["reason"].as_str().unwrap();
        assert!(reason.starts_with("record 1") && reason.contains("ECCENTRICITY"), "{encoding}: {reason}");
        match encoding {
            "json" => assert!(failure.get("line").is_none()),
            "csv" => assert_eq!(failure["line"], 3),
            _ => assert!(failure["line"].as_u64().unwrap() > 20, "{encoding}: {failure}"),
        }
    }
    // On an operation that takes one set, a JSON record's key is pointed at.
    let error = refusal(json!([object(&iss(&[("ECCENTRICITY", "1.5")]))])).await;
    assert_eq!(error["pointer"], "/omm/0/ECCENTRICITY");
    let error = refusal(json!(kvn(&[iss(&[("ECCENTRICITY", "1.5")])]))).await;
    assert_eq!(
        (&error["pointer"], &error["line"], &error["field"]),
        (&json!("/omm"), &json!(12), &json!("ECCENTRICITY"))
    );
}
