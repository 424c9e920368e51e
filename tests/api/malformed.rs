//! Malformed input: every case gets its 4xx status, a problem document, and the
//! line, columns and field of what is wrong.

use axum::http::StatusCode;
use serde_json::{Value, json};

use crate::common::*;

const NAME: &str = "ISS (ZARYA)";
const L1: &str = "1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  2927";
const L2: &str = "2 25544  51.6416 247.4627 0006703 130.5360 325.0288 15.72125391563537";

/// `line` with columns `first..=last` (1-based) replaced by `with`.
fn splice(line: &str, first: usize, last: usize, with: &str) -> String {
    format!("{}{}{}", &line[..first - 1], with, &line[last..])
}

/// `line` with its checksum column recomputed.
fn checksummed(line: &str) -> String {
    with_checksum(line)
}

struct Case {
    what: &'static str,
    body: Value,
    line: Option<u64>,
    columns: Option<[u64; 2]>,
    field: &'static str,
    /// Text the message must contain.
    says: &'static str,
}

fn tle_case(
    what: &'static str,
    tle: String,
    line: Option<u64>,
    columns: Option<[u64; 2]>,
    field: &'static str,
    says: &'static str,
) -> Case {
    Case { what, body: json!({"tle": tle}), line, columns, field, says }
}

fn three(name: &str, l1: &str, l2: &str) -> String {
    format!("{name}\n{l1}\n{l2}")
}

fn cases() -> Vec<Case> {
    vec![
        tle_case(
            "checksum column holding a space",
            three(NAME, &format!("{} ", &L1[..68]), L2),
            Some(2),
            Some([69, 69]),
            "checksum",
            "blank",
        ),
        tle_case(
            "checksum column holding '-'",
            three(NAME, &format!("{}-", &L1[..68]), L2),
            Some(2),
            Some([69, 69]),
            "checksum",
            "'-'",
        ),
        tle_case(
            "wrong checksum digit",
            three(NAME, L1, &splice(L2, 69, 69, "0")),
            Some(3),
            Some([69, 69]),
            "checksum",
            "found 0, expected 7",
        ),
        tle_case(
            "68-column line",
            three(NAME, &L1.replacen("   08264", "  08264", 1), L2),
            Some(2),
            Some([69, 69]),
            "line length",
            "68 characters",
        ),
        tle_case(
            "70-column line",
            three(NAME, L1, &format!("{L2}0")),
            Some(3),
            Some([70, 70]),
            "line length",
            "70 characters",
        ),
        tle_case(
            "catalog numbers differ",
            three(NAME, L1, &checksummed(&splice(L2, 3, 7, "25545"))),
            Some(3),
            Some([3, 7]),
            "catalog number",
            "the catalog number of line 1",
        ),
        tle_case(
            "NaN inclination",
            three(NAME, L1, &checksummed(&splice(L2, 9, 16, "     NaN"))),
            Some(3),
            Some([9, 16]),
            "inclination",
            "NaN",
        ),
        tle_case(
            "inf mean motion",
            three(NAME, L1, &checksummed(&splice(L2, 53, 63, "        inf"))),
            Some(3),
            Some([53, 63]),
            "mean_motion",
            "inf",
        ),
        tle_case(
            "infinity in ndot",
            three(NAME, &checksummed(&splice(L1, 34, 43, "  infinity")), L2),
            Some(2),
            Some([34, 43]),
            "mean_motion_dot",
            "infinity",
        ),
        tle_case(
            "zero mean motion",
            three(NAME, L1, &checksummed(&splice(L2, 53, 63, " 0.00000000"))),
            Some(3),
            Some([53, 63]),
            "mean_motion",
            "positive",
        ),
        tle_case(
            "garbage eccentricity",
            three(NAME, L1, &checksummed(&splice(L2, 27, 33, "0x1F3ab"))),
            Some(3),
            Some([27, 33]),
            "eccentricity",
            "0x1F3ab",
        ),
        tle_case(
            "epoch day 367",
            three(NAME, &checksummed(&splice(L1, 21, 32, "367.51782528")), L2),
            Some(2),
            Some([21, 32]),
            "epoch day",
            "366",
        ),
        tle_case(
            "epoch day 366 in a common year",
            three(NAME, &checksummed(&splice(L1, 19, 32, "09366.51782528")), L2),
            Some(2),
            Some([21, 32]),
            "epoch day",
            "365",
        ),
        tle_case(
            "lowercase Alpha-5",
            three(NAME, &checksummed(&splice(L1, 3, 7, "t0000")), &checksummed(&splice(L2, 3, 7, "t0000"))),
            Some(2),
            Some([3, 7]),
            "catalog number",
            "capitals",
        ),
        tle_case(
            "non-breaking space",
            three(NAME, &L1.replacen("98067A  ", "98067A\u{a0} ", 1), L2),
            Some(2),
            Some([16, 16]),
            "character",
            "U+00A0",
        ),
        tle_case(
            "non-ASCII degree sign",
            three(NAME, L1, &L2.replacen("51.6416 ", "51.6416°", 1)),
            Some(3),
            Some([17, 17]),
            "character",
            "U+00B0",
        ),
        tle_case(
            "non-ASCII in the name line",
            three("ISS \u{2013} ZARYA", L1, L2),
            Some(1),
            Some([5, 5]),
            "name",
            "U+2013",
        ),
        tle_case("one line only", L1.to_owned(), Some(1), None, "element set", "line 2 is missing"),
        tle_case("extra lines", format!("{NAME}\n{L1}\n{L2}\n{L1}"), Some(4), None, "element set", "4 non-blank lines"),
        tle_case("empty input", "  \n \r\n".to_owned(), None, None, "tle", "no lines"),
        tle_case(
            "binary noise",
            format!("\u{1}\u{7f}\u{0}\u{fffd}\u{3}\n{L1}\n{L2}"),
            Some(1),
            Some([1, 1]),
            "name",
            "U+0001",
        ),
        tle_case(
            "lines in the wrong order",
            format!("{L2}\n{L1}"),
            Some(1),
            Some([1, 1]),
            "line number",
            "line 1 must come before line 2",
        ),
        tle_case(
            "a 100 kB line",
            three(NAME, &"1".repeat(100_000), L2),
            Some(2),
            Some([70, 100_000]),
            "line length",
            "100000 characters",
        ),
        tle_case(
            "inclination above 180",
            three(NAME, L1, &checksummed(&splice(L2, 9, 16, "200.0000"))),
            Some(3),
            Some([9, 16]),
            "inclination",
            "[0, 180]",
        ),
        tle_case(
            "unknown classification",
            three(NAME, &checksummed(&splice(L1, 8, 8, "X")), L2),
            Some(2),
            Some([8, 8]),
            "classification",
            "U, C or S",
        ),
        tle_case(
            "garbage bstar",
            three(NAME, &checksummed(&splice(L1, 54, 59, "-1l606")), L2),
            Some(2),
            Some([54, 59]),
            "bstar",
            "-1l606",
        ),
        tle_case(
            "missing separator",
            three(NAME, &checksummed(&splice(L1, 18, 18, "0")), L2),
            Some(2),
            Some([18, 18]),
            "separator",
            "blank",
        ),
        Case {
            what: "lenient: NaN inclination",
            body: json!({"tle": three(NAME, L1, &L2.replacen(" 51.6416", "     NaN", 1)), "strict": false}),
            line: Some(3),
            columns: Some([14, 16]),
            field: "inclination",
            says: "NaN",
        },
        Case {
            what: "lenient: eccentricity 1.5",
            body: json!({"tle": three(NAME, L1, &L2.replacen("0006703", "1.50000", 1)), "strict": false}),
            line: Some(3),
            columns: Some([27, 33]),
            field: "eccentricity",
            says: "[0, 1)",
        },
        Case {
            what: "lenient: catalog numbers differ",
            body: json!({"tle": three(NAME, L1, &L2.replacen("25544", "25545", 1)), "strict": false}),
            line: Some(3),
            columns: Some([3, 7]),
            field: "catalog number",
            says: "25544",
        },
        Case {
            what: "lenient: a field too many",
            body: json!({"tle": three(NAME, L1, &format!("{L2} 12")), "strict": false}),
            line: Some(3),
            columns: Some([71, 72]),
            field: "line 2",
            says: "no more fields",
        },
    ]
}

#[tokio::test]
async fn malformed_element_sets_name_line_columns_and_field() {
    let cases = cases();
    assert!(cases.len() >= 25);
    for case in cases {
        let reply = post("/v1/elements", &case.body).await;
        let problem = assert_problem(&reply, StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(problem["type"], "urn:satrack:problem:invalid-element-set", "{}", case.what);
        let error = &problem["errors"][0];
        assert_eq!(error["pointer"], "/tle", "{}: {error}", case.what);
        assert_eq!(error["line"].as_u64(), case.line, "{}: {error}", case.what);
        assert_eq!(
            error["columns"].as_array().map(|c| [c[0].as_u64().unwrap(), c[1].as_u64().unwrap()]),
            case.columns,
            "{}: {error}",
            case.what
        );
        assert_eq!(error["field"], case.field, "{}: {error}", case.what);
        let message = error["message"].as_str().unwrap();
        assert!(message.contains(case.says), "{}: {message:?} lacks {:?}", case.what, case.says);
        assert!(message.len() < 400, "{}: message of {} bytes", case.what, message.len());
        assert_eq!(problem["detail"], error["message"]);
    }
}

#[tokio::test]
async fn omm_errors_point_at_the_key() {
    let valid = json!({
        "OBJECT_NAME": "ISS (ZARYA)", "EPOCH": "2008-09-20T12:25:40.104192", "MEAN_MOTION": 15.72125391,
        "ECCENTRICITY": 0.0006703, "INCLINATION": 51.6416, "RA_OF_ASC_NODE": 247.4627,
        "ARG_OF_PERICENTER": 130.536, "MEAN_ANOMALY": 325.0288, "NORAD_CAT_ID": 25544, "BSTAR": -1.1606e-5
    });
    assert_eq!(post("/v1/elements", &json!({"omm": valid})).await.status, StatusCode::OK);
    let with = |key: &str, value: Value| {
        let mut omm = valid.clone();
        if value.is_null() {
            omm.as_object_mut().unwrap().remove(key);
        } else {
            omm[key] = value;
        }
        omm
    };
    for (omm, pointer, says) in [
        (with("MEAN_MOTION", json!("abc")), "/omm/MEAN_MOTION", "finite number"),
        (with("EPOCH", Value::Null), "/omm/EPOCH", "required"),
        (with("EPOCH", json!("yesterday")), "/omm/EPOCH", "date-time"),
        (with("ECCENTRICITY", json!(1.2)), "/omm/ECCENTRICITY", "[0, 1)"),
        (with("NORAD_CAT_ID", json!(-5)), "/omm/NORAD_CAT_ID", "whole number"),
        (with("INCLINATION", json!("NaN")), "/omm/INCLINATION", "finite"),
        (json!(42), "/omm", "OMM JSON object"),
        (json!([1]), "/omm/0", "OMM JSON object"),
    ] {
        let reply = post("/v1/elements", &json!({"omm": omm})).await;
        let problem = assert_problem(&reply, StatusCode::UNPROCESSABLE_ENTITY);
        let error = &problem["errors"][0];
        assert_eq!(error["pointer"], pointer, "{error}");
        assert!(error["message"].as_str().unwrap().contains(says), "{error}");
    }
}

#[tokio::test]
async fn request_level_errors() {
    let tle = three(NAME, L1, L2);
    let problem =
        assert_problem(&post_raw("/v1/elements", "application/json", "{\"tle\": \"1 2").await, StatusCode::BAD_REQUEST);
    assert_eq!(problem["type"], "urn:satrack:problem:malformed-json");
    assert_problem(&post_raw("/v1/elements", "application/json", "{} trailing").await, StatusCode::BAD_REQUEST);
    assert_problem(&post_raw("/v1/elements", "application/json", "").await, StatusCode::BAD_REQUEST);

    let problem =
        assert_problem(&post("/v1/elements", &json!({"tle": tle, "omm": {}})).await, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(problem["errors"][0]["pointer"], "");
    assert!(problem["detail"].as_str().unwrap().contains("not both"));
    let problem = assert_problem(&post("/v1/elements", &json!({})).await, StatusCode::UNPROCESSABLE_ENTITY);
    assert!(problem["detail"].as_str().unwrap().contains("tle"));
    let problem = assert_problem(&post("/v1/elements", &json!({"tle": 5})).await, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(problem["errors"][0]["pointer"], "/tle");
    let problem = assert_problem(
        &post("/v1/elements", &json!({"tle": tle, "model": "sdp8"})).await,
        StatusCode::UNPROCESSABLE_ENTITY,
    );
    assert_eq!(problem["errors"][0]["pointer"], "/model");

    assert_problem(&post_raw("/v1/elements", "text/plain", tle.clone()).await, StatusCode::UNSUPPORTED_MEDIA_TYPE);
    let huge = json!({"tle": "x".repeat(16 * 1024 * 1024 + 1)}).to_string();
    assert_problem(&post_raw("/v1/elements", "application/json", huge).await, StatusCode::PAYLOAD_TOO_LARGE);

    let problem = assert_problem(&get("/v2/elements").await, StatusCode::NOT_FOUND);
    assert_eq!(problem["type"], "about:blank");
    let reply = get("/v1/elements").await;
    assert_problem(&reply, StatusCode::METHOD_NOT_ALLOWED);
    assert_eq!(reply.headers.get("allow").unwrap(), "POST");
}

fn iss_tle() -> String {
    three(NAME, L1, L2)
}

#[tokio::test]
async fn unknown_fields_are_refused_naming_the_near_miss() {
    let tle = iss_tle();
    let station = json!({"lat_deg": -30.0, "lon_deg": -51.0});
    for (path, body, pointer, suggestion) in [
        ("/v1/footprint", json!({"tle": tle, "min_elevaton_deg": 10}), "/min_elevaton_deg", Some("min_elevation_deg")),
        (
            "/v1/passes",
            json!({"tle": tle, "observer": {"lat_deg": -30.0, "lon_deg": -51.0, "altitude_m": 10}}),
            "/observer/altitude_m",
            Some("alt_m"),
        ),
        ("/v1/attitude", json!({"tle": tle, "target": {"lat_deg": 40.0, "lon": 60.0}}), "/target/lon", Some("lon_deg")),
        (
            "/v1/ephemeris",
            json!({"tle": tle, "times": ["2008-09-20T12:30:00Z"],
                   "observer": {"lat_deg": 1.0, "lon_deg": 2.0, "elevation_mask": 5}}),
            "/observer/elevation_mask",
            None,
        ),
        ("/v1/elements", json!({"tle": tle, "stict": false}), "/stict", Some("strict")),
        ("/v1/orbit", json!({"tle": tle, "point": 64}), "/point", Some("points")),
        ("/v1/ground-track", json!({"tle": tle, "duration": 60}), "/duration", Some("duration_s")),
        (
            "/v1/positions",
            json!({"tle": tle, "time": "2008-09-20T12:30:00Z", "Earth": "sphere"}),
            "/Earth",
            Some("earth"),
        ),
        (
            "/v1/catalog-passes",
            json!({"tle": tle, "observer": station, "start": "2008-09-20T12:30:00Z", "min_elevation": 10}),
            "/min_elevation",
            Some("min_elevation_deg"),
        ),
        (
            "/v1/catalog-passes",
            json!({"tle": tle, "observer": {"lat_deg": 1.0, "lon_deg": 2.0, "x": 0}, "start": "2008-09-20T12:30:00Z"}),
            "/observer/x",
            None,
        ),
    ] {
        let problem = assert_problem(&post(path, &body).await, StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(problem["type"], "urn:satrack:problem:invalid-request", "{path}: {problem}");
        let error = &problem["errors"][0];
        assert_eq!(error["pointer"], pointer, "{path}: {problem}");
        let message = error["message"].as_str().unwrap();
        let field = pointer.rsplit('/').next().unwrap();
        assert!(message.starts_with(&format!("unknown field \"{field}\"")), "{path}: {message}");
        match suggestion {
            Some(near) => assert!(message.contains(&format!("did you mean \"{near}\"?")), "{path}: {message}"),
            None => assert!(!message.contains("did you mean"), "{path}: {message}"),
        }
        assert!(message.contains("the fields here:"), "{path}: {message}");
    }
}

#[tokio::test]
async fn repeated_keys_are_refused_at_the_key() {
    let tle = serde_json::to_string(&iss_tle()).unwrap();
    let omm = r#"{"OBJECT_NAME": "ISS (ZARYA)", "EPOCH": "2008-09-20T12:25:40.104192", "MEAN_MOTION": 15.72125391,
        "ECCENTRICITY": 0.0006703, "INCLINATION": 51.6416, "RA_OF_ASC_NODE": 247.4627, "ARG_OF_PERICENTER": 130.536,
        "MEAN_ANOMALY": 325.0288, "NORAD_CAT_ID": 25544, "BSTAR": -1.1606e-5"#;
    assert_eq!(
        post_raw("/v1/elements", "application/json", format!(r#"{{"omm": {omm}}}}}"#)).await.status,
        StatusCode::OK
    );
    for (path, body, pointer) in [
        ("/v1/elements", format!(r#"{{"tle": {tle}, "model": "sgp4", "tle": {tle}}}"#), "/tle"),
        (
            "/v1/passes",
            format!(r#"{{"tle": {tle}, "observer": {{"lat_deg": 1, "lon_deg": 2, "lat_deg": 3}}}}"#),
            "/observer/lat_deg",
        ),
        ("/v1/elements", format!(r#"{{"omm": {omm}, "MEAN_MOTION": 1e-300}}}}"#), "/omm/MEAN_MOTION"),
        ("/v1/elements", format!(r#"{{"omm": {omm}, "BSTAR": 0}}, "model": "kepler"}}"#), "/omm/BSTAR"),
    ] {
        let problem =
            assert_problem(&post_raw(path, "application/json", body.clone()).await, StatusCode::UNPROCESSABLE_ENTITY);
        let error = &problem["errors"][0];
        assert_eq!(error["pointer"], pointer, "{body}: {problem}");
        let key = pointer.rsplit('/').next().unwrap();
        let message = error["message"].as_str().unwrap();
        assert!(message.contains("duplicate") && message.contains(&format!("`{key}`")), "{message}");
    }
}

#[tokio::test]
async fn omm_accepts_keys_it_does_not_read_but_not_misspellings() {
    // A Space-Track GP object: CelesTrak's keys and many more.
    let space_track = json!({
        "CCSDS_OMM_VERS": "2.0", "COMMENT": "GENERATED VIA SPACE-TRACK.ORG API", "CREATION_DATE": "2023-07-04T18:16:08",
        "ORIGINATOR": "18 SPCS", "OBJECT_NAME": "ISS (ZARYA)", "OBJECT_ID": "1998-067A", "CENTER_NAME": "EARTH",
        "REF_FRAME": "TEME", "TIME_SYSTEM": "UTC", "MEAN_ELEMENT_THEORY": "SGP4", "EPOCH": "2023-07-04T11:36:21.893472",
        "MEAN_MOTION": "15.49533251", "ECCENTRICITY": "0.0000584", "INCLINATION": "51.6388", "RA_OF_ASC_NODE": "239.6867",
        "ARG_OF_PERICENTER": "94.6274", "MEAN_ANOMALY": "310.4783", "EPHEMERIS_TYPE": "0", "CLASSIFICATION_TYPE": "U",
        "NORAD_CAT_ID": "25544", "ELEMENT_SET_NO": "999", "REV_AT_EPOCH": "40457", "BSTAR": "-0.0021640",
        "MEAN_MOTION_DOT": "-0.00120065", "MEAN_MOTION_DDOT": "0.0000000000000", "SEMIMAJOR_AXIS": "6795.926",
        "PERIOD": "92.931", "APOAPSIS": "418.188", "PERIAPSIS": "417.394", "OBJECT_TYPE": "PAYLOAD", "RCS_SIZE": "LARGE",
        "COUNTRY_CODE": "ISS", "LAUNCH_DATE": "1998-11-20", "SITE": "TTMTR", "DECAY_DATE": null, "FILE": "3990436",
        "GP_ID": "234560529", "TLE_LINE0": "0 ISS (ZARYA)",
        "TLE_LINE1": "1 25544U 98067A   23185.48359830 -.00120065  00000+0 -21640-2 0  9990",
        "TLE_LINE2": "2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577"
    });
    let reply = post("/v1/elements", &json!({"omm": space_track})).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
    for (wrong, right) in [("MEAN_MOTION_DOTT", "MEAN_MOTION_DOT"), ("bstar", "BSTAR"), ("ECCENTRICTY", "ECCENTRICITY")]
    {
        let mut omm = space_track.clone();
        let value = omm.as_object_mut().unwrap().remove(right).unwrap();
        omm[wrong] = value;
        let problem =
            assert_problem(&post("/v1/elements", &json!({"omm": omm})).await, StatusCode::UNPROCESSABLE_ENTITY);
        let error = &problem["errors"][0];
        assert_eq!(error["pointer"], format!("/omm/{wrong}"), "{problem}");
        assert!(error["message"].as_str().unwrap().contains(&format!("expected {right}")), "{problem}");
    }
}

#[tokio::test]
async fn a_60th_second_only_where_utc_had_a_leap_second() {
    let tle = iss_tle();
    let problem = assert_problem(
        &post("/v1/footprint", &json!({"tle": tle, "time": "2009-11-24T23:59:60Z"})).await,
        StatusCode::UNPROCESSABLE_ENTITY,
    );
    assert_eq!(problem["errors"][0]["pointer"], "/time");
    assert!(problem["detail"].as_str().unwrap().contains("leap second"), "{problem}");
    let problem = assert_problem(
        &post("/v1/ephemeris", &json!({"tle": tle, "times": ["2012-06-30T23:59:60Z", "2012-07-01T12:59:60Z"]})).await,
        StatusCode::UNPROCESSABLE_ENTITY,
    );
    assert_eq!(problem["errors"][0]["pointer"], "/times/1");

    // The real one at the end of 2016 is the instant of 2017-01-01T00:00:00.
    let reply = post("/v1/footprint", &json!({"tle": tle, "time": "2016-12-31T23:59:60Z"})).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
    assert_eq!(reply.json()["properties"]["time"], "2017-01-01T00:00:00.000Z");

    let omm = json!({
        "EPOCH": "2008-09-20T23:59:60", "MEAN_MOTION": 15.72125391, "ECCENTRICITY": 0.0006703, "INCLINATION": 51.6416,
        "RA_OF_ASC_NODE": 247.4627, "ARG_OF_PERICENTER": 130.536, "MEAN_ANOMALY": 325.0288, "NORAD_CAT_ID": 25544,
        "BSTAR": -1.1606e-5
    });
    let problem = assert_problem(&post("/v1/elements", &json!({"omm": omm})).await, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(problem["errors"][0]["pointer"], "/omm/EPOCH");
}
