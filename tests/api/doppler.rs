//! Doppler against `tests/fixtures/doppler_reference.json`
//! (generate_doppler.py): python-sgp4 states, the range rate computed there in
//! the inertial frame with the script's own GMST and station code, and the four
//! quantities in exact rational arithmetic.

use axum::http::StatusCode;
use serde_json::{Value, json};

use satrack::doppler::Doppler;
use satrack::elements::parse_tle;
use satrack::ephemeris::point;
use satrack::frames::{Earth, EarthOrientation, Site};
use satrack::propagate::{Model, Propagator};
use satrack::time::Instant;

use crate::common::*;

/// The library's Doppler quantities, from its own propagation and range rate,
/// match the reference's to 1e-6 of the shift; where the satellite barely
/// moves along the line of sight (a GEO), to the shift of a 1e-9 km/s range
/// rate, the two SGP4 implementations' agreement on velocity.
#[test]
fn doppler_matches_an_independent_range_rate() {
    let reference = fixture_json("doppler_reference.json");
    assert_eq!(f(&reference["speed_of_light_km_s"]), satrack::constants::SPEED_OF_LIGHT_KM_S);
    let sets = reference["sets"].as_object().unwrap();
    let cases = reference["cases"].as_array().unwrap();
    let (mut worst_relative, mut relative_cases) = (0.0f64, 0);
    for case in cases {
        let set = &sets[&case["norad_id"].to_string()];
        let tle = format!("{}\n{}", set["line1"].as_str().unwrap(), set["line2"].as_str().unwrap());
        let set = parse_tle(&tle, true).unwrap();
        let propagator = Propagator::new(&set, Model::Sgp4).unwrap();
        let o = &case["observer"];
        let site = Site::new(Earth::Wgs84, f(&o["lat_deg"]), f(&o["lon_deg"]), f(&o["alt_m"]));
        let time = Instant::parse_rfc3339(case["time"].as_str().unwrap()).unwrap();
        let look = point(&mut propagator.sampler(), time, Earth::Wgs84, EarthOrientation::None, Some(&site))
            .unwrap()
            .look
            .unwrap();
        let frequency_hz = f(&case["frequency_hz"]);
        let d = Doppler::new(frequency_hz, look.range_rate_km_s);
        let expected_shift = f(&case["doppler_shift_hz"]);
        let floor_hz = frequency_hz * 1e-9 / satrack::constants::SPEED_OF_LIGHT_KM_S;
        let error = (d.shift_hz - expected_shift).abs();
        assert!(error <= 1e-6 * expected_shift.abs() + floor_hz, "{case}: shift {} Hz", d.shift_hz);
        if expected_shift.abs() * 1e-6 > floor_hz {
            worst_relative = worst_relative.max(error / expected_shift.abs());
            relative_cases += 1;
        }
        let hz = 1e-6 * expected_shift.abs() + floor_hz;
        assert!((d.received_frequency_hz - f(&case["received_frequency_hz"])).abs() <= hz + 1e-7, "{case}");
        assert!((d.uplink_frequency_hz - f(&case["uplink_frequency_hz"])).abs() <= hz + 1e-7, "{case}");
        assert!((d.factor - f(&case["doppler_factor"])).abs() <= hz / frequency_hz + 1e-16, "{case}");
    }
    // 5 satellites × 4 stations × 58 times; all but the GEO held to the relative bound (worst seen 5.4e-9).
    assert_eq!(cases.len(), 1_160);
    assert!(relative_cases >= 900, "{relative_cases} cases held to 1e-6 relative");
    assert!(worst_relative < 1e-6, "{worst_relative:e}");
}

const ISS: &str = "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
                   2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";

fn ephemeris_request(extra: Value) -> Value {
    let mut body = json!({
        "tle": ISS, "start": "2023-07-05T03:00:00Z", "stop": "2023-07-05T04:30:00Z", "step_s": 30,
        "observer": {"lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10},
    });
    body.as_object_mut().unwrap().extend(extra.as_object().unwrap().clone());
    body
}

/// With `frequency_hz` every point of `/v1/ephemeris` carries the four
/// quantities of its own range rate; approaching means heard higher, sent lower.
#[tokio::test]
async fn the_ephemeris_gives_each_point_its_doppler() {
    let frequency_hz = 437.025e6;
    let reply = post("/v1/ephemeris", &ephemeris_request(json!({"frequency_hz": frequency_hz}))).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
    let points = reply.json()["points"].as_array().unwrap().clone();
    assert_eq!(points.len(), 181);
    let (mut approaching, mut receding) = (0, 0);
    for p in &points {
        let rate = f(&p["range_rate_km_s"]);
        let d = Doppler::new(frequency_hz, rate);
        // serde_json reads floats to within an ulp or so.
        let close = |field: &str, value: f64| (f(&p[field]) - value).abs() <= 1e-14 * value.abs();
        assert!(close("doppler_factor", d.factor) && close("doppler_shift_hz", d.shift_hz), "{p}");
        assert!(close("received_frequency_hz", d.received_frequency_hz), "{p}");
        assert!(close("uplink_frequency_hz", d.uplink_frequency_hz), "{p}");
        let shift = f(&p["doppler_shift_hz"]);
        assert!((shift - (-frequency_hz * rate / 299_792.458)).abs() <= 1e-9 * shift.abs().max(1.0), "{p}");
        if rate < 0.0 {
            assert!(f(&p["received_frequency_hz"]) > frequency_hz && f(&p["uplink_frequency_hz"]) < frequency_hz);
            approaching += 1;
        } else if rate > 0.0 {
            assert!(f(&p["received_frequency_hz"]) < frequency_hz && f(&p["uplink_frequency_hz"]) > frequency_hz);
            receding += 1;
        }
    }
    assert!(approaching > 10 && receding > 10, "{approaching} approaching, {receding} receding");
    // Without a frequency, no Doppler fields.
    let plain = post("/v1/ephemeris", &ephemeris_request(json!({}))).await.json();
    assert!(plain["points"][0].get("doppler_shift_hz").is_none() && plain["points"][0].get("doppler_factor").is_none());
}

/// A frequency that is not positive, past 1 THz, or without an observer to see
/// the shift from, is a 422 at `/frequency_hz` that says what is wrong.
#[tokio::test]
async fn a_bad_frequency_is_a_422() {
    for (frequency, says) in [(json!(0), "positive"), (json!(-145.8e6), "positive"), (json!(2e12), "at most")] {
        let reply = post("/v1/ephemeris", &ephemeris_request(json!({"frequency_hz": frequency}))).await;
        let problem = assert_problem(&reply, StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(problem["errors"][0]["pointer"], "/frequency_hz", "{problem}");
        assert!(problem["errors"][0]["message"].as_str().unwrap().contains(says), "{problem}");
    }
    let mut body = ephemeris_request(json!({"frequency_hz": 145.8e6}));
    body.as_object_mut().unwrap().remove("observer");
    let problem = assert_problem(&post("/v1/ephemeris", &body).await, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(problem["errors"][0]["pointer"], "/frequency_hz", "{problem}");
    assert!(problem["errors"][0]["message"].as_str().unwrap().contains("observer"), "{problem}");
}
