//! Earth orientation: ITRF with the IERS series against Skyfield's and
//! Orekit's, passes against Orekit's, today's answers under `none`, and what
//! answers and /healthz say of the series (tests/fixtures/eop/generate.py).

use axum::http::StatusCode;
use serde_json::{Value, json};

use crate::common::*;

fn fixture() -> Value {
    fixture_json("eop/orekit.json")
}

fn tle(track: &Value) -> String {
    format!(
        "{}\n{}\n{}",
        track["name"].as_str().unwrap(),
        track["line1"].as_str().unwrap(),
        track["line2"].as_str().unwrap()
    )
}

/// Every sample's ECEF state from `/v1/ephemeris` at the fixture's times.
async fn ecef_points(track: &Value, earth_orientation: &str) -> Value {
    let times: Vec<&str> = track["samples"].as_array().unwrap().iter().map(|s| s["time"].as_str().unwrap()).collect();
    let body = json!({"tle": tle(track), "times": times, "earth_orientation": earth_orientation});
    let reply = post("/v1/ephemeris", &body).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
    reply.json()
}

/// Over a day of a LEO, a GEO and a Molniya orbit at 60 s: the ECEF
/// positions are Skyfield's TEME → ITRF (GMST 1982 at UT1, then the pole, as
/// Vallado et al. 2006 give it) of python-sgp4's states with Orekit's EOP
/// values to 1 mm and 1 µm/s (once Skyfield's rotation rate is taken for
/// Vallado's); the TEME states python-sgp4's to 1 mm. Those bounds are just
/// above the fixture's rounding (1e-6 km and 1e-9 km/s a component, 0.87 mm
/// and 0.87 µm/s at most). Orekit's own ITRF, which sets TEME on the IAU
/// 1980 pole without the EOP nutation corrections where Vallado's chain sets
/// it on the true pole, is printed beside it, not asserted
/// (docs/conventions.md, "Frames").
#[tokio::test]
async fn itrf_is_vallados_chain_with_the_iers_series() {
    let fixture = fixture();
    for track in fixture["tracks"].as_array().unwrap() {
        let id = track["id"].as_str().unwrap();
        let answer = ecef_points(track, "iers").await;
        assert_eq!(answer["earth_orientation"], "iers");
        assert_eq!(answer["eop"], "measured", "{id}");
        let (mut teme, mut skyfield, mut velocity, mut orekit, mut chain) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
        let mut teme_velocity = 0.0f64;
        for (point, sample) in answer["points"].as_array().unwrap().iter().zip(track["samples"].as_array().unwrap()) {
            let ecef = vec3(&point["position_ecef_km"]);
            teme = teme.max(distance(vec3(&point["position_teme_km"]), vec3(&sample["teme"]["position_km"])));
            teme_velocity =
                teme_velocity.max(distance(vec3(&point["velocity_teme_km_s"]), vec3(&sample["teme"]["velocity_km_s"])));
            skyfield = skyfield.max(distance(ecef, vec3(&sample["skyfield_itrf"]["position_km"])));
            // Skyfield turns the Earth at GMST 1982's rate, 2π (1 +
            // 8640184.812866 / (86400 · 36525)) a day; Vallado's chain at
            // 7.292115146706979e-5 rad/s (1 − LOD/86400): 7.1e-12 rad/s less.
            // (The LOD, checked against Orekit's in the library, moves it by
            // 8e-13 rad/s a millisecond.)
            let time = satrack::time::Instant::parse_rfc3339(point["time"].as_str().unwrap()).unwrap();
            let lod_s = satrack::eop::built_in().at(time).lod_s;
            let rate = 7.292_115_146_706_979e-5 * (1.0 - lod_s / 86_400.0);
            let skyfield_rate = std::f64::consts::TAU * (1.0 + 8_640_184.812_866 / (86_400.0 * 36_525.0)) / 86_400.0;
            let v = vec3(&sample["skyfield_itrf"]["velocity_km_s"]);
            let dw = skyfield_rate - rate;
            let v = [v[0] - dw * ecef[1], v[1] + dw * ecef[0], v[2]];
            velocity = velocity.max(distance(vec3(&point["velocity_ecef_km_s"]), v));
            orekit = orekit.max(distance(ecef, vec3(&sample["itrf"]["position_km"])));
            chain = chain
                .max(distance(vec3(&sample["skyfield_itrf"]["position_km"]), vec3(&sample["itrf"]["position_km"])));
        }
        eprintln!(
            "{id}: TEME {:.3} mm, {:.3} µm/s; ITRF vs Skyfield {:.3} mm, {:.3} µm/s; vs Orekit {:.3} m (the chains differ by {:.3} m)",
            teme * 1e6,
            teme_velocity * 1e9,
            skyfield * 1e6,
            velocity * 1e9,
            orekit * 1e3,
            chain * 1e3
        );
        assert!(teme < 1e-6, "{id}: TEME off python-sgp4 by {teme} km");
        assert!(skyfield < 1e-6, "{id}: ITRF off Skyfield by {} m", skyfield * 1e3);
        assert!(velocity < 1e-9, "{id}: ITRF velocity off Skyfield by {velocity} km/s");
    }
}

/// The ground track against Orekit's own: over a day at 60 s of a LEO, a GEO
/// and a Molniya orbit, the subpoints of `/v1/ground-track` (`iers`) lie
/// within 1 m on the ground (WGS84's meridian and prime-vertical radii) of
/// Orekit 13's geodetic points of its ITRF positions. Orekit's TEME, on the
/// IAU 1980 pole without the EOP corrections, turns the two chains' positions
/// apart by 1.5e-7 rad (1.05 m at LEO, 6.5 m at GEO); seen from the Earth's
/// centre that is the same angle at every height, 0.99 m on the ground.
#[tokio::test]
async fn the_ground_track_is_orekits_within_a_metre() {
    const A_KM: f64 = 6_378.137;
    let e2 = {
        let f = 1.0 / 298.257_223_563;
        f * (2.0 - f)
    };
    let fixture = fixture();
    for track in fixture["tracks"].as_array().unwrap() {
        let id = track["id"].as_str().unwrap();
        let body = json!({"tle": tle(track), "start": track["start"], "duration_s": 86_400, "step_s": 60,
                          "points": true, "earth_orientation": "iers"});
        let reply = post("/v1/ground-track", &body).await;
        assert_eq!(reply.status, StatusCode::OK, "{id}");
        let answer = reply.json();
        let points: Vec<&Value> = answer["features"].as_array().unwrap()[1..].iter().collect();
        let samples = track["samples"].as_array().unwrap();
        assert_eq!(points.len(), samples.len(), "{id}");
        let mut worst_m = 0.0f64;
        for (feature, sample) in points.iter().zip(samples) {
            assert_eq!(feature["properties"]["time"].as_str().unwrap()[..19], sample["time"].as_str().unwrap()[..19]);
            let c = &feature["geometry"]["coordinates"];
            let (lon, lat) = (f(&c[0]), f(&c[1]));
            let (their_lat, their_lon) = (f(&sample["geodetic"]["lat_deg"]), f(&sample["geodetic"]["lon_deg"]));
            let phi = lat.to_radians();
            let w = (1.0 - e2 * phi.sin().powi(2)).sqrt();
            let (meridian_km, vertical_km) = (A_KM * (1.0 - e2) / w.powi(3), A_KM / w);
            let north = (lat - their_lat).to_radians() * meridian_km;
            let east = angle_diff_deg(lon, their_lon).to_radians() * vertical_km * phi.cos();
            worst_m = worst_m.max(north.hypot(east) * 1e3);
        }
        eprintln!("{id}: the ground track within {worst_m:.3} m of Orekit's");
        assert!(worst_m <= 1.0, "{id}: {worst_m} m from Orekit's ground track");
    }
}

/// The ground track follows the ITRF: its longitudes and latitudes are
/// those of the ephemeris' ECEF positions, which are Skyfield's (above).
#[tokio::test]
async fn the_ground_track_follows_the_iers_series() {
    let fixture = fixture();
    let track = &fixture["tracks"][0];
    let start = track["start"].as_str().unwrap();
    let body = |orientation: &str| {
        json!({"tle": tle(track), "start": start, "duration_s": 86_400, "step_s": 60, "points": true,
               "earth_orientation": orientation})
    };
    let iers = post("/v1/ground-track", &body("iers")).await.json();
    let none = post("/v1/ground-track", &body("none")).await.json();
    assert_eq!(iers["features"][0]["properties"]["earth_orientation"], "iers");
    assert_eq!(iers["features"][0]["properties"]["eop"], "measured");
    assert_eq!(none["features"][0]["properties"]["eop"], "none");
    let ephemeris = ecef_points(track, "iers").await;
    let points: Vec<&Value> = iers["features"].as_array().unwrap()[1..].iter().collect();
    assert_eq!(points.len(), 1441);
    let (mut worst, mut moved) = (0.0f64, 0.0f64);
    for ((feature, point), other) in
        points.iter().zip(ephemeris["points"].as_array().unwrap()).zip(&none["features"].as_array().unwrap()[1..])
    {
        let c = &feature["geometry"]["coordinates"];
        worst = worst.max(angle_diff_deg(f(&c[0]), f(&point["lon_deg"]))).max((f(&c[1]) - f(&point["lat_deg"])).abs());
        moved = moved.max(angle_diff_deg(f(&c[0]), f(&other["geometry"]["coordinates"][0])));
    }
    assert!(worst < 1e-9, "{worst}°");
    // UT1 − UTC was −0.033 s: 0.033 s of rotation, 0.00014° of longitude,
    // and the pole's 0.5″ moves longitudes at 52° by up to 0.00018° more.
    eprintln!("the ground track moved by {moved}° of longitude at most");
    assert!((1e-4..4e-4).contains(&moved), "{moved}°");
}

/// The footprint's subpoint, the attitude's subpoint and target look
/// angles and the overhead positions' point and look angles are the
/// ephemeris', and the night side's subsolar point the sky's, under either
/// orientation, to 1e-9° (the ephemeris' ECEF is
/// Skyfield's ITRF, above); under `iers` they move from `none`'s by the
/// series' rotation.
#[tokio::test]
async fn footprints_attitude_overhead_and_the_night_follow_the_series_too() {
    let fixture = fixture();
    let track = &fixture["tracks"][0];
    let station = json!({"lat_deg": 40.0, "lon_deg": 100.0, "alt_m": 0.0});
    let mut moved = 0.0f64;
    for hour in [3, 9, 15, 21] {
        let time = format!("2023-07-05T{hour:02}:00:00Z");
        let mut subpoints = Vec::new();
        for orientation in ["iers", "none"] {
            let set = tle(track);
            let ephemeris = json!({"tle": set, "times": [time], "observer": station, "earth_orientation": orientation});
            let ephemeris = post("/v1/ephemeris", &ephemeris).await.json();
            let point = &ephemeris["points"][0];
            let footprint = json!({"tle": set, "time": time, "earth_orientation": orientation});
            let footprint = post("/v1/footprint", &footprint).await.json();
            let attitude = json!({"tle": set, "time": time, "target": station, "earth_orientation": orientation});
            let attitude = post("/v1/attitude", &attitude).await.json();
            let overhead = json!({"tle": set, "time": time, "observer": station, "earth_orientation": orientation});
            let overhead = post("/v1/positions", &overhead).await.json();
            let overhead = &overhead["features"][0];
            assert_eq!(footprint["properties"]["earth_orientation"], orientation);
            assert_eq!(attitude["earth_orientation"], orientation);
            let pairs = [
                (&footprint["properties"]["subpoint"]["lon_deg"], &point["lon_deg"]),
                (&footprint["properties"]["subpoint"]["lat_deg"], &point["lat_deg"]),
                (&attitude["subpoint"]["lon_deg"], &point["lon_deg"]),
                (&attitude["subpoint"]["lat_deg"], &point["lat_deg"]),
                (&attitude["target_azimuth_deg"], &point["azimuth_deg"]),
                (&attitude["target_elevation_deg"], &point["elevation_deg"]),
                (&overhead["geometry"]["coordinates"][0], &point["lon_deg"]),
                (&overhead["geometry"]["coordinates"][1], &point["lat_deg"]),
                (&overhead["properties"]["azimuth_deg"], &point["azimuth_deg"]),
                (&overhead["properties"]["elevation_deg"], &point["elevation_deg"]),
            ];
            for (k, (got, want)) in pairs.iter().enumerate() {
                let off = angle_diff_deg(f(got), f(want));
                assert!(off < 1e-9, "{time} {orientation}: pair {k} off by {off}°");
            }
            subpoints.push(f(&point["lon_deg"]));
            // The night side's Sun is the sky's, whose subsolar point follows
            // the series' UT1 (an_eop_file_replaces_the_series).
            let at = json!({"time": time, "earth_orientation": orientation});
            let (sky, night) = (post("/v1/sky", &at).await.json(), post("/v1/terminator", &at).await.json());
            assert_eq!(night["earth_orientation"], orientation);
            for key in ["lat_deg", "lon_deg"] {
                let off = angle_diff_deg(f(&night["subsolar"][key]), f(&sky["sun"]["subpoint"][key]));
                assert!(off < 1e-9, "{time} {orientation}: the subsolar {key} off by {off}°");
            }
        }
        moved = moved.max(angle_diff_deg(subpoints[0], subpoints[1]));
    }
    eprintln!("iers moves the subpoint by {moved}° of longitude at most");
    assert!((1e-4..4e-4).contains(&moved), "{moved}°");
}

/// `--earth-orientation none` is what a request without `earth_orientation`
/// gets: its footprint is the default server's under `none`, and a request
/// may still ask for `iers`.
#[tokio::test]
async fn the_servers_earth_orientation_is_the_requests_default() {
    use satrack::config::{Config, EarthOrientationName};
    let fixture = fixture();
    let set = tle(&fixture["tracks"][0]);
    let none_by_default =
        satrack::api::app(&Config { earth_orientation: EarthOrientationName::None, ..Config::default() });
    let at = |orientation: Option<&str>| {
        let mut body = json!({"tle": set, "time": "2023-07-05T03:00:00Z"});
        if let Some(orientation) = orientation {
            body["earth_orientation"] = json!(orientation);
        }
        body
    };
    let unsaid = post_to(none_by_default.clone(), "/v1/footprint", &at(None)).await.json();
    let asked = post_to(none_by_default, "/v1/footprint", &at(Some("iers"))).await.json();
    let (none, iers) =
        (post("/v1/footprint", &at(Some("none"))).await.json(), post("/v1/footprint", &at(None)).await.json());
    assert_eq!(unsaid["properties"]["earth_orientation"], "none");
    assert_eq!(iers["properties"]["earth_orientation"], "iers");
    assert_eq!(unsaid, none);
    assert_eq!(asked, iers);
    assert_ne!(unsaid["properties"]["subpoint"], iers["properties"]["subpoint"]);
}

/// AOS and LOS over Porto Alegre for two days are Orekit's (an
/// `ElevationDetector` on its TLE propagator, ITRF with the same EOP) to
/// 5 ms; from Svalbard the ISS never rises, there as here.
#[tokio::test]
async fn passes_are_orekits_to_five_milliseconds() {
    let fixture = fixture();
    for case in fixture["passes"].as_array().unwrap() {
        let station = &case["station"];
        let body = json!({
            "tle": tle(&fixture["tracks"][0]),
            "observer": {"lat_deg": station["lat_deg"], "lon_deg": station["lon_deg"],
                         "alt_m": f(&station["height_km"]) * 1e3},
            "start": case["window_start"], "duration_s": 2 * 86_400,
        });
        let reply = post("/v1/passes", &body).await;
        assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
        let answer = reply.json();
        assert_eq!(answer["eop"], "measured");
        let passes = answer["passes"].as_array().unwrap();
        let expected = case["passes"].as_array().unwrap();
        assert_eq!(passes.len(), expected.len(), "{}", station["id"]);
        let seconds = |value: &Value| satrack::time::Instant::parse_rfc3339(value.as_str().unwrap()).unwrap();
        let (mut worst, mut highest) = (0.0f64, 0.0f64);
        for (pass, reference) in passes.iter().zip(expected) {
            for key in ["aos", "los"] {
                worst = worst.max(seconds(&pass[key]).seconds_since(seconds(&reference[key])).abs());
            }
            highest = highest.max((f(&pass["max_elevation_deg"]) - f(&reference["max_elevation_deg"])).abs());
        }
        eprintln!(
            "{}: {} passes, AOS/LOS within {:.3} ms of Orekit, the highest elevations within {highest:.2e}°",
            station["id"],
            passes.len(),
            worst * 1e3
        );
        assert!(worst < 5e-3, "{worst} s");
        // The chains' 1.05 m seen from 420 km (the ISS overhead): 1.4e-4°.
        assert!(highest < 1.5e-4, "{highest}°");
    }
}

/// `none` is the chain without the series: TEME turned by GMST at UTC, no
/// polar motion, bit for bit (the earlier fixtures, run with `none`, hold it
/// to their references).
#[tokio::test]
async fn none_is_gmst_at_utc_alone() {
    let fixture = fixture();
    let track = &fixture["tracks"][1];
    let answer = ecef_points(track, "none").await;
    assert_eq!(answer["eop"], "none");
    for point in answer["points"].as_array().unwrap().iter().step_by(60) {
        let time = satrack::time::Instant::parse_rfc3339(point["time"].as_str().unwrap()).unwrap();
        let r = satrack::frames::Vector::from(vec3(&point["position_teme_km"]));
        let v = satrack::frames::Vector::from(vec3(&point["velocity_teme_km_s"]));
        let (r_ecef, v_ecef) = satrack::frames::teme_to_ecef(&r, &v, time.gmst_rad());
        assert_eq!(vec3(&point["position_ecef_km"]), <[f64; 3]>::from(r_ecef));
        assert_eq!(vec3(&point["velocity_ecef_km_s"]), <[f64; 3]>::from(v_ecef));
    }
}

/// Answers say how the series' values were found; /healthz gives its days.
#[tokio::test]
async fn answers_say_measured_predicted_or_extrapolated() {
    let health = get("/healthz").await.json();
    assert_eq!(health["earth_orientation"], "iers");
    assert_eq!(health["eop_series"]["source"], "built-in");
    assert_eq!(health["eop_series"]["first_day"], "1973-01-02");
    let last_measured = health["eop_series"]["last_measured_day"].as_str().unwrap().to_owned();
    let last = health["eop_series"]["last_predicted_day"].as_str().unwrap().to_owned();
    assert!(last_measured < last, "{health}");
    let iss = "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";
    for (time, orientation, eop) in [
        ("2023-07-05T12:00:00Z".to_owned(), "iers", "measured"),
        (format!("{last_measured}T12:00:00Z"), "iers", "predicted"),
        (format!("{last}T00:00:00Z"), "iers", "predicted"),
        (format!("{last}T00:00:01Z"), "iers", "extrapolated"),
        ("1972-06-01T00:00:00Z".to_owned(), "iers", "extrapolated"),
        ("2023-07-05T12:00:00Z".to_owned(), "none", "none"),
    ] {
        let body = json!({"time": time, "observer": {"lat_deg": 0, "lon_deg": 0}, "earth_orientation": orientation});
        let answer = post("/v1/sky", &body).await.json();
        assert_eq!(answer["eop"], eop, "{time} {orientation}: {answer}");
        assert_eq!(answer["earth_orientation"], orientation);
        let body = json!({"tle": iss, "time": time, "earth_orientation": orientation});
        let answer = post("/v1/positions", &body).await.json();
        assert_eq!(answer["eop"], eop, "{time} {orientation}: {answer}");
    }
    let problem = assert_problem(
        &post("/v1/sky", &json!({"time": "2023-07-05T12:00:00Z", "earth_orientation": "itrf"})).await,
        StatusCode::UNPROCESSABLE_ENTITY,
    );
    assert_eq!(problem["errors"][0]["pointer"], "/earth_orientation", "{problem}");
}

/// `--eop-file` replaces the series: a file whose UT1 − UTC is 0.5 s more
/// turns the Earth by 0.5 s more; /healthz says it is a file. A file that is
/// no IERS finals file stops the server at start.
#[tokio::test]
async fn an_eop_file_replaces_the_series() {
    let original = "73 1 2 41684.00 I  0.120733 0.009786  0.136966 0.015902  I 0.8084178 0.0002710  0.0000 0.1916  P    -0.766    0.199    -0.720    0.300   .143000   .137000   .8075000   -18.637    -3.667  ";
    let dir = std::env::temp_dir().join(format!("satrack-eop-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Four days of July 2023 with UT1 − UTC = 0.5 s and no polar motion.
    let lines: Vec<String> = [60130, 60131, 60132, 60133]
        .iter()
        .map(|mjd| {
            let mut line = original.to_owned();
            line.replace_range(7..15, &format!("{mjd}.00"));
            line.replace_range(18..27, "  0.00000");
            line.replace_range(37..46, "  0.00000");
            line.replace_range(58..68, " 0.5000000");
            line.truncate(134);
            line
        })
        .collect();
    let path = dir.join("finals2000A.all");
    std::fs::write(&path, lines.join("\n")).unwrap();
    let config = satrack::config::Config { eop_file: Some(path.clone()), ..satrack::config::Config::default() };
    config.validate().unwrap();
    let app = satrack::api::app(&config);
    let send = |body: Value| {
        let app = app.clone();
        async move { post_to(app, "/v1/sky", &body).await.json() }
    };
    let at = |orientation: &str| json!({"time": "2023-07-06T00:00:00Z", "earth_orientation": orientation});
    let (iers, none) = (send(at("iers")).await, send(at("none")).await);
    assert_eq!(iers["eop"], "measured", "{iers}");
    let lon = |answer: &Value| f(&answer["sun"]["subpoint"]["lon_deg"]);
    // The Earth turned 0.5 s × 360.9856°/day further east: the subsolar
    // point 0.0020889° further west.
    let turned = lon(&none) - lon(&iers);
    assert!((turned - 0.5 * 360.985_647 / 86_400.0).abs() < 1e-9, "{turned}");
    let health = {
        use tower::ServiceExt;
        let response =
            app.clone().oneshot(axum::http::Request::get("/healthz").body(axum::body::Body::empty()).unwrap()).await;
        let bytes = http_body_util::BodyExt::collect(response.unwrap().into_body()).await.unwrap().to_bytes();
        serde_json::from_slice::<Value>(&bytes).unwrap()
    };
    assert_eq!(health["eop_series"]["source"], "file");
    assert_eq!(health["eop_series"]["first_day"], "2023-07-05");
    let broken = dir.join("broken.all");
    std::fs::write(&broken, "this is no finals file\n").unwrap();
    let config = satrack::config::Config { eop_file: Some(broken), ..satrack::config::Config::default() };
    let error = config.validate().unwrap_err();
    assert!(error.contains("--eop-file") && error.contains("no day with a UT1-UTC value"), "{error}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `frames: ["GCRF"]` over a day of a LEO, a GEO and a Molniya orbit at
/// 600 s: the GCRF states are those of Skyfield's TEME → ITRF continued by
/// Orekit's ITRF → GCRF (IERS 2010 conventions, the same IERS file) to 5 mm,
/// and the velocities within 1e-11 rad/s × |r| (the pole's precession and
/// nutation rates, which the rotation leaves out); the answer has no TEME or
/// ECEF state. Orekit's own TEME → GCRF, on its uncorrected IAU 1980 pole,
/// is printed, not asserted (docs/conventions.md, "Frames"). An OEM asked in
/// GCRF says so and carries the same states; a frame asked twice is a 422.
#[tokio::test]
async fn gcrf_states_follow_skyfield_and_orekit() {
    let fixture = fixture_json("eop/gcrf.json");
    for track in fixture["tracks"].as_array().unwrap() {
        let id = track["id"].as_str().unwrap();
        let samples = track["samples"].as_array().unwrap();
        let times: Vec<&str> = samples.iter().map(|s| s["time"].as_str().unwrap()).collect();
        let body = json!({"tle": tle(track), "times": times, "frames": ["GCRF"]});
        let reply = post("/v1/ephemeris", &body).await;
        assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
        let answer = reply.json();
        assert_eq!(answer["frames"], json!(["GCRF"]));
        let (mut position, mut spin, mut orekit) = (0.0f64, 0.0f64, 0.0f64);
        let points = answer["points"].as_array().unwrap();
        for (point, sample) in points.iter().zip(samples) {
            assert!(point.get("position_teme_km").is_none() && point.get("velocity_ecef_km_s").is_none());
            let r = vec3(&point["position_gcrf_km"]);
            position = position.max(distance(r, vec3(&sample["gcrf"]["position_km"])));
            let dv = distance(vec3(&point["velocity_gcrf_km_s"]), vec3(&sample["gcrf"]["velocity_km_s"]));
            spin = spin.max(dv / distance(r, [0.0; 3]));
            orekit = orekit.max(distance(r, vec3(&sample["orekit_teme_to_gcrf"]["position_km"])));
        }
        assert_eq!(points.len(), samples.len());
        eprintln!(
            "{id}: GCRF within {:.2} mm ({spin:.1e} rad/s); Orekit's TEME -> GCRF {orekit:.3} km off",
            position * 1e6
        );
        assert!(position < 5e-6, "{id}: GCRF off by {} m", position * 1e3);
        assert!(spin < 1e-11, "{id}: GCRF velocity off by {spin:e} rad/s");

        // The OEM in GCRF: its states are the JSON's (to the OEM's digits).
        let oem =
            post("/v1/ephemeris", &json!({"tle": tle(track), "times": times, "frames": ["GCRF"], "format": "oem"}))
                .await;
        assert_eq!(oem.status, StatusCode::OK);
        let text = String::from_utf8(oem.body.clone()).unwrap();
        assert!(text.contains("REF_FRAME = GCRF\n"), "{text}");
        let first = text.lines().find(|line| line.starts_with(&times[0][..19])).unwrap();
        let x: f64 = first.split_whitespace().nth(1).unwrap().parse().unwrap();
        assert!((x - points[0]["position_gcrf_km"][0].as_f64().unwrap()).abs() < 1e-6, "{first}");
    }
    let track = &fixture["tracks"][0];
    let twice = post(
        "/v1/ephemeris",
        &json!({"tle": tle(track), "times": [track["start"]], "frames": ["GCRF", "TEME", "GCRF"]}),
    )
    .await;
    assert_eq!(twice.status, StatusCode::UNPROCESSABLE_ENTITY);
    let problem = String::from_utf8_lossy(&twice.body);
    assert!(problem.contains("/frames/2"), "{problem}");
    let none = post("/v1/ephemeris", &json!({"tle": tle(track), "times": [track["start"]], "frames": []})).await;
    assert_eq!(none.status, StatusCode::UNPROCESSABLE_ENTITY);
}
