//! The OpenAPI document: utoipa's output, plus what every operation shares (the
//! problem responses) and this server's limits.

use serde_json::{Value, json};
use utoipa::OpenApi;

use crate::api::http::problem::{InputError, PROBLEM_JSON, Problem, ProblemKind};
use crate::api::request::source::{OMM_SCHEMA, omm_record_schema};
use crate::config::Limits;

#[derive(OpenApi)]
#[openapi(
    info(
        title = "satrack",
        description = "Satellite tracking and pointing: element sets (TLE, 3LE, CelesTrak OMM) in; \
orbital elements, orbit geometry, ground tracks and footprints (GeoJSON), look angles, passes and \
attitude solutions out.\n\n\
Conventions: every numeric field ends in its unit (`_deg`, `_km`, `_m`, `_s`, `_km_s`, `_min`, \
`_rev_per_day`); times are RFC 3339 UTC; longitudes out are in [-180, 180), longitudes in may be \
in [-180, 360]. SGP4 output is in TEME; ECEF is TEME rotated about Z by GMST (IAU-82) with \
UT1 = UTC and no polar motion, which leaves up to 17 m of frame error at the surface (about 50 m \
at GEO) and at most 0.0038 degrees of Earth rotation (|UT1 - UTC| <= 0.9 s).\n\n\
Errors are RFC 9457 problem documents (`application/problem+json`): 400 malformed JSON, \
413 body too large, 415 not JSON, 422 unusable values (with JSON pointers and, for element \
sets, line and columns), 503 overloaded (with Retry-After), 404 and 405 for unknown routes \
and methods, and 408, 414 and 431 for requests sent too slowly or too large.\n\n\
Every request's work is bounded; this server's limits are in `x-satrack-limits` and in the \
schemas (`maxItems`, `maximum`).",
        license(name = "MIT", identifier = "MIT"),
    ),
    servers(
        (url = "/", description = "The server that serves this document"),
        (url = "http://127.0.0.1:8080", description = "`cargo run --release` on this machine"),
    ),
    security(),
    components(schemas(Problem, InputError)),
    tags(
        (name = "elements", description = "Element sets and mean elements (the thesis' Extract_Orbit)"),
        (name = "propagation", description = "SGP4/SDP4 and two-body states, frames and look angles"),
        (name = "geometry", description = "Ground tracks and access areas as GeoJSON, orbits in 3-D (View_SSP, View_IAA, View_Orbit)"),
        (name = "attitude", description = "Pointing the boresight at a ground target (Attitude_Estimation)"),
        (name = "sky", description = "The Sun, the Moon and the night side of the Earth"),
        (name = "service", description = "Health and documentation"),
    )
)]
/// The document root: info, servers, security (none), tags and the shared schemas.
pub struct ApiDoc;

/// The answers any operation may get besides its own: what the connection
/// layer says of every request, and for the compute operations what their
/// bodies may cause.
fn shared_responses(responses: &mut serde_json::Map<String, Value>, compute: bool) {
    let mut shared = vec![
        (
            "400",
            if compute {
                "Malformed JSON, or a request that is not HTTP/1.1"
            } else {
                "A request that is not HTTP/1.1"
            },
        ),
        (
            "408",
            "Headers or body sent too slowly (a body slower than min_body_rate_bytes_s after its first second, or not whole in time)",
        ),
        ("413", "Request body larger than max_body_bytes (also when only declared so)"),
        ("414", "Request target longer than 8 KiB"),
        ("431", "Request head larger than 32 KiB"),
        ("500", "Server bug (logged)"),
    ];
    if compute {
        shared.push(("415", "Content-Type is not application/json, or Content-Encoding is neither gzip nor identity"));
        shared.push(("422", "Values that cannot be used, with JSON pointers (and TLE line and columns)"));
    }
    for (status, description) in shared {
        responses.insert(status.into(), problem_response(description));
    }
    let mut overloaded = problem_response(if compute {
        "Too many requests or connections at once, or the request timed out; retry after Retry-After seconds"
    } else {
        "Too many connections at once; retry after Retry-After seconds"
    });
    overloaded["headers"] = json!({"Retry-After": {
        "description": "Seconds to wait before retrying",
        "schema": {"type": "integer", "minimum": 0},
    }});
    responses.insert("503".into(), overloaded);
}

fn problem_response(description: &str) -> Value {
    json!({
        "description": description,
        "content": {PROBLEM_JSON: {"schema": {"$ref": "#/components/schemas/Problem"}}}
    })
}

/// Adds the shared problem responses and the limits to utoipa's document.
pub fn finish(document: utoipa::openapi::OpenApi, limits: &Limits) -> Value {
    let mut document = serde_json::to_value(document).unwrap_or_default();
    if let Some(paths) = document.get_mut("paths").and_then(Value::as_object_mut) {
        for item in paths.values_mut().filter_map(Value::as_object_mut) {
            for (method, operation) in item.iter_mut() {
                let Some(responses) = operation.get_mut("responses").and_then(Value::as_object_mut) else { continue };
                shared_responses(responses, method == "post");
            }
        }
    }
    if let Some(schemas) = document.pointer_mut("/components/schemas").and_then(Value::as_object_mut) {
        for (name, schema) in schemas.iter_mut().filter(|(name, _)| name.ends_with("Request")) {
            describe_request(name, schema);
        }
        schemas.insert(OMM_SCHEMA.to_owned(), omm_record_schema());
    }
    document_problems(&mut document);
    document["x-satrack-limits"] = serde_json::to_value(limits).unwrap_or_default();
    set_limit(&mut document, "EphemerisRequest", "times", "maxItems", limits.max_samples);
    set_limit(&mut document, "OrbitRequest", "points", "maximum", limits.max_samples);
    set_limit(&mut document, "PassesRequest", "duration_s", "maximum", limits.max_pass_days * 86_400);
    set_limit(&mut document, "PassesRequest", "observers", "maxItems", limits.max_stations);
    set_limit(&mut document, "EclipsesRequest", "duration_s", "maximum", limits.max_pass_days * 86_400);
    set_limit(&mut document, "CatalogPassesRequest", "duration_s", "maximum", limits.max_catalog_pass_days * 86_400);
    set_limit(&mut document, "CatalogPassesRequest", "observers", "maxItems", limits.max_stations);
    document
}

/// What the derive cannot say about request bodies: element-set text that is not
/// empty, RFC 3339 times, and that exactly one of `tle` and `omm` is given.
fn describe_request(name: &str, schema: &mut Value) {
    let Some(properties) = schema.get_mut("properties").and_then(Value::as_object_mut) else { return };
    let orbit_source = properties.contains_key("tle") && properties.contains_key("omm");
    if let Some(tle) = properties.get_mut("tle") {
        tle["minLength"] = json!(1);
    }
    for key in ["time", "start", "stop"] {
        if let Some(field) = properties.get_mut(key) {
            field["format"] = json!("date-time");
        }
    }
    if let Some(items) = properties.get_mut("times").and_then(|t| t.get_mut("items")) {
        items["format"] = json!("date-time");
    }
    if orbit_source {
        schema["allOf"] = json!([{"anyOf": one_orbit_source()}]);
    }
    if name == "PositionsRequest" {
        schema["required"] = json!(["time"]);
    }
}

/// Exactly one of `tle` and `omm`, where null is absent: a `tle` string and no
/// `omm`, or an `omm` and no `tle`. The two exclude each other, so `anyOf`
/// means `oneOf` here (and lint rules that cannot see that through the types
/// do not flag it). It sits in an `allOf` beside the request's
/// own properties: openapi-typescript then types the request as its fields and
/// one of the two sources, and openapi-python-client keeps the request as one
/// class (a bare `oneOf` there would make it a union of the two branches,
/// without the other fields).
fn one_orbit_source() -> Value {
    json!([
        {
            "title": "TLE source",
            "type": "object",
            "required": ["tle"],
            "properties": {"tle": {"type": "string"}, "omm": {"type": "null"}},
        },
        {
            "title": "OMM source",
            "type": "object",
            "required": ["omm"],
            "properties": {"tle": {"type": "null"}, "omm": {"not": {"type": "null"}}},
        },
    ])
}

/// Lists every [`ProblemKind`] in `x-satrack-problems` and in the description
/// of the `Problem` schema's `type`, so that clients can match on them.
fn document_problems(document: &mut Value) {
    let kinds: Vec<Value> = ProblemKind::ALL
        .iter()
        .map(|kind| json!({"type": kind.uri(), "title": kind.title(), "status": kind.status().as_u16()}))
        .collect();
    if let Some(field) = document.pointer_mut("/components/schemas/Problem/properties/type") {
        let mut description = field["description"].as_str().unwrap_or_default().to_owned();
        description.push_str(" The types this service names:");
        for kind in ProblemKind::ALL {
            description.push_str(&format!("\n- `{}` ({}): {}", kind.uri(), kind.status().as_u16(), kind.title()));
        }
        field["description"] = json!(description);
    }
    document["x-satrack-problems"] = Value::Array(kinds);
}

fn set_limit(document: &mut Value, schema: &str, property: &str, keyword: &str, value: u64) {
    if let Some(property) = document
        .pointer_mut(&format!("/components/schemas/{schema}/properties/{property}"))
        .and_then(Value::as_object_mut)
    {
        property.insert(keyword.to_owned(), json!(value));
    }
}
