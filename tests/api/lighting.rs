//! Light and shadow over HTTP: the ground track split by illumination, the
//! ephemeris' lighting fields and the eclipse search, each checked against a
//! shadow test written out here (the satellite's view of the Sun's and the
//! Earth's discs) with the exact Sun of `satrack::light::sky::sun`.

use std::collections::HashMap;

use axum::http::StatusCode;
use serde_json::{Value, json};

use satrack::elements::parse_tle;
use satrack::frames::Vector;
use satrack::propagate::{Model, Propagator};
use satrack::time::Instant;

use crate::common::{assert_problem, f, post};

pub const ISS: &str = "ISS (ZARYA)\n1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";

/// How a satellite at `r` (TEME, km) is lit with the Sun at `sun`: from the
/// satellite the Sun is a disc of angular radius a, the Earth one of radius
/// b, centres c apart; "sunlit" when they do not overlap, "umbra" when the
/// Earth's covers the Sun's, "penumbra" between. The Earth is the WGS84
/// ellipsoid (the service's default shadow), b its limb toward the Sun.
pub fn state(r: Vector, sun: Vector) -> &'static str {
    let to_sun = sun - r;
    let a = (695_700.0 / to_sun.norm()).asin();
    let b = limb(r, sun);
    let c = (-r).angle(&to_sun);
    if c >= a + b {
        "sunlit"
    } else if c <= b - a {
        "umbra"
    } else {
        "penumbra"
    }
}

/// The WGS84 ellipsoid's angular radius seen from `r` toward `sun`: the
/// widest angle β from the direction of the Earth's centre, turned toward the
/// Sun in the plane of the three, at which the line from `r` still meets the
/// ellipsoid (its quadratic's discriminant ≥ 0), by bisection.
fn limb(r: Vector, sun: Vector) -> f64 {
    let (a, b) = (6378.137, 6378.137 * (1.0 - 1.0 / 298.257_223_563));
    let down = -r.normalize();
    let across = (sun - down * sun.dot(&down)).normalize();
    let meets = |beta: f64| {
        let d = down * beta.cos() + across * beta.sin();
        // (x² + y²)/a² + z²/b² = 1 along r + t d.
        let q = |u: Vector, v: Vector| (u.x * v.x + u.y * v.y) / (a * a) + u.z * v.z / (b * b);
        let (qa, qb, qc) = (q(d, d), q(r, d), q(r, r) - 1.0);
        qb * qb - qa * qc >= 0.0 && qb < 0.0
    };
    let (mut inside, mut outside) = (0.0, std::f64::consts::FRAC_PI_2);
    for _ in 0..60 {
        let middle = 0.5 * (inside + outside);
        if meets(middle) { inside = middle } else { outside = middle }
    }
    0.5 * (inside + outside)
}

fn position(propagator: &Propagator, time: Instant) -> Vector {
    propagator.at(time).unwrap().position_km
}

fn key(p: &Value) -> (u64, u64) {
    (f(&p[0]).to_bits(), f(&p[1]).to_bits())
}

#[tokio::test]
async fn the_iss_track_split_by_illumination_over_a_day() {
    let start = "2023-07-05T00:00:00Z";
    let body = json!({"tle": ISS, "start": start, "duration_s": 86400, "step_s": 10, "points": true,
                      "split_by_illumination": true});
    let reply = post("/v1/ground-track", &body).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
    let collection = reply.json();
    let features = collection["features"].as_array().unwrap();
    let (lines, points): (Vec<&Value>, Vec<&Value>) =
        features.iter().partition(|x| x["geometry"]["type"] == "MultiLineString");
    let names: Vec<&str> = lines.iter().map(|x| x["properties"]["illumination"].as_str().unwrap()).collect();
    assert_eq!(names, ["sunlit", "penumbra", "umbra"]);
    assert_eq!(points.len(), 8641);
    // Each state's sample count, and all of them, add up to the samples.
    let counted: u64 = lines.iter().map(|x| x["properties"]["samples"].as_u64().unwrap()).sum();
    assert_eq!(counted, 8641);

    // Every sample, independently: its time from its Point, its state from
    // the shadow test above.
    let propagator = Propagator::new(&parse_tle(ISS, true).unwrap(), Model::Sgp4).unwrap();
    let mut index: HashMap<(u64, u64), usize> = HashMap::new();
    let mut states = Vec::new();
    for (i, point) in points.iter().enumerate() {
        let time = Instant::parse_rfc3339(point["properties"]["time"].as_str().unwrap()).unwrap();
        let expected = state(position(&propagator, time), satrack::light::sky::sun(time).position_teme_km);
        assert_eq!(point["properties"]["illumination"], expected, "sample {i}");
        index.insert(key(&point["geometry"]["coordinates"]), i);
        states.push(expected);
    }
    for (line, name) in lines.iter().zip(&names) {
        assert_eq!(
            line["properties"]["samples"].as_u64().unwrap() as usize,
            states.iter().filter(|s| *s == name).count(),
            "{name}"
        );
        let mut vertices = 0;
        for part in line["geometry"]["coordinates"].as_array().unwrap() {
            let part = part.as_array().unwrap();
            assert!(part.len() >= 2, "{name}: a part of one position");
            for p in part {
                if f(&p[0]).abs() == 180.0 {
                    continue; // a crossing point of the antimeridian
                }
                let i = *index.get(&key(p)).unwrap_or_else(|| panic!("{name}: {p} is no sample"));
                // A sample of this state, or the first of the next, where the
                // line changes state.
                let shared = i > 0 && states[i - 1] == *name && states[i] != *name;
                assert!(states[i] == *name || shared, "{name}: sample {i} is {}", states[i]);
                vertices += 1;
            }
        }
        assert!(vertices > 0, "{name}");
    }
    // The shadow is a continuous band: one sample per eclipse at least, and at
    // 10 s the ISS's penumbra (about 8 s) is met on most passes through it.
    let changes = states.windows(2).filter(|w| w[0] != w[1]).count();
    assert!(changes >= 30, "only {changes} changes of state in a day");
}

#[tokio::test]
async fn without_the_split_the_track_is_one_feature_as_before() {
    let body = json!({"tle": ISS, "start": "2023-07-05T00:00:00Z", "duration_s": 5400, "step_s": 60});
    let collection = post("/v1/ground-track", &body).await.json();
    let features = collection["features"].as_array().unwrap();
    assert_eq!(features.len(), 1);
    assert!(features[0]["properties"].get("illumination").is_none());
    let problem = assert_problem(
        &post("/v1/ground-track", &json!({"tle": ISS, "split_by_ilumination": true})).await,
        StatusCode::UNPROCESSABLE_ENTITY,
    );
    assert_eq!(problem["errors"][0]["pointer"], "/split_by_ilumination");
    assert!(problem["errors"][0]["message"].as_str().unwrap().contains("did you mean \"split_by_illumination\"?"));
}

const INTELSAT_901: &str = "INTELSAT 901\n1 26824U 01024A   23184.62650263 -.00000195  00000+0  00000+0 0  9991\n2 26824   0.0344 277.1105 0001318 192.7429   9.5756  1.00269622 80766";

fn instant(value: &Value) -> Instant {
    Instant::parse_rfc3339(value.as_str().unwrap_or_else(|| panic!("not a time: {value}"))).unwrap()
}

fn later(time: Instant, seconds: f64) -> Instant {
    time.checked_add_seconds(seconds).unwrap()
}

async fn eclipses(body: Value) -> Vec<Value> {
    let reply = post("/v1/eclipses", &body).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
    reply.json()["eclipses"].as_array().unwrap().clone()
}

#[tokio::test]
async fn a_window_starting_in_the_umbra_reports_the_eclipse_without_its_entries() {
    let propagator = Propagator::new(&parse_tle(ISS, true).unwrap(), Model::Sgp4).unwrap();
    let lit = |t: Instant| state(position(&propagator, t), satrack::light::sky::sun(t).position_teme_km);
    let from = Instant::parse_rfc3339("2023-07-05T00:00:00Z").unwrap();
    let umbra = (0..600).map(|k| later(from, 10.0 * f64::from(k))).find(|&t| lit(t) == "umbra").unwrap();
    let start = later(umbra, 60.0);
    assert_eq!(lit(start), "umbra");
    let found = eclipses(json!({"tle": ISS, "start": start.to_string(), "duration_s": 9000})).await;
    assert!(found.len() >= 2, "{found:?}");
    let first = &found[0];
    assert!(first["penumbra_entry"].is_null() && first["umbra_entry"].is_null(), "{first}");
    assert!(first["umbra_duration_s"].is_null() && first["penumbra_duration_s"].is_null(), "{first}");
    // Each event where the independent test changes its answer, to 0.05 s.
    let around = |event: &Value, before: &str, after: &str| {
        let t = instant(event);
        assert_eq!((lit(later(t, -0.05)), lit(later(t, 0.05))), (before, after), "{event}");
    };
    around(&first["umbra_exit"], "umbra", "penumbra");
    around(&first["penumbra_exit"], "penumbra", "sunlit");
    // The next one is whole.
    let next = &found[1];
    around(&next["penumbra_entry"], "sunlit", "penumbra");
    around(&next["umbra_entry"], "penumbra", "umbra");
    around(&next["umbra_exit"], "umbra", "penumbra");
    around(&next["penumbra_exit"], "penumbra", "sunlit");
    let span = |from: &str, to: &str| instant(&next[to]).seconds_since(instant(&next[from]));
    assert!((f(&next["penumbra_duration_s"]) - span("penumbra_entry", "penumbra_exit")).abs() < 1e-3);
    assert!((f(&next["umbra_duration_s"]) - span("umbra_entry", "umbra_exit")).abs() < 1e-3);
    // The ISS's umbra lasts about half an hour; the penumbra adds seconds each side.
    let (umbra_s, penumbra_s) = (f(&next["umbra_duration_s"]), f(&next["penumbra_duration_s"]));
    assert!((1_500.0..2_400.0).contains(&umbra_s) && (5.0..30.0).contains(&(penumbra_s - umbra_s)), "{next}");
}

#[tokio::test]
async fn geo_has_one_long_eclipse_a_day_near_the_equinox_and_none_at_the_solstice() {
    let september = eclipses(json!({"tle": INTELSAT_901, "start": "2023-09-22T00:00:00Z", "duration_s": 86400})).await;
    assert_eq!(september.len(), 1, "{september:?}");
    let umbra_min = f(&september[0]["umbra_duration_s"]) / 60.0;
    assert!((60.0..=72.0).contains(&umbra_min), "umbra of {umbra_min} min");
    assert!(f(&september[0]["penumbra_duration_s"]) / 60.0 > umbra_min);
    let june = eclipses(json!({"tle": INTELSAT_901, "start": "2023-06-21T00:00:00Z", "duration_s": 86400})).await;
    assert!(june.is_empty(), "{june:?}");
}

#[tokio::test]
async fn eclipse_windows_are_bounded() {
    for (body, pointer) in [
        (json!({"tle": ISS, "duration_s": 15 * 86400}), "/duration_s"),
        (json!({"tle": ISS, "duration_s": -1}), "/duration_s"),
        (json!({"tle": ISS, "start": "soon"}), "/start"),
        (json!({"tle": ISS, "start": "2043-07-05T00:00:00Z"}), "/start"),
        (json!({"tle": ISS, "duraton_s": 600}), "/duraton_s"),
        (json!({"tle": ISS, "earth_shadow": "cube"}), "/earth_shadow"),
    ] {
        let problem = assert_problem(&post("/v1/eclipses", &body).await, StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(problem["errors"][0]["pointer"], pointer, "{body}: {problem}");
    }
}

#[tokio::test]
async fn every_ephemeris_point_says_how_it_is_lit_and_how_bright_it_looks() {
    let (lat, lon, alt_m) = (-30.0346, -51.2177, 10.0);
    let body = json!({"tle": ISS, "start": "2023-07-05T00:00:00Z", "stop": "2023-07-06T00:00:00Z", "step_s": 10,
                      "observer": {"lat_deg": lat, "lon_deg": lon, "alt_m": alt_m}, "standard_magnitude": -1.8,
                      // The Sun's place below is turned by GMST at UTC alone.
                      "earth_orientation": "none"});
    let reply = post("/v1/ephemeris", &body).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
    let points = reply.json()["points"].as_array().unwrap().clone();
    assert_eq!(points.len(), 8641);
    let propagator = Propagator::new(&parse_tle(ISS, true).unwrap(), Model::Sgp4).unwrap();
    let site = satrack::frames::geodetic_to_ecef(lat, lon, alt_m / 1000.0);
    let mut seen: HashMap<&str, usize> = HashMap::new();
    for p in &points {
        let time = instant(&p["time"]);
        let expected = state(position(&propagator, time), satrack::light::sky::sun(time).position_teme_km);
        assert_eq!(p["illumination"], expected, "{}", p["time"]);
        *seen.entry(expected).or_default() += 1;
        let fraction = f(&p["sunlit_fraction"]);
        match expected {
            "sunlit" => assert_eq!(fraction, 1.0),
            "umbra" => assert_eq!(fraction, 0.0),
            _ => assert!(fraction > 0.0 && fraction < 1.0),
        }
        let sun = crate::night::sun_ecef(time);
        let elevation = crate::night::sun_elevation_deg(sun, lon, lat);
        // The observer is 10 m up: its vertical is the surface point's, its
        // parallax on the Sun 1e-9°.
        assert!((f(&p["sun_elevation_deg"]) - elevation).abs() < 1e-6, "{}: {elevation}", p["time"]);
        let r = crate::common::vec3(&p["position_ecef_km"]);
        let r = Vector::new(r[0], r[1], r[2]);
        let phase = (Vector::from(sun) - r).angle(&(site - r)).to_degrees();
        assert!((f(&p["phase_angle_deg"]) - phase).abs() < 1e-6, "{}: {phase}", p["time"]);
        if expected == "umbra" {
            assert!(p["magnitude"].is_null(), "{p}");
        } else {
            let phi = phase.to_radians();
            let magnitude = -1.8 + 5.0 * ((site - r).norm() / 1000.0).log10()
                - 2.5 * ((std::f64::consts::PI - phi) * phi.cos() + phi.sin()).log10();
            assert!((f(&p["magnitude"]) - magnitude).abs() < 1e-6, "{}: {magnitude}", p["time"]);
        }
    }
    assert_eq!(seen.len(), 3, "{seen:?}");
    assert_eq!(seen.values().sum::<usize>(), 8641);

    // Without an observer: the satellite's own lighting only.
    let body = json!({"tle": ISS, "times": ["2023-07-05T00:00:00Z"]});
    let point = post("/v1/ephemeris", &body).await.json()["points"][0].clone();
    assert!(point["illumination"].is_string() && point["sunlit_fraction"].is_number(), "{point}");
    for key in ["sun_elevation_deg", "phase_angle_deg", "magnitude"] {
        assert!(point.get(key).is_none(), "{key}: {point}");
    }
    // With an observer but no standard magnitude: no magnitude.
    let body = json!({"tle": ISS, "times": ["2023-07-05T00:00:00Z"], "observer": {"lat_deg": 0, "lon_deg": 0}});
    let point = post("/v1/ephemeris", &body).await.json()["points"][0].clone();
    assert!(point["phase_angle_deg"].is_number() && point.get("magnitude").is_none(), "{point}");
}

#[tokio::test]
async fn bad_standard_magnitudes_are_422() {
    let observer = json!({"lat_deg": 0, "lon_deg": 0});
    for (magnitude, with_observer, says) in [
        (json!(30.5), true, "[-30, 30]"),
        (json!(-31), true, "[-30, 30]"),
        (json!("bright"), true, "f64"),
        (json!(null), true, ""),
        (json!(-1.8), false, "observer"),
    ] {
        let mut body = json!({"tle": ISS, "times": ["2023-07-05T00:00:00Z"], "standard_magnitude": magnitude});
        if with_observer {
            body["observer"] = observer.clone();
        }
        let reply = post("/v1/ephemeris", &body).await;
        if magnitude.is_null() {
            assert_eq!(reply.status, StatusCode::OK, "null is an absent standard magnitude");
            continue;
        }
        let problem = assert_problem(&reply, StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(problem["errors"][0]["pointer"], "/standard_magnitude", "{body}: {problem}");
        assert!(problem["errors"][0]["message"].as_str().unwrap().contains(says), "{body}: {problem}");
    }
    // A number JSON can write but f64 cannot hold is not finite: a 422 at it.
    let text = format!(
        r#"{{"tle": {}, "times": ["2023-07-05T00:00:00Z"], "observer": {observer}, "standard_magnitude": 1e400}}"#,
        json!(ISS)
    );
    let reply = crate::common::post_raw("/v1/ephemeris", "application/json", text).await;
    let problem = assert_problem(&reply, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(problem["errors"][0]["pointer"], "/standard_magnitude", "{problem}");
    assert!(problem["errors"][0]["message"].as_str().unwrap().contains("not finite"), "{problem}");
}

/// `/v1/eclipses` with satrack's own Sun, under the default shadow (the
/// ellipsoid) and under `earth_shadow: sphere`, against Orekit 13's
/// EclipseDetector on the same shapes (tests/fixtures/shadow/generate.py,
/// whose Sun is DE421's): every event of a polar LEO, the ISS, a GEO
/// satellite at the equinox and a Molniya orbit within 0.1 s.
#[tokio::test]
async fn eclipses_match_orekit_on_the_ellipsoid_and_the_sphere() {
    let fixture = crate::common::fixture_json("shadow/orekit.json");
    for case in fixture["cases"].as_array().unwrap() {
        let id = case["id"].as_str().unwrap();
        let start = instant(&case["start"]);
        for (shadow, name) in [(None, "ellipsoid"), (Some("sphere"), "sphere")] {
            let mut body = json!({"tle": case["tle"], "start": case["start"], "duration_s": case["duration_s"]});
            if let Some(shadow) = shadow {
                body["earth_shadow"] = json!(shadow);
            }
            let found = eclipses(body).await;
            let mut worst = 0.0f64;
            for (kind, fields) in
                [("penumbra", ["penumbra_entry", "penumbra_exit"]), ("umbra", ["umbra_entry", "umbra_exit"])]
            {
                let ours: Vec<f64> = found
                    .iter()
                    .flat_map(|e| fields.iter().filter(|field| !e[**field].is_null()).map(|field| instant(&e[*field])))
                    .map(|t| t.seconds_since(start))
                    .collect();
                let theirs = case["orekit"][name][kind].as_array().unwrap();
                assert_eq!(ours.len(), theirs.len(), "{id} {name} {kind}");
                for (a, b) in ours.iter().zip(theirs) {
                    worst = worst.max((a - f(&b["offset_s"])).abs());
                }
            }
            eprintln!("{id} {name}: {} eclipses within {worst:.4} s of Orekit's", found.len());
            assert!(worst < 0.1, "{id} {name}: {worst} s");
        }
    }
}
