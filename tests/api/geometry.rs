//! Ground tracks and footprints: against reference sub-satellite points, and
//! footprints against brute-force visibility on a grid of the globe.

use axum::http::StatusCode;
use proptest::prelude::*;
use serde_json::{Value, json};

use satrack::elements::parse_tle;
use satrack::frames::{Earth, Site, Vector, teme_to_ecef};
use satrack::geo::LonLat;
use satrack::geo::footprint::{Footprint, Pole, footprint, signed_area};
use satrack::propagate::{Model, Propagator};
use satrack::time::Instant;

use crate::common::*;

fn tle_of(case: &Value) -> String {
    format!("{}\n{}", case["line1"].as_str().unwrap(), case["line2"].as_str().unwrap())
}

/// Asserts RFC 7946 structure of a geometry: types, closed rings, ranges.
fn assert_rfc7946_geometry(geometry: &Value) {
    let kind = geometry["type"].as_str().unwrap();
    let in_range = |p: &Value| {
        let (lon, lat) = (f(&p[0]), f(&p[1]));
        assert!((-180.0..=180.0).contains(&lon) && (-90.0..=90.0).contains(&lat), "position {p}");
    };
    let polygons: Vec<&Value> = match kind {
        "Polygon" => vec![&geometry["coordinates"]],
        "MultiPolygon" => geometry["coordinates"].as_array().unwrap().iter().collect(),
        "MultiLineString" => {
            for line in geometry["coordinates"].as_array().unwrap() {
                let positions = line.as_array().unwrap();
                assert!(positions.len() >= 2, "a LineString has at least 2 positions: {line}");
                positions.iter().for_each(in_range);
            }
            return;
        }
        other => panic!("unexpected geometry {other}"),
    };
    for polygon in polygons {
        let rings = polygon.as_array().unwrap();
        assert_eq!(rings.len(), 1, "one exterior ring, no holes");
        let ring: Vec<LonLat> = rings[0].as_array().unwrap().iter().map(|p| [f(&p[0]), f(&p[1])]).collect();
        rings[0].as_array().unwrap().iter().for_each(in_range);
        assert!(ring.len() >= 4, "a ring has at least 4 positions");
        assert_eq!(ring.first(), ring.last(), "rings are closed");
        assert!(signed_area(&ring) > 0.0, "exterior rings are counter-clockwise");
        assert_simple(&ring);
    }
}

/// No two non-adjacent edges of the ring intersect.
fn assert_simple(ring: &[LonLat]) {
    let n = ring.len() - 1;
    let cross = |o: LonLat, a: LonLat, b: LonLat| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    for i in 0..n {
        for j in i + 2..n {
            if i == 0 && j == n - 1 {
                continue;
            }
            let (p1, p2, q1, q2) = (ring[i], ring[i + 1], ring[j], ring[j + 1]);
            let d1 = cross(q1, q2, p1);
            let d2 = cross(q1, q2, p2);
            let d3 = cross(p1, p2, q1);
            let d4 = cross(p1, p2, q2);
            assert!(!(d1 * d2 < 0.0 && d3 * d4 < 0.0), "edges {i} and {j} cross: {p1:?}-{p2:?} and {q1:?}-{q2:?}");
        }
    }
}

fn point_in_ring(point: LonLat, ring: &[LonLat]) -> bool {
    let mut inside = false;
    for w in ring.windows(2) {
        let (a, b) = (w[0], w[1]);
        if (a[1] > point[1]) != (b[1] > point[1]) {
            let x = a[0] + (point[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if point[0] < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// Checks a footprint: every solved vertex at the mask to 0.01°, rings valid and
/// counter-clockwise, and every grid point more than 0.5° of elevation from the
/// mask on the right side of the drawn polygons.
fn check_footprint(area: &Footprint, r_ecef: &Vector, earth: Earth, mask_deg: f64, grid_step_deg: f64) {
    assert!(!area.boundary.is_empty());
    for p in &area.boundary {
        let elevation = Site::new(earth, p[1], p[0], 0.0).elevation_deg(r_ecef);
        assert!(
            (elevation - mask_deg).abs() <= 0.01,
            "vertex {p:?} sees the satellite at {elevation}°, mask {mask_deg}°"
        );
    }
    for polygon in &area.polygons {
        let [ring] = &polygon[..] else { panic!("a satellite's area has no holes: {} rings", polygon.len()) };
        assert_eq!(ring.first(), ring.last());
        assert!(signed_area(ring) > 0.0);
        assert_simple(ring);
    }
    let steps_lat = (180.0 / grid_step_deg) as i32;
    let steps_lon = (360.0 / grid_step_deg) as i32;
    let mut checked = 0;
    // Rows off the poles: a pole is on the closing edge of a polar ring.
    for i in 0..steps_lat {
        let lat = -90.0 + grid_step_deg * (f64::from(i) + 0.5);
        for j in 0..steps_lon {
            // Offset the grid so that no grid point lies on a cut edge.
            let lon = -180.0 + grid_step_deg * (f64::from(j) + 0.37);
            let elevation = Site::new(earth, lat, lon, 0.0).elevation_deg(r_ecef);
            if (elevation - mask_deg).abs() <= 0.5 {
                continue;
            }
            let inside = area.polygons.iter().any(|polygon| point_in_ring([lon, lat], &polygon[0]));
            assert_eq!(
                inside,
                elevation > mask_deg,
                "({lat}, {lon}) at {elevation}° is on the wrong side (mask {mask_deg}°)"
            );
            checked += 1;
        }
    }
    assert!(checked > 1_000);
}

fn ecef_at(text: &str, time: Instant, model: Model) -> Vector {
    let set = parse_tle(text, model == Model::Sgp4).unwrap();
    let state = Propagator::new(&set, model).unwrap().at(time).unwrap();
    teme_to_ecef(&state.position_km, &state.velocity_km_s, time.gmst_rad()).0
}

#[tokio::test]
async fn tracks_match_the_reference_sub_satellite_points() {
    let fixture = fixture_json("ground_track_reference.json");
    for track in fixture["tracks"].as_array().unwrap() {
        let count = track["count"].as_u64().unwrap();
        let step = f(&track["step_s"]);
        let body = json!({
            "tle": tle_of(track), "strict": track["model"] == "sgp4", "model": track["model"], "earth": track["earth"],
            "start": track["start"], "duration_s": step * (count - 1) as f64, "step_s": step, "points": true,
            // The reference, as the thesis, takes UT1 = UTC and no polar motion.
            "earth_orientation": "none",
        });
        let reply = post("/v1/ground-track", &body).await;
        assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
        assert_eq!(reply.content_type, "application/geo+json");
        let collection = reply.json();
        assert_eq!(collection["type"], "FeatureCollection");
        let features = collection["features"].as_array().unwrap();
        assert_eq!(features.len() as u64, count + 1, "{}", track["name"]);
        let line = &features[0];
        assert_rfc7946_geometry(&line["geometry"]);
        assert_eq!(line["properties"]["samples"], count);
        assert_eq!(line["properties"]["start"], track["start"]);
        let expected = track["samples"].as_array().unwrap();
        assert_eq!(line["properties"]["stop"], expected.last().unwrap()["time"]);
        let mut worst = 0.0f64;
        for (feature, sample) in features[1..].iter().zip(expected) {
            assert_eq!(feature["properties"]["time"], sample["time"]);
            let c = &feature["geometry"]["coordinates"];
            worst = worst
                .max((f(&c[1]) - f(&sample["lat_deg"])).abs())
                .max(angle_diff_deg(f(&c[0]), f(&sample["lon_deg"])));
            assert!((f(&feature["properties"]["alt_km"]) - f(&sample["alt_km"])).abs() < 1e-5);
        }
        assert!(worst <= 1e-6, "{}: sub-satellite points off by {worst}°", track["name"]);
        // Every sample is a vertex of the line, in order, plus the crossings.
        let vertices: Vec<&Value> =
            line["geometry"]["coordinates"].as_array().unwrap().iter().flat_map(|l| l.as_array().unwrap()).collect();
        let interior = vertices.iter().filter(|v| f(&v[0]).abs() != 180.0).count();
        assert!(
            interior as u64 <= count && interior as u64 + 2 >= count - (vertices.len() as u64 - interior as u64),
            "{}",
            track["name"]
        );
    }
}

#[tokio::test]
async fn track_parts_meet_at_the_antimeridian_with_equal_latitude() {
    let fixture = fixture_json("ground_track_reference.json");
    let iss = &fixture["tracks"][0];
    let body = json!({"tle": tle_of(iss), "start": iss["start"]});
    let collection = post("/v1/ground-track", &body).await.json();
    let parts = collection["features"][0]["geometry"]["coordinates"].as_array().unwrap().clone();
    assert!(parts.len() >= 15, "a day of ISS crosses the antimeridian about 15 times, found {} parts", parts.len());
    for pair in parts.windows(2) {
        let end = pair[0].as_array().unwrap().last().unwrap();
        let start = &pair[1][0];
        assert_eq!(f(&end[0]).abs(), 180.0);
        assert_eq!(f(&start[0]), -f(&end[0]), "one side to the other");
        assert_eq!(end[1], start[1], "the same crossing latitude on both sides");
        for part in pair {
            for p in part.as_array().unwrap().windows(2) {
                assert!((f(&p[1][0]) - f(&p[0][0])).abs() < 180.0, "no segment spans the map");
            }
        }
    }
}

#[tokio::test]
async fn a_sidereal_day_of_test2_closes_on_itself() {
    let fixture = fixture_json("ground_track_reference.json");
    let test2 = fixture["tracks"].as_array().unwrap().iter().find(|t| t["name"] == "Test2").unwrap();
    let body = json!({"tle": tle_of(test2), "strict": false, "model": "kepler", "earth": "sphere", "duration_s": 720.0 * 119.6722, "step_s": 119.6722, "points": true});
    let collection = post("/v1/ground-track", &body).await.json();
    let points: Vec<&Value> =
        collection["features"].as_array().unwrap()[1..].iter().map(|f| &f["geometry"]["coordinates"]).collect();
    assert_eq!(points.len(), 721);
    let (first, last) = (points[0], points[720]);
    // n = 1.00273 rev/day against the sidereal 1.0027379: 0.003° of drift in a day.
    assert!(
        angle_diff_deg(f(&first[0]), f(&last[0])) < 0.01 && (f(&first[1]) - f(&last[1])).abs() < 0.01,
        "{first} vs {last}"
    );
}

struct FootprintCase {
    name: &'static str,
    tle: String,
    model: Model,
    time: Instant,
    earth: Earth,
    mask_deg: f64,
    pole: Option<Pole>,
    crosses_antimeridian: bool,
}

fn footprint_cases() -> Vec<FootprintCase> {
    let catalog = fixture_text("catalog/active-2023-07-04.txt");
    let find = |norad: &str| {
        let lines: Vec<&str> = catalog.lines().collect();
        let i = lines.iter().position(|l| l.starts_with(&format!("1 {norad}"))).unwrap();
        format!("{}\n{}", lines[i], lines[i + 1])
    };
    let t = |s: &str| Instant::parse_rfc3339(s).unwrap();
    let iss = find("25544");
    // The ISS over the Pacific near 180° at this time (found with /v1/ground-track).
    let near_antimeridian = {
        let set = parse_tle(&iss, true).unwrap();
        let propagator = Propagator::new(&set, Model::Sgp4).unwrap();
        let start = t("2023-07-04T00:00:00Z");
        (0..1440)
            .map(|k| start.checked_add_seconds(60.0 * f64::from(k)).unwrap())
            .find(|&time| {
                let s = propagator.at(time).unwrap();
                let r = teme_to_ecef(&s.position_km, &s.velocity_km_s, time.gmst_rad()).0;
                let lon = r.y.atan2(r.x).to_degrees();
                lon > 175.0
            })
            .unwrap()
    };
    // TDRS 8 (i = 11°) at its highest latitude of the day: its 81° horizon covers the pole.
    let tdrs = find("26388");
    let tdrs_high = {
        let set = parse_tle(&tdrs, true).unwrap();
        let propagator = Propagator::new(&set, Model::Sgp4).unwrap();
        let start = t("2023-07-04T00:00:00Z");
        (0..96)
            .map(|k| start.checked_add_seconds(900.0 * f64::from(k)).unwrap())
            .max_by(|a, b| {
                let z = |time: Instant| propagator.at(time).unwrap().position_km.z;
                z(*a).partial_cmp(&z(*b)).unwrap()
            })
            .unwrap()
    };
    let thesis_test2 = thesis_sets().into_iter().find(|(n, _)| n == "Test2").unwrap().1;
    vec![
        FootprintCase {
            name: "ISS, 0°",
            tle: iss.clone(),
            model: Model::Sgp4,
            time: t("2023-07-04T06:17:23.5Z"),
            earth: Earth::Wgs84,
            mask_deg: 0.0,
            pole: None,
            crosses_antimeridian: false,
        },
        FootprintCase {
            name: "ISS, 10°",
            tle: iss.clone(),
            model: Model::Sgp4,
            time: t("2023-07-04T06:17:23.5Z"),
            earth: Earth::Wgs84,
            mask_deg: 10.0,
            pole: None,
            crosses_antimeridian: false,
        },
        FootprintCase {
            name: "ISS across ±180°",
            tle: iss,
            model: Model::Sgp4,
            time: near_antimeridian,
            earth: Earth::Wgs84,
            mask_deg: 0.0,
            pole: None,
            crosses_antimeridian: true,
        },
        FootprintCase {
            name: "Molniya near apogee",
            tle: find("40296"),
            model: Model::Sgp4,
            time: t("2023-07-04T04:49:00Z"),
            earth: Earth::Wgs84,
            mask_deg: 0.0,
            pole: Some(Pole::North),
            crosses_antimeridian: true,
        },
        FootprintCase {
            name: "Molniya near apogee, 10°",
            tle: find("40296"),
            model: Model::Sgp4,
            time: t("2023-07-04T04:49:00Z"),
            earth: Earth::Wgs84,
            mask_deg: 10.0,
            pole: Some(Pole::North),
            crosses_antimeridian: true,
        },
        FootprintCase {
            name: "GEO",
            tle: find("28252"),
            model: Model::Sgp4,
            time: t("2023-07-04T06:17:23.5Z"),
            earth: Earth::Wgs84,
            mask_deg: 0.0,
            pole: None,
            crosses_antimeridian: true,
        },
        FootprintCase {
            name: "inclined GEO over the pole",
            tle: tdrs,
            model: Model::Sgp4,
            time: tdrs_high,
            earth: Earth::Wgs84,
            mask_deg: 0.0,
            pole: Some(Pole::North),
            crosses_antimeridian: true,
        },
        FootprintCase {
            name: "thesis Test2 on the sphere",
            tle: thesis_test2,
            model: Model::Kepler,
            time: t("2009-11-10T00:00:00Z"),
            earth: Earth::Sphere,
            mask_deg: 0.0,
            pole: Some(Pole::South),
            crosses_antimeridian: true,
        },
    ]
}

#[tokio::test]
async fn footprints_hold_the_mask_and_match_brute_force_visibility() {
    for case in footprint_cases() {
        let r = ecef_at(&case.tle, case.time, case.model);
        let area = footprint(&r, case.earth, case.mask_deg, 256);
        assert_eq!(area.pole, case.pole, "{}", case.name);
        assert_eq!(
            area.polygons.len() > 1 || area.pole.is_some(),
            case.crosses_antimeridian,
            "{}: {} polygons",
            case.name,
            area.polygons.len()
        );
        check_footprint(&area, &r, case.earth, case.mask_deg, 1.0);
        let body = json!({
            "tle": case.tle, "strict": case.model == Model::Sgp4,
            "model": if case.model == Model::Sgp4 { "sgp4" } else { "kepler" },
            "earth": if case.earth == Earth::Wgs84 { "wgs84" } else { "sphere" },
            "time": case.time.to_string(), "min_elevation_deg": case.mask_deg,
            // The library's area above is of the pseudo-Earth-fixed position.
            "earth_orientation": "none",
        });
        let reply = post("/v1/footprint", &body).await;
        assert_eq!(reply.status, StatusCode::OK, "{}", case.name);
        assert_eq!(reply.content_type, "application/geo+json");
        let feature = reply.json();
        assert_eq!(feature["type"], "Feature");
        assert_rfc7946_geometry(&feature["geometry"]);
        let expected_type = if area.polygons.len() > 1 { "MultiPolygon" } else { "Polygon" };
        assert_eq!(feature["geometry"]["type"], expected_type, "{}", case.name);
        let properties = &feature["properties"];
        assert_eq!(properties["empty"], false);
        assert!((f(&properties["earth_central_angle_deg"]) - area.earth_central_angle_deg).abs() < 1e-12);
        // The geodesic radius is within 1% of the spherical arc of the same angle.
        let arc_km = 6_378.137 * area.earth_central_angle_deg.to_radians();
        let radius_km = f(&properties["ground_radius_km"]);
        assert!(
            (radius_km / arc_km - 1.0).abs() < 0.01,
            "{}: ground radius {radius_km} km vs arc {arc_km} km",
            case.name
        );
    }
}

#[test]
fn sphere_footprint_is_the_thesis_circle() {
    // λ = acos(R/r) at 0°, and acos(R cos ε / r) − ε with a mask; the ground radius R·λ.
    for (r_km, mask) in [(42_164.0f64, 0.0f64), (7_000.0, 0.0), (7_000.0, 10.0), (26_560.0, 5.0)] {
        let r = Vector::new(r_km * 0.6, r_km * 0.8, 0.0);
        let area = footprint(&r, Earth::Sphere, mask, 256);
        let e = mask.to_radians();
        let lambda = (6_378.137 * e.cos() / r_km).acos() - e;
        assert!((area.earth_central_angle_deg - lambda.to_degrees()).abs() < 1e-9, "r = {r_km}, mask {mask}");
        assert!((area.ground_radius_km - 6_378.137 * lambda).abs() < 1e-6);
        check_footprint(&area, &r, Earth::Sphere, mask, 2.0);
    }
}

#[test]
fn geo_horizon_is_about_81_degrees() {
    let r = Vector::new(42_164.0, 0.0, 0.0);
    let area = footprint(&r, Earth::Wgs84, 0.0, 256);
    assert!((area.earth_central_angle_deg - 81.3).abs() < 0.15, "{}", area.earth_central_angle_deg);
    assert_eq!(area.polygons.len(), 1);
}

#[tokio::test]
async fn a_90_degree_mask_is_an_empty_area_not_an_error() {
    let fixture = fixture_json("ground_track_reference.json");
    let body = json!({"tle": tle_of(&fixture["tracks"][0]), "min_elevation_deg": 90});
    let reply = post("/v1/footprint", &body).await;
    assert_eq!(reply.status, StatusCode::OK);
    let feature = reply.json();
    assert_eq!(feature["geometry"], Value::Null);
    assert_eq!(feature["properties"]["empty"], true);
    for (body, pointer) in [
        (json!({"tle": tle_of(&fixture["tracks"][0]), "min_elevation_deg": 91}), "/min_elevation_deg"),
        (json!({"tle": tle_of(&fixture["tracks"][0]), "points": 2}), "/points"),
        (json!({"tle": tle_of(&fixture["tracks"][0]), "points": 100000}), "/points"),
    ] {
        let problem = assert_problem(&post("/v1/footprint", &body).await, StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(problem["errors"][0]["pointer"], pointer);
    }
}

#[tokio::test]
async fn orbit_geometry_follows_the_thesis() {
    // Kepler: 256 points from perigee by true anomaly; the first is the perigee.
    let (_, orbita3) = thesis_sets().into_iter().find(|(n, _)| n == "Orbita3").unwrap();
    let body = json!({"tle": orbita3, "strict": false, "model": "kepler", "time": "2009-11-24T00:00:00Z"});
    let orbit = post("/v1/orbit", &body).await.json();
    let path = orbit["path_km"].as_array().unwrap();
    assert_eq!(path.len(), 256);
    assert_eq!(orbit["frame"], "TEME");
    let a = f(&orbit["semi_major_axis_km"]);
    let norm = |p: &Value| (f(&p[0]).powi(2) + f(&p[1]).powi(2) + f(&p[2]).powi(2)).sqrt();
    assert!((norm(&path[0]) - a * (1.0 - 0.7)).abs() < 1e-6, "the path starts at perigee");
    assert!((norm(&path[128]) - a * (1.0 + 0.7)).abs() < 1e-6, "half-way is apogee");
    let circle = orbit["reference_circle_km"].as_array().unwrap();
    assert_eq!(circle.len(), 256);
    assert!(circle.iter().all(|p| (norm(p) - a).abs() < 1e-6 && f(&p[2]) == 0.0));
    // RAAN 90°, i 45°, ω 0: the perigee is on the line of nodes, along +Y.
    assert!((f(&path[0][1]) - norm(&path[0])).abs() < 1e-6);
    let set = parse_tle(&orbita3, false).unwrap();
    let time = Instant::parse_rfc3339("2009-11-24T00:00:00Z").unwrap();
    let state = Propagator::new(&set, Model::Kepler).unwrap().at(time).unwrap();
    assert_eq!(vec3(&orbit["position_km"]), <[f64; 3]>::from(state.position_km));
    assert!((f(&orbit["gmst_deg"]) - time.gmst_rad().to_degrees()).abs() < 1e-12);
    // SGP4: one period evenly in time from `time`.
    let fixture = fixture_json("ground_track_reference.json");
    let body = json!({"tle": tle_of(&fixture["tracks"][0]), "points": 64, "time": "2023-07-04T00:00:00Z"});
    let orbit = post("/v1/orbit", &body).await.json();
    let path = orbit["path_km"].as_array().unwrap();
    assert_eq!(path.len(), 64);
    assert_eq!(path[0], orbit["position_km"]);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn footprint_invariants_for_random_satellites(
        radius in 6_700.0f64..60_000.0,
        lat in -89.0f64..89.0,
        lon in -180.0f64..180.0,
        mask in prop_oneof![Just(0.0f64), 0.0f64..30.0],
        sphere in any::<bool>(),
    ) {
        let (sl, cl) = lat.to_radians().sin_cos();
        let (so, co) = lon.to_radians().sin_cos();
        let r = Vector::new(radius * cl * co, radius * cl * so, radius * sl);
        let earth = if sphere { Earth::Sphere } else { Earth::Wgs84 };
        let area = footprint(&r, earth, mask, 96);
        check_footprint(&area, &r, earth, mask, 3.0);
    }
}

#[tokio::test]
async fn ground_track_work_is_bounded() {
    let fixture = fixture_json("ground_track_reference.json");
    let tle = tle_of(&fixture["tracks"][0]);
    for (body, pointer, says) in [
        (json!({"tle": tle, "duration_s": 86_400, "step_s": 0.5}), "/step_s", "limit is 100000"),
        (json!({"tle": tle, "step_s": 0}), "/step_s", "positive"),
        (json!({"tle": tle, "duration_s": -1}), "/duration_s", "≥ 0"),
        (json!({"tle": tle, "start": "2040-01-01T00:00:00Z"}), "/start", "limit is 3650 days"),
        // Past the last instant there is: said so, not only "too long".
        (
            json!({"tle": tle, "start": "2262-04-11T00:00:00Z", "duration_s": 86_400}),
            "/duration_s",
            "lies past 2262-04-11T23:47:16",
        ),
        (json!({"tle": tle, "step_s": 5e-324}), "/step_s", "more than 1e308 samples requested"),
    ] {
        let problem = assert_problem(&post("/v1/ground-track", &body).await, StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(problem["errors"][0]["pointer"], pointer, "{body}");
        assert!(problem["detail"].as_str().unwrap().contains(says), "{problem}");
    }
}

#[tokio::test]
async fn a_track_of_one_sample_is_an_empty_multilinestring() {
    let fixture = fixture_json("ground_track_reference.json");
    let iss = &fixture["tracks"][0];
    for (duration_s, step_s) in [(0.0, 120.0), (60.0, 120.0)] {
        let body = json!({"tle": tle_of(iss), "start": iss["start"], "duration_s": duration_s, "step_s": step_s,
                          "points": true});
        let reply = post("/v1/ground-track", &body).await;
        assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
        let collection = reply.json();
        let track = &collection["features"][0];
        assert_eq!(track["geometry"]["type"], "MultiLineString");
        assert_eq!(track["geometry"]["coordinates"], json!([]), "{duration_s} s: no LineString of one position");
        assert_eq!(track["properties"]["samples"], 1);
        let points = &collection["features"].as_array().unwrap()[1..];
        assert_eq!(points.len(), 1);
        assert_eq!(points[0]["geometry"]["type"], "Point");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Tracks of any length and step, from any start, cut into LineStrings of two
    /// positions or more.
    #[test]
    fn track_lines_have_two_positions_or_more(
        start_s in 0u32..86_400,
        samples in prop_oneof![Just(1u32), 2u32..40],
        step_s in prop_oneof![1.0f64..60.0, 60.0f64..3_000.0],
    ) {
        let fixture = fixture_json("ground_track_reference.json");
        let iss = &fixture["tracks"][0];
        let start = Instant::parse_rfc3339(iss["start"].as_str().unwrap()).unwrap()
            .checked_add_seconds(f64::from(start_s)).unwrap();
        let body = json!({"tle": tle_of(iss), "start": start.to_string(),
                          "duration_s": step_s * f64::from(samples - 1), "step_s": step_s});
        let runtime = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
        let reply = runtime.block_on(post("/v1/ground-track", &body));
        prop_assert_eq!(reply.status, StatusCode::OK);
        assert_rfc7946_geometry(&reply.json()["features"][0]["geometry"]);
    }
}
