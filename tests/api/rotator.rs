//! Rotator commands on `/v1/passes` tracks, checked against the satellite's
//! own look angles in each answer with geometry written out here: the
//! catalog's passes over three stations (one polar) for five rotators.

use axum::http::StatusCode;
use serde_json::{Value, json};

use crate::common::*;

/// Three places: Porto Alegre, Tokyo and Svalbard (polar).
const PLACES: [(&str, f64, f64); 3] = [("poa", -30.0346, -51.2177), ("tyo", 35.68, 139.69), ("svb", 78.23, 15.39)];

/// The five rotators: three az-el mounts with different stops, and two flip
/// mounts, one of them without rates or park.
fn rotators() -> [(&'static str, Value); 5] {
    [
        ("360", json!({"azimuth_range_deg": [0, 360], "max_rate_deg_s": [4, 3], "park": [180, 90]})),
        ("pm180", json!({"azimuth_range_deg": [-180, 180], "max_rate_deg_s": [6, 6], "park": [0, 45]})),
        ("450", json!({"azimuth_range_deg": [0, 450], "max_rate_deg_s": [2, 2], "park": [400, 0]})),
        ("flip", json!({"azimuth_range_deg": [0, 360], "elevation_range_deg": [0, 180], "max_rate_deg_s": [5, 5]})),
        ("flip-free", json!({"azimuth_range_deg": [-180, 180], "elevation_range_deg": [0, 180], "tolerance_deg": 5})),
    ]
}

/// Every 400th LEO of the catalog (mean motion above 11 rev/day).
fn sample_of_the_catalog() -> Vec<String> {
    let text = fixture_text("catalog/active-2023-07-04.txt");
    let lines: Vec<&str> = text.lines().collect();
    let leo: Vec<String> = lines
        .chunks(3)
        .filter(|c| c.len() == 3 && c[2][52..63].trim().parse::<f64>().unwrap() > 11.0)
        .map(|c| format!("{}\n{}", c[1], c[2]))
        .collect();
    leo.into_iter().step_by(400).collect()
}

/// The unit vector (east, north, up) at azimuth `az`, elevation `el`, degrees.
fn unit(az: f64, el: f64) -> [f64; 3] {
    let (a, e) = (az.to_radians(), el.to_radians());
    [e.cos() * a.sin(), e.cos() * a.cos(), e.sin()]
}

/// The angle between two directions, degrees (atan2 of the cross and dot products).
fn angle(a: [f64; 3], b: [f64; 3]) -> f64 {
    let cross = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    let sine = (cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2]).sqrt();
    sine.atan2(a[0] * b[0] + a[1] * b[1] + a[2] * b[2]).to_degrees()
}

/// The signed shorter turn from `a` to `b`, degrees in [−180, 180).
fn turn(a: f64, b: f64) -> f64 {
    (b - a + 180.0).rem_euclid(360.0) - 180.0
}

fn pair(value: &Value) -> [f64; 2] {
    [f(&value[0]), f(&value[1])]
}

/// One pass's samples: (time s from AOS, az, el, command az, command el, error).
fn samples(pass: &Value) -> Vec<[f64; 6]> {
    let track = pass["track"].as_array().unwrap();
    let t0 = satrack::time::Instant::parse_rfc3339(track[0]["time"].as_str().unwrap()).unwrap();
    track
        .iter()
        .map(|s| {
            let t = satrack::time::Instant::parse_rfc3339(s["time"].as_str().unwrap()).unwrap();
            [
                t.seconds_since(t0),
                f(&s["azimuth_deg"]),
                f(&s["elevation_deg"]),
                f(&s["rotator_azimuth_deg"]),
                f(&s["rotator_elevation_deg"]),
                f(&s["pointing_error_deg"]),
            ]
        })
        .collect()
}

/// Whether the azimuths `unwrapped` + `shift` + some multiple of 360° lie inside `range`.
fn some_wrap_fits(unwrapped: &[f64], shift: f64, range: [f64; 2]) -> bool {
    (-3..=3).any(|n| unwrapped.iter().all(|u| (range[0]..=range[1]).contains(&(u + shift + 360.0 * n as f64))))
}

/// Counts of what the passes exercised.
#[derive(Debug, Default)]
struct Seen {
    normal: usize,
    flip: usize,
    overhead: usize,
    crossing: usize,
    lagging: usize,
    /// Overhead passes whose largest error is over 90° − the highest
    /// elevation + 1° because no held azimuth does better.
    beyond_the_bound: usize,
    /// By how much, at most, degrees.
    most_beyond: f64,
}

/// The largest pointing error over a pass's samples of an azimuth held at
/// `held`: the angle between each direction and the vertical plane through
/// `held` (both its halves, as a flip mount's elevation runs to 180°),
/// asin(cos e |sin(A − held)|).
fn largest_error_held_at(s: &[[f64; 6]], held: f64) -> f64 {
    s.iter()
        .map(|x| (x[2].to_radians().cos() * (x[1] - held).to_radians().sin().abs()).min(1.0).asin().to_degrees())
        .fold(0.0, f64::max)
}

/// The least largest error of any held azimuth: a scan at 0.1°, then a
/// golden-section search of the best cell's neighbours to 1e-9°.
fn best_held_error(s: &[[f64; 6]]) -> f64 {
    let (mut best, mut at) = (f64::INFINITY, 0.0);
    for k in 0..3_600 {
        let held = k as f64 * 0.1;
        let error = largest_error_held_at(s, held);
        if error < best {
            (best, at) = (error, held);
        }
    }
    let (mut a, mut b) = (at - 0.1, at + 0.1);
    let ratio = (5f64.sqrt() - 1.0) / 2.0;
    while b - a > 1e-9 {
        let (c, d) = (b - ratio * (b - a), a + ratio * (b - a));
        if largest_error_held_at(s, c) < largest_error_held_at(s, d) {
            b = d;
        } else {
            a = c;
        }
    }
    best.min(largest_error_held_at(s, (a + b) / 2.0))
}

/// Checks one pass's commands for a rotator `rotator`, starting from
/// `from` (park or the previous pass's last command).
fn check_pass(pass: &Value, rotator: &Value, from: Option<[f64; 2]>, seen: &mut Seen) -> [f64; 2] {
    let summary = &pass["rotator"];
    let s = samples(pass);
    let az_range = pair(&rotator["azimuth_range_deg"]);
    let el_range = rotator.get("elevation_range_deg").map_or([0.0, 90.0], pair);
    let flips = el_range[1] == 180.0;
    let highest = f(&pass["max_elevation_deg"]);
    let mode = summary["mode"].as_str().unwrap();
    let crosses = summary["crosses_stop"].as_bool().unwrap();
    let context = format!("{} {}: {mode}", pass["station_id"], pass["aos"]);
    // No command leaves its ranges.
    for x in &s {
        assert!((az_range[0]..=az_range[1]).contains(&x[3]), "{context}: azimuth {} outside {az_range:?}", x[3]);
        assert!((el_range[0]..=el_range[1]).contains(&x[4]), "{context}: elevation {} outside {el_range:?}", x[4]);
        let error = angle(unit(x[1], x[2]), unit(x[3], x[4]));
        assert!((error - x[5]).abs() < 1e-9, "{context}: pointing error {} against {error}", x[5]);
    }
    let largest_error = s.iter().map(|x| x[5]).fold(0.0, f64::max);
    let mut unwrapped = vec![s[0][1]];
    for k in 1..s.len() {
        unwrapped.push(unwrapped[k - 1] + turn(s[k - 1][1], s[k][1]));
    }
    match mode {
        "overhead" => {
            seen.overhead += 1;
            assert!(flips && highest >= 75.0, "{context}: overhead on a mount that cannot flip, or a low pass");
            let held = s[0][3];
            // The held azimuth is the best there is: no azimuth held through
            // the pass (a search written here) has a smaller largest error.
            let best = best_held_error(&s);
            assert!(largest_error <= best + 1e-6, "{context}: largest error {largest_error}, where {best} can be had");
            // At most 90° − the highest elevation + 1°, unless no held azimuth
            // is within that: then the best one's, above.
            let bound = 90.0 - highest + 1.0;
            if largest_error > bound {
                assert!(best > bound, "{context}: largest error {largest_error} over {bound}, where {best} can be had");
                println!("{context}: largest error {largest_error} over {bound}; no held azimuth is under {best}");
                seen.beyond_the_bound += 1;
                seen.most_beyond = seen.most_beyond.max(largest_error - bound);
            }
            // What goes past that bound is the sky's turn about the zenith
            // while the pass lasts (ω sin φ t: the path's two ends are that far
            // from a vertical plane's, 2.45° for a 20-min pass over Svalbard),
            // half of it at most, taken here at its largest, ω t / 2.
            let turn_deg = 360.0 / 86_164.090_5 * s[s.len() - 1][0] / 2.0;
            let most_error = bound + turn_deg;
            for x in &s {
                assert_eq!(x[3], held, "{context}: the azimuth moved");
                let (e, a) = (x[2].to_radians(), (x[1] - held).to_radians());
                let mut theta = e.sin().atan2(e.cos() * a.cos()).to_degrees();
                if theta < -90.0 {
                    theta += 360.0;
                }
                let theta = theta.clamp(0.0, 180.0);
                assert!((x[4] - theta).abs() < 1e-9, "{context}: elevation {} against the projection {theta}", x[4]);
                assert!(x[5] <= most_error, "{context}: error {} over a {highest}° pass, beyond {most_error}", x[5]);
            }
            // Between samples the command moves no more than the satellite
            // allows: two directions d apart, at most δ from the plane, are
            // at most 2 asin(sin(d/2) / cos δ) apart along it.
            let widest = s.iter().map(|x| x[5]).fold(0.0, f64::max).to_radians();
            for w in s.windows(2) {
                let moved = angle(unit(w[0][1], w[0][2]), unit(w[1][1], w[1][2])).to_radians();
                let most = 2.0 * ((moved / 2.0).sin() / widest.cos()).min(1.0).asin();
                assert!(
                    (w[1][4] - w[0][4]).abs() <= most.to_degrees() + 1e-9,
                    "{context}: a jump of the elevation, {:?} to {:?}",
                    w[0],
                    w[1]
                );
            }
        }
        "normal" | "flip" => {
            let flipped = mode == "flip";
            let shift = if flipped { 180.0 } else { 0.0 };
            if flipped {
                seen.flip += 1;
                assert!(flips && !some_wrap_fits(&unwrapped, 0.0, az_range), "{context}: a flip where normal fits");
            } else {
                seen.normal += 1;
            }
            assert!(!(flips && highest >= 75.0), "{context}: a high pass on a flip mount not overhead");
            for x in &s {
                if x[2] >= 0.0 {
                    let error = angle(unit(x[1], x[2]), unit(x[3], x[4]));
                    assert!(error < 1e-9, "{context}: the command is {error}° off the satellite");
                }
            }
            let jumps: Vec<f64> =
                s.windows(2).map(|w| (w[1][3] - w[0][3]) - turn(w[0][1], w[1][1])).filter(|d| d.abs() > 1e-9).collect();
            if crosses {
                seen.crossing += 1;
                assert!(!flipped);
                assert!(!some_wrap_fits(&unwrapped, 0.0, az_range), "{context}: crossed a stop it could avoid");
                assert!(
                    !(flips && some_wrap_fits(&unwrapped, 180.0, az_range)),
                    "{context}: crossed where a flip fits"
                );
                assert_eq!(jumps.len(), 1, "{context}: {jumps:?}");
                assert!((jumps[0].abs() - 360.0).abs() < 1e-9, "{context}: {jumps:?}");
                assert!(!summary["feasible"].as_bool().unwrap());
            } else {
                // Continuous: each step turns as the satellite does.
                assert!(jumps.is_empty(), "{context}: jumps {jumps:?}");
                // The wrap is the one nearest where the rotator starts, or the least.
                let wrap = f(&summary["wrap_deg"]);
                assert!((s[0][3] - (s[0][1] + shift + wrap)).abs() < 1e-9, "{context}: wrap {wrap}");
                let fitting: Vec<f64> = (-3..=3)
                    .map(|n| 360.0 * n as f64)
                    .filter(|w| unwrapped.iter().all(|u| (az_range[0]..=az_range[1]).contains(&(u + shift + w))))
                    .collect();
                let key = |w: f64| match from {
                    Some([az, el]) => (s[0][1] + shift + w - az).abs().max((s[0][4] - el).abs()),
                    None => w.abs(),
                };
                let best = fitting.iter().map(|&w| key(w)).fold(f64::INFINITY, f64::min);
                assert!((key(wrap) - best).abs() < 1e-9, "{context}: wrap {wrap} of {fitting:?}");
            }
        }
        other => panic!("{context}: mode {other}"),
    }
    // The slew from where the rotator starts, at the slower axis' rate; none
    // without rates.
    let rates = rotator.get("max_rate_deg_s").map(pair);
    let slew = match (from, rates) {
        (Some([az, el]), Some(rates)) => ((s[0][3] - az).abs() / rates[0]).max((s[0][4] - el).abs() / rates[1]),
        _ => 0.0,
    };
    assert!((f(&summary["slew_s"]) - slew).abs() < 1e-9, "{context}: slew {} against {slew}", summary["slew_s"]);
    let aos = satrack::time::Instant::parse_rfc3339(pass["aos"].as_str().unwrap()).unwrap();
    let slew_start = satrack::time::Instant::parse_rfc3339(summary["slew_start"].as_str().unwrap()).unwrap();
    assert!((aos.seconds_since(slew_start) - slew).abs() < 1e-6, "{context}: slew from {slew_start}");
    // The lag of a rotator simulated here: from the AOS command, each axis
    // toward the command at its rate; without rates, the pointing error.
    assert!((f(&summary["max_pointing_error_deg"]) - largest_error).abs() < 1e-9, "{context}");
    let mut at = [s[0][3], s[0][4]];
    let mut lag = angle(unit(s[0][1], s[0][2]), unit(at[0], at[1]));
    for w in s.windows(2) {
        let dt = w[1][0] - w[0][0];
        for axis in [0, 1] {
            let want = w[1][3 + axis] - at[axis];
            // Without rates the rotator is where it is told.
            at[axis] += rates.map_or(want, |rates| want.clamp(-rates[axis] * dt, rates[axis] * dt));
        }
        lag = lag.max(angle(unit(w[1][1], w[1][2]), unit(at[0], at[1])));
    }
    if rates.is_none() {
        assert!((lag - largest_error).abs() < 1e-9, "{context}: lag {lag} without rates");
    }
    assert!((f(&summary["max_lag_deg"]) - lag).abs() < 1e-9, "{context}: lag {} against {lag}", summary["max_lag_deg"]);
    let tolerance = rotator.get("tolerance_deg").map_or(2.0, f);
    assert_eq!(summary["feasible"].as_bool().unwrap(), lag <= tolerance && !crosses, "{context}");
    if lag > tolerance {
        seen.lagging += 1;
    }
    let last = &s[s.len() - 1];
    [last[3], last[4]]
}

/// On a sample of the catalog's LEOs over two days, each of the fifteen
/// station-rotator pairs: the commands stay in their ranges and follow the
/// satellite exactly (normal, flip), or hold the azimuth with the projected
/// elevation (overhead); stops are crossed only where no mode avoids them;
/// the wraps, slews and lags are what the geometry here gives.
#[ignore = "a sweep of the catalog's passes, 8 CPU-s: .ci/run runs it"]
#[tokio::test]
async fn rotator_commands_follow_the_catalogs_passes_within_their_stops() {
    let mut observers = Vec::new();
    let mut rotator_of = std::collections::HashMap::new();
    for (place, lat, lon) in PLACES {
        for (name, rotator) in rotators() {
            let id = format!("{place}-{name}");
            observers.push(json!({"id": id, "lat_deg": lat, "lon_deg": lon, "alt_m": 0, "rotator": rotator}));
            rotator_of.insert(id, rotator);
        }
    }
    let sets = sample_of_the_catalog();
    assert!(sets.len() >= 10, "{} sets", sets.len());
    let mut seen = Seen::default();
    let mut passes_checked = 0;
    for tle in &sets {
        let body = json!({
            "tle": tle, "observers": observers, "start": "2023-07-05T00:00:00Z", "duration_s": 2 * 86_400,
            "min_elevation_deg": 0, "track_step_s": 5,
        });
        let reply = post("/v1/passes", &body).await;
        assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
        let mut from: std::collections::HashMap<String, Option<[f64; 2]>> =
            rotator_of.iter().map(|(id, r)| (id.clone(), r.get("park").map(pair))).collect();
        for pass in reply.json()["passes"].as_array().unwrap() {
            let id = pass["station_id"].as_str().unwrap().to_owned();
            let last = check_pass(pass, &rotator_of[&id], from[&id], &mut seen);
            from.insert(id, Some(last));
            passes_checked += 1;
        }
    }
    // Every mode, a crossed stop and a lag past the tolerance were met.
    println!("{passes_checked} passes: {seen:?}");
    assert!(passes_checked > 1_000, "{passes_checked} passes");
    assert!(seen.normal > 0 && seen.flip > 0 && seen.overhead > 0 && seen.crossing > 0 && seen.lagging > 0, "{seen:?}");
}

/// A rotator's bad fields are refused at their pointers, and a rotator is
/// refused where no track comes to command.
#[tokio::test]
async fn bad_rotators_and_rotators_without_tracks_are_refused() {
    let iss = "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
               2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";
    let observer = |rotator: Value| json!({"lat_deg": -30.0, "lon_deg": -51.0, "rotator": rotator});
    for (rotator, field) in [
        (json!({"azimuth_range_deg": [0, 300]}), "azimuth_range_deg"),
        (json!({"azimuth_range_deg": [-600, 0]}), "azimuth_range_deg"),
        (json!({"elevation_range_deg": [0, 100]}), "elevation_range_deg"),
        (json!({"max_rate_deg_s": [0, 5]}), "max_rate_deg_s"),
        (json!({"park": [400, 0]}), "park"),
        (json!({"park": [0, 120]}), "park"),
        (json!({"park": [0, 45, 0]}), "park"),
        (json!({"azimuth_range_deg": [0, 360, 450]}), "azimuth_range_deg"),
        (json!({"elevation_range_deg": [0]}), "elevation_range_deg"),
        (json!({"max_rate_deg_s": [5, 5, 5]}), "max_rate_deg_s"),
        (json!({"tolerance_deg": 0}), "tolerance_deg"),
        (json!({"overhead_above_deg": 95}), "overhead_above_deg"),
    ] {
        let body = json!({"tle": iss, "observer": observer(rotator.clone()), "track_step_s": 10});
        let problem = assert_problem(&post("/v1/passes", &body).await, StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(problem["errors"][0]["pointer"], format!("/observer/rotator/{field}"), "{rotator}: {problem}");
    }
    let body = json!({"tle": iss, "observer": observer(json!({"azimuth_range_deg": [0, 450], "extra": 1})), "track_step_s": 10});
    assert_problem(&post("/v1/passes", &body).await, StatusCode::UNPROCESSABLE_ENTITY);
    let good = json!({"azimuth_range_deg": [0, 450]});
    let body = json!({"tle": iss, "observer": observer(good.clone())});
    let problem = assert_problem(&post("/v1/passes", &body).await, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(problem["errors"][0]["pointer"], "/observer/rotator", "{problem}");
    let body = json!({
        "tle": iss, "start": "2023-07-05T00:00:00Z",
        "observers": [{"id": "a", "lat_deg": 0, "lon_deg": 0}, {"id": "b", "lat_deg": 0, "lon_deg": 0, "rotator": good}],
    });
    let problem = assert_problem(&post("/v1/catalog-passes", &body).await, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(problem["errors"][0]["pointer"], "/observers/1/rotator", "{problem}");
    let body = json!({"tle": iss, "time": "2023-07-05T00:00:00Z", "observer": observer(good)});
    let problem = assert_problem(&post("/v1/positions", &body).await, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(problem["errors"][0]["pointer"], "/observer/rotator", "{problem}");
}
