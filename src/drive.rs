//! `satrack drive`: follows a track stream from a satrack server and drives
//! Hamlib's daemons over their TCP protocol (`rotctld`, `rigctld`), so that a
//! station's rotator and radio do what the stream says.
//!
//! * **Rotator**: `P az el` at AOS, at every tick inside the pass and at LOS
//!   (the stream's rotator commands when the request has a `rotator`, else
//!   the satellite's azimuth and elevation), then `P` to the rotator's `park`
//!   after LOS when it has one.
//! * **Radio**: the first link's receiver with `F hz` and, when it has an
//!   uplink, its transmitter with `I hz` (split transmit frequency): at each
//!   `retune` event, or at every tick when the request has no `retune_hz`.
//!
//! Each command and the daemon's answer are logged on standard output. A
//! live stream (no `start`) that drops is followed again from the server
//! (for what is left of its `duration_s`); a refused request or a dropped dry
//! run ends the drive with an error. The drive exits when the stream sends
//! `end`, and stops cleanly on SIGINT or SIGTERM.

use std::time::Duration;

use axum::body::Bytes;
use axum::http::{Request, StatusCode, Uri, header};
use http_body_util::{BodyExt, Full};
use serde_json::Value;
use tokio::io::{AsyncBufReadExt, AsyncWriteExt, BufReader};
use tokio::net::TcpStream;

use crate::config::DriveArgs;

/// How long to wait before following a dropped live stream again.
const RECONNECT_AFTER: Duration = Duration::from_secs(1);

/// A connection to a Hamlib daemon.
struct Hamlib {
    name: &'static str,
    address: String,
    connection: Option<BufReader<TcpStream>>,
}

impl Hamlib {
    fn new(name: &'static str, address: String) -> Self {
        Self { name, address, connection: None }
    }

    /// Sends `command` (a line), connecting first if need be, and reads the
    /// daemon's `RPRT n` answer; a dropped connection is opened again once.
    async fn send(&mut self, command: &str) -> Result<(), String> {
        for attempt in 0..2 {
            if self.connection.is_none() {
                let stream = TcpStream::connect(&self.address)
                    .await
                    .map_err(|e| format!("{} at {}: {e}", self.name, self.address))?;
                stream.set_nodelay(true).ok();
                self.connection = Some(BufReader::new(stream));
            }
            let connection = self.connection.as_mut().expect("connected above");
            let mut answer = String::new();
            let sent = async {
                connection.get_mut().write_all(format!("{command}\n").as_bytes()).await?;
                connection.read_line(&mut answer).await
            }
            .await;
            match sent {
                Ok(n) if n > 0 => {
                    let answer = answer.trim();
                    println!("{} {command} -> {answer}", self.name);
                    return match answer.strip_prefix("RPRT ").map(str::trim) {
                        Some("0") | None => Ok(()),
                        Some(code) => {
                            eprintln!("{}: {command} refused (RPRT {code})", self.name);
                            Ok(())
                        }
                    };
                }
                _ if attempt == 0 => self.connection = None,
                Ok(_) => return Err(format!("{} at {} closed the connection", self.name, self.address)),
                Err(e) => return Err(format!("{} at {}: {e}", self.name, self.address)),
            }
        }
        unreachable!("the loop returns on its second attempt")
    }
}

/// What the drive does with the stream's events.
struct Driver {
    rotator: Option<Hamlib>,
    radio: Option<Hamlib>,
    /// The rotator's park, from the request.
    park: Option<[f64; 2]>,
    /// The first link's name; the radio follows it.
    link: Option<String>,
    /// Whether the request asks for retune commands (else the radio follows ticks).
    retunes: bool,
    in_pass: bool,
}

/// How a stream ended.
enum Ended {
    /// With its `end` event.
    Done,
    /// Dropped before it (the connection, or the server).
    Dropped(String),
    /// Refused, or failed, for good.
    Failed(String),
}

impl Driver {
    async fn point(&mut self, data: &Value) -> Result<(), String> {
        let Some(rotator) = self.rotator.as_mut() else { return Ok(()) };
        let pick = |commanded: &str, satellite: &str| {
            data.get(commanded).or_else(|| data.get(satellite)).and_then(Value::as_f64)
        };
        if let (Some(az), Some(el)) =
            (pick("rotator_azimuth_deg", "azimuth_deg"), pick("rotator_elevation_deg", "elevation_deg"))
        {
            rotator.send(&format!("P {az:.2} {:.2}", el.max(0.0))).await?;
        }
        Ok(())
    }

    async fn tune(&mut self, tuning: &Value) -> Result<(), String> {
        let Some(radio) = self.radio.as_mut() else { return Ok(()) };
        if let Some(rx) = tuning["downlink_rx_hz"].as_f64() {
            radio.send(&format!("F {rx:.0}")).await?;
        }
        if let Some(tx) = tuning["uplink_tx_hz"].as_f64() {
            radio.send(&format!("I {tx:.0}")).await?;
        }
        Ok(())
    }

    /// The first link's tuning in a sample's `links`.
    fn tuning<'a>(&self, data: &'a Value) -> Option<&'a Value> {
        let name = self.link.as_ref()?;
        data["links"].as_array()?.iter().find(|l| l["name"].as_str() == Some(name))
    }

    /// Acts on one event; `Some` when the stream is over.
    async fn event(&mut self, name: &str, data: &Value) -> Result<Option<Ended>, String> {
        match name {
            "aos" => {
                println!("AOS {}", data["time"]);
                self.in_pass = true;
                self.point(data).await?;
            }
            "los" => {
                println!("LOS {}", data["time"]);
                self.point(data).await?;
                self.in_pass = false;
                if let (Some(rotator), Some([az, el])) = (self.rotator.as_mut(), self.park) {
                    rotator.send(&format!("P {az:.2} {el:.2}")).await?;
                }
            }
            "retune" if self.link.as_deref().is_some_and(|l| data["name"].as_str() == Some(l)) => {
                self.tune(data).await?;
            }
            "data" => {
                if self.in_pass {
                    self.point(data).await?;
                }
                if !self.retunes
                    && let Some(tuning) = self.tuning(data).cloned()
                {
                    self.tune(&tuning).await?;
                }
            }
            "end" => return Ok(Some(Ended::Done)),
            "error" => return Ok(Some(Ended::Failed(format!("the stream failed: {}", data["detail"])))),
            _ => {}
        }
        Ok(None)
    }
}

/// Runs `satrack drive`.
///
/// # Errors
/// A message: the request unreadable or refused, a daemon unreachable, a dry
/// run dropped.
pub async fn run(args: &DriveArgs) -> Result<(), String> {
    let text = std::fs::read_to_string(&args.request).map_err(|e| format!("{}: {e}", args.request.display()))?;
    let request: Value =
        serde_json::from_str(&text).map_err(|e| format!("{}: not JSON: {e}", args.request.display()))?;
    let server: Uri = args.server.parse().map_err(|e| format!("--server {}: {e}", args.server))?;
    if server.scheme_str() != Some("http") || server.host().is_none() {
        return Err(format!("--server {}: give http://HOST:PORT", args.server));
    }
    let live = request.get("start").is_none();
    let park = request["observer"]["rotator"]["park"]
        .as_array()
        .and_then(|p| Some([p.first()?.as_f64()?, p.get(1)?.as_f64()?]));
    let mut driver = Driver {
        rotator: args.rotctld.clone().map(|a| Hamlib::new("rotctld", a)),
        radio: args.rigctld.clone().map(|a| Hamlib::new("rigctld", a)),
        park,
        link: request["links"][0]["name"].as_str().map(str::to_owned),
        retunes: request.get("retune_hz").is_some(),
        in_pass: false,
    };
    // A live stream's end, for what is left of it after a drop.
    let end = request["duration_s"].as_f64().map(|d| tokio::time::Instant::now() + Duration::from_secs_f64(d));
    let mut body = request.clone();
    // One listener for the whole drive, so that a signal that comes while it
    // waits to follow a dropped stream again stops it too.
    let signal = crate::api::http::serve::shutdown_signal();
    tokio::pin!(signal);
    loop {
        let ended = tokio::select! {
            ended = follow(&server, &body, &mut driver) => ended,
            () = &mut signal => {
                println!("stopped by a signal");
                return Ok(());
            }
        };
        match ended {
            Ended::Done => {
                println!("the stream ended");
                return Ok(());
            }
            Ended::Failed(message) => return Err(message),
            Ended::Dropped(message) if live => {
                let left = end.map(|end| end.saturating_duration_since(tokio::time::Instant::now()));
                if left.is_some_and(|left| left.is_zero()) {
                    println!("the stream dropped at its end: {message}");
                    return Ok(());
                }
                if let Some(left) = left {
                    body["duration_s"] = Value::from(left.as_secs_f64().max(1.0));
                }
                println!("the stream dropped ({message}); following it again");
                driver.in_pass = false;
                tokio::select! {
                    () = tokio::time::sleep(RECONNECT_AFTER) => {}
                    () = &mut signal => {
                        println!("stopped by a signal");
                        return Ok(());
                    }
                }
            }
            Ended::Dropped(message) => return Err(format!("the dry run dropped: {message}")),
        }
    }
}

/// Follows one stream for `body` from `server`, acting on its events.
async fn follow(server: &Uri, body: &Value, driver: &mut Driver) -> Ended {
    let authority = server.authority().map(|a| a.to_string()).unwrap_or_default();
    let address = match (server.host(), server.port_u16().unwrap_or(80)) {
        (Some(host), port) => format!("{}:{port}", host.trim_start_matches('[').trim_end_matches(']')),
        _ => return Ended::Failed(format!("{server}: no host")),
    };
    let stream = match TcpStream::connect(&address).await {
        Ok(stream) => stream,
        Err(e) => return Ended::Dropped(format!("{address}: {e}")),
    };
    let (mut sender, connection) =
        match hyper::client::conn::http1::handshake(hyper_util::rt::TokioIo::new(stream)).await {
            Ok(pair) => pair,
            Err(e) => return Ended::Dropped(e.to_string()),
        };
    let connection = tokio::spawn(connection);
    let request = Request::post(format!("{}/v1/track/stream", server.path().trim_end_matches('/')))
        .header(header::HOST, authority)
        .header(header::CONTENT_TYPE, "application/json")
        .header(header::ACCEPT, "text/event-stream")
        .body(Full::new(Bytes::from(body.to_string())));
    let Ok(request) = request else { return Ended::Failed("the request could not be made".into()) };
    let response = match sender.send_request(request).await {
        Ok(response) => response,
        Err(e) => return Ended::Dropped(e.to_string()),
    };
    let status = response.status();
    let mut body = response.into_body();
    if status != StatusCode::OK {
        let text = body.collect().await.map(|b| b.to_bytes()).unwrap_or_default();
        let problem = String::from_utf8_lossy(&text).into_owned();
        let ended = if status == StatusCode::SERVICE_UNAVAILABLE { Ended::Dropped } else { Ended::Failed };
        return ended(format!("the server answered {status}: {problem}"));
    }
    let mut pending = String::new();
    let ended = loop {
        let frame = match body.frame().await {
            Some(Ok(frame)) => frame,
            Some(Err(e)) => break Ended::Dropped(e.to_string()),
            None => break Ended::Dropped("the stream closed before its end".into()),
        };
        let Some(data) = frame.data_ref() else { continue };
        pending.push_str(&String::from_utf8_lossy(data));
        let mut done = None;
        while let Some(split) = pending.find("\n\n") {
            let block: String = pending.drain(..split + 2).collect();
            let name = block.lines().find_map(|l| l.strip_prefix("event: ")).unwrap_or("data");
            let Some(data) = block.lines().find_map(|l| l.strip_prefix("data: ")) else { continue };
            let Ok(data) = serde_json::from_str::<Value>(data) else { continue };
            match driver.event(name, &data).await {
                Ok(Some(ended)) => {
                    done = Some(ended);
                    break;
                }
                Ok(None) => {}
                Err(message) => {
                    done = Some(Ended::Failed(message));
                    break;
                }
            }
        }
        if let Some(ended) = done {
            break ended;
        }
    };
    connection.abort();
    ended
}
