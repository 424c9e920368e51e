//! The OpenAPI document's schemas against the service's real answers, read by
//! an independent JSON Schema (2020-12) validator: what generated clients and
//! schemathesis rely on.

use std::collections::BTreeSet;

use axum::http::StatusCode;
use serde_json::{Value, json};

use crate::common::*;

const ISS: &str = "ISS (ZARYA)\n1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";
const MERIDIAN: &str = "MERIDIAN 7\n1 40296U 14069A   23185.47041009 -.00000155  00000+0  00000+0 0  9995\n2 40296  63.6127 339.5984 7126346 273.6989  14.7283  2.00604662 63585";

async fn document() -> Value {
    get("/openapi.json").await.json()
}

/// A validator of `pointer` (`#/components/schemas/…`) in `document`, its
/// `$ref`s resolved in the document, formats asserted.
fn validator(document: &Value, pointer: &str) -> jsonschema::Validator {
    let schema = json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$ref": pointer,
        "components": document["components"],
    });
    jsonschema::options().should_validate_formats(true).build(&schema).unwrap_or_else(|e| panic!("{pointer}: {e}"))
}

fn errors(validator: &jsonschema::Validator, value: &Value) -> Vec<String> {
    validator.iter_errors(value).map(|e| format!("{} at {}", e, e.instance_path())).collect()
}

/// The document with every response object schema closed
/// (`unevaluatedProperties: false`), so that a key an answer has and its
/// schema does not declare is an error. Schemas that are parts of an `allOf`
/// stay open: the whole they are part of is closed instead.
fn closed(document: &Value) -> Value {
    let mut document = document.clone();
    let text = document["components"]["schemas"].to_string();
    let parts: BTreeSet<String> = document["components"]["schemas"]
        .as_object()
        .unwrap()
        .values()
        .filter_map(|schema| schema["allOf"].as_array())
        .flatten()
        .filter_map(|part| part["$ref"].as_str().map(str::to_owned))
        .collect();
    assert!(text.contains("allOf"), "the walk above would find no parts");
    for (name, schema) in document["components"]["schemas"].as_object_mut().unwrap() {
        let reference = format!("#/components/schemas/{name}");
        if (schema.get("properties").is_some() || schema.get("allOf").is_some()) && !parts.contains(&reference) {
            schema["unevaluatedProperties"] = json!(false);
        }
    }
    document
}

/// The schema pointer of an operation's 200 answer: the first media type
/// listed, which generated clients type the answer by (openapi-python-client
/// takes the first JSON one), so it must be the JSON answer's.
fn answer_schema(document: &Value, path: &str) -> String {
    let content = document["paths"][path]["post"]["responses"]["200"]["content"].as_object().unwrap();
    let (_, media) = content.iter().next().unwrap();
    media["schema"]["$ref"].as_str().unwrap_or_else(|| panic!("{path}: the answer has no named schema")).to_owned()
}

/// An answer's values with their schemas: the JSON answer with the
/// operation's, or each event of an event stream with its data's.
fn answers(document: &Value, path: &str, reply: &Reply) -> Vec<(String, Value)> {
    if reply.content_type != "text/event-stream" {
        return vec![(answer_schema(document, path), reply.json())];
    }
    let text = String::from_utf8(reply.body.clone()).unwrap();
    text.split("\n\n")
        .filter(|block| !block.trim().is_empty())
        .map(|block| {
            let name = block.lines().find_map(|l| l.strip_prefix("event: ")).unwrap_or("data");
            let data = block.lines().find_map(|l| l.strip_prefix("data: ")).unwrap();
            let schema = match name {
                "data" => "TrackSampleDto",
                "aos" | "los" => "StreamPassDto",
                "retune" => "RetuneDto",
                "end" => "StreamEndDto",
                other => panic!("{path}: an event {other}: {data}"),
            };
            (format!("#/components/schemas/{schema}"), serde_json::from_str(data).unwrap())
        })
        .collect()
}

/// Requests for every compute operation: the documented examples, and the
/// variants whose answers have more fields.
fn requests(document: &Value) -> Vec<(String, Value)> {
    let mut requests = Vec::new();
    for (path, item) in document["paths"].as_object().unwrap() {
        let Some(body) = item["post"]["requestBody"]["content"]["application/json"]["schema"]["$ref"].as_str() else {
            continue;
        };
        let name = body.rsplit('/').next().unwrap();
        requests.push((path.clone(), document["components"]["schemas"][name]["example"].clone()));
    }
    let observer = json!({"lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10});
    let start = "2023-07-05T00:00:00Z";
    let catalog = format!("{ISS}\n{MERIDIAN}");
    requests.extend([
        ("/v1/ground-track".to_owned(), json!({"tle": ISS, "start": start, "duration_s": 5400, "step_s": 60, "points": true})),
        (
            "/v1/ground-track".to_owned(),
            json!({"tle": ISS, "start": start, "duration_s": 5400, "step_s": 60, "points": true, "split_by_illumination": true}),
        ),
        ("/v1/footprint".to_owned(), json!({"tle": ISS, "time": start, "min_elevation_deg": 90})),
        ("/v1/positions".to_owned(), json!({"tle": catalog, "time": start, "observer": observer, "frequency_hz": 437.8e6})),
        ("/v1/positions".to_owned(), json!({"tle": format!("{catalog}\nnot a set"), "time": start})),
        ("/v1/terminator".to_owned(), json!({"time": start, "twilight": true})),
        (
            "/v1/ephemeris".to_owned(),
            json!({"tle": ISS, "start": start, "stop": "2023-07-05T00:05:00Z", "step_s": 60, "observer": observer, "frequency_hz": 437.8e6}),
        ),
        (
            "/v1/passes".to_owned(),
            json!({"tle": ISS, "start": start, "duration_s": 86400, "observer": observer, "track_step_s": 30}),
        ),
        ("/v1/attitude".to_owned(), json!({"tle": ISS, "time": start, "target": {"lat_deg": 80, "lon_deg": 120}})),
        (
            "/v1/track/stream".to_owned(),
            json!({"tle": ISS, "start": start, "duration_s": 7200, "rate_hz": 0.1,
                   "observer": {"lat_deg": -30.0346, "lon_deg": -51.2177, "refraction": "radio"}}),
        ),
        (
            "/v1/passes".to_owned(),
            json!({"tle": ISS, "start": start, "duration_s": 86400, "track_step_s": 30, "retune_hz": 1000,
                   "observer": {"lat_deg": -30.0346, "lon_deg": -51.2177, "rotator": {"azimuth_range_deg": [0, 450]}},
                   "links": [{"name": "u/v", "downlink_hz": 437.8e6, "uplink_hz": 145.99e6}]}),
        ),
    ]);
    requests
}

/// Every key of `value` (at any depth) whose value is an RFC 3339 time.
fn time_keys(value: &Value, keys: &mut BTreeSet<String>) {
    match value {
        Value::Object(map) => {
            for (key, value) in map {
                let is_time = |v: &Value| v.as_str().is_some_and(|s| chrono::DateTime::parse_from_rfc3339(s).is_ok());
                if is_time(value)
                    || value.as_array().is_some_and(|items| !items.is_empty() && items.iter().all(is_time))
                {
                    keys.insert(key.clone());
                }
                time_keys(value, keys);
            }
        }
        Value::Array(items) => items.iter().for_each(|item| time_keys(item, keys)),
        _ => {}
    }
}

/// Every property schema in `schema`, with its name, at any depth.
fn properties<'a>(schema: &'a Value, found: &mut Vec<(&'a str, &'a Value)>) {
    match schema {
        Value::Object(map) => {
            if let Some(Value::Object(own)) = map.get("properties") {
                found.extend(own.iter().map(|(name, property)| (name.as_str(), property)));
            }
            map.values().for_each(|value| properties(value, found));
        }
        Value::Array(items) => items.iter().for_each(|item| properties(item, found)),
        _ => {}
    }
}

fn is_string(schema: &Value) -> bool {
    let string = |t: &Value| t == "string" || t.as_array().is_some_and(|types| types.contains(&json!("string")));
    string(&schema["type"]) || schema["oneOf"].as_array().is_some_and(|branches| branches.iter().any(is_string))
}

#[tokio::test]
async fn every_answer_matches_its_documented_schema_and_declares_every_key() {
    let document = document().await;
    let strict = closed(&document);
    let requests = requests(&document);
    for (path, body) in &requests {
        let reply = post(path, body).await;
        assert_eq!(reply.status, StatusCode::OK, "{path} {body}: {}", String::from_utf8_lossy(&reply.body));
        let mut validators = std::collections::BTreeMap::new();
        for (schema, value) in answers(&document, path, &reply) {
            let validator = validators.entry(schema.clone()).or_insert_with(|| validator(&strict, &schema));
            let problems = errors(validator, &value);
            assert!(problems.is_empty(), "{path} {body}: {value} does not match {schema}:\n{}", problems.join("\n"));
        }
    }
    let geojson = ["/v1/ground-track", "/v1/footprint", "/v1/positions", "/v1/terminator"];
    for path in geojson {
        assert!(requests.iter().any(|(p, _)| p == path), "{path} is not checked");
    }
}

#[tokio::test]
async fn geojson_geometries_have_typed_coordinates() {
    let document = document().await;
    let schemas = &document["components"]["schemas"];
    let depth = |name: &str| {
        let mut depth = 0;
        let mut schema = &schemas[name]["properties"]["coordinates"];
        while schema["type"] == "array" {
            depth += 1;
            schema = &schema["items"];
        }
        assert_eq!(schema["type"], "number", "{name}: positions are not numbers");
        depth
    };
    assert_eq!(depth("Point"), 1);
    assert_eq!(depth("MultiLineString"), 3);
    assert_eq!(depth("Polygon"), 3);
    assert_eq!(depth("MultiPolygon"), 4);
    for (name, type_) in [("Point", "PointType"), ("Polygon", "PolygonType"), ("MultiPolygon", "MultiPolygonType")] {
        assert_eq!(schemas[name]["properties"]["type"]["$ref"], format!("#/components/schemas/{type_}"));
        assert_eq!(schemas[type_]["enum"], json!([name]));
    }
    // A ring that is not numbers, or a point of the wrong shape, is refused.
    let footprint = validator(&document, "#/components/schemas/Footprint");
    let feature = |geometry: Value| {
        json!({"type": "Feature", "geometry": geometry, "properties": {
            "name": null, "norad_id": 1, "time": "2023-07-05T00:00:00Z", "subpoint": {"lat_deg": 0, "lon_deg": 0},
            "alt_km": 400, "min_elevation_deg": 0, "earth_central_angle_deg": 20, "ground_radius_km": 2000,
            "earth": "wgs84", "earth_orientation": "iers", "eop": "measured", "pole": null, "vertices": 4,
            "empty": false}})
    };
    let ring = json!([[0, 0], [1, 0], [1, 1], [0, 0]]);
    assert!(footprint.is_valid(&feature(json!({"type": "Polygon", "coordinates": [ring]}))));
    assert!(footprint.is_valid(&feature(json!({"type": "MultiPolygon", "coordinates": [[ring]]}))));
    assert!(footprint.is_valid(&feature(Value::Null)));
    assert!(!footprint.is_valid(&feature(json!({"type": "Polygon", "coordinates": [[["0", "0"]]]}))));
    assert!(!footprint.is_valid(&feature(json!({"type": "Polygon", "coordinates": ring}))));
    assert!(!footprint.is_valid(&feature(json!({"type": "Point", "coordinates": [0, 0]}))));
}

#[tokio::test]
async fn every_timestamp_has_the_date_time_format() {
    let document = document().await;
    let mut keys = BTreeSet::new();
    for (path, body) in requests(&document) {
        for (_, value) in answers(&document, &path, &post(&path, &body).await) {
            time_keys(&value, &mut keys);
        }
        time_keys(&body, &mut keys);
    }
    for expected in ["time", "start", "stop", "epoch", "aos", "tca", "los"] {
        assert!(keys.contains(expected), "no answer had a {expected} time: {keys:?}");
    }
    let mut found = Vec::new();
    properties(&document["components"]["schemas"], &mut found);
    let mut checked = 0;
    for (name, property) in found {
        let described = property["description"].as_str().is_some_and(|d| d.contains("RFC 3339"));
        if !(keys.contains(name) || described) {
            continue;
        }
        let schema = if property["type"].as_array().is_some_and(|t| t.contains(&json!("array")))
            || property["type"] == "array"
        {
            &property["items"]
        } else {
            property
        };
        if is_string(schema) {
            assert_eq!(schema["format"], "date-time", "{name}: {property}");
            checked += 1;
        }
    }
    assert!(checked >= 30, "only {checked} timestamp properties found");
}

#[tokio::test]
async fn exactly_one_of_tle_and_omm_is_in_the_schema_as_the_server_reads_it() {
    let document = document().await;
    let omm = omm_example(&document);
    let sources = [
        json!({"tle": ISS}),
        json!({"omm": omm}),
        json!({"tle": ISS, "omm": null}),
        json!({"tle": null, "omm": omm}),
        json!({"tle": ISS, "omm": omm}),
        json!({}),
        json!({"tle": null}),
        json!({"tle": null, "omm": null}),
    ];
    let schemas = document["components"]["schemas"].as_object().unwrap();
    // A fit's prior is a source nested in its request, and its answer's
    // `omm` is an output.
    let with_source: Vec<&String> = schemas
        .iter()
        .filter(|(name, s)| s["properties"].get("omm").is_some() && !["Prior", "FitResponse"].contains(&name.as_str()))
        .map(|(name, _)| name)
        .collect();
    assert!(with_source.len() >= 10, "{with_source:?}");
    for name in with_source {
        let validator = validator(&document, &format!("#/components/schemas/{name}"));
        let mut example = schemas[name]["example"].clone();
        let map = example.as_object_mut().unwrap();
        map.remove("tle");
        map.remove("omm");
        let path = document["paths"]
            .as_object()
            .unwrap()
            .iter()
            .find(|(_, item)| {
                item["post"]["requestBody"]["content"]["application/json"]["schema"]["$ref"]
                    == format!("#/components/schemas/{name}")
            })
            .map(|(path, _)| path.clone())
            .unwrap();
        for source in &sources {
            let mut body = example.clone();
            body.as_object_mut().unwrap().extend(source.as_object().unwrap().clone());
            let valid = validator.is_valid(&body);
            let reply = post(&path, &body).await;
            // An example's times may be too far from this source's epoch: a 422
            // at their pointer is about them, while the server refuses a source
            // at the whole body's pointer.
            let refused =
                reply.status == StatusCode::UNPROCESSABLE_ENTITY && reply.json()["errors"][0]["pointer"] == "";
            assert!(
                reply.status == StatusCode::OK || reply.status == StatusCode::UNPROCESSABLE_ENTITY,
                "{path} {source}: {}",
                reply.status
            );
            assert_eq!(valid, !refused, "{path} {source}: schema-valid {valid}, answered {}", reply.json());
        }
    }
}

fn omm_example(document: &Value) -> Value {
    document["components"]["schemas"]["Omm"]["example"].clone()
}

#[tokio::test]
async fn one_named_omm_schema_with_the_keys_the_parser_requires() {
    let document = document().await;
    let schemas = &document["components"]["schemas"];
    let omm = &schemas["Omm"];
    assert!(
        !document.to_string().contains("\"description\":\"a CelesTrak OMM JSON object\""),
        "an anonymous OMM object is left"
    );
    for (name, schema) in schemas.as_object().unwrap() {
        // A fit's answer writes an OMM object, which its own test reads back.
        let Some(property) = schema["properties"].get("omm").filter(|_| name != "FitResponse") else { continue };
        let branches = property["oneOf"].as_array().unwrap_or_else(|| panic!("{name}: omm is not a oneOf"));
        // A catalog's record is an Omm or, listed in `errors`, anything else.
        let record = |branch: &Value| branch["anyOf"].get(0).unwrap_or(branch)["$ref"].clone();
        assert_eq!(record(&branches[0]), "#/components/schemas/Omm", "{name}");
        assert_eq!(record(&branches[1]["items"]), "#/components/schemas/Omm", "{name}");
        assert_eq!(branches[2]["type"], "string", "{name}");
        assert_eq!(branches[3]["type"], "null", "{name}");
    }
    let example = omm_example(&document);
    assert!(validator(&document, "#/components/schemas/Omm").is_valid(&example));
    assert_eq!(post("/v1/elements", &json!({"omm": example})).await.status, StatusCode::OK);
    let required: Vec<&str> = omm["required"].as_array().unwrap().iter().map(|k| k.as_str().unwrap()).collect();
    assert_eq!(required.len(), 9, "{required:?}");
    // Each required key is one the parser cannot do without, and the others it can.
    let mut minimal = json!({});
    for key in &required {
        minimal[*key] = example[*key].clone();
        let mut without = example.clone();
        without.as_object_mut().unwrap().remove(*key);
        let reply = post("/v1/elements", &json!({"omm": without})).await;
        let problem = assert_problem(&reply, StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(problem["errors"][0]["pointer"], format!("/omm/{key}"), "{problem}");
    }
    assert_eq!(post("/v1/elements", &json!({"omm": minimal})).await.status, StatusCode::OK);
    for key in omm["properties"].as_object().unwrap().keys().filter(|key| !required.contains(&key.as_str())) {
        let mut with_null = example.clone();
        with_null[key] = Value::Null;
        assert_eq!(post("/v1/elements", &json!({"omm": with_null})).await.status, StatusCode::OK, "{key}: null");
    }
}

/// A record that is not an `Omm` refuses a request for one element set, and
/// is listed in a catalog's `errors` while the others are answered: the
/// schemas say both, so that a client (or schemathesis) expecting a refusal
/// for a schema-violating body is not answered 200.
#[tokio::test]
async fn a_bad_omm_record_is_refused_alone_and_listed_in_a_catalog() {
    let document = document().await;
    let example = omm_example(&document);
    let mut wrong_type = example.clone();
    wrong_type["OBJECT_ID"] = json!([]);
    let mut no_epoch = example.clone();
    no_epoch.as_object_mut().unwrap().remove("EPOCH");
    let mut bad_class = example.clone();
    bad_class["CLASSIFICATION_TYPE"] = json!("X");
    let single = validator(&document, "#/components/schemas/ElementsRequest");
    let catalog = validator(&document, "#/components/schemas/PositionsRequest");
    let time = "2023-07-05T03:00:00Z";
    for bad in [wrong_type, no_epoch, bad_class, json!(5), json!("not a record")] {
        let alone = json!({"omm": [bad]});
        assert!(!single.is_valid(&alone), "{alone}");
        if bad.is_object() {
            assert!(!single.is_valid(&json!({"omm": bad})), "{bad}");
            let reply = post("/v1/elements", &json!({"omm": bad})).await;
            assert_problem(&reply, StatusCode::UNPROCESSABLE_ENTITY);
        }
        assert_problem(&post("/v1/elements", &alone).await, StatusCode::UNPROCESSABLE_ENTITY);

        let body = json!({"omm": [example, bad], "time": time});
        assert!(catalog.is_valid(&body), "{body}: {:?}", errors(&catalog, &body));
        let reply = post("/v1/positions", &body).await;
        assert_eq!(reply.status, StatusCode::OK, "{bad}");
        let answer = reply.json();
        assert_eq!(answer["count"], 1, "{answer}");
        assert_eq!(answer["errors"][0]["index"], 1, "{answer}");
        if bad.is_object() {
            let body = json!({"omm": bad, "time": time});
            assert!(catalog.is_valid(&body), "{body}");
            let reply = post("/v1/positions", &body).await;
            assert_eq!(reply.status, StatusCode::OK, "{bad}");
            assert_eq!(reply.json()["errors"][0]["index"], 0);
        }
    }
}
