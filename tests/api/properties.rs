//! Invariants that hold for any input, checked on random ones.

use proptest::prelude::*;

use satrack::frames::{ecef_to_geodetic, geodetic_to_ecef};
use satrack::time::Instant;

/// IAU-82 mean sidereal day: 86400 s / (1 + 8640184.812866 s / 3155760000 s).
const SIDEREAL_DAY_S: f64 = 86_400.0 / (1.0 + 8_640_184.812_866 / 3_155_760_000.0);

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2_000))]

    #[test]
    fn geodetic_round_trip_at_any_altitude(
        lat in -90.0f64..=90.0,
        lon in -180.0f64..180.0,
        alt_km in prop_oneof![-1.0f64..10.0, 10.0f64..2_000.0, 2_000.0f64..50_000.0, 50_000.0f64..500_000.0, 500_000.0f64..2_000_000.0],
    ) {
        let back = ecef_to_geodetic(&geodetic_to_ecef(lat, lon, alt_km));
        prop_assert!((back.alt_km - alt_km).abs() < 1e-6, "height {} vs {}", back.alt_km, alt_km);
        prop_assert!((back.lat_deg - lat).abs() < 1e-9, "latitude {} vs {}", back.lat_deg, lat);
        if lat.abs() < 90.0 - 1e-9 {
            let dlon = (back.lon_deg - lon).rem_euclid(360.0);
            prop_assert!(dlon.min(360.0 - dlon) < 1e-9, "longitude {} vs {}", back.lon_deg, lon);
        }
    }

    #[test]
    fn poles_round_trip(north in any::<bool>(), alt_km in -1.0f64..500_000.0) {
        let lat = if north { 90.0 } else { -90.0 };
        let back = ecef_to_geodetic(&geodetic_to_ecef(lat, 0.0, alt_km));
        prop_assert!((back.alt_km - alt_km).abs() < 1e-6);
        prop_assert!((back.lat_deg - lat).abs() < 1e-9);
    }

    #[test]
    fn gmst_advances_two_pi_per_sidereal_day(seconds in -1.0e9f64..3.0e9) {
        let t = Instant::from_unix_nanos((seconds * 1e9) as i64);
        let later = t.checked_add_seconds(SIDEREAL_DAY_S).unwrap();
        let d = (later.gmst_rad() - t.gmst_rad()).rem_euclid(std::f64::consts::TAU);
        prop_assert!(d.min(std::f64::consts::TAU - d) < 1e-8, "GMST changed by {} rad in a sidereal day", d);
        prop_assert!((0.0..std::f64::consts::TAU).contains(&t.gmst_rad()));
    }
}

/// The element-set parser faces the internet: no input may panic it (these run
/// in debug builds, where the `sgp4` crate's arithmetic overflows would panic),
/// and whatever it accepts must propagate without panicking either.
mod parser {
    use proptest::prelude::*;

    use satrack::elements::{parse_catalog, parse_omm, parse_tle};
    use satrack::propagate::{Model, Propagator};

    const L1: &str = "1 25544U 98067A   08264.51782528 -.00002182  00000-0 -11606-4 0  2927";
    const L2: &str = "2 25544  51.6416 247.4627 0006703 130.5360 325.0288 15.72125391563537";

    fn exercise(text: &str) {
        for strict in [true, false] {
            if let Ok(set) = parse_tle(text, strict) {
                for model in [Model::Sgp4, Model::Kepler] {
                    if let Ok(propagator) = Propagator::new(&set, model) {
                        for offset_s in [0.0, 5_400.0, -86_400.0, 3.0e8] {
                            if let Some(time) = set.epoch.checked_add_seconds(offset_s) {
                                let _ = propagator.at(time);
                            }
                        }
                    }
                }
            }
            let _ = parse_catalog(text, strict);
        }
    }

    /// Printable ASCII, digits, signs, blanks and a few troublemakers.
    fn tle_char() -> impl Strategy<Value = char> {
        prop_oneof![
            8 => prop::char::range(' ', '~'),
            2 => prop::sample::select(vec!['0', '9', '-', '+', '.', ' ', 'N', 'a', 'I', 'O']),
            1 => any::<char>(),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(3_000))]

        #[test]
        fn arbitrary_text_never_panics(text in "\\PC{0,300}") {
            exercise(&text);
        }

        #[test]
        fn mutated_tles_never_panic(
            edits in prop::collection::vec((0usize..140, tle_char(), 0u8..3), 1..6),
            name in prop::option::of("[ -~]{0,30}"),
        ) {
            let mut chars: Vec<char> = format!("{L1}\n{L2}").chars().collect();
            for (position, c, kind) in edits {
                let i = position % (chars.len() + 1);
                match kind {
                    0 if i < chars.len() => chars[i] = c,
                    1 => chars.insert(i, c),
                    _ if i < chars.len() => { chars.remove(i); }
                    _ => {}
                }
            }
            let text: String = chars.into_iter().collect();
            exercise(&text);
            if let Some(name) = name {
                exercise(&format!("{name}\n{text}"));
            }
        }

        #[test]
        fn random_numbers_in_valid_columns_never_panic(
            inclination in prop_oneof![0.0f64..180.0, -1e9f64..1e9],
            eccentricity in 0u32..10_000_000,
            mean_motion in prop_oneof![0.0f64..20.0, 0.0f64..100.0, Just(0.00001)],
            day in 0.0f64..400.0,
            bstar_mantissa in 0u32..100_000,
            bstar_exponent in -9i32..10,
        ) {
            let line1 = format!("1 25544U 98067A   08{day:012.8} -.00002182  00000-0 {bstar_mantissa:05}{bstar_exponent:+} 0  292");
            let line2 = format!("2 25544 {inclination:8.4} 247.4627 {eccentricity:07} 130.5360 325.0288 {mean_motion:11.8}56353");
            exercise(&format!("{}\n{}", crate::common::with_checksum(&line1), crate::common::with_checksum(&line2)));
        }

        #[test]
        fn random_omm_objects_never_panic(
            mean_motion in prop_oneof![-1.0f64..20.0, Just(f64::MAX), Just(1e-300)],
            eccentricity in -0.5f64..1.5,
            year in 1800i32..2300,
            norad in prop_oneof![Just(serde_json::json!(25544)), Just(serde_json::json!("25544")), Just(serde_json::json!(-1)), Just(serde_json::json!(1e20))],
            epoch_suffix in prop::sample::select(vec!["", "Z", ".5", "x", "T"]),
        ) {
            let omm = serde_json::json!({
                "EPOCH": format!("{year:04}-07-04T11:36:21{epoch_suffix}"), "MEAN_MOTION": mean_motion,
                "ECCENTRICITY": eccentricity, "INCLINATION": 51.6, "RA_OF_ASC_NODE": 10.0,
                "ARG_OF_PERICENTER": 20.0, "MEAN_ANOMALY": 30.0, "NORAD_CAT_ID": norad, "BSTAR": 1e-4,
            });
            if let Ok(set) = parse_omm(&omm.to_string()) {
                for model in [Model::Sgp4, Model::Kepler] {
                    if let Ok(propagator) = Propagator::new(&set, model) {
                        let _ = propagator.at(set.epoch);
                    }
                }
            }
        }
    }
}
