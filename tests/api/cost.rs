//! What one request may cost, tried from outside over a socket against the real
//! binary: CPU seconds, work left running after a timeout or a disconnect, peak
//! memory at the concurrency limit, and work refused before it starts.

use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

use serde_json::json;

use crate::process::{Server, metrics, request};

const MERIDIAN_7: &str = "1 40296U 14069A   23185.47041009 -.00000155  00000+0  00000+0 0  9995\n\
                          2 40296  63.6127 339.5984 7126346 273.6989  14.7283  2.00604662 63585\n";
const ISS: &str = "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
                   2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577\n";

/// Tests that need their server to get CPU time within a span of wall time
/// (work seen running, a latency, a timeout), or that load a server
/// heavily, run one at a time, so that they do not measure each other's
/// load. Tests that bound only what their own server spends once its
/// clients have left, which another test's load can only lower, or the
/// CPU time of a fixed piece of work, with a margin of three times or more,
/// or whose wall-clock bound is loose (the tricklers' cut), run beside them.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

pub(crate) fn serial() -> std::sync::MutexGuard<'static, ()> {
    ONE_AT_A_TIME.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// CPU seconds the process has used (user + system).
pub(crate) fn cpu_s(server: &Server) -> f64 {
    let stat = std::fs::read_to_string(format!("/proc/{}/stat", server.child.id())).unwrap();
    // The fields after the command name, which is in parentheses.
    let fields: Vec<&str> = stat[stat.rfind(')').unwrap() + 2..].split(' ').collect();
    let ticks: f64 = fields[11].parse::<f64>().unwrap() + fields[12].parse::<f64>().unwrap();
    ticks / 100.0
}

/// The process's peak resident memory, MiB.
pub(crate) fn peak_rss_mib(server: &Server) -> f64 {
    let status = std::fs::read_to_string(format!("/proc/{}/status", server.child.id())).unwrap();
    let line = status.lines().find(|l| l.starts_with("VmHWM:")).unwrap();
    line.split_whitespace().nth(1).unwrap().parse::<f64>().unwrap() / 1024.0
}

/// CPU seconds the process uses over the next `seconds` of wall time.
fn cpu_over(server: &Server, seconds: f64) -> f64 {
    let before = cpu_s(server);
    std::thread::sleep(Duration::from_secs_f64(seconds));
    cpu_s(server) - before
}

/// POSTs `body` and returns the whole response, head and body, as text.
fn post_whole(port: u16, path: &str, body: &str) -> String {
    let mut stream = TcpStream::connect(("127.0.0.1", port)).unwrap();
    write!(
        stream,
        "POST {path} HTTP/1.1\r\nHost: localhost\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    )
    .unwrap();
    let mut response = String::new();
    stream.read_to_string(&mut response).unwrap();
    response
}

fn year_from_epoch(years: f64) -> String {
    // MERIDIAN 7's epoch is 2023-07-04T11:17:23Z (day 185.47041009).
    let epoch = satrack::time::Instant::parse_rfc3339("2023-07-04T11:17:23.432776Z").unwrap();
    epoch.checked_add_seconds(years * 365.0 * 86_400.0).unwrap().to_string()
}

#[test]
fn times_alternating_about_the_epoch_cost_two_integrator_walks_not_one_each() {
    let server = Server::start_quiet(&[]);
    // Before, every sample restarted the resonance integrator from the epoch:
    // 20,000 × 7,200 steps, 24 CPU-s in a release build.
    let times: Vec<String> = (0..20_000).map(|k| year_from_epoch(if k % 2 == 0 { -9.8 } else { 9.8 })).collect();
    let body = json!({"tle": MERIDIAN_7, "times": times}).to_string();
    let before = cpu_s(&server);
    let (status, length) = request(server.port, "POST", "/v1/ephemeris", &body);
    let used = cpu_s(&server) - before;
    assert_eq!(status, 200);
    assert!(length > 20_000 * 300, "{length} bytes");
    assert!(used < 5.0, "{used} CPU-s for one request");
}

#[test]
fn work_far_from_the_epoch_is_refused_before_it_starts() {
    let server = Server::start_quiet(&[]);
    let observer = json!({"lat_deg": -30.0346, "lon_deg": -51.2177});
    for (path, body) in [
        // 16,290 copies of a Molniya ten years on: 78 CPU-s before, accepted.
        (
            "/v1/catalog-passes",
            json!({"tle": MERIDIAN_7.repeat(16_290), "observer": observer, "start": year_from_epoch(9.9)}),
        ),
        // 20,000 positions ten years on: 7,200 integrator steps each.
        ("/v1/positions", json!({"tle": MERIDIAN_7.repeat(20_000), "time": year_from_epoch(9.9)})),
    ] {
        let before = cpu_s(&server);
        let response = post_whole(server.port, path, &body.to_string());
        let used = cpu_s(&server) - before;
        assert!(response.starts_with("HTTP/1.1 422"), "{path}: {}", &response[..response.len().min(600)]);
        assert!(response.contains("propagations of work") && response.contains("the limit is 50000000"), "{response}");
        assert!(used < 2.0, "{path}: {used} CPU-s to refuse");
    }
}

/// The whole catalog's passes for a day over one or two stations: seconds of
/// work (two stations are past the default work limit; [`HEAVY_WORK`] admits
/// them, and two requests of one station fit the default memory budget).
fn heavy_body(stations: usize) -> String {
    let catalog = crate::common::fixture_text("catalog/active-2023-07-04.txt");
    let observers = json!([
        {"id": "porto-alegre", "lat_deg": -30.0346, "lon_deg": -51.2177},
        {"id": "svalbard", "lat_deg": 78.2298, "lon_deg": 15.4078},
    ]);
    let observers = &observers.as_array().unwrap()[..stations];
    json!({"tle": catalog, "observers": observers, "start": "2023-07-05T00:00:00Z"}).to_string()
}

/// A work limit that admits [`heavy_body`].
const HEAVY_WORK: &str = "200000000";

fn post_elements(port: u16) -> u16 {
    request(port, "POST", "/v1/elements", &json!({"tle": ISS}).to_string()).0
}

#[test]
fn timed_out_work_stops_and_holds_its_slot_until_it_has() {
    let _serial = serial();
    let server =
        Server::start_quiet(&["--request-timeout-s", "1", "--concurrency-limit", "1", "--max-work", HEAVY_WORK]);
    let started = Instant::now();
    let (status, _) = request(server.port, "POST", "/v1/catalog-passes", &heavy_body(2));
    assert_eq!(status, 503);
    assert!(started.elapsed() < Duration::from_secs(5), "answered at the timeout: {:?}", started.elapsed());
    // The work stopped with the answer: nothing runs on, and the slot is free.
    let after = cpu_over(&server, 1.0);
    assert!(after < 0.3, "{after} CPU-s of work after the 503");
    assert_eq!(post_elements(server.port), 200);
}

#[test]
fn a_client_that_goes_away_stops_its_work() {
    let _serial = serial();
    let server = Server::start_quiet(&["--concurrency-limit", "1", "--max-work", HEAVY_WORK]);
    let body = heavy_body(2);
    let mut stream = TcpStream::connect(("127.0.0.1", server.port)).unwrap();
    write!(
        stream,
        "POST /v1/catalog-passes HTTP/1.1\r\nHost: localhost\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n{body}",
        body.len()
    )
    .unwrap();
    // Working: the one slot is taken.
    std::thread::sleep(Duration::from_millis(1_500));
    assert!(cpu_over(&server, 0.5) > 0.3, "the work was running");
    assert_eq!(post_elements(server.port), 503, "its slot is held while it works");
    drop(stream);
    std::thread::sleep(Duration::from_millis(300));
    let after = cpu_over(&server, 1.0);
    assert!(after < 0.3, "{after} CPU-s of work after the client left");
    assert_eq!(post_elements(server.port), 200, "and its slot is free");
}

#[ignore = "64 ephemerides at once, 17 CPU-s: .ci/run runs it"]
#[test]
fn peak_memory_at_the_concurrency_limit_stays_under_the_deployment_limit() {
    // The Deployment's memory limit (deploy/kubernetes/deployment.yaml).
    const LIMIT_MIB: f64 = 512.0;
    let _serial = serial();
    let server = Server::start_quiet(&[]);
    let port = server.port;
    // 64 (the concurrency limit) ephemerides of 50,000 samples with look angles
    // at once: 1.4 GB of answers in all, and 4.1 GB peak before.
    let body = json!({
        "tle": ISS, "start": "2023-07-05T00:00:00Z", "stop": "2023-07-05T13:53:19Z", "step_s": 1,
        "observer": {"lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10},
    })
    .to_string();
    let clients: Vec<_> = (0..64)
        .map(|_| {
            let body = body.clone();
            std::thread::spawn(move || request(port, "POST", "/v1/ephemeris", &body))
        })
        .collect();
    let statuses: Vec<u16> = clients.into_iter().map(|c| c.join().unwrap().0).collect();
    let served = statuses.iter().filter(|&&s| s == 200).count();
    assert!(statuses.iter().all(|&s| s == 200 || s == 503), "{statuses:?}");
    assert!(served >= 8, "{served} served");
    let peak = peak_rss_mib(&server);
    assert!(peak < LIMIT_MIB, "peak RSS {peak} MiB");
}

#[test]
fn catalogs_cannot_queue_up_or_starve_the_other_requests() {
    let _serial = serial();
    // The two catalogs must finish, however loaded the machine: this test is
    // about admission, not the time limit.
    let server =
        Server::start_quiet(&["--catalog-concurrency", "2", "--request-timeout-s", "600", "--max-work", HEAVY_WORK]);
    let port = server.port;
    let heavy: Vec<_> = (0..2)
        .map(|_| {
            let body = heavy_body(1);
            std::thread::spawn(move || request(port, "POST", "/v1/catalog-passes", &body).0)
        })
        .collect();
    // Both catalogs are at work on the catalog pool once the gauge says so
    // (their bodies read and parsed, which on a loaded machine takes a while
    // in a debug build). A probe before then could take a slot one of them
    // needs, so the wait watches the gauge and sends nothing to the pool.
    let deadline = Instant::now() + Duration::from_secs(120);
    while !metrics(port).lines().any(|line| line == r#"satrack_work_in_progress{pool="catalog"} 2"#) {
        if let Some(done) = heavy.iter().position(std::thread::JoinHandle::is_finished) {
            let status = heavy.into_iter().nth(done).unwrap().join().unwrap();
            panic!("catalog {done} was answered {status} before both were at work");
        }
        assert!(Instant::now() < deadline, "the two catalogs were never at work together");
        std::thread::sleep(Duration::from_millis(50));
    }
    let (status, _) =
        request(port, "POST", "/v1/positions", &json!({"tle": ISS, "time": "2023-07-05T00:00:00Z"}).to_string());
    assert_eq!(status, 503, "a third request for the catalog pool was not refused");
    // A third catalog is refused at once rather than queued behind them, and
    // the other requests are still answered promptly.
    let started = Instant::now();
    let small = json!({"tle": ISS, "start": "2023-07-05T00:00:00Z", "stop": "2023-07-05T01:00:00Z", "step_s": 60});
    assert_eq!(request(port, "POST", "/v1/ephemeris", &small.to_string()).0, 200);
    assert!(
        started.elapsed() < Duration::from_secs(2),
        "an ephemeris took {:?} beside two catalogs",
        started.elapsed()
    );
    for catalog in heavy {
        assert_eq!(catalog.join().unwrap(), 200);
    }
    let text = metrics(port);
    assert!(text.lines().any(|line| line == r#"satrack_work_in_progress{pool="catalog"} 0"#), "{text}");
}

#[test]
fn answers_that_should_be_refusals_are_refusals_over_a_socket() {
    let server = Server::start_quiet(&[]);
    let omm = |extra: &str| {
        format!(
            r#"{{"omm": {{"OBJECT_NAME": "ISS", "NORAD_CAT_ID": 25544, "EPOCH": "2023-07-05T02:37:56.372736",
            "MEAN_MOTION": 15.49533251, "ECCENTRICITY": 0.0000584, "INCLINATION": 51.6388, "RA_OF_ASC_NODE": 239.6867,
            "ARG_OF_PERICENTER": 94.6274, "MEAN_ANOMALY": 310.4783, "BSTAR": -0.002164, "MEAN_MOTION_DOT": -0.00120065,
            "MEAN_MOTION_DDOT": 0{extra}}}}}"#
        )
    };
    let tle = json!(ISS).to_string();
    for (path, body, says) in [
        ("/v1/elements", omm(r#", "MEAN_MOTION": 15.5"#), "MEAN_MOTION"),
        ("/v1/elements", omm("").replace("15.49533251", "1e-300"), "MEAN_MOTION"),
        (
            "/v1/passes",
            format!(r#"{{"tle": {tle}, "observer": {{"lat_deg": 0, "lon_deg": 0}}, "min_elevaton_deg": 10}}"#),
            "min_elevation_deg",
        ),
        (
            "/v1/passes",
            format!(r#"{{"tle": {tle}, "observer": {{"lat_deg": 0, "lon_deg": 0, "altitude_m": 10}}}}"#),
            "alt_m",
        ),
        ("/v1/footprint", format!(r#"{{"tle": {tle}, "time": "2023-07-05T12:59:60Z"}}"#), "leap second"),
    ] {
        let response = post_whole(server.port, path, &body);
        assert!(response.starts_with("HTTP/1.1 422"), "{path} {body}: {response}");
        assert!(response.contains("application/problem+json") && response.contains(says), "{says}: {response}");
    }
}

/// A job's admissions, inside the server: each step's adds to the last's.
mod admissions {
    use std::sync::Arc;

    use satrack::api::runtime::compute::{BASE_MEMORY_BYTES, Job};
    use satrack::cancel::Cancel;
    use satrack::config::Limits;
    use satrack::work::Work;
    use tokio::sync::Semaphore;

    /// A step admitted after a first (a split track's Sun, a pass's tables)
    /// adds to what is held: the first reservation is never given up.
    #[test]
    fn admissions_add_up_and_keep_what_was_held() {
        let limits = Limits { memory_budget_mib: 16, max_work: 1_000, ..Limits::DEFAULT };
        let memory = Arc::new(Semaphore::new(16 * 1024));
        let mut job = Job::new(Cancel::new(), limits, memory.clone());
        let free = |_: &Job| memory.available_permits() as u64;
        job.admit(Work::evaluations(600), 4 << 20, "", "").unwrap();
        let first = 16 * 1024 - free(&job);
        assert_eq!(first, ((4 << 20) + BASE_MEMORY_BYTES).div_ceil(1024));
        job.admit(Work::evaluations(300), 0, "", "").unwrap();
        assert_eq!(16 * 1024 - free(&job), first, "a later admission of no memory keeps the first's");
        job.admit(Work::default(), 1 << 20, "", "").unwrap();
        assert_eq!(16 * 1024 - free(&job), first + 1024);
        // The work adds up too: 600 + 300 + 200 is past the 1,000 allowed.
        let refused = job.admit(Work::evaluations(200), 0, "", "fit");
        assert!(refused.is_err());
        // And so does the memory: 5 MiB held, 12 more is past the 16.
        assert!(job.admit(Work::default(), 12 << 20, "", "").is_err());
        drop(job);
    }
}
