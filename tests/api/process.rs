//! The real binary: flags, logs, the health check, and draining on SIGTERM.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const BINARY: &str = env!("CARGO_BIN_EXE_satrack");

pub fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

/// Whether process `pid` holds a socket listening on TCP `port`: one of its
/// file descriptors is the socket whose inode /proc/net/tcp lists in state
/// LISTEN (0A) at that local port.
fn listens(pid: u32, port: u16) -> bool {
    let Ok(table) = std::fs::read_to_string("/proc/net/tcp") else { return false };
    let inodes: Vec<&str> = table
        .lines()
        .skip(1)
        .filter_map(|line| {
            let fields: Vec<&str> = line.split_whitespace().collect();
            let local_port = fields.get(1)?.rsplit(':').next()?;
            (u16::from_str_radix(local_port, 16).ok()? == port && *fields.get(3)? == "0A")
                .then(|| fields.get(9).copied())?
        })
        .collect();
    let Ok(fds) = std::fs::read_dir(format!("/proc/{pid}/fd")) else { return false };
    fds.flatten().filter_map(|fd| std::fs::read_link(fd.path()).ok()).any(|target| {
        let target = target.to_string_lossy();
        target.strip_prefix("socket:[").and_then(|t| t.strip_suffix(']')).is_some_and(|inode| inodes.contains(&inode))
    })
}

pub struct Server {
    pub child: Child,
    pub port: u16,
}

impl Server {
    /// The binary with `extra` flags, its output kept for the tests that read it.
    pub fn start(extra: &[&str]) -> Self {
        Self::launch(extra, Stdio::piped)
    }

    /// The binary with `extra` flags, its output dropped (for tests that make it
    /// log more than a pipe holds).
    pub fn start_quiet(extra: &[&str]) -> Self {
        Self::launch(extra, Stdio::null)
    }

    /// The binary on `port`, its output dropped.
    pub fn start_on(port: u16) -> Self {
        Self::launch_on(port, &[], Stdio::null).unwrap_or_else(|| panic!("the server could not bind port {port}"))
    }

    /// On a free port: another test may take the port between its choice and
    /// the server's bind, so a server that exits at start is tried again on
    /// another.
    fn launch(extra: &[&str], output: fn() -> Stdio) -> Self {
        (0..5)
            .find_map(|_| Self::launch_on(free_port(), extra, output))
            .expect("the server did not start on any of five free ports")
    }

    /// The binary on `port`, once it listens there itself (not merely once
    /// something answers on the port); `None` when it exited first.
    fn launch_on(port: u16, extra: &[&str], output: fn() -> Stdio) -> Option<Self> {
        let child = Command::new(BINARY)
            .args(["--bind", &format!("127.0.0.1:{port}")])
            .args(extra)
            .env_remove("RUST_LOG")
            .stdout(output())
            .stderr(output())
            .spawn()
            .unwrap();
        let mut server = Self { child, port };
        let deadline = Instant::now() + Duration::from_secs(20);
        loop {
            if server.child.try_wait().unwrap().is_some() {
                return None;
            }
            if listens(server.child.id(), port) && TcpStream::connect(("127.0.0.1", port)).is_ok() {
                return Some(server);
            }
            assert!(Instant::now() < deadline, "the server did not start");
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    fn signal(&self, name: &str) {
        let status = Command::new("kill").args([&format!("-{name}"), &self.child.id().to_string()]).status().unwrap();
        assert!(status.success());
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// A raw HTTP/1.1 request; returns the status code and the body length.
pub fn request(port: u16, method: &str, path: &str, body: &str) -> (u16, usize) {
    let mut stream = TcpStream::connect(("127.0.0.1", port)).unwrap();
    stream.set_read_timeout(Some(Duration::from_secs(120))).unwrap();
    write!(
        stream,
        "{method} {path} HTTP/1.1\r\nHost: localhost\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    )
    .unwrap();
    let mut response = Vec::new();
    stream.read_to_end(&mut response).unwrap();
    let text = String::from_utf8_lossy(&response);
    let status = text.split(' ').nth(1).and_then(|s| s.parse().ok()).unwrap_or(0);
    let body_start = text.find("\r\n\r\n").map_or(response.len(), |i| i + 4);
    (status, response.len() - body_start)
}

/// The server's /metrics text.
pub(crate) fn metrics(port: u16) -> String {
    let mut stream = TcpStream::connect(("127.0.0.1", port)).unwrap();
    write!(stream, "GET /metrics HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n").unwrap();
    let mut response = String::new();
    stream.read_to_string(&mut response).unwrap();
    response
}

#[test]
fn sigterm_lets_in_flight_requests_finish_then_exits_0() {
    let server = Server::start(&[]);
    let port = server.port;
    // 100,000 ephemeris samples: long enough to be in flight when the signal comes.
    let body = serde_json::json!({
        "tle": "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577",
        "start": "2023-07-05T00:00:00Z", "stop": "2023-07-06T03:46:39Z", "step_s": 1,
    })
    .to_string();
    let in_flight = std::thread::spawn(move || request(port, "POST", "/v1/ephemeris", &body));
    // Signal only once the server is working on it (the metrics request counts itself).
    let deadline = Instant::now() + Duration::from_secs(20);
    while !metrics(port).lines().any(|l| l.starts_with("satrack_http_requests_in_flight ") && !l.ends_with(" 1")) {
        assert!(Instant::now() < deadline, "the request never started");
        std::thread::sleep(Duration::from_millis(5));
    }
    server.signal("TERM");
    let (status, length) = in_flight.join().unwrap();
    assert_eq!(status, 200, "the in-flight request completes");
    assert!(length > 10_000_000, "with its whole body ({length} bytes)");
    let mut server = server;
    let exit = server.child.wait().unwrap();
    assert!(exit.success(), "exit status {exit}");
    // And it no longer listens.
    assert!(TcpStream::connect(("127.0.0.1", port)).is_err());
}

#[test]
fn healthcheck_subcommand() {
    let server = Server::start(&[]);
    let ok =
        Command::new(BINARY).args(["--bind", &format!("0.0.0.0:{}", server.port), "healthcheck"]).status().unwrap();
    assert!(ok.success());
    let down =
        Command::new(BINARY).args(["--bind", &format!("127.0.0.1:{}", free_port()), "healthcheck"]).output().unwrap();
    assert!(!down.status.success());
    assert!(String::from_utf8_lossy(&down.stderr).contains("unhealthy"));
}

#[test]
fn json_logs_with_the_flag() {
    let mut server = Server::start(&["--log-format", "json"]);
    let (status, _) = request(server.port, "GET", "/healthz", "");
    assert_eq!(status, 200);
    server.signal("TERM");
    let mut stdout = String::new();
    server.child.stdout.take().unwrap().read_to_string(&mut stdout).unwrap();
    let lines: Vec<&str> = stdout.lines().filter(|l| !l.trim().is_empty()).collect();
    assert!(lines.len() >= 2, "{stdout}");
    for line in lines {
        let value: serde_json::Value = serde_json::from_str(line).unwrap_or_else(|e| panic!("not JSON ({e}): {line}"));
        assert!(value["level"].is_string() && value["timestamp"].is_string(), "{line}");
    }
}

#[test]
fn help_lists_every_flag_with_its_environment_variable() {
    let output = Command::new(BINARY).arg("--help").output().unwrap();
    assert!(output.status.success());
    let help = String::from_utf8(output.stdout).unwrap();
    for (flag, env) in [
        ("--bind", "SATRACK_BIND"),
        ("--log-format", "SATRACK_LOG_FORMAT"),
        ("--max-body-bytes", "SATRACK_MAX_BODY_BYTES"),
        ("--max-samples", "SATRACK_MAX_SAMPLES"),
        ("--max-catalog-sets", "SATRACK_MAX_CATALOG_SETS"),
        ("--max-pass-days", "SATRACK_MAX_PASS_DAYS"),
        ("--max-catalog-pass-days", "SATRACK_MAX_CATALOG_PASS_DAYS"),
        ("--max-work", "SATRACK_MAX_WORK"),
        ("--memory-budget-mib", "SATRACK_MEMORY_BUDGET_MIB"),
        ("--catalog-threads", "SATRACK_CATALOG_THREADS"),
        ("--catalog-concurrency", "SATRACK_CATALOG_CONCURRENCY"),
        ("--body-memory-mib", "SATRACK_BODY_MEMORY_MIB"),
        ("--max-days-from-epoch", "SATRACK_MAX_DAYS_FROM_EPOCH"),
        ("--concurrency-limit", "SATRACK_CONCURRENCY_LIMIT"),
        ("--request-timeout-s", "SATRACK_REQUEST_TIMEOUT_S"),
        ("--cors-origins", "SATRACK_CORS_ORIGINS"),
    ] {
        assert!(help.contains(flag) && help.contains(env), "{flag} / {env} missing from --help");
    }
}

#[test]
fn bad_configuration_is_refused_at_start_with_a_clear_message() {
    for (args, says) in [
        (vec!["--cors-origins", "*,https://a.example"], "cannot be combined"),
        (vec!["--cors-origins", "maps.example.org"], "is not an origin"),
        (vec!["--max-samples", "0"], "max-samples"),
        (vec!["--bind", "nowhere"], "bind"),
        (vec!["--max-body-bytes", "33554432", "--body-memory-mib", "16"], "could never be admitted"),
    ] {
        let output = Command::new(BINARY).args(&args).output().unwrap();
        assert!(!output.status.success(), "{args:?}");
        let text = format!("{}{}", String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr));
        assert!(text.contains(says), "{args:?}: {text}");
    }
}

#[test]
fn the_log_names_the_address() {
    let mut server = Server::start(&[]);
    server.signal("TERM");
    let stdout = BufReader::new(server.child.stdout.take().unwrap());
    let first = stdout.lines().next().unwrap().unwrap();
    assert!(first.contains(&format!("127.0.0.1:{}", server.port)), "{first}");
}
