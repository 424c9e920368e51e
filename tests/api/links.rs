//! Radio links and retune commands over HTTP: the tunings against
//! `tests/fixtures/doppler_reference.json` (an independent range rate), and
//! `/v1/passes`' retune commands against a 0.1 s track and `/v1/ephemeris`.

use std::collections::BTreeMap;

use axum::http::StatusCode;
use serde_json::{Value, json};

use crate::common::*;

const ISS: &str = "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
                   2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";

/// Each link's `downlink_rx_hz` − f and `uplink_tx_hz` against the
/// reference's shift and uplink frequency from its own range rate: to 1e-6 of
/// the shift, or for a GEO barely moving along the line of sight, to the
/// shift of a 1e-9 km/s range rate.
#[tokio::test]
async fn link_tunings_match_an_independent_range_rate() {
    let reference = fixture_json("doppler_reference.json");
    let sets = reference["sets"].as_object().unwrap();
    let c = f(&reference["speed_of_light_km_s"]);
    // The cases by satellite and station: one request each, a link per frequency.
    let mut groups: BTreeMap<String, Vec<&Value>> = BTreeMap::new();
    for case in reference["cases"].as_array().unwrap() {
        groups.entry(format!("{} {}", case["norad_id"], case["observer"])).or_default().push(case);
    }
    let mut checked = 0;
    for cases in groups.values() {
        let set = &sets[&cases[0]["norad_id"].to_string()];
        let tle = format!("{}\n{}", set["line1"].as_str().unwrap(), set["line2"].as_str().unwrap());
        let mut frequencies: Vec<f64> = cases.iter().map(|case| f(&case["frequency_hz"])).collect();
        frequencies.sort_by(f64::total_cmp);
        frequencies.dedup();
        let links: Vec<Value> = frequencies
            .iter()
            .map(|&hz| json!({"name": format!("{hz}"), "downlink_hz": hz, "uplink_hz": hz}))
            .collect();
        let times: Vec<&Value> = cases.iter().map(|case| &case["time"]).collect();
        // The reference's range rates take UT1 = UTC and no polar motion.
        let body = json!({"tle": tle, "observer": cases[0]["observer"], "times": times, "links": links,
                          "earth_orientation": "none"});
        let reply = post("/v1/ephemeris", &body).await;
        assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
        let points = reply.json()["points"].as_array().unwrap().clone();
        for (case, point) in cases.iter().zip(&points) {
            let frequency = f(&case["frequency_hz"]);
            let tuning =
                point["links"].as_array().unwrap().iter().find(|l| l["name"] == format!("{frequency}")).unwrap();
            let shift = f(&case["doppler_shift_hz"]);
            let hz = 1e-6 * shift.abs() + frequency * 1e-9 / c + 1e-7;
            assert!((f(&tuning["downlink_rx_hz"]) - frequency - shift).abs() <= hz, "{case}: {tuning}");
            assert!((f(&tuning["uplink_tx_hz"]) - f(&case["uplink_frequency_hz"])).abs() <= hz, "{case}: {tuning}");
            checked += 1;
        }
    }
    assert_eq!(checked, 1_160);
}

fn moved(a: &Value, b: &Value) -> f64 {
    let up = match (a.get("uplink_tx_hz"), b.get("uplink_tx_hz")) {
        (Some(x), Some(y)) => (f(x) - f(y)).abs(),
        _ => 0.0,
    };
    (f(&a["downlink_rx_hz"]) - f(&b["downlink_rx_hz"])).abs().max(up)
}

/// Each pass's retune commands: one per link at AOS, then each the step
/// from the link's previous one (± 1e-3 Hz) on the end that moved; the track
/// at 0.1 s never drifts past the step from the last command; and each
/// command's values are `/v1/ephemeris`' at its time.
#[tokio::test]
async fn retune_commands_come_at_every_step_and_none_is_missing() {
    let step = 200.0;
    let links = json!([
        {"name": "u/v", "downlink_hz": 437.8e6, "uplink_hz": 145.99e6},
        {"name": "s", "downlink_hz": 2.4e9},
    ]);
    let observer = json!({"lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10});
    let body = json!({
        "tle": ISS, "observer": observer, "start": "2023-07-05T00:00:00Z", "duration_s": 86_400,
        "min_elevation_deg": 5, "links": links, "retune_hz": step, "track_step_s": 0.1,
    });
    let reply = post("/v1/passes", &body).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
    let passes = reply.json()["passes"].as_array().unwrap().clone();
    assert!(passes.len() >= 4, "{} passes", passes.len());
    let mut all = 0;
    for pass in &passes {
        let retune = pass["retune"].as_array().unwrap();
        let track = pass["track"].as_array().unwrap();
        for name in ["u/v", "s"] {
            let mine: Vec<&Value> = retune.iter().filter(|c| c["name"] == name).collect();
            assert_eq!(mine[0]["time"], pass["aos"], "{name}: the first command is at AOS");
            for pair in mine.windows(2) {
                let m = moved(pair[1], pair[0]);
                assert!((m - step).abs() <= 1e-3, "{name}: {} moved {m} Hz", pair[1]);
            }
            // The scan: every 0.1 s sample within the step of the last command.
            let time = |v: &Value| satrack::time::Instant::parse_rfc3339(v.as_str().unwrap()).unwrap();
            let mut last = 0;
            for sample in track {
                let t = time(&sample["time"]);
                while last + 1 < mine.len() && time(&mine[last + 1]["time"]) <= t {
                    last += 1;
                }
                let tuning = sample["links"].as_array().unwrap().iter().find(|l| l["name"] == name).unwrap();
                let drift = moved(tuning, mine[last]);
                assert!(drift <= step + 1e-3, "{name} at {t}: {drift} Hz from {}", mine[last]);
            }
        }
        // The values are the formulas' at the command's time.
        let times: Vec<&Value> = retune.iter().map(|c| &c["time"]).collect();
        let body = json!({"tle": ISS, "observer": observer, "times": times, "links": links});
        let reply = post("/v1/ephemeris", &body).await;
        assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
        for (command, point) in retune.iter().zip(reply.json()["points"].as_array().unwrap()) {
            let tuning = point["links"].as_array().unwrap().iter().find(|l| l["name"] == command["name"]).unwrap();
            assert!(moved(tuning, command) < 1e-6, "{command} against {tuning}");
        }
        all += retune.len();
    }
    // Six passes of up to 2 × 10 kHz / 200 Hz for u/v and 2 × 56 kHz / 200 Hz for S.
    assert!(all > 1_000, "{all} commands");
}

/// Links and retune steps that cannot be used are refused at their pointers.
#[tokio::test]
async fn bad_links_and_retune_steps_are_refused() {
    let observer = json!({"lat_deg": -30.0, "lon_deg": -51.0});
    let link = json!({"name": "a", "downlink_hz": 437e6});
    let many: Vec<Value> = (0..17).map(|k| json!({"name": format!("l{k}"), "downlink_hz": 437e6})).collect();
    for (extra, pointer) in [
        (json!({"links": [link], "frequency_hz": 437e6, "track_step_s": 10}), "/links"),
        (json!({"links": many, "track_step_s": 10}), "/links"),
        (json!({"links": [], "track_step_s": 10}), "/links"),
        (json!({"links": [link, link], "track_step_s": 10}), "/links/1/name"),
        (json!({"links": [{"name": " ", "downlink_hz": 1e6}], "track_step_s": 10}), "/links/0/name"),
        (json!({"links": [{"name": "a", "downlink_hz": 0}], "track_step_s": 10}), "/links/0/downlink_hz"),
        (
            json!({"links": [{"name": "a", "downlink_hz": 1e6, "uplink_hz": 2e12}], "track_step_s": 10}),
            "/links/0/uplink_hz",
        ),
        (json!({"links": [link]}), "/links"),
        (json!({"retune_hz": 100}), "/retune_hz"),
        (json!({"links": [link], "retune_hz": 0.5}), "/retune_hz"),
        (json!({"links": [link], "retune_hz": 100, "format": "csv"}), "/format"),
        (
            json!({"links": [{"name": "a", "downlink_hz": 2.4e9}], "retune_hz": 1, "duration_s": 1_209_600}),
            "/retune_hz",
        ),
    ] {
        let mut body = json!({"tle": ISS, "observer": observer, "start": "2023-07-05T00:00:00Z"});
        body.as_object_mut().unwrap().extend(extra.as_object().unwrap().clone());
        let problem = assert_problem(&post("/v1/passes", &body).await, StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(problem["errors"][0]["pointer"], pointer, "{extra}: {problem}");
    }
    let body = json!({"tle": ISS, "times": ["2023-07-05T00:00:00Z"], "links": [link]});
    let problem = assert_problem(&post("/v1/ephemeris", &body).await, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(problem["errors"][0]["pointer"], "/links", "{problem}");
    let body =
        json!({"tle": ISS, "observer": observer, "times": ["2023-07-05T00:00:00Z"], "links": [link], "format": "csv"});
    let problem = assert_problem(&post("/v1/ephemeris", &body).await, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(problem["errors"][0]["pointer"], "/format", "{problem}");
}
