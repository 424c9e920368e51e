//! What is overhead (N2YO's "above"): `/v1/positions` with an observer, against
//! every set of the real catalog propagated alone.

use axum::http::StatusCode;
use serde_json::{Value, json};

use satrack::elements::parse_tle;
use satrack::frames::{Earth, EarthOrientation, LookAngles, Site};
use satrack::light::shadow::{EarthShadow, Illumination};
use satrack::propagate::{Model, Opsmode, Propagator};
use satrack::time::Instant;

use crate::common::*;

const TIME: &str = "2023-07-05T12:00:00Z";
/// Porto Alegre, where the thesis was written.
const LAT_DEG: f64 = -30.0346;
const LON_DEG: f64 = -51.2177;
const ALT_M: f64 = 10.0;

/// The real catalog with a set whose checksum is wrong and one 18 years from
/// its epoch appended: the sets, one text each.
fn sets() -> Vec<String> {
    let catalog = fixture_text("catalog/active-2023-07-04.txt");
    let lines: Vec<&str> = catalog.lines().collect();
    let mut sets: Vec<String> = lines.chunks(3).map(|set| set.join("\n")).collect();
    sets.push("BROKEN\n1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404578".into());
    sets.push("1 28872U 05037B   05333.02012661  .25992681  00000-0  24476-3 0  1534\n2 28872  96.4736 157.9986 0303955 244.0492 110.6523 16.46015938 10708".into());
    sets
}

/// Each set propagated alone to `TIME` and seen from the station: its index and
/// look angles, or its index and nothing when it fails.
fn brute_force(sets: &[String]) -> Vec<(usize, Option<(LookAngles, Illumination)>)> {
    let time = Instant::parse_rfc3339(TIME).unwrap();
    // As the service sees it by default: ITRF under the IERS series.
    let site = Site::new(Earth::Wgs84, LAT_DEG, LON_DEG, ALT_M)
        .with_orientation(EarthOrientation::Iers(satrack::eop::built_in()));
    let sun = satrack::light::sky::sun(time).position_teme_km;
    sets.iter()
        .enumerate()
        .map(|(index, text)| {
            let seen = parse_tle(text, true).ok().and_then(|set| {
                let propagator = Propagator::new(&set, Model::Sgp4)
                    .ok()?
                    .with_opsmode(Opsmode::Afspc)
                    .with_max_days_from_epoch(3650.0);
                let state = propagator.at(time).ok()?;
                let (r, v) = site.rotation(time).teme_to_ecef(&state.position_km, &state.velocity_km_s);
                Some((
                    site.look_angles(&r, &v),
                    Illumination::of(EarthShadow::Ellipsoid.sunlit_fraction(&state.position_km, &sun)),
                ))
            });
            (index, seen)
        })
        .collect()
}

async fn overhead(sets: &[String], min_elevation_deg: Option<f64>) -> Value {
    let mut body = json!({"tle": sets.join("\n"), "time": TIME,
        "observer": {"lat_deg": LAT_DEG, "lon_deg": LON_DEG, "alt_m": ALT_M}});
    if let Some(mask) = min_elevation_deg {
        body["min_elevation_deg"] = json!(mask);
    }
    let reply = post("/v1/positions", &body).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body[..reply.body.len().min(500)]));
    assert_eq!(reply.content_type, "application/geo+json");
    reply.json()
}

#[tokio::test]
async fn overhead_is_every_set_seen_alone_sorted_by_elevation() {
    let sets = sets();
    assert_eq!(sets.len(), 8_111);
    let reference = brute_force(&sets);
    let failed: Vec<usize> = reference.iter().filter(|(_, seen)| seen.is_none()).map(|&(i, _)| i).collect();
    assert!(failed.contains(&8_109) && failed.contains(&8_110), "{failed:?}");
    let mut seen: Vec<(usize, LookAngles, Illumination)> =
        reference.iter().filter_map(|&(i, seen)| seen.map(|(look, lit)| (i, look, lit))).collect();
    seen.sort_by(|a, b| b.1.elevation_deg.total_cmp(&a.1.elevation_deg).then(a.0.cmp(&b.0)));
    for mask in [None, Some(0.0), Some(10.0), Some(-5.0), Some(89.0)] {
        let expected: Vec<_> =
            seen.iter().filter(|(_, look, _)| mask.is_none_or(|m| look.elevation_deg >= m)).collect();
        let collection = overhead(&sets, mask).await;
        let features = collection["features"].as_array().unwrap();
        assert_eq!(features.len(), expected.len(), "mask {mask:?}");
        assert_eq!(collection["count"], expected.len());
        if mask == Some(10.0) {
            assert!(expected.len() > 50, "{} above 10°", expected.len());
        }
        for (feature, (index, look, lit)) in features.iter().zip(&expected) {
            let p = &feature["properties"];
            assert_eq!(p["index"], *index, "mask {mask:?}: out of order");
            assert!((f(&p["elevation_deg"]) - look.elevation_deg).abs() < 1e-9, "{index}");
            assert!(angle_diff_deg(f(&p["azimuth_deg"]), look.azimuth_deg) < 1e-9, "{index}");
            assert!((f(&p["range_km"]) - look.range_km).abs() < 1e-6, "{index}");
            assert!((f(&p["range_rate_km_s"]) - look.range_rate_km_s).abs() < 1e-9, "{index}");
            let illumination = match lit {
                Illumination::Sunlit => "sunlit",
                Illumination::Penumbra => "penumbra",
                Illumination::Umbra => "umbra",
            };
            assert_eq!(p["illumination"], illumination, "{index}");
        }
        // Every failed set is listed, in catalog order, with its reason.
        let errors = collection["errors"].as_array().unwrap();
        let listed: Vec<usize> = errors.iter().map(|e| e["index"].as_u64().unwrap() as usize).collect();
        assert_eq!(listed, failed, "mask {mask:?}");
        let reason = |index: usize| errors.iter().find(|e| e["index"] == index).unwrap()["reason"].as_str().unwrap();
        assert!(reason(8_109).contains("checksum"));
        assert!(reason(8_110).contains("days from"), "{}", reason(8_110));
    }
}

#[tokio::test]
async fn overhead_has_both_lit_and_shadowed_satellites() {
    // Noon in Porto Alegre: the satellites above are sunlit, and some on the
    // far side of the Earth are in its shadow.
    let collection = overhead(&sets(), None).await;
    let features = collection["features"].as_array().unwrap();
    let lit = |state: &str| features.iter().filter(|f| f["properties"]["illumination"] == state).count();
    assert!(lit("sunlit") > 1_000 && lit("umbra") > 1_000, "{} sunlit, {} umbra", lit("sunlit"), lit("umbra"));
    let first = &features[0]["properties"];
    assert_eq!(first["illumination"], "sunlit");
    assert!(f(&first["sunlit_fraction"]) == 1.0);
}

#[tokio::test]
async fn overhead_with_a_frequency_has_the_doppler_of_every_satellite() {
    const C_KM_S: f64 = 299_792.458;
    let f0 = 437.8e6;
    let body = json!({"tle": sets().join("\n"), "time": TIME, "min_elevation_deg": 0, "frequency_hz": f0,
        "observer": {"lat_deg": LAT_DEG, "lon_deg": LON_DEG, "alt_m": ALT_M}});
    let reply = post("/v1/positions", &body).await;
    assert_eq!(reply.status, StatusCode::OK);
    let collection = reply.json();
    let features = collection["features"].as_array().unwrap();
    assert!(features.len() > 300);
    let (mut approaching, mut receding) = (0, 0);
    for feature in features {
        let p = &feature["properties"];
        let rate = f(&p["range_rate_km_s"]);
        let factor = 1.0 - rate / C_KM_S;
        assert!((f(&p["doppler_factor"]) - factor).abs() < 1e-15, "{p}");
        assert!((f(&p["doppler_shift_hz"]) - -f0 * rate / C_KM_S).abs() < 1e-6, "{p}");
        assert!((f(&p["received_frequency_hz"]) - f0 * factor).abs() < 1e-6, "{p}");
        assert!((f(&p["uplink_frequency_hz"]) - f0 / factor).abs() < 1e-6, "{p}");
        if rate < 0.0 {
            assert!(f(&p["received_frequency_hz"]) > f0 && f(&p["uplink_frequency_hz"]) < f0);
            approaching += 1;
        } else {
            receding += 1;
        }
    }
    assert!(approaching > 100 && receding > 100, "{approaching} approaching, {receding} receding");
    // Without a frequency there is no Doppler.
    let plain = overhead(&sets(), Some(0.0)).await;
    assert!(plain["features"][0]["properties"].get("doppler_shift_hz").is_none());
}

#[tokio::test]
async fn overhead_input_errors() {
    let iss = "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";
    let observer = json!({"lat_deg": 0, "lon_deg": 0});
    for (body, pointer, says) in [
        (json!({"tle": iss, "time": TIME, "min_elevation_deg": 10}), "/min_elevation_deg", "needs an observer"),
        (
            json!({"tle": iss, "time": TIME, "observer": observer, "min_elevation_deg": 90.5}),
            "/min_elevation_deg",
            "[-90, 90]",
        ),
        (
            json!({"tle": iss, "time": TIME, "observer": observer, "min_elevation_deg": -91}),
            "/min_elevation_deg",
            "[-90, 90]",
        ),
        (
            json!({"tle": iss, "time": TIME, "observer": {"lat_deg": 91, "lon_deg": 0}}),
            "/observer/lat_deg",
            "[-90, 90]",
        ),
        (
            json!({"tle": iss, "time": TIME, "observer": {"lat_deg": 0, "lon_deg": 361}}),
            "/observer/lon_deg",
            "[-180, 360]",
        ),
    ] {
        let problem = assert_problem(&post("/v1/positions", &body).await, StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(problem["errors"][0]["pointer"], pointer, "{problem}");
        assert!(problem["detail"].as_str().unwrap().contains(says), "{problem}");
    }
    // A mask no number is (1e400) or of the wrong type never reaches the work.
    let reply = post_raw(
        "/v1/positions",
        "application/json",
        format!(r#"{{"tle": "{}", "time": "{TIME}", "observer": {{"lat_deg": 0, "lon_deg": 0}}, "min_elevation_deg": "high"}}"#, iss.replace('\n', "\\n")),
    )
    .await;
    assert!(reply.status.is_client_error(), "{}", reply.status);
}
