//! Compressed answers: gzip and brotli, negotiated by `Accept-Encoding`.
//!
//! Answers are compressed as they stream out of [`super::compute`], a chunk at
//! a time, so a compressed answer takes the memory of its encoder besides the
//! chunks it already had. What is compressed: successful answers in a text
//! format (JSON, GeoJSON, CSV, iCalendar, KML, OEM, the page and the
//! documentation) larger than [`MIN_BYTES`]. Not compressed: problem documents
//! (a few hundred bytes; and an error then reads the same in every client),
//! binary answers, and anything smaller. Every answer that may be compressed
//! says `Vary: Accept-Encoding`, also when it went out as identity, so caches
//! keep the encodings apart.

use axum::http::{HeaderMap, StatusCode, Version, header};
use tower_http::compression::{CompressionLayer, CompressionLevel, Predicate, predicate::SizeAbove};

/// Smallest answer compressed, bytes: below about one packet, compression saves
/// no round trip and costs an encoder.
pub const MIN_BYTES: u64 = 1024;

/// The quality of both encoders (gzip 1–9, brotli 0–11). The service is bound
/// by CPU and compression runs beside the work, so this is the fastest level:
/// on satrack's answers (keys and digits repeated) gzip 1 is within 4 % of
/// gzip 6's size at a fifth of its time, and brotli 1 is both the fastest and
/// the smallest of brotli 1–6 (brotli's own default, 11, is 600 times slower).
/// The measurements are in the README's "Compression" section.
pub const LEVEL: i32 = 1;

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

/// Whether a media type (its essence) is text: `text/*` (CSV, iCalendar, the
/// metrics, the page), JSON and XML under any name (`+json`, `+xml`: GeoJSON,
/// KML) and JavaScript; not problem documents.
fn is_text(essence: &str) -> bool {
    let essence = essence.to_ascii_lowercase();
    if essence == super::error::PROBLEM_JSON {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_formats_are_compressible_and_problems_and_binaries_are_not() {
        for essence in [
            "application/json",
            "application/geo+json",
            "text/csv",
            "text/calendar",
            "application/vnd.google-earth.kml+xml",
            "text/plain",
            "text/html",
            "application/javascript",
            "Application/JSON",
        ] {
            assert!(is_text(essence), "{essence}");
        }
        for essence in ["application/problem+json", "image/png", "application/octet-stream", "application/gzip", ""] {
            assert!(!is_text(essence), "{essence}");
        }
    }
}
