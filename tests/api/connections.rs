//! Connections as a hostile client sees them: the real binary over raw sockets,
//! with short timeouts set by flags so that every wait here is a few seconds.

use std::io::{ErrorKind, Read, Write};
use std::net::TcpStream;
use std::process::Command;
use std::time::{Duration, Instant};

use crate::process::Server;

const BINARY: &str = env!("CARGO_BIN_EXE_satrack");

/// How long any read here waits before the test fails instead of hanging.
const PATIENCE: Duration = Duration::from_secs(10);

impl Server {
    fn connect(&self) -> TcpStream {
        let stream = TcpStream::connect(("127.0.0.1", self.port)).unwrap();
        stream.set_read_timeout(Some(PATIENCE)).unwrap();
        stream.set_nodelay(true).unwrap();
        stream
    }

    /// Sends `raw` on a new connection and reads until the server closes it.
    fn exchange(&self, raw: &[u8]) -> Answer {
        let mut stream = self.connect();
        stream.write_all(raw).unwrap();
        read_to_close(&mut stream)
    }

    fn metrics(&self) -> String {
        let answer = self.exchange(b"GET /metrics HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
        assert_eq!(answer.status, 200);
        String::from_utf8(answer.body).unwrap()
    }

    /// Sends SIGTERM and returns how long the process took to exit, and whether
    /// it exited 0.
    fn terminate(mut self) -> (Duration, bool) {
        let pid = self.child.id().to_string();
        assert!(Command::new("kill").args(["-TERM", &pid]).status().unwrap().success());
        let start = Instant::now();
        while start.elapsed() < Duration::from_secs(15) {
            if let Some(status) = self.child.try_wait().unwrap() {
                return (start.elapsed(), status.success());
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        panic!("still running 15 s after SIGTERM");
    }
}

/// A response read off a socket.
#[derive(Debug)]
struct Answer {
    /// Everything received, for the messages.
    raw: String,
    status: u16,
    content_type: String,
    body: Vec<u8>,
    /// Time from the call to the end of the connection.
    took: Duration,
}

impl Answer {
    fn problem(&self, status: u16) -> serde_json::Value {
        assert_eq!(self.status, status, "{}", self.raw);
        assert_eq!(self.content_type, "application/problem+json", "{}", self.raw);
        let problem: serde_json::Value =
            serde_json::from_slice(&self.body).unwrap_or_else(|e| panic!("{e}: {}", self.raw));
        assert_eq!(problem["status"], status);
        assert!(problem["title"].is_string() && problem["detail"].is_string() && problem["type"].is_string());
        problem
    }
}

/// Reads until the server closes the connection (a reset after the answer
/// counts as a close); fails past [`PATIENCE`].
fn read_to_close(stream: &mut TcpStream) -> Answer {
    let start = Instant::now();
    let mut received = Vec::new();
    let mut chunk = [0u8; 65536];
    loop {
        match stream.read(&mut chunk) {
            Ok(0) => break,
            Ok(n) => received.extend_from_slice(&chunk[..n]),
            Err(e) if e.kind() == ErrorKind::ConnectionReset => break,
            Err(e) => panic!("no close within {PATIENCE:?} ({e}); got {:?}", String::from_utf8_lossy(&received)),
        }
    }
    parse(&received, start.elapsed())
}

fn parse(received: &[u8], took: Duration) -> Answer {
    let raw = String::from_utf8_lossy(received).into_owned();
    let status = raw.split(' ').nth(1).and_then(|s| s.parse().ok()).unwrap_or(0);
    let head_end = raw.find("\r\n\r\n").map_or(received.len(), |i| i + 4);
    let content_type = raw[..head_end]
        .lines()
        .find_map(|line| line.to_ascii_lowercase().strip_prefix("content-type: ").map(str::to_owned))
        .unwrap_or_default();
    Answer { status, content_type, body: received[head_end..].to_vec(), took, raw }
}

/// Reads one whole response with a Content-Length off a connection kept open.
fn read_response(stream: &mut TcpStream) -> Answer {
    let start = Instant::now();
    let mut received = Vec::new();
    let mut byte = [0u8; 1];
    while !received.ends_with(b"\r\n\r\n") {
        assert_eq!(stream.read(&mut byte).unwrap(), 1, "closed before the head ended");
        received.push(byte[0]);
    }
    let head = String::from_utf8_lossy(&received).to_ascii_lowercase();
    let length: usize =
        head.lines().find_map(|l| l.strip_prefix("content-length: ")?.trim().parse().ok()).expect("content-length");
    let mut body = vec![0u8; length];
    stream.read_exact(&mut body).unwrap();
    received.extend_from_slice(&body);
    parse(&received, start.elapsed())
}

/// Waits for the server to close `stream`, and returns how long that took.
fn time_to_close(stream: &mut TcpStream) -> Duration {
    read_to_close(stream).took
}

const ELEMENTS: &str = "{\"tle\": \"1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577\"}";

/// 100,000 ephemeris samples: seconds of work and a response of tens of MB.
fn big_ephemeris() -> String {
    serde_json::json!({
        "tle": "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577",
        "start": "2023-07-05T00:00:00Z", "stop": "2023-07-06T03:46:39Z", "step_s": 1,
        "observer": {"lat_deg": -30.0346, "lon_deg": -51.2177}, "frequency_hz": 437.025e6,
    })
    .to_string()
}

/// A POST on a connection that closes after it.
fn post(path: &str, body: &str) -> Vec<u8> {
    format!(
        "POST {path} HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    )
    .into_bytes()
}

#[test]
fn a_half_sent_head_gets_408_and_is_closed_after_the_header_timeout() {
    let server = Server::start_quiet(&["--header-read-timeout-s", "1", "--idle-timeout-s", "30"]);
    let answer = server.exchange(b"POST /v1/elements HTTP/1.1\r\nHost: x\r\nContent-Ty");
    answer.problem(408);
    assert!(answer.took >= Duration::from_millis(900) && answer.took < Duration::from_secs(4), "{:?}", answer.took);
    // Nothing sent at all counts the same.
    let mut silent = server.connect();
    let took = time_to_close(&mut silent);
    assert!(took >= Duration::from_millis(900) && took < Duration::from_secs(4), "{took:?}");
}

#[test]
fn an_idle_keep_alive_connection_is_closed_after_the_idle_timeout() {
    let server = Server::start_quiet(&["--header-read-timeout-s", "30", "--idle-timeout-s", "1"]);
    let mut stream = server.connect();
    for _ in 0..2 {
        stream.write_all(b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n").unwrap();
        assert_eq!(read_response(&mut stream).status, 200);
    }
    let took = time_to_close(&mut stream);
    assert!(took >= Duration::from_millis(900) && took < Duration::from_secs(4), "{took:?}");
}

#[test]
fn a_body_that_trickles_in_gets_408_after_the_body_timeout() {
    let server = Server::start_quiet(&["--body-read-timeout-s", "1"]);
    let mut stream = server.connect();
    let head = format!(
        "POST /v1/elements HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n",
        ELEMENTS.len()
    );
    stream.write_all(head.as_bytes()).unwrap();
    let start = Instant::now();
    let writer = stream.try_clone().unwrap();
    let trickle = std::thread::spawn(move || {
        let mut writer = writer;
        // One byte every 100 ms: the whole body would take 15 s.
        for byte in ELEMENTS.bytes() {
            if writer.write_all(&[byte]).is_err() {
                break;
            }
            std::thread::sleep(Duration::from_millis(100));
        }
    });
    let answer = read_response(&mut stream);
    answer.problem(408);
    let took = start.elapsed();
    assert!(took >= Duration::from_millis(900) && took < Duration::from_secs(4), "{took:?}");
    drop(stream);
    trickle.join().unwrap();
}

#[test]
fn a_declared_oversize_body_gets_413_at_once_and_never_100_continue() {
    let server = Server::start_quiet(&["--max-body-bytes", "4096"]);
    for expect in ["", "Expect: 100-continue\r\n"] {
        let mut stream = server.connect();
        let head = format!(
            "POST /v1/elements HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 4097\r\n{expect}\r\n"
        );
        stream.write_all(head.as_bytes()).unwrap();
        let answer = read_response(&mut stream);
        answer.problem(413);
        assert!(!answer.raw.contains("100 Continue"), "{}", answer.raw);
        assert!(answer.took < Duration::from_secs(1), "{:?}", answer.took);
    }
    // At the limit it is read and served.
    let body = format!("{ELEMENTS:<4096}");
    let answer = server.exchange(&post("/v1/elements", &body));
    assert_eq!(answer.status, 200, "{}", answer.raw);
}

#[test]
fn past_the_connection_limit_new_connections_get_503_and_healthz_answers_again_when_they_drop() {
    let server = Server::start_quiet(&["--max-connections", "4", "--header-read-timeout-s", "30"]);
    // The server counts a connection once it has accepted it, a moment after
    // the client's connect returns (longer on a loaded machine): each step
    // asks again until the answer is the one the held connections make.
    let settle = || std::thread::sleep(Duration::from_millis(300));
    let until = |exchange: &dyn Fn() -> Answer, status: u16| {
        let deadline = Instant::now() + Duration::from_secs(10);
        loop {
            let answer = exchange();
            if answer.status == status || Instant::now() > deadline {
                return answer;
            }
            std::thread::sleep(Duration::from_millis(100));
        }
    };
    settle();
    let mut held: Vec<TcpStream> = (0..4).map(|_| server.connect()).collect();
    // The reserve: one GET /healthz per connection, nothing else.
    let health = b"GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n";
    let problem = until(&|| server.exchange(&post("/v1/elements", ELEMENTS)), 503).problem(503);
    assert!(problem["detail"].as_str().unwrap().contains("connections"), "{problem}");
    assert_eq!(server.exchange(health).status, 200);
    // Past the reserve too: refused at once, without reading the request.
    held.extend((0..satrack::api::http::serve::HEALTH_RESERVE).map(|_| server.connect()));
    let refused = until(&|| server.exchange(health), 503);
    refused.problem(503);
    assert!(refused.took < Duration::from_secs(2), "{:?}", refused.took);
    assert!(refused.raw.to_ascii_lowercase().contains("retry-after: 1"), "{}", refused.raw);
    drop(held);
    let deadline = Instant::now() + Duration::from_secs(5);
    loop {
        let answer = server.exchange(&post("/v1/elements", ELEMENTS));
        if answer.status == 200 {
            break;
        }
        assert!(Instant::now() < deadline, "still refused after the connections closed: {}", answer.raw);
        std::thread::sleep(Duration::from_millis(50));
    }
    assert_eq!(server.exchange(health).status, 200);
}

#[test]
fn requests_hyper_rejects_by_itself_get_problem_documents() {
    let server = Server::start_quiet(&[]);
    for (raw, status) in [
        (b"GE T /healthz HTTP/1.1\r\nHost: x\r\n\r\n".to_vec(), 400),
        (b"GET /healthz HTTP/1.1\r\nHost: x\r\nno colon here\r\n\r\n".to_vec(), 400),
        (b"GET /healthz HTTP/1.1\r\nHost: x\r\nContent-Length: 1\r\nContent-Length: 2\r\n\r\nab".to_vec(), 400),
        (b"GET /healthz HTTP/9.9\r\nHost: x\r\n\r\n".to_vec(), 400),
        ([&b"GET /healthz HTTP/1.1\r\nHost: x\r\nX-Big: "[..], &[b'a'; 40_000], b"\r\n\r\n"].concat(), 431),
        ([&b"GET /healthz HTTP/1.1\r\nHost: x\r\n"[..], &b"X-A: a\r\n".repeat(200), b"\r\n"].concat(), 431),
        ([&b"GET /"[..], &[b'a'; 9_000], b" HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n"].concat(), 414),
    ] {
        let answer = server.exchange(&raw);
        answer.problem(status);
    }
}

#[test]
fn sigterm_with_an_idle_connection_exits_0_at_once() {
    let server = Server::start_quiet(&["--drain-timeout-s", "5", "--idle-timeout-s", "60"]);
    let mut idle = server.connect();
    idle.write_all(b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n").unwrap();
    assert_eq!(read_response(&mut idle).status, 200);
    let mut silent = server.connect();
    std::thread::sleep(Duration::from_millis(200));
    let (took, success) = server.terminate();
    assert!(success);
    assert!(took < Duration::from_secs(3), "{took:?}: idle connections are closed at once, not drained");
    assert!(time_to_close(&mut idle) < Duration::from_secs(1));
    assert!(time_to_close(&mut silent) < Duration::from_secs(1));
}

/// Asks for the 90 kB OpenAPI document `count` times on one connection, all at
/// once, and reads only the start of the first answer: the server then has
/// megabytes it cannot send.
fn stall_with_unread_responses(server: &Server, count: usize) -> TcpStream {
    let mut stream = server.connect();
    stream.write_all(&b"GET /openapi.json HTTP/1.1\r\nHost: x\r\n\r\n".repeat(count)).unwrap();
    let mut first = [0u8; 12];
    stream.read_exact(&mut first).unwrap();
    assert_eq!(&first, b"HTTP/1.1 200");
    stream
}

#[test]
fn sigterm_with_an_unread_large_response_exits_0_by_the_drain_deadline() {
    let server = Server::start_quiet(&["--drain-timeout-s", "2", "--write-timeout-s", "60"]);
    let _stalled = stall_with_unread_responses(&server, 400);
    std::thread::sleep(Duration::from_millis(500));
    let (took, success) = server.terminate();
    assert!(success);
    assert!(took >= Duration::from_millis(1900) && took < Duration::from_secs(5), "{took:?}");
}

#[test]
fn responses_the_client_does_not_read_are_dropped_after_the_write_timeout() {
    let server = Server::start_quiet(&["--write-timeout-s", "1"]);
    let mut stream = stall_with_unread_responses(&server, 400);
    // Long enough for the server's writes to stall past their timeout.
    std::thread::sleep(Duration::from_secs(3));
    let answer = read_to_close(&mut stream);
    let sent = answer.raw.matches("HTTP/1.1 200").count() + 1;
    assert!(sent < 200, "{sent} of 400 responses were sent");
}

#[test]
fn junk_methods_do_not_grow_metrics_and_disconnects_leave_the_gauge_and_are_counted() {
    let server = Server::start_quiet(&[]);
    let mut stream = server.connect();
    for i in 0..2_000 {
        stream.write_all(format!("JUNK{i} /healthz HTTP/1.1\r\nHost: x\r\n\r\n").as_bytes()).unwrap();
        assert_eq!(read_response(&mut stream).status, 405);
    }
    let text = server.metrics();
    assert!(text.len() < 32_000, "/metrics is {} bytes", text.len());
    assert!(!text.contains("JUNK"));
    assert!(text.contains(r#"method="other""#), "{text}");
    // Clients that leave while their request is computed: each leaves once
    // the server counts its request in flight (besides /metrics itself), so
    // a loaded machine cannot have it leave before the request was read. And
    // each comes once the last one has left the gauge and been counted, so
    // that what comes in flight is its own request, not the last one still
    // being cancelled.
    let in_flight = |text: &str| {
        text.lines()
            .find_map(|l| l.strip_prefix("satrack_http_requests_in_flight ")?.parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    let disconnected = |text: &str| -> f64 {
        text.lines()
            .filter(|l| l.starts_with("satrack_http_requests_total{") && l.contains(r#"status="disconnected""#))
            .filter(|l| l.contains(r#"route="/v1/ephemeris""#))
            .filter_map(|l| l.rsplit(' ').next()?.parse::<f64>().ok())
            .sum()
    };
    let wait_for = |what: &str, done: &dyn Fn(&str) -> bool| {
        let deadline = Instant::now() + Duration::from_secs(20);
        loop {
            let text = server.metrics();
            if done(&text) {
                break;
            }
            assert!(Instant::now() < deadline, "{what}:\n{text}");
            std::thread::sleep(Duration::from_millis(5));
        }
    };
    for left in 0..3 {
        // The /metrics request counts itself.
        wait_for("in flight and disconnected not settled", &|text| {
            in_flight(text) == 1.0 && disconnected(text) == f64::from(left)
        });
        let mut leaving = server.connect();
        leaving.write_all(&post("/v1/ephemeris", &big_ephemeris())).unwrap();
        wait_for("the ephemeris request never came in flight", &|text| in_flight(text) >= 2.0);
        drop(leaving);
    }
    wait_for("in flight and disconnected not settled", &|text| in_flight(text) == 1.0 && disconnected(text) == 3.0);
}

#[test]
fn help_lists_the_connection_flags_with_their_environment_variables() {
    let output = Command::new(BINARY).arg("--help").output().unwrap();
    let help = String::from_utf8(output.stdout).unwrap();
    for name in [
        "header-read-timeout-s",
        "body-read-timeout-s",
        "idle-timeout-s",
        "write-timeout-s",
        "max-connections",
        "drain-timeout-s",
    ] {
        let env = format!("SATRACK_{}", name.to_uppercase().replace('-', "_"));
        assert!(help.contains(&format!("--{name}")) && help.contains(&env), "--{name} / {env} missing from --help");
    }
}

#[test]
fn a_body_that_trickles_in_holds_no_compute_slot() {
    // One compute slot: were the trickling body holding it, the next request
    // would be shed with 503.
    let server = Server::start_quiet(&["--body-read-timeout-s", "5", "--concurrency-limit", "1"]);
    let mut stream = server.connect();
    let head = format!(
        "POST /v1/elements HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n{}",
        ELEMENTS.len(),
        &ELEMENTS[..10]
    );
    stream.write_all(head.as_bytes()).unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let request = format!(
        "POST /v1/elements HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{ELEMENTS}",
        ELEMENTS.len()
    );
    assert_eq!(server.exchange(request.as_bytes()).status, 200);
    drop(stream);
}
