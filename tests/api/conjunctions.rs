//! `POST /v1/conjunctions`: the Iridium 33 / Cosmos 2251 collision against a
//! python-sgp4 brute force (tests/fixtures/conjunctions/generate.py), the
//! formats, and the 422s of its fields.

use axum::http::StatusCode;
use serde_json::{Value, json};

use crate::common::*;

fn fixture() -> Value {
    fixture_json("conjunctions/iridium_cosmos.json")
}

fn catalog() -> String {
    let f = fixture();
    format!("IRIDIUM 33\n{}\nCOSMOS 2251\n{}", f["iridium_33"].as_str().unwrap(), f["cosmos_2251"].as_str().unwrap())
}

fn seconds_after_1600(tca: &str) -> f64 {
    let t = chrono::DateTime::parse_from_rfc3339(tca).unwrap();
    let base = chrono::DateTime::parse_from_rfc3339("2009-02-10T16:00:00Z").unwrap();
    (t - base).num_nanoseconds().unwrap() as f64 / 1e9
}

#[tokio::test]
async fn iridium_33_and_cosmos_2251_meet_where_python_sgp4_finds_them() {
    let body = json!({"tle": catalog(), "start": "2009-02-10T16:00:00Z", "duration_s": 7200, "threshold_km": 50});
    let reply = post("/v1/conjunctions", &body).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", reply.json());
    let answer = reply.json();
    assert_eq!(answer["objects"], 2);
    let found = answer["conjunctions"].as_array().unwrap();
    let expected = fixture()["minima_under_50_km"].as_array().unwrap().clone();
    assert_eq!(found.len(), expected.len(), "{answer}");
    for (c, e) in found.iter().zip(&expected) {
        // TCA to 1 ms (the answer is rounded to 0.1 ms), miss to 1 m.
        let dt = seconds_after_1600(c["tca"].as_str().unwrap()) - f(&e["seconds_after_1600"]);
        assert!(dt.abs() < 1e-3, "{c}: TCA {dt} s off");
        assert!((f(&c["miss_distance_km"]) - f(&e["miss_km"])).abs() < 1e-3, "{c}");
        assert!((f(&c["relative_speed_km_s"]) - f(&e["relative_speed_km_s"])).abs() < 1e-3, "{c}");
        // The lower NORAD id is the primary: Cosmos 2251 (22675).
        assert_eq!(c["primary"]["norad_id"], 22675);
        assert_eq!(c["secondary"]["name"], "IRIDIUM 33");
        let ric = vec3(&c["miss_ric_km"]);
        assert!((ric.iter().map(|x| x * x).sum::<f64>().sqrt() - f(&c["miss_distance_km"])).abs() < 1e-9);
        let (p, s) = (vec3(&c["primary"]["position_teme_km"]), vec3(&c["secondary"]["position_teme_km"]));
        assert!(distance(p, vec3(&e["cosmos_position_teme_km"])) < 1e-3);
        assert!(distance(s, vec3(&e["iridium_position_teme_km"])) < 1e-3);
        assert!((distance(p, s) - f(&c["miss_distance_km"])).abs() < 1e-9);
        let (pc, max) = (f(&c["probability"]), f(&c["max_probability"]));
        assert!((0.0..=1.0).contains(&pc) && max >= pc && max <= 1.0, "{c}");
    }
    // The collision: 16:55:59.8, 0.70 km with these sets (published
    // screenings report 0.58–0.70 km).
    let collision = &found[1];
    assert!(collision["tca"].as_str().unwrap().starts_with("2009-02-10T16:55:59.79"), "{collision}");
    assert!((f(&collision["miss_distance_km"]) - 0.698).abs() < 0.001);
    // At 5 km only the collision is left; with the default window it is
    // still found.
    let body = json!({"tle": catalog(), "start": "2009-02-10T00:00:00Z"});
    let answer = post("/v1/conjunctions", &body).await.json();
    assert_eq!(answer["conjunctions"].as_array().unwrap().len(), 1, "{answer}");
    assert_eq!(answer["threshold_km"], 5.0);
}

#[tokio::test]
async fn primaries_and_same_launch_pairs() {
    let body = json!({"tle": catalog(), "start": "2009-02-10T16:00:00Z", "duration_s": 7200, "primaries": [24946]});
    let answer = post("/v1/conjunctions", &body).await.json();
    let found = answer["conjunctions"].as_array().unwrap();
    assert_eq!(found.len(), 1, "{answer}");
    // The primary asked for, though its id is the higher.
    assert_eq!(found[0]["primary"]["norad_id"], 24946);
    let ric_as_primary = vec3(&found[0]["miss_ric_km"]);
    let answer =
        post("/v1/conjunctions", &json!({"tle": catalog(), "start": "2009-02-10T16:00:00Z", "duration_s": 7200}))
            .await
            .json();
    assert_ne!(vec3(&answer["conjunctions"][0]["miss_ric_km"]), ric_as_primary);

    let reply = post(
        "/v1/conjunctions",
        &json!({"tle": catalog(), "start": "2009-02-10T16:00:00Z", "primaries": [22675, 25544]}),
    )
    .await;
    let problem = assert_problem(&reply, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(problem["errors"][0]["pointer"], "/primaries/1", "{problem}");

    // Two sets of one launch (the second renamed into it) are skipped when asked.
    let f = fixture();
    let cosmos = f["cosmos_2251"].as_str().unwrap().replace("93036A  ", "97051B  ");
    let (line1, line2) = cosmos.split_once('\n').unwrap();
    let tle = format!("{}\n{}\n{}", f["iridium_33"].as_str().unwrap(), with_checksum(line1), line2);
    let body = json!({"tle": tle, "start": "2009-02-10T16:00:00Z", "duration_s": 7200, "exclude_same_launch": true});
    let answer = post("/v1/conjunctions", &body).await.json();
    assert_eq!(answer["conjunctions"].as_array().unwrap().len(), 0, "{answer}");
    let body = json!({"tle": tle, "start": "2009-02-10T16:00:00Z", "duration_s": 7200});
    assert_eq!(post("/v1/conjunctions", &body).await.json()["conjunctions"].as_array().unwrap().len(), 1);
}

#[tokio::test]
async fn csv_and_cdm_hold_the_json_answer() {
    let body = json!({"tle": format!("{}\n{}", catalog(), "1 bad"), "strict": false, "start": "2009-02-10T16:00:00Z", "duration_s": 7200, "threshold_km": 50});
    let json_answer = post("/v1/conjunctions", &body).await.json();
    let count = json_answer["conjunctions"].as_array().unwrap().len();
    assert_eq!(count, 3);

    let mut csv_body = body.clone();
    csv_body["format"] = json!("csv");
    let reply = post("/v1/conjunctions", &csv_body).await;
    assert_eq!(reply.status, StatusCode::OK);
    assert!(reply.headers["content-type"].to_str().unwrap().starts_with("text/csv"));
    let text = String::from_utf8(reply.body.to_vec()).unwrap();
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let headers = reader.headers().unwrap().clone();
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    let column = |name: &str| headers.iter().position(|h| h == name).unwrap();
    assert_eq!(rows.len(), count + json_answer["errors"].as_array().unwrap().len());
    for (row, c) in rows.iter().zip(json_answer["conjunctions"].as_array().unwrap()) {
        assert_eq!(&row[column("tca")], c["tca"].as_str().unwrap());
        assert_eq!(row[column("miss_distance_km")].parse::<f64>().unwrap(), f(&c["miss_distance_km"]));
        assert_eq!(row[column("probability")].parse::<f64>().unwrap(), f(&c["probability"]));
        assert_eq!(
            row[column("secondary_norad_id")].parse::<u64>().unwrap(),
            c["secondary"]["norad_id"].as_u64().unwrap()
        );
    }
    assert!(!rows[count][column("reason")].is_empty());

    let mut cdm_body = body.clone();
    cdm_body["format"] = json!("cdm");
    let reply = post("/v1/conjunctions", &cdm_body).await;
    assert_eq!(reply.status, StatusCode::OK);
    let text = String::from_utf8(reply.body.to_vec()).unwrap();
    assert_eq!(text.matches("CCSDS_CDM_VERS = 1.0\n").count(), count);
    assert!(text.contains("\nCOLLISION_PROBABILITY_METHOD = FOSTER-1992\n"));
    assert!(text.contains("\nOBJECT = OBJECT2\nOBJECT_DESIGNATOR = 24946\n"), "{text}");
}

#[tokio::test]
async fn bad_fields_are_422_at_their_pointer() {
    let base = json!({"tle": catalog(), "start": "2009-02-10T16:00:00Z"});
    for (field, value, pointer) in [
        ("threshold_km", json!(0), "/threshold_km"),
        ("threshold_km", json!(51), "/threshold_km"),
        ("duration_s", json!(8 * 86_400), "/duration_s"),
        ("duration_s", json!(-1), "/duration_s"),
        ("hard_body_radius_m", json!(0), "/hard_body_radius_m"),
        ("sigma_ric_km", json!([0.1, 0.3]), "/sigma_ric_km"),
        ("sigma_ric_km", json!([0.1, 0.0, 0.1]), "/sigma_ric_km/1"),
        ("start", json!("yesterday"), "/start"),
    ] {
        let mut body = base.clone();
        body[field] = value.clone();
        let reply = post("/v1/conjunctions", &body).await;
        let problem = assert_problem(&reply, StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(problem["errors"][0]["pointer"], pointer, "{field} = {value}: {problem}");
    }
}

#[tokio::test]
async fn a_crowd_of_one_set_under_many_ids_is_refused_at_its_budget() {
    let f = fixture();
    let iridium = f["iridium_33"].as_str().unwrap();
    let (line1, line2) = iridium.split_once('\n').unwrap();
    let tle: String = (0..3_000)
        .map(|k| {
            let id = format!("{:05}", 60_000 + k);
            let l1 = with_checksum(&format!("1 {id}{}", &line1[7..]));
            let l2 = with_checksum(&format!("2 {id}{}", &line2[7..]));
            format!("{l1}\n{l2}\n")
        })
        .collect();
    let reply =
        post("/v1/conjunctions", &json!({"tle": tle, "start": "2009-02-10T16:00:00Z", "duration_s": 86_400})).await;
    let problem = assert_problem(&reply, StatusCode::UNPROCESSABLE_ENTITY);
    assert!(problem["detail"].as_str().unwrap().contains("denser"), "{problem}");
}
