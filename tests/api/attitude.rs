//! Attitude solutions: the thesis' protocol against an independent computation,
//! the Figure 26 case, and invariants on random inputs.

use axum::http::StatusCode;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use proptest::prelude::*;
use serde_json::{Value, json};

use satrack::attitude::{Target, angle_between, attitude, from_xzy_deg, to_xzy_deg, zero_attitude};
use satrack::frames::{Earth, EarthRotation, Vector};
use satrack::propagate::StateVector;
use satrack::time::Instant;

use crate::common::*;

const TOLERANCE_DEG: f64 = 1e-9;

fn quaternion(value: &Value) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(f(&value["w"]), f(&value["x"]), f(&value["y"]), f(&value["z"])))
}

fn vector(value: &Value) -> Vector {
    Vector::from(vec3(value))
}

fn deg_between(a: &Vector, b: &Vector) -> f64 {
    angle_between(a, b).to_degrees()
}

/// The reference's numbers for one target, to compare a solution with.
struct Expected<'a> {
    what: String,
    target: &'a Value,
}

impl Expected<'_> {
    /// Compares a solution's pointing with the reference to `tolerance_deg`.
    fn check_pointing(
        &self,
        q_lvlh: UnitQuaternion<f64>,
        q_teme: UnitQuaternion<f64>,
        axes: [Vector; 3],
        xzy: [f64; 3],
        tolerance_deg: f64,
    ) {
        let (what, target) = (&self.what, self.target);
        assert!(q_lvlh.w >= 0.0 && q_teme.w >= 0.0, "{what}: w ≥ 0");
        let d = q_lvlh.angle_to(&quaternion(&target["quaternion_body_to_lvlh"])).to_degrees();
        assert!(d < tolerance_deg, "{what}: q body→LVLH off by {d}°");
        let d = q_teme.angle_to(&quaternion(&target["quaternion_body_to_teme"])).to_degrees();
        assert!(d < tolerance_deg, "{what}: q body→TEME off by {d}°");
        for (axis, ours) in ["x", "y", "z"].iter().zip(&axes) {
            let d = deg_between(ours, &vector(&target["body_axes_teme"][*axis]));
            assert!(d < tolerance_deg, "{what}: body {axis} axis off by {d}°");
        }
        let reference =
            [f(&target["rotations"]["x_deg"]), f(&target["rotations"]["z_deg"]), f(&target["rotations"]["y_deg"])];
        for (a, b) in xzy.iter().zip(reference) {
            assert!(angle_diff_deg(*a, b) < tolerance_deg, "{what}: XZY {xzy:?} vs {reference:?}");
        }
    }
}

/// Quaternions, axes and angles describe one rotation, the slew equals the
/// off-nadir angle, and the rebuilt boresight is on the target.
fn check_consistency(
    what: &str,
    q_lvlh: UnitQuaternion<f64>,
    q_teme: UnitQuaternion<f64>,
    axes: [Vector; 3],
    xzy: [f64; 3],
    off_nadir_deg: f64,
    pointing_error_deg: f64,
) {
    for (k, axis) in axes.iter().enumerate() {
        assert!(deg_between(&(q_teme * Vector3::ith(k, 1.0)), axis) < TOLERANCE_DEG, "{what}: q_teme vs axis {k}");
    }
    let rebuilt = UnitQuaternion::from_rotation_matrix(&from_xzy_deg(xzy));
    assert!(rebuilt.angle_to(&q_lvlh).to_degrees() < TOLERANCE_DEG, "{what}: the XZY angles rebuild the quaternion");
    let slew = q_lvlh * UnitQuaternion::from_rotation_matrix(&zero_attitude()).inverse();
    assert!((slew.angle().to_degrees() - off_nadir_deg).abs() < TOLERANCE_DEG, "{what}: slew ≠ off nadir");
    assert!(pointing_error_deg <= TOLERANCE_DEG, "{what}: pointing error {pointing_error_deg}°");
}

#[tokio::test]
async fn the_thesis_protocol_against_the_independent_reference() {
    let fixture = fixture_json("attitude_reference.json");
    let cases = fixture["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 10);
    let (mut visible, mut hidden) = (0, 0);
    for case in cases {
        let tle = format!("{}\n{}", case["line1"].as_str().unwrap(), case["line2"].as_str().unwrap());
        let earth = if case["earth"] == "wgs84" { Earth::Wgs84 } else { Earth::Sphere };
        let gmst = f(&case["gmst_rad"]);
        let reference_state = StateVector {
            position_km: vector(&case["position_teme_km"]),
            velocity_km_s: vector(&case["velocity_teme_km_s"]),
        };
        for target in case["targets"].as_array().unwrap() {
            let expected = Expected { what: format!("{} / {}", case["name"], target["label"]), target };
            let what = &expected.what;
            let mask = f(&target["min_elevation_deg"]);

            // 1. The attitude computation from the reference's own state and sidereal
            // angle: 1e-9°.
            let solution = attitude(
                &reference_state,
                &EarthRotation::new(gmst),
                Target { lat_deg: f(&target["lat_deg"]), lon_deg: f(&target["lon_deg"]), alt_m: f(&target["alt_m"]) },
                earth,
                mask,
            );
            assert_eq!(Value::Bool(solution.visible), target["visible"], "{what}");
            assert!((solution.off_nadir_deg - f(&target["off_nadir_deg"])).abs() < TOLERANCE_DEG, "{what}: off nadir");
            assert!(
                (solution.central_angle_deg - f(&target["central_angle_deg"])).abs() < TOLERANCE_DEG,
                "{what}: central angle"
            );
            assert!(
                (solution.target_elevation_deg - f(&target["target_elevation_deg"])).abs() < TOLERANCE_DEG,
                "{what}: elevation {} vs {}",
                solution.target_elevation_deg,
                target["target_elevation_deg"]
            );
            assert!((solution.slant_range_km - f(&target["slant_range_km"])).abs() < 1e-9, "{what}: range");
            if let Some(p) = solution.pointing {
                expected.check_pointing(p.body_to_lvlh, p.body_to_teme, p.body_axes_teme, p.xzy_deg, TOLERANCE_DEG);
                check_consistency(
                    what,
                    p.body_to_lvlh,
                    p.body_to_teme,
                    p.body_axes_teme,
                    p.xzy_deg,
                    solution.off_nadir_deg,
                    p.pointing_error_deg,
                );
            }

            // 2. The endpoint, with satrack's own propagation and GMST: python-sgp4 and
            // the crate differ by ~1e-9 km/s in velocity (the LVLH frame turns by
            // ~1e-10 rad) and the reference's GMST carries 1e-11 rad of rounding (1e-8°
            // seen from 400 km); the reference's pointing is then matched to 1e-7°,
            // and the service's own answer is self-consistent to 1e-9°.
            // The reference, as the thesis, takes UT1 = UTC and no polar motion.
            let body = json!({
                "tle": tle, "strict": case["model"] == "sgp4", "model": case["model"], "earth": case["earth"],
                "time": case["time"], "min_elevation_deg": mask, "earth_orientation": "none",
                "target": {"lat_deg": target["lat_deg"], "lon_deg": target["lon_deg"], "alt_m": target["alt_m"]},
            });
            let reply = post("/v1/attitude", &body).await;
            assert_eq!(reply.status, StatusCode::OK, "{what}: {}", String::from_utf8_lossy(&reply.body));
            let ours = reply.json();
            assert_eq!(ours["visible"], target["visible"], "{what}");
            assert!(
                (f(&ours["target_elevation_deg"]) - f(&target["target_elevation_deg"])).abs() < 1e-7,
                "{what}: elevation"
            );
            if target["label"] != "subpoint" {
                assert!(
                    angle_diff_deg(f(&ours["target_azimuth_deg"]), f(&target["target_azimuth_deg"])) < 1e-7,
                    "{what}: azimuth"
                );
            }
            assert!(
                (f(&ours["central_angle_deg"]) - f(&target["central_angle_deg"])).abs() < 1e-7,
                "{what}: central angle"
            );
            assert!((f(&ours["slant_range_km"]) - f(&target["slant_range_km"])).abs() < 1e-6, "{what}: range");
            assert!((f(&ours["off_nadir_deg"]) - f(&target["off_nadir_deg"])).abs() < 1e-7, "{what}: off nadir");
            if ours["visible"] == false {
                assert!(ours.get("quaternion_body_to_lvlh").is_none());
                assert!(ours["reason"].as_str().unwrap().contains("below"));
                hidden += 1;
                continue;
            }
            visible += 1;
            let q_lvlh = quaternion(&ours["quaternion_body_to_lvlh"]);
            let q_teme = quaternion(&ours["quaternion_body_to_teme"]);
            let axes = [
                vector(&ours["body_axes_teme"]["x"]),
                vector(&ours["body_axes_teme"]["y"]),
                vector(&ours["body_axes_teme"]["z"]),
            ];
            let xzy = [f(&ours["rotations"]["x_deg"]), f(&ours["rotations"]["z_deg"]), f(&ours["rotations"]["y_deg"])];
            assert_eq!(ours["rotations"]["sequence"], "XZY");
            expected.check_pointing(q_lvlh, q_teme, axes, xzy, 1e-7);
            check_consistency(
                what,
                q_lvlh,
                q_teme,
                axes,
                xzy,
                f(&ours["off_nadir_deg"]),
                f(&ours["pointing_error_deg"]),
            );
        }
    }
    assert!(visible >= 50, "{visible} visible targets");
    assert!(hidden >= 10, "{hidden} targets out of view");
}

#[tokio::test]
async fn figure_26_is_out_of_view_under_satracks_models() {
    // docs/conventions.md §1: a = 33720 km (n = 1.40273), i = 45°, e = 0.6, other elements 0,
    // epoch 2009 day 314, two hours after epoch, target lon 300° lat 30°.
    let tle = "Figure 26\n1 99999U 06001A 09314.00000000 -.00000000 00000-0 00000+0 0 0015\n2 99999 45.0000 000.0000 6000000 000.0000 000.0000 1.40273000 0018";
    let body = json!({"tle": tle, "strict": false, "model": "kepler", "earth": "sphere", "time": "2009-11-10T02:00:00Z",
                      "target": {"lat_deg": 30, "lon_deg": 300}, "earth_orientation": "none"});
    let reply = post("/v1/attitude", &body).await.json();
    assert_eq!(reply["visible"], false);
    // Those figures are rounded to 0.01°; the independent reference has them exactly.
    assert!((f(&reply["subpoint"]["lat_deg"]) - 40.18).abs() < 0.01, "{reply}");
    assert!((f(&reply["subpoint"]["lon_deg"]) - 43.00).abs() < 0.01, "{reply}");
    let fixture = fixture_json("attitude_reference.json");
    let reference = fixture["cases"].as_array().unwrap().iter().find(|c| c["name"] == "Figure26").unwrap();
    assert!((f(&reply["subpoint"]["lat_deg"]) - f(&reference["subpoint"]["lat_deg"])).abs() < 1e-9);
    assert!((f(&reply["subpoint"]["lon_deg"]) - f(&reference["subpoint"]["lon_deg"])).abs() < 1e-9);
    assert!((f(&reply["central_angle_deg"]) - 80.0).abs() < 0.05);
    assert!((f(&reply["max_central_angle_deg"]) - 77.1).abs() < 0.05);
    assert!(f(&reply["target_elevation_deg"]) < 0.0);
    // On the sphere at 0° the elevation test is the thesis' central-angle test.
    assert!(f(&reply["central_angle_deg"]) > f(&reply["max_central_angle_deg"]));
}

#[tokio::test]
async fn attitude_input_errors() {
    let tle = "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";
    for (body, pointer) in [
        (json!({"tle": tle}), "/target"),
        (json!({"tle": tle, "target": {"lat_deg": 95, "lon_deg": 0}}), "/target/lat_deg"),
        (json!({"tle": tle, "target": {"lat_deg": 0, "lon_deg": 400}}), "/target/lon_deg"),
        (json!({"tle": tle, "target": {"lat_deg": 0, "lon_deg": 0}, "min_elevation_deg": -1}), "/min_elevation_deg"),
        (json!({"tle": tle, "target": {"lat_deg": 0, "lon_deg": 0}, "time": "noon"}), "/time"),
    ] {
        let problem = assert_problem(&post("/v1/attitude", &body).await, StatusCode::UNPROCESSABLE_ENTITY);
        assert!(problem["errors"][0]["pointer"].as_str().unwrap().starts_with(pointer), "{body}: {problem}");
    }
}

#[test]
fn degenerate_cases_are_finite_and_correct() {
    let time = Instant::parse_rfc3339("2000-01-01T12:00:00Z").unwrap();
    // A target exactly at nadir (sphere, under a satellite over the equator at the
    // Greenwich meridian's TEME direction): the zero attitude, zero error.
    let theta = time.gmst_rad();
    let r = Vector::new(7_000.0 * theta.cos(), 7_000.0 * theta.sin(), 0.0);
    let v = Vector::new(-7.5 * theta.sin(), 7.5 * theta.cos(), 0.0);
    let state = StateVector { position_km: r, velocity_km_s: v };
    let solution = attitude(
        &state,
        &EarthRotation::new(theta),
        Target { lat_deg: 0.0, lon_deg: 0.0, alt_m: 0.0 },
        Earth::Sphere,
        0.0,
    );
    let pointing = solution.pointing.unwrap();
    assert!(solution.off_nadir_deg < 1e-9);
    assert!(pointing.xzy_deg.iter().all(|a| a.is_finite() && a.abs() < 1e-9), "{:?}", pointing.xzy_deg);
    assert!(pointing.pointing_error_deg < 1e-9);
    // The XZY singularity (z = ±90°) still decomposes into a rotation that rebuilds.
    for z in [90.0, -90.0] {
        let rotation = from_xzy_deg([30.0, z, 10.0]);
        let angles = to_xzy_deg(&rotation);
        assert!(angles.iter().all(|a| a.is_finite()));
        assert!(from_xzy_deg(angles).angle_to(&rotation).to_degrees() < 1e-9);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    #[test]
    fn xzy_round_trip(x in -179.9f64..179.9, z in -89.9f64..89.9, y in -179.9f64..179.9) {
        let angles = to_xzy_deg(&from_xzy_deg([x, z, y]));
        for (a, b) in angles.iter().zip([x, z, y]) {
            prop_assert!((a - b).abs() < 1e-9, "{:?} vs {:?}", angles, [x, z, y]);
        }
    }

    #[test]
    fn any_visible_target_gets_the_boresight(
        radius in 6_700.0f64..45_000.0,
        sat_lat in -80.0f64..80.0,
        sat_lon in -180.0f64..180.0,
        speed in 2.0f64..9.0,
        heading in 0.0f64..360.0,
        bearing in 0.0f64..360.0,
        fraction in 0.0f64..0.95,
        sphere in any::<bool>(),
        seconds in 0.0f64..1.0e9,
    ) {
        let time = Instant::from_unix_nanos((seconds * 1e9) as i64);
        let gmst = time.gmst_rad();
        let (sl, cl) = sat_lat.to_radians().sin_cos();
        let (so, co) = (sat_lon.to_radians() + gmst).sin_cos();
        let up = Vector::new(cl * co, cl * so, sl);
        let east = Vector::new(-so, co, 0.0);
        let north = up.cross(&east);
        let (sh, ch) = heading.to_radians().sin_cos();
        let state = StateVector { position_km: up * radius, velocity_km_s: (north * ch + east * sh) * speed };
        // A target inside the horizon: along `bearing` at `fraction` of λ from the subpoint.
        let lambda = (6_378.137 / radius).acos() * fraction;
        let (sb, cb) = bearing.to_radians().sin_cos();
        let direction = up * lambda.cos() + (north * cb + east * sb) * lambda.sin();
        let lat = direction.z.asin().to_degrees();
        let lon = (direction.y.atan2(direction.x) - gmst).to_degrees();
        let earth = if sphere { Earth::Sphere } else { Earth::Wgs84 };
        let solution = attitude(&state, &EarthRotation::new(gmst), Target { lat_deg: lat, lon_deg: lon, alt_m: 0.0 }, earth, 0.0);
        prop_assume!(solution.visible);
        let pointing = solution.pointing.unwrap();
        prop_assert!(pointing.pointing_error_deg < 1e-9, "pointing error {}", pointing.pointing_error_deg);
        let target_teme = nalgebra::Rotation3::from_axis_angle(&Vector::z_axis(), gmst)
            * earth.to_ecef(lat, lon, 0.0);
        let d = (target_teme - state.position_km).normalize();
        prop_assert!(deg_between(&(pointing.body_to_teme * Vector::x()), &d) < 1e-9);
        prop_assert!(deg_between(&pointing.body_axes_teme[0], &d) < 1e-9);
    }
}
