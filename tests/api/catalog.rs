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
