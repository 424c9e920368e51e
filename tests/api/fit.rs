//! `/v1/fit`: a set's own states fit back to it, in TEME, GCRF and ITRF; the
//! fitted OMM gives the states again; bad input is a 422 naming it.

use axum::http::StatusCode;
use serde_json::{Value, json};

use crate::common::*;

const ISS: &str = "ISS (ZARYA)\n1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";
const EPOCH: &str = "2023-07-05T02:37:56.372736Z";

/// The ephemeris of `source` over a day from the epoch at 60 s, in `frames`.
async fn day_of_states(source: Value, frames: &[&str], orientation: &str) -> Value {
    let mut body = json!({
        "start": EPOCH, "stop": "2023-07-06T02:37:56.372736Z", "step_s": 60,
        "frames": frames, "earth_orientation": orientation,
    });
    body.as_object_mut().unwrap().extend(source.as_object().unwrap().clone());
    let reply = post("/v1/ephemeris", &body).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
    reply.json()
}

fn states(ephemeris: &Value, frame: &str) -> Vec<Value> {
    ephemeris["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            json!({"time": p["time"], "position_km": p[format!("position_{frame}_km")],
                   "velocity_km_s": p[format!("velocity_{frame}_km_s")]})
        })
        .collect()
}

/// The ISS's own SGP4 states over a day at 60 s, given in TEME, in GCRF and
/// in ITRF, fit back without a prior to within 1 m RMS at the set's epoch;
/// the fitted OMM, sent to /v1/ephemeris, gives those positions again
/// within 1 m; its TLE reads back (its columns round, some metres).
#[tokio::test]
async fn a_sets_own_states_fit_back_to_it_in_every_frame() {
    let truth = day_of_states(json!({"tle": ISS}), &["TEME", "ECEF", "GCRF"], "iers").await;
    let teme = states(&truth, "teme");
    for (frame, name) in [("TEME", "teme"), ("GCRF", "gcrf"), ("ITRF", "ecef")] {
        let body = json!({"states": states(&truth, name), "frame": frame, "epoch": EPOCH,
                          "name": "ISS (ZARYA)", "norad_id": 25544, "residuals": true});
        let reply = post("/v1/fit", &body).await;
        assert_eq!(reply.status, StatusCode::OK, "{frame}: {}", String::from_utf8_lossy(&reply.body));
        let fit = reply.json();
        let rms_m = f(&fit["rms_km"]) * 1e3;
        eprintln!("{frame}: RMS {rms_m:.4} m in {} iterations, RIC {}", fit["iterations"], fit["rms_ric_km"]);
        assert!(rms_m < 1.0, "{frame}: RMS {rms_m} m");
        assert_eq!(fit["converged"], true);
        assert_eq!(fit["residuals_km"].as_array().unwrap().len(), teme.len());
        assert_eq!(fit["covariance"]["parameters"].as_array().unwrap().len(), 7, "a day fits B* too");
        assert_eq!(fit["omm"]["NORAD_CAT_ID"], 25544);

        // The OMM back through the ephemeris: the same positions.
        let again = day_of_states(json!({"omm": fit["omm"]}), &["TEME"], "iers").await;
        let mut worst = 0.0f64;
        for (a, b) in again["points"].as_array().unwrap().iter().zip(&teme) {
            worst = worst.max(distance(vec3(&a["position_teme_km"]), vec3(&b["position_km"])));
        }
        assert!(worst < 1e-3, "{frame}: the OMM's ephemeris is {} m off", worst * 1e3);
        // The TLE reads back, within its columns' rounding.
        let tle = fit["tle"].as_str().unwrap();
        let from_tle = day_of_states(json!({"tle": tle}), &["TEME"], "iers").await;
        let worst_tle = from_tle["points"]
            .as_array()
            .unwrap()
            .iter()
            .zip(&teme)
            .map(|(a, b)| distance(vec3(&a["position_teme_km"]), vec3(&b["position_km"])))
            .fold(0.0, f64::max);
        eprintln!("{frame}: OMM within {:.4} m, TLE within {:.1} m", worst * 1e3, worst_tle * 1e3);
        assert!(worst_tle < 0.5, "{frame}: the TLE's ephemeris is {worst_tle} km off");
    }
}

/// Too few states, states out of order or twice at one time, a frame that
/// is not one, a prior with both sources, and a fit that cannot converge in
/// its iterations: each a 422 naming its field, never a 5xx.
#[tokio::test]
async fn bad_fits_are_422s_that_say_which() {
    let truth = day_of_states(json!({"tle": ISS}), &["TEME"], "iers").await;
    let all = states(&truth, "teme");
    let problem = |reply: &Reply| String::from_utf8_lossy(&reply.body).into_owned();
    let cases: Vec<(Value, &str)> = vec![
        (json!({"states": all[..2]}), "/states"),
        (json!({"states": [all[0], all[2], all[1]]}), "/states/2/time"),
        (json!({"states": [all[0], all[1], all[1], all[2]]}), "/states/2/time"),
        (json!({"states": all[..10], "prior": {"tle": ISS, "omm": {}}}), "/prior"),
        (json!({"states": all[..10], "prior": {"tle": "1 25544U nonsense"}}), "/prior/tle"),
        (json!({"states": all[..10], "max_iterations": 0}), "/max_iterations"),
        (json!({"states": all[..10], "epoch": "2070-01-01T00:00:00Z"}), "/epoch"),
        (json!({"states": [{"time": EPOCH, "position_km": [1.0, 2.0, 3.0]}, all[1], all[2]]}), "/states/0/position_km"),
        (
            json!({"states": [{"time": EPOCH, "position_km": [7e3, 0.0, 0.0, 1.0]}, all[1], all[2]]}),
            "/states/0/position_km",
        ),
        (json!({"states": [{"time": EPOCH, "position_km": [7e3, 0.0]}, all[1], all[2]]}), "/states/0/position_km"),
        (
            json!({"states": [{"time": EPOCH, "position_km": [7e3, 0.0, 0.0], "velocity_km_s": [0.0, 7.5, 0.0, 0.0]}, all[1], all[2]]}),
            "/states/0/velocity_km_s",
        ),
        (json!({"states": all, "max_iterations": 1}), "/max_iterations"),
    ];
    for (body, pointer) in cases {
        let reply = post("/v1/fit", &body).await;
        assert_eq!(reply.status, StatusCode::UNPROCESSABLE_ENTITY, "{pointer}: {}", problem(&reply));
        assert!(problem(&reply).contains(&format!("\"{pointer}\"")), "{pointer}: {}", problem(&reply));
    }
    let wrong_frame = post("/v1/fit", &json!({"states": all[..10], "frame": "TOD"})).await;
    assert_eq!(wrong_frame.status, StatusCode::UNPROCESSABLE_ENTITY, "{}", problem(&wrong_frame));
}

/// A day of the ISS's states as /v1/ephemeris writes them in a GCRF OEM,
/// fit from the OEM's text alone: within 1 m RMS, the answer in GCRF. An
/// OEM whose frame is not one, or is not the `frame` given, or whose states
/// repeat a time, and an OEM beside `states`, are 422s naming the field.
#[tokio::test]
async fn an_oem_fits_as_its_states_do() {
    let body = json!({"tle": ISS, "start": EPOCH, "stop": "2023-07-06T02:37:56.372736Z", "step_s": 60,
                      "frames": ["GCRF"], "format": "oem"});
    let reply = post("/v1/ephemeris", &body).await;
    assert_eq!(reply.status, StatusCode::OK);
    let oem = String::from_utf8(reply.body).unwrap();
    assert!(oem.contains("REF_FRAME = GCRF\n"), "{oem}");

    let reply = post("/v1/fit", &json!({"oem": oem, "epoch": EPOCH})).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
    let fit = reply.json();
    let rms_m = f(&fit["rms_km"]) * 1e3;
    eprintln!("OEM in GCRF: RMS {rms_m:.4} m in {} iterations", fit["iterations"]);
    assert!(rms_m < 1.0, "RMS {rms_m} m");
    assert_eq!(fit["frame"], "GCRF");
    assert_eq!(fit["converged"], true);

    let problem = |reply: &Reply| String::from_utf8_lossy(&reply.body).into_owned();
    let data_line = oem.lines().find(|line| line.starts_with("2023-07-05T03:")).unwrap();
    let cases = [
        (json!({"oem": oem.replace("REF_FRAME = GCRF", "REF_FRAME = TOD")}), "/oem", "REF_FRAME"),
        (json!({"oem": oem, "frame": "TEME"}), "/frame", "REF_FRAME is GCRF"),
        (json!({"oem": oem.replacen(data_line, &format!("{data_line}\n{data_line}"), 1)}), "/oem", "time"),
        (json!({"oem": oem, "states": []}), "", "exactly one"),
        (json!({"oem": "CCSDS_OEM_VERS = 2.0\n"}), "/oem", ""),
    ];
    for (body, pointer, says) in cases {
        let reply = post("/v1/fit", &body).await;
        assert_eq!(reply.status, StatusCode::UNPROCESSABLE_ENTITY, "{pointer}: {}", problem(&reply));
        let text = problem(&reply);
        assert!(text.contains(&format!("\"{pointer}\"")) && text.contains(says), "{pointer}: {text}");
    }
}

/// A day of the ISS's azimuths, elevations, range rates and received
/// frequencies (437.8 MHz) above 10° from two stations, as /v1/ephemeris
/// gives them, fitted from a prior 10 km along-track of the truth (its mean
/// anomaly moved): the fitted set's positions over the day are the truth's
/// within 1 m, each kind's RMS residual is nil, and the answer has no
/// position figures.
#[tokio::test]
async fn observations_from_two_stations_fit_back_to_the_orbit() {
    let stations = [(-30.0346, -51.2177, 10.0), (-22.6823, -44.9846, 570.0)];
    let mut observations = Vec::new();
    for (lat, lon, alt) in stations {
        let observer = json!({"lat_deg": lat, "lon_deg": lon, "alt_m": alt});
        let seen =
            day_of_states(json!({"tle": ISS, "observer": observer, "frequency_hz": 437.8e6}), &["TEME"], "iers").await;
        let samples: Vec<Value> = seen["points"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|p| f(&p["elevation_deg"]) > 10.0)
            .map(|p| {
                json!({"time": p["time"], "azimuth_deg": p["azimuth_deg"], "elevation_deg": p["elevation_deg"],
                       "range_rate_km_s": p["range_rate_km_s"], "frequency_hz": p["received_frequency_hz"]})
            })
            .collect();
        assert!(!samples.is_empty());
        observations.push(json!({"observer": observer, "samples": samples, "nominal_frequency_hz": 437.8e6}));
    }
    // The truth's elements, its mean anomaly 10 km on (a = 6,797 km).
    let prior = json!({
        "OBJECT_NAME": "ISS (ZARYA)", "OBJECT_ID": "1998-067A", "EPOCH": "2023-07-05T02:37:56.372736",
        "MEAN_MOTION": 15.49533251, "ECCENTRICITY": 0.0000584, "INCLINATION": 51.6388,
        "RA_OF_ASC_NODE": 239.6867, "ARG_OF_PERICENTER": 94.6274,
        "MEAN_ANOMALY": 310.4783 + (10.0f64 / 6_797.0).to_degrees(), "EPHEMERIS_TYPE": 0,
        "CLASSIFICATION_TYPE": "U", "NORAD_CAT_ID": 25544, "ELEMENT_SET_NO": 999, "REV_AT_EPOCH": 40457,
        "BSTAR": -0.002164, "MEAN_MOTION_DOT": -0.00120065, "MEAN_MOTION_DDOT": 0
    });
    let body = json!({"observations": observations, "prior": {"omm": prior}, "epoch": EPOCH, "fit_bstar": false});
    let reply = post("/v1/fit", &body).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
    let fit = reply.json();
    assert!(fit["rms_km"].is_null() && fit["residuals_km"].is_null());
    for kind in ["angle_deg", "range_rate_km_s", "frequency_hz"] {
        assert!(f(&fit["rms_by_kind"][kind]) < 1e-6, "{kind}: {}", fit["rms_by_kind"]);
    }
    let truth = day_of_states(json!({"tle": ISS}), &["TEME"], "iers").await;
    let again = day_of_states(json!({"omm": fit["omm"]}), &["TEME"], "iers").await;
    let worst = again["points"]
        .as_array()
        .unwrap()
        .iter()
        .zip(truth["points"].as_array().unwrap())
        .map(|(a, b)| distance(vec3(&a["position_teme_km"]), vec3(&b["position_teme_km"])))
        .fold(0.0, f64::max);
    eprintln!("observations: {} iterations, positions within {:.3} m over the day", fit["iterations"], worst * 1e3);
    assert!(worst < 1e-3, "{} m", worst * 1e3);

    // Observations without a prior, a frequency without its nominal, and
    // observations out of order: 422s naming them.
    let problem = |reply: &Reply| String::from_utf8_lossy(&reply.body).into_owned();
    let no_prior = post("/v1/fit", &json!({"observations": observations})).await;
    assert_eq!(no_prior.status, StatusCode::UNPROCESSABLE_ENTITY);
    assert!(problem(&no_prior).contains("\"/prior\""), "{}", problem(&no_prior));
    let mut without_nominal = observations.clone();
    without_nominal[1].as_object_mut().unwrap().remove("nominal_frequency_hz");
    let reply = post("/v1/fit", &json!({"observations": without_nominal, "prior": {"omm": prior}})).await;
    assert!(problem(&reply).contains("\"/observations/1/nominal_frequency_hz\""), "{}", problem(&reply));
    let mut swapped = observations.clone();
    swapped[0]["samples"].as_array_mut().unwrap().swap(3, 4);
    let reply = post("/v1/fit", &json!({"observations": swapped, "prior": {"omm": prior}})).await;
    assert!(problem(&reply).contains("\"/observations/0/samples/4/time\""), "{}", problem(&reply));
    let both = post("/v1/fit", &json!({"observations": observations, "states": [], "prior": {"omm": prior}})).await;
    assert_eq!(both.status, StatusCode::UNPROCESSABLE_ENTITY);
}

/// A truth that is not SGP4: Orekit's numerical propagation over a day (EGM96
/// 8×8, drag) of an ISS-like, a sun-synchronous and a GPS-like orbit
/// (tests/fixtures/fit/generate.py), fit by satrack from no prior, with B*:
/// its RMS is no worse than that of Orekit's own least-squares TLE fit of
/// the same states (FiniteDifferencePropagatorConverter), to the fixture's
/// rounding (1e-9 km).
#[tokio::test]
async fn a_numerical_truth_fits_as_well_as_orekits_own_fit() {
    let fixture = fixture_json("fit/orekit.json");
    for orbit in fixture["orbits"].as_array().unwrap() {
        let id = orbit["id"].as_str().unwrap();
        let body =
            json!({"states": orbit["samples"], "epoch": orbit["start"], "fit_bstar": true, "max_iterations": 50});
        let reply = post("/v1/fit", &body).await;
        assert_eq!(reply.status, StatusCode::OK, "{id}: {}", String::from_utf8_lossy(&reply.body));
        let fit = reply.json();
        let (ours, orekit) = (f(&fit["rms_km"]), f(&orbit["orekit_converter"]["rms_km"]));
        eprintln!(
            "{id}: satrack RMS {ours:.9} km in {} iterations; Orekit {orekit:.9} km in {} s (from one state: {} km)",
            fit["iterations"], orbit["orekit_converter"]["seconds"], orbit["orekit_single_state"]["rms_km"]
        );
        assert!(ours <= orekit + 1e-9, "{id}: satrack {ours} km, Orekit {orekit} km");
    }
}

/// A fit's work (its propagations times the Jacobians of its iterations) is
/// counted before it starts: past `--max-work` it is a 422 that says what
/// to give less of, and the count grows with `max_iterations`.
#[tokio::test]
async fn a_fit_past_the_work_bound_is_refused_before_it_starts() {
    let truth = day_of_states(json!({"tle": ISS}), &["TEME"], "iers").await;
    let all = states(&truth, "teme");
    let needs = |max_iterations: u32| {
        let body = json!({"states": all[..100], "max_iterations": max_iterations});
        async move {
            let app = satrack::api::app(&satrack::config::Config { max_work: 1, ..satrack::config::Config::default() });
            let reply = post_to(app, "/v1/fit", &body).await;
            assert_eq!(reply.status, StatusCode::UNPROCESSABLE_ENTITY);
            let message = reply.json()["errors"][0]["message"].as_str().unwrap().to_owned();
            assert!(message.contains("max_iterations"), "{message}");
            message
                .split("needs about ")
                .nth(1)
                .and_then(|rest| rest.split(' ').next())
                .unwrap()
                .parse::<u64>()
                .unwrap()
        }
    };
    let (ten, twenty) = (needs(10).await, needs(20).await);
    assert!(ten > 100 && twenty > ten, "{ten}, {twenty}");
}
