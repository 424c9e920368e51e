//! Whole-catalog positions: the real 8,109-object file in one request.

use axum::http::StatusCode;
use serde_json::json;

use crate::common::*;

#[tokio::test]
async fn the_real_catalog_in_one_request() {
    let catalog = fixture_text("catalog/active-2023-07-04.txt");
    assert!(catalog.len() < 4 * 1024 * 1024, "fits the default body limit");
    let reply = post("/v1/positions", &json!({"tle": catalog, "time": "2023-07-05T12:00:00.000Z"})).await;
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
