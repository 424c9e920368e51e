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
        alt_km in prop_oneof![-1.0f64..10.0, 10.0f64..2_000.0, 2_000.0f64..50_000.0, 50_000.0f64..500_000.0],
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
