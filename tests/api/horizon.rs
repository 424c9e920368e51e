//! A station's horizon mask, refraction and pass filters over HTTP: on
//! `/v1/passes` (`observer` and `observers`), `/v1/catalog-passes` and the
//! overhead `/v1/positions`; refraction on `/v1/ephemeris` and `/v1/sky` too.

use axum::body::Body;
use axum::http::{Request, StatusCode, header};
use http_body_util::BodyExt;
use serde_json::{Value, json};
use tower::ServiceExt;

use satrack::config::Config;

use crate::common::*;

const ISS: &str = "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
                   2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";

/// Hills to the east, open to the west.
fn mask() -> Value {
    json!([[0, 2], [45, 12], [90, 20], [135, 8], [180, 1], [270, 0.5], [330, 4]])
}

/// The mask at `azimuth`, written out here: linear between neighbours, through north.
fn mask_at(points: &[(f64, f64)], azimuth: f64) -> f64 {
    let mut sorted = points.to_vec();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    for k in 0..sorted.len() {
        let (a, b) = (sorted[k], sorted[(k + 1) % sorted.len()]);
        let span = (b.0 - a.0).rem_euclid(360.0);
        let into = (azimuth - a.0).rem_euclid(360.0);
        if into < span {
            return a.1 + (b.1 - a.1) * into / span;
        }
    }
    unreachable!()
}

fn points(mask: &Value) -> Vec<(f64, f64)> {
    mask.as_array().unwrap().iter().map(|p| (p[0].as_f64().unwrap(), p[1].as_f64().unwrap())).collect()
}

fn observer(extra: Value) -> Value {
    let mut observer = json!({"lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10});
    observer.as_object_mut().unwrap().extend(extra.as_object().unwrap().clone());
    observer
}

fn request(extra: Value) -> Value {
    let mut body =
        json!({"tle": ISS, "start": "2023-07-05T00:00:00Z", "duration_s": 2 * 86_400, "min_elevation_deg": 5});
    body.as_object_mut().unwrap().extend(extra.as_object().unwrap().clone());
    body
}

async fn passes(body: &Value) -> Vec<Value> {
    let reply = post("/v1/passes", body).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
    reply.json()["passes"].as_array().unwrap().clone()
}

fn f(value: &Value) -> f64 {
    value.as_f64().unwrap_or_else(|| panic!("{value} is no number"))
}

/// An apparent elevation of a geometric one, degrees.
type Apparent = Box<dyn Fn(f64) -> f64>;

/// The two models as the observer here asks for them, each with its
/// apparent elevation of a geometric one written out here: optical at
/// 950 hPa and 25 °C, radio at the station's 10 m.
fn models() -> [(Value, Apparent); 2] {
    [
        (
            json!({"refraction": "optical", "pressure_hpa": 950, "temperature_c": 25}),
            Box::new(|h: f64| optical(h, 950.0, 25.0)),
        ),
        (json!({"refraction": "radio"}), Box::new(|h: f64| radio(h, 0.01))),
    ]
}

/// Sæmundsson's apparent elevation of the geometric `h` at `pressure_hpa`
/// and `temperature_c`, written out here (below −1°, the bending at −1°).
fn optical(h: f64, pressure_hpa: f64, temperature_c: f64) -> f64 {
    let at = h.max(-1.0);
    let r = (pressure_hpa / 1010.0)
        * (283.0 / (273.0 + temperature_c))
        * (1.02 / (at + 10.3 / (at + 5.11)).to_radians().tan() + 0.0019279);
    h + r / 60.0
}

/// ITU-R P.834's apparent elevation of the geometric `h` at a height
/// `height_km`: θ − τ(H, θ) = h by bisection, written out here.
fn radio(h: f64, height_km: f64) -> f64 {
    let at = h.max(-1.0);
    let tau = |t: f64| {
        1.0 / (1.314
            + 0.6437 * t
            + 0.02869 * t * t
            + height_km * (0.2305 + 0.09428 * t + 0.01096 * t * t)
            + 0.008349 * height_km * height_km)
    };
    let (mut a, mut b) = (at, at + 2.0);
    for _ in 0..100 {
        let m = 0.5 * (a + b);
        if m - tau(m) < at { a = m } else { b = m }
    }
    h + (0.5 * (a + b) - at)
}

/// Each masked pass starts and ends on the threshold at its azimuth, stays
/// above it between, and lies inside a pass over the bare horizon.
#[tokio::test]
async fn masked_passes_start_and_end_on_the_mask_and_lie_inside_the_bare_ones() {
    let bare = passes(&request(json!({"observer": observer(json!({}))}))).await;
    let masked = passes(&request(json!({"observer": observer(json!({"horizon": mask()})), "track_step_s": 5}))).await;
    assert!(!masked.is_empty() && masked.len() <= bare.len() + 2, "{} against {}", masked.len(), bare.len());
    let mask = points(&mask());
    let threshold = |sample: &Value| 5f64.max(mask_at(&mask, f(&sample["azimuth_deg"])));
    let mut shortened = 0;
    for pass in &masked {
        let track = pass["track"].as_array().unwrap();
        let (first, last) = (&track[0], &track[track.len() - 1]);
        for end in [first, last] {
            let margin = f(&end["elevation_deg"]) - threshold(end);
            assert!(margin.abs() < 1e-3, "{end}: {margin}° from the threshold");
        }
        for sample in &track[1..track.len() - 1] {
            assert!(f(&sample["elevation_deg"]) - threshold(sample) > -1e-3, "{sample} is below the mask");
        }
        let inside = bare
            .iter()
            .find(|b| b["aos"].as_str() <= pass["aos"].as_str() && pass["los"].as_str() <= b["los"].as_str());
        let bare_pass = inside.unwrap_or_else(|| panic!("{pass} is inside no bare pass"));
        shortened += usize::from(bare_pass["aos"] != pass["aos"] || bare_pass["los"] != pass["los"]);
        assert!(f(&pass["max_elevation_deg"]) <= f(&bare_pass["max_elevation_deg"]) + 1e-9);
    }
    assert!(shortened > 0, "the mask changed nothing");
}

/// `min_max_elevation_deg` and `min_duration_s` keep the passes that reach
/// them, and nothing else changes.
#[tokio::test]
async fn pass_filters_keep_the_high_and_the_long_passes() {
    let all = passes(&request(json!({"observer": observer(json!({}))}))).await;
    for (filter, keeps) in [
        (
            json!({"min_max_elevation_deg": 30}),
            Box::new(|p: &Value| f(&p["max_elevation_deg"]) >= 30.0) as Box<dyn Fn(&Value) -> bool>,
        ),
        (json!({"min_duration_s": 400}), Box::new(|p: &Value| f(&p["duration_s"]) >= 400.0)),
        (
            json!({"min_max_elevation_deg": 20, "min_duration_s": 300}),
            Box::new(|p: &Value| f(&p["max_elevation_deg"]) >= 20.0 && f(&p["duration_s"]) >= 300.0),
        ),
    ] {
        let mut body = request(json!({"observer": observer(json!({}))}));
        body.as_object_mut().unwrap().extend(filter.as_object().unwrap().clone());
        let kept = passes(&body).await;
        let expected: Vec<&Value> = all.iter().filter(|p| keeps(p)).collect();
        assert!(!expected.is_empty() && expected.len() < all.len(), "{filter}: the filter must matter");
        assert_eq!(kept.iter().collect::<Vec<_>>(), expected, "{filter}");
    }
}

/// With refraction the track's elevations are apparent, the formula's of the
/// geometric ones given beside them, and a pass is longer.
#[tokio::test]
async fn refraction_gives_apparent_elevations_beside_the_geometric_ones() {
    let plain = passes(&request(json!({"observer": observer(json!({})), "track_step_s": 10}))).await;
    assert!(plain[0]["track"][0].get("geometric_elevation_deg").is_none());
    for (refraction, apparent) in models() {
        let bent = passes(&request(json!({"observer": observer(refraction.clone()), "track_step_s": 10}))).await;
        // Refraction may add grazing passes; every plain one is inside one of them.
        assert!(bent.len() >= plain.len(), "{refraction}");
        for p in &plain {
            let b =
                bent.iter().find(|b| b["aos"].as_str() <= p["tca"].as_str() && p["tca"].as_str() <= b["los"].as_str());
            let b = b.unwrap_or_else(|| panic!("{refraction}: no refracted pass holds {p}"));
            if p["aos_at_window_start"] == false && p["los_at_window_end"] == false {
                assert!(f(&b["duration_s"]) > f(&p["duration_s"]), "{refraction}: {b} is no longer than {p}");
            }
        }
        for b in &bent {
            for sample in b["track"].as_array().unwrap() {
                let h = f(&sample["geometric_elevation_deg"]);
                let e = f(&sample["elevation_deg"]);
                assert!((e - apparent(h)).abs() < 1e-6, "{refraction}: {e} against {} at {h}", apparent(h));
            }
            if b["aos_at_window_start"] == false {
                assert!((f(&b["track"][0]["elevation_deg"]) - 5.0).abs() < 1e-3, "AOS on the apparent threshold");
            }
        }
    }
}

/// An ephemeris' observer and the Sun and Moon's take refraction too: each
/// elevation is the formula's of the geometric one beside it, which is the
/// answer's without refraction; in JSON and in CSV.
#[tokio::test]
async fn ephemeris_and_sky_observers_see_apparent_elevations() {
    let ephemeris = |observer: Value, format: &str| {
        json!({"tle": ISS, "start": "2023-07-05T12:00:00Z", "stop": "2023-07-05T15:00:00Z", "step_s": 30,
               "observer": observer, "format": format})
    };
    // At 15:00 UTC the Sun is up over Porto Alegre and the Moon below the horizon.
    let sky = |observer: Value| json!({"time": "2023-07-05T15:00:00Z", "observer": observer});
    let plain = post("/v1/ephemeris", &ephemeris(observer(json!({})), "json")).await.json();
    let plain = plain["points"].as_array().unwrap().clone();
    assert!(plain[0].get("geometric_elevation_deg").is_none());
    let plain_sky = post("/v1/sky", &sky(observer(json!({})))).await.json();
    assert!(plain_sky["sun"].get("geometric_elevation_deg").is_none());
    for (refraction, apparent) in models() {
        let reply = post("/v1/ephemeris", &ephemeris(observer(refraction.clone()), "json")).await;
        assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
        let bent = reply.json()["points"].as_array().unwrap().clone();
        assert_eq!(bent.len(), plain.len());
        for (b, p) in bent.iter().zip(&plain) {
            let h = f(&b["geometric_elevation_deg"]);
            assert_eq!(h, f(&p["elevation_deg"]), "{refraction}");
            assert!((f(&b["elevation_deg"]) - apparent(h)).abs() < 1e-6, "{refraction}: {b}");
            assert_eq!(b["azimuth_deg"], p["azimuth_deg"]);
        }
        // The CSV's columns: the apparent elevation, and the geometric one after the look angles.
        let reply = post("/v1/ephemeris", &ephemeris(observer(refraction.clone()), "csv")).await;
        let text = String::from_utf8(reply.body).unwrap();
        let mut rows = text.lines().map(|l| l.split(',').collect::<Vec<_>>());
        let header = rows.next().unwrap();
        let column = |name: &str| header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no {name}"));
        let (apparent_at, geometric_at) = (column("elevation_deg"), column("geometric_elevation_deg"));
        assert_eq!(geometric_at, column("range_rate_km_s") + 1);
        let rows: Vec<Vec<&str>> = rows.collect();
        assert_eq!(rows.len(), bent.len());
        for (row, b) in rows.iter().zip(&bent) {
            assert_eq!(row[apparent_at].parse::<f64>().unwrap(), f(&b["elevation_deg"]));
            assert_eq!(row[geometric_at].parse::<f64>().unwrap(), f(&b["geometric_elevation_deg"]));
        }
        // The Sun and the Moon.
        let reply = post("/v1/sky", &sky(observer(refraction.clone()))).await;
        assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
        let seen = reply.json();
        assert!(f(&plain_sky["sun"]["elevation_deg"]) > 5.0 && f(&plain_sky["moon"]["elevation_deg"]) < -1.0);
        for body in ["sun", "moon"] {
            let h = f(&seen[body]["geometric_elevation_deg"]);
            assert_eq!(h, f(&plain_sky[body]["elevation_deg"]), "{refraction}: {body}");
            assert!((f(&seen[body]["elevation_deg"]) - apparent(h)).abs() < 1e-6, "{refraction}: {body} at {h}");
        }
    }
    // A bad refraction is refused at its pointer there too.
    let bad = observer(json!({"refraction": "radio", "pressure_hpa": 2000}));
    problem_at(&ephemeris(bad.clone(), "json"), "/v1/ephemeris", "/observer/pressure_hpa").await;
    problem_at(&sky(bad), "/v1/sky", "/observer/pressure_hpa").await;
}

/// Each station of `observers` has its own mask, and a catalog's passes with
/// a mask are each set's `/v1/passes` with that mask.
#[tokio::test]
async fn masks_per_station_and_on_a_catalog_are_the_single_answers() {
    let stations = json!([
        observer(json!({"id": "porto-alegre", "horizon": mask()})),
        {"id": "paris", "lat_deg": 48.85, "lon_deg": 2.35, "horizon": [[0, 10], [180, 3]], "min_elevation_deg": 2},
    ]);
    let together = passes(&request(json!({"observers": stations}))).await;
    let alone = passes(&request(json!({"observer": observer(json!({"horizon": mask()}))}))).await;
    let ours: Vec<&Value> = together.iter().filter(|p| p["station_id"] == "porto-alegre").collect();
    assert_eq!(ours.len(), alone.len());
    for (a, b) in ours.iter().zip(&alone) {
        assert_eq!((&a["aos"], &a["los"], &a["max_elevation_deg"]), (&b["aos"], &b["los"], &b["max_elevation_deg"]));
    }
    let catalog = json!({
        "tle": format!("ISS (ZARYA)\n{ISS}"), "observer": observer(json!({"horizon": mask()})),
        "start": "2023-07-05T00:00:00Z", "duration_s": 86_400, "min_elevation_deg": 5, "min_max_elevation_deg": 10,
    });
    let reply = post("/v1/catalog-passes", &catalog).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
    let from_catalog = reply.json()["passes"].as_array().unwrap().clone();
    let single = passes(&request(json!({
        "observer": observer(json!({"horizon": mask()})), "duration_s": 86_400, "min_max_elevation_deg": 10,
    })))
    .await;
    assert!(!single.is_empty());
    assert_eq!(from_catalog.len(), single.len());
    for (a, b) in from_catalog.iter().zip(&single) {
        assert_eq!((&a["aos"], &a["los"], &a["tca"]), (&b["aos"], &b["los"], &b["tca"]));
    }
}

/// Overhead keeps the sets above the threshold at their azimuth: those of
/// the bare answer that clear the mask.
#[tokio::test]
async fn overhead_keeps_the_sets_above_the_mask_at_their_azimuth() {
    let catalog: String =
        fixture_text("catalog/active-2023-07-04.txt").lines().take(3 * 600).collect::<Vec<_>>().join("\n");
    let ask = |observer: Value, least: Option<f64>| {
        let mut body = json!({"tle": catalog, "time": "2023-07-05T12:00:00Z", "observer": observer});
        if let Some(least) = least {
            body["min_elevation_deg"] = json!(least);
        }
        body
    };
    let reply = post("/v1/positions", &ask(observer(json!({})), Some(-5.0))).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
    let all = reply.json()["features"].as_array().unwrap().clone();
    let mask = points(&mask());
    for least in [None, Some(3.0)] {
        let reply = post(
            "/v1/positions",
            &ask(observer(json!({"horizon": mask.iter().map(|p| [p.0, p.1]).collect::<Vec<_>>()})), least),
        )
        .await;
        assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
        let kept: Vec<u64> = reply.json()["features"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["properties"]["index"].as_u64().unwrap())
            .collect();
        let expected: Vec<u64> = all
            .iter()
            .filter(|p| {
                let look = &p["properties"];
                let threshold = mask_at(&mask, f(&look["azimuth_deg"])).max(least.unwrap_or(-90.0));
                f(&look["elevation_deg"]) >= threshold
            })
            .map(|p| p["properties"]["index"].as_u64().unwrap())
            .collect();
        assert!(!expected.is_empty() && expected.len() < all.len(), "{least:?}");
        assert_eq!(kept, expected, "{least:?}");
    }
}

async fn problem_at(body: &Value, path: &str, pointer: &str) -> String {
    let reply = post(path, body).await;
    let problem = assert_problem(&reply, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(problem["errors"][0]["pointer"], pointer, "{problem}");
    problem["errors"][0]["message"].as_str().unwrap_or_default().to_owned()
}

#[tokio::test]
async fn bad_masks_refraction_and_filters_are_422s_naming_the_field() {
    let on = |extra: Value| request(json!({"observer": observer(extra)}));
    let message =
        problem_at(&on(json!({"horizon": [[0, 1], [10, 2], [0, 3]]})), "/v1/passes", "/observer/horizon/2").await;
    assert!(message.contains("points 0 and 2"), "{message}");
    problem_at(&on(json!({"horizon": [[0, 1]]})), "/v1/passes", "/observer/horizon").await;
    problem_at(&on(json!({"horizon": [[0, 1], [360, 2]]})), "/v1/passes", "/observer/horizon/1").await;
    problem_at(&on(json!({"horizon": [[0, 1], [10, 91]]})), "/v1/passes", "/observer/horizon/1").await;
    let many: Vec<[f64; 2]> = (0..3_601).map(|k| [f64::from(k) * 0.1, 1.0]).collect();
    let message = problem_at(&on(json!({"horizon": many})), "/v1/passes", "/observer/horizon").await;
    assert!(message.contains("more than 3600 points"), "{message}");
    problem_at(&on(json!({"horizon": [[0, 1, 2], [10, 1]]})), "/v1/passes", "/observer/horizon/0").await;
    problem_at(&on(json!({"refraction": "sonar"})), "/v1/passes", "/observer/refraction").await;
    problem_at(&on(json!({"refraction": "optical", "pressure_hpa": -1})), "/v1/passes", "/observer/pressure_hpa").await;
    problem_at(&on(json!({"temperature_c": 99})), "/v1/passes", "/observer/temperature_c").await;
    let stations = json!([{"id": "a", "lat_deg": 0, "lon_deg": 0, "horizon": [[5, 1], [5, 2]]}]);
    problem_at(&request(json!({"observers": stations})), "/v1/passes", "/observers/0/horizon/1").await;
    let mut body = on(json!({}));
    body["min_max_elevation_deg"] = json!(91);
    problem_at(&body, "/v1/passes", "/min_max_elevation_deg").await;
    let mut body = on(json!({}));
    body["min_duration_s"] = json!(-1);
    problem_at(&body, "/v1/passes", "/min_duration_s").await;
    let positions =
        json!({"tle": ISS, "time": "2023-07-05T12:00:00Z", "observer": observer(json!({"refraction": "sonar"}))});
    problem_at(&positions, "/v1/positions", "/observer/refraction").await;
    let positions =
        json!({"tle": ISS, "time": "2023-07-05T12:00:00Z", "observer": observer(json!({"horizon": [[0, 1]]}))});
    problem_at(&positions, "/v1/positions", "/observer/horizon").await;
    // Where a mask means nothing it is an unknown field.
    let ephemeris = json!({"tle": ISS, "start": "2023-07-05T12:00:00Z", "stop": "2023-07-05T12:01:00Z", "step_s": 60,
        "observer": observer(json!({"horizon": mask()}))});
    let reply = post("/v1/ephemeris", &ephemeris).await;
    let problem = assert_problem(&reply, StatusCode::UNPROCESSABLE_ENTITY);
    assert!(problem.to_string().contains("horizon"), "{problem}");
}

/// The work bound counts a mask that matters: a quarter more than the bare
/// horizon's search and its points' crossings, and nothing more for one
/// below `min_elevation_deg`.
#[tokio::test]
async fn the_work_bound_counts_the_mask() {
    let needs = |body: Value| async move {
        let app = satrack::api::app(&Config { max_work: 1, ..Config::default() });
        let request = Request::post("/v1/passes")
            .header(header::CONTENT_TYPE, "application/json")
            .body(Body::from(body.to_string()))
            .unwrap();
        let response = app.oneshot(request).await.unwrap();
        assert_eq!(response.status(), StatusCode::UNPROCESSABLE_ENTITY);
        let body = response.into_body().collect().await.unwrap().to_bytes();
        let problem: Value = serde_json::from_slice(&body).unwrap();
        let message = problem["errors"][0]["message"].as_str().unwrap().to_owned();
        message.split("needs about ").nth(1).and_then(|rest| rest.split(' ').next()).unwrap().parse::<u64>().unwrap()
    };
    let bare = needs(request(json!({"observer": observer(json!({}))}))).await;
    let masked = needs(request(json!({"observer": observer(json!({"horizon": mask()}))}))).await;
    let low = needs(request(json!({"observer": observer(json!({"horizon": [[0, 1], [180, 4]]}))}))).await;
    let sun = 2 * bare
        - needs(request(json!({"observers": [observer(json!({"id": "a"})), observer(json!({"id": "b"}))]}))).await;
    let search = bare - sun;
    // The ISS's revolutions in the two days, rounded up, and two more; a
    // root find of 8 evaluations at each of the mask's 7 points each one.
    let revolutions = (2.0 * 15.495_332_51_f64).ceil() as u64 + 2;
    assert_eq!(masked, sun + search + search / 4 + revolutions * 7 * 8, "bare {bare}, masked {masked}");
    assert_eq!(low, bare);
}

/// Overhead with refraction: each satellite's elevation is the optical
/// formula's apparent one of its geometric elevation (the plain answer's),
/// given beside it; the threshold keeps the sets whose apparent elevation
/// reaches it, so refraction keeps a few more near the horizon.
#[tokio::test]
async fn overhead_with_refraction_keeps_the_apparent_elevations() {
    let catalog = fixture_text("catalog/active-2023-07-04.txt");
    let body = |extra: Value| json!({"tle": catalog, "time": "2023-07-05T12:00:00Z", "min_elevation_deg": 0, "observer": observer(extra)});
    let features = |reply: crate::common::Reply| {
        assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
        reply.json()["features"].as_array().unwrap().clone()
    };
    let plain = features(post("/v1/positions", &body(json!({}))).await);
    let bent = features(post("/v1/positions", &body(json!({"refraction": "optical", "temperature_c": 0}))).await);
    let apparent = |h: f64| {
        let at = h.max(-1.0);
        h + (283.0 / 273.0) * (1.02 / (at + 10.3 / (at + 5.11)).to_radians().tan() + 0.0019279) / 60.0
    };
    let by_index = |list: &[Value]| -> std::collections::BTreeMap<u64, Value> {
        list.iter().map(|f| (f["properties"]["index"].as_u64().unwrap(), f["properties"].clone())).collect()
    };
    let (plain, bent_map) = (by_index(&plain), by_index(&bent));
    assert!(bent_map.len() > plain.len(), "{} against {}", bent_map.len(), plain.len());
    for (index, p) in &bent_map {
        let h = f(&p["geometric_elevation_deg"]);
        let e = f(&p["elevation_deg"]);
        assert!((e - apparent(h)).abs() < 1e-9 && e >= 0.0, "{index}: {e} against {} at {h}", apparent(h));
        if let Some(q) = plain.get(index) {
            assert_eq!(f(&q["elevation_deg"]), h, "{index}");
        } else {
            assert!(h < 0.0 && h > -1.0, "{index}: kept by refraction at {h}");
        }
    }
    // Highest first, by the apparent elevation.
    let order: Vec<f64> = bent.iter().map(|feature| f(&feature["properties"]["elevation_deg"])).collect();
    assert!(order.windows(2).all(|w| w[0] >= w[1]));
}
