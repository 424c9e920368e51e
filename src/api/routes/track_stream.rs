//! `POST /v1/track/stream`: a station's track as Server-Sent Events, live on
//! the server's clock or as a dry run from a given start.

use std::convert::Infallible;
use std::io::Write;
use std::pin::Pin;
use std::task::{Context, Poll, ready};

use axum::body::{Body, Bytes};
use axum::extract::State;
use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};
use utoipa::{OpenApi, ToSchema};
use utoipa_axum::{router::OpenApiRouter, routes};

use crate::api::AppState;
use crate::api::http::body::ApiJson;
use crate::api::http::problem::{ApiError, InputError};
use crate::api::runtime::compression::EVENT_STREAM;
use crate::api::runtime::compute::{Encoded, Job, Pool, StreamSlot, compute, prepare};
use crate::api::runtime::encoding::now;
use crate::api::shared::observer::Observer;
use crate::api::shared::orientation::OrientationUsed;
use crate::api::shared::passes::{RotatorPassDto, TrackSampleDto};
use crate::api::shared::radio::{Links, RetuneDto, admit_retunes, check_links, check_retune};
use crate::api::shared::request::request;
use crate::api::shared::source::{EarthName, HasOrbitSource, ISS_2023};
use crate::api::shared::time::{parse_time, pass_time};
use crate::eop::EarthOrientation;
use crate::frames::Site;
use crate::passes::stream::{
    EventKind, Events, MAX_STREAM_S, RATE_RANGE_HZ, Station, StreamEvent, StreamPass, StreamSample, pass_time_count,
    stream_passes, tick_count,
};
use crate::passes::{Horizon, Rotator, passes, revolutions, search_samples, search_work};
use crate::propagate::PropagationError;
use crate::time::Instant;

request! {
    /// A track stream.
    #[derive(Debug, Deserialize, ToSchema)]
    #[schema(example = json!({
        "tle": ISS_2023,
        "observer": {"lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10,
                     "rotator": {"azimuth_range_deg": [0, 450], "max_rate_deg_s": [6, 6], "park": [0, 90]}},
        "min_elevation_deg": 10, "rate_hz": 1, "start": "2023-07-05T00:00:00Z",
        "links": [{"name": "u/v", "downlink_hz": 437.8e6, "uplink_hz": 145.99e6}], "retune_hz": 100
    }))]
    pub struct TrackStreamRequest {
        source: orbit,
        groups: [orientation, links, retune],
        /// The ground station, with its horizon, refraction and rotator.
        pub observer: Observer,
        /// Elevation mask, degrees in [0, 90].
        #[serde(default = "crate::api::shared::observer::default_min_elevation")]
        #[schema(default = 0.0, minimum = 0.0, maximum = 90.0)]
        pub min_elevation_deg: f64,
        /// Earth model for the station's vertical.
        #[serde(default)]
        pub earth: EarthName,
        /// Ticks a second, in [0.1, 20]: a `data` event at start + k / rate_hz.
        #[serde(default = "default_rate")]
        #[schema(default = 1.0, minimum = 0.1, maximum = 20.0)]
        pub rate_hz: f64,
        /// Length of the stream, seconds in (0, max_stream_s] (a day by
        /// default); until the next pass's LOS when absent (at most
        /// max_stream_s).
        #[serde(default)]
        #[schema(exclusive_minimum = 0.0, maximum = 86400.0)]
        pub duration_s: Option<f64>,
        /// A dry run's start (RFC 3339): the events from then, sent as fast as
        /// the client reads them. Without it the stream runs from now on the
        /// server's clock, each event sent at its time.
        #[serde(default)]
        pub start: Option<String>,
    }
}

fn default_rate() -> f64 {
    1.0
}

/// A [`TrackStreamRequest`] whose fields are checked.
struct CheckedStream {
    site: Site,
    horizon: Horizon,
    rotator: Option<Rotator>,
    links: Option<Links>,
    retune_hz: Option<f64>,
    start: Instant,
    live: bool,
    /// The longest the stream may be, seconds.
    longest: f64,
}

impl TrackStreamRequest {
    /// Checks the station, the rate, the length (at most `max_stream_s`),
    /// the start (`now` without one) and the links.
    fn check(&self, now: Instant, max_stream_s: f64, orientation: EarthOrientation) -> Result<CheckedStream, ApiError> {
        let (site, horizon) = self.observer.station(self.earth, orientation, self.min_elevation_deg)?;
        let rotator = self.observer.rotator("/observer")?;
        if !RATE_RANGE_HZ.contains(&self.rate_hz) {
            return Err(ApiError::invalid(InputError::at(
                "/rate_hz",
                format!("must be in [{}, {}] Hz, found {}", RATE_RANGE_HZ.start(), RATE_RANGE_HZ.end(), self.rate_hz),
            )));
        }
        let longest = max_stream_s.min(MAX_STREAM_S);
        if let Some(d) = self.duration_s.filter(|&d| !(d > 0.0 && d <= longest)) {
            return Err(ApiError::invalid(InputError::at(
                "/duration_s",
                format!("must be in (0, {longest}] s (max_stream_s), found {d}"),
            )));
        }
        let links = check_links(self.links.as_deref(), None, true)?;
        let retune_hz = check_retune(self.retune_hz, links.as_ref())?;
        let (start, live) = match &self.start {
            Some(text) => (parse_time(text, "/start")?, false),
            None => (now, true),
        };
        Ok(CheckedStream { site, horizon, rotator, links, retune_hz, start, live, longest })
    }
}

/// Working memory per search sample, bytes (as a pass search's).
const SEARCH_SAMPLE_BYTES: u64 = 192;
/// Working memory per rotator command of a pass, bytes: its time, the
/// satellite's direction and the command.
const COMMAND_BYTES: u64 = 64;

/// The stream's events, once their work is admitted: the passes of the
/// window (the first alone without `duration_s`, which then ends at its LOS),
/// their rotator plans and retune commands, and for a dry run its ticks.
///
/// # Errors
/// 422 when the work or the plans are too large; a propagation error at `/start`.
fn events(job: &mut Job, request: &TrackStreamRequest, checked: &CheckedStream) -> Result<Events, ApiError> {
    let (set, propagator) = request.source().propagator(job)?;
    let start = checked.start;
    let day = start.checked_add_seconds(request.duration_s.unwrap_or(checked.longest));
    let search_stop =
        day.ok_or_else(|| ApiError::invalid(InputError::at("/start", "the stream ends past year 2262")))?;
    let fit = "ask for a shorter duration_s, or a start nearer the epoch";
    let search = checked
        .horizon
        .search_work(search_work(&set, &propagator, start, search_stop), revolutions(&set, start, search_stop));
    let samples = search_samples(&set, search_stop.seconds_since(start)) as u64;
    job.admit(search, samples * SEARCH_SAMPLE_BYTES, "/duration_s", fit)?;
    let mut found = passes(&set, &propagator, &checked.site, start, search_stop, &checked.horizon)
        .map_err(|e| ApiError::propagation(&e, "/start"))?;
    // The pass's times as /v1/passes gives them, inside the window.
    for pass in &mut found {
        pass.aos = pass.aos.rounded_to_tenth_millis().clamp(start, search_stop);
        pass.los = pass.los.rounded_to_tenth_millis().clamp(pass.aos, search_stop);
    }
    let next_los = found.first().filter(|first| !first.los_at_window_end).map(|first| first.los);
    let stop = match (request.duration_s, next_los) {
        (None, Some(los)) => {
            found.truncate(1);
            los
        }
        _ => search_stop,
    };
    let rate = request.rate_hz;
    let too_many = |what: &str, count: u64, max: u64| {
        ApiError::invalid(InputError::at(
            "/rate_hz",
            format!(
                "the stream's {what} number {count}; the limit is {max}: ask for a lower rate_hz or a shorter duration_s"
            ),
        ))
    };
    let max = job.limits().max_samples;
    if checked.rotator.is_some() {
        let commands = found.iter().fold(0u64, |sum, pass| sum.saturating_add(pass_time_count(pass, start, rate)));
        if commands > max {
            return Err(too_many("rotator commands", commands, max));
        }
        job.admit(propagator.sampling_work(commands, start, stop), commands * COMMAND_BYTES, "/rate_hz", fit)?;
    }
    if let (Some(links), Some(step_hz)) = (&checked.links, checked.retune_hz) {
        let ends: Vec<(Instant, Instant)> = found.iter().map(|p| (p.aos, p.los)).collect();
        admit_retunes(job, &propagator, set.period_min() * 60.0, &ends, links, step_hz)?;
    }
    if !checked.live {
        let ticks = tick_count(start, stop, rate);
        if ticks > max {
            return Err(too_many("ticks", ticks, max));
        }
        job.admit(propagator.sampling_work(ticks, start, stop), 0, "/rate_hz", fit)?;
    }
    let station = Station {
        site: &checked.site,
        refraction: checked.horizon.refraction,
        rotator: checked.rotator.as_ref(),
        links: checked.links.as_ref().map_or(&[], |l| l.links.as_slice()),
        retune_hz: checked.retune_hz,
    };
    let planned: Vec<StreamPass> =
        stream_passes(&propagator, &station, found, start, rate).map_err(|e| ApiError::propagation(&e, "/start"))?;
    // The events outlive the job (they are made as the answer is written):
    // the client, leaving, stops them, and their number is bounded.
    Ok(Events::new(
        propagator.without_cancel().into_sampler(),
        checked.site,
        checked.horizon.refraction,
        (start, stop),
        rate,
        planned,
    ))
}

/// The data of an `aos` or `los` event: the sample then, and the pass.
#[derive(Debug, Serialize, ToSchema)]
pub struct StreamPassDto {
    /// The sample at AOS (or LOS).
    #[serde(flatten)]
    pub sample: TrackSampleDto,
    /// The pass's AOS (the stream's start for a pass already in progress).
    #[schema(format = DateTime)]
    pub aos: String,
    /// Its time of greatest elevation.
    #[schema(format = DateTime)]
    pub tca: String,
    /// Its LOS (the stream's end for a pass still in progress).
    #[schema(format = DateTime)]
    pub los: String,
    /// Its greatest elevation, degrees.
    pub max_elevation_deg: f64,
    /// With the station's `rotator`: how it tracks the pass.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotator: Option<RotatorPassDto>,
}

/// The data of the last event, `end`, sent when the stream has run its course.
#[derive(Debug, Serialize, ToSchema)]
pub struct StreamEndDto {
    /// The stream's end.
    #[schema(format = DateTime)]
    pub time: String,
    /// The Earth orientation the stream's look angles followed.
    #[serde(flatten)]
    pub orientation: OrientationUsed,
}

/// How a stream's events are written.
struct Writer {
    links: Option<Links>,
    refraction: crate::passes::Refraction,
    orientation: EarthOrientation,
    start: Instant,
}

impl Writer {
    fn sample(&self, s: &StreamSample) -> TrackSampleDto {
        TrackSampleDto::new(s.time, &s.look, self.refraction, None, self.links.as_ref(), s.command.as_ref())
    }

    /// Writes one event: `data` for a tick, `aos`, `los`, `retune`, or an
    /// `error` that ends the stream.
    fn write(
        &self,
        out: &mut impl Write,
        passes: &[StreamPass],
        event: Result<StreamEvent, PropagationError>,
    ) -> std::io::Result<()> {
        let (name, data) = match event {
            Ok(StreamEvent::Sample(s)) => match (s.kind, s.pass) {
                (EventKind::Tick, _) | (_, None) => (None, serde_json::to_vec(&self.sample(&s))),
                (kind, Some(index)) => {
                    let pass = &passes[index];
                    let dto = StreamPassDto {
                        sample: self.sample(&s),
                        aos: pass_time(pass.pass.aos),
                        tca: pass_time(pass.pass.tca.rounded_to_tenth_millis()),
                        los: pass_time(pass.pass.los),
                        max_elevation_deg: pass.pass.max_elevation_deg,
                        rotator: pass.rotator.as_ref().map(|(_, plan)| RotatorPassDto::from(plan)),
                    };
                    (Some(if kind == EventKind::Aos { "aos" } else { "los" }), serde_json::to_vec(&dto))
                }
            },
            Ok(StreamEvent::Retune(command)) => {
                let dto = self.links.as_ref().map(|links| links.command(&command));
                (Some("retune"), serde_json::to_vec(&dto))
            }
            Err(error) => (Some("error"), serde_json::to_vec(&serde_json::json!({"detail": error.to_string()}))),
        };
        if let Some(name) = name {
            writeln!(out, "event: {name}")?;
        }
        out.write_all(b"data: ")?;
        out.write_all(&data.map_err(std::io::Error::other)?)?;
        out.write_all(b"\n\n")
    }

    fn end(&self, out: &mut impl Write, stop: Instant) -> std::io::Result<()> {
        let end = StreamEndDto {
            time: pass_time(stop),
            orientation: OrientationUsed::over(self.orientation, self.start, stop),
        };
        let data = serde_json::to_vec(&end).map_err(std::io::Error::other)?;
        out.write_all(b"event: end\ndata: ")?;
        out.write_all(&data)?;
        out.write_all(b"\n\n")
    }
}

/// The name of a stream's event.
#[derive(Debug, Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum StreamEventName {
    /// A tick ([`TrackSampleDto`]): sent without a name, which Server-Sent
    /// Events read as `message`.
    Message,
    /// AOS ([`StreamPassDto`]).
    Aos,
    /// LOS ([`StreamPassDto`]).
    Los,
    /// A retune command ([`RetuneDto`]).
    Retune,
    /// The stream has run its course ([`StreamEndDto`]); the last event.
    End,
    /// Propagation failed midway (`{"detail": …}`); the last event.
    Error,
}

/// One event of a track stream, as Server-Sent Events carry it: its name and
/// its data, a JSON document on one `data:` line.
#[derive(Debug, Serialize, ToSchema)]
#[schema(example = json!({"event": "aos", "data": "{\"time\":\"2023-07-05T14:09:47.4254Z\",\"azimuth_deg\":313.7,\"elevation_deg\":10.0,\"range_km\":1503.0,\"range_rate_km_s\":-6.78,\"aos\":\"2023-07-05T14:09:47.4254Z\",\"tca\":\"2023-07-05T14:13:10.1756Z\",\"los\":\"2023-07-05T14:16:35.5088Z\",\"max_elevation_deg\":80.2}"}))]
pub struct StreamEventDto {
    /// The event's name; `message` (or none) for a tick.
    pub event: Option<StreamEventName>,
    /// The event's JSON text: a [`TrackSampleDto`] for a tick, a
    /// [`StreamPassDto`] for `aos` and `los`, a [`RetuneDto`] for `retune`,
    /// a [`StreamEndDto`] for `end`, `{"detail": …}` for `error`.
    pub data: String,
}

/// Stream a station's track as Server-Sent Events.
///
/// One `data` event per tick, at start + k / `rate_hz`, above or below the
/// horizon ([`TrackSampleDto`]); `event: aos` and `event: los` at those
/// times ([`StreamPassDto`]: the sample, the pass, and its rotator summary);
/// `event: retune` for each retune command ([`RetuneDto`]); and last
/// `event: end` ([`StreamEndDto`]) when the stream has run its course, or
/// `event: error` ({detail}) when propagation fails midway. Without `start`
/// the stream runs from now on the server's clock, each event sent at its
/// time; with `start` it is a dry run, sent as fast as the client reads.
/// The passes are found (with the station's horizon) and their rotator
/// commands (at AOS, every tick inside and LOS) and retune commands planned
/// before the first event, within the work bounds; a dry run's ticks count
/// against max_samples too. At most max_streams (64 by default) streams are
/// open at once (503 and Retry-After past it); a stream stops when its
/// client leaves, and ends at `duration_s` (by default, the next pass's LOS).
#[utoipa::path(post, path = "/v1/track/stream", tag = "propagation", operation_id = "stream_track",
    request_body = TrackStreamRequest,
    responses((status = 200, description = "The events, `text/event-stream` (the schema is each event's, as OpenAPI 3.1 tools read an event stream): ticks, `aos`, `los`, `retune`, then `end` (or `error`)",
        content((StreamEventDto = "text/event-stream")))))]
pub async fn stream_track(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<TrackStreamRequest>,
) -> Result<Response, ApiError> {
    let orientation = state.orientation(request.earth_orientation);
    let checked = request.check(now(), state.limits.max_stream_s as f64, orientation)?;
    let slot = state.stream_slot()?;
    let writer = Writer {
        links: checked.links.clone(),
        refraction: checked.horizon.refraction,
        orientation,
        start: checked.start,
    };
    if !checked.live {
        return compute(&state, Pool::Own, move |job| {
            let mut events = events(job, &request, &checked)?;
            Ok(Encoded::event_stream(move |out| {
                let _slot = slot;
                let mut out = std::io::BufWriter::with_capacity(8 * 1024, out);
                while let Some(event) = events.next() {
                    writer.write(&mut out, events.passes(), event)?;
                }
                if !events.failed() {
                    writer.end(&mut out, events.stop())?;
                }
                out.flush()
            }))
        })
        .await;
    }
    let start = checked.start;
    let base = tokio::time::Instant::now();
    let prepared = prepare(&state, move |job| events(job, &request, &checked)).await?;
    let body = Live {
        sleep: Box::pin(tokio::time::sleep_until(base)),
        base,
        start,
        writer,
        ended: false,
        _slot: slot,
        events: prepared,
    };
    let headers = [
        (header::CONTENT_TYPE, HeaderValue::from_static(EVENT_STREAM)),
        (header::CACHE_CONTROL, HeaderValue::from_static("no-cache")),
        // Proxies such as nginx pass each event on as it comes.
        (header::HeaderName::from_static("x-accel-buffering"), HeaderValue::from_static("no")),
    ];
    Ok((headers, Body::new(body)).into_response())
}

/// A live stream's body: each event at its time on the server's clock. It
/// holds the stream's slot and its plans' memory until dropped (its client
/// gone, or the stream over).
struct Live {
    events: crate::api::runtime::compute::Prepared<Events>,
    sleep: Pin<Box<tokio::time::Sleep>>,
    base: tokio::time::Instant,
    start: Instant,
    writer: Writer,
    ended: bool,
    _slot: StreamSlot,
}

impl http_body::Body for Live {
    type Data = Bytes;
    type Error = Infallible;

    fn poll_frame(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
    ) -> Poll<Option<Result<http_body::Frame<Bytes>, Infallible>>> {
        let this = self.get_mut();
        if this.ended {
            return Poll::Ready(None);
        }
        let events = &mut this.events.value;
        let Some(time) = events.next_time().filter(|_| !events.failed()) else {
            this.ended = true;
            if events.failed() {
                return Poll::Ready(None);
            }
            let mut out = Vec::new();
            let _ = this.writer.end(&mut out, events.stop());
            return Poll::Ready(Some(Ok(http_body::Frame::data(out.into()))));
        };
        let offset =
            std::time::Duration::from_nanos(u64::try_from(time.unix_nanos() - this.start.unix_nanos()).unwrap_or(0));
        let due = this.base + offset;
        if this.sleep.deadline() != due {
            this.sleep.as_mut().reset(due);
        }
        ready!(this.sleep.as_mut().poll(cx));
        // Every event due by now goes out in one frame.
        let mut out = Vec::new();
        while events.next_time().is_some_and(|t| t <= time) {
            let Some(event) = events.next() else { break };
            let failed = event.is_err();
            let passes = events.passes();
            let _ = this.writer.write(&mut out, passes, event);
            if failed {
                this.ended = true;
                break;
            }
        }
        Poll::Ready(Some(Ok(http_body::Frame::data(out.into()))))
    }
}

/// The event data's schemas, which no operation's body names.
#[derive(OpenApi)]
#[openapi(components(schemas(TrackSampleDto, StreamPassDto, StreamEndDto, RetuneDto)))]
struct StreamSchemas;

/// The routes of this resource.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::with_openapi(StreamSchemas::openapi()).routes(routes!(stream_track))
}
