//! RFC 9457 problem documents: the one error type of the HTTP layer, the
//! problems of a body that does not deserialize, and the middleware that makes
//! every other non-2xx response (the framework's own) a problem document too.

use axum::body::Body;
use axum::extract::Request;
use axum::http::{HeaderValue, StatusCode, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use utoipa::ToSchema;

use crate::elements::{ElementsError, closest_name};
use crate::propagate::PropagationError;
use crate::time::GridError;

/// The media type of problem documents.
pub const PROBLEM_JSON: &str = "application/problem+json";

/// An RFC 9457 problem document.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[schema(example = json!({
    "type": "urn:satrack:problem:invalid-element-set",
    "title": "Invalid element set",
    "status": 422,
    "detail": "line 2, column 69: checksum: found 8, expected 7, the computed sum mod 10 of columns 1-68 (digits, '-' = 1)",
    "errors": [{"pointer": "/tle", "line": 2, "columns": [69, 69], "field": "checksum",
                "message": "line 2, column 69: checksum: found 8, expected 7, the computed sum mod 10 of columns 1-68 (digits, '-' = 1)"}]
}))]
pub struct Problem {
    /// A URI naming the kind of problem (`urn:satrack:problem:…`, or `about:blank`
    /// for plain HTTP errors).
    #[serde(rename = "type")]
    pub kind: String,
    /// Short summary of the kind of problem.
    pub title: String,
    /// The HTTP status code.
    pub status: u16,
    /// What went wrong in this request.
    pub detail: String,
    /// For input errors: each offending value.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub errors: Vec<InputError>,
}

/// One offending value of a request.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct InputError {
    /// JSON pointer (RFC 6901) into the request body; "" is the whole body.
    pub pointer: String,
    /// For element sets: the 1-based line in the submitted `tle` text.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub line: Option<usize>,
    /// For element sets: first and last 1-based column of the field.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub columns: Option<[usize; 2]>,
    /// For element sets: the field (TLE field name or OMM key).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub field: Option<String>,
    /// What is wrong and what was expected.
    pub message: String,
}

impl InputError {
    /// An error at `pointer` with `message`.
    pub fn at(pointer: impl Into<String>, message: impl Into<String>) -> Self {
        Self { pointer: pointer.into(), line: None, columns: None, field: None, message: message.into() }
    }

    /// An element-set error under `pointer`: `/tle`, or `/omm` (or `/omm/INDEX`
    /// for a record of an array) whose key is appended when the OMM is JSON; a key
    /// in OMM text has a line instead.
    pub fn element_set(pointer: &str, error: &ElementsError) -> Self {
        let pointer = if pointer.starts_with("/omm") && error.field != "omm" && error.line.is_none() {
            format!("{pointer}/{}", escape_pointer(&error.field))
        } else {
            pointer.to_owned()
        };
        Self {
            pointer,
            line: error.line,
            columns: error.columns.map(|(first, last)| [first, last]),
            field: Some(error.field.clone()),
            message: error.to_string(),
        }
    }
}

fn escape_pointer(token: &str) -> String {
    token.replace('~', "~0").replace('/', "~1")
}

/// Every kind of problem this service names, with its `type`, title and status.
///
/// Plain HTTP errors (an unknown route, a method not allowed, a body or a head
/// too large, a request hyper cannot parse) are not among them: they are
/// `about:blank` problems titled by their status.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProblemKind {
    /// Well-formed JSON with values that cannot be used.
    InvalidRequest,
    /// An element set that does not parse.
    InvalidElementSet,
    /// The satellite is below the decay radius at a requested time.
    SatelliteDecayed,
    /// A requested time is past the limit on the distance from the epoch.
    TimeOutOfRange,
    /// The model rejected the elements or diverged.
    PropagationFailed,
    /// The estimated work or memory is over the budget.
    TooMuchWork,
    /// The body is not JSON.
    MalformedJson,
    /// The body did not arrive in time.
    RequestTimeout,
    /// The body is not sent as JSON.
    UnsupportedMediaType,
    /// No slot or memory free now, or the request ran out of time.
    Overloaded,
    /// A server bug.
    Internal,
}

impl ProblemKind {
    /// Every kind, in the order the documentation lists them.
    pub const ALL: [Self; 11] = [
        Self::InvalidRequest,
        Self::InvalidElementSet,
        Self::SatelliteDecayed,
        Self::TimeOutOfRange,
        Self::PropagationFailed,
        Self::TooMuchWork,
        Self::MalformedJson,
        Self::RequestTimeout,
        Self::UnsupportedMediaType,
        Self::Overloaded,
        Self::Internal,
    ];

    /// The slug, `type` without its `urn:satrack:problem:` prefix.
    pub fn slug(self) -> &'static str {
        match self {
            Self::InvalidRequest => "invalid-request",
            Self::InvalidElementSet => "invalid-element-set",
            Self::SatelliteDecayed => "satellite-decayed",
            Self::TimeOutOfRange => "time-out-of-range",
            Self::PropagationFailed => "propagation-failed",
            Self::TooMuchWork => "too-much-work",
            Self::MalformedJson => "malformed-json",
            Self::RequestTimeout => "request-timeout",
            Self::UnsupportedMediaType => "unsupported-media-type",
            Self::Overloaded => "overloaded",
            Self::Internal => "internal",
        }
    }

    /// The problem document's `title`.
    pub fn title(self) -> &'static str {
        match self {
            Self::InvalidRequest => "Invalid request",
            Self::InvalidElementSet => "Invalid element set",
            Self::SatelliteDecayed => "Satellite decayed",
            Self::TimeOutOfRange => "Time too far from the epoch",
            Self::PropagationFailed => "Propagation failed",
            Self::TooMuchWork => "Request too costly",
            Self::MalformedJson => "Malformed JSON",
            Self::RequestTimeout => "Request timeout",
            Self::UnsupportedMediaType => "Unsupported media type",
            Self::Overloaded => "Service overloaded",
            Self::Internal => "Internal server error",
        }
    }

    /// The HTTP status.
    pub fn status(self) -> StatusCode {
        match self {
            Self::InvalidRequest
            | Self::InvalidElementSet
            | Self::SatelliteDecayed
            | Self::TimeOutOfRange
            | Self::PropagationFailed
            | Self::TooMuchWork => StatusCode::UNPROCESSABLE_ENTITY,
            Self::MalformedJson => StatusCode::BAD_REQUEST,
            Self::RequestTimeout => StatusCode::REQUEST_TIMEOUT,
            Self::UnsupportedMediaType => StatusCode::UNSUPPORTED_MEDIA_TYPE,
            Self::Overloaded => StatusCode::SERVICE_UNAVAILABLE,
            Self::Internal => StatusCode::INTERNAL_SERVER_ERROR,
        }
    }

    /// The problem document's `type`.
    pub fn uri(self) -> String {
        format!("urn:satrack:problem:{}", self.slug())
    }
}

/// Every error the HTTP layer answers with.
#[derive(Debug, Clone)]
pub struct ApiError {
    status: StatusCode,
    /// `None` for a plain HTTP problem (`about:blank`).
    kind: Option<ProblemKind>,
    detail: String,
    errors: Vec<InputError>,
    retry_after_s: Option<u64>,
}

impl ApiError {
    fn new(kind: ProblemKind, detail: impl Into<String>) -> Self {
        Self { status: kind.status(), kind: Some(kind), detail: detail.into(), errors: Vec::new(), retry_after_s: None }
    }

    /// A problem of `kind` about one offending value.
    fn input(kind: ProblemKind, error: InputError) -> Self {
        let mut problem = Self::new(kind, error.message.clone());
        problem.errors.push(error);
        problem
    }

    /// 422: well-formed JSON with values that cannot be used.
    pub fn invalid(error: InputError) -> Self {
        Self::input(ProblemKind::InvalidRequest, error)
    }

    /// 422 for an element set that does not parse.
    pub fn element_set(pointer: &str, error: &ElementsError) -> Self {
        Self::input(ProblemKind::InvalidElementSet, InputError::element_set(pointer, error))
    }

    /// 422 for a propagation that failed (decay, divergence, time span).
    pub fn propagation(error: &PropagationError, pointer: &str) -> Self {
        let kind = match error {
            PropagationError::Decayed { .. } => ProblemKind::SatelliteDecayed,
            PropagationError::TooFarFromEpoch { .. } => ProblemKind::TimeOutOfRange,
            PropagationError::Elements { .. } | PropagationError::Diverged { .. } => ProblemKind::PropagationFailed,
            // Whoever compute() answers (on a timeout) gets its own 503.
            PropagationError::Cancelled => return Self::unavailable(error.to_string(), 1),
        };
        Self::input(kind, InputError::at(pointer, error.to_string()))
    }

    /// 422 for a request whose estimated work or memory is over the budget, at
    /// `pointer`; `detail` says how to fit.
    pub fn too_costly(pointer: &str, detail: impl Into<String>) -> Self {
        Self::input(ProblemKind::TooMuchWork, InputError::at(pointer, detail))
    }

    /// 422 for a time grid that cannot be built.
    pub fn grid(error: &GridError, pointer: &str) -> Self {
        Self::invalid(InputError::at(pointer, error.to_string()))
    }

    /// 400: the body is not JSON.
    pub fn malformed(detail: impl Into<String>) -> Self {
        Self::new(ProblemKind::MalformedJson, detail)
    }

    /// 408: the client took too long to send its request.
    pub fn request_timeout(detail: impl Into<String>) -> Self {
        Self::new(ProblemKind::RequestTimeout, detail)
    }

    /// 415: the body is not sent as JSON.
    pub fn unsupported_media_type() -> Self {
        Self::new(
            ProblemKind::UnsupportedMediaType,
            "send the request body as JSON with Content-Type: application/json",
        )
    }

    /// 415: the body is compressed in a way this server does not read.
    pub fn unsupported_encoding() -> Self {
        Self::new(
            ProblemKind::UnsupportedMediaType,
            "send the request body as it is or gzipped (Content-Encoding: gzip); no other encoding is read",
        )
    }

    /// 413: the body is, or is declared to be, larger than this server accepts.
    pub fn too_large() -> Self {
        Self::status(
            StatusCode::PAYLOAD_TOO_LARGE,
            "the request body is larger than this server accepts (see x-satrack-limits in /openapi.json)",
        )
    }

    /// 503 with Retry-After: too many requests at once, or a request that ran too long.
    pub fn unavailable(detail: impl Into<String>, retry_after_s: u64) -> Self {
        let mut problem = Self::new(ProblemKind::Overloaded, detail);
        problem.retry_after_s = Some(retry_after_s);
        problem
    }

    /// 500: a bug; the detail says no more than that.
    pub fn internal() -> Self {
        Self::new(ProblemKind::Internal, "the request failed because of a server bug; it has been logged")
    }

    /// Any status, as a plain HTTP problem (`type: about:blank`).
    pub fn status(status: StatusCode, detail: impl Into<String>) -> Self {
        Self { status, kind: None, detail: detail.into(), errors: Vec::new(), retry_after_s: None }
    }

    fn problem(&self) -> Problem {
        Problem {
            kind: self.kind.map_or_else(|| "about:blank".to_owned(), ProblemKind::uri),
            title: self
                .kind
                .map_or_else(|| self.status.canonical_reason().unwrap_or("Error"), ProblemKind::title)
                .to_owned(),
            status: self.status.as_u16(),
            detail: self.detail.clone(),
            errors: self.errors.clone(),
        }
    }
}

/// The detail of a 5xx response, for the logging middleware.
#[derive(Debug, Clone)]
pub struct ServerErrorDetail(pub String);

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let body = serde_json::to_vec(&self.problem()).unwrap_or_default();
        let mut response =
            (self.status, [(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON))], body).into_response();
        if let Some(seconds) = self.retry_after_s {
            response.headers_mut().insert(header::RETRY_AFTER, HeaderValue::from(seconds));
        }
        if self.status.is_server_error() {
            response.extensions_mut().insert(ServerErrorDetail(self.detail));
        }
        response
    }
}

/// The answer to a body that does not deserialize into its request: 422
/// for JSON of the wrong shape or a number no float holds (with a JSON
/// pointer to the value), 400 for JSON that does not parse.
pub(super) fn deserialization_error(error: serde_path_to_error::Error<serde_json::Error>) -> ApiError {
    let pointer = pointer(error.path());
    let inner = error.into_inner();
    match inner.classify() {
        serde_json::error::Category::Data => ApiError::invalid(shape_error(pointer, &inner)),
        // JSON numbers have no range (RFC 8259 §6): 1e400 is valid JSON
        // whose value no 64-bit float holds, a value error.
        _ if inner.to_string().starts_with("number out of range") => {
            ApiError::invalid(InputError::at(pointer, "this number is too large for a 64-bit float (it is not finite)"))
        }
        _ => ApiError::malformed(format!("the body is not valid JSON: {inner}")),
    }
}

/// The input error of JSON that does not fit the request's shape.
///
/// serde reports a missing or repeated field at the object that holds it, so the
/// field is appended to point at it (an unknown one is already in the path, as
/// its key was read). An unknown field's message names
/// the near miss when there is one: serde lists the expected fields as
/// `` expected one of `a`, `b` `` (or `` expected `a` or `b` ``).
fn shape_error(pointer: String, error: &serde_json::Error) -> InputError {
    let text = error.to_string();
    // serde_json appends " at line L column C" to every message.
    let message = text.rsplit_once(" at line ").map_or(text.as_str(), |(message, _)| message);
    let quoted = |prefix: &str| message.strip_prefix(prefix).and_then(|rest| rest.split('`').next());
    let field = ["missing field `", "duplicate field `", "duplicate key `", "unknown field `"]
        .into_iter()
        .find_map(|prefix| quoted(prefix).map(|field| (prefix, field)));
    let Some((prefix, field)) = field else {
        return match quoted("unknown variant `") {
            Some(value) => InputError::at(pointer.clone(), unknown_value(&pointer, value, message)),
            None => InputError::at(pointer, text),
        };
    };
    if prefix != "unknown field `" {
        return InputError::at(format!("{pointer}/{}", escape_pointer(field)), text);
    }
    let expected: Vec<&str> = message
        .split_once("expected ")
        .map(|(_, list)| list.split('`').skip(1).step_by(2).collect())
        .unwrap_or_default();
    let mut message = format!("unknown field \"{field}\"");
    if let Some(suggestion) = near_miss(field, &expected) {
        message.push_str(&format!(": did you mean \"{suggestion}\"?"));
    }
    if expected.is_empty() {
        message.push_str(" (this object takes no fields)");
    } else {
        message.push_str(&format!(" (the fields here: {})", expected.join(", ")));
    }
    InputError::at(pointer, message)
}

/// The message of a string outside an enumeration: serde lists the values it
/// takes as it lists fields.
fn unknown_value(pointer: &str, value: &str, message: &str) -> String {
    let expected: Vec<&str> = message
        .split_once("expected ")
        .map(|(_, list)| list.split('`').skip(1).step_by(2).collect())
        .unwrap_or_default();
    let expected = expected.join(", ");
    if pointer == "/format" {
        return format!("unknown value \"{value}\": this endpoint offers the formats {expected}");
    }
    format!("unknown value \"{value}\": the values here are {expected}")
}

/// The expected field `field` most likely stands for: the closest by edit
/// distance when at most half the longer name changes (`altitude_m` → `alt_m`),
/// or one that `field` begins (`lat` → `lat_deg`).
fn near_miss<'a>(field: &str, expected: &[&'a str]) -> Option<&'a str> {
    let lower = field.to_ascii_lowercase();
    closest_name(field, expected.iter().copied())
        .filter(|(candidate, distance)| 2 * distance <= candidate.len().max(field.len()))
        .map(|(candidate, _)| candidate)
        .or_else(|| expected.iter().copied().find(|candidate| lower.len() >= 3 && candidate.starts_with(&lower)))
}

fn pointer(path: &serde_path_to_error::Path) -> String {
    use serde_path_to_error::Segment;
    path.iter()
        .filter_map(|segment| match segment {
            Segment::Seq { index } => Some(index.to_string()),
            Segment::Map { key } => Some(escape_pointer(key)),
            Segment::Enum { .. } | Segment::Unknown => None,
        })
        .map(|token| format!("/{token}"))
        .collect()
}

/// Makes every error response a problem document (the framework's 404, 405, 413
/// and others come with plain bodies) and logs server errors.
pub async fn problem_responses(request: Request, next: Next) -> Response {
    let method = request.method().clone();
    let uri = request.uri().path().to_owned();
    let response = next.run(request).await;
    let status = response.status();
    if status.is_server_error() {
        let detail = response.extensions().get::<ServerErrorDetail>().map(|d| d.0.clone()).unwrap_or_default();
        tracing::error!(%method, path = %uri, status = status.as_u16(), detail, "request failed");
    }
    let is_problem = response
        .headers()
        .get(header::CONTENT_TYPE)
        .is_some_and(|value| value.as_bytes().starts_with(PROBLEM_JSON.as_bytes()));
    if !(status.is_client_error() || status.is_server_error()) || is_problem {
        return response;
    }
    let detail = match status {
        StatusCode::NOT_FOUND => format!("no resource at {uri}; see /docs for the API"),
        StatusCode::METHOD_NOT_ALLOWED => format!("{method} is not allowed on {uri}; see /docs for the API"),
        _ => status.canonical_reason().unwrap_or("error").to_owned(),
    };
    let replacement = match status {
        StatusCode::PAYLOAD_TOO_LARGE => ApiError::too_large(),
        _ => ApiError::status(status, detail),
    }
    .into_response();
    let (mut parts, _) = response.into_parts();
    parts.headers.insert(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON));
    parts.headers.remove(header::CONTENT_LENGTH);
    let (_, body) = replacement.into_parts();
    Response::from_parts(parts, Body::new(body))
}
