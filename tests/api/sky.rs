//! The Sun and the Moon against JPL DE421 (tests/fixtures/sky_reference.json, made
//! by generate_sky.py through Skyfield), and TT against Skyfield's time scale.
//!
//! The tolerances are the requirement (SPEC §5); the worst errors measured over
//! the 300 cases, 1950–2050, are noted at each test and in the `satrack::sky`
//! module documentation.

use satrack::frames::Vector;
use satrack::sky::{self, Body};
use satrack::time::Instant;
use serde_json::Value;

use crate::common::fixture_json;

const CASES: usize = 300;
/// Required accuracy (SPEC §5): direction and RA/Dec, degrees; distance, relative.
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
