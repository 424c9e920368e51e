//! Propagation and frames against independent references: Vallado's SGP4
//! verification output, python-sgp4 with an independently written frame chain,
//! a two-body computation for the thesis' sets, and Skyfield.

use axum::http::StatusCode;
use serde_json::json;

use satrack::elements::parse_tle;
use satrack::ephemeris::ephemeris;
use satrack::frames::{Earth, EarthOrientation, Site};
use satrack::propagate::{Model, Opsmode, PropagationError, Propagator};
use satrack::time::Instant;

use crate::common::*;

/// A line of tcppver.out: t (min), position (km), velocity (km/s).
type Expected = (f64, [f64; 3], [f64; 3]);

/// One case of SGP4-VER.TLE with its expected lines from tcppver.out.
struct VerificationCase {
    line1: String,
    line2: String,
    start_min: f64,
    stop_min: f64,
    step_min: f64,
    expected: Vec<Expected>,
}

fn verification_cases() -> Vec<VerificationCase> {
    let tle = fixture_text("vallado/SGP4-VER.TLE");
    let lines: Vec<&str> =
        tle.lines().map(|l| l.trim_end_matches('\r')).filter(|l| !l.starts_with('#') && !l.trim().is_empty()).collect();
    let out = fixture_text("vallado/tcppver.out");
    let mut blocks: Vec<(u64, Vec<Expected>)> = Vec::new();
    for line in out.lines() {
        let fields: Vec<&str> = line.split_whitespace().collect();
        if fields.len() == 2 && fields[1] == "xx" {
            blocks.push((fields[0].parse().unwrap(), Vec::new()));
        } else if fields.len() >= 7 {
            let v: Vec<f64> = fields[..7].iter().map(|x| x.parse().unwrap()).collect();
            blocks.last_mut().unwrap().1.push((v[0], [v[1], v[2], v[3]], [v[4], v[5], v[6]]));
        }
    }
    let pairs: Vec<_> = lines.chunks(2).collect();
    assert_eq!(pairs.len(), blocks.len());
    pairs
        .into_iter()
        .zip(blocks)
        .map(|(pair, (norad, expected))| {
            let extra: Vec<f64> = pair[1][69..].split_whitespace().map(|x| x.parse().unwrap()).collect();
            assert_eq!(pair[0][2..7].trim().parse::<u64>().unwrap(), norad);
            VerificationCase {
                line1: pair[0][..69].to_owned(),
                line2: pair[1][..69].to_owned(),
                start_min: extra[0],
                stop_min: extra[1],
                step_min: extra[2],
                expected,
            }
        })
        .collect()
}

/// Vallado's test driver: t = 0, then start, start + step, … capped at stop.
fn verification_times(case: &VerificationCase) -> Vec<f64> {
    let mut times = vec![0.0];
    let mut t = case.start_min;
    if t.abs() > 1e-8 {
        t -= case.step_min;
    }
    while t < case.stop_min {
        t = (t + case.step_min).min(case.stop_min);
        times.push(t);
    }
    times
}

#[test]
fn vallado_verification_cases() {
    let cases = verification_cases();
    assert_eq!(cases.len(), 33);
    let (mut worst_position, mut worst_velocity, mut points, mut error_cases) = (0.0f64, 0.0f64, 0, 0);
    for case in &cases {
        let text = format!("{}\n{}", case.line1, case.line2);
        let set = parse_tle(&text, true).or_else(|_| parse_tle(&text, false)).unwrap();
        // tcppver.out was made in opsmode 'i': its 23599 (a Lyddane orbit whose node
        // crosses 0) matches 'i' to 1e-8 km and differs from 'a' by 0.9 km.
        let propagator = Propagator::new(&set, Model::Sgp4).unwrap().with_opsmode(Opsmode::Improved);
        let mut sampler = propagator.sampler();
        if set.norad_id() == 33334 {
            // Vallado's driver prints its t = 0 line even when that propagation fails;
            // for 33334 (n = 1e-5 rev/day) it does, with error 3, as in python-sgp4.
            assert!(sampler.at(set.epoch).is_err());
            error_cases += 1;
            continue;
        }
        let times = verification_times(case);
        for (i, &t) in times.iter().enumerate() {
            let time = set.epoch.checked_add_seconds(t * 60.0).unwrap();
            match case.expected.get(i) {
                Some(&(t_ref, r_ref, v_ref)) => {
                    assert!((t - t_ref).abs() < 1e-6, "{}: time {t} vs {t_ref}", set.norad_id());
                    let state = sampler.at(time).unwrap_or_else(|e| panic!("{} at {t} min: {e}", set.norad_id()));
                    let dr = distance(state.position_km.into(), r_ref);
                    let dv = distance(state.velocity_km_s.into(), v_ref);
                    assert!(dr <= 1e-6, "{} at {t} min: position off by {dr} km", set.norad_id());
                    assert!(dv <= 1e-9, "{} at {t} min: velocity off by {dv} km/s", set.norad_id());
                    worst_position = worst_position.max(dr);
                    worst_velocity = worst_velocity.max(dv);
                    points += 1;
                }
                None => {
                    // The reference stopped here with an error: so must we.
                    let result = sampler.at(time);
                    assert!(result.is_err(), "{} at {t} min: the reference fails, we gave {result:?}", set.norad_id());
                    if set.norad_id() == 28872 {
                        assert_eq!(t, 55.0);
                        assert!(matches!(result, Err(PropagationError::Decayed { .. })), "{result:?}");
                    }
                    error_cases += 1;
                    break;
                }
            }
        }
    }
    assert!(points > 500, "{points} points compared");
    assert!(error_cases >= 4, "{error_cases} error cases");
    eprintln!(
        "Vallado: {points} points, worst {worst_position:.2e} km, {worst_velocity:.2e} km/s; {error_cases} error cases"
    );
}

#[test]
fn catalog_objects_match_python_sgp4_and_the_reference_chain() {
    let fixture = fixture_json("propagation_python_sgp4.json");
    let observers: Vec<Site> = fixture["observers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| Site::new(Earth::Wgs84, f(&o["lat_deg"]), f(&o["lon_deg"]), f(&o["alt_m"])))
        .collect();
    let cases = fixture["cases"].as_array().unwrap();
    let deep = cases.iter().filter(|c| c["deep_space"] == true).count();
    assert!(cases.len() >= 40 && deep >= 15 && cases.len() - deep >= 15, "{} cases, {deep} deep space", cases.len());
    let mut samples = 0;
    let mut worst_gmst = 0.0f64;
    for case in cases {
        let text = format!("{}\n{}", case["line1"].as_str().unwrap(), case["line2"].as_str().unwrap());
        let set = parse_tle(&text, true).unwrap();
        assert_eq!(set.deep_space(), case["deep_space"] == true);
        let propagator = Propagator::new(&set, Model::Sgp4).unwrap();
        let expected_samples = case["samples"].as_array().unwrap();
        assert!(expected_samples.len() >= 5);
        let times: Vec<Instant> =
            expected_samples.iter().map(|s| Instant::parse_rfc3339(s["time"].as_str().unwrap()).unwrap()).collect();
        for (site_index, site) in observers.iter().enumerate() {
            let points = ephemeris(&propagator, &times, Earth::Wgs84, EarthOrientation::None, Some(site)).unwrap();
            for (point, expected) in points.iter().zip(expected_samples) {
                let what = format!("{} at {}", case["norad_id"], expected["time"]);
                assert_eq!(expected["error"], 0);
                let minutes = point.time.seconds_since(set.epoch) / 60.0;
                assert!((minutes - f(&expected["tsince_min"])).abs() < 1e-9, "{what}: tsince");
                if site_index == 0 {
                    let d = distance(point.teme.position_km.into(), vec3(&expected["position_teme_km"]));
                    assert!(d <= 1e-5, "{what}: TEME position off by {d} km");
                    let d = distance(point.teme.velocity_km_s.into(), vec3(&expected["velocity_teme_km_s"]));
                    assert!(d <= 1e-8, "{what}: TEME velocity off by {d} km/s");
                    let d = (point.rotation.angle_rad() - f(&expected["gmst_rad"])).abs();
                    worst_gmst = worst_gmst.max(d);
                    let d = distance(point.ecef.position_km.into(), vec3(&expected["position_ecef_km"]));
                    assert!(d <= 1e-5, "{what}: ECEF position off by {d} km");
                    let d = distance(point.ecef.velocity_km_s.into(), vec3(&expected["velocity_ecef_km_s"]));
                    assert!(d <= 1e-8, "{what}: ECEF velocity off by {d} km/s");
                    assert!((point.subpoint.lat_deg - f(&expected["lat_deg"])).abs() <= 1e-7, "{what}: latitude");
                    assert!(
                        angle_diff_deg(point.subpoint.lon_deg, f(&expected["lon_deg"])) <= 1e-7,
                        "{what}: longitude"
                    );
                    assert!((point.subpoint.alt_km - f(&expected["alt_km"])).abs() <= 1e-5, "{what}: height");
                    samples += 1;
                }
                let look = point.look.unwrap();
                let reference = &expected["look"][site_index];
                assert!(
                    angle_diff_deg(look.azimuth_deg, f(&reference["azimuth_deg"])) <= 1e-5,
                    "{what}: azimuth from site {site_index}"
                );
                assert!(
                    (look.elevation_deg - f(&reference["elevation_deg"])).abs() <= 1e-5,
                    "{what}: elevation from site {site_index}"
                );
                assert!(
                    (look.range_km - f(&reference["range_km"])).abs() <= 1e-5,
                    "{what}: range from site {site_index}"
                );
                assert!(
                    (look.range_rate_km_s - f(&reference["range_rate_km_s"])).abs() <= 1e-6,
                    "{what}: range rate from site {site_index}"
                );
            }
        }
    }
    assert!(samples >= 200, "{samples} samples");
    // The reference evaluates GMST in seconds (~7e8 s, f64 spacing 1.2e-7 s), we split
    // off whole days first: the two agree to that rounding, 1e-7 s ≈ 1e-11 rad.
    assert!(worst_gmst < 3e-11, "GMST differs by {worst_gmst} rad");
}

#[test]
fn chain_agrees_with_skyfield_once_ut1_is_accounted_for() {
    // Skyfield rotates by GMST of UT1; satrack uses UT1 = UTC. The longitudes must
    // differ by exactly the Earth's rotation during UT1 − UTC, and nothing else.
    let fixture = fixture_json("skyfield_crosscheck.json");
    let propagation = fixture_json("propagation_python_sgp4.json");
    let cases = fixture["cases"].as_array().unwrap();
    assert!(cases.len() >= 6);
    let porto_alegre = &propagation["observers"][0];
    assert_eq!(porto_alegre["name"], "Porto Alegre");
    let site =
        Site::new(Earth::Wgs84, f(&porto_alegre["lat_deg"]), f(&porto_alegre["lon_deg"]), f(&porto_alegre["alt_m"]));
    for case in cases {
        let tle = propagation["cases"].as_array().unwrap().iter().find(|c| c["norad_id"] == case["norad_id"]).unwrap();
        let set = parse_tle(&format!("{}\n{}", tle["line1"].as_str().unwrap(), tle["line2"].as_str().unwrap()), true)
            .unwrap();
        let time = Instant::parse_rfc3339(case["time"].as_str().unwrap()).unwrap();
        let point = ephemeris(
            &Propagator::new(&set, Model::Sgp4).unwrap(),
            &[time],
            Earth::Wgs84,
            EarthOrientation::None,
            Some(&site),
        )
        .unwrap()[0];
        let sky = &case["skyfield"];
        // UT1 − UTC < 0: the Earth lags its UTC angle, longitudes are larger.
        let rotation_deg = -f(&case["dut1_s"]) * satrack::constants::EARTH_ROTATION_RAD_S.to_degrees();
        let lon_difference = f(&sky["lon_deg"]) - point.subpoint.lon_deg;
        assert!(
            (lon_difference - rotation_deg).abs() < 1e-8,
            "{}: Δlon {lon_difference} vs ω·ΔUT1 {rotation_deg}",
            case["norad_id"]
        );
        // Skyfield stops its latitude iteration after 3 rounds (≈1.5e-8°).
        assert!((f(&sky["lat_deg"]) - point.subpoint.lat_deg).abs() < 1e-7, "{}", case["norad_id"]);
        assert!((f(&sky["alt_km"]) - point.subpoint.alt_km).abs() < 1e-6, "{}", case["norad_id"]);
    }
}

#[test]
fn kepler_model_matches_an_independent_two_body_computation() {
    let fixture = fixture_json("kepler_thesis.json");
    let cases = fixture["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 8);
    for case in cases {
        let text = format!("{}\n{}", case["line1"].as_str().unwrap(), case["line2"].as_str().unwrap());
        let set = parse_tle(&text, false).unwrap();
        assert!((set.semi_major_axis_km() - f(&case["semi_major_axis_km"])).abs() < 1e-9);
        let propagator = Propagator::new(&set, Model::Kepler).unwrap();
        let samples = case["samples"].as_array().unwrap();
        let times: Vec<Instant> =
            samples.iter().map(|s| Instant::parse_rfc3339(s["time"].as_str().unwrap()).unwrap()).collect();
        assert!(times.contains(&Instant::parse_rfc3339("2009-11-24T00:00:00Z").unwrap()));
        assert!(times.contains(&Instant::parse_rfc3339("2009-11-27T22:16:11Z").unwrap()));
        let points = ephemeris(&propagator, &times, Earth::Sphere, EarthOrientation::None, None).unwrap();
        for (point, expected) in points.iter().zip(samples) {
            let what = format!("{} at {}", case["name"], expected["time"]);
            let d = distance(point.teme.position_km.into(), vec3(&expected["position_teme_km"]));
            assert!(d <= 1e-6, "{what}: position off by {d} km");
            let d = distance(point.teme.velocity_km_s.into(), vec3(&expected["velocity_teme_km_s"]));
            assert!(d <= 1e-9, "{what}: velocity off by {d} km/s");
            let d = distance(point.ecef.position_km.into(), vec3(&expected["position_ecef_km"]));
            assert!(d <= 1e-6, "{what}: ECEF position off by {d} km");
            assert!((point.subpoint.lat_deg - f(&expected["lat_geocentric_deg"])).abs() < 1e-9, "{what}");
            assert!(angle_diff_deg(point.subpoint.lon_deg, f(&expected["lon_deg"])) < 1e-9, "{what}");
        }
    }
}

#[test]
fn the_sampler_equals_fresh_propagation_for_resonant_orbits() {
    // Molniya 2-14 (12 h resonance) and a GEO (24 h): the carried integrator state
    // gives the same states as starting over, whatever order the times come in.
    for text in [
        "1 08195U 75081A   06176.33215444  .00000099  00000-0  11873-3 0   813\n2 08195  64.1586 279.0717 6877146 264.7651  20.2257  2.00491383225656",
        "1 14128U 83058A   06176.02844893 -.00000158  00000-0  10000-3 0  9627\n2 14128  11.4384  35.2134 0011562  26.4582 333.5652  0.98870114 46093",
    ] {
        let set = parse_tle(text, true).unwrap();
        let propagator = Propagator::new(&set, Model::Sgp4).unwrap();
        let mut sampler = propagator.sampler();
        for minutes in [0.0, 100.0, 800.0, 5_000.0, 4_000.0, -30.0, -2_000.0, -1_000.0, 20_000.0, 719.0] {
            let time = set.epoch.checked_add_seconds(minutes * 60.0).unwrap();
            assert_eq!(sampler.at(time).unwrap(), propagator.at(time).unwrap(), "{minutes} min");
        }
    }
}

const ISS: &str = "1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  2927\n2 25544  51.6416 247.4627 0006703 130.5360 325.0288 15.72125391563537";

#[tokio::test]
async fn ephemeris_grid_includes_both_ends() {
    let body = json!({"tle": ISS, "start": "2008-09-20T12:00:00Z", "stop": "2008-09-20T14:00:00Z", "step_s": 60});
    let reply = post("/v1/ephemeris", &body).await;
    assert_eq!(reply.status, StatusCode::OK);
    let json = reply.json();
    let points = json["points"].as_array().unwrap();
    assert_eq!(points.len(), 121);
    assert_eq!(points[0]["time"], "2008-09-20T12:00:00.000Z");
    assert_eq!(points[120]["time"], "2008-09-20T14:00:00.000Z");
    assert_eq!(json["frame"], "TEME");
    assert!(points[0].get("azimuth_deg").is_none());
}

#[tokio::test]
async fn ephemeris_matches_the_library_and_reports_look_angles() {
    let body = json!({"tle": ISS, "times": ["2008-09-20T12:25:40.104Z", "2008-09-20T13:00:00Z"], "observer": {"lat_deg": -30.0346, "lon_deg": 308.7823, "alt_m": 10}});
    let json = post("/v1/ephemeris", &body).await.json();
    let set = parse_tle(ISS, true).unwrap();
    // The service's default: ITRF under the IERS series.
    let iers = EarthOrientation::Iers(satrack::eop::built_in());
    let site = Site::new(Earth::Wgs84, -30.0346, 308.7823, 10.0).with_orientation(iers);
    let time = Instant::parse_rfc3339("2008-09-20T13:00:00Z").unwrap();
    let propagator = Propagator::new(&set, Model::Sgp4).unwrap();
    let point = ephemeris(&propagator, &[time], Earth::Wgs84, iers, Some(&site)).unwrap()[0];
    let p = &json["points"][1];
    assert_eq!(vec3(&p["position_teme_km"]), <[f64; 3]>::from(point.teme.position_km));
    assert_eq!(f(&p["elevation_deg"]), point.look.unwrap().elevation_deg);
    assert_eq!(f(&p["range_rate_km_s"]), point.look.unwrap().range_rate_km_s);
    assert!((-180.0..180.0).contains(&f(&p["lon_deg"])));
}

#[tokio::test]
async fn decay_is_an_error_naming_the_first_decayed_time() {
    // Vallado's 28872 re-enters 55 minutes after its epoch (2005-11-29T00:28:58.939Z).
    let tle = "1 28872U 05037B   05333.02012661  .25992681  00000-0  24476-3 0  1534\n2 28872  96.4736 157.9986 0303955 244.0492 110.6523 16.46015938 10708";
    let body = json!({"tle": tle, "start": "2005-11-29T00:28:58.939Z", "stop": "2005-11-29T02:00:00Z", "step_s": 300});
    let reply = post("/v1/ephemeris", &body).await;
    let problem = assert_problem(&reply, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(problem["type"], "urn:satrack:problem:satellite-decayed");
    assert!(problem["detail"].as_str().unwrap().contains("2005-11-29T01:23:58.939"), "{problem}");
}

#[tokio::test]
async fn ephemeris_limits_and_bad_values() {
    for (body, pointer) in [
        (json!({"tle": ISS, "start": "2008-09-20T12:00:00Z", "stop": "2008-09-27T12:00:00Z", "step_s": 1}), "/step_s"),
        (json!({"tle": ISS, "start": "2008-09-20T12:00:00Z", "stop": "2008-09-20T11:00:00Z", "step_s": 60}), "/stop"),
        (json!({"tle": ISS, "start": "2008-09-20T12:00:00Z", "stop": "2008-09-20T13:00:00Z", "step_s": 0}), "/step_s"),
        (json!({"tle": ISS, "start": "2008-09-20T12:00:00Z", "stop": "2008-09-20T13:00:00Z", "step_s": -5}), "/step_s"),
        (json!({"tle": ISS, "start": "yesterday", "stop": "2008-09-20T13:00:00Z", "step_s": 60}), "/start"),
        (json!({"tle": ISS, "times": ["2008-09-20T12:00:00Z", "2008-13-20T12:00:00Z"]}), "/times/1"),
        (json!({"tle": ISS, "times": []}), "/times"),
        (json!({"tle": ISS}), ""),
        (json!({"tle": ISS, "times": ["2008-09-20T12:00:00Z"], "start": "2008-09-20T12:00:00Z"}), "/times"),
        (json!({"tle": ISS, "times": ["2030-09-20T12:00:00Z"]}), "/times"),
        (
            json!({"tle": ISS, "times": ["2008-09-20T12:00:00Z"], "observer": {"lat_deg": 91, "lon_deg": 0}}),
            "/observer/lat_deg",
        ),
        (
            json!({"tle": ISS, "times": ["2008-09-20T12:00:00Z"], "observer": {"lat_deg": 0, "lon_deg": -181}}),
            "/observer/lon_deg",
        ),
        (json!({"tle": ISS, "times": ["2008-09-20T12:00:00Z"], "earth": "flat"}), "/earth"),
        (
            json!({"tle": ISS, "start": "2008-09-20T12:00:00Z", "stop": "2008-09-20T13:00:00Z", "step_s": "60"}),
            "/step_s",
        ),
    ] {
        let problem = assert_problem(&post("/v1/ephemeris", &body).await, StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(problem["errors"][0]["pointer"], pointer, "{body}: {problem}");
    }
    let too_many: Vec<String> = (0..100_001).map(|_| "2008-09-20T12:00:00Z".to_owned()).collect();
    let problem = assert_problem(
        &post("/v1/ephemeris", &json!({"tle": ISS, "times": too_many})).await,
        StatusCode::UNPROCESSABLE_ENTITY,
    );
    assert!(problem["detail"].as_str().unwrap().contains("limit is 100000"));
    // NaN and infinity are not JSON numbers: a body holding them is malformed.
    let text = format!(
        "{{\"tle\": {}, \"start\": \"2008-09-20T12:00:00Z\", \"stop\": \"2008-09-20T13:00:00Z\", \"step_s\": NaN}}",
        serde_json::to_string(ISS).unwrap()
    );
    assert_problem(&post_raw("/v1/ephemeris", "application/json", text).await, StatusCode::BAD_REQUEST);
    let text = format!(
        "{{\"tle\": {}, \"start\": \"2008-09-20T12:00:00Z\", \"stop\": \"2008-09-20T13:00:00Z\", \"step_s\": 1e999}}",
        serde_json::to_string(ISS).unwrap()
    );
    assert!(post_raw("/v1/ephemeris", "application/json", text).await.status.is_client_error());
}

#[tokio::test]
async fn opsmode_selects_the_lyddane_variant() {
    // 23599 at 420 min: tcppver.out (opsmode 'i') gives x = 4082.28135104 km; the
    // AFSPC mode moves it by 0.9 km.
    let tle = "1 23599U 95029B   06171.76535463  .00085586  12891-6  12956-2 0  2905\n2 23599   6.9327   0.2849 5782022 274.4436  25.2425  4.47796565123555";
    let epoch = parse_tle(tle, true).unwrap().epoch;
    let time = epoch.checked_add_seconds(420.0 * 60.0).unwrap().to_string();
    let x = |opsmode: &str| {
        let body = json!({"tle": tle, "times": [time], "opsmode": opsmode});
        async move { f(&post("/v1/ephemeris", &body).await.json()["points"][0]["position_teme_km"][0]) }
    };
    assert!((x("i").await - 4082.28135104).abs() < 1e-6);
    assert!((x("a").await - 4082.28135104).abs() > 0.5);
    let default =
        f(&post("/v1/ephemeris", &json!({"tle": tle, "times": [time]})).await.json()["points"][0]["position_teme_km"]
            [0]);
    assert_eq!(default, x("a").await);
}
