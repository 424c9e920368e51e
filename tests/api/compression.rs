//! Compressed answers: gzip and brotli by `Accept-Encoding`, decoding to the
//! very bytes of the identity answer; over a socket against the real binary
//! (streamed answers, a client that leaves mid-answer, memory at the
//! concurrency limit), and in process for the rules of what is compressed.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

use axum::body::Body;
use axum::http::{Request, StatusCode, header};
use serde_json::{Value, json};

use crate::common::{Reply, assert_problem, fixture_text, send};
use crate::cost::{cpu_s, serial};
use crate::process::Server;

const ISS: &str = "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
                   2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";

fn ephemeris(samples: u32) -> Value {
    let stop = satrack::time::Instant::parse_rfc3339("2023-07-05T00:00:00Z")
        .unwrap()
        .checked_add_seconds(f64::from(samples - 1))
        .unwrap()
        .to_string();
    // Without polar motion ECEF z is TEME z: the ratios below are of that answer.
    json!({"tle": ISS, "start": "2023-07-05T00:00:00Z", "stop": stop, "step_s": 1, "earth_orientation": "none"})
}

fn whole_catalog() -> Value {
    json!({"tle": fixture_text("catalog/active-2023-07-04.txt"), "time": "2023-07-05T12:00:00Z"})
}

fn gunzip(data: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    flate2::read::GzDecoder::new(data).read_to_end(&mut out).expect("valid gzip");
    out
}

fn unbrotli(data: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    brotli_decompressor::Decompressor::new(data, 4096).read_to_end(&mut out).expect("valid brotli");
    out
}

/// An answer read off a socket: status, headers (names in lower case) and the
/// body with any chunked framing taken off, as it came (still compressed).
struct Answer {
    status: u16,
    headers: Vec<(String, String)>,
    body: Vec<u8>,
    /// Whether a chunked body ended before its last chunk (the connection was
    /// closed on it).
    truncated: bool,
}

impl Answer {
    fn header(&self, name: &str) -> Option<&str> {
        self.headers.iter().find(|(n, _)| n == name).map(|(_, v)| v.as_str())
    }

    /// The body decoded as its Content-Encoding says.
    fn decoded(&self) -> Vec<u8> {
        match self.header("content-encoding") {
            None => self.body.clone(),
            Some("gzip") => gunzip(&self.body),
            Some("br") => unbrotli(&self.body),
            Some(other) => panic!("unexpected content-encoding {other}"),
        }
    }
}

/// Writes a POST of `body` asking for `encoding` (no header when empty) and
/// returns the connection with its head read.
fn start_post(port: u16, path: &str, body: &str, encoding: &str) -> (BufReader<TcpStream>, u16, Vec<(String, String)>) {
    let mut stream = TcpStream::connect(("127.0.0.1", port)).unwrap();
    stream.set_read_timeout(Some(Duration::from_secs(120))).unwrap();
    let accept = if encoding.is_empty() { String::new() } else { format!("Accept-Encoding: {encoding}\r\n") };
    write!(
        stream,
        "POST {path} HTTP/1.1\r\nHost: localhost\r\nContent-Type: application/json\r\n{accept}Content-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    )
    .unwrap();
    let mut reader = BufReader::new(stream);
    let mut line = String::new();
    reader.read_line(&mut line).unwrap();
    let status = line.split(' ').nth(1).and_then(|s| s.parse().ok()).unwrap_or(0);
    let mut headers = Vec::new();
    loop {
        line.clear();
        reader.read_line(&mut line).unwrap();
        let Some((name, value)) = line.trim_end().split_once(':') else { break };
        headers.push((name.to_ascii_lowercase(), value.trim().to_owned()));
    }
    (reader, status, headers)
}

fn post(port: u16, path: &str, body: &str, encoding: &str) -> Answer {
    let (mut reader, status, headers) = start_post(port, path, body, encoding);
    let chunked = headers.iter().any(|(n, v)| n == "transfer-encoding" && v.contains("chunked"));
    let mut body = Vec::new();
    let mut truncated = false;
    if chunked {
        let mut line = String::new();
        loop {
            line.clear();
            if reader.read_line(&mut line).unwrap_or(0) == 0 {
                truncated = true;
                break;
            }
            let size = usize::from_str_radix(line.trim(), 16).unwrap_or_else(|_| panic!("chunk size {line:?}"));
            let mut chunk = vec![0; size + 2];
            reader.read_exact(&mut chunk).unwrap();
            body.extend_from_slice(&chunk[..size]);
            if size == 0 {
                break;
            }
        }
    } else {
        reader.read_to_end(&mut body).unwrap();
    }
    Answer { status, headers, body, truncated }
}

#[test]
fn gzip_and_brotli_answers_over_a_socket_decode_to_the_identity_bytes() {
    let _serial = serial();
    let server = Server::start_quiet(&[]);
    for (path, request, content_type) in [
        ("/v1/ephemeris", ephemeris(20_000), "application/json"),
        ("/v1/positions", whole_catalog(), "application/geo+json"),
    ] {
        let body = request.to_string();
        let identity = post(server.port, path, &body, "");
        assert!(identity.status == 200 && !identity.truncated);
        assert_eq!(identity.header("content-type"), Some(content_type));
        assert_eq!(identity.header("content-encoding"), None, "identity when not asked");
        assert_eq!(identity.header("vary"), Some("accept-encoding"), "{path}: caches must keep encodings apart");
        assert!(identity.body.len() > 1_000_000, "{path}: {} bytes", identity.body.len());
        serde_json::from_slice::<Value>(&identity.body).expect("a whole JSON document");
        for (accept, expected) in [("gzip", "gzip"), ("br", "br"), ("gzip;q=0.5, br", "br"), ("br;q=0.1, gzip", "gzip")]
        {
            let answer = post(server.port, path, &body, accept);
            assert!(answer.status == 200 && !answer.truncated, "{path} {accept}");
            assert_eq!(answer.header("content-encoding"), Some(expected), "{path} {accept}");
            assert_eq!(answer.header("content-type"), Some(content_type));
            assert_eq!(answer.header("vary"), Some("accept-encoding"));
            assert_eq!(answer.header("content-length"), None, "streamed: {path} {accept}");
            assert!(answer.body.len() * 3 < identity.body.len(), "{path} {accept}: {} bytes", answer.body.len());
            assert!(answer.decoded() == identity.body, "{path} {accept}: the decoded answer differs from identity");
        }
        let refused = post(server.port, path, &body, "identity");
        assert_eq!(refused.header("content-encoding"), None);
        assert!(refused.body == identity.body);
    }
}

#[test]
fn a_client_that_leaves_a_compressed_answer_midway_stops_its_work() {
    let server = Server::start_quiet(&["--concurrency-limit", "1"]);
    let body = ephemeris(100_000).to_string();
    for encoding in ["gzip", "br"] {
        let (mut reader, status, headers) = start_post(server.port, "/v1/ephemeris", &body, encoding);
        assert_eq!(status, 200);
        assert!(headers.contains(&("content-encoding".into(), encoding.into())), "{headers:?}");
        // The answer is under way: its first compressed bytes are here.
        let mut first = [0u8; 4096];
        reader.read_exact(&mut first).unwrap();
        drop(reader);
        // The work and its encoder stop, and the one slot is free again.
        let deadline = Instant::now() + Duration::from_secs(5);
        let elements = json!({"tle": ISS}).to_string();
        while crate::process::request(server.port, "POST", "/v1/elements", &elements).0 != 200 {
            assert!(Instant::now() < deadline, "{encoding}: the slot was still held 5 s after the client left");
            std::thread::sleep(Duration::from_millis(50));
        }
        let before = cpu_s(&server);
        std::thread::sleep(Duration::from_secs(1));
        let after = cpu_s(&server) - before;
        assert!(after < 0.3, "{encoding}: {after} CPU-s of work after the client left");
    }
}

#[ignore = "64 compressed ephemerides at once, 22 CPU-s: .ci/run runs it"]
#[test]
fn compressed_answers_at_the_concurrency_limit_stay_under_the_deployment_limit() {
    // The Deployment's memory limit (deploy/kubernetes/deployment.yaml).
    const LIMIT_MIB: f64 = 512.0;
    let _serial = serial();
    let server = Server::start_quiet(&[]);
    let port = server.port;
    // As in the cost tests: 64 ephemerides of 50,000 samples at once, here
    // half asking for brotli and half for gzip, every encoder alive together.
    // On a loaded machine some run past the request's time and are cut short.
    let body = ephemeris(50_000).to_string();
    let clients: Vec<_> = (0..64)
        .map(|i| {
            let body = body.clone();
            std::thread::spawn(move || {
                let answer = post(port, "/v1/ephemeris", &body, if i % 2 == 0 { "br" } else { "gzip" });
                (answer.status, answer.header("content-encoding").is_some(), answer.truncated)
            })
        })
        .collect();
    let answers: Vec<(u16, bool, bool)> = clients.into_iter().map(|c| c.join().unwrap()).collect();
    assert!(answers.iter().all(|&(s, compressed, _)| s == 503 || (s == 200 && compressed)), "{answers:?}");
    let served = answers.iter().filter(|&&(s, _, truncated)| s == 200 && !truncated).count();
    assert!(served >= 8, "{served} served");
    let status = std::fs::read_to_string(format!("/proc/{}/status", server.child.id())).unwrap();
    let peak = status.lines().find(|l| l.starts_with("VmHWM:")).unwrap().split_whitespace().nth(1).unwrap();
    let peak = peak.parse::<f64>().unwrap() / 1024.0;
    assert!(peak < LIMIT_MIB, "peak RSS {peak} MiB");
}

async fn post_accepting(path: &str, body: &Value, encoding: &str) -> Reply {
    let mut request = Request::post(path).header(header::CONTENT_TYPE, "application/json");
    if !encoding.is_empty() {
        request = request.header(header::ACCEPT_ENCODING, encoding);
    }
    send(request.body(Body::from(body.to_string())).unwrap()).await
}

#[tokio::test]
async fn an_answer_in_one_piece_is_compressed_too_and_decodes_to_the_identity_bytes() {
    // 121 samples: about 40 kB, one chunk, sent with a Content-Length.
    let request = ephemeris(121);
    let identity = post_accepting("/v1/ephemeris", &request, "").await;
    assert_eq!(identity.status, StatusCode::OK);
    assert!(identity.headers.get(header::CONTENT_ENCODING).is_none());
    assert_eq!(identity.headers[header::VARY], "accept-encoding");
    assert_eq!(identity.headers[header::CONTENT_LENGTH], identity.body.len().to_string().as_str());
    for (encoding, decode) in [("gzip", gunzip as fn(&[u8]) -> Vec<u8>), ("br", unbrotli)] {
        let reply = post_accepting("/v1/ephemeris", &request, encoding).await;
        assert_eq!(reply.headers[header::CONTENT_ENCODING], encoding);
        assert_eq!(reply.headers[header::VARY], "accept-encoding");
        assert!(reply.body.len() * 3 < identity.body.len(), "{encoding}: {} bytes", reply.body.len());
        assert!(decode(&reply.body) == identity.body, "{encoding}");
    }
}

#[tokio::test]
async fn small_answers_problems_and_refusals_are_not_compressed() {
    // The elements of one set: a few hundred bytes, not worth an encoder.
    let small = post_accepting("/v1/elements", &json!({"tle": ISS}), "gzip, br").await;
    assert_eq!(small.status, StatusCode::OK);
    assert!(small.body.len() < 1024, "{} bytes", small.body.len());
    assert!(small.headers.get(header::CONTENT_ENCODING).is_none());
    serde_json::from_slice::<Value>(&small.body).unwrap();
    // A problem document reads the same in every client.
    let mut bad = ephemeris(121);
    bad["step_s"] = json!(-1);
    let problem = post_accepting("/v1/ephemeris", &bad, "gzip, br").await;
    assert!(problem.headers.get(header::CONTENT_ENCODING).is_none());
    assert_problem(&problem, StatusCode::UNPROCESSABLE_ENTITY);
    // A client that refuses every encoding, identity included, gets a 406
    // problem document and not the answer.
    let refusing = post_accepting("/v1/ephemeris", &ephemeris(121), "gzip;q=0, br;q=0, identity;q=0").await;
    assert_problem(&refusing, StatusCode::NOT_ACCEPTABLE);
}

/// The compute answers are compressed on their own thread, the documents by
/// tower-http's layer: both choose the same coding for any Accept-Encoding.
#[tokio::test]
async fn compute_answers_and_documents_negotiate_alike() {
    for accept in [
        "",
        "gzip",
        "br",
        "x-gzip",
        "identity",
        "deflate",
        "zstd, gzip;q=0.2",
        "gzip;q=0.5, br",
        "br;q=0.1, gzip",
        "br;q=0.5, gzip;q=0.5",
        "gzip;q=0.5, br;q=0.5",
        "*",
        "*;q=0.1, gzip",
        "gzip, *;q=0",
        "*;q=0",
        "br;q=0, *",
        "gzip;q=0, br;q=0, identity;q=0",
        "identity;q=0",
        "gzip;q=1.5, br;q=0.001",
        "GZIP;Q=0.9, br;q=0.90",
        "gzip;q=.5",
    ] {
        let compute = post_accepting("/v1/ephemeris", &ephemeris(121), accept).await;
        let mut request = Request::get("/openapi.json");
        if !accept.is_empty() {
            request = request.header(header::ACCEPT_ENCODING, accept);
        }
        let document = send(request.body(Body::empty()).unwrap()).await;
        assert_eq!(compute.status, document.status, "{accept:?}");
        assert_eq!(
            compute.headers.get(header::CONTENT_ENCODING),
            document.headers.get(header::CONTENT_ENCODING),
            "{accept:?}"
        );
    }
}

#[tokio::test]
async fn documents_and_the_page_are_compressed_for_clients_that_ask() {
    for path in ["/openapi.json", "/static/land.geojson"] {
        let reply = send(Request::get(path).header(header::ACCEPT_ENCODING, "br").body(Body::empty()).unwrap()).await;
        assert_eq!(reply.status, StatusCode::OK, "{path}");
        assert_eq!(reply.headers[header::CONTENT_ENCODING], "br", "{path}");
        serde_json::from_slice::<Value>(&unbrotli(&reply.body)).unwrap_or_else(|e| panic!("{path}: {e}"));
    }
}

fn gzip(data: &[u8]) -> Vec<u8> {
    let mut encoder = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    encoder.write_all(data).unwrap();
    encoder.finish().unwrap()
}

async fn post_encoded(path: &str, encoding: &str, body: Vec<u8>) -> Reply {
    send(
        Request::post(path)
            .header(header::CONTENT_TYPE, "application/json")
            .header(header::CONTENT_ENCODING, encoding)
            .body(Body::from(body))
            .unwrap(),
    )
    .await
}

#[tokio::test]
async fn a_gzip_request_body_is_read_as_its_decompressed_text() {
    // The whole catalog as OMM XML: 12 MB of JSON, half a megabyte gzipped.
    let path = crate::common::fixture_path("omm/active-2023-07-04.xml.gz");
    let mut xml = String::new();
    flate2::read::GzDecoder::new(std::fs::File::open(path).unwrap()).read_to_string(&mut xml).unwrap();
    let body = json!({"omm": xml, "time": "2023-07-05T12:00:00Z"}).to_string();
    let compressed = gzip(body.as_bytes());
    assert!(compressed.len() * 10 < body.len());
    let reply = post_encoded("/v1/positions", "gzip", compressed).await;
    assert_eq!(reply.status, StatusCode::OK, "{}", String::from_utf8_lossy(&reply.body[..reply.body.len().min(500)]));
    let answer = reply.json();
    assert_eq!(answer["features"].as_array().unwrap().len() + answer["errors"].as_array().unwrap().len(), 8_109);
}

#[tokio::test]
async fn request_bodies_in_another_encoding_or_not_in_theirs_are_refused() {
    let body = json!({"tle": ISS}).to_string().into_bytes();
    assert_problem(&post_encoded("/v1/elements", "br", body.clone()).await, StatusCode::UNSUPPORTED_MEDIA_TYPE);
    // Said to be gzip and not: a malformed body.
    assert_problem(&post_encoded("/v1/elements", "gzip", body).await, StatusCode::BAD_REQUEST);
}

/// RFC 1952 §2.2: a gzip file is a series of members, read as the text of
/// them all; what follows the last member is no gzip and no JSON.
#[tokio::test]
async fn a_gzip_body_of_several_members_is_read_whole_and_anything_after_them_refused() {
    let body = json!({"tle": ISS}).to_string().into_bytes();
    let (head, tail) = body.split_at(body.len() / 2);
    let members = [gzip(head), gzip(tail)].concat();
    let expected = post_encoded("/v1/elements", "gzip", gzip(&body)).await;
    assert_eq!(expected.status, StatusCode::OK);
    let several = post_encoded("/v1/elements", "gzip", members.clone()).await;
    assert_eq!(several.status, StatusCode::OK, "{}", String::from_utf8_lossy(&several.body));
    assert_eq!(several.body, expected.body);
    for garbage in [&b"garbage"[..], b"\x1f\x8b", b"\0"] {
        let trailed = [members.as_slice(), garbage].concat();
        let problem = assert_problem(&post_encoded("/v1/elements", "gzip", trailed).await, StatusCode::BAD_REQUEST);
        assert!(problem["detail"].as_str().unwrap().contains("gzip"), "{problem}");
    }
    // A member cut short is refused too.
    let cut = gzip(&body);
    assert_problem(&post_encoded("/v1/elements", "gzip", cut[..cut.len() - 4].to_vec()).await, StatusCode::BAD_REQUEST);
}

#[test]
fn a_decompression_bomb_is_413_once_past_the_body_limit_and_costs_no_memory() {
    let _serial = serial();
    let server = Server::start_quiet(&[]);
    // 256 MiB of spaces inside a JSON string: a quarter of a megabyte
    // gzipped, 16 times the body limit.
    let mut encoder = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    encoder.write_all(b"{\"tle\": \"").unwrap();
    let spaces = vec![b' '; 1 << 20];
    for _ in 0..256 {
        encoder.write_all(&spaces).unwrap();
    }
    let bomb = encoder.finish().unwrap();
    assert!(bomb.len() < 1 << 20, "{} bytes", bomb.len());
    let rss_mib = || {
        let status = std::fs::read_to_string(format!("/proc/{}/status", server.child.id())).unwrap();
        let line = status.lines().find(|l| l.starts_with("VmHWM:")).unwrap().to_owned();
        line.split_whitespace().nth(1).unwrap().parse::<f64>().unwrap() / 1024.0
    };
    let before = rss_mib();
    let mut stream = TcpStream::connect(("127.0.0.1", server.port)).unwrap();
    stream.set_read_timeout(Some(Duration::from_secs(60))).unwrap();
    write!(
        stream,
        "POST /v1/elements HTTP/1.1\r\nHost: localhost\r\nContent-Type: application/json\r\nContent-Encoding: gzip\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
        bomb.len()
    )
    .unwrap();
    // The server may answer, and close, before it has read the whole bomb.
    let _ = stream.write_all(&bomb);
    let mut response = Vec::new();
    let _ = stream.read_to_end(&mut response);
    let response = String::from_utf8_lossy(&response);
    assert!(response.starts_with("HTTP/1.1 413"), "{}", &response[..response.len().min(600)]);
    assert!(response.contains("application/problem+json"), "{response}");
    // The body limit's worth of text at most, and not the quarter gigabyte.
    let grown = rss_mib() - before;
    assert!(grown < 64.0, "peak RSS grew by {grown} MiB");
}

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
        assert!(satrack::api::runtime::compression::is_text(essence), "{essence}");
    }
    for essence in ["application/problem+json", "image/png", "application/octet-stream", "application/gzip", ""] {
        assert!(!satrack::api::runtime::compression::is_text(essence), "{essence}");
    }
}
