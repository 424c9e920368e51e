//! What a body costs before the work's bounds apply, tried as an attacker
//! would, over a socket against the binary: small gzip bodies that inflate to
//! millions of records, the same abandoned or sent sixty-four at once, bodies
//! that trickle in, connection floods against the probes, and early answers
//! to bodies nobody read.

use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

use crate::cost::{cpu_s, peak_rss_mib, serial};
use crate::process::{Server, request};

/// `text` gzipped as tightly as flate2 can.
fn gzip(text: &[u8]) -> Vec<u8> {
    let mut encoder = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    encoder.write_all(text).unwrap();
    encoder.finish().unwrap()
}

/// A body of `head`, `item` as many times as fit under the 16 MiB body limit
/// (less a margin), and `tail`, gzipped.
fn bomb(head: &str, item: &str, tail: &str) -> Vec<u8> {
    let room = 16 * 1024 * 1024 - head.len() - tail.len() - 64;
    let mut text = String::with_capacity(room + 128);
    text.push_str(head);
    text.push_str(&item.repeat(room / item.len()));
    text.push_str(tail);
    gzip(text.as_bytes())
}

/// Every reproduction of the hostile test: the path, the gzipped body, and
/// what its answer must say.
fn bombs() -> Vec<(&'static str, &'static str, Vec<u8>, &'static str)> {
    let time = r#","time":"2023-07-05T00:00:00Z"}"#;
    vec![
        // 8.4 million records of a JSON array: 2.8 GB before.
        ("json zeros", "/v1/positions", bomb(r#"{"omm":["#, "0,", &format!("0]{time}")), "more than 20000"),
        // 5.6 million CSV rows: 1.9 GB before.
        (
            "csv rows",
            "/v1/positions",
            bomb(r#"{"omm":"OBJECT_NAME,EPOCH\n"#, "x,\\n", &format!("\"{time}")),
            "more than 20000",
        ),
        // 1.5 million empty <omm/> messages: 548 MB before.
        (
            "xml messages",
            "/v1/positions",
            bomb(r#"{"omm":"<ndm>"#, "<omm></omm>", &format!("</ndm>\"{time}")),
            "more than 20000",
        ),
        // 932 thousand empty KVN records: 357 MB before.
        (
            "kvn records",
            "/v1/positions",
            bomb(r#"{"omm":""#, "CCSDS_OMM_VERS=2\\n", &format!("\"{time}")),
            "more than 20000",
        ),
        // 5.6 million empty strings in times: 163 MB before.
        (
            "times",
            "/v1/ephemeris",
            bomb(
                r#"{"tle":"1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577","times":["#,
                r#""","#,
                r#"""]}"#,
            ),
            "more than 100000 times",
        ),
        // 1.3 million unknown keys in one OMM object, each of a length near
        // the keys it reads: 9.5 CPU-s of misspelling checks before.
        ("unknown keys", "/v1/elements", bomb(r#"{"omm":{"#, r#""ABCDEFGHIJKL":0,"#, r#""BSTAR":0}}"#), "EPOCH"),
        // Nesting deeper than any OMM.
        ("xml depth", "/v1/positions", bomb(r#"{"omm":"<ndm><omm>"#, "<a>", &format!("\"{time}")), "nested"),
    ]
}

/// One OMM object of a million distinct unknown keys, each within two edits
/// of a key the parser reads (`EPOCH` and a letter or two).
fn distinct_near_misses() -> Vec<u8> {
    let mut text = String::from(r#"{"omm":{"EPOCH":"2023-07-05T00:00:00","#);
    let mut n = 0u32;
    while text.len() < 16 * 1024 * 1024 - 64 {
        text.push_str(&format!("\"EPOCH{n:x}\":0,"));
        n += 1;
    }
    text.push_str(r#""BSTAR":0}}"#);
    gzip(text.as_bytes())
}

/// POSTs a gzipped body; the status and the whole answer.
fn post_gzip(port: u16, path: &str, body: &[u8]) -> (u16, String) {
    let mut stream = TcpStream::connect(("127.0.0.1", port)).unwrap();
    stream.set_read_timeout(Some(Duration::from_secs(120))).unwrap();
    write!(
        stream,
        "POST {path} HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Encoding: gzip\r\n\
         Content-Length: {}\r\nConnection: close\r\n\r\n",
        body.len()
    )
    .unwrap();
    let _ = stream.write_all(body);
    let mut answer = Vec::new();
    let _ = stream.read_to_end(&mut answer);
    let answer = String::from_utf8_lossy(&answer).into_owned();
    let status = answer.split(' ').nth(1).and_then(|s| s.parse().ok()).unwrap_or(0);
    (status, answer)
}

#[test]
fn small_bodies_that_inflate_to_millions_of_records_are_refused_cheaply() {
    let _serial = serial();
    for (name, path, body, says) in bombs() {
        assert!(body.len() < 64 * 1024, "{name}: {} bytes on the wire", body.len());
        // A server of its own: the peak is this bomb's. A first small
        // request puts what the runtime allocates once in the baseline.
        let server = Server::start_quiet(&[]);
        assert_eq!(request(server.port, "GET", "/healthz", "").0, 200);
        let baseline = peak_rss_mib(&server);
        let before = cpu_s(&server);
        let (status, answer) = post_gzip(server.port, path, &body);
        let used = cpu_s(&server) - before;
        assert_eq!(status, 422, "{name}: {}", &answer[..answer.len().min(800)]);
        assert!(answer.contains(says), "{name}: {answer}");
        let grown = peak_rss_mib(&server) - baseline;
        assert!(grown <= 96.0, "{name}: the peak grew by {grown:.0} MiB");
        assert!(used <= 2.0, "{name}: {used:.2} CPU-s");
    }
}

/// Distinct keys gzip to megabytes rather than kilobytes, but cost as little.
#[test]
fn a_million_distinct_unknown_keys_are_read_cheaply() {
    let _serial = serial();
    let server = Server::start_quiet(&[]);
    assert_eq!(request(server.port, "GET", "/healthz", "").0, 200);
    let baseline = peak_rss_mib(&server);
    let before = cpu_s(&server);
    let (status, answer) = post_gzip(server.port, "/v1/elements", &distinct_near_misses());
    let used = cpu_s(&server) - before;
    // EPOCH is there: its near misses are no misspelling, and the answer is
    // the first key the record lacks.
    assert_eq!(status, 422, "{answer}");
    assert!(answer.contains("NORAD_CAT_ID is required"), "{answer}");
    let grown = peak_rss_mib(&server) - baseline;
    assert!(grown <= 96.0, "the peak grew by {grown:.0} MiB");
    assert!(used <= 2.0, "{used:.2} CPU-s");
}

#[test]
fn sixty_four_bombs_at_once_leave_the_process_alive_and_under_its_memory_limit() {
    const LIMIT_MIB: f64 = 512.0;
    let _serial = serial();
    let server = Server::start_quiet(&[]);
    let port = server.port;
    let bodies: Vec<(&str, Vec<u8>)> = bombs().into_iter().map(|(_, path, body, _)| (path, body)).collect();
    let clients: Vec<_> = (0..64)
        .map(|k| {
            let (path, body) = bodies[k % bodies.len()].clone();
            std::thread::spawn(move || post_gzip(port, path, &body).0)
        })
        .collect();
    let statuses: Vec<u16> = clients.into_iter().map(|c| c.join().unwrap()).collect();
    // Refused (422), or shed while the body budget is spent (503).
    assert!(statuses.iter().all(|s| [422, 503].contains(s)), "{statuses:?}");
    assert!(statuses.contains(&422), "{statuses:?}");
    assert_eq!(request(port, "GET", "/healthz", "").0, 200, "the process is alive");
    let peak = peak_rss_mib(&server);
    assert!(peak < LIMIT_MIB, "peak RSS {peak:.0} MiB");
}

#[test]
fn bombs_whose_clients_leave_stop_with_them() {
    let server = Server::start_quiet(&[]);
    let (_, path, body, _) = bombs().swap_remove(0);
    let before = cpu_s(&server);
    let streams: Vec<TcpStream> = (0..6)
        .map(|_| {
            let mut stream = TcpStream::connect(("127.0.0.1", server.port)).unwrap();
            write!(
                stream,
                "POST {path} HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Encoding: gzip\r\n\
                 Content-Length: {}\r\n\r\n",
                body.len()
            )
            .unwrap();
            stream.write_all(&body).unwrap();
            stream
        })
        .collect();
    std::thread::sleep(Duration::from_millis(300));
    drop(streams);
    std::thread::sleep(Duration::from_secs(3));
    let used = cpu_s(&server) - before;
    assert!(used <= 3.0, "{used:.2} CPU-s for six abandoned bombs");
    assert_eq!(request(server.port, "GET", "/healthz", "").0, 200);
}

/// Opens `count` connections that each declare a 16 MiB body, send `{` and
/// then a byte a second.
fn tricklers(port: u16, count: usize) -> Vec<std::thread::JoinHandle<(u16, Duration)>> {
    (0..count)
        .map(|_| {
            std::thread::spawn(move || {
                let mut stream = TcpStream::connect(("127.0.0.1", port)).unwrap();
                stream.set_read_timeout(Some(Duration::from_millis(500))).unwrap();
                let started = Instant::now();
                write!(
                    stream,
                    "POST /v1/positions HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n\
                     Content-Length: 16777000\r\n\r\n{{"
                )
                .unwrap();
                let mut answer = Vec::new();
                let mut buffer = [0u8; 4096];
                while started.elapsed() < Duration::from_secs(15) {
                    match stream.read(&mut buffer) {
                        Ok(0) => break,
                        Ok(n) => answer.extend_from_slice(&buffer[..n]),
                        Err(_) => {
                            if stream.write_all(b" ").is_err() {
                                break;
                            }
                        }
                    }
                }
                let text = String::from_utf8_lossy(&answer);
                let status = text.split(' ').nth(1).and_then(|s| s.parse().ok()).unwrap_or(0);
                (status, started.elapsed())
            })
        })
        .collect()
}

#[test]
fn bodies_that_trickle_in_are_cut_and_leave_small_posts_answered() {
    let server = Server::start_quiet(&[]);
    let iss = "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
               2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";
    let small = serde_json::json!({"tle": iss}).to_string();
    for count in [4, 40] {
        let slow = tricklers(server.port, count);
        // Every small POST meanwhile is answered: the tricklers hold no
        // body memory beyond the byte or two they sent.
        let started = Instant::now();
        while started.elapsed() < Duration::from_millis(2_500) {
            assert_eq!(request(server.port, "POST", "/v1/elements", &small).0, 200, "beside {count} tricklers");
            std::thread::sleep(Duration::from_millis(100));
        }
        for trickler in slow {
            let (status, took) = trickler.join().unwrap();
            assert_eq!(status, 408, "{count} tricklers");
            // Cut once the first second is over and the rate is not met.
            assert!(took < Duration::from_secs(4), "{took:?}");
        }
    }
}

#[test]
fn probes_on_the_admin_port_answer_while_the_public_port_is_flooded() {
    let admin = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let server = Server::start_quiet(&["--max-connections", "16", "--admin-bind", &format!("127.0.0.1:{admin}")]);
    // Every regular connection and every one kept for /healthz holds a
    // half-sent head.
    let flood: Vec<TcpStream> = (0..40)
        .map(|_| {
            let mut stream = TcpStream::connect(("127.0.0.1", server.port)).unwrap();
            let _ = stream.write_all(b"GET /healthz HTTP/1.1\r\nHost: x\r\n");
            stream
        })
        .collect();
    std::thread::sleep(Duration::from_millis(300));
    let answered = (0..70).filter(|_| request(admin, "GET", "/healthz", "").0 == 200).count();
    assert_eq!(answered, 70, "probes answered on the admin port");
    let (status, length) = request(admin, "GET", "/metrics", "");
    assert_eq!(status, 200, "{length} bytes of metrics");
    assert_eq!(request(admin, "POST", "/v1/elements", "{}").0, 404, "the admin port serves nothing else");
    drop(flood);
}

#[test]
fn an_answer_given_before_the_body_is_read_closes_the_connection() {
    let server = Server::start_quiet(&[]);
    for (head, status) in [
        ("POST /v1/nowhere HTTP/1.1", 404),
        ("PUT /v1/elements HTTP/1.1", 405),
        ("POST /v1/elements HTTP/1.1\r\nContent-Type: text/plain", 415),
    ] {
        let mut stream = TcpStream::connect(("127.0.0.1", server.port)).unwrap();
        stream.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
        // Small enough to be in the socket's buffers, so that the answer is
        // read before the close resets the connection.
        let body = "x".repeat(4_000);
        write!(stream, "{head}\r\nHost: x\r\nContent-Length: {}\r\n\r\n", body.len()).unwrap();
        let mut answer = [0u8; 2048];
        let n = stream.read(&mut answer).unwrap();
        let answer = String::from_utf8_lossy(&answer[..n]).to_ascii_lowercase();
        assert!(answer.starts_with(&format!("http/1.1 {status}")), "{answer}");
        assert!(answer.contains("connection: close"), "{head}: {answer}");
    }
}
