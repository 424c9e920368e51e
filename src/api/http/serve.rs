//! The accept loop: HTTP/1.1 connections with every wait bounded, a cap on how
//! many are open, problem documents for what hyper answers by itself, and a
//! bounded drain on shutdown.
//!
//! Each connection's socket is wrapped in `Watched`, which keeps its clocks:
//!
//! * **header read**: from the connection's start, or from the first byte after
//!   a response, to the end of the request's headers (then 408 and close);
//! * **idle**: from the end of a response to the first byte of the next request
//!   (then close);
//! * **write**: how long a write may make no progress (then close, which frees
//!   the unsent response).
//!
//! hyper's own `header_read_timeout` is not used: in hyper 1.13 its clock also
//! runs while a keep-alive connection is idle, so one setting would have to
//! serve for both, and it closes without an answer.
//!
//! hyper answers a request it cannot parse (400), whose head is too large (431)
//! or whose target is too long (414) by itself, with an empty body and without
//! calling the service. `Watched` recognises those answers on their way out
//! and sends the same status as a problem document instead.

use std::convert::Infallible;
use std::future::Future;
use std::io;
use std::pin::Pin;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::task::{Context, Poll, Waker, ready};
use std::time::Duration;

use axum::Router;
use axum::body::{Body, Bytes};
use axum::http::{Request, StatusCode};
use axum::response::IntoResponse;
use hyper::body::{Frame, Incoming, SizeHint};
use hyper::server::conn::http1;
use hyper_util::rt::TokioIo;
use tokio::io::{AsyncRead, AsyncReadExt, AsyncWrite, AsyncWriteExt, ReadBuf};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::{Semaphore, watch};
use tokio::task::JoinSet;
use tokio::time::{Instant, Sleep};
use tower::ServiceExt;

use crate::api::http::problem::ApiError;
use crate::config::Config;

/// Connections kept beyond `--max-connections` for `GET /healthz` alone (one
/// request each), so that liveness probes do not fail, and the pod is not
/// restarted, just because clients hold every regular connection.
pub const HEALTH_RESERVE: usize = 8;

/// Refused connections being answered at once; past this a refused connection
/// is closed with only a best-effort answer.
const REFUSALS: usize = 64;

/// How long a refused connection is kept to deliver its 503: the client's
/// request is read and dropped meanwhile, since closing a socket with unread
/// input resets the connection and can destroy the answer before it is read.
const REFUSAL_LINGER: Duration = Duration::from_secs(1);

/// Largest request line and headers, bytes (431 past it). hyper's default of
/// about 400 kB let a thousand half-sent heads hold 400 MB.
pub const MAX_HEAD_BYTES: usize = 32 * 1024;

/// Largest read buffer of a connection, bytes (hyper's minimum is 8 KiB).
const READ_BUFFER_BYTES: usize = 64 * 1024;

/// Descriptors left for everything but client connections: the listener, logs,
/// the runtime's own.
const SPARE_DESCRIPTORS: u64 = 64;

/// The connection settings of a [`Config`].
#[derive(Debug, Clone, Copy)]
pub struct Settings {
    /// See `--header-read-timeout-s`.
    pub header_read_timeout: Duration,
    /// See `--idle-timeout-s`.
    pub idle_timeout: Duration,
    /// See `--write-timeout-s`.
    pub write_timeout: Duration,
    /// See `--max-connections`.
    pub max_connections: usize,
    /// See `--drain-timeout-s`.
    pub drain_timeout: Duration,
}

impl Settings {
    /// The settings of `config`, with the connection limit lowered, and a
    /// warning logged, when the process' open-file limit could not hold it.
    pub fn new(config: &Config) -> Self {
        let wanted = config.max_connections;
        let max_connections = match open_file_limit() {
            Some(limit) if wanted + (HEALTH_RESERVE + REFUSALS) as u64 + SPARE_DESCRIPTORS > limit => {
                let fits = limit.saturating_sub((HEALTH_RESERVE + REFUSALS) as u64 + SPARE_DESCRIPTORS).max(1);
                tracing::warn!(
                    "--max-connections {wanted} lowered to {fits} to fit the open-file limit of {limit} (ulimit -n)"
                );
                fits
            }
            _ => wanted,
        };
        Self {
            header_read_timeout: Duration::from_secs(config.header_read_timeout_s),
            idle_timeout: Duration::from_secs(config.idle_timeout_s),
            write_timeout: Duration::from_secs(config.write_timeout_s),
            max_connections: usize::try_from(max_connections).unwrap_or(usize::MAX),
            drain_timeout: Duration::from_secs(config.drain_timeout_s),
        }
    }
}

/// The soft limit on open files, where the system says (Linux).
fn open_file_limit() -> Option<u64> {
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = limits.lines().find(|line| line.starts_with("Max open files"))?;
    line["Max open files".len()..].split_whitespace().next()?.parse().ok()
}

/// Answers written by the server itself rather than by the router, rendered
/// once as whole HTTP/1.1 responses that close the connection.
#[derive(Debug)]
struct Canned {
    /// 503 for a connection past the limit.
    refused: Bytes,
    /// 503 for a request other than `GET /healthz` on a reserve connection.
    reserve_only: ApiError,
    /// 408 for headers that did not arrive in time.
    header_timeout: Bytes,
    /// The problem documents that replace hyper's own answers.
    bad_request: Bytes,
    uri_too_long: Bytes,
    head_too_large: Bytes,
}

impl Canned {
    async fn new(settings: &Settings) -> Self {
        Self {
            refused: render(ApiError::unavailable("too many open connections; retry shortly", 1)).await,
            reserve_only: ApiError::unavailable("too many open connections; retry shortly", 1),
            header_timeout: render(ApiError::request_timeout(format!(
                "the request line and headers did not arrive within {} s",
                settings.header_read_timeout.as_secs()
            )))
            .await,
            bad_request: render(ApiError::status(
                StatusCode::BAD_REQUEST,
                "the request line or a header is not valid HTTP/1.1 (RFC 9112)",
            ))
            .await,
            uri_too_long: render(ApiError::status(StatusCode::URI_TOO_LONG, "the request target is too long")).await,
            head_too_large: render(ApiError::status(
                StatusCode::REQUEST_HEADER_FIELDS_TOO_LARGE,
                format!("the request line and headers exceed {MAX_HEAD_BYTES} bytes, or there are too many headers"),
            ))
            .await,
        }
    }

    /// The replacement for hyper's own answer with this status.
    fn replacing(&self, status: u16) -> Option<&Bytes> {
        match status {
            400 => Some(&self.bad_request),
            414 => Some(&self.uri_too_long),
            431 => Some(&self.head_too_large),
            _ => None,
        }
    }
}

/// `error` as the bytes of an HTTP/1.1 response that closes the connection.
async fn render(error: ApiError) -> Bytes {
    let (parts, body) = error.into_response().into_parts();
    let body = axum::body::to_bytes(body, usize::MAX).await.unwrap_or_default();
    let mut head = format!("HTTP/1.1 {} {}\r\n", parts.status.as_str(), parts.status.canonical_reason().unwrap_or(""));
    for (name, value) in &parts.headers {
        head.push_str(&format!("{name}: {}\r\n", String::from_utf8_lossy(value.as_bytes())));
    }
    head.push_str(&format!("content-length: {}\r\nconnection: close\r\n\r\n", body.len()));
    [head.as_bytes(), &body].concat().into()
}

/// Serves `router` on `listener` until `shutdown` resolves, then stops
/// accepting, closes idle connections, gives in-flight requests up to the
/// drain timeout, and closes whatever is left.
pub async fn serve(listener: TcpListener, router: Router, settings: Settings, shutdown: impl Future<Output = ()>) {
    let canned = Arc::new(Canned::new(&settings).await);
    let regular = Arc::new(Semaphore::new(settings.max_connections));
    let reserve = Arc::new(Semaphore::new(HEALTH_RESERVE));
    let refusals = Arc::new(Semaphore::new(REFUSALS));
    let (stop, stopping) = watch::channel(false);
    let mut connections = JoinSet::new();
    tokio::pin!(shutdown);
    loop {
        let stream = tokio::select! {
            () = &mut shutdown => break,
            Some(_) = connections.join_next(), if !connections.is_empty() => continue,
            accepted = listener.accept() => match accepted {
                Ok((stream, _)) => stream,
                Err(error) => {
                    // Out of descriptors or memory: retrying at once would spin.
                    tracing::warn!("accept failed: {error}");
                    tokio::time::sleep(Duration::from_millis(50)).await;
                    continue;
                }
            },
        };
        let (permit, reserved) = match regular.clone().try_acquire_owned() {
            Ok(permit) => (permit, false),
            Err(_) => match reserve.clone().try_acquire_owned() {
                Ok(permit) => (permit, true),
                Err(_) => {
                    refuse(stream, &refusals, &canned);
                    continue;
                }
            },
        };
        let connection = Connection {
            router: router.clone(),
            settings,
            canned: canned.clone(),
            reserved,
            stopping: stopping.clone(),
        };
        connections.spawn(async move {
            connection.run(stream).await;
            drop(permit);
        });
    }
    drop(listener);
    let _ = stop.send(true);
    let open = connections.len();
    if open > 0 {
        tracing::info!("draining {open} connections for up to {} s", settings.drain_timeout.as_secs());
    }
    let drained =
        tokio::time::timeout(settings.drain_timeout, async { while connections.join_next().await.is_some() {} }).await;
    if drained.is_err() {
        tracing::warn!("closing {} connections still open at the drain deadline", connections.len());
        connections.shutdown().await;
    }
}

/// Answers a connection past the limit with 503 and closes it.
fn refuse(stream: TcpStream, refusals: &Arc<Semaphore>, canned: &Arc<Canned>) {
    let Ok(permit) = refusals.clone().try_acquire_owned() else {
        // A fresh socket's send buffer is empty, so this usually goes out whole.
        let _ = stream.try_write(&canned.refused);
        return;
    };
    let canned = canned.clone();
    tokio::spawn(async move {
        let mut stream = stream;
        let _ = tokio::time::timeout(REFUSAL_LINGER, async {
            stream.write_all(&canned.refused).await?;
            stream.shutdown().await?;
            let mut sink = [0u8; 4096];
            while stream.read(&mut sink).await? > 0 {}
            io::Result::Ok(())
        })
        .await;
        drop(permit);
    });
}

/// One accepted connection.
struct Connection {
    router: Router,
    settings: Settings,
    canned: Arc<Canned>,
    /// Taken from the health reserve: serves one `GET /healthz` and nothing else.
    reserved: bool,
    stopping: watch::Receiver<bool>,
}

impl Connection {
    async fn run(mut self, stream: TcpStream) {
        let _ = stream.set_nodelay(true);
        let activity = Arc::new(Activity::default());
        let io = Watched::new(stream, activity.clone(), self.settings, self.canned.clone());
        let (router, canned, reserved) = (self.router, self.canned, self.reserved);
        let service = hyper::service::service_fn(move |request: Request<Incoming>| {
            let in_service = InService::new(activity.clone());
            let router = router.clone();
            let canned = canned.clone();
            async move {
                let response = if reserved && request.uri().path() != "/healthz" {
                    canned.reserve_only.clone().into_response()
                } else {
                    router.oneshot(request.map(Body::new)).await.unwrap_or_else(|never| match never {})
                };
                Ok::<_, Infallible>(response.map(|body| Tracked { body, _in_service: in_service }))
            }
        });
        let mut builder = http1::Builder::new();
        builder
            .header_read_timeout(None)
            .max_header_size(MAX_HEAD_BYTES)
            .max_buf_size(READ_BUFFER_BYTES)
            .keep_alive(!reserved);
        let connection = builder.serve_connection(TokioIo::new(io), service);
        tokio::pin!(connection);
        let result = tokio::select! {
            result = connection.as_mut() => result,
            () = async { drop(self.stopping.wait_for(|stopping| *stopping).await) } => {
                // Closes the connection now if it is idle, else after the
                // response in progress.
                connection.as_mut().graceful_shutdown();
                connection.await
            }
        };
        if let Err(error) = result {
            tracing::debug!("connection closed: {error}");
        }
    }
}

/// What the service tells a connection's socket: whether a request is being
/// served, and when one ends.
#[derive(Debug, Default)]
struct Activity {
    /// Requests handed to the router whose response body is not yet finished.
    in_service: AtomicUsize,
    /// Requests finished so far.
    finished: AtomicU64,
    /// The read side, parked while a request was being served: woken when it
    /// ends, so that the idle clock starts even if the client sends nothing.
    reader: Mutex<Option<Waker>>,
}

/// A request between the service call and the end of its response body.
struct InService(Arc<Activity>);

impl InService {
    fn new(activity: Arc<Activity>) -> Self {
        activity.in_service.fetch_add(1, Ordering::Relaxed);
        Self(activity)
    }
}

impl Drop for InService {
    fn drop(&mut self) {
        self.0.in_service.fetch_sub(1, Ordering::Relaxed);
        self.0.finished.fetch_add(1, Ordering::Relaxed);
        if let Some(reader) = self.0.reader.lock().ok().and_then(|mut reader| reader.take()) {
            reader.wake();
        }
    }
}

/// A response body that keeps its request [`InService`] until hyper drops it,
/// which it does once the last frame is written or the connection fails.
struct Tracked {
    body: Body,
    _in_service: InService,
}

impl hyper::body::Body for Tracked {
    type Data = Bytes;
    type Error = axum::Error;

    fn poll_frame(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<Option<Result<Frame<Bytes>, axum::Error>>> {
        Pin::new(&mut self.get_mut().body).poll_frame(cx)
    }

    fn is_end_stream(&self) -> bool {
        self.body.is_end_stream()
    }

    fn size_hint(&self) -> SizeHint {
        self.body.size_hint()
    }
}

/// Where a connection's read side is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// Reading a request head that began at this instant.
    Head(Instant),
    /// Between requests, since this instant.
    Idle(Instant),
    /// A request is being served; its body has its own timeout (`ApiJson`).
    Busy,
}

/// A connection's socket with its header-read, idle and write clocks, and the
/// rewriting of hyper's bodiless error answers.
struct Watched {
    io: TcpStream,
    activity: Arc<Activity>,
    settings: Settings,
    canned: Arc<Canned>,
    phase: Phase,
    finished_seen: u64,
    read_clock: Pin<Box<Sleep>>,
    read_deadline: Option<Instant>,
    write_clock: Pin<Box<Sleep>>,
    write_armed: bool,
    /// hyper's own answer being replaced: the problem document and how much of
    /// it is written.
    replacement: Option<(Bytes, usize)>,
}

impl Watched {
    fn new(io: TcpStream, activity: Arc<Activity>, settings: Settings, canned: Arc<Canned>) -> Self {
        let now = Instant::now();
        Self {
            io,
            activity,
            settings,
            canned,
            // A new connection has the header-read time to send its first request.
            phase: Phase::Head(now),
            finished_seen: 0,
            read_clock: Box::pin(tokio::time::sleep_until(now)),
            read_deadline: None,
            write_clock: Box::pin(tokio::time::sleep_until(now)),
            write_armed: false,
            replacement: None,
        }
    }

    fn update_phase(&mut self) {
        let finished = self.activity.finished.load(Ordering::Relaxed);
        if self.activity.in_service.load(Ordering::Relaxed) > 0 {
            self.phase = Phase::Busy;
        } else if finished != self.finished_seen {
            self.finished_seen = finished;
            self.phase = Phase::Idle(Instant::now());
        }
    }

    /// The read returned nothing yet: runs the clock of the current phase.
    fn poll_read_clock(&mut self, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        let deadline = match self.phase {
            Phase::Busy => {
                if let Ok(mut reader) = self.activity.reader.lock() {
                    *reader = Some(cx.waker().clone());
                }
                return Poll::Pending;
            }
            Phase::Head(since) => since + self.settings.header_read_timeout,
            Phase::Idle(since) => since + self.settings.idle_timeout,
        };
        if self.read_deadline != Some(deadline) {
            self.read_clock.as_mut().reset(deadline);
            self.read_deadline = Some(deadline);
        }
        ready!(self.read_clock.as_mut().poll(cx));
        match self.phase {
            Phase::Head(_) => {
                // Best effort: the connection is closed whether or not it goes out.
                let answer = self.canned.header_timeout.clone();
                let _ = Pin::new(&mut self.io).poll_write(cx, &answer);
                Poll::Ready(Err(io::Error::new(io::ErrorKind::TimedOut, "request head not received in time")))
            }
            // End of input: hyper closes an idle connection quietly.
            _ => Poll::Ready(Ok(())),
        }
    }

    /// The write made no progress: runs the write clock.
    fn poll_write_clock(&mut self, cx: &mut Context<'_>) -> Poll<io::Error> {
        if !self.write_armed {
            self.write_clock.as_mut().reset(Instant::now() + self.settings.write_timeout);
            self.write_armed = true;
        }
        ready!(self.write_clock.as_mut().poll(cx));
        Poll::Ready(io::Error::new(io::ErrorKind::TimedOut, "the client did not read the response in time"))
    }

    /// Writes through the write clock.
    fn poll_write_timed(&mut self, cx: &mut Context<'_>, buf: &[u8]) -> Poll<io::Result<usize>> {
        match Pin::new(&mut self.io).poll_write(cx, buf) {
            Poll::Pending => self.poll_write_clock(cx).map(Err),
            done => {
                self.write_armed = false;
                done
            }
        }
    }
}

/// Where hyper's own error answer starts in `buf`, and its status: hyper writes
/// it, as the last bytes of the connection, when it rejects a request head
/// without calling the service, as a status line with `content-length: 0` and
/// `date` only. The router never answers so (its errors are problem documents),
/// and it is only looked for when no request is in service.
fn hyper_error_answer(buf: &[u8]) -> Option<(usize, u16)> {
    let start = buf.windows(9).rposition(|window| window == b"HTTP/1.1 ")?;
    let head = std::str::from_utf8(&buf[start..]).ok()?.strip_suffix("\r\n\r\n")?;
    let mut lines = head.split("\r\n");
    let status: u16 = lines.next()?.get(9..12)?.parse().ok()?;
    let bare = lines.all(|line| {
        let line = line.to_ascii_lowercase();
        line == "content-length: 0" || line.starts_with("date: ") || line == "connection: close"
    });
    bare.then_some((start, status))
}

impl AsyncRead for Watched {
    fn poll_read(mut self: Pin<&mut Self>, cx: &mut Context<'_>, buf: &mut ReadBuf<'_>) -> Poll<io::Result<()>> {
        let this = &mut *self;
        this.update_phase();
        let before = buf.filled().len();
        match Pin::new(&mut this.io).poll_read(cx, buf) {
            Poll::Ready(Ok(())) => {
                if let Phase::Idle(_) = this.phase
                    && buf.filled().len() > before
                {
                    this.phase = Phase::Head(Instant::now());
                }
                Poll::Ready(Ok(()))
            }
            Poll::Pending => this.poll_read_clock(cx),
            failed => failed,
        }
    }
}

impl AsyncWrite for Watched {
    fn poll_write(mut self: Pin<&mut Self>, cx: &mut Context<'_>, buf: &[u8]) -> Poll<io::Result<usize>> {
        let this = &mut *self;
        if this.replacement.is_none()
            && this.activity.in_service.load(Ordering::Relaxed) == 0
            && let Some((start, status)) = hyper_error_answer(buf)
            && let Some(problem) = this.canned.replacing(status)
        {
            if start > 0 {
                // What comes before belongs to an earlier response.
                return this.poll_write_timed(cx, &buf[..start]);
            }
            this.replacement = Some((problem.clone(), 0));
        }
        let Some((problem, mut written)) = this.replacement.take() else {
            return this.poll_write_timed(cx, buf);
        };
        while written < problem.len() {
            match this.poll_write_timed(cx, &problem[written..]) {
                Poll::Ready(Ok(0)) => return Poll::Ready(Err(io::ErrorKind::WriteZero.into())),
                Poll::Ready(Ok(n)) => written += n,
                Poll::Ready(Err(error)) => return Poll::Ready(Err(error)),
                Poll::Pending => {
                    this.replacement = Some((problem, written));
                    return Poll::Pending;
                }
            }
        }
        // hyper's answer counts as sent; the connection closes after it. Keep the
        // finished replacement so that nothing is looked for again.
        this.replacement = Some((problem.clone(), problem.len()));
        Poll::Ready(Ok(buf.len()))
    }

    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        let this = &mut *self;
        match Pin::new(&mut this.io).poll_flush(cx) {
            Poll::Pending => this.poll_write_clock(cx).map(Err),
            done => done,
        }
    }

    fn poll_shutdown(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        let this = &mut *self;
        match Pin::new(&mut this.io).poll_shutdown(cx) {
            Poll::Pending => this.poll_write_clock(cx).map(Err),
            done => done,
        }
    }
}

/// Completes on SIGINT (Ctrl-C) or SIGTERM.
pub async fn shutdown_signal() {
    let interrupt = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    let terminate = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut signal) => {
                signal.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    tokio::select! {
        () = interrupt => {},
        () = terminate => {},
    }
}
