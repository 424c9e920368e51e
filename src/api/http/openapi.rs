//! The OpenAPI document: utoipa's output, plus what every operation shares (the
//! problem responses) and this server's limits.

use serde_json::{Value, json};
use utoipa::OpenApi;

use crate::api::http::problem::{InputError, PROBLEM_JSON, Problem, ProblemKind};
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
    set_limit(&mut document, "TrackStreamRequest", "duration_s", "maximum", limits.max_stream_s);
    set_limit(&mut document, "CatalogPassesRequest", "duration_s", "maximum", limits.max_catalog_pass_days * 86_400);
    set_limit(&mut document, "CatalogPassesRequest", "observers", "maxItems", limits.max_stations);
    set_limit(&mut document, "ConjunctionsRequest", "duration_s", "maximum", limits.max_conjunction_days * 86_400);
    set_limit(&mut document, "ConjunctionsRequest", "primaries", "maxItems", limits.max_catalog_sets);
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

/// The schema of `omm`: one OMM JSON object, an array of them, or a string of
/// CCSDS OMM KVN or XML or CelesTrak's OMM CSV (the encodings are told apart
/// by the text, not by the schema).
pub fn omm_schema() -> utoipa::openapi::schema::Schema {
    use utoipa::openapi::{Ref, RefOr};
    let record = || RefOr::from(Ref::from_schema_name(OMM_SCHEMA));
    omm_alternatives(
        record(),
        record(),
        "An OMM instead of `tle`: a CelesTrak OMM JSON object, an array of them, or a string of CCSDS OMM KVN, \
         CCSDS OMM XML or CelesTrak's OMM CSV, told apart by the text. Exactly one of `tle` and `omm`.",
    )
}

/// The schema of a catalog's `omm`: as [`omm_schema`], but a record need not
/// be an [`omm_record_schema`] object. A catalog's records are read one by
/// one, and one that does not read is listed in the answer's `errors` while
/// the others are answered; the request is not refused for it, so the schema
/// does not say it would be.
pub fn omm_catalog_schema() -> utoipa::openapi::schema::Schema {
    use utoipa::openapi::schema::{AnyOfBuilder, ObjectBuilder, SchemaType, Type};
    use utoipa::openapi::{Ref, RefOr};
    let record = |other: ObjectBuilder, description: &str| {
        RefOr::from(utoipa::openapi::schema::Schema::from(
            AnyOfBuilder::new()
                .item(Ref::from_schema_name(OMM_SCHEMA))
                .item(other)
                .description(Some(description))
                .build(),
        ))
    };
    omm_alternatives(
        record(
            ObjectBuilder::new().schema_type(Type::Object),
            "One OMM record: an `Omm` object, or another object, which is listed in `errors`.",
        ),
        record(
            ObjectBuilder::new().schema_type(SchemaType::AnyValue),
            "An OMM record: an `Omm` object, or any other value, which is listed in `errors` by its index while \
             the other records are answered.",
        ),
        "A catalog as OMM instead of `tle`: a CelesTrak OMM JSON object, an array of them, or a string of CCSDS \
         OMM KVN, CCSDS OMM XML or CelesTrak's OMM CSV, told apart by the text. Exactly one of `tle` and `omm`. A \
         document that cannot be read is refused; a record that does not read is listed in `errors`.",
    )
}

/// `omm`'s four forms: `object`, an array of `item`s, a string, or null.
fn omm_alternatives(
    object: utoipa::openapi::RefOr<utoipa::openapi::schema::Schema>,
    item: utoipa::openapi::RefOr<utoipa::openapi::schema::Schema>,
    description: &str,
) -> utoipa::openapi::schema::Schema {
    use utoipa::openapi::schema::{ArrayBuilder, ObjectBuilder, OneOfBuilder, Type};
    OneOfBuilder::new()
        .item(object)
        .item(ArrayBuilder::new().items(item).description(Some("OMM JSON objects")))
        .item(
            ObjectBuilder::new()
                .schema_type(Type::String)
                .description(Some("CCSDS OMM KVN, CCSDS OMM XML or CelesTrak's OMM CSV")),
        )
        .item(ObjectBuilder::new().schema_type(Type::Null))
        .description(Some(description))
        .build()
        .into()
}

/// The schema of a station's `horizon`: 2 to
/// [`MAX_MASK_POINTS`](crate::passes::MAX_MASK_POINTS) points, each a pair
/// of numbers.
pub fn horizon_schema() -> utoipa::openapi::schema::Schema {
    use utoipa::openapi::schema::{ArrayBuilder, KnownFormat, ObjectBuilder, SchemaFormat, SchemaType, Type};
    let number = |description: &str| {
        ObjectBuilder::new()
            .schema_type(Type::Number)
            .format(Some(SchemaFormat::KnownFormat(KnownFormat::Double)))
            .description(Some(description))
    };
    // Two numbers, as `items` rather than `prefixItems`: client generators
    // read the former.
    let point = ArrayBuilder::new()
        .items(number("degrees"))
        .min_items(Some(2))
        .max_items(Some(2))
        .description(Some("[azimuth_deg, elevation_deg]: azimuth in [0, 360), elevation in [−5, 90]"));
    ArrayBuilder::new()
        .schema_type(SchemaType::from_iter([Type::Array, Type::Null]))
        .items(point)
        .min_items(Some(2))
        .max_items(Some(crate::passes::MAX_MASK_POINTS))
        .description(Some(
            "What stands around the station: `[[azimuth_deg, elevation_deg], …]`, 2 to 3,600 points in any order, \
             azimuths in [0, 360) and distinct, elevations in [−5, 90]. The mask between two points is linear in \
             azimuth, through north; a pass is then each interval in which the elevation is at or above \
             max(min_elevation_deg, mask) at the satellite's azimuth, so that one behind a hill for a while makes \
             two passes. Pass searches and overhead positions only.",
        ))
        .build()
        .into()
}

/// The name of the component [`omm_record_schema`] is.
pub const OMM_SCHEMA: &str = "Omm";

/// The schema of one CelesTrak OMM JSON object, as [`parse_omm`] reads it: its
/// required keys, and the others with their defaults. Numbers may be strings
/// holding one (as Space-Track serves them), null is absent, and other keys are
/// accepted.
pub fn omm_record_schema() -> serde_json::Value {
    use serde_json::json;
    let number = |description: &str| json!({"type": ["number", "string"], "description": description});
    let whole = |description: &str| json!({"type": ["integer", "string"], "minimum": 0, "description": description});
    let optional = |mut schema: serde_json::Value, default: serde_json::Value| {
        if let Some(types) = schema["type"].as_array_mut() {
            types.push(json!("null"));
        }
        schema["default"] = default;
        schema
    };
    let fixed = |value: &str, why: &str| json!({"type": ["string", "null"], "description": format!("{value} where given: {why}")});
    json!({
        "type": "object",
        "description": "A CelesTrak OMM JSON object (the `FORMAT=json` GP data). Numbers may be given as strings \
            holding one; null is absent; keys this service does not read are accepted, unless one looks like a \
            misspelling of a key the object lacks.",
        "required": [
            "EPOCH", "MEAN_MOTION", "ECCENTRICITY", "INCLINATION", "RA_OF_ASC_NODE", "ARG_OF_PERICENTER",
            "MEAN_ANOMALY", "NORAD_CAT_ID", "BSTAR",
        ],
        "properties": {
            "OBJECT_NAME": {"type": ["string", "null"], "description": "The satellite's name."},
            "OBJECT_ID": {"type": ["string", "null"], "description": "The international designator, e.g. 1998-067A."},
            "EPOCH": {
                "type": "string",
                "description": "UTC, `YYYY-MM-DDThh:mm:ss[.ffffff]` with an optional `Z`, in the years 1957-2100.",
                "example": "2023-07-05T02:37:56.372736",
            },
            "MEAN_MOTION": number("Mean motion, revolutions per day."),
            "ECCENTRICITY": number("Eccentricity, [0, 1)."),
            "INCLINATION": number("Inclination, degrees."),
            "RA_OF_ASC_NODE": number("Right ascension of the ascending node, degrees."),
            "ARG_OF_PERICENTER": number("Argument of perigee, degrees."),
            "MEAN_ANOMALY": number("Mean anomaly, degrees."),
            "NORAD_CAT_ID": {
                "type": ["integer", "string"], "minimum": 0, "maximum": 999_999_999,
                "description": "The NORAD catalog number, up to nine digits.",
            },
            "BSTAR": number("SGP4's drag term, 1/earth radii."),
            "MEAN_MOTION_DOT": optional(number("First derivative of the mean motion / 2, rev/day²."), json!(0)),
            "MEAN_MOTION_DDOT": optional(number("Second derivative of the mean motion / 6, rev/day³."), json!(0)),
            "EPHEMERIS_TYPE": optional(whole("Ephemeris type, [0, 9]."), json!(0)),
            "ELEMENT_SET_NO": optional(whole("Element set number, [0, 9999]."), json!(0)),
            "REV_AT_EPOCH": optional(whole("Revolution number at epoch, [0, 99999]."), json!(0)),
            "CLASSIFICATION_TYPE": {"enum": ["U", "C", "S", null], "default": "U", "description": "Unclassified, classified or secret."},
            "CENTER_NAME": fixed("EARTH", "SGP4 elements are geocentric."),
            "REF_FRAME": fixed("TEME", "the frame of SGP4's mean elements."),
            "TIME_SYSTEM": fixed("UTC", "the time system of SGP4 epochs."),
            "MEAN_ELEMENT_THEORY": fixed("SGP4", "the only theory this service propagates."),
        },
        "example": {
            "OBJECT_NAME": "ISS (ZARYA)", "OBJECT_ID": "1998-067A", "EPOCH": "2023-07-05T02:37:56.372736",
            "MEAN_MOTION": 15.49533251, "ECCENTRICITY": 0.0000584, "INCLINATION": 51.6388,
            "RA_OF_ASC_NODE": 239.6867, "ARG_OF_PERICENTER": 94.6274, "MEAN_ANOMALY": 310.4783,
            "NORAD_CAT_ID": 25544, "BSTAR": -0.0021640, "MEAN_MOTION_DOT": -0.00120065, "MEAN_MOTION_DDOT": 0,
        },
    })
}
