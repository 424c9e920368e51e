//! Element sets: parsing against python-sgp4's parser, the thesis' sets, OMM, and
//! the /v1/elements endpoint.

use axum::http::StatusCode;
use serde_json::{Value, json};

use satrack::elements::{ElementSet, parse_catalog, parse_omm, parse_tle};

use crate::common::*;

/// The TLE form of a COSPAR designator: 1998-067A → 98067A.
fn tle_designator(cospar: Option<&str>) -> String {
    cospar.map(|d| d[2..].replace('-', "")).unwrap_or_default()
}

fn assert_same_as_python(set: &ElementSet, expected: &Value, what: &str) {
    let e = &set.elements;
    assert_eq!(e.norad_id, expected["norad_id"].as_u64().unwrap(), "{what}");
    assert_eq!(set.classification().to_string(), expected["classification"].as_str().unwrap(), "{what}");
    assert_eq!(
        tle_designator(e.international_designator.as_deref()),
        expected["international_designator"].as_str().unwrap(),
        "{what}"
    );
    assert_eq!(i64::from(set.epoch_year), expected["epoch_year"].as_i64().unwrap(), "{what}");
    assert_eq!(e.ephemeris_type, expected["ephemeris_type"].as_u64().unwrap() as u8, "{what}");
    assert_eq!(e.element_set_number, expected["element_set_number"].as_u64().unwrap(), "{what}");
    assert_eq!(e.revolution_number, expected["revolution_number"].as_u64().unwrap(), "{what}");
    // Julian date of the epoch: python-sgp4 builds it in floating point from the
    // day fraction, ours is exact to the nanosecond; 1e-11 day is under 1 µs.
    let (whole, fraction) = set.epoch.julian_date();
    let jd_difference = (whole - f(&expected["epoch_jd"])) + (fraction - f(&expected["epoch_jd_frac"]));
    assert!(jd_difference.abs() < 1e-11, "{what}: epoch differs by {jd_difference} days");
    let relative = |ours: f64, theirs: f64| (ours - theirs).abs() <= 1e-12 * theirs.abs().max(1e-300);
    for (name, ours, key) in [
        ("epoch_day", set.epoch_day, "epoch_day"),
        ("mean_motion_dot", e.mean_motion_dot, "mean_motion_dot"),
        ("mean_motion_ddot", e.mean_motion_ddot, "mean_motion_ddot"),
        ("bstar", e.drag_term, "bstar"),
        ("inclination", e.inclination, "inclination_deg"),
        ("raan", e.right_ascension, "raan_deg"),
        ("eccentricity", e.eccentricity, "eccentricity"),
        ("arg_perigee", e.argument_of_perigee, "arg_perigee_deg"),
        ("mean_anomaly", e.mean_anomaly, "mean_anomaly_deg"),
        ("mean_motion", e.mean_motion, "mean_motion_rev_per_day"),
    ] {
        let theirs = f(&expected[key]);
        assert!(ours == theirs || relative(ours, theirs), "{what}: {name} {ours} vs python-sgp4 {theirs}");
    }
}

#[test]
fn catalog_sample_parses_like_python_sgp4() {
    let fixture = fixture_json("elements_python_sgp4.json");
    let catalog = parse_catalog(&fixture_text("catalog/active-2023-07-04.txt"), true);
    assert_eq!(catalog.len(), 8_109);
    assert!(catalog.iter().all(|entry| entry.result.is_ok()), "every set of the real catalog parses strictly");
    let mut compared = 0;
    for expected in fixture["sets"].as_array().unwrap().iter().filter(|s| s["source"] == "catalog") {
        let entry = &catalog[expected["index"].as_u64().unwrap() as usize];
        let set = entry.result.as_ref().unwrap();
        assert_eq!(set.name(), expected["name"].as_str());
        assert_same_as_python(set, expected, &format!("catalog set {}", entry.index));
        compared += 1;
    }
    assert!(compared > 1_500, "{compared} sets compared");
}

#[test]
fn vallado_sets_parse_like_python_sgp4() {
    let fixture = fixture_json("elements_python_sgp4.json");
    let mut compared = 0;
    for expected in fixture["sets"].as_array().unwrap().iter().filter(|s| s["source"] == "vallado") {
        let text = format!("{}\n{}", expected["line1"].as_str().unwrap(), expected["line2"].as_str().unwrap());
        let checksums_ok = expected["checksum1_ok"] == true && expected["checksum2_ok"] == true;
        let strict = parse_tle(&text, true);
        assert_eq!(strict.is_ok(), checksums_ok, "{text}: strict {strict:?}");
        if let Err(error) = &strict {
            assert_eq!(error.field, "checksum", "{text}");
        }
        for strict_mode in [true, false] {
            if strict_mode && !checksums_ok {
                continue;
            }
            let set = parse_tle(&text, strict_mode).unwrap();
            assert_same_as_python(&set, expected, &format!("Vallado {} (strict {strict_mode})", expected["norad_id"]));
        }
        compared += 1;
    }
    assert_eq!(compared, 33);
}

#[test]
fn lenient_parsing_of_the_catalog_matches_strict() {
    let text = fixture_text("catalog/active-2023-07-04.txt");
    let strict = parse_catalog(&text, true);
    let lenient = parse_catalog(&text, false);
    assert_eq!(strict.len(), lenient.len());
    for (a, b) in strict.iter().zip(&lenient) {
        assert_eq!(a.result.as_ref().unwrap(), b.result.as_ref().unwrap(), "set {}", a.index);
    }
}

#[tokio::test]
async fn thesis_sets_are_refused_strictly_with_their_reasons_and_read_leniently() {
    for (name, text) in thesis_sets() {
        let reply = post("/v1/elements", &json!({"tle": text})).await;
        let problem = assert_problem(&reply, StatusCode::UNPROCESSABLE_ENTITY);
        let error = &problem["errors"][0];
        // Line 1 of each set (text line 2) is 64 characters long: not column-exact.
        assert_eq!(error["pointer"], "/tle", "{name}");
        assert_eq!(error["line"], 2, "{name}");
        assert_eq!(error["field"], "line length", "{name}");
        assert!(error["message"].as_str().unwrap().contains("64 characters"), "{name}: {error}");

        let reply = post("/v1/elements", &json!({"tle": text, "strict": false})).await;
        assert_eq!(reply.status, StatusCode::OK, "{name}: {}", String::from_utf8_lossy(&reply.body));
        let body = reply.json();
        assert_eq!(body["name"], name);
        assert_eq!(body["epoch"], "2009-11-10T00:00:00.000Z");
        assert_eq!(body["epoch_year"], 2009);
        assert_eq!(body["epoch_day"], 314.0);
        assert_eq!(body["norad_id"], 99999);
        assert_eq!(body["international_designator"], "2006-001A");
    }
}

#[test]
fn thesis_checksums_are_wrong_too() {
    // Strict parsing stops at the first reason, the length; the thesis' hand-made
    // checksums (the last digit of each line) are wrong as well.
    for (name, text) in thesis_sets() {
        for line in text.lines().skip(1) {
            let (body, last) = line.split_at(line.len() - 1);
            let written: u8 = last.parse().unwrap();
            assert_ne!(satrack::elements::tle_checksum(body.as_bytes()), written, "{name}: {line}");
        }
    }
}

#[tokio::test]
async fn orbita1_matches_the_thesis() {
    let (_, text) = thesis_sets().into_iter().find(|(name, _)| name == "Orbita1").unwrap();
    let reply = post("/v1/elements", &json!({"tle": text, "strict": false})).await;
    let body = reply.json();
    // The thesis (docs/conventions.md §1): n = 1.40273 rev/day gives a = 33709.51 km with μ = 398600.4418.
    assert_eq!(body["mean_motion_rev_per_day"], 1.40273);
    assert!((f(&body["semi_major_axis_km"]) - 33_709.51).abs() < 0.005, "{body}");
    assert_eq!(body["ke"].as_array().unwrap().len(), 8);
    assert_eq!(body["ke"][0], body["semi_major_axis_km"]);
    assert_eq!(body["ke"][6], 2009.0);
    assert_eq!(body["ke"][7], 314.0);
    assert_eq!(body["deep_space"], true);
    assert!((f(&body["period_min"]) - 1440.0 / 1.40273).abs() < 1e-9);
}

const ISS_2023: &str = "ISS (ZARYA)\n\
1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";

fn iss_omm() -> Value {
    // CelesTrak's OMM for the same element set (day 186.10968024 = 02:37:56.372736).
    json!({
        "OBJECT_NAME": "ISS (ZARYA)", "OBJECT_ID": "1998-067A",
        "EPOCH": "2023-07-05T02:37:56.372736", "MEAN_MOTION": 15.49533251,
        "ECCENTRICITY": 0.0000584, "INCLINATION": 51.6388, "RA_OF_ASC_NODE": 239.6867,
        "ARG_OF_PERICENTER": 94.6274, "MEAN_ANOMALY": 310.4783, "EPHEMERIS_TYPE": 0,
        "CLASSIFICATION_TYPE": "U", "NORAD_CAT_ID": 25544, "ELEMENT_SET_NO": 999,
        "REV_AT_EPOCH": 40457, "BSTAR": -0.002164, "MEAN_MOTION_DOT": -0.00120065,
        "MEAN_MOTION_DDOT": 0
    })
}

#[tokio::test]
async fn omm_gives_the_same_elements_as_the_tle() {
    let from_tle = parse_tle(ISS_2023, true).unwrap();
    let from_omm = parse_omm(&iss_omm().to_string()).unwrap();
    assert_eq!(from_tle.epoch, from_omm.epoch);
    let a = &from_tle.elements;
    let b = &from_omm.elements;
    for (name, x, y) in [
        ("inclination", a.inclination, b.inclination),
        ("raan", a.right_ascension, b.right_ascension),
        ("eccentricity", a.eccentricity, b.eccentricity),
        ("arg_perigee", a.argument_of_perigee, b.argument_of_perigee),
        ("mean_anomaly", a.mean_anomaly, b.mean_anomaly),
        ("mean_motion", a.mean_motion, b.mean_motion),
        ("ndot", a.mean_motion_dot, b.mean_motion_dot),
        ("nddot", a.mean_motion_ddot, b.mean_motion_ddot),
        ("bstar", a.drag_term, b.drag_term),
    ] {
        assert!((x - y).abs() <= 1e-15 * x.abs().max(1.0), "{name}: {x} vs {y}");
    }
    assert!((from_tle.epoch_day - from_omm.epoch_day).abs() < 1e-11);
    let tle_reply = post("/v1/elements", &json!({"tle": ISS_2023})).await.json();
    let omm_reply = post("/v1/elements", &json!({"omm": iss_omm()})).await.json();
    for key in [
        "name",
        "norad_id",
        "classification",
        "international_designator",
        "epoch",
        "epoch_year",
        "element_set_number",
        "revolution_number",
        "deep_space",
    ] {
        assert_eq!(tle_reply[key], omm_reply[key], "{key}");
    }
    for key in
        ["semi_major_axis_km", "period_min", "apogee_altitude_km", "perigee_altitude_km", "bstar", "inclination_deg"]
    {
        assert!((f(&tle_reply[key]) - f(&omm_reply[key])).abs() < 1e-9, "{key}");
    }
}

#[tokio::test]
async fn elements_endpoint_returns_every_field() {
    let reply = post("/v1/elements", &json!({"tle": ISS_2023})).await;
    assert_eq!(reply.status, StatusCode::OK);
    assert_eq!(reply.content_type, "application/json");
    let body = reply.json();
    for key in [
        "name",
        "norad_id",
        "classification",
        "international_designator",
        "epoch",
        "epoch_year",
        "epoch_day",
        "mean_motion_rev_per_day",
        "mean_motion_dot",
        "mean_motion_ddot",
        "bstar",
        "element_set_number",
        "revolution_number",
        "inclination_deg",
        "raan_deg",
        "eccentricity",
        "arg_perigee_deg",
        "mean_anomaly_deg",
        "semi_major_axis_km",
        "period_min",
        "apogee_altitude_km",
        "perigee_altitude_km",
        "deep_space",
        "ke",
    ] {
        assert!(body.get(key).is_some(), "missing {key}");
    }
    assert_eq!(body["epoch"], "2023-07-05T02:37:56.372736Z");
    // a from n by Kepler's third law, and the altitudes from it.
    let n = 15.49533251 * std::f64::consts::TAU / 86_400.0;
    let a = (398_600.441_8 / (n * n)).cbrt();
    assert!((f(&body["semi_major_axis_km"]) - a).abs() < 1e-9);
    assert!((f(&body["apogee_altitude_km"]) - (a * (1.0 + 0.0000584) - 6378.137)).abs() < 1e-9);
    assert!((f(&body["perigee_altitude_km"]) - (a * (1.0 - 0.0000584) - 6378.137)).abs() < 1e-9);
}

#[tokio::test]
async fn three_line_sets_accept_a_zero_prefix_crlf_and_blank_lines() {
    let text = "\r\n0 ISS (ZARYA)\r\n1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990   \r\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577\r\n\r\n";
    let body = post("/v1/elements", &json!({"tle": text})).await.json();
    assert_eq!(body["name"], "ISS (ZARYA)");
    assert_eq!(body["norad_id"], 25544);
}

#[tokio::test]
async fn alpha5_catalog_numbers_decode() {
    // The ISS set renumbered T0000 (= 270000); checksums recomputed: 'T' counts 0.
    let line1 = "1 T0000U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  999";
    let line2 = "2 T0000  51.6388 239.6867 0000584  94.6274 310.4783 15.4953325140457";
    let text = format!("{}\n{}", with_checksum(line1), with_checksum(line2));
    let reply = post("/v1/elements", &json!({"tle": text})).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
    assert_eq!(reply.json()["norad_id"], 270_000);
}

/// ISS_2023 with `mean_motion` written in columns 53–63 of line 2.
fn iss_with_mean_motion(mean_motion: &str) -> String {
    let lines: Vec<&str> = ISS_2023.lines().collect();
    let line2 = format!("{}{mean_motion:>11}{}", &lines[2][..52], &lines[2][63..]);
    format!("{}\n{}\n{}", lines[0], lines[1], with_checksum(&line2))
}

#[tokio::test]
async fn mean_motions_that_are_no_orbit_are_refused_naming_the_field() {
    let omm_with = |n: f64| {
        let mut omm = iss_omm();
        omm["MEAN_MOTION"] = json!(n);
        json!({"omm": omm})
    };
    for (body, pointer, says) in [
        (omm_with(1e-300), "/omm/MEAN_MOTION", "found 1e-300, expected a positive number of revolutions per day"),
        (omm_with(1e-24), "/omm/MEAN_MOTION", "at least 1e-8"),
        (omm_with(0.0), "/omm/MEAN_MOTION", "at least 1e-8"),
        (omm_with(30.0), "/omm/MEAN_MOTION", "at most 17.045"),
        (omm_with(1e300), "/omm/MEAN_MOTION", "whole orbit inside the Earth"),
        (json!({"tle": iss_with_mean_motion("17.50000000")}), "/tle", "whole orbit inside the Earth"),
        (json!({"tle": iss_with_mean_motion("0.000000001"), "strict": false}), "/tle", "at least 1e-8"),
    ] {
        let problem = assert_problem(&post("/v1/elements", &body).await, StatusCode::UNPROCESSABLE_ENTITY);
        let error = &problem["errors"][0];
        assert_eq!(error["pointer"], pointer, "{problem}");
        assert!(error["field"].as_str().unwrap().eq_ignore_ascii_case("mean_motion"), "{problem}");
        assert!(error["message"].as_str().unwrap().contains(says), "{says}: {problem}");
    }
    // Vallado's 33334 (1e-5 rev/day) is read, and refused by the models instead.
    let reply = post("/v1/elements", &omm_with(1e-5)).await;
    assert_eq!(reply.status, StatusCode::OK);
    assert!(f(&reply.json()["semi_major_axis_km"]).is_finite());
    for (model, n) in [("kepler", 1e-5), ("kepler", 4e-3), ("sgp4", 1e-3), ("sgp4", 4e-3)] {
        // The 2008 ISS set, for which SGP4 runs at these mean motions (the 2023 one
        // fails on its own: its eccentricity goes negative).
        let omm = json!({
            "EPOCH": "2008-09-20T12:25:40.104192", "MEAN_MOTION": n, "ECCENTRICITY": 0.0006703,
            "INCLINATION": 51.6416, "RA_OF_ASC_NODE": 247.4627, "ARG_OF_PERICENTER": 130.536,
            "MEAN_ANOMALY": 325.0288, "NORAD_CAT_ID": 25544, "BSTAR": -1.1606e-5
        });
        let body = json!({"omm": omm, "model": model, "times": ["2008-09-20T12:30:00Z"]});
        let problem = assert_problem(&post("/v1/ephemeris", &body).await, StatusCode::UNPROCESSABLE_ENTITY);
        assert!(problem["detail"].as_str().unwrap().contains("Hill sphere"), "{model} at {n}: {problem}");
    }
}

/// Every number in `value` (nulls only where a name may be absent).
fn assert_no_null_numbers(value: &Value, path: &str) {
    match value {
        Value::Null => {
            assert!(path.ends_with("/name") || path.ends_with("/international_designator"), "null at {path}")
        }
        Value::Array(items) => {
            items.iter().enumerate().for_each(|(i, v)| assert_no_null_numbers(v, &format!("{path}/{i}")))
        }
        Value::Object(map) => map.iter().for_each(|(k, v)| assert_no_null_numbers(v, &format!("{path}/{k}"))),
        _ => {}
    }
}

#[tokio::test]
async fn accepted_element_sets_answer_with_numbers_and_real_altitudes() {
    let (mut answered, mut refused) = (0, 0);
    for n in [1e-300, 1e-24, 1e-9, 1e-8, 1e-5, 1e-3, 4.7e-3, 0.01, 0.05, 1.0, 2.0, 15.5, 16.9, 17.06, 17.5, 30.0, 1e300]
    {
        for e in [0.0, 0.5, 0.99] {
            for model in ["sgp4", "kepler"] {
                let mut omm = iss_omm();
                omm["MEAN_MOTION"] = json!(n);
                omm["ECCENTRICITY"] = json!(e);
                let source = json!({"omm": omm, "model": model});
                let with = |extra: Value| {
                    let mut body = source.clone();
                    body.as_object_mut().unwrap().extend(extra.as_object().unwrap().clone());
                    body
                };
                for (path, body) in [
                    ("/v1/elements", source.clone()),
                    (
                        "/v1/ephemeris",
                        with(json!({"start": "2023-07-05T00:00:00Z", "stop": "2023-07-06T00:00:00Z", "step_s": 10800})),
                    ),
                    ("/v1/ground-track", with(json!({"duration_s": 86400, "step_s": 3600}))),
                    ("/v1/orbit", with(json!({"points": 16}))),
                ] {
                    let reply = post(path, &body).await;
                    let what = format!("{path} n = {n:e}, e = {e}, {model}");
                    if reply.status == StatusCode::UNPROCESSABLE_ENTITY {
                        assert_problem(&reply, StatusCode::UNPROCESSABLE_ENTITY);
                        refused += 1;
                        continue;
                    }
                    assert_eq!(reply.status, StatusCode::OK, "{what}");
                    let answer = reply.json();
                    assert_no_null_numbers(&answer, &what);
                    for point in answer["points"].as_array().into_iter().flatten() {
                        let alt_km = f(&point["alt_km"]);
                        assert!(alt_km > -1.0 && alt_km < 1.5e6, "{what}: altitude {alt_km} km");
                    }
                    answered += 1;
                }
            }
        }
    }
    assert!(answered > 100 && refused > 100, "{answered} answered, {refused} refused");
}

#[test]
fn the_real_catalog_and_vallado_sets_still_propagate_under_both_models() {
    use satrack::propagate::{Model, Propagator};
    let catalog = parse_catalog(&fixture_text("catalog/active-2023-07-04.txt"), true);
    assert_eq!(catalog.len(), 8_109);
    for entry in &catalog {
        let set = entry.result.as_ref().unwrap_or_else(|e| panic!("set {}: {e}", entry.index));
        for model in [Model::Sgp4, Model::Kepler] {
            let propagator =
                Propagator::new(set, model).unwrap_or_else(|e| panic!("set {} {model:?}: {e}", entry.index));
            let state = propagator.at(set.epoch).unwrap_or_else(|e| panic!("set {} {model:?}: {e}", entry.index));
            assert!(state.position_km.norm() < 1e6, "set {} {model:?}", entry.index);
        }
    }
    let text = fixture_text("vallado/SGP4-VER.TLE");
    let lines: Vec<&str> = text.lines().filter(|l| l.starts_with("1 ") || l.starts_with("2 ")).collect();
    assert_eq!(lines.len(), 66);
    for pair in lines.chunks(2) {
        let tle = format!("{}\n{}", &pair[0][..69], &pair[1][..69]);
        let set = parse_tle(&tle, true).or_else(|_| parse_tle(&tle, false)).unwrap_or_else(|e| panic!("{tle}: {e}"));
        assert!(Propagator::new(&set, Model::Sgp4).is_ok(), "{tle}");
        // 33334's 1e-5 rev/day puts its apogee 1.4e8 km out: SGP4 refuses it at
        // its first propagation, the two-body model at once.
        assert_eq!(Propagator::new(&set, Model::Kepler).is_ok(), set.norad_id() != 33334, "{tle}");
    }
}

/// ISS_2023 with ephemeris type `kind` in column 63 of line 1.
fn iss_with_ephemeris_type(kind: char) -> String {
    let lines: Vec<&str> = ISS_2023.lines().collect();
    let line1 = format!("{}{kind}{}", &lines[1][..62], &lines[1][63..68]);
    format!("{}\n{}\n{}", lines[0], with_checksum(&line1), lines[2])
}

#[tokio::test]
async fn sgp4_xp_sets_are_refused_everywhere_a_set_is_read() {
    let xp_tle = iss_with_ephemeris_type('4');
    let mut xp_omm = iss_omm();
    xp_omm["EPHEMERIS_TYPE"] = json!(4);
    let says = "SGP4-XP";
    for (body, pointer, field, line) in [
        (json!({"tle": xp_tle}), "/tle", "ephemeris_type", Some(2)),
        (json!({"tle": xp_tle, "strict": false}), "/tle", "ephemeris_type", Some(2)),
        (json!({"omm": xp_omm}), "/omm/EPHEMERIS_TYPE", "EPHEMERIS_TYPE", None),
    ] {
        let problem = assert_problem(&post("/v1/elements", &body).await, StatusCode::UNPROCESSABLE_ENTITY);
        let error = &problem["errors"][0];
        assert_eq!(error["pointer"], pointer, "{problem}");
        assert_eq!(error["field"], field, "{problem}");
        assert!(error["message"].as_str().unwrap().contains(says), "{problem}");
        if let Some(line) = line {
            assert_eq!(error["line"], line, "{problem}");
        }
    }
    // The strict reader names the column too.
    let problem =
        assert_problem(&post("/v1/elements", &json!({"tle": xp_tle})).await, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(problem["errors"][0]["columns"], json!([63, 63]), "{problem}");
    // The same set with type 0 is read, so the refusal is the type's alone.
    assert_eq!(post("/v1/elements", &json!({"tle": iss_with_ephemeris_type('0')})).await.status, StatusCode::OK);
    // A catalog lists the XP set among its errors and answers the rest, in
    // TLE and in every OMM encoding that carries the type.
    let plain = iss_with_ephemeris_type('0');
    let catalog = format!("{plain}\n{xp_tle}\n");
    let omm_array = json!([iss_omm(), xp_omm]);
    for body in [
        json!({"tle": catalog, "time": "2023-07-05T00:00:00Z"}),
        json!({"omm": omm_array, "time": "2023-07-05T00:00:00Z"}),
    ] {
        let reply = post("/v1/positions", &body).await;
        assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
        let answer = reply.json();
        let errors = answer["errors"].as_array().unwrap();
        assert_eq!(errors.len(), 1, "{answer}");
        assert_eq!(errors[0]["index"], 1, "{answer}");
        assert!(errors[0]["reason"].as_str().unwrap().contains(says), "{answer}");
        assert_eq!(answer["features"].as_array().unwrap().len(), 1);
    }
}
