//! The Sun and the Moon against JPL DE421 (tests/fixtures/sky_reference.json, made
//! by generate_sky.py through Skyfield), and TT against Skyfield's time scale.
//!
//! The tolerances are the requirement; the worst errors measured over
//! the 300 cases, 1950–2050, are noted at each test and in the `satrack::light::sky`
//! module documentation.

use satrack::frames::Vector;
use satrack::light::sky::{self, Body};
use satrack::time::Instant;
use serde_json::Value;

use crate::common::fixture_json;

const CASES: usize = 300;
/// Required accuracy: direction and RA/Dec, degrees; distance, relative.
const SUN_DEG: f64 = 0.01;
const MOON_DEG: f64 = 0.05;
const DISTANCE_REL: f64 = 1e-3;

fn cases() -> Vec<Value> {
    let document = fixture_json("sky_reference.json");
    let cases = document["cases"].as_array().expect("cases").clone();
    assert_eq!(cases.len(), CASES, "the fixture's case count");
    cases
}

fn time(case: &Value) -> Instant {
    Instant::parse_rfc3339(case["time"].as_str().expect("time")).expect("fixture time")
}

fn num(value: &Value) -> f64 {
    value.as_f64().unwrap_or_else(|| panic!("not a number: {value}"))
}

fn vector(value: &Value) -> Vector {
    let xyz: Vec<f64> = value.as_array().expect("vector").iter().map(num).collect();
    Vector::new(xyz[0], xyz[1], xyz[2])
}

/// The worst errors of one body over all cases, degrees and relative.
#[derive(Default, Debug)]
struct Worst {
    direction_deg: f64,
    right_ascension_deg: f64,
    declination_deg: f64,
    distance_rel: f64,
    compared: usize,
}

fn compare(name: &str, body: fn(Instant) -> Body) -> Worst {
    let mut worst = Worst::default();
    for case in cases() {
        let at = time(&case);
        let ours = body(at);
        let reference = &case[name];
        let direction = vector(&reference["position_teme_km"]);
        let angle = ours.position_teme_km.angle(&direction).to_degrees();
        // RA wraps at 360°; an RA error is a sky angle only times cos δ, but the
        // requirement is on RA itself, so it is compared as is.
        let ra = (ours.right_ascension_deg - num(&reference["right_ascension_deg"]) + 540.0).rem_euclid(360.0) - 180.0;
        let dec = ours.declination_deg - num(&reference["declination_deg"]);
        let distance = num(&reference["distance_km"]);
        let distance_rel = (ours.distance_km - distance).abs() / distance;
        // The vector's own length is the distance too.
        let length_rel = (ours.position_teme_km.norm() - distance).abs() / distance;
        worst.direction_deg = worst.direction_deg.max(angle);
        worst.right_ascension_deg = worst.right_ascension_deg.max(ra.abs());
        worst.declination_deg = worst.declination_deg.max(dec.abs());
        worst.distance_rel = worst.distance_rel.max(distance_rel).max(length_rel);
        worst.compared += 1;
    }
    eprintln!("{name}: worst {worst:?}");
    worst
}

// Measured: direction 0.00020°, RA 0.00022°, Dec 0.00008°, distance 2.4e-6.
#[test]
fn sun_matches_de421_1950_to_2050() {
    let worst = compare("sun", sky::sun);
    assert_eq!(worst.compared, CASES);
    assert!(worst.direction_deg <= SUN_DEG, "Sun direction off by {}°", worst.direction_deg);
    assert!(worst.right_ascension_deg <= SUN_DEG, "Sun RA off by {}°", worst.right_ascension_deg);
    assert!(worst.declination_deg <= SUN_DEG, "Sun Dec off by {}°", worst.declination_deg);
    assert!(worst.distance_rel <= DISTANCE_REL, "Sun distance off by {}", worst.distance_rel);
}

// Measured: direction 0.0033°, RA 0.0036°, Dec 0.0009°, distance 1.2e-4.
#[test]
fn moon_matches_de421_1950_to_2050() {
    let worst = compare("moon", sky::moon);
    assert_eq!(worst.compared, CASES);
    assert!(worst.direction_deg <= MOON_DEG, "Moon direction off by {}°", worst.direction_deg);
    assert!(worst.right_ascension_deg <= MOON_DEG, "Moon RA off by {}°", worst.right_ascension_deg);
    assert!(worst.declination_deg <= MOON_DEG, "Moon Dec off by {}°", worst.declination_deg);
    assert!(worst.distance_rel <= DISTANCE_REL, "Moon distance off by {}", worst.distance_rel);
}

/// TEME is the true-of-date frame turned by the equation of the equinoxes,
/// Δψ cos ε, up to 17″ (0.0047°). The turn is checked on its own: the TEME
/// vector's right ascension minus the one of date must match Skyfield's within
/// 0.3″ (GMST 1982 against IAU 2006 and the truncated nutation leave 0.15″),
/// while a sign error would be off by twice the turn, over 20″ in the cases
/// where it exceeds 10″, which the test requires the fixture to contain.
#[test]
fn teme_turns_by_the_equation_of_the_equinoxes_as_skyfield_does() {
    let wrap = |x: f64| (x + 540.0).rem_euclid(360.0) - 180.0;
    let teme_ra = |v: Vector| v.y.atan2(v.x).to_degrees();
    let (mut compared, mut large) = (0, 0);
    for case in cases() {
        let reference = &case["moon"];
        let ours = sky::moon(time(&case));
        let reference_shift =
            wrap(teme_ra(vector(&reference["position_teme_km"])) - num(&reference["right_ascension_deg"])) * 3600.0;
        let our_shift = wrap(teme_ra(ours.position_teme_km) - ours.right_ascension_deg) * 3600.0;
        assert!(reference_shift.abs() < 17.5, "{}: Skyfield's turn {reference_shift}″", case["time"]);
        assert!(
            (our_shift - reference_shift).abs() < 0.3,
            "{}: turn {our_shift}″, Skyfield {reference_shift}″",
            case["time"]
        );
        compared += 1;
        large += usize::from(reference_shift.abs() > 10.0);
    }
    assert_eq!(compared, CASES);
    assert!(large >= 50, "only {large} cases with a turn over 10″");
}

/// TT from UTC with the whole leap-second table agrees with Skyfield's TT to the
/// float precision of a Julian date (1950–2050; before 1972 both take TAI − UTC = 10 s).
#[test]
fn tt_matches_skyfield() {
    let mut compared = 0;
    for case in cases() {
        let at = time(&case);
        let reference_s = (num(&case["tt_jd"]) - 2_451_545.0) * 86_400.0;
        let ours_s = at.tt_julian_centuries() * 36_525.0 * 86_400.0;
        // A Julian date near 2.4e6 in f64 resolves about 40 µs.
        assert!((ours_s - reference_s).abs() < 1e-4, "{}: TT off by {} s", case["time"], ours_s - reference_s);
        assert!((at.tt_seconds_since_j2000() - reference_s).abs() < 1e-4);
        compared += 1;
    }
    assert_eq!(compared, CASES);
}

/// The angle between two directions given as azimuth and elevation, degrees.
fn separation_deg(az1: f64, el1: f64, az2: f64, el2: f64) -> f64 {
    let unit = |az: f64, el: f64| {
        let (az, el) = (az.to_radians(), el.to_radians());
        Vector::new(el.cos() * az.sin(), el.cos() * az.cos(), el.sin())
    };
    unit(az1, el1).angle(&unit(az2, el2)).to_degrees()
}

/// Worst errors of `/v1/sky` against the fixture, per quantity.
#[derive(Default, Debug)]
struct SkyWorst {
    sun_deg: f64,
    moon_deg: f64,
    distance_rel: f64,
    sun_look_deg: f64,
    moon_look_deg: f64,
    subpoint_deg: f64,
    phase_angle_deg: f64,
    fraction: f64,
    compared: usize,
}

/// `/v1/sky` from the fixture's observer at all 300 instants, against DE421
/// through Skyfield. The observer's azimuth and elevation take the
/// requirement's direction tolerance plus 0.005° for the Earth's rotation
/// (GMST 1982 against the IAU 2006 Earth rotation angle) and the observer's
/// position; the Moon's phase angle the Moon's direction tolerance.
#[tokio::test]
async fn sky_endpoint_matches_de421_from_an_observer() {
    let document = fixture_json("sky_reference.json");
    let observer = document["observer"].clone();
    assert!(observer["lat_deg"].is_number(), "the fixture's observer");
    let mut worst = SkyWorst::default();
    for case in cases() {
        let reply =
            crate::common::post("/v1/sky", &serde_json::json!({"time": case["time"], "observer": observer})).await;
        assert_eq!(reply.status, axum::http::StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
        let answer = reply.json();
        let gmst = time(&case).gmst_rad();
        for (name, direction_worst, look_worst) in [
            ("sun", &mut worst.sun_deg, &mut worst.sun_look_deg),
            ("moon", &mut worst.moon_deg, &mut worst.moon_look_deg),
        ] {
            let (ours, reference) = (&answer[name], &case[name]);
            let teme = vector(&reference["position_teme_km"]);
            *direction_worst = direction_worst.max(vector(&ours["position_teme_km"]).angle(&teme).to_degrees());
            let distance = num(&reference["distance_km"]);
            worst.distance_rel = worst.distance_rel.max((num(&ours["distance_km"]) - distance).abs() / distance);
            let look = &reference["observer"];
            *look_worst = look_worst.max(separation_deg(
                num(&ours["azimuth_deg"]),
                num(&ours["elevation_deg"]),
                num(&look["azimuth_deg"]),
                num(&look["elevation_deg"]),
            ));
            // Below a body at distance d the WGS84 normal points at it, so the
            // subpoint's geodetic latitude is within the parallax
            // (R / d: 0.0024° for the Sun, 1° for the Moon) of the latitude of
            // its direction; the longitude is its Greenwich hour angle, negated.
            if name == "sun" {
                let lat = teme.z.atan2(teme.x.hypot(teme.y)).to_degrees();
                let lon = (teme.y.atan2(teme.x) - gmst).to_degrees();
                let subpoint = &ours["subpoint"];
                worst.subpoint_deg = worst
                    .subpoint_deg
                    .max((num(&subpoint["lat_deg"]) - lat).abs())
                    .max(crate::common::angle_diff_deg(num(&subpoint["lon_deg"]), lon));
            }
        }
        let moon = &case["moon"];
        worst.phase_angle_deg =
            worst.phase_angle_deg.max((num(&answer["moon"]["phase_angle_deg"]) - num(&moon["phase_angle_deg"])).abs());
        worst.fraction = worst
            .fraction
            .max((num(&answer["moon"]["illuminated_fraction"]) - num(&moon["illuminated_fraction"])).abs());
        worst.compared += 1;
    }
    eprintln!("/v1/sky: worst {worst:?}");
    assert_eq!(worst.compared, CASES);
    assert!(worst.sun_deg <= SUN_DEG && worst.moon_deg <= MOON_DEG, "{worst:?}");
    assert!(worst.distance_rel <= DISTANCE_REL, "{worst:?}");
    assert!(worst.sun_look_deg <= SUN_DEG + 0.005, "{worst:?}");
    assert!(worst.moon_look_deg <= MOON_DEG + 0.005, "{worst:?}");
    assert!(worst.subpoint_deg <= SUN_DEG, "{worst:?}");
    assert!(worst.phase_angle_deg <= MOON_DEG, "{worst:?}");
    // (1 + cos i) / 2 changes by at most sin(i) / 2 · Δi.
    assert!(worst.fraction <= (MOON_DEG / 2.0).to_radians(), "{worst:?}");
}

#[tokio::test]
async fn sky_without_an_observer_has_no_look_angles_and_bad_input_is_422() {
    use axum::http::StatusCode;
    use serde_json::json;
    let reply = crate::common::post("/v1/sky", &json!({"time": "2024-03-25T07:00:00Z"})).await;
    assert_eq!(reply.status, StatusCode::OK);
    let answer = reply.json();
    for name in ["sun", "moon"] {
        assert!(answer[name]["right_ascension_deg"].is_number() && answer[name]["subpoint"]["lat_deg"].is_number());
        assert!(answer[name].get("azimuth_deg").is_none() && answer[name].get("elevation_deg").is_none());
    }
    // The full Moon of 2024-03-25, 07:00 UTC.
    assert!(num(&answer["moon"]["illuminated_fraction"]) > 0.99, "{answer}");
    for (body, pointer, says) in [
        (json!({"time": "1949-12-31T23:59:59Z"}), "/time", "1950-2050"),
        (json!({"time": "2051-01-01T00:00:00Z"}), "/time", "1950-2050"),
        (json!({"time": "2024-02-30T00:00:00Z"}), "/time", "RFC 3339"),
        (
            json!({"time": "2024-03-25T07:00:00Z", "observer": {"lat_deg": 91, "lon_deg": 0}}),
            "/observer/lat_deg",
            "[-90, 90]",
        ),
        (
            json!({"time": "2024-03-25T07:00:00Z", "observr": {"lat_deg": 0, "lon_deg": 0}}),
            "/observr",
            "did you mean \"observer\"?",
        ),
        (
            json!({"time": "2024-03-25T07:00:00Z", "observer": {"lat_deg": 0, "lon_deg": 0, "altitude_m": 3}}),
            "/observer/altitude_m",
            "did you mean \"alt_m\"?",
        ),
    ] {
        let problem = crate::common::assert_problem(
            &crate::common::post("/v1/sky", &body).await,
            StatusCode::UNPROCESSABLE_ENTITY,
        );
        let error = &problem["errors"][0];
        assert_eq!(error["pointer"], pointer, "{body}: {problem}");
        assert!(error["message"].as_str().unwrap().contains(says), "{body}: {problem}");
    }
}
