//! Passes against an independent reference (a 2 s scan with bisection on the
//! reference chain, tests/fixtures/generate_passes.py), and where Skyfield errs.

use axum::http::StatusCode;
use serde_json::{Value, json};

use satrack::elements::{ElementSet, parse_tle};
use satrack::ephemeris::ephemeris;
use satrack::frames::{Earth, EarthOrientation, Site};
use satrack::passes::{Horizon, passes};
use satrack::propagate::{Model, Propagator};
use satrack::time::{Instant, time_grid};

use crate::common::*;

fn seconds_between(a: &Value, b: &Value) -> f64 {
    let t = |v: &Value| Instant::parse_rfc3339(v.as_str().unwrap()).unwrap();
    t(a).seconds_since(t(b))
}

#[tokio::test]
async fn passes_match_the_reference() {
    let fixture = fixture_json("passes_reference.json");
    let stations = fixture["stations"].as_array().unwrap();
    let cases = fixture["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 24);
    let (mut compared, mut grazing) = (0, 0);
    let (mut worst_aos_los, mut worst_tca, mut worst_elevation) = (0.0f64, 0.0f64, 0.0f64);
    for case in cases {
        let station = stations.iter().find(|s| s["name"] == case["station"]).unwrap();
        let body = json!({
            "tle": format!("{}\n{}", case["line1"].as_str().unwrap(), case["line2"].as_str().unwrap()),
            "observer": {"lat_deg": station["lat_deg"], "lon_deg": station["lon_deg"], "alt_m": station["alt_m"]},
            "start": fixture["window"]["start"], "duration_s": 3 * 86_400, "min_elevation_deg": case["min_elevation_deg"],
        });
        let reply = post("/v1/passes", &body).await;
        assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
        let ours = reply.json();
        let what = format!("{} over {} at {}°", case["name"], case["station"], case["min_elevation_deg"]);
        let ours = ours["passes"].as_array().unwrap();
        let reference = case["passes"].as_array().unwrap();
        assert_eq!(ours.len(), reference.len(), "{what}: pass count");
        for (a, b) in ours.iter().zip(reference) {
            for flag in ["aos_at_window_start", "los_at_window_end"] {
                assert_eq!(a[flag], b[flag], "{what}: {flag}");
            }
            let d_aos = seconds_between(&a["aos"], &b["aos"]).abs();
            let d_los = seconds_between(&a["los"], &b["los"]).abs();
            let d_tca = seconds_between(&a["tca"], &b["tca"]).abs();
            let d_el = (f(&a["max_elevation_deg"]) - f(&b["max_elevation_deg"])).abs();
            assert!(d_aos <= 0.1 && d_los <= 0.1, "{what}: AOS/LOS off by {d_aos} / {d_los} s");
            assert!(d_tca <= 1.0, "{what}: TCA off by {d_tca} s");
            assert!(d_el <= 0.01, "{what}: max elevation off by {d_el}°");
            assert!(angle_diff_deg(f(&a["aos_azimuth_deg"]), f(&b["aos_azimuth_deg"])) < 0.01, "{what}: AOS azimuth");
            assert!(angle_diff_deg(f(&a["los_azimuth_deg"]), f(&b["los_azimuth_deg"])) < 0.01, "{what}: LOS azimuth");
            assert!((f(&a["duration_s"]) - f(&b["duration_s"])).abs() <= 0.2);
            worst_aos_los = worst_aos_los.max(d_aos).max(d_los);
            worst_tca = worst_tca.max(d_tca);
            worst_elevation = worst_elevation.max(d_el);
            if f(&b["max_elevation_deg"]) - f(&case["min_elevation_deg"]) < 1.0 {
                grazing += 1;
            }
            compared += 1;
        }
    }
    assert!(compared >= 250, "{compared} passes");
    assert!(grazing >= 5, "{grazing} grazing passes");
    eprintln!(
        "passes: {compared} compared; worst AOS/LOS {worst_aos_los:.2e} s, TCA {worst_tca:.2e} s, elevation {worst_elevation:.2e}°"
    );
}

#[tokio::test]
async fn where_skyfield_merges_two_molniya_passes_satrack_does_not() {
    // Skyfield's find_events looks for rise and set only at the maxima, their
    // midpoints and the window ends, and merges MERIDIAN 7's last two passes over
    // Svalbard (its set at 2023-07-06T21:32 and rise at 23:22 are missed).
    let fixture = fixture_json("passes_reference.json");
    let case = fixture["cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["norad_id"] == 40296 && c["station"] == "Svalbard" && c["min_elevation_deg"] == 0.0)
        .unwrap();
    assert_eq!(case["skyfield"]["passes"], 6);
    assert_eq!(case["passes"].as_array().unwrap().len(), 7);
    let body = json!({
        "tle": format!("{}\n{}", case["line1"].as_str().unwrap(), case["line2"].as_str().unwrap()),
        "observer": {"lat_deg": 78.2298, "lon_deg": 15.4078, "alt_m": 500},
        "start": "2023-07-04T00:00:00Z", "duration_s": 3 * 86_400,
    });
    let ours = post("/v1/passes", &body).await.json();
    let ours = ours["passes"].as_array().unwrap();
    assert_eq!(ours.len(), 7);
    assert!(ours[6]["los_at_window_end"] == true && ours[5]["los_at_window_end"] == false);
}

#[test]
fn multi_peaked_molniya_passes_have_their_highest_peak_as_tca() {
    // Over an equatorial station a Molniya's elevation can peak twice in one pass.
    // Against a brute-force 1 s scan of the same chain: the same intervals, and TCA
    // at the highest sample.
    let text = "1 40296U 14069A   23185.47041009 -.00000155  00000+0  00000+0 0  9995\n2 40296  63.6127 339.5984 7126346 273.6989  14.7283  2.00604662 63585";
    let set = parse_tle(text, true).unwrap();
    let propagator = Propagator::new(&set, Model::Sgp4).unwrap();
    let start = Instant::parse_rfc3339("2023-07-04T00:00:00Z").unwrap();
    let stop = start.checked_add_seconds(86_400.0).unwrap();
    for lon in [-150.0, -120.0, -90.0, -60.0] {
        let site = Site::new(Earth::Wgs84, 0.0, lon, 0.0);
        let found = passes(&set, &propagator, &site, start, stop, &Horizon::flat(5.0)).unwrap();
        let times = time_grid(start, stop, 1.0, 100_000).unwrap();
        let scan = ephemeris(&propagator, &times, Earth::Wgs84, EarthOrientation::None, Some(&site)).unwrap();
        let above: Vec<bool> = scan.iter().map(|p| p.look.unwrap().elevation_deg >= 5.0).collect();
        let rises = above.windows(2).filter(|w| !w[0] && w[1]).count() + usize::from(above[0]);
        assert_eq!(found.len(), rises, "lon {lon}");
        for pass in &found {
            let inside = scan.iter().filter(|p| p.time >= pass.aos && p.time <= pass.los);
            let best = inside.map(|p| p.look.unwrap().elevation_deg).fold(f64::MIN, f64::max);
            assert!(
                pass.max_elevation_deg >= best - 1e-6,
                "lon {lon}: TCA {} below a sample at {best}",
                pass.max_elevation_deg
            );
            assert!(pass.max_elevation_deg <= best + 0.01);
        }
    }
}

#[tokio::test]
async fn pass_request_limits() {
    let tle = "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";
    for (body, pointer) in [
        (json!({"tle": tle, "observer": {"lat_deg": 0, "lon_deg": 0}, "duration_s": 15 * 86_400}), "/duration_s"),
        (json!({"tle": tle, "observer": {"lat_deg": 0, "lon_deg": 0}, "duration_s": -1}), "/duration_s"),
        (json!({"tle": tle, "observer": {"lat_deg": 0, "lon_deg": 0}, "min_elevation_deg": 95}), "/min_elevation_deg"),
        (json!({"tle": tle}), "/observer"),
    ] {
        let problem = assert_problem(&post("/v1/passes", &body).await, StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(problem["errors"][0]["pointer"], pointer, "{body}");
    }
}

/// Checks `passes` against a brute-force scan of the same chain every `scan_s`:
/// every visible sample lies in a pass found, and every pass found longer than
/// two scan steps holds a visible sample. False, with nothing checked, when the
/// scan meets an error (a decay).
fn assert_no_pass_lost(set: &ElementSet, site: &Site, start: Instant, days: f64, scan_s: f64) -> bool {
    let stop = start.checked_add_seconds(days * 86_400.0).unwrap();
    let times = time_grid(start, stop, scan_s, 100_000).unwrap();
    let propagator = Propagator::new(set, Model::Sgp4).unwrap();
    let Ok(scan) = ephemeris(&propagator, &times, Earth::Wgs84, EarthOrientation::None, Some(site)) else {
        return false;
    };
    let found = passes(set, &propagator, site, start, stop, &Horizon::flat(0.0)).unwrap();
    for point in scan.iter().filter(|p| p.look.unwrap().elevation_deg > 0.0) {
        assert!(
            found.iter().any(|p| p.aos <= point.time && point.time <= p.los),
            "{}: visible at {} outside every pass",
            set.norad_id(),
            point.time
        );
    }
    for pass in found.iter().filter(|p| p.los.seconds_since(p.aos) > 2.0 * scan_s) {
        assert!(
            scan.iter().any(|p| p.time >= pass.aos && p.time <= pass.los && p.look.unwrap().elevation_deg >= 0.0),
            "{}: empty pass",
            set.norad_id()
        );
    }
    true
}

#[test]
fn skipping_out_of_view_stretches_loses_no_pass() {
    // Every 200th object of the real catalog over Porto Alegre for a day, against
    // a brute-force 10 s scan.
    let catalog = satrack::elements::parse_catalog(&fixture_text("catalog/active-2023-07-04.txt"), true);
    let site = Site::new(Earth::Wgs84, -30.0346, -51.2177, 10.0);
    let start = Instant::parse_rfc3339("2023-07-05T00:00:00Z").unwrap();
    let mut checked = 0;
    for entry in catalog.iter().step_by(200) {
        checked += usize::from(assert_no_pass_lost(entry.result.as_ref().unwrap(), &site, start, 1.0, 10.0));
    }
    assert!(checked >= 40);
}

#[test]
fn passes_shorter_than_a_step_have_their_peak() {
    // Grazing passes over Porto Alegre from the real catalog that last 8–28 s,
    // less than one search step, so that no sample falls inside them: their
    // maximum elevation and TCA against a 0.01 s scan between AOS and LOS.
    let catalog = satrack::elements::parse_catalog(&fixture_text("catalog/active-2023-07-04.txt"), true);
    let site = Site::new(Earth::Wgs84, -30.0346, -51.2177, 10.0);
    let start = Instant::parse_rfc3339("2023-07-05T00:00:00Z").unwrap();
    let stop = start.checked_add_seconds(86_400.0).unwrap();
    let mut checked = 0;
    for norad_id in [43752, 43785, 46138, 47167, 47280, 48782] {
        let set = catalog.iter().filter_map(|e| e.result.as_ref().ok()).find(|s| s.norad_id() == norad_id).unwrap();
        let propagator = Propagator::new(set, Model::Sgp4).unwrap();
        let step = satrack::search::search_step_s(set);
        for pass in passes(set, &propagator, &site, start, stop, &Horizon::flat(0.0)).unwrap() {
            if pass.los.seconds_since(pass.aos) >= step {
                continue;
            }
            let times = time_grid(pass.aos, pass.los, 0.01, 100_000).unwrap();
            let scan = ephemeris(&propagator, &times, Earth::Wgs84, EarthOrientation::None, Some(&site)).unwrap();
            let peak = scan
                .iter()
                .max_by(|a, b| a.look.unwrap().elevation_deg.total_cmp(&b.look.unwrap().elevation_deg))
                .unwrap();
            let d_el = pass.max_elevation_deg - peak.look.unwrap().elevation_deg;
            assert!((-1e-9..1e-6).contains(&d_el), "{norad_id}: max elevation off by {d_el}°");
            let d_tca = pass.tca.seconds_since(peak.time).abs();
            assert!(d_tca <= 0.02, "{norad_id}: TCA off by {d_tca} s");
            checked += 1;
        }
    }
    assert!(checked >= 6, "{checked} short passes");
}

#[test]
fn skipping_stays_sound_years_from_the_epoch() {
    // Lunisolar perturbations move deep-space orbits far from their element
    // sets' shape within years (26464's distance grows 16% past its epoch apogee
    // within three years), so the skipping bound comes from the osculating orbit
    // in the window. Deep-space objects three years after their epochs, over
    // Porto Alegre and Svalbard for three days, against a 60 s scan.
    let catalog = satrack::elements::parse_catalog(&fixture_text("catalog/active-2023-07-04.txt"), true);
    let deep: Vec<&ElementSet> = catalog
        .iter()
        .filter_map(|entry| entry.result.as_ref().ok())
        .filter(|set| set.elements.mean_motion < 6.4)
        .collect();
    let chosen = deep.iter().step_by(40).chain(deep.iter().filter(|s| [26464, 47097].contains(&s.norad_id())));
    let sites = [Site::new(Earth::Wgs84, -30.0346, -51.2177, 10.0), Site::new(Earth::Wgs84, 78.2298, 15.4078, 500.0)];
    let mut checked = 0;
    for set in chosen {
        let start = set.epoch.checked_add_seconds(1_095.0 * 86_400.0).unwrap();
        checked += sites.iter().filter(|site| assert_no_pass_lost(set, site, start, 3.0, 60.0)).count();
    }
    assert!(checked >= 30, "{checked} objects and sites");
}

#[tokio::test]
async fn pass_times_are_printed_to_the_tenth_of_a_millisecond() {
    // The roots are solved to 1e-4 s; a coarser print would put the reported
    // azimuths at a time the answer does not name.
    let iss = "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
               2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";
    let observer = json!({"lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10});
    let reply = post(
        "/v1/passes",
        &json!({"tle": iss, "observer": observer, "start": "2023-07-05T00:00:00Z", "duration_s": 259_200}),
    )
    .await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
    let body = reply.json();
    let printed = body["passes"].as_array().unwrap();
    assert!(printed.len() >= 10, "{} passes", printed.len());
    let set = parse_tle(iss, true).unwrap();
    let propagator = Propagator::new(&set, Model::Sgp4).unwrap();
    // The service's default: ITRF under the IERS series.
    let iers = EarthOrientation::Iers(satrack::eop::built_in());
    let site = Site::new(Earth::Wgs84, -30.0346, -51.2177, 10.0).with_orientation(iers);
    let start = Instant::parse_rfc3339("2023-07-05T00:00:00Z").unwrap();
    let found =
        passes(&set, &propagator, &site, start, start.checked_add_seconds(259_200.0).unwrap(), &Horizon::flat(0.0))
            .unwrap();
    assert_eq!(found.len(), printed.len());
    let (mut worst_time_s, mut worst_azimuth_deg) = (0.0f64, 0.0f64);
    for (pass, solved) in printed.iter().zip(&found) {
        for (event, time, azimuth) in [
            ("aos", solved.aos, solved.aos_azimuth_deg),
            ("tca", solved.tca, solved.tca_azimuth_deg),
            ("los", solved.los, solved.los_azimuth_deg),
        ] {
            let text = pass[event].as_str().unwrap();
            let decimals = text.rsplit_once('.').map(|(_, fraction)| fraction).unwrap_or_default();
            assert!(
                decimals.len() == 5 && decimals.ends_with('Z') && decimals[..4].bytes().all(|b| b.is_ascii_digit()),
                "{event} {text}: not four decimals of a second"
            );
            let shown = Instant::parse_rfc3339(text).unwrap();
            worst_time_s = worst_time_s.max(shown.seconds_since(time).abs());
            assert!((f(&pass[&format!("{event}_azimuth_deg")]) - azimuth).abs() < 1e-9, "{event} {text}: azimuth");
            let look = ephemeris(&propagator, &[shown], Earth::Wgs84, iers, Some(&site)).unwrap()[0].look.unwrap();
            worst_azimuth_deg = worst_azimuth_deg.max(angle_diff_deg(look.azimuth_deg, azimuth));
        }
    }
    assert!(worst_time_s <= 5e-5, "printed times off the solved ones by up to {worst_time_s} s");
    // Printed to the millisecond they were 0.01° off on the near-zenith passes.
    assert!(worst_azimuth_deg < 2e-3, "azimuths at the printed times off by up to {worst_azimuth_deg}°");
}
