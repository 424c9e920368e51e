//! `POST /v1/track/stream`: a dry run's events against `/v1/passes` and
//! `/v1/ephemeris`; a live stream's pacing; and its slots.

use std::time::Duration;

use axum::body::Body;
use axum::http::{Request, StatusCode, header};
use http_body_util::BodyExt;
use serde_json::{Value, json};
use tower::ServiceExt;

use satrack::config::Config;
use satrack::time::Instant;

use crate::common::*;

const ISS: &str = "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
                   2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";

fn time(value: &Value) -> Instant {
    Instant::parse_rfc3339(value.as_str().unwrap()).unwrap()
}

/// A dry run over a day: ticks at start + k / rate, in time order with the
/// AOS, LOS and retune events; AOS and LOS those of `/v1/passes` with their
/// tracks' first and last samples, the rotator's mode and wrap, and the same
/// retune commands; the ticks' look angles and tunings `/v1/ephemeris`'.
#[tokio::test]
async fn a_dry_run_is_what_passes_and_ephemeris_give_at_the_same_times() {
    let observer = json!({
        "lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10,
        "rotator": {"azimuth_range_deg": [0, 450], "max_rate_deg_s": [6, 6], "park": [0, 90]},
    });
    let links = json!([{"name": "u/v", "downlink_hz": 437.8e6, "uplink_hz": 145.99e6}]);
    let common = json!({
        "tle": ISS, "observer": observer, "min_elevation_deg": 0, "start": "2023-07-05T00:00:00Z",
        "duration_s": 86_400, "links": links, "retune_hz": 500,
    });
    let mut stream_body = common.clone();
    stream_body.as_object_mut().unwrap().insert("rate_hz".into(), json!(0.5));
    let reply = post("/v1/track/stream", &stream_body).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
    assert_eq!(reply.content_type, "text/event-stream");
    let events = events(&String::from_utf8(reply.body).unwrap());
    let mut passes_body = common.clone();
    passes_body.as_object_mut().unwrap().insert("track_step_s".into(), json!(2));
    let reply = post("/v1/passes", &passes_body).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
    let passes = reply.json()["passes"].as_array().unwrap().clone();
    assert!(passes.len() >= 5, "{} passes", passes.len());

    // In time order; the ticks every 2 s from the start, all of them.
    let start = Instant::parse_rfc3339("2023-07-05T00:00:00Z").unwrap();
    let mut previous = start;
    let mut ticks = Vec::new();
    for (name, data) in &events[..events.len() - 1] {
        let t = time(&data["time"]);
        assert!(t >= previous, "{name} at {t} after {previous}");
        previous = t;
        if name == "data" {
            ticks.push(data.clone());
        }
    }
    assert_eq!(ticks.len(), 43_201);
    for (k, tick) in ticks.iter().enumerate() {
        assert_eq!(time(&tick["time"]), start.checked_add_seconds(k as f64 * 2.0).unwrap());
    }
    assert_eq!(events.last().unwrap().0, "end");

    // AOS and LOS, pass by pass.
    let aos: Vec<&Value> = events.iter().filter(|e| e.0 == "aos").map(|e| &e.1).collect();
    let los: Vec<&Value> = events.iter().filter(|e| e.0 == "los").map(|e| &e.1).collect();
    assert_eq!((aos.len(), los.len()), (passes.len(), passes.len()));
    for ((a, l), pass) in aos.iter().zip(&los).zip(&passes) {
        for key in ["aos", "tca", "los"] {
            assert_eq!(a[key], pass[key], "{key}");
        }
        assert_eq!((&a["time"], &l["time"]), (&pass["aos"], &pass["los"]));
        assert_eq!(f(&a["max_elevation_deg"]), f(&pass["max_elevation_deg"]));
        let track = pass["track"].as_array().unwrap();
        for (event, sample) in [(a, &track[0]), (l, &track[track.len() - 1])] {
            for key in ["azimuth_deg", "elevation_deg", "range_km", "range_rate_km_s"] {
                assert!((f(&event[key]) - f(&sample[key])).abs() < 1e-9, "{key}: {event} against {sample}");
            }
        }
        for key in ["mode", "wrap_deg", "crosses_stop"] {
            assert_eq!(a["rotator"][key], pass["rotator"][key], "{key}");
        }
    }
    // The retune commands, all of them.
    let retunes: Vec<&Value> = events.iter().filter(|e| e.0 == "retune").map(|e| &e.1).collect();
    let theirs: Vec<&Value> = passes.iter().flat_map(|p| p["retune"].as_array().unwrap()).collect();
    assert_eq!(retunes, theirs);

    // Ticks inside passes carry rotator commands; outside, none.
    for tick in &ticks {
        let t = time(&tick["time"]);
        let inside = passes.iter().any(|p| time(&p["aos"]) <= t && t <= time(&p["los"]));
        assert_eq!(tick.get("rotator_azimuth_deg").is_some(), inside, "{tick}");
    }
    // A sample of the ticks against the ephemeris.
    let sample: Vec<&Value> = ticks.iter().step_by(97).collect();
    let times: Vec<&Value> = sample.iter().map(|t| &t["time"]).collect();
    let body = json!({"tle": ISS, "observer": {"lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10}, "times": times, "links": links});
    let reply = post("/v1/ephemeris", &body).await;
    assert_eq!(reply.status, StatusCode::OK);
    for (tick, point) in sample.iter().zip(reply.json()["points"].as_array().unwrap()) {
        for key in ["azimuth_deg", "elevation_deg", "range_km", "range_rate_km_s"] {
            assert!((f(&tick[key]) - f(&point[key])).abs() < 1e-9, "{key}: {tick} against {point}");
        }
        assert_eq!(tick["links"], point["links"]);
    }
}

/// Where a dry run's ticks fall on a `/v1/passes` track's grid (the stream
/// starts a whole number of steps before AOS, at the track's step), its
/// events are that track: every tick inside the pass, AOS and LOS equal the
/// samples at the same times in every field (look angles, rotator commands
/// and pointing error, link tunings), and the AOS event's rotator summary is
/// the pass's. On a flip mount, over a day's passes of the ISS, normal and
/// overhead among them.
#[tokio::test]
async fn a_dry_run_on_a_tracks_grid_is_that_track() {
    let observer = json!({
        "lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10, "refraction": "radio",
        "rotator": {"azimuth_range_deg": [0, 360], "elevation_range_deg": [0, 180], "max_rate_deg_s": [6, 6], "park": [0, 90]},
    });
    let links = json!([{"name": "u/v", "downlink_hz": 437.8e6, "uplink_hz": 145.99e6}]);
    let day = json!({
        "tle": ISS, "observer": observer, "min_elevation_deg": 0, "start": "2023-07-05T00:00:00Z", "duration_s": 86_400,
        "track_step_s": 60,
    });
    let reply = post("/v1/passes", &day).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
    let close = |a: &Value, b: &Value, what: &str| match (a, b) {
        (Value::Number(_), Value::Number(_)) => assert!((f(a) - f(b)).abs() < 1e-9, "{what}: {a} against {b}"),
        _ => assert_eq!(a, b, "{what}"),
    };
    let mut modes = Vec::new();
    for pass in reply.json()["passes"].as_array().unwrap() {
        let aos = time(&pass["aos"]);
        let los = time(&pass["los"]);
        if los.seconds_since(aos) < 60.0 {
            continue;
        }
        // 30 steps of 2 s before AOS, to 10 s after LOS. The window's own
        // search may put AOS a tenth of a millisecond off (it is rounded
        // there): then again from that AOS, until it stays.
        let mut aos = aos;
        let mut tries = 0;
        let (events, theirs) = loop {
            tries += 1;
            assert!(tries <= 5, "AOS near {aos} does not settle");
            let start = aos.checked_add_seconds(-60.0).unwrap();
            let window = json!({
                "tle": ISS, "observer": observer, "min_elevation_deg": 0, "start": start.to_string(),
                "duration_s": los.seconds_since(start) + 10.0, "links": links,
            });
            let mut passes_body = window.clone();
            passes_body["track_step_s"] = json!(2);
            let reply = post("/v1/passes", &passes_body).await;
            assert_eq!(reply.status, StatusCode::OK);
            let theirs = reply.json()["passes"][0].clone();
            if time(&theirs["aos"]) != aos {
                assert!(time(&theirs["aos"]).seconds_since(aos).abs() < 1e-3, "{} against {aos}", theirs["aos"]);
                aos = time(&theirs["aos"]);
                continue;
            }
            let mut stream_body = window;
            stream_body["rate_hz"] = json!(0.5);
            let reply = post("/v1/track/stream", &stream_body).await;
            break (events(&String::from_utf8(reply.body).unwrap()), theirs);
        };
        let los = time(&theirs["los"]);
        let track = theirs["track"].as_array().unwrap();
        let at: std::collections::HashMap<Instant, &Value> = track.iter().map(|s| (time(&s["time"]), s)).collect();
        let mut matched = 0;
        for (name, data) in &events {
            let t = time(&data["time"]);
            let sample = match name.as_str() {
                "aos" => &track[0],
                "los" => &track[track.len() - 1],
                "data" if aos < t && t < los => at.get(&t).unwrap_or_else(|| panic!("no track sample at {t}")),
                _ => continue,
            };
            for (key, value) in sample.as_object().unwrap() {
                match key.as_str() {
                    "time" => assert_eq!(t, time(value)),
                    "links" => {
                        for (a, b) in data[key].as_array().unwrap().iter().zip(value.as_array().unwrap()) {
                            for (k, v) in b.as_object().unwrap() {
                                close(&a[k], v, &format!("{name} at {t}: links {k}"));
                            }
                        }
                    }
                    _ => close(&data[key], value, &format!("{name} at {t}: {key}")),
                }
            }
            if name == "aos" {
                assert_eq!(data["rotator"], theirs["rotator"], "the rotator at {t}");
            }
            matched += 1;
        }
        assert_eq!(matched, track.len(), "{} at {}", theirs["rotator"]["mode"], pass["aos"]);
        modes.push(theirs["rotator"]["mode"].as_str().unwrap().to_owned());
    }
    assert!(modes.iter().any(|m| m == "overhead") && modes.iter().any(|m| m == "normal"), "{modes:?}");
}

/// Without `duration_s` a stream ends at the next LOS, and without
/// `rate_hz` it ticks once a second.
#[tokio::test]
async fn a_stream_ends_at_the_next_los_and_ticks_once_a_second_by_default() {
    let body =
        json!({"tle": ISS, "observer": {"lat_deg": -30.0346, "lon_deg": -51.2177}, "start": "2023-07-05T13:00:00Z"});
    let events = events(&String::from_utf8(post("/v1/track/stream", &body).await.body).unwrap());
    let passes = json!({"tle": ISS, "observer": body["observer"], "start": body["start"], "duration_s": 86_400});
    let next = post("/v1/passes", &passes).await.json()["passes"][0].clone();
    let (names, ticks): (Vec<&str>, Vec<&Value>) = events.iter().map(|(n, d)| (n.as_str(), d)).unzip();
    assert_eq!(names.iter().filter(|&&n| n == "aos").count(), 1);
    assert_eq!(names[names.len() - 2..], ["los", "end"]);
    assert_eq!(events[events.len() - 2].1["time"], next["los"]);
    let start = Instant::parse_rfc3339("2023-07-05T13:00:00Z").unwrap();
    let ticks: Vec<&&Value> = ticks.iter().zip(&names).filter(|(_, n)| **n == "data").map(|(d, _)| d).collect();
    for (k, tick) in ticks.iter().enumerate() {
        assert_eq!(time(&tick["time"]), start.checked_add_seconds(k as f64).unwrap());
    }
    let los = time(&next["los"]);
    assert_eq!(ticks.len() as f64, los.seconds_since(start).floor() + 1.0);
}

/// A live stream's ticks come at its rate on the server's clock: each at
/// start + k / rate, sent no earlier than that time and within 50 ms of it,
/// over 10 s; then `end`.
#[tokio::test]
async fn a_live_stream_ticks_at_its_rate() {
    let body = json!({"tle": iss_now(), "observer": {"lat_deg": -30.0346, "lon_deg": -51.2177}, "rate_hz": 2, "duration_s": 10});
    let request = Request::post("/v1/track/stream")
        .header(header::CONTENT_TYPE, "application/json")
        .body(Body::from(body.to_string()))
        .unwrap();
    let response = app().oneshot(request).await.unwrap();
    assert_eq!(response.status(), StatusCode::OK);
    let mut body = response.into_body();
    let mut text = String::new();
    // The wall clock when each frame came, and how many events had come by then.
    let mut arrivals: Vec<(Instant, usize)> = Vec::new();
    while let Some(frame) = body.frame().await {
        let frame = frame.unwrap();
        if let Some(data) = frame.data_ref() {
            text.push_str(std::str::from_utf8(data).unwrap());
            let since_1970 = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap();
            arrivals.push((Instant::from_unix_nanos(since_1970.as_nanos() as i64), events(&text).len()));
        }
    }
    let events = events(&text);
    let ticks: Vec<&Value> = events.iter().filter(|e| e.0 == "data").map(|e| &e.1).collect();
    assert_eq!(ticks.len(), 21, "{text}");
    assert_eq!(events.last().unwrap().0, "end");
    let start = time(&ticks[0]["time"]);
    let arrived = |k: usize| arrivals.iter().find(|(_, count)| *count > k).unwrap().0;
    for (k, tick) in ticks.iter().enumerate() {
        let due = start.checked_add_seconds(k as f64 * 0.5).unwrap();
        assert_eq!(time(&tick["time"]), due);
        let late = arrived(k).seconds_since(due);
        assert!((0.0..=0.05).contains(&late), "tick {k} sent {late} s after its time");
    }
}

/// `--max-streams` holds: past it a stream is refused with 503 and
/// Retry-After; a client that leaves frees its slot at once.
#[tokio::test]
async fn streams_are_bounded_and_a_client_that_leaves_frees_its_slot() {
    let config = Config { max_streams: 2, ..Config::default() };
    let app = satrack::api::app(&config);
    let body = json!({"tle": iss_now(), "observer": {"lat_deg": 0, "lon_deg": 0}, "rate_hz": 1, "duration_s": 600});
    let open = || {
        let request = Request::post("/v1/track/stream")
            .header(header::CONTENT_TYPE, "application/json")
            .body(Body::from(body.to_string()))
            .unwrap();
        app.clone().oneshot(request)
    };
    let first = open().await.unwrap();
    let second = open().await.unwrap();
    assert_eq!((first.status(), second.status()), (StatusCode::OK, StatusCode::OK));
    let third = open().await.unwrap();
    assert_eq!(third.status(), StatusCode::SERVICE_UNAVAILABLE);
    assert!(third.headers().contains_key(header::RETRY_AFTER));
    // The first client reads a tick and leaves.
    let mut body = first.into_body();
    body.frame().await.unwrap().unwrap();
    drop(body);
    let fourth = open().await.unwrap();
    assert_eq!(fourth.status(), StatusCode::OK);
    // Streams are counted in the work gauge (its value is the process's,
    // shared with the tests running beside this one).
    let metrics = app.clone().oneshot(Request::get("/metrics").body(Body::empty()).unwrap()).await.unwrap();
    let text = String::from_utf8(metrics.into_body().collect().await.unwrap().to_bytes().to_vec()).unwrap();
    assert!(text.contains("satrack_work_in_progress{pool=\"stream\"}"), "{text}");
    drop((second, fourth));
    tokio::time::sleep(Duration::from_millis(10)).await;
    assert_eq!(open().await.unwrap().status(), StatusCode::OK);
}

/// A stream's bad fields are refused at their pointers.
#[tokio::test]
async fn bad_stream_requests_are_refused() {
    let observer = json!({"lat_deg": 0, "lon_deg": 0});
    for (extra, pointer) in [
        (json!({"rate_hz": 0.05}), "/rate_hz"),
        (json!({"rate_hz": 21}), "/rate_hz"),
        (json!({"duration_s": 0}), "/duration_s"),
        (json!({"duration_s": 86_401}), "/duration_s"),
        (json!({"start": "yesterday"}), "/start"),
        (json!({"retune_hz": 100}), "/retune_hz"),
        (json!({"start": "2023-07-05T00:00:00Z", "rate_hz": 20, "duration_s": 86_400}), "/rate_hz"),
    ] {
        let mut body = json!({"tle": ISS, "observer": observer});
        body.as_object_mut().unwrap().extend(extra.as_object().unwrap().clone());
        let problem = assert_problem(&post("/v1/track/stream", &body).await, StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(problem["errors"][0]["pointer"], pointer, "{extra}: {problem}");
    }
}
