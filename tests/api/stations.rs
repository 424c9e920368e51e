//! Several stations on `/v1/passes`: one list by AOS, each pass with
//! its `station_id`, the same passes as separate single-station requests.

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

fn stations() -> Value {
    json!([
        {"id": "porto-alegre", "lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10},
        {"id": "tokyo", "lat_deg": 35.68, "lon_deg": 139.77, "alt_m": 40, "min_elevation_deg": 10},
        {"id": "paris", "lat_deg": 48.85, "lon_deg": 2.35},
        {"id": "santa-maria", "lat_deg": -29.68, "lon_deg": -53.81, "alt_m": 95, "min_elevation_deg": 0},
    ])
}

fn request(extra: Value) -> Value {
    let mut body =
        json!({"tle": ISS, "start": "2023-07-05T00:00:00Z", "duration_s": 2 * 86_400, "min_elevation_deg": 5});
    body.as_object_mut().unwrap().extend(extra.as_object().unwrap().clone());
    body
}

/// Four stations in one request give, pass by pass, what four requests with
/// one `observer` each give (tracks and Doppler included), merged by AOS.
#[tokio::test]
async fn several_stations_are_the_single_station_answers_merged_by_aos() {
    let track = json!({"track_step_s": 30, "frequency_hz": 145.8e6, "standard_magnitude": -1.8});
    let mut body = request(json!({"observers": stations()}));
    body.as_object_mut().unwrap().extend(track.as_object().unwrap().clone());
    let reply = post("/v1/passes", &body).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
    let together = reply.json()["passes"].as_array().unwrap().clone();
    let mut expected: Vec<(usize, Value)> = Vec::new();
    for (k, station) in stations().as_array().unwrap().iter().enumerate() {
        let mut observer = station.clone();
        let observer = observer.as_object_mut().unwrap();
        observer.remove("id");
        let mask = observer.remove("min_elevation_deg").unwrap_or(json!(5));
        let mut single = request(json!({"observer": observer, "min_elevation_deg": mask}));
        single.as_object_mut().unwrap().extend(track.as_object().unwrap().clone());
        let reply = post("/v1/passes", &single).await;
        assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body));
        let passes = reply.json()["passes"].as_array().unwrap().clone();
        assert!(!passes.is_empty(), "no pass over {station}");
        expected.extend(passes.into_iter().map(|p| (k, p)));
    }
    let aos = |p: &Value| Instant::parse_rfc3339(p["aos"].as_str().unwrap()).unwrap();
    expected.sort_by_key(|(k, p)| (aos(p), *k));
    assert_eq!(together.len(), expected.len());
    assert!(together.windows(2).all(|w| aos(&w[0]) <= aos(&w[1])));
    for (ours, (k, single)) in together.iter().zip(&expected) {
        let id = &stations()[k]["id"];
        assert_eq!(&ours["station_id"], id);
        let mut ours = ours.clone();
        ours.as_object_mut().unwrap().remove("station_id");
        assert_eq!(&ours, single, "a pass over {id}");
    }
    // Every station has passes in the list, and the masks were each station's own.
    for station in stations().as_array().unwrap() {
        assert!(together.iter().any(|p| p["station_id"] == station["id"]), "{station}");
    }
    let lowest = |id: &str| {
        let peaks = together.iter().filter(|p| p["station_id"] == id).map(|p| f(&p["max_elevation_deg"]));
        peaks.fold(f64::INFINITY, f64::min)
    };
    assert!(lowest("tokyo") >= 10.0 && lowest("paris") >= 5.0 && lowest("santa-maria") < 5.0);
}

async fn problem_at(reply: &Reply, pointer: &str) -> String {
    let problem = assert_problem(reply, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(problem["errors"][0]["pointer"], pointer, "{problem}");
    problem["errors"][0]["message"].as_str().unwrap_or_default().to_owned()
}

#[tokio::test]
async fn bad_station_lists_are_422s() {
    let mut list = stations();
    list[2]["id"] = json!("porto-alegre");
    let message = problem_at(&post("/v1/passes", &request(json!({"observers": list}))).await, "/observers/2/id").await;
    assert!(message.contains("\"porto-alegre\"") && message.contains("/observers/0/id"), "{message}");
    for id in [json!(""), json!("   "), json!("x".repeat(65))] {
        let mut list = stations();
        list[1]["id"] = id;
        problem_at(&post("/v1/passes", &request(json!({"observers": list}))).await, "/observers/1/id").await;
    }
    let mut list = stations();
    list[3].as_object_mut().unwrap().remove("id");
    let reply = post("/v1/passes", &request(json!({"observers": list}))).await;
    let message = problem_at(&reply, "/observers/3/id").await;
    assert!(message.contains("missing field `id`"), "{message}");
    let mut list = stations();
    list[1]["lat_deg"] = json!(91);
    problem_at(&post("/v1/passes", &request(json!({"observers": list}))).await, "/observers/1/lat_deg").await;
    let mut list = stations();
    list[0]["min_elevation_deg"] = json!(-1);
    problem_at(&post("/v1/passes", &request(json!({"observers": list}))).await, "/observers/0/min_elevation_deg").await;
    let message = problem_at(&post("/v1/passes", &request(json!({"observers": []}))).await, "/observers").await;
    assert!(message.contains("1 to 64"), "{message}");
    let many: Vec<Value> = (0..65).map(|i| json!({"id": format!("s{i}"), "lat_deg": 0, "lon_deg": i})).collect();
    let message = problem_at(&post("/v1/passes", &request(json!({"observers": many}))).await, "/observers").await;
    assert!(message.contains("1 to 64") && message.contains("65"), "{message}");
    let both = request(json!({"observers": stations(), "observer": {"lat_deg": 0, "lon_deg": 0}}));
    let message = problem_at(&post("/v1/passes", &both).await, "/observers").await;
    assert!(message.contains("not both"), "{message}");
    let message = problem_at(&post("/v1/passes", &request(json!({}))).await, "/observer").await;
    assert!(message.contains("observers"), "{message}");
}

/// `--max-stations` sets the limit, and `/openapi.json` states it.
#[tokio::test]
async fn the_station_limit_is_configurable_and_documented() {
    let app = satrack::api::app(&Config { max_stations: 2, ..Config::default() });
    let send = |body: Value| {
        let request = Request::post("/v1/passes")
            .header(header::CONTENT_TYPE, "application/json")
            .body(Body::from(body.to_string()))
            .unwrap();
        app.clone().oneshot(request)
    };
    let three: Vec<Value> = stations().as_array().unwrap()[..3].to_vec();
    let response = send(request(json!({"observers": three, "duration_s": 3600}))).await.unwrap();
    assert_eq!(response.status(), StatusCode::UNPROCESSABLE_ENTITY);
    let body = response.into_body().collect().await.unwrap().to_bytes();
    assert!(String::from_utf8_lossy(&body).contains("1 to 2 stations"), "{}", String::from_utf8_lossy(&body));
    let two: Vec<Value> = stations().as_array().unwrap()[..2].to_vec();
    let response = send(request(json!({"observers": two, "duration_s": 3600}))).await.unwrap();
    assert_eq!(response.status(), StatusCode::OK);
    let document = get("/openapi.json").await.json();
    assert_eq!(document["x-satrack-limits"]["max_stations"], 64);
    assert_eq!(document["components"]["schemas"]["PassesRequest"]["properties"]["observers"]["maxItems"], 64);
}

/// The work bound counts stations: each station adds its own search to the
/// Sun's, which they share, and four are refused, at `/observers`, by a bound
/// one station fits.
#[tokio::test]
async fn the_work_bound_counts_stations() {
    let answer = |max_work: u64, body: Value| async move {
        let app = satrack::api::app(&Config { max_work, ..Config::default() });
        let request = Request::post("/v1/passes")
            .header(header::CONTENT_TYPE, "application/json")
            .body(Body::from(body.to_string()))
            .unwrap();
        let response = app.oneshot(request).await.unwrap();
        let status = response.status();
        let body = response.into_body().collect().await.unwrap().to_bytes();
        (status, serde_json::from_slice::<Value>(&body).unwrap_or(Value::Null))
    };
    let refused = |(status, problem): (StatusCode, Value), pointer: &str| {
        assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY, "{problem}");
        assert_eq!(problem["errors"][0]["pointer"], pointer, "{problem}");
        let message = problem["errors"][0]["message"].as_str().unwrap().to_owned();
        let needs = message.split("needs about ").nth(1).and_then(|rest| rest.split(' ').next());
        (needs.and_then(|n| n.parse::<u64>().ok()).unwrap_or_else(|| panic!("{message}")), message)
    };
    let one = request(json!({"observer": {"lat_deg": -30.0346, "lon_deg": -51.2177}}));
    let two = request(json!({"observers": stations().as_array().unwrap()[..2]}));
    let four = request(json!({"observers": stations()}));
    let (single, _) = refused(answer(1, one.clone()).await, "/duration_s");
    let (pair, _) = refused(answer(1, two).await, "/observers");
    let (all, message) = refused(answer(1, four.clone()).await, "/observers");
    let (station, sun) = (pair - single, 2 * single - pair);
    assert!(station > 10 * sun, "a station's search {station}, the Sun's {sun}");
    assert_eq!(all, 4 * station + sun, "{message}");
    assert!(message.contains("fewer stations"), "{message}");
    assert_eq!(answer(single, one).await.0, StatusCode::OK);
    refused(answer(single, four.clone()).await, "/observers");
    assert_eq!(answer(all, four).await.0, StatusCode::OK);
}
