//! Request bodies: what the head alone answers, and the body read and parsed
//! within its bounds before any work sees it.
//!
//! A compute request's body goes through these steps, each bounded:
//! 1. [`request_bounds`], on the head: 414 for a long target, 413 for a
//!    declared `Content-Length` past the body limit (before any `100
//!    Continue`).
//! 2. [`ApiJson`] reads the body. Its memory is reserved from the body budget
//!    (`--body-memory-mib`) as it arrives, never at the declared length, so
//!    slow clients hold only what they sent; a gzip body is inflated as it
//!    arrives (every member of a multi-member stream, nothing after the last)
//!    and the limit applies to what it inflates to (413). A body that arrives
//!    slower than `--min-body-rate-bytes-s` after its first [`RATE_GRACE`], or
//!    not whole within `--body-read-timeout-s`, is cut with 408.
//! 3. The JSON is parsed into the request, a large body on a blocking thread
//!    rather than the runtime's, with its lists bounded as they are read
//!    ([`times`], [`stations`]): a list past its limit is refused at the item
//!    past it. The parsed request is charged to the body budget as the body's
//!    size (its strings and the catalog's raw text are copies of the body; its
//!    numbers and short lists take less), the body itself released once parsed.
//! 4. The reservation is [`BodyMemory`]: the request's work takes a share of
//!    it ([`BodyMemory::current`]), so the memory stays reserved until both
//!    the answer and the work are over, even when the client leaves first.
//!
//! A request answered before its body was read to its end (404, 405, 415,
//! 413, 408) says `Connection: close`: the unread rest cannot be told from
//! the next request.

use std::cell::Cell;
use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use axum::extract::{FromRequest, Request, State};
use axum::http::{HeaderValue, StatusCode, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use http_body_util::BodyExt;
use serde::de::DeserializeOwned;
use tokio::sync::{OwnedSemaphorePermit, Semaphore};

use crate::api::http::problem::{ApiError, deserialization_error};
use crate::config::Limits;

/// Longest request target (path and query) accepted, bytes; longer is 414.
pub const MAX_URI_BYTES: usize = 8 * 1024;

/// How long a body may take before the minimum rate applies to it.
pub const RATE_GRACE: Duration = Duration::from_secs(1);

/// Bodies at least this large are parsed on a blocking thread: about a
/// millisecond of parsing, past which a runtime thread would keep other
/// connections waiting.
const BLOCKING_PARSE_BYTES: usize = 256 * 1024;

/// The least room a body's buffer grows by, bytes.
const MIN_GROWTH_BYTES: usize = 16 * 1024;

/// The body limits of a server, checked on the request head by
/// [`request_bounds`] and applied to the body by [`ApiJson`].
#[derive(Debug, Clone)]
pub struct BodyBounds {
    /// Largest body, bytes, once inflated.
    pub max_bytes: u64,
    /// Time the whole body may take to arrive.
    pub read_timeout: Duration,
    /// Least rate a body must arrive at after [`RATE_GRACE`], bytes a second
    /// on the wire; 0 for none.
    pub min_rate_bytes_s: u64,
    /// The memory of the bodies of the requests in progress, one permit per KiB.
    pub memory: Arc<Semaphore>,
    /// The request's limits, for its lists.
    pub limits: Limits,
}

/// The body memory a request holds, shared by its answer and its work, and
/// whether its body was read to its end.
#[derive(Debug, Clone, Default)]
pub struct BodyMemory(Arc<BodyState>);

#[derive(Debug, Default)]
struct BodyState {
    permit: Mutex<Option<OwnedSemaphorePermit>>,
    finished: AtomicBool,
}

tokio::task_local! {
    static HELD: BodyMemory;
}

impl BodyMemory {
    /// The body memory of the request being served on this task, if any: the
    /// work holds it until it stops.
    pub fn current() -> Option<Self> {
        HELD.try_with(Clone::clone).ok()
    }

    fn hold(&self, permit: OwnedSemaphorePermit) {
        if let Ok(mut held) = self.0.permit.lock() {
            match held.as_mut() {
                Some(held) => held.merge(permit),
                None => *held = Some(permit),
            }
        }
    }

    fn finish(&self) {
        self.0.finished.store(true, Ordering::Relaxed);
    }

    fn finished(&self) -> bool {
        self.0.finished.load(Ordering::Relaxed)
    }
}

/// Answers from the request head alone what needs no body: 414 for a target
/// longer than [`MAX_URI_BYTES`], and 413 for a declared `Content-Length` past
/// the body limit. The latter comes before anything reads the body, so a client
/// that sent `Expect: 100-continue` gets the 413 and never a `100 Continue`.
///
/// Then serves the request with its [`BodyMemory`], and closes the connection
/// after an answer given before its body was read to its end.
pub async fn request_bounds(State(bounds): State<BodyBounds>, mut request: Request, next: Next) -> Response {
    let target = request.uri().path_and_query().map_or(0, |target| target.as_str().len());
    if target > MAX_URI_BYTES {
        return ApiError::status(
            StatusCode::URI_TOO_LONG,
            format!("the request target is {target} bytes; at most {MAX_URI_BYTES} are accepted"),
        )
        .into_response();
    }
    let headers = request.headers();
    let declared = headers.get(header::CONTENT_LENGTH).and_then(|v| v.to_str().ok()?.parse::<u64>().ok());
    if declared.is_some_and(|length| length > bounds.max_bytes) {
        return closing(ApiError::too_large().into_response());
    }
    let has_body = declared.is_some_and(|length| length > 0) || headers.contains_key(header::TRANSFER_ENCODING);
    let memory = BodyMemory::default();
    request.extensions_mut().insert(bounds);
    request.extensions_mut().insert(memory.clone());
    let response = HELD.scope(memory.clone(), next.run(request)).await;
    if has_body && !memory.finished() { closing(response) } else { response }
}

/// `response` with `Connection: close`.
fn closing(mut response: Response) -> Response {
    response.headers_mut().insert(header::CONNECTION, HeaderValue::from_static("close"));
    response
}

/// `axum::Json` with problem-document rejections and the bounds of this
/// module: 415 for another content type or content encoding, 413 past the
/// body limit, 408 for a body too slow, 503 when the body budget is spent, 400
/// for malformed JSON (with its line and column), 422 for JSON of the wrong
/// shape (with a JSON pointer to the value).
#[derive(Debug, Clone, Copy, Default)]
pub struct ApiJson<T>(pub T);

/// How a body is encoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Encoding {
    Identity,
    Gzip,
}

impl<T: DeserializeOwned + Send + 'static, S: Send + Sync> FromRequest<S> for ApiJson<T> {
    type Rejection = ApiError;

    async fn from_request(request: Request, _state: &S) -> Result<Self, Self::Rejection> {
        let Arrived { body, parsed, memory, limits } = receive(request).await?;
        let value = if body.data.len() >= BLOCKING_PARSE_BYTES {
            tokio::task::spawn_blocking(move || parse::<T>(&body.data, limits))
                .await
                .map_err(|_| ApiError::internal())??
        } else {
            parse::<T>(&body.data, limits)?
        };
        memory.hold(parsed);
        Ok(ApiJson(value))
    }
}

/// A request's body, read within its bounds, before it is parsed.
struct Arrived {
    body: Received,
    /// The parsed request's memory, reserved as the body's size.
    parsed: OwnedSemaphorePermit,
    memory: BodyMemory,
    limits: Limits,
}

/// Reads a JSON request's body within its bounds: the part of
/// [`ApiJson`]'s extraction that does not depend on what it parses into.
async fn receive(request: Request) -> Result<Arrived, ApiError> {
    let headers = request.headers();
    let json_content = headers
        .get(header::CONTENT_TYPE)
        .and_then(|value| value.to_str().ok())
        .and_then(|value| value.split(';').next())
        .map(|essence| {
            let essence = essence.trim().to_ascii_lowercase();
            essence == "application/json" || (essence.starts_with("application/") && essence.ends_with("+json"))
        })
        .unwrap_or(false);
    if !json_content {
        return Err(ApiError::unsupported_media_type());
    }
    let encoding = match headers.get(header::CONTENT_ENCODING).map(|v| v.to_str().map(str::trim)) {
        None => Encoding::Identity,
        Some(Ok(coding)) if coding.eq_ignore_ascii_case("identity") => Encoding::Identity,
        Some(Ok(coding)) if coding.eq_ignore_ascii_case("gzip") || coding.eq_ignore_ascii_case("x-gzip") => {
            Encoding::Gzip
        }
        Some(_) => return Err(ApiError::unsupported_encoding()),
    };
    let declared = headers.get(header::CONTENT_LENGTH).and_then(|v| v.to_str().ok()?.parse::<u64>().ok());
    let Some(bounds) = request.extensions().get::<BodyBounds>().cloned() else {
        return Err(ApiError::internal());
    };
    let memory = request.extensions().get::<BodyMemory>().cloned().unwrap_or_default();
    let limit = bounds.read_timeout;
    let read = read_body(request.into_body(), &bounds, encoding, declared);
    // Bounded in time as a whole, not per chunk: a body trickling in a
    // byte at a time must not hold the request open indefinitely.
    let body = tokio::time::timeout(limit, read).await.map_err(|_| {
        ApiError::request_timeout(format!("the request body did not arrive within {} s", limit.as_secs()))
    })??;
    memory.finish();
    // The parsed request is charged as the body's size, taken before the
    // body is let go of: both exist while it is parsed.
    let parsed = reserve(&bounds.memory, body.data.len())?;
    Ok(Arrived { body, parsed, memory, limits: bounds.limits })
}

/// The body as it arrived, with the reservation of its buffer.
struct Received {
    data: Vec<u8>,
    _permit: Option<OwnedSemaphorePermit>,
}

/// Why a body was not read, past what the wire says.
#[derive(Debug, thiserror::Error)]
enum Refused {
    #[error("the body is larger than the limit")]
    TooLarge,
    #[error("the body budget is spent")]
    Busy,
}

/// A body's buffer, reserved from the body budget as it grows.
struct Buffer {
    data: Vec<u8>,
    max: usize,
    memory: Arc<Semaphore>,
    permit: Option<OwnedSemaphorePermit>,
}

impl Buffer {
    fn grow(&mut self, more: usize) -> std::io::Result<()> {
        let needed = self.data.len().saturating_add(more);
        if needed > self.max {
            return Err(std::io::Error::other(Refused::TooLarge));
        }
        if needed <= self.data.capacity() {
            return Ok(());
        }
        let room = (self.data.capacity() * 2).max(needed).max(MIN_GROWTH_BYTES).min(self.max);
        let held = self.permit.as_ref().map_or(0, |p| p.num_permits());
        let more_kib = room.div_ceil(1024).saturating_sub(held);
        let permit = try_reserve_kib(&self.memory, more_kib).ok_or_else(|| std::io::Error::other(Refused::Busy))?;
        match self.permit.as_mut() {
            Some(held) => held.merge(permit),
            None => self.permit = Some(permit),
        }
        self.data.reserve_exact(room - self.data.len());
        Ok(())
    }
}

impl Write for Buffer {
    fn write(&mut self, data: &[u8]) -> std::io::Result<usize> {
        self.grow(data.len())?;
        self.data.extend_from_slice(data);
        Ok(data.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// Where a body's bytes go: the buffer, or the gzip decoder in front of it.
enum Sink {
    Identity(Buffer),
    Gzip(Box<flate2::write::MultiGzDecoder<Buffer>>),
}

/// Reads `body` within `bounds`: its rate, its size once inflated, and its
/// memory, reserved as it arrives.
async fn read_body(
    body: axum::body::Body,
    bounds: &BodyBounds,
    encoding: Encoding,
    declared: Option<u64>,
) -> Result<Received, ApiError> {
    let max = usize::try_from(bounds.max_bytes).unwrap_or(usize::MAX);
    let mut buffer = Buffer { data: Vec::new(), max, memory: bounds.memory.clone(), permit: None };
    // A declared identity body's room is reserved in steps as it arrives too,
    // but its last step stops at its length.
    if let (Encoding::Identity, Some(length)) = (encoding, declared) {
        buffer.max = buffer.max.min(usize::try_from(length).unwrap_or(usize::MAX));
    }
    let mut sink = match encoding {
        Encoding::Identity => Sink::Identity(buffer),
        Encoding::Gzip => Sink::Gzip(Box::new(flate2::write::MultiGzDecoder::new(buffer))),
    };
    let started = tokio::time::Instant::now();
    let mut wire: u64 = 0;
    let mut body = body;
    loop {
        let frame = if bounds.min_rate_bytes_s == 0 {
            body.frame().await
        } else {
            // The rate after the grace: what has arrived must be at least
            // the rate times the time since.
            let due = started + RATE_GRACE + Duration::from_secs_f64(wire as f64 / bounds.min_rate_bytes_s as f64);
            // The frame first: a body whose bytes are there is never cut
            // because its reader was kept waiting for a thread.
            tokio::select! {
                biased;
                frame = body.frame() => frame,
                () = tokio::time::sleep_until(due) => {
                    return Err(ApiError::request_timeout(format!(
                        "the request body arrived slower than {} bytes/s: {wire} bytes in {:.1} s",
                        bounds.min_rate_bytes_s,
                        started.elapsed().as_secs_f64()
                    )));
                }
            }
        };
        let Some(frame) = frame else { break };
        let frame =
            frame.map_err(|error| ApiError::malformed(format!("the request body could not be read: {error}")))?;
        let Ok(data) = frame.into_data() else { continue };
        wire += data.len() as u64;
        let written = match &mut sink {
            Sink::Identity(buffer) => buffer.write_all(&data),
            Sink::Gzip(decoder) => decoder.write_all(&data),
        };
        written.map_err(body_error)?;
    }
    let buffer = match sink {
        Sink::Identity(buffer) => buffer,
        Sink::Gzip(decoder) => decoder.finish().map_err(body_error)?,
    };
    Ok(Received { data: buffer.data, _permit: buffer.permit })
}

/// The answer to a body that could not be taken whole.
fn body_error(error: std::io::Error) -> ApiError {
    match error.get_ref().and_then(|inner| inner.downcast_ref::<Refused>()) {
        Some(Refused::TooLarge) => ApiError::too_large(),
        Some(Refused::Busy) => busy(),
        None => ApiError::malformed(format!("the gzip request body does not inflate: {error}")),
    }
}

fn busy() -> ApiError {
    ApiError::unavailable("too many request bodies are in memory at once; retry shortly", 2)
}

fn try_reserve_kib(memory: &Arc<Semaphore>, kib: usize) -> Option<OwnedSemaphorePermit> {
    memory.clone().try_acquire_many_owned(u32::try_from(kib).ok()?).ok()
}

/// `bytes` of the body budget, or 503.
fn reserve(memory: &Arc<Semaphore>, bytes: usize) -> Result<OwnedSemaphorePermit, ApiError> {
    try_reserve_kib(memory, bytes.div_ceil(1024).max(1)).ok_or_else(busy)
}

thread_local! {
    /// The limits of the request being parsed on this thread, for its lists.
    static PARSING: Cell<Option<Limits>> = const { Cell::new(None) };
}

/// Parses a request from its JSON text with its lists bounded by `limits`.
fn parse<T: DeserializeOwned>(data: &[u8], limits: Limits) -> Result<T, ApiError> {
    struct Restore(Option<Limits>);
    impl Drop for Restore {
        fn drop(&mut self) {
            PARSING.with(|parsing| parsing.set(self.0));
        }
    }
    let _restore = Restore(PARSING.with(|parsing| parsing.replace(Some(limits))));
    let mut deserializer = serde_json::Deserializer::from_slice(data);
    let value: T = serde_path_to_error::deserialize(&mut deserializer).map_err(deserialization_error)?;
    deserializer.end().map_err(|error| ApiError::malformed(format!("the body is not valid JSON: {error}")))?;
    Ok(value)
}

/// A limit of the request being parsed on this thread (none outside a
/// request's parse).
pub(crate) fn parsing_limit(limit: fn(&Limits) -> u64) -> usize {
    let max = PARSING.with(Cell::get).map_or(u64::MAX, |limits| limit(&limits));
    usize::try_from(max).unwrap_or(usize::MAX)
}

/// An optional list of at most `max` items, refused at the item past it
/// before that item is read.
fn bounded_list<'de, D, T>(deserializer: D, max: usize, counted: &'static str) -> Result<Option<Vec<T>>, D::Error>
where
    D: serde::Deserializer<'de>,
    T: serde::Deserialize<'de>,
{
    struct List<T> {
        max: usize,
        counted: &'static str,
        items: std::marker::PhantomData<T>,
    }
    impl<'de, T: serde::Deserialize<'de>> serde::de::Visitor<'de> for List<T> {
        type Value = Option<Vec<T>>;

        fn expecting(&self, formatter: &mut std::fmt::Formatter) -> std::fmt::Result {
            write!(formatter, "a list of at most {} {}", self.max, self.counted)
        }

        fn visit_none<E>(self) -> Result<Self::Value, E> {
            Ok(None)
        }

        fn visit_unit<E>(self) -> Result<Self::Value, E> {
            Ok(None)
        }

        fn visit_some<D: serde::Deserializer<'de>>(self, deserializer: D) -> Result<Self::Value, D::Error> {
            deserializer.deserialize_seq(self)
        }

        fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
            let mut items = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(self.max).min(4096));
            loop {
                if items.len() == self.max {
                    // One more is the first past the limit; it is not read.
                    if seq.next_element::<serde::de::IgnoredAny>()?.is_some() {
                        let (max, counted) = (self.max, self.counted);
                        return Err(serde::de::Error::custom(format_args!(
                            "more than {max} {counted} (at least {}); the limit is {max}: give 1 to {max} {counted}",
                            max + 1
                        )));
                    }
                    return Ok(Some(items));
                }
                match seq.next_element()? {
                    Some(item) => items.push(item),
                    None => return Ok(Some(items)),
                }
            }
        }
    }
    deserializer.deserialize_option(List { max, counted, items: std::marker::PhantomData })
}

/// `deserialize_with` for a list of times: at most max_samples.
///
/// # Errors
/// Past the limit, at the list.
pub fn times<'de, D: serde::Deserializer<'de>>(deserializer: D) -> Result<Option<Vec<String>>, D::Error> {
    bounded_list(deserializer, parsing_limit(|limits| limits.max_samples), "times")
}

/// `deserialize_with` for a list of stations: at most max_stations.
///
/// # Errors
/// Past the limit, at the list.
pub fn stations<'de, D, T>(deserializer: D) -> Result<Option<Vec<T>>, D::Error>
where
    D: serde::Deserializer<'de>,
    T: serde::Deserialize<'de>,
{
    bounded_list(deserializer, parsing_limit(|limits| limits.max_stations), "stations")
}

/// `deserialize_with` for a horizon mask: at most
/// [`MAX_MASK_POINTS`](crate::passes::MAX_MASK_POINTS) points.
///
/// # Errors
/// Past the limit, at the list.
pub fn horizon_points<'de, D, T>(deserializer: D) -> Result<Option<Vec<T>>, D::Error>
where
    D: serde::Deserializer<'de>,
    T: serde::Deserialize<'de>,
{
    bounded_list(deserializer, crate::passes::MAX_MASK_POINTS, "points")
}

/// `deserialize_with` for a list of NORAD ids: at most max_catalog_sets.
///
/// # Errors
/// Past the limit, at the list.
pub fn norad_ids<'de, D: serde::Deserializer<'de>>(deserializer: D) -> Result<Option<Vec<u64>>, D::Error> {
    bounded_list(deserializer, parsing_limit(|limits| limits.max_catalog_sets), "NORAD ids")
}

/// A JSON array of exactly `N` numbers, read as `[f64; N]`: a shorter or
/// longer one is a value error at the array (serde's own arrays leave the
/// extra items to the JSON reader, which calls them a syntax error).
struct Numbers<const N: usize>;

impl<'de, const N: usize> serde::de::Visitor<'de> for Numbers<N> {
    type Value = [f64; N];

    fn expecting(&self, formatter: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(formatter, "an array of {N} numbers")
    }

    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<[f64; N], A::Error> {
        let mut numbers = [0.0; N];
        for (read, number) in numbers.iter_mut().enumerate() {
            *number = seq.next_element()?.ok_or_else(|| serde::de::Error::invalid_length(read, &self))?;
        }
        if seq.next_element::<serde::de::IgnoredAny>()?.is_some() {
            return Err(serde::de::Error::custom(format_args!("more than {N} numbers; give exactly {N}")));
        }
        Ok(numbers)
    }
}

/// `deserialize_with` for an array of exactly `N` numbers.
///
/// # Errors
/// At the array, for anything else.
pub fn numbers<'de, D: serde::Deserializer<'de>, const N: usize>(deserializer: D) -> Result<[f64; N], D::Error> {
    deserializer.deserialize_seq(Numbers::<N>)
}

/// `deserialize_with` for an optional array of exactly `N` numbers (`null`
/// is absent).
///
/// # Errors
/// At the array, for anything else.
pub fn optional_numbers<'de, D: serde::Deserializer<'de>, const N: usize>(
    deserializer: D,
) -> Result<Option<[f64; N]>, D::Error> {
    #[derive(serde::Deserialize)]
    struct Exactly<const N: usize>(#[serde(deserialize_with = "numbers")] [f64; N]);
    let numbers: Option<Exactly<N>> = serde::Deserialize::deserialize(deserializer)?;
    Ok(numbers.map(|Exactly(numbers)| numbers))
}
