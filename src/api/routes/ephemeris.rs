//! `POST /v1/ephemeris`: states, Earth-fixed positions and look angles on a time grid.

use axum::extract::State;
use axum::response::Response;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;
use utoipa_axum::{router::OpenApiRouter, routes};

use crate::api::AppState;
use crate::api::http::body::ApiJson;
use crate::api::http::problem::{ApiError, InputError};
use crate::api::runtime::compute::{Encoded, Pool, compute};
use crate::api::runtime::encoding::{Format, now};
use crate::api::shared::format::offered_formats;
use crate::api::shared::header::SatelliteHeader;
use crate::api::shared::lighting::IlluminationName;
use crate::api::shared::lighting::SUN_NODE_BYTES;
use crate::api::shared::observer::Viewpoint;
use crate::api::shared::orientation::OrientationUsed;
use crate::api::shared::radio::{DopplerDto, LinkTuningDto, Links, check_frequency, check_links};
use crate::api::shared::request::request;
use crate::api::shared::source::{EarthName, HasOrbitSource, ISS_2008, ModelName, count_within};
use crate::api::shared::time::parse_time;
use crate::config::Limits;
use crate::eop::EarthOrientation;
use crate::ephemeris::{EphemerisPoint, Lighting, StateFrames, lighting, point_from_state};
use crate::formats::csv::{self, EphemerisColumns};
use crate::formats::geojson::LazySeq;
use crate::formats::oem::{self, OemObject};
use crate::formats::{Data, Satellite, czml, kml};
use crate::frames::{GcrfRotation, GcrfTrack, Site};
use crate::light::sky::SunTrack;
use crate::passes::Refraction;
use crate::propagate::StateVector;
use crate::time::{Instant, time_grid};
use crate::work::Work;

request! {
    /// An ephemeris request: a time grid (`start`, `stop`, `step_s`) or a list of `times`.
    #[derive(Debug, Deserialize, ToSchema)]
    #[schema(example = json!({
        "tle": ISS_2008,
        "start": "2008-09-20T12:00:00Z", "stop": "2008-09-20T13:00:00Z", "step_s": 600,
        "observer": {"lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10}
    }))]
    pub struct EphemerisRequest {
        source: orbit,
        groups: [orientation, shadow, magnitude, radio, links, format(EphemerisFormat)],
        /// First time of the grid (RFC 3339). With `stop` and `step_s`; not with `times`.
        #[serde(default)]
        pub start: Option<String>,
        /// Last time of the grid, included when it falls on the grid.
        #[serde(default)]
        pub stop: Option<String>,
        /// Grid step, seconds (> 0).
        #[serde(default)]
        #[schema(exclusive_minimum = 0.0)]
        pub step_s: Option<f64>,
        /// Explicit times (RFC 3339), in any order, instead of a grid.
        #[serde(default, deserialize_with = "crate::api::http::body::times")]
        pub times: Option<Vec<String>>,
        /// A ground observer: adds azimuth, elevation, range and range rate.
        #[serde(default)]
        pub observer: Option<Viewpoint>,
        /// Earth model for latitude, longitude and height (and the observer's vertical).
        #[serde(default)]
        pub earth: EarthName,
        /// The frames of the states, each once: `TEME` (the propagator's),
        /// `ECEF` (the ITRF under `earth_orientation: iers`) and `GCRF`. An OEM
        /// is written in GCRF when `frames` has GCRF and not TEME, else in TEME.
        #[serde(default = "default_frames")]
        #[schema(min_items = 1, max_items = 3, default = json!(["TEME", "ECEF"]))]
        pub frames: Vec<StateFrameName>,
    }
}

/// A frame an ephemeris gives its states in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
pub enum StateFrameName {
    /// True equator, mean equinox: SGP4's frame.
    #[serde(rename = "TEME")]
    Teme,
    /// Earth-fixed: the ITRF under `earth_orientation: iers`, the
    /// pseudo-Earth-fixed frame under `none`.
    #[serde(rename = "ECEF")]
    Ecef,
    /// The Geocentric Celestial Reference Frame: TEME turned to the CIO
    /// (GMST − ERA at UT1), then by the IAU 2006/2000A precession-nutation with
    /// the series' dX, dY: the GCRF of the IAU-76/FK5 reduction with the EOP
    /// corrections, within 5 cm (docs/conventions.md, "Frames").
    #[serde(rename = "GCRF")]
    Gcrf,
}

fn default_frames() -> Vec<StateFrameName> {
    vec![StateFrameName::Teme, StateFrameName::Ecef]
}

/// The frames of a request, each once.
fn state_frames(frames: &[StateFrameName]) -> Result<StateFrames, ApiError> {
    let mut asked = StateFrames { teme: false, ecef: false, gcrf: false };
    for (i, frame) in frames.iter().enumerate() {
        let slot = match frame {
            StateFrameName::Teme => &mut asked.teme,
            StateFrameName::Ecef => &mut asked.ecef,
            StateFrameName::Gcrf => &mut asked.gcrf,
        };
        if std::mem::replace(slot, true) {
            return Err(ApiError::invalid(InputError::at(format!("/frames/{i}"), format!("{frame:?} is asked twice"))));
        }
    }
    if frames.is_empty() {
        return Err(ApiError::invalid(InputError::at("/frames", "ask for at least one frame: TEME, ECEF or GCRF")));
    }
    Ok(asked)
}

offered_formats! {
    /// The encodings of an ephemeris.
    pub enum EphemerisFormat {
        /// CSV (RFC 4180), one record per point, the units in the header's names.
        Csv = "csv",
        /// CCSDS OEM 2.0 in KVN: the TEME states, time-ordered, each time once.
        Oem = "oem",
        /// KML: a `gx:Track` Google Earth plays on its time slider.
        Kml = "kml",
        /// CZML: a sampled, interpolated position CesiumJS animates.
        Czml = "czml",
    }
}

/// The range of a standard magnitude: brighter than any satellite to fainter
/// than any telescope sees.
const STANDARD_MAGNITUDE: std::ops::RangeInclusive<f64> = -30.0..=30.0;

/// One sample.
#[derive(Debug, Serialize, ToSchema)]
pub struct EphemerisPointDto {
    /// The time, RFC 3339 UTC.
    #[schema(format = DateTime)]
    pub time: String,
    /// With `TEME` in `frames` (the default): position in TEME, km.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub position_teme_km: Option<[f64; 3]>,
    /// With `TEME` in `frames`: velocity in TEME, km/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub velocity_teme_km_s: Option<[f64; 3]>,
    /// With `ECEF` in `frames` (the default): position in ECEF, km: ITRF under
    /// `earth_orientation: iers` (TEME turned by GMST at UT1 and by the polar
    /// motion), TEME turned by GMST at UTC under `none`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub position_ecef_km: Option<[f64; 3]>,
    /// With `ECEF` in `frames`: velocity in ECEF, relative to the rotating Earth, km/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub velocity_ecef_km_s: Option<[f64; 3]>,
    /// With `GCRF` in `frames`: position in the GCRF, km.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub position_gcrf_km: Option<[f64; 3]>,
    /// With `GCRF` in `frames`: velocity in the GCRF, km/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub velocity_gcrf_km_s: Option<[f64; 3]>,
    /// Latitude of the sub-satellite point, degrees (geodetic on WGS84, geocentric on the sphere).
    pub lat_deg: f64,
    /// Longitude of the sub-satellite point, degrees in [−180, 180).
    pub lon_deg: f64,
    /// Height above the ellipsoid (or sphere), km.
    pub alt_km: f64,
    /// With an observer: azimuth from north through east, degrees in [0, 360).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub azimuth_deg: Option<f64>,
    /// With an observer: elevation above the local horizontal, degrees; the
    /// apparent one with the observer's `refraction`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub elevation_deg: Option<f64>,
    /// With an observer's `refraction`: the geometric elevation, degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub geometric_elevation_deg: Option<f64>,
    /// With an observer: distance, km.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub range_km: Option<f64>,
    /// With an observer: rate of change of the distance, km/s (positive receding).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub range_rate_km_s: Option<f64>,
    /// How the satellite is lit: "sunlit" (the whole solar disc in view),
    /// "penumbra" or "umbra" (none of it), from `sunlit_fraction`.
    pub illumination: IlluminationName,
    /// The fraction of the solar disc the satellite sees past the Earth, in
    /// [0, 1] (the conical shadow of `earth_shadow`'s Earth and a spherical Sun).
    pub sunlit_fraction: f64,
    /// With an observer: the elevation of the Sun's centre there, topocentric and
    /// geometric (WGS84 or sphere up vector, no refraction), degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sun_elevation_deg: Option<f64>,
    /// With an observer: the angle at the satellite between the Sun and the
    /// observer, degrees in [0, 180].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub phase_angle_deg: Option<f64>,
    /// With an observer and `standard_magnitude`: the visual magnitude,
    /// standard_magnitude + 5 log10(range_km / 1000) − 2.5 log10((π − φ) cos φ + sin φ)
    /// with φ the phase angle; null in the umbra.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<f64>)]
    pub magnitude: Option<Option<f64>>,
    /// With an observer and `frequency_hz`: the Doppler of the link.
    #[serde(flatten)]
    pub doppler: DopplerDto,
    /// With an observer and `links`: each link's tuning, in the request's order.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub links: Option<Vec<LinkTuningDto>>,
}

impl EphemerisPointDto {
    /// The point, lit as `lit` says, its elevation bent by `refraction`;
    /// `magnitude` whether the request gave a standard magnitude; with
    /// `frequency_hz` its Doppler, with `links` their tunings; its states in
    /// the frames of `states`.
    pub fn new(
        p: &EphemerisPoint,
        lit: &Lighting,
        refraction: Refraction,
        magnitude: bool,
        frequency_hz: Option<f64>,
        links: Option<&Links>,
        states: PointStates,
    ) -> Self {
        let frames = states.frames;
        let teme = Some(p.teme).filter(|_| frames.teme);
        let ecef = Some(p.ecef).filter(|_| frames.ecef);
        let gcrf = states.gcrf.filter(|_| frames.gcrf);
        let elevations = p.look.map(|l| refraction.reported_deg(l.elevation_deg));
        Self {
            time: p.time.to_string(),
            position_teme_km: teme.map(|s| s.position_km.into()),
            velocity_teme_km_s: teme.map(|s| s.velocity_km_s.into()),
            position_ecef_km: ecef.map(|s| s.position_km.into()),
            velocity_ecef_km_s: ecef.map(|s| s.velocity_km_s.into()),
            position_gcrf_km: gcrf.map(|s| s.position_km.into()),
            velocity_gcrf_km_s: gcrf.map(|s| s.velocity_km_s.into()),
            lat_deg: p.subpoint.lat_deg,
            lon_deg: p.subpoint.lon_deg,
            alt_km: p.subpoint.alt_km,
            azimuth_deg: p.look.map(|l| l.azimuth_deg),
            elevation_deg: elevations.map(|(apparent, _)| apparent),
            geometric_elevation_deg: elevations.and_then(|(_, geometric)| geometric),
            range_km: p.look.map(|l| l.range_km),
            range_rate_km_s: p.look.map(|l| l.range_rate_km_s),
            illumination: lit.illumination.into(),
            sunlit_fraction: lit.sunlit_fraction,
            sun_elevation_deg: lit.seen.map(|s| s.sun_elevation_deg),
            phase_angle_deg: lit.seen.map(|s| s.phase_angle_deg),
            magnitude: lit.seen.filter(|_| magnitude).map(|s| s.magnitude),
            doppler: p.look.map(|l| DopplerDto::new(frequency_hz, l.range_rate_km_s)).unwrap_or_default(),
            links: p.look.zip(links).map(|(l, links)| links.tunings(l.range_rate_km_s)),
        }
    }
}

/// Which states a point gives: the frames asked, and its GCRF state where
/// GCRF is one of them.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PointStates {
    /// The frames asked.
    pub frames: StateFrames,
    /// The GCRF state.
    pub gcrf: Option<StateVector>,
}

/// The ephemeris.
#[derive(Debug, Serialize, ToSchema)]
pub struct EphemerisResponse {
    /// Which satellite.
    #[serde(flatten)]
    pub satellite: SatelliteHeader,
    /// The model used.
    pub model: ModelName,
    /// The Earth model used.
    pub earth: EarthName,
    /// The Earth orientation of the `_ecef` vectors and the look angles.
    #[serde(flatten)]
    pub orientation: OrientationUsed,
    /// Frame of the `_teme` vectors: always "TEME".
    pub frame: String,
    /// The frames of the points' states, as asked.
    pub frames: Vec<StateFrameName>,
    /// The samples, in the order of the grid or of `times`.
    pub points: Vec<EphemerisPointDto>,
}

/// What [`EphemerisResponse`] documents, written as its points are made.
#[derive(Serialize)]
#[serde(bound = "")]
struct EphemerisBody<I: Iterator<Item = EphemerisPointDto>> {
    #[serde(flatten)]
    satellite: SatelliteHeader,
    model: ModelName,
    earth: EarthName,
    #[serde(flatten)]
    orientation: OrientationUsed,
    frame: &'static str,
    frames: Vec<StateFrameName>,
    points: LazySeq<I>,
}

/// Working memory per sample, bytes: its time as text and as an instant, and
/// its TEME state.
const EPHEMERIS_SAMPLE_BYTES: u64 = 128;

/// An [`EphemerisRequest`] whose fields are checked.
struct CheckedEphemeris {
    times: Vec<Instant>,
    site: Option<Site>,
    refraction: Refraction,
    links: Option<Links>,
    frames: StateFrames,
}

impl EphemerisRequest {
    /// Checks the grid or the times against `limits`, then the observer.
    fn check(&self, limits: &Limits, orientation: EarthOrientation) -> Result<CheckedEphemeris, ApiError> {
        let times = self.times(limits.max_samples)?;
        let frames = state_frames(&self.frames)?;
        let (site, refraction) = match &self.observer {
            Some(observer) => {
                let (site, refraction) = observer.site("/observer", self.earth.into(), orientation)?;
                (Some(site), refraction)
            }
            None => (None, Refraction::None),
        };
        if let Some(m) = self.standard_magnitude {
            if !STANDARD_MAGNITUDE.contains(&m) {
                return Err(ApiError::invalid(InputError::at(
                    "/standard_magnitude",
                    format!("must be in [{}, {}], found {m}", STANDARD_MAGNITUDE.start(), STANDARD_MAGNITUDE.end()),
                )));
            }
            if self.observer.is_none() {
                return Err(ApiError::invalid(InputError::at(
                    "/standard_magnitude",
                    "a magnitude is seen from somewhere: give an observer too",
                )));
            }
        }
        check_frequency(self.frequency_hz, self.observer.is_some())?;
        let links = check_links(self.links.as_deref(), self.frequency_hz, self.observer.is_some())?;
        if links.is_some() && self.format != EphemerisFormat::Json {
            return Err(ApiError::invalid(InputError::at(
                "/format",
                "the links' tunings come in the JSON answer only: drop links, or ask for json",
            )));
        }
        Ok(CheckedEphemeris { times, site, refraction, links, frames })
    }

    fn times(&self, max_samples: u64) -> Result<Vec<Instant>, ApiError> {
        let max = usize::try_from(max_samples).unwrap_or(usize::MAX);
        match (&self.times, &self.start, &self.stop, self.step_s) {
            (Some(times), None, None, None) => {
                count_within(times.len(), max_samples, "/times", "times requested", "give at least one time")?;
                times.iter().enumerate().map(|(i, t)| parse_time(t, &format!("/times/{i}"))).collect()
            }
            (None, Some(start), Some(stop), Some(step_s)) => {
                let start = parse_time(start, "/start")?;
                let stop = parse_time(stop, "/stop")?;
                time_grid(start, stop, step_s, max).map_err(|e| {
                    let pointer = match e {
                        crate::time::GridError::BadStep { .. } => "/step_s",
                        crate::time::GridError::StopBeforeStart { .. } => "/stop",
                        crate::time::GridError::TooManySamples { .. } => "/step_s",
                    };
                    ApiError::grid(&e, pointer)
                })
            }
            (Some(_), ..) => Err(ApiError::invalid(InputError::at(
                "/times",
                "give either times or start, stop and step_s, not both",
            ))),
            (None, ..) => Err(ApiError::invalid(InputError::at("", "give start, stop and step_s, or times"))),
        }
    }
}

/// Compute an ephemeris.
///
/// States in TEME, Earth-fixed positions (ITRF: TEME rotated by GMST IAU-82
/// at UT1 and by the polar motion of the IERS series; with
/// `earth_orientation: none`, by GMST at UTC alone), with `frames` GCRF
/// states (IAU 2006/2000A with the series' dX, dY), sub-satellite latitude,
/// longitude and height, and, with an observer, look angles. Every point says how the satellite is lit (the
/// conical shadow of the WGS84 ellipsoid, or the sphere with `earth_shadow`,
/// and of the spherical apparent Sun), and
/// with an observer the Sun's elevation there, the phase angle and, given
/// `standard_magnitude`, the visual magnitude; with an observer and
/// `frequency_hz`, the Doppler factor, shift and corrected downlink and uplink
/// frequencies (approaching, ṙ < 0: received higher), or with `links` each
/// link's receiver and transmitter tuning. A decayed satellite (|r| < 6378.135 km) is a 422 naming
/// the first decayed time.
#[utoipa::path(
    post,
    path = "/v1/ephemeris",
    tag = "propagation",
    operation_id = "compute_ephemeris",
    request_body = EphemerisRequest,
    responses((status = 200, description = "The ephemeris, in the `format` asked for",
        headers(("Content-Disposition" = String, description = "With a format other than json: `attachment; filename=\"ephemeris-NORAD.csv\"` (or `.oem`, `.kml`, `.czml`)")),
        content(
            (EphemerisResponse = "application/json"),
            (Vec<crate::api::http::examples::CzmlPacket> = "application/vnd.cesium.czml+json", example = json!(crate::api::http::examples::ephemeris_czml())),
            (String = "text/csv", example = json!(crate::api::http::examples::EPHEMERIS_CSV_EXAMPLE)),
            (String = "text/plain", example = json!(crate::api::http::examples::EPHEMERIS_OEM_EXAMPLE)),
            (String = "application/vnd.google-earth.kml+xml", example = json!(crate::api::http::examples::ephemeris_kml())),
        ))),
)]
pub async fn compute_ephemeris(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<EphemerisRequest>,
) -> Result<Response, ApiError> {
    let orientation = state.orientation(request.earth_orientation);
    let shadow = state.shadow(request.earth_shadow);
    compute(&state, Pool::Own, move |job| {
        let CheckedEphemeris { mut times, site, refraction, links, frames } =
            request.check(job.limits(), orientation)?;
        let ordered = matches!(request.format, EphemerisFormat::Oem | EphemerisFormat::Kml | EphemerisFormat::Czml);
        if ordered {
            // An OEM's states come in increasing time order, each epoch once;
            // a track is drawn, and interpolated, in that order too, and
            // interpolation divides by the steps between samples.
            times.sort_unstable();
            times.dedup();
        }
        let (set, propagator) = request.source().propagator(job)?;
        let (first, last) = times.iter().fold((times[0], times[0]), |(lo, hi), &t| (lo.min(t), hi.max(t)));
        let n = times.len() as u64;
        let sun_nodes = SunTrack::node_count(first, last);
        // GCRF: exact per sample, or a track's nodes when fewer.
        let gcrf_nodes = GcrfTrack::node_count(first, last);
        let gcrf_track = frames.gcrf && gcrf_nodes < n;
        let gcrf_work = if frames.gcrf { Work::gcrf_rotations(n.min(gcrf_nodes)) } else { Work::default() };
        job.admit(
            propagator.sampling_work(n, first, last) + Work::evaluations(sun_nodes) + gcrf_work,
            n * EPHEMERIS_SAMPLE_BYTES + sun_nodes * SUN_NODE_BYTES,
            if request.times.is_some() { "/times" } else { "/step_s" },
            "ask for fewer samples (a longer step or fewer times), or times nearer the epoch",
        )?;
        let states = propagator
            .states(&times)
            .map_err(|e| ApiError::propagation(&e, if request.times.is_some() { "/times" } else { "/start" }))?;
        crate::api::http::metrics::propagations(times.len());
        let stem = format!("ephemeris-{}", set.norad_id());
        let earth = request.earth.into();
        let (standard_magnitude, frequency_hz) = (request.standard_magnitude, request.frequency_hz);
        let observer = site.is_some();
        // The rest of the chain runs as the points are written.
        let points = move |times: Vec<Instant>, states: Vec<StateVector>| {
            let sun = SunTrack::new(first, last);
            let track = gcrf_track.then(|| GcrfTrack::new(first, last));
            times.into_iter().zip(states).map(move |(time, teme)| {
                let point = point_from_state(time, teme, earth, orientation, site.as_ref());
                let lit = lighting(&point, &sun.at(time), shadow, site.as_ref(), standard_magnitude);
                let gcrf = frames.gcrf.then(|| gcrf_state(track.as_ref(), time, orientation, &teme));
                (point, lit, gcrf)
            })
        };
        Ok(match request.format {
            EphemerisFormat::Json => Encoded::json(EphemerisBody {
                satellite: SatelliteHeader::of(&set),
                model: request.model,
                earth: request.earth,
                orientation: OrientationUsed::over(orientation, first, last),
                frame: "TEME",
                frames: request.frames.clone(),
                points: LazySeq::new(points(times, states).map(move |(point, lit, gcrf)| {
                    let states = PointStates { frames, gcrf };
                    EphemerisPointDto::new(
                        &point,
                        &lit,
                        refraction,
                        standard_magnitude.is_some(),
                        frequency_hz,
                        links.as_ref(),
                        states,
                    )
                })),
            }),
            EphemerisFormat::Csv => {
                let magnitude = standard_magnitude.is_some();
                let columns = EphemerisColumns { observer, magnitude, frequency_hz, frames, refraction };
                Encoded::file(Format::Csv, &stem, move |out| csv::ephemeris(out, columns, points(times, states)))
            }
            EphemerisFormat::Oem => {
                let norad_id = set.norad_id().to_string();
                let name = set.name().unwrap_or(&norad_id).to_owned();
                let id = set.elements.international_designator.clone().unwrap_or(norad_id);
                let model = match request.model {
                    ModelName::Sgp4 => "SGP4",
                    ModelName::Kepler => "two-body (Kepler)",
                };
                let in_gcrf = frames.gcrf && !frames.teme;
                let (frame, states) = if in_gcrf {
                    let track = gcrf_track.then(|| GcrfTrack::new(first, last));
                    let gcrf =
                        times.iter().zip(&states).map(|(&t, teme)| gcrf_state(track.as_ref(), t, orientation, teme));
                    ("GCRF", gcrf.collect())
                } else {
                    ("TEME", states)
                };
                let comment = format!("{model} states in {frame} from the element set of epoch {}", set.epoch);
                let created = now();
                Encoded::file(Format::Oem, &stem, move |out| {
                    let object = OemObject { name: &name, id: &id, comment: &comment };
                    oem::ephemeris(out, &object, created, frame, &times, &states)
                })
            }
            EphemerisFormat::Kml | EphemerisFormat::Czml => {
                track_file(&request, orientation, &stem, set.name(), set.norad_id(), times, states)
            }
        })
    })
    .await
}

/// A TEME state in the GCRF at `time`, from `track` when there is one.
fn gcrf_state(
    track: Option<&GcrfTrack>,
    time: Instant,
    orientation: EarthOrientation,
    teme: &StateVector,
) -> StateVector {
    let rotation = track.map_or_else(|| GcrfRotation::at(time, orientation), |track| track.at(time, orientation));
    let (position_km, velocity_km_s) = rotation.state(&teme.position_km, &teme.velocity_km_s);
    StateVector { position_km, velocity_km_s }
}

/// The ephemeris as a track, in KML or else CZML: positions at the sorted `times`
/// (Earth-fixed, and geodetic for KML, on the request's Earth model), the
/// rest of the JSON point left out.
fn track_file(
    request: &EphemerisRequest,
    orientation: EarthOrientation,
    stem: &str,
    name: Option<&str>,
    norad_id: u64,
    times: Vec<Instant>,
    states: Vec<StateVector>,
) -> Encoded {
    let format = Format::from(request.format);
    let earth = request.earth.into();
    let name = name.map(str::to_owned);
    let mut data = Data::new();
    data.insert("norad_id".into(), norad_id.into());
    data.insert("model".into(), serde_json::json!(request.model));
    data.insert("earth".into(), serde_json::json!(request.earth));
    let used = OrientationUsed::of_times(orientation, &times);
    data.insert("earth_orientation".into(), serde_json::json!(used.earth_orientation));
    data.insert("eop".into(), serde_json::json!(used.eop));
    Encoded::file(format, stem, move |out| {
        let satellite = Satellite { name: name.as_deref(), norad_id };
        let points =
            times.iter().zip(states).map(|(&time, teme)| point_from_state(time, teme, earth, orientation, None));
        if format == Format::Kml {
            kml::ephemeris(out, satellite, &data, &times, points.map(|p| p.subpoint))
        } else {
            czml::ephemeris(out, satellite, &data, &times, points.map(|p| p.ecef.position_km))
        }
    })
}

/// The routes of this resource.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(compute_ephemeris))
}
