//! Running a request's work: admission, cancellation, and the answer encoded in
//! bounded memory.
//!
//! A compute request goes through these steps, in this order:
//! 1. Its body has been read and parsed (by [`crate::api::http::body::ApiJson`]) before it
//!    asks for anything here, so a slow client holds no compute slot. The
//!    body's memory is held by the work from then on, until it stops.
//! 2. [`compute`] takes a compute slot (and for a catalog a catalog slot), or
//!    answers 503 at once: nothing is queued.
//! 3. The work runs on a blocking thread (catalogs on the catalog pool). Before
//!    it parses a catalog or propagates anything it calls [`Job::admit`] with
//!    its estimated cost (see [`crate::work`]) and working memory; the
//!    admissions of one request add up. More than the budget is a 422 that
//!    says how to fit; memory the other requests in progress are holding is a
//!    503.
//! 4. Every propagator it builds carries the job's [`Cancel`] token, raised
//!    when the request's time runs out or its client goes away (the handler's
//!    future is dropped); the work then stops within a fraction of a
//!    millisecond. The slots and the memory are held until the work has
//!    stopped, so abandoned work never runs beside new work.
//! 5. The answer is encoded on the same thread into chunks of [`CHUNK_BYTES`]
//!    handed to the connection through a channel of [`CHANNEL_CHUNKS`]: an
//!    answer of any size takes a bounded amount of memory, and a client that
//!    does not read it for `write_timeout` abandons it.

use std::io::Write;
use std::panic::AssertUnwindSafe;
use std::pin::Pin;
use std::sync::Arc;
use std::task::{Context, Poll};
use std::time::Duration;

use axum::body::{Body, Bytes, HttpBody};
use axum::http::{HeaderMap, HeaderValue, header};
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use tokio::sync::{OwnedSemaphorePermit, Semaphore, mpsc, oneshot};

use crate::api::http::metrics::AtWork;
use crate::api::http::problem::ApiError;
use crate::api::runtime::compression::{Coding, Compressor, Started};
use crate::api::runtime::encoding::{Format, filename};
use crate::cancel::Cancel;
use crate::config::{Config, EarthOrientationName, EarthShadowName, Limits};
use crate::eop::{EarthOrientation, EopSeries};
use crate::light::shadow::EarthShadow;
use crate::work::Work;

/// Bytes of an answer handed to the connection at a time.
pub const CHUNK_BYTES: usize = 64 * 1024;
/// Bytes a JSON answer is encoded into before they go to its chunks.
const ENCODE_BUFFER_BYTES: usize = 8 * 1024;
/// Chunks an answer may have waiting for its client.
pub const CHANNEL_CHUNKS: usize = 4;
/// Working memory every request is charged for besides its own estimate, bytes:
/// its chunks in flight, the parsed request and the encoder.
pub const BASE_MEMORY_BYTES: u64 = (CHANNEL_CHUNKS as u64 + 2) * CHUNK_BYTES as u64 + 512 * 1024;
/// Retry-After when the slots or the memory are all in use, seconds.
const RETRY_AFTER_BUSY_S: u64 = 2;
/// Retry-After when a request ran out of time, seconds.
const RETRY_AFTER_TIMEOUT_S: u64 = 10;

/// What handlers share: the limits, the OpenAPI document and the means to run work.
#[derive(Debug, Clone)]
pub struct AppState {
    /// Per-request work limits.
    pub limits: Limits,
    /// The OpenAPI document, pretty-printed.
    pub openapi: Arc<str>,
    /// The Earth orientation series: `--eop-file`'s, or the one compiled in.
    pub eop: &'static EopSeries,
    /// The Earth orientation of requests that do not give one.
    pub default_orientation: EarthOrientationName,
    /// The Earth's shadow of requests without `earth_shadow`.
    pub default_shadow: EarthShadowName,
    runner: Arc<Runner>,
}

#[derive(Debug)]
struct Runner {
    slots: Arc<Semaphore>,
    streams: Arc<Semaphore>,
    catalog_slots: Arc<Semaphore>,
    /// The memory budget, one permit per KiB.
    memory: Arc<Semaphore>,
    catalog_pool: rayon::ThreadPool,
    timeout: Duration,
    write_timeout: Duration,
}

impl AppState {
    /// The state of a server with this configuration.
    pub fn new(config: &Config, openapi: Arc<str>) -> Self {
        let limits = config.limits();
        let catalog_pool = rayon::ThreadPoolBuilder::new()
            .num_threads(usize::try_from(config.catalog_threads).unwrap_or(0))
            .thread_name(|i| format!("satrack-catalog-{i}"))
            .build()
            .or_else(|_| rayon::ThreadPoolBuilder::new().num_threads(1).build())
            .expect("a one-thread pool can always be built");
        let permits = |n: u64| usize::try_from(n).unwrap_or(usize::MAX).min(Semaphore::MAX_PERMITS);
        let timeout = Duration::from_secs(config.request_timeout_s);
        Self {
            limits,
            openapi,
            // `Config::validate` has read the file at start.
            eop: config.eop_series().unwrap_or_else(|_| crate::eop::built_in()),
            default_orientation: config.earth_orientation,
            default_shadow: config.earth_shadow,
            runner: Arc::new(Runner {
                slots: Arc::new(Semaphore::new(permits(config.concurrency_limit))),
                streams: Arc::new(Semaphore::new(permits(limits.max_streams))),
                catalog_slots: Arc::new(Semaphore::new(permits(config.catalog_concurrency))),
                memory: Arc::new(Semaphore::new(permits(limits.memory_budget_mib * 1024))),
                catalog_pool,
                timeout,
                write_timeout: Duration::from_secs(config.write_timeout_s),
            }),
        }
    }
}

impl AppState {
    /// The Earth orientation a request asked for, or the server's default.
    pub fn orientation(&self, asked: Option<EarthOrientationName>) -> EarthOrientation {
        match asked.unwrap_or(self.default_orientation) {
            EarthOrientationName::Iers => EarthOrientation::Iers(self.eop),
            EarthOrientationName::None => EarthOrientation::None,
        }
    }

    /// The Earth's shadow a request asked for, or the server's default.
    pub fn shadow(&self, asked: Option<EarthShadowName>) -> EarthShadow {
        match asked.unwrap_or(self.default_shadow) {
            EarthShadowName::Ellipsoid => EarthShadow::Ellipsoid,
            EarthShadowName::Sphere => EarthShadow::Sphere,
        }
    }
}

/// A track stream's place among `--max-streams`, counted in
/// `satrack_work_in_progress{pool="stream"}` while it lives.
#[derive(Debug)]
pub struct StreamSlot {
    _permit: OwnedSemaphorePermit,
    _counted: AtWork,
}

impl AppState {
    /// A stream slot.
    ///
    /// # Errors
    /// 503 with Retry-After when `--max-streams` are open.
    pub fn stream_slot(&self) -> Result<StreamSlot, ApiError> {
        let permit = self.runner.streams.clone().try_acquire_owned().map_err(|_| {
            ApiError::unavailable(
                format!(
                    "{} track streams are open, the most this server serves; retry shortly",
                    self.limits.max_streams
                ),
                RETRY_AFTER_BUSY_S,
            )
        })?;
        Ok(StreamSlot { _permit: permit, _counted: AtWork::start("stream") })
    }
}

/// Which threads run the work.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pool {
    /// One blocking thread of its own.
    Own,
    /// The catalog pool, shared by at most `catalog_concurrency` requests.
    Catalog,
}

/// The context of one request's work.
pub struct Job {
    cancel: Cancel,
    limits: Limits,
    memory: Arc<Semaphore>,
    /// What the admissions so far add up to: the work, and the memory held.
    admitted: Work,
    admitted_bytes: u64,
    reserved: Option<OwnedSemaphorePermit>,
}

impl Job {
    /// A job that has admitted nothing yet.
    pub fn new(cancel: Cancel, limits: Limits, memory: Arc<Semaphore>) -> Self {
        Self { cancel, limits, memory, admitted: Work::default(), admitted_bytes: 0, reserved: None }
    }

    /// The limits of this server.
    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// The token every propagator of this job must carry.
    pub fn cancel(&self) -> Cancel {
        self.cancel.clone()
    }

    /// The job under another work limit than max_work: an endpoint that has
    /// its own (a conjunction screening's, max_conjunction_work).
    pub fn set_work_limit(&mut self, max_work: u64) {
        self.limits.max_work = max_work;
    }

    /// The work the job's limit leaves after what it has admitted so far.
    pub fn remaining_work(&self) -> Work {
        Work(self.limits.max_work.saturating_sub(self.admitted.propagations()))
    }

    /// Admits `work` and `memory_bytes` of working memory more, before any of
    /// that work is done; `pointer` names the request's part that drives them.
    /// A request's admissions add up (the first one with
    /// [`BASE_MEMORY_BYTES`] besides), so a step found to be needed once a
    /// first part is done admits only what it adds, and what is held is held
    /// until the work is over.
    ///
    /// # Errors
    /// 422 when the work so far is over the budget or the memory over the
    /// whole memory budget (`fit` says how to ask for less); 503 when the
    /// memory budget is held by other requests now.
    pub fn admit(&mut self, work: Work, memory_bytes: u64, pointer: &str, fit: &str) -> Result<(), ApiError> {
        let work = self.admitted + work;
        let memory_bytes = self.admitted_bytes.saturating_add(memory_bytes);
        if work.propagations() > self.limits.max_work {
            return Err(ApiError::too_costly(
                pointer,
                format!(
                    "this request needs about {} propagations of work (samples, pass-search grids and SDP4 \
                 resonance steps from the epoch); the limit is {}: {fit}",
                    work.propagations(),
                    self.limits.max_work
                ),
            ));
        }
        let kib = (memory_bytes.saturating_add(BASE_MEMORY_BYTES)).div_ceil(1024);
        let budget_kib = self.limits.memory_budget_mib * 1024;
        if kib > budget_kib {
            return Err(ApiError::too_costly(
                pointer,
                format!(
                    "this request needs about {} MiB of working memory; the limit is {} MiB: {fit}",
                    kib.div_ceil(1024),
                    self.limits.memory_budget_mib
                ),
            ));
        }
        let held = self.reserved.as_ref().map_or(0, |permit| permit.num_permits() as u64);
        let more = u32::try_from(kib.saturating_sub(held)).unwrap_or(u32::MAX);
        if more > 0 {
            let reserved = self.memory.clone().try_acquire_many_owned(more).map_err(|_| {
                ApiError::unavailable(
                    "the memory budget is in use by the requests in progress; retry shortly",
                    RETRY_AFTER_BUSY_S,
                )
            })?;
            match self.reserved.as_mut() {
                Some(permit) => permit.merge(reserved),
                None => self.reserved = Some(reserved),
            }
        }
        (self.admitted, self.admitted_bytes) = (work, memory_bytes);
        Ok(())
    }
}

type Encoder = Box<dyn FnOnce(&mut dyn Write) -> std::io::Result<()> + Send>;

/// An answer that has yet to be encoded: its media type, the file name it is
/// saved as (if it is a download), and what writes it.
pub struct Encoded {
    head: Meta,
    encode: Encoder,
}

/// The headers that describe an answer's body.
struct Meta {
    content_type: &'static str,
    /// `Content-Disposition: attachment; filename="…"`, for the formats other than JSON.
    disposition: Option<HeaderValue>,
    /// The answer's `Content-Encoding`.
    coding: Coding,
}

impl Meta {
    fn new(content_type: &'static str, disposition: Option<HeaderValue>) -> Self {
        Self { content_type, disposition, coding: Coding::Identity }
    }

    fn headers(&self) -> HeaderMap {
        let mut headers = HeaderMap::new();
        headers.insert(header::CONTENT_TYPE, HeaderValue::from_static(self.content_type));
        if let Some(disposition) = &self.disposition {
            headers.insert(header::CONTENT_DISPOSITION, disposition.clone());
        }
        if self.coding != Coding::Identity {
            headers.insert(header::CONTENT_ENCODING, HeaderValue::from_static(self.coding.token()));
            headers.insert(header::VARY, HeaderValue::from_static("accept-encoding"));
        }
        headers
    }
}

impl Encoded {
    /// `value` as JSON.
    pub fn json<T: Serialize + Send + 'static>(value: T) -> Self {
        Self::with("application/json", value)
    }

    /// `value` as GeoJSON (`application/geo+json`).
    pub fn geojson<T: Serialize + Send + 'static>(value: T) -> Self {
        Self::with(crate::api::http::geojson::GEO_JSON, value)
    }

    /// GeoJSON that `encode` writes itself, for an answer whose serde tokens
    /// would cost more than the work behind it.
    pub fn geojson_written(encode: impl FnOnce(&mut dyn Write) -> std::io::Result<()> + Send + 'static) -> Self {
        Self { head: Meta::new(crate::api::http::geojson::GEO_JSON, None), encode: Box::new(encode) }
    }

    fn with<T: Serialize + Send + 'static>(content_type: &'static str, value: T) -> Self {
        Self {
            head: Meta::new(content_type, None),
            encode: Box::new(move |out| {
                // serde_json writes a token at a time: into a buffer of this
                // type its writes are inlined copies, where through `out` each
                // was a call through the vtable.
                let mut buffered = std::io::BufWriter::with_capacity(ENCODE_BUFFER_BYTES, out);
                let written = serde_json::to_writer(&mut buffered, &value)
                    .map_err(std::io::Error::other)
                    .and_then(|()| buffered.flush());
                // Unwritten, not flushed on drop: after an error the client is
                // gone or has stopped reading, and a second write would wait again.
                let _ = buffered.into_parts();
                written
            }),
        }
    }

    /// Server-Sent Events that `encode` writes as the answer streams out
    /// (never compressed, so each event goes out as it is written).
    pub fn event_stream(encode: impl FnOnce(&mut dyn Write) -> std::io::Result<()> + Send + 'static) -> Self {
        Self { head: Meta::new(crate::api::runtime::compression::EVENT_STREAM, None), encode: Box::new(encode) }
    }

    /// A download in `format`, saved as `stem` with the format's extension
    /// ([`filename`]), written by `encode` as the answer streams out.
    pub fn file(
        format: Format,
        stem: &str,
        encode: impl FnOnce(&mut dyn Write) -> std::io::Result<()> + Send + 'static,
    ) -> Self {
        // The name has only characters a quoted parameter takes as they are.
        let disposition = HeaderValue::from_str(&format!("attachment; filename=\"{}\"", filename(stem, format))).ok();
        Self { head: Meta::new(format.media_type(), disposition), encode: Box::new(encode) }
    }
}

/// Raises the token when dropped: a handler future dropped before the answer is
/// ready means the client went away or the time ran out.
struct CancelOnDrop(Cancel);

impl Drop for CancelOnDrop {
    fn drop(&mut self) {
        self.0.cancel();
    }
}

enum Head {
    /// The whole answer, which fitted in one chunk.
    Complete(Meta, Vec<u8>),
    /// The first chunk of an answer that follows through the channel.
    Streaming(Meta, Bytes),
}

enum Chunk {
    Data(Bytes),
    Done,
}

/// Runs `work` under the steps of this module's documentation and answers with
/// what it encodes.
///
/// # Errors
/// 503 with Retry-After when no slot is free or the time ran out, 500 when the
/// work panicked (logged with its message), and the work's own errors.
pub async fn compute(
    state: &AppState,
    pool: Pool,
    work: impl FnOnce(&mut Job) -> Result<Encoded, ApiError> + Send + 'static,
) -> Result<Response, ApiError> {
    run(state, pool, Box::new(work)).await
}

/// A route's work, as [`compute`] takes it.
type RouteWork = Box<dyn FnOnce(&mut Job) -> Result<Encoded, ApiError> + Send>;

/// [`compute`] for every route: one copy of its steps, not one a route.
async fn run(state: &AppState, pool: Pool, work: RouteWork) -> Result<Response, ApiError> {
    let runner = state.runner.clone();
    let busy = |_| ApiError::unavailable("too many requests in progress; retry shortly", RETRY_AFTER_BUSY_S);
    let slot = runner.slots.clone().try_acquire_owned().map_err(busy)?;
    let catalog_slot = match pool {
        Pool::Own => None,
        Pool::Catalog => Some(runner.catalog_slots.clone().try_acquire_owned().map_err(busy)?),
    };
    let counted = AtWork::start(match pool {
        Pool::Own => "own",
        Pool::Catalog => "catalog",
    });
    let timeout = runner.timeout;
    let cancel = Cancel::with_deadline(std::time::Instant::now() + timeout);
    let _stop_when_dropped = CancelOnDrop(cancel.clone());
    let (head_tx, head_rx) = oneshot::channel::<Result<Head, ApiError>>();
    let (tx, rx) = mpsc::channel::<Chunk>(CHANNEL_CHUNKS);
    let handle = tokio::runtime::Handle::current();
    let limits = state.limits;
    let token = cancel.clone();
    // The request's body memory (its parsed text) lives as long as the work.
    let body_memory = crate::api::http::body::BodyMemory::current();
    let coding = crate::api::runtime::compression::negotiated();
    tokio::task::spawn_blocking(move || {
        let _body_memory = body_memory;
        let mut held = Held { permits: vec![slot], counted: Some(counted) };
        held.permits.extend(catalog_slot);
        let mut job = Job::new(token.clone(), limits, runner.memory.clone());
        let run = AssertUnwindSafe(|| match pool {
            Pool::Own => work(&mut job),
            Pool::Catalog => runner.catalog_pool.install(|| work(&mut job)),
        });
        let result = std::panic::catch_unwind(run).unwrap_or_else(panicked);
        // Whatever the work answered, past its deadline it was (or should have
        // been) stopped.
        // The work is over: what it held is released before its answer goes
        // out, so that a client's next request finds it free.
        held.permits.extend(job.reserved.take());
        let result = if token.timed_out() { Err(timed_out(timeout)) } else { result };
        let encoded = match result {
            Ok(encoded) => encoded,
            Err(error) => {
                drop(held);
                let _ = head_tx.send(Err(error));
                return;
            }
        };
        // Compressed here, under the request's slot, not on the runtime.
        let coding = if crate::api::runtime::compression::compresses(encoded.head.content_type) {
            coding
        } else {
            Coding::Identity
        };
        let mut writer = ChunkWriter {
            buffer: Vec::with_capacity(CHUNK_BYTES + 1024),
            head: Some((head_tx, encoded.head)),
            tx,
            handle,
            write_timeout: runner.write_timeout,
            held,
        };
        let written = match coding {
            Coding::Identity => (encoded.encode)(&mut writer),
            _ => {
                let mut compressor = Compressor::new(&mut writer, coding);
                (encoded.encode)(&mut compressor).and_then(|()| compressor.finish().map(drop))
            }
        };
        // An error past the first chunk ends the stream without its Done: the
        // connection then closes rather than delivering a truncated document.
        if let Err(error) = written.and_then(|()| writer.finish())
            && let Some((head, _)) = writer.head.take()
        {
            tracing::error!(%error, "the answer could not be encoded");
            let _ = head.send(Err(ApiError::internal()));
        }
    });
    match tokio::time::timeout(timeout + Duration::from_secs(1), head_rx).await {
        Ok(Ok(Ok(Head::Complete(meta, body)))) => Ok((meta.headers(), body).into_response()),
        Ok(Ok(Ok(Head::Streaming(meta, first)))) => {
            let body = Streamed { first: Some(first), rx, done: false };
            Ok((meta.headers(), Body::new(body)).into_response())
        }
        Ok(Ok(Err(error))) => Err(error),
        Ok(Err(_)) => Err(ApiError::internal()),
        Err(_) => {
            cancel.cancel();
            Err(timed_out(timeout))
        }
    }
}

/// What [`prepare`]'s work made, with the working memory it was admitted
/// for, held as long as this is.
pub struct Prepared<T> {
    /// What the work made.
    pub value: T,
    /// The memory budget it holds.
    _memory: Option<OwnedSemaphorePermit>,
}

/// Runs `work` as [`compute`] does (a compute slot, admission, cancellation
/// on a blocking thread), for work whose result is not an answer but what a
/// longer-lived one is made from (a live stream's plan): the slot is let go
/// of when the work ends, the admitted memory when the result is dropped.
///
/// # Errors
/// 503 with Retry-After when no slot is free or the time ran out, 500 when the
/// work panicked, and the work's own errors.
pub async fn prepare<T: Send + 'static>(
    state: &AppState,
    work: impl FnOnce(&mut Job) -> Result<T, ApiError> + Send + 'static,
) -> Result<Prepared<T>, ApiError> {
    let runner = state.runner.clone();
    let slot = runner
        .slots
        .clone()
        .try_acquire_owned()
        .map_err(|_| ApiError::unavailable("too many requests in progress; retry shortly", RETRY_AFTER_BUSY_S))?;
    let counted = AtWork::start("own");
    let timeout = runner.timeout;
    let cancel = Cancel::with_deadline(std::time::Instant::now() + timeout);
    let _stop_when_dropped = CancelOnDrop(cancel.clone());
    let limits = state.limits;
    let token = cancel.clone();
    let body_memory = crate::api::http::body::BodyMemory::current();
    let task = tokio::task::spawn_blocking(move || {
        let _held = (slot, counted, body_memory);
        let mut job = Job::new(token.clone(), limits, runner.memory.clone());
        let result = std::panic::catch_unwind(AssertUnwindSafe(|| work(&mut job))).unwrap_or_else(panicked);
        if token.timed_out() {
            return Err(timed_out(timeout));
        }
        result.map(|value| Prepared { value, _memory: job.reserved.take() })
    });
    match tokio::time::timeout(timeout + Duration::from_secs(1), task).await {
        Ok(Ok(result)) => result,
        Ok(Err(_)) => Err(ApiError::internal()),
        Err(_) => {
            cancel.cancel();
            Err(timed_out(timeout))
        }
    }
}

/// The answer to work that panicked: logged with its message, a 500.
fn panicked<T>(panic: Box<dyn std::any::Any + Send>) -> Result<T, ApiError> {
    let message = panic
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(no message)".to_owned());
    tracing::error!(panic = %message, "the request's work panicked");
    Err(ApiError::internal())
}

fn timed_out(timeout: Duration) -> ApiError {
    ApiError::unavailable(
        format!("the request took longer than {} s and was stopped", timeout.as_secs()),
        RETRY_AFTER_TIMEOUT_S,
    )
}

/// Collects an answer into chunks: the first goes with the head, the rest
/// through the channel, each waiting at most `write_timeout` for room.
struct ChunkWriter {
    buffer: Vec<u8>,
    head: Option<(oneshot::Sender<Result<Head, ApiError>>, Meta)>,
    tx: mpsc::Sender<Chunk>,
    handle: tokio::runtime::Handle,
    write_timeout: Duration,
    /// The slots and the memory, held until the last chunk is handed over.
    held: Held,
}

/// What a request's work holds: its slots and memory, and its place in the
/// work gauge, let go of together.
struct Held {
    permits: Vec<OwnedSemaphorePermit>,
    counted: Option<AtWork>,
}

impl Held {
    fn release(&mut self) {
        self.permits.clear();
        self.counted = None;
    }
}

impl ChunkWriter {
    fn send(&mut self, chunk: Chunk) -> std::io::Result<()> {
        let gone = || std::io::Error::new(std::io::ErrorKind::BrokenPipe, "the client went away");
        let sent = self.handle.block_on(tokio::time::timeout(self.write_timeout, self.tx.send(chunk)));
        match sent {
            Ok(Ok(())) => Ok(()),
            Ok(Err(_)) => Err(gone()),
            Err(_) => Err(std::io::Error::new(std::io::ErrorKind::TimedOut, "the client stopped reading")),
        }
    }

    fn flush_chunk(&mut self) -> std::io::Result<()> {
        let chunk = Bytes::from(std::mem::replace(&mut self.buffer, Vec::with_capacity(CHUNK_BYTES + 1024)));
        match self.head.take() {
            Some((head, meta)) => head
                .send(Ok(Head::Streaming(meta, chunk)))
                .map_err(|_| std::io::Error::new(std::io::ErrorKind::BrokenPipe, "the client went away")),
            None => self.send(Chunk::Data(chunk)),
        }
    }

    fn finish(&mut self) -> std::io::Result<()> {
        if let Some((head, meta)) = self.head.take() {
            let body = std::mem::take(&mut self.buffer);
            self.held.release();
            let _ = head.send(Ok(Head::Complete(meta, body)));
            return Ok(());
        }
        if !self.buffer.is_empty() {
            self.flush_chunk()?;
        }
        self.held.release();
        self.send(Chunk::Done)
    }
}

impl Started for &mut ChunkWriter {
    fn started(&mut self, coding: Coding) {
        if let Some((_, meta)) = self.head.as_mut() {
            meta.coding = coding;
        }
    }
}

impl Write for ChunkWriter {
    fn write(&mut self, data: &[u8]) -> std::io::Result<usize> {
        self.write_all(data)?;
        Ok(data.len())
    }

    // Everything is taken at once: the default loops over `write`.
    fn write_all(&mut self, data: &[u8]) -> std::io::Result<()> {
        self.buffer.extend_from_slice(data);
        if self.buffer.len() >= CHUNK_BYTES {
            self.flush_chunk()?;
        }
        Ok(())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// The body of a streamed answer: the first chunk, then the channel's until
/// Done. A channel that closes before Done is an error, so that the connection
/// is closed instead of ending a chunked body that looks complete.
struct Streamed {
    first: Option<Bytes>,
    rx: mpsc::Receiver<Chunk>,
    done: bool,
}

impl HttpBody for Streamed {
    type Data = Bytes;
    type Error = std::io::Error;

    fn poll_frame(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
    ) -> Poll<Option<Result<http_body::Frame<Bytes>, std::io::Error>>> {
        if let Some(first) = self.first.take() {
            return Poll::Ready(Some(Ok(http_body::Frame::data(first))));
        }
        if self.done {
            return Poll::Ready(None);
        }
        match self.rx.poll_recv(cx) {
            Poll::Pending => Poll::Pending,
            Poll::Ready(Some(Chunk::Data(bytes))) => Poll::Ready(Some(Ok(http_body::Frame::data(bytes)))),
            Poll::Ready(Some(Chunk::Done)) => {
                self.done = true;
                Poll::Ready(None)
            }
            Poll::Ready(None) => {
                self.done = true;
                Poll::Ready(Some(Err(std::io::Error::other("the answer was abandoned before it was complete"))))
            }
        }
    }

    fn is_end_stream(&self) -> bool {
        self.done && self.first.is_none()
    }
}
