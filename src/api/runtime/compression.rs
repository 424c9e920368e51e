//! Compressed answers: gzip and brotli, negotiated by `Accept-Encoding`.
//!
//! The answers of the compute endpoints are compressed where they are
//! encoded, on the request's own blocking thread in [`crate::api::runtime::compute`]
//! ([`Compressor`]), under its compute slot: the encoders' CPU is bounded by
//! the concurrency limit and never taken from the runtime's threads, which
//! serve every connection and the probes. The rest (the page, the documents,
//! the metrics) is compressed by tower-http's layer as it streams out, which
//! leaves an answer that already says its `Content-Encoding` as it is; both
//! negotiate as [`preferred`] does. A compressed answer takes the memory of
//! its encoder besides the chunks it already had. What is compressed: successful answers in a text
//! format (JSON, GeoJSON, CSV, iCalendar, KML, OEM, the page and the
//! documentation) larger than [`MIN_BYTES`]. Not compressed: problem documents
//! (a few hundred bytes; and an error then reads the same in every client),
//! binary answers, and anything smaller. Every answer that may be compressed
//! says `Vary: Accept-Encoding`, also when it went out as identity, so caches
//! keep the encodings apart.

use std::io::Write;

use axum::extract::Request;
use axum::http::{HeaderMap, StatusCode, Version, header};
use axum::middleware::Next;
use axum::response::Response;
use compression_codecs::brotli::params::EncoderParams;
use compression_codecs::core::Level;
use compression_codecs::core::util::{PartialBuffer, WriteBuffer};
use compression_codecs::{BrotliEncoder, EncodeV2};
use tower_http::compression::{CompressionLayer, CompressionLevel, Predicate, predicate::SizeAbove};

/// The brotli encoder's buffer, bytes: an answer's chunk.
const BROTLI_BUFFER_BYTES: usize = 64 * 1024;

/// Smallest answer compressed, bytes: below about one packet, compression saves
/// no round trip and costs an encoder.
pub const MIN_BYTES: u64 = 1024;

/// The quality of both encoders (gzip 1–9, brotli 0–11). The service is bound
/// by CPU and compression runs beside the work, so this is the fastest level:
/// on satrack's answers (keys and digits repeated) gzip 1 is within 4 % of
/// gzip 6's size at a fifth of its time, and brotli 1 is both the fastest and
/// the smallest of brotli 1–6 (brotli's own default, 11, is 600 times slower).
/// The measurements are in benches/README.md, "Compression".
pub const LEVEL: i32 = 1;

/// An encoding of an answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Coding {
    /// As it is.
    Identity,
    /// gzip (RFC 1952).
    Gzip,
    /// brotli (RFC 7932).
    Brotli,
}

impl Coding {
    /// The `Content-Encoding` token.
    pub fn token(self) -> &'static str {
        match self {
            Coding::Identity => "identity",
            Coding::Gzip => "gzip",
            Coding::Brotli => "br",
        }
    }
}

/// A q-value in thousandths (RFC 9110 §12.4.2): `q=` then 0 or 1 and at most
/// three decimals; `None` for anything else, which makes its coding ignored.
fn q_value(text: &str) -> Option<u16> {
    let value = text.strip_prefix("q=").or_else(|| text.strip_prefix("Q="))?;
    let (whole, decimals) = value.split_once('.').unwrap_or((value, ""));
    if decimals.len() > 3 || !decimals.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let thousandths = format!("{decimals:0<3}").parse::<u16>().ok()?;
    match whole {
        "0" => Some(thousandths),
        "1" if thousandths == 0 => Some(1000),
        _ => None,
    }
}

/// The coding of an answer to a request with these headers, as tower-http's
/// layer chooses it: the highest q-value among gzip, brotli and identity
/// (brotli before gzip before identity at equal values), each coding the list
/// leaves out taking the value of `*` if it has one; identity when nothing
/// is listed; `None` when the client refuses them all (a 406).
pub fn preferred(headers: &HeaderMap) -> Option<Coding> {
    let items = headers
        .get_all(header::ACCEPT_ENCODING)
        .iter()
        .filter_map(|value| value.to_str().ok())
        .flat_map(|value| value.split(','))
        .map(|item| {
            let mut parts = item.splitn(2, ';');
            let name = parts.next().unwrap_or_default().trim();
            let q = parts.next().map_or(Some(1000), |q| q_value(q.trim()));
            (name, q)
        });
    let mut explicit: Vec<(Coding, u16)> = Vec::new();
    let mut wildcard = None;
    for (name, q) in items {
        let Some(q) = q else { continue };
        let coding = match name.to_ascii_lowercase().as_str() {
            "gzip" | "x-gzip" => Coding::Gzip,
            "br" => Coding::Brotli,
            "identity" => Coding::Identity,
            "*" => {
                wildcard = Some(q);
                continue;
            }
            _ => continue,
        };
        explicit.push((coding, q));
    }
    let best = |candidates: &mut dyn Iterator<Item = (Coding, u16)>| {
        candidates.filter(|&(_, q)| q > 0).max_by_key(|&(coding, q)| (q, coding)).map(|(coding, _)| coding)
    };
    match wildcard {
        None => {
            let identity_refused = explicit.iter().any(|&(coding, q)| coding == Coding::Identity && q == 0);
            best(&mut explicit.iter().copied()).or((!identity_refused).then_some(Coding::Identity))
        }
        Some(wildcard) => {
            let q_of = |coding| explicit.iter().find(|&&(listed, _)| listed == coding).map_or(wildcard, |&(_, q)| q);
            best(&mut [Coding::Identity, Coding::Gzip, Coding::Brotli].into_iter().map(|c| (c, q_of(c))))
        }
    }
}

tokio::task_local! {
    static NEGOTIATED: Option<Coding>;
}

/// Serves the request with its coding negotiated, for [`negotiated`].
pub async fn negotiate(request: Request, next: Next) -> Response {
    let coding = preferred(request.headers());
    NEGOTIATED.scope(coding, next.run(request)).await
}

/// The coding negotiated for the request being served on this task: what
/// [`crate::api::runtime::compute`] compresses its answer with (identity outside a request).
pub fn negotiated() -> Coding {
    NEGOTIATED.try_with(|coding| *coding).ok().flatten().unwrap_or(Coding::Identity)
}

/// Whether an answer of this media type is compressed: text (`text/*`, JSON
/// and XML under any name, JavaScript), not problem documents.
pub fn compresses(content_type: &str) -> bool {
    is_text(content_type.split(';').next().unwrap_or_default().trim())
}

/// The encoder of a compressed answer, started once [`MIN_BYTES`] of it are
/// written: a smaller answer goes out as it is. `out` learns the coding
/// before anything reaches it.
pub struct Compressor<W: Write + Started> {
    coding: Coding,
    first: Vec<u8>,
    out: Option<W>,
    encoder: Option<Encoder<W>>,
}

/// What a [`Compressor`] writes to: told the coding once it is decided.
pub trait Started {
    /// The answer is `coding`, from its first byte.
    fn started(&mut self, coding: Coding);
}

enum Encoder<W: Write> {
    Gzip(flate2::write::GzEncoder<W>),
    Brotli(Box<BrotliWriter<W>>),
}

/// brotli's window, log2 bytes: its default, as tower-http's encoder has it.
const BROTLI_WINDOW_LOG2: i32 = 22;

/// brotli into a writer through the codec tower-http's layer runs
/// (`compression-codecs`, which builds the encoder once for both).
struct BrotliWriter<W> {
    encoder: BrotliEncoder,
    out: W,
    buffer: Box<[u8]>,
}

impl<W: Write> BrotliWriter<W> {
    fn new(out: W) -> Self {
        let params = EncoderParams::default().quality(Level::Precise(LEVEL)).window_size(BROTLI_WINDOW_LOG2);
        Self { encoder: BrotliEncoder::new(params), out, buffer: vec![0; BROTLI_BUFFER_BYTES].into_boxed_slice() }
    }

    /// The stream's end, written out, and the writer.
    fn finish(mut self) -> std::io::Result<W> {
        loop {
            let mut output = WriteBuffer::new_initialized(&mut self.buffer);
            let done = self.encoder.finish(&mut output)?;
            self.out.write_all(output.written())?;
            if done {
                return Ok(self.out);
            }
        }
    }
}

impl<W: Write> Write for BrotliWriter<W> {
    fn write(&mut self, data: &[u8]) -> std::io::Result<usize> {
        let mut input = PartialBuffer::new(data);
        while !input.unwritten().is_empty() {
            let mut output = WriteBuffer::new_initialized(&mut self.buffer);
            self.encoder.encode(&mut input, &mut output)?;
            self.out.write_all(output.written())?;
        }
        Ok(data.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl<W: Write + Started> Compressor<W> {
    /// Compresses into `out` with `coding` (identity writes through).
    pub fn new(out: W, coding: Coding) -> Self {
        Self { coding, first: Vec::new(), out: Some(out), encoder: None }
    }

    fn start(&mut self) -> std::io::Result<()> {
        let Some(mut out) = self.out.take() else { return Ok(()) };
        out.started(self.coding);
        let level = u32::try_from(LEVEL).unwrap_or(1);
        let mut encoder = match self.coding {
            Coding::Gzip => Encoder::Gzip(flate2::write::GzEncoder::new(out, flate2::Compression::new(level))),
            Coding::Brotli => Encoder::Brotli(Box::new(BrotliWriter::new(out))),
            Coding::Identity => {
                out.write_all(&self.first)?;
                self.first = Vec::new();
                self.out = Some(out);
                return Ok(());
            }
        };
        let first = std::mem::take(&mut self.first);
        match &mut encoder {
            Encoder::Gzip(gzip) => gzip.write_all(&first)?,
            Encoder::Brotli(brotli) => brotli.write_all(&first)?,
        }
        self.encoder = Some(encoder);
        Ok(())
    }

    /// Ends the answer: what is buffered goes out as it is if the answer
    /// stayed small, else the encoder's end.
    ///
    /// # Errors
    /// The output's.
    pub fn finish(mut self) -> std::io::Result<W> {
        match self.encoder.take() {
            None => {
                let mut out = self.out.take().ok_or_else(|| std::io::Error::other("finished twice"))?;
                out.started(Coding::Identity);
                out.write_all(&self.first)?;
                Ok(out)
            }
            Some(Encoder::Gzip(gzip)) => gzip.finish(),
            Some(Encoder::Brotli(brotli)) => brotli.finish(),
        }
    }
}

impl<W: Write + Started> Write for Compressor<W> {
    fn write(&mut self, data: &[u8]) -> std::io::Result<usize> {
        self.write_all(data)?;
        Ok(data.len())
    }

    fn write_all(&mut self, data: &[u8]) -> std::io::Result<()> {
        match &mut self.encoder {
            Some(Encoder::Gzip(gzip)) => gzip.write_all(data),
            Some(Encoder::Brotli(brotli)) => brotli.write_all(data),
            None if self.coding == Coding::Identity => match self.out.as_mut() {
                Some(out) => out.write_all(data),
                None => Ok(()),
            },
            None => {
                self.first.extend_from_slice(data);
                if self.first.len() as u64 > MIN_BYTES { self.start() } else { Ok(()) }
            }
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// The layer: gzip and brotli, the client's preference first (`q` values);
/// identity when the client asks for neither.
pub fn layer() -> CompressionLayer<impl Predicate> {
    CompressionLayer::new()
        .no_deflate()
        .no_zstd()
        .quality(CompressionLevel::Precise(LEVEL))
        .compress_when(SizeAbove::new(MIN_BYTES).and(compressible))
}

/// Whether an answer with this status and these headers is text worth compressing.
fn compressible(status: StatusCode, _: Version, headers: &HeaderMap, _: &axum::http::Extensions) -> bool {
    status.is_success()
        && headers
            .get(header::CONTENT_TYPE)
            .and_then(|value| value.to_str().ok())
            .is_some_and(|value| is_text(value.split(';').next().unwrap_or_default().trim()))
}

/// Server-Sent Events' media type.
pub const EVENT_STREAM: &str = "text/event-stream";

/// Whether a media type (its essence) is text: `text/*` (CSV, iCalendar, the
/// metrics, the page), JSON and XML under any name (`+json`, `+xml`: GeoJSON,
/// KML) and JavaScript; not problem documents.
pub fn is_text(essence: &str) -> bool {
    let essence = essence.to_ascii_lowercase();
    // Problem documents are small; an event stream's events must go out as
    // they come, not when a compressor's buffer fills.
    if essence == crate::api::http::problem::PROBLEM_JSON || essence == EVENT_STREAM {
        return false;
    }
    let Some((kind, subtype)) = essence.split_once('/') else {
        return false;
    };
    match kind {
        "text" => true,
        "application" => {
            matches!(subtype, "json" | "xml" | "javascript") || subtype.ends_with("+json") || subtype.ends_with("+xml")
        }
        _ => false,
    }
}
