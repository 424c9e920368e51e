//! `POST /v1/terminator`: the night side and the twilight bands as RFC 7946
//! polygons, checked against Sun elevations computed here from the Sun's
//! position, and against JPL DE421 (tests/fixtures/sky_reference.json) for
//! the subsolar point.

use axum::http::StatusCode;
use serde_json::{Value, json};

use crate::common::{assert_problem, f, fixture_json, post};
use satrack::time::Instant;

/// Every polygon of a Polygon or MultiPolygon, as rings of [lon, lat].
fn rings(geometry: &Value) -> Vec<Vec<[f64; 2]>> {
    let polygons = match geometry["type"].as_str() {
        Some("Polygon") => vec![geometry["coordinates"].clone()],
        Some("MultiPolygon") => geometry["coordinates"].as_array().unwrap().clone(),
        other => panic!("not an area: {other:?}"),
    };
    polygons
        .iter()
        .flat_map(|polygon| polygon.as_array().unwrap().iter())
        .map(|ring| ring.as_array().unwrap().iter().map(|p| [f(&p[0]), f(&p[1])]).collect())
        .collect()
}

/// Twice the signed area of a closed lon/lat ring: positive when counter-clockwise.
fn signed_area(ring: &[[f64; 2]]) -> f64 {
    ring.windows(2).map(|w| w[0][0] * w[1][1] - w[1][0] * w[0][1]).sum()
}

/// Whether `point` lies inside the rings (even-odd rule, in the lon/lat plane).
fn inside(rings: &[Vec<[f64; 2]>], point: [f64; 2]) -> bool {
    let mut crossings = 0;
    for ring in rings {
        for w in ring.windows(2) {
            let ([x0, y0], [x1, y1]) = (w[0], w[1]);
            if (y0 > point[1]) != (y1 > point[1]) && point[0] < x0 + (point[1] - y0) / (y1 - y0) * (x1 - x0) {
                crossings += 1;
            }
        }
    }
    crossings % 2 == 1
}

/// The Sun's ECEF position: satrack's apparent Sun turned by GMST.
pub fn sun_ecef(time: Instant) -> [f64; 3] {
    let s = satrack::light::sky::sun(time).position_teme_km;
    let (sin, cos) = time.gmst_rad().sin_cos();
    [cos * s.x + sin * s.y, -sin * s.x + cos * s.y, s.z]
}

/// The elevation of the Sun's centre seen from a point of the WGS84 surface,
/// written out here: the ellipsoid point and its normal, no refraction.
pub fn sun_elevation_deg(sun: [f64; 3], lon_deg: f64, lat_deg: f64) -> f64 {
    let (a, f) = (6378.137, 1.0 / 298.257_223_563);
    let e2 = f * (2.0 - f);
    let (sin_lat, cos_lat) = lat_deg.to_radians().sin_cos();
    let (sin_lon, cos_lon) = lon_deg.to_radians().sin_cos();
    let n = a / (1.0 - e2 * sin_lat * sin_lat).sqrt();
    let site = [n * cos_lat * cos_lon, n * cos_lat * sin_lon, n * (1.0 - e2) * sin_lat];
    let up = [cos_lat * cos_lon, cos_lat * sin_lon, sin_lat];
    let d = [sun[0] - site[0], sun[1] - site[1], sun[2] - site[2]];
    let norm = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    ((up[0] * d[0] + up[1] * d[1] + up[2] * d[2]) / norm).asin().to_degrees()
}

async fn terminator(body: Value) -> Value {
    let reply = post("/v1/terminator", &body).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
    assert_eq!(reply.content_type, "application/geo+json");
    reply.json()
}

#[tokio::test]
async fn night_and_twilight_at_the_june_solstice() {
    let time = "2023-06-21T12:00:00Z";
    let collection = terminator(json!({"time": time, "twilight": true})).await;
    assert_eq!(collection["type"], "FeatureCollection");
    assert_eq!(collection["time"], "2023-06-21T12:00:00.000Z");
    let features = collection["features"].as_array().unwrap();
    let depths: Vec<f64> = features.iter().map(|x| f(&x["properties"]["sun_elevation_below_deg"])).collect();
    assert_eq!(depths, [0.0, -6.0, -12.0, -18.0]);
    let sun = sun_ecef(Instant::parse_rfc3339(time).unwrap());
    let mut previous: Option<Vec<Vec<[f64; 2]>>> = None;
    let mut checked = 0;
    for (feature, depth) in features.iter().zip(depths) {
        let properties = &feature["properties"];
        assert_eq!(properties["time"], collection["time"]);
        assert_eq!(properties["subsolar"], collection["subsolar"]);
        // The Sun stands over 23.4°N: the south pole is dark all day, the north lit.
        assert_eq!(properties["pole"], "south", "{depth}");
        let rings = rings(&feature["geometry"]);
        for ring in &rings {
            assert!(ring.len() >= 4 && ring.first() == ring.last(), "{depth}: ring not closed");
            assert!(signed_area(ring) > 0.0, "{depth}: exterior ring clockwise");
            assert!(ring.iter().all(|p| (-180.0..=180.0).contains(&p[0]) && (-90.0..=90.0).contains(&p[1])));
        }
        assert!(inside(&rings, [0.0, -89.9]) && inside(&rings, [123.0, -89.9]), "{depth}: south pole outside");
        assert!(!inside(&rings, [0.0, 89.9]), "{depth}: north pole inside");
        for ring in &rings {
            // Vertices the cut at ±180° or the closure along the pole added are
            // not on the boundary of the region itself.
            for &[lon, lat] in ring.iter().filter(|p| p[0].abs() < 180.0 && p[1].abs() < 90.0) {
                let elevation = sun_elevation_deg(sun, lon, lat);
                assert!((elevation - depth).abs() < 0.01, "{depth}: the Sun at {elevation}° at {lon}, {lat}");
                // Each region lies inside the one above it.
                if let Some(outer) = &previous {
                    assert!(inside(outer, [lon, lat]), "{depth}: {lon}, {lat} outside the region above");
                }
                checked += 1;
            }
        }
        previous = Some(rings);
    }
    assert!(checked >= 4 * 256, "only {checked} vertices checked");
}

#[tokio::test]
async fn at_the_equinox_the_night_holds_both_poles_and_its_rings_are_valid() {
    // The Sun's parallax makes the night more than a hemisphere: within 9 min of
    // the subsolar point crossing the equator both poles are dark. At 21:24Z on
    // 2023-03-20 the day side crosses ±180° (two bites out of the map's
    // edges); at 06:50Z on 2023-09-23 it does not (a hole).
    for (time, holes) in [("2023-03-20T21:24:00Z", 0), ("2023-09-23T06:50:00Z", 1)] {
        let collection = terminator(json!({"time": time})).await;
        let feature = &collection["features"][0];
        assert_eq!(feature["properties"]["pole"], "both", "{time}");
        assert_eq!(feature["geometry"]["type"], "Polygon", "{time}");
        let rings = rings(&feature["geometry"]);
        assert_eq!(rings.len(), 1 + holes, "{time}");
        for (k, ring) in rings.iter().enumerate() {
            assert!(ring.len() >= 4 && ring.first() == ring.last(), "{time}: ring {k} not closed");
            // RFC 7946: exterior counter-clockwise, holes clockwise.
            assert_eq!(signed_area(ring) > 0.0, k == 0, "{time}: ring {k} turns the wrong way");
        }
        assert!(inside(&rings, [0.0, -89.999]) && inside(&rings, [0.0, 89.999]), "{time}: a pole outside");
        let sun = sun_ecef(Instant::parse_rfc3339(time).unwrap());
        let mut checked = 0;
        for i in 0..60 {
            let lat = -88.5 + 3.0 * f64::from(i);
            for j in 0..120 {
                let lon = -178.7 + 3.0 * f64::from(j);
                let elevation = sun_elevation_deg(sun, lon, lat);
                // The drawn edges stray from the boundary by up to 0.2° of elevation.
                if elevation.abs() > 0.2 {
                    assert_eq!(
                        inside(&rings, [lon, lat]),
                        elevation < 0.0,
                        "{time}: the Sun at {elevation}° at {lon}, {lat}"
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 7_000, "{checked}");
    }
}

#[tokio::test]
async fn without_twilight_the_night_side_alone_and_the_subsolar_point_matches_de421() {
    let document = fixture_json("sky_reference.json");
    let cases = document["cases"].as_array().unwrap();
    let mut compared = 0;
    for case in cases.iter().step_by(60) {
        let collection = terminator(json!({"time": case["time"], "points": 64})).await;
        let features = collection["features"].as_array().unwrap();
        assert_eq!(features.len(), 1);
        assert_eq!(f(&features[0]["properties"]["sun_elevation_below_deg"]), 0.0);
        // At the subsolar point the WGS84 normal points at the Sun, so its
        // geodetic latitude is the latitude of the Sun's direction (to the
        // Sun's parallax, 0.0024°), and its longitude the Sun's hour angle at
        // Greenwich, west negative.
        let s = &case["sun"]["position_teme_km"];
        let (x, y, z) = (f(&s[0]), f(&s[1]), f(&s[2]));
        let time = Instant::parse_rfc3339(case["time"].as_str().unwrap()).unwrap();
        let lat = z.atan2(x.hypot(y)).to_degrees();
        let lon = (y.atan2(x) - time.gmst_rad()).to_degrees();
        let subsolar = &collection["subsolar"];
        assert!((f(&subsolar["lat_deg"]) - lat).abs() < 0.01, "{}: {subsolar} against {lat}", case["time"]);
        assert!(crate::common::angle_diff_deg(f(&subsolar["lon_deg"]), lon) < 0.01, "{}", case["time"]);
        compared += 1;
    }
    assert_eq!(compared, 5);
}

#[tokio::test]
async fn bad_times_points_and_fields_are_422() {
    for (body, pointer) in [
        (json!({"time": "yesterday"}), "/time"),
        (json!({"time": "1900-06-21T00:00:00Z"}), "/time"),
        (json!({"time": "2051-01-01T00:00:00Z"}), "/time"),
        (json!({}), "/time"),
        (json!({"time": "2023-06-21T12:00:00Z", "points": 2}), "/points"),
        (json!({"time": "2023-06-21T12:00:00Z", "points": 4097}), "/points"),
        (json!({"time": "2023-06-21T12:00:00Z", "points": -1}), "/points"),
        (json!({"time": "2023-06-21T12:00:00Z", "twilight": "yes"}), "/twilight"),
    ] {
        let problem = assert_problem(&post("/v1/terminator", &body).await, StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(problem["errors"][0]["pointer"], pointer, "{body}: {problem}");
    }
    let problem = assert_problem(
        &post("/v1/terminator", &json!({"time": "2023-06-21T12:00:00Z", "twilite": true})).await,
        StatusCode::UNPROCESSABLE_ENTITY,
    );
    assert_eq!(problem["errors"][0]["pointer"], "/twilite");
    assert!(problem["errors"][0]["message"].as_str().unwrap().contains("did you mean \"twilight\"?"), "{problem}");
}
