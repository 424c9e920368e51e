//! Whole-catalog positions: the real 8,109-object file in one request.

use axum::http::StatusCode;
use serde_json::json;

use crate::common::*;

#[tokio::test]
async fn the_real_catalog_in_one_request() {
    let catalog = fixture_text("catalog/active-2023-07-04.txt");
    assert!(catalog.len() < 16 * 1024 * 1024, "fits the default body limit");
    // The reference chain takes UT1 = UTC and no polar motion.
    let body = json!({"tle": catalog, "time": "2023-07-05T12:00:00.000Z", "earth_orientation": "none"});
    let reply = post("/v1/positions", &body).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body[..reply.body.len().min(500)]));
    assert_eq!(reply.content_type, "application/geo+json");
    let collection = reply.json();
    assert_eq!(collection["type"], "FeatureCollection");
    let features = collection["features"].as_array().unwrap();
    let errors = collection["errors"].as_array().unwrap();
    assert_eq!(features.len() + errors.len(), 8_109);
    assert_eq!(collection["count"], features.len());
    // Against python-sgp4 and the reference chain for the objects it covers.
    let reference = fixture_json("propagation_python_sgp4.json");
    let mut compared = 0;
    for case in reference["cases"].as_array().unwrap() {
        let sample =
            case["samples"].as_array().unwrap().iter().find(|s| s["time"] == "2023-07-05T12:00:00.000Z").unwrap();
        let feature = features.iter().find(|f| f["properties"]["norad_id"] == case["norad_id"]).unwrap();
        let c = &feature["geometry"]["coordinates"];
        assert!(angle_diff_deg(f(&c[0]), f(&sample["lon_deg"])) < 1e-7, "{}", case["norad_id"]);
        assert!((f(&c[1]) - f(&sample["lat_deg"])).abs() < 1e-7, "{}", case["norad_id"]);
        assert!((f(&feature["properties"]["alt_km"]) - f(&sample["alt_km"])).abs() < 1e-5);
        assert_eq!(feature["properties"]["name"], case["name"]);
        compared += 1;
    }
    assert!(compared >= 40);
}

#[tokio::test]
async fn failing_sets_are_listed_and_the_rest_answered() {
    let iss = "ISS (ZARYA)\n1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";
    let bad_checksum = "BROKEN\n1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404578";
    // Vallado's 28872 has re-entered a day after its epoch.
    let decayed = "1 28872U 05037B   05333.02012661  .25992681  00000-0  24476-3 0  1534\n2 28872  96.4736 157.9986 0303955 244.0492 110.6523 16.46015938 10708";
    let catalog = format!("{iss}\n{bad_checksum}\n{decayed}\n{iss}");
    // 55 min after 28872's epoch it is inside the Earth (Vallado's error 6), and the
    // ISS sets are 17 years from theirs: every set fails, each with its reason.
    let reply =
        post("/v1/positions", &json!({"tle": catalog, "time": "2005-11-29T01:23:58.939Z", "strict": true})).await;
    assert_eq!(reply.status, StatusCode::OK);
    let collection = reply.json();
    let errors = collection["errors"].as_array().unwrap();
    assert_eq!(errors.len(), 4, "{errors:?}");
    assert!(errors[2]["reason"].as_str().unwrap().contains("decayed"), "{}", errors[2]);
    let reply = post("/v1/positions", &json!({"tle": catalog, "time": "2023-07-05T00:00:00Z"})).await;
    let collection = reply.json();
    let errors = collection["errors"].as_array().unwrap();
    assert_eq!(collection["features"].as_array().unwrap().len(), 2);
    assert_eq!(errors.len(), 2);
    assert_eq!(errors[0]["index"], 1);
    assert_eq!(errors[0]["line"], 4);
    assert!(errors[0]["reason"].as_str().unwrap().contains("checksum"));
    assert_eq!(errors[1]["index"], 2);
    assert!(errors[1]["reason"].as_str().unwrap().contains("days from"), "{}", errors[1]);
    let features = collection["features"].as_array().unwrap();
    assert_eq!(features[0]["properties"]["index"], 0);
    assert_eq!(features[1]["properties"]["index"], 3);
}

#[tokio::test]
async fn catalog_limits() {
    let iss = "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577\n";
    let problem = assert_problem(
        &post("/v1/positions", &json!({"tle": iss.repeat(20_001), "time": "2023-07-05T00:00:00Z"})).await,
        StatusCode::UNPROCESSABLE_ENTITY,
    );
    assert!(problem["detail"].as_str().unwrap().contains("limit is 20000"));
    assert_problem(
        &post("/v1/positions", &json!({"tle": "", "time": "2023-07-05T00:00:00Z"})).await,
        StatusCode::UNPROCESSABLE_ENTITY,
    );
    assert_problem(&post("/v1/positions", &json!({"tle": iss})).await, StatusCode::UNPROCESSABLE_ENTITY);
}

#[tokio::test]
async fn catalog_passes_are_each_sets_passes() {
    // Every 40th set of the real catalog, a set with a bad checksum and one 17
    // years from its epoch: the answer holds every other set's passes exactly as
    // /v1/passes gives them, in AOS order, and lists the two with their reasons.
    let catalog = fixture_text("catalog/active-2023-07-04.txt");
    let lines: Vec<&str> = catalog.lines().collect();
    let mut sets: Vec<String> = lines.chunks(3).step_by(40).map(|set| set.join("\n")).collect();
    sets.insert(7, "1 28872U 05037B   05333.02012661  .25992681  00000-0  24476-3 0  1534\n2 28872  96.4736 157.9986 0303955 244.0492 110.6523 16.46015938 10708".into());
    sets.insert(3, "BROKEN\n1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404578".into());
    let observer = json!({"lat_deg": 78.2298, "lon_deg": 15.4078, "alt_m": 500});
    let window = json!({"start": "2023-07-05T00:00:00Z", "duration_s": 43_200, "min_elevation_deg": 5});
    let mut body = json!({"tle": sets.join("\n"), "observer": observer});
    body.as_object_mut().unwrap().extend(window.as_object().unwrap().clone());
    let reply = post("/v1/catalog-passes", &body).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body[..reply.body.len().min(500)]));
    let answer = reply.json();
    let passes = answer["passes"].as_array().unwrap();
    let errors = answer["errors"].as_array().unwrap();
    assert_eq!(errors.len(), 2, "{errors:?}");
    assert_eq!(errors[0]["index"], 3);
    assert!(errors[0]["reason"].as_str().unwrap().contains("checksum"));
    assert_eq!(errors[1]["index"], 8);
    assert!(errors[1]["reason"].as_str().unwrap().contains("days from"), "{}", errors[1]);
    let aos: Vec<&str> = passes.iter().map(|p| p["aos"].as_str().unwrap()).collect();
    assert!(aos.windows(2).all(|w| w[0] <= w[1]), "not in AOS order");
    let mut compared = 0;
    for (index, set) in sets.iter().enumerate().filter(|&(index, _)| index != 3 && index != 8) {
        let mut single = json!({"tle": set, "observer": observer});
        single.as_object_mut().unwrap().extend(window.as_object().unwrap().clone());
        let reply = post("/v1/passes", &single).await;
        assert_eq!(reply.status, StatusCode::OK);
        let single = reply.json();
        let ours: Vec<&serde_json::Value> = passes.iter().filter(|p| p["index"] == index).collect();
        assert_eq!(ours.len(), single["passes"].as_array().unwrap().len(), "set {index}");
        for (a, b) in ours.iter().zip(single["passes"].as_array().unwrap()) {
            assert_eq!(a["norad_id"], single["norad_id"]);
            assert_eq!(a["name"], single["name"]);
            for key in b.as_object().unwrap().keys() {
                assert_eq!(a[key], b[key], "set {index}: {key}");
            }
            compared += 1;
        }
    }
    assert!(compared >= 100, "{compared} passes");
}

#[tokio::test]
async fn catalog_pass_limits() {
    let iss = "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577\n";
    let observer = json!({"lat_deg": 0, "lon_deg": 0});
    let start = "2023-07-05T00:00:00Z";
    for (body, pointer, says) in [
        (json!({"tle": iss, "observer": observer, "start": start, "duration_s": 86_401}), "/duration_s", "1 days"),
        (json!({"tle": iss.repeat(20_001), "observer": observer, "start": start}), "/tle", "limit is 20000"),
        (json!({"tle": "", "observer": observer, "start": start}), "/tle", "no element sets"),
        (json!({"tle": iss, "observer": observer, "start": start, "min_elevation_deg": -1}), "/min_elevation_deg", ""),
        (json!({"tle": iss, "observer": observer}), "/start", ""),
        // e = 0.99 needs a 1 s search step: 600 such sets for a day are 52 million
        // grid samples, 65 million propagations of work with the refinements,
        // past the default 50 million.
        (
            json!({"tle": iss.replace("0000584", "9900000").repeat(600), "strict": false, "observer": observer, "start": start}),
            "/tle",
            "propagations of work",
        ),
    ] {
        let problem = assert_problem(&post("/v1/catalog-passes", &body).await, StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(problem["errors"][0]["pointer"], pointer, "{problem}");
        assert!(problem["detail"].as_str().unwrap().contains(says), "{problem}");
    }
}

/// Three stations of a network, one with its own mask.
fn network() -> serde_json::Value {
    json!([
        {"id": "svalbard", "lat_deg": 78.2298, "lon_deg": 15.4078, "alt_m": 500},
        {"id": "porto-alegre", "lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10, "min_elevation_deg": 10},
        {"id": "mcmurdo", "lat_deg": -77.8419, "lon_deg": 166.6863, "alt_m": 24},
    ])
}

#[tokio::test]
async fn catalog_passes_over_several_stations_are_the_single_station_answers() {
    // Every 60th set of the real catalog, a set with a bad checksum and one 17
    // years from its epoch, over three stations: pass by pass what three
    // requests with one observer each give, in one list by AOS, then index,
    // then station; each failed set listed once.
    let catalog = fixture_text("catalog/active-2023-07-04.txt");
    let lines: Vec<&str> = catalog.lines().collect();
    let mut sets: Vec<String> = lines.chunks(3).step_by(60).map(|set| set.join("\n")).collect();
    sets.insert(5, "1 28872U 05037B   05333.02012661  .25992681  00000-0  24476-3 0  1534\n2 28872  96.4736 157.9986 0303955 244.0492 110.6523 16.46015938 10708".into());
    sets.insert(2, "BROKEN\n1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404578".into());
    let tle = sets.join("\n");
    let window = json!({"tle": tle, "start": "2023-07-05T00:00:00Z", "duration_s": 21_600, "min_elevation_deg": 5,
        "standard_magnitude": -1.0});
    let with = |extra: serde_json::Value| {
        let mut body = window.clone();
        body.as_object_mut().unwrap().extend(extra.as_object().unwrap().clone());
        body
    };
    let reply = post("/v1/catalog-passes", &with(json!({"observers": network()}))).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body[..reply.body.len().min(500)]));
    let together = reply.json();
    let aos = |p: &serde_json::Value| satrack::time::Instant::parse_rfc3339(p["aos"].as_str().unwrap()).unwrap();
    let mut expected: Vec<(usize, serde_json::Value)> = Vec::new();
    for (k, station) in network().as_array().unwrap().iter().enumerate() {
        let mut observer = station.clone();
        let observer = observer.as_object_mut().unwrap();
        observer.remove("id");
        let mask = observer.remove("min_elevation_deg").unwrap_or(json!(5));
        let reply = post("/v1/catalog-passes", &with(json!({"observer": observer, "min_elevation_deg": mask}))).await;
        assert_eq!(reply.status, StatusCode::OK);
        let single = reply.json();
        assert_eq!(single["errors"], together["errors"], "the same sets fail over every station");
        let passes = single["passes"].as_array().unwrap();
        assert!(passes.len() > 20, "{} passes over {}", passes.len(), station["id"]);
        expected.extend(passes.iter().map(|p| (k, p.clone())));
    }
    expected.sort_by_key(|(k, p)| (aos(p), p["index"].as_u64().unwrap(), *k));
    let passes = together["passes"].as_array().unwrap();
    assert_eq!(passes.len(), expected.len());
    for (ours, (k, single)) in passes.iter().zip(&expected) {
        assert_eq!(ours["station_id"], network()[k]["id"]);
        let mut ours = ours.clone();
        ours.as_object_mut().unwrap().remove("station_id");
        assert_eq!(&ours, single);
    }
    let errors = together["errors"].as_array().unwrap();
    assert_eq!(errors.iter().map(|e| e["index"].as_u64().unwrap()).collect::<Vec<_>>(), [2, 6], "{errors:?}");
    // One station in `observers` is the single observer with its id.
    let reply = post("/v1/catalog-passes", &with(json!({"observers": [network()[0]]}))).await;
    let one = reply.json();
    let ours: Vec<&serde_json::Value> = expected.iter().filter(|(k, _)| *k == 0).map(|(_, p)| p).collect();
    assert_eq!(one["passes"].as_array().unwrap().len(), ours.len());
    assert!(one["passes"].as_array().unwrap().iter().all(|p| p["station_id"] == "svalbard"));
}

#[tokio::test]
async fn catalog_station_lists_are_checked_and_counted() {
    let iss = "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577\n";
    let start = "2023-07-05T00:00:00Z";
    let problem = |body: serde_json::Value| async move {
        let problem = assert_problem(&post("/v1/catalog-passes", &body).await, StatusCode::UNPROCESSABLE_ENTITY);
        (problem["errors"][0]["pointer"].as_str().unwrap().to_owned(), problem["detail"].as_str().unwrap().to_owned())
    };
    let mut duplicate = network();
    duplicate[2]["id"] = json!("svalbard");
    let (pointer, detail) = problem(json!({"tle": iss, "start": start, "observers": duplicate})).await;
    assert_eq!(pointer, "/observers/2/id");
    assert!(detail.contains("duplicate station id"), "{detail}");
    let mut missing = network();
    missing[1].as_object_mut().unwrap().remove("id");
    let (pointer, detail) = problem(json!({"tle": iss, "start": start, "observers": missing})).await;
    assert_eq!(pointer, "/observers/1/id");
    assert!(detail.contains("missing field `id`"), "{detail}");
    let many: Vec<_> = (0..65).map(|i| json!({"id": format!("s{i}"), "lat_deg": 0, "lon_deg": i})).collect();
    let (pointer, detail) = problem(json!({"tle": iss, "start": start, "observers": many})).await;
    assert_eq!(pointer, "/observers");
    assert!(detail.contains("1 to 64") && detail.contains("65"), "{detail}");
    let both = json!({"tle": iss, "start": start, "observers": network(), "observer": {"lat_deg": 0, "lon_deg": 0}});
    assert_eq!(problem(both).await.0, "/observers");
    assert_eq!(problem(json!({"tle": iss, "start": start})).await.0, "/observer");
    let mut low = network();
    low[0]["min_elevation_deg"] = json!(-1);
    assert_eq!(
        problem(json!({"tle": iss, "start": start, "observers": low})).await.0,
        "/observers/0/min_elevation_deg"
    );
    // The work bound counts stations: e = 0.99 needs a 1 s search step, and
    // 300 such sets over two stations are as much work as 600 over one (65
    // million propagations for a day, past the default 50 million).
    let eccentric = |copies: usize| iss.replace("0000584", "9900000").repeat(copies);
    let work = |detail: &str| -> u64 {
        let number = detail.split("about ").nth(1).and_then(|rest| rest.split(' ').next()).unwrap();
        number.parse().unwrap()
    };
    let two =
        json!({"tle": eccentric(300), "strict": false, "observers": [network()[0], network()[1]], "start": start});
    let (pointer, two) = problem(two).await;
    assert_eq!(pointer, "/tle");
    assert!(two.contains("propagations of work") && two.contains("stations"), "{two}");
    let one = json!({"tle": eccentric(600), "strict": false, "observers": [network()[0]], "start": start});
    let (_, one) = problem(one).await;
    let (one, two) = (work(&one), work(&two));
    assert!(one > 50_000_000 && one.abs_diff(two) < one / 1_000, "{one} for 600 sets, {two} for 300 over two stations");
}
