//! `satrack drive` (the real binary) against a satrack server and fake Hamlib
//! daemons that record what they are sent: a dry run through an ISS pass, a
//! live stream followed again after its server drops, SIGTERM and SIGINT.

use std::io::{BufRead, BufReader, Write};
use std::net::TcpListener;
use std::process::{Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use serde_json::{Value, json};

use crate::common::iss_now;
use crate::process::{Server, free_port};

const BINARY: &str = env!("CARGO_BIN_EXE_satrack");

/// A fake Hamlib daemon: every line it is sent, each answered `RPRT 0`.
fn daemon() -> (u16, Arc<Mutex<Vec<String>>>) {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    let lines = Arc::new(Mutex::new(Vec::new()));
    let seen = lines.clone();
    std::thread::spawn(move || {
        for stream in listener.incoming().flatten() {
            let seen = seen.clone();
            std::thread::spawn(move || {
                let mut writer = stream.try_clone().unwrap();
                for line in BufReader::new(stream).lines().map_while(Result::ok) {
                    seen.lock().unwrap().push(line);
                    if writer.write_all(b"RPRT 0\n").is_err() {
                        break;
                    }
                }
            });
        }
    });
    (port, lines)
}

fn request_file(request: &Value) -> tempfile_path::Path {
    tempfile_path::Path::with(&request.to_string())
}

/// A file that goes with its value.
mod tempfile_path {
    pub struct Path(pub std::path::PathBuf);

    impl Path {
        pub fn with(text: &str) -> Self {
            let path = std::env::temp_dir().join(format!(
                "satrack-drive-{}-{:?}.json",
                std::process::id(),
                std::thread::current().id()
            ));
            std::fs::write(&path, text).unwrap();
            Self(path)
        }
    }

    impl Drop for Path {
        fn drop(&mut self) {
            let _ = std::fs::remove_file(&self.0);
        }
    }
}

/// The stream's events for `request`, from the in-process service.
async fn stream_events(request: &Value) -> Vec<(String, Value)> {
    crate::common::events(&String::from_utf8(crate::common::post("/v1/track/stream", request).await.body).unwrap())
}

/// A dry run through an ISS pass: the rotator gets the stream's commands
/// from AOS to LOS, then its park; the radio the first link's retune
/// commands, `F` then `I`; the drive exits 0 at the stream's end. Without
/// `retune_hz` the radio is tuned at every tick.
#[tokio::test]
async fn a_dry_run_drives_the_rotator_and_the_radio_as_the_stream_says() {
    let request = json!({
        "tle": "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577",
        "observer": {"lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10,
                     "rotator": {"azimuth_range_deg": [0, 450], "park": [180, 90]}},
        "min_elevation_deg": 10, "start": "2023-07-05T14:05:00Z", "duration_s": 900, "rate_hz": 1,
        "links": [{"name": "u/v", "downlink_hz": 437.8e6, "uplink_hz": 145.99e6}, {"name": "s", "downlink_hz": 2.4e9}],
        "retune_hz": 100,
    });
    let server = Server::start_quiet(&[]);
    let (rot_port, rotator) = daemon();
    let (rig_port, radio) = daemon();
    let file = request_file(&request);
    let output = Command::new(BINARY)
        .args(["drive", "--server", &format!("http://127.0.0.1:{}", server.port), "--request"])
        .arg(&file.0)
        .args(["--rotctld", &format!("127.0.0.1:{rot_port}"), "--rigctld", &format!("127.0.0.1:{rig_port}")])
        .output()
        .unwrap();
    let log = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "{log}\n{}", String::from_utf8_lossy(&output.stderr));
    assert!(log.contains("the stream ended"), "{log}");

    let events = stream_events(&request).await;
    let mut expected_rotator = Vec::new();
    let mut expected_radio = Vec::new();
    let mut inside = false;
    let point = |e: &Value| {
        format!(
            "P {:.2} {:.2}",
            e["rotator_azimuth_deg"].as_f64().unwrap(),
            e["rotator_elevation_deg"].as_f64().unwrap()
        )
    };
    for (name, data) in &events {
        match name.as_str() {
            "aos" => {
                inside = true;
                expected_rotator.push(point(data));
            }
            "data" if inside => expected_rotator.push(point(data)),
            "los" => {
                inside = false;
                expected_rotator.push(point(data));
                expected_rotator.push("P 180.00 90.00".to_owned());
            }
            "retune" if data["name"] == "u/v" => {
                expected_radio.push(format!("F {:.0}", data["downlink_rx_hz"].as_f64().unwrap()));
                expected_radio.push(format!("I {:.0}", data["uplink_tx_hz"].as_f64().unwrap()));
            }
            _ => {}
        }
    }
    assert!(expected_rotator.len() > 300 && expected_radio.len() > 100);
    assert_eq!(*rotator.lock().unwrap(), expected_rotator);
    assert_eq!(*radio.lock().unwrap(), expected_radio);

    // Without `retune_hz` the radio follows every tick, in or out of the pass.
    let mut request = request;
    request.as_object_mut().unwrap().remove("retune_hz");
    request["duration_s"] = json!(120);
    let (rig_port, radio) = daemon();
    let file = request_file(&request);
    let output = Command::new(BINARY)
        .args(["drive", "--server", &format!("http://127.0.0.1:{}", server.port), "--request"])
        .arg(&file.0)
        .args(["--rigctld", &format!("127.0.0.1:{rig_port}")])
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let expected_radio: Vec<String> = stream_events(&request)
        .await
        .iter()
        .filter(|(name, _)| name == "data")
        .flat_map(|(_, data)| {
            let tuning = &data["links"][0];
            assert_eq!(tuning["name"], "u/v");
            [
                format!("F {:.0}", tuning["downlink_rx_hz"].as_f64().unwrap()),
                format!("I {:.0}", tuning["uplink_tx_hz"].as_f64().unwrap()),
            ]
        })
        .collect();
    assert_eq!(expected_radio.len(), 2 * 121);
    assert_eq!(*radio.lock().unwrap(), expected_radio);
}

/// `satrack drive` for `request` from the server at `url`, its output
/// piped, with the file it reads.
fn spawn_drive(url: &str, request: &Value) -> (std::process::Child, tempfile_path::Path) {
    let file = request_file(request);
    let drive = Command::new(BINARY)
        .args(["drive", "--server", url, "--request"])
        .arg(&file.0)
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    (drive, file)
}

/// Waits for `drive` to exit, 15 s at most: its status and its log.
fn drive_ended(mut drive: std::process::Child) -> (std::process::ExitStatus, String) {
    let deadline = Instant::now() + Duration::from_secs(15);
    let status = loop {
        if let Some(status) = drive.try_wait().unwrap() {
            break status;
        }
        if Instant::now() > deadline {
            drive.kill().unwrap();
            panic!("the drive did not exit within 15 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut log = String::new();
    std::io::Read::read_to_string(&mut drive.stdout.take().unwrap(), &mut log).unwrap();
    (status, log)
}

/// Sends `signal` to `drive` once `after` has passed: its status, its log,
/// and how long it took to exit.
fn signal_drive(
    drive: std::process::Child,
    signal: &str,
    after: Duration,
) -> (std::process::ExitStatus, String, Duration) {
    std::thread::sleep(after);
    let sent = Instant::now();
    assert!(Command::new("kill").args([signal, &drive.id().to_string()]).status().unwrap().success());
    let (status, log) = drive_ended(drive);
    (status, log, sent.elapsed())
}

/// A live stream whose server goes away is followed again once a server
/// answers on the address, and the drive exits 0 at its end; SIGTERM stops
/// a drive at once, and SIGINT one that waits for its server, exit 0.
#[test]
fn a_dropped_live_stream_is_followed_again_and_sigterm_stops_the_drive() {
    let port = free_port();
    let server = Server::start_on(port);
    let request = json!({"tle": iss_now(), "observer": {"lat_deg": 0, "lon_deg": 0}, "rate_hz": 2, "duration_s": 6});
    let started = Instant::now();
    let (drive, _file) = spawn_drive(&format!("http://127.0.0.1:{port}"), &request);
    std::thread::sleep(Duration::from_secs(1));
    drop(server);
    std::thread::sleep(Duration::from_millis(500));
    let _again = Server::start_on(port);
    let (status, log) = drive_ended(drive);
    assert!(status.success(), "{log}");
    assert!(log.contains("the stream dropped") && log.contains("the stream ended"), "{log}");
    // What was left of the six seconds, not six more.
    assert!(started.elapsed() < Duration::from_secs(10), "{:?}", started.elapsed());

    let server = Server::start_quiet(&[]);
    let request = json!({"tle": iss_now(), "observer": {"lat_deg": 0, "lon_deg": 0}, "duration_s": 600});
    let (drive, _file) = spawn_drive(&format!("http://127.0.0.1:{}", server.port), &request);
    let (status, log, took) = signal_drive(drive, "-TERM", Duration::from_secs(1));
    assert!(status.success() && took < Duration::from_secs(2), "{status:?} {took:?}");
    assert!(log.contains("stopped by a signal"), "{log}");

    // SIGINT stops a drive that waits for its server to come back.
    let request = json!({"tle": iss_now(), "observer": {"lat_deg": 0, "lon_deg": 0}});
    let (drive, _file) = spawn_drive(&format!("http://127.0.0.1:{}", free_port()), &request);
    let (status, log, took) = signal_drive(drive, "-INT", Duration::from_millis(1_500));
    assert!(status.success() && took < Duration::from_secs(2), "{status:?} {took:?}");
    assert!(log.contains("following it again") && log.contains("stopped by a signal"), "{log}");
}
