//! `POST /v1/fit`: SGP4 mean elements fitted to states or to stations'
//! observations, the inverse of an ephemeris.

use axum::extract::State;
use axum::response::Response;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;
use utoipa_axum::{router::OpenApiRouter, routes};

use crate::api::AppState;
use crate::api::http::body::ApiJson;
use crate::api::http::problem::{ApiError, InputError};
use crate::api::runtime::compute::{Encoded, Pool, compute};
use crate::api::shared::observer::Location;
use crate::api::shared::request::request;
use crate::api::shared::source::{OmmField, count_within};
use crate::api::shared::time::{optional_time, parse_time};
use crate::config::Limits;
use crate::elements::write::{omm_json, tle_lines};
use crate::elements::{ElementSet, parse_omm, parse_tle};
use crate::eop::EarthOrientation;
use crate::fit::{
    FitData, FitError, FitRequest as LibraryFit, Observation, Sample, Sigma, StateFrame, Station, check_samples, fit,
    fit_work, into_teme,
};
use crate::formats::oem::read as read_oem;
use crate::frames::{Earth, Vector};
use crate::time::Instant;

/// The most iterations a fit may ask for.
const MAX_ITERATIONS: u32 = 50;

fn default_iterations() -> u32 {
    25
}

request! {
    /// A fit: `states` in a frame, or stations' `observations`, and a `prior`
    /// element set to start from (optional for states) whose identity the
    /// fitted set keeps.
    #[derive(Debug, Deserialize, ToSchema)]
    #[schema(example = json!({
        "frame": "TEME",
        "states": [
            {"time": "2023-07-05T03:00:00Z", "position_km": [4997.638, 2201.371, 4036.843]},
            {"time": "2023-07-05T03:10:00Z", "position_km": [4047.392, 5371.769, 972.01]},
            {"time": "2023-07-05T03:20:00Z", "position_km": [1314.102, 6176.032, -2522.442]},
            {"time": "2023-07-05T03:30:00Z", "position_km": [-1997.554, 4265.662, -4905.956]}
        ],
        "name": "ISS (ZARYA)", "norad_id": 25544
    }))]
    pub struct FitRequestDto {
        source: none,
        groups: [orientation],
        /// The states, in increasing time order, each time once; at least 3
        /// and at most max_samples. Exactly one of `states`, `oem` and
        /// `observations`.
        #[serde(default)]
        pub states: Option<Vec<StateSample>>,
        /// A CCSDS OEM (KVN or XML text) instead of `states`: its states, of
        /// every segment, in its `REF_FRAME` (TEME, GCRF, ICRF, EME2000 or an
        /// ITRF), `CENTER_NAME` EARTH, `TIME_SYSTEM` UTC, TAI, TT or GPS.
        #[serde(default)]
        pub oem: Option<String>,
        /// One entry per station: where it is and what it measured; at most
        /// max_stations, with max_samples observations in all.
        #[serde(default)]
        pub observations: Option<Vec<StationObservations>>,
        /// The frame of `states`: `TEME` (the default), `GCRF`, `EME2000` or
        /// `ITRF` (the ITRF under `earth_orientation: iers`, the
        /// pseudo-Earth-fixed frame under `none`). With `oem`, its REF_FRAME;
        /// a `frame` given must agree with it.
        #[serde(default)]
        pub frame: Option<FitFrame>,
        /// The element set to start from (`tle` or `omm`); required with
        /// `observations`; without it a fit to states starts from the
        /// osculating elements of the state nearest the epoch.
        #[serde(default)]
        pub prior: Option<Prior>,
        /// The fitted elements' epoch (RFC 3339); the last state's (or
        /// observation's) time when absent.
        #[serde(default)]
        #[schema(format = DateTime)]
        pub epoch: Option<String>,
        /// Whether B* is fitted; by default when the data span 12 h or
        /// more. Otherwise B* stays the prior's (0 without one).
        #[serde(default)]
        pub fit_bstar: Option<bool>,
        /// The most iterations, in [1, 50].
        #[serde(default = "default_iterations")]
        #[schema(default = 25, minimum = 1, maximum = 50)]
        pub max_iterations: u32,
        /// The NORAD number of the fitted set, in [0, 999999999]; the prior's, else 0.
        #[serde(default)]
        pub norad_id: Option<u64>,
        /// Its name; the prior's when absent.
        #[serde(default)]
        pub name: Option<String>,
        /// Its international designator (`2024-001A`); the prior's when absent.
        #[serde(default)]
        pub international_designator: Option<String>,
        /// Whether the answer lists each state's residual.
        #[serde(default)]
        pub residuals: bool,
    }
}

/// One state to fit.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct StateSample {
    /// The time, RFC 3339.
    #[schema(format = DateTime)]
    pub time: String,
    /// Position, km, in the request's `frame`.
    #[serde(deserialize_with = "crate::api::http::body::numbers")]
    #[schema(min_items = 3, max_items = 3)]
    pub position_km: [f64; 3],
    /// Velocity, km/s, in the request's `frame` (for an ITRF state, relative
    /// to the rotating Earth); only the first guess uses it.
    #[serde(default, deserialize_with = "crate::api::http::body::optional_numbers")]
    #[schema(min_items = 3, max_items = 3)]
    pub velocity_km_s: Option<[f64; 3]>,
}

/// One station's observations.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct StationObservations {
    /// Where the station is (WGS84).
    pub observer: Location,
    /// Its observations, in increasing time order, each time once.
    pub samples: Vec<ObservationSample>,
    /// The nominal downlink frequency, Hz, whose received frequencies
    /// `frequency_hz` gives, in (0, 1e12].
    #[serde(default)]
    pub nominal_frequency_hz: Option<f64>,
    /// The standard deviations of its measurements.
    #[serde(default)]
    pub sigma: Option<SigmaDto>,
}

/// One observation: any of its measurements, geometric (no refraction, no
/// light time) as `/v1/ephemeris` gives them from the same observer without
/// `refraction`.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ObservationSample {
    /// The time, RFC 3339.
    #[schema(format = DateTime)]
    pub time: String,
    /// Azimuth from north through east, degrees in [0, 360].
    #[serde(default)]
    pub azimuth_deg: Option<f64>,
    /// Elevation, degrees in [−90, 90].
    #[serde(default)]
    pub elevation_deg: Option<f64>,
    /// Range, km (> 0).
    #[serde(default)]
    pub range_km: Option<f64>,
    /// Range rate, km/s (positive receding), |ṙ| < 20.
    #[serde(default)]
    pub range_rate_km_s: Option<f64>,
    /// The received frequency of the downlink at `nominal_frequency_hz`, Hz.
    #[serde(default)]
    pub frequency_hz: Option<f64>,
}

/// Standard deviations, each > 0; the defaults in brackets.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SigmaDto {
    /// Azimuth (as an arc, Δaz cos el) and elevation, degrees [0.01].
    #[serde(default)]
    pub angle_deg: Option<f64>,
    /// Range, km [0.01].
    #[serde(default)]
    pub range_km: Option<f64>,
    /// Range rate, km/s [0.001].
    #[serde(default)]
    pub range_rate_km_s: Option<f64>,
    /// Received frequency, Hz [10].
    #[serde(default)]
    pub frequency_hz: Option<f64>,
}

/// The frame of the states.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
pub enum FitFrame {
    /// SGP4's true equator, mean equinox.
    #[default]
    #[serde(rename = "TEME")]
    Teme,
    /// The Geocentric Celestial Reference Frame.
    #[serde(rename = "GCRF")]
    Gcrf,
    /// Earth-fixed.
    #[serde(rename = "ITRF")]
    Itrf,
    /// The mean equator and equinox of J2000.0: the GCRF turned by the
    /// frame bias (23 mas).
    #[serde(rename = "EME2000")]
    Eme2000,
}

impl FitFrame {
    /// The frame of an OEM's `REF_FRAME`.
    fn of_oem(name: &str) -> Option<Self> {
        match name {
            "TEME" => Some(Self::Teme),
            "GCRF" | "ICRF" => Some(Self::Gcrf),
            "EME2000" => Some(Self::Eme2000),
            _ if name.starts_with("ITRF") => Some(Self::Itrf),
            _ => None,
        }
    }
}

/// The element set a fit starts from: exactly one of `tle` and `omm`.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Prior {
    /// A TLE (two lines, or three with a name).
    #[serde(default)]
    pub tle: Option<String>,
    /// A CelesTrak OMM JSON object.
    #[serde(default)]
    #[schema(schema_with = crate::api::http::openapi::omm_schema)]
    pub omm: Option<OmmField>,
}

impl Prior {
    /// The prior's set.
    fn element_set(&self) -> Result<ElementSet, ApiError> {
        match (&self.tle, &self.omm) {
            (Some(tle), None) => parse_tle(tle, true).map_err(|e| ApiError::element_set("/prior/tle", &e)),
            (None, Some(OmmField::Object(object))) => {
                parse_omm(object).map_err(|e| ApiError::element_set("/prior/omm", &e))
            }
            (None, Some(_)) => {
                Err(ApiError::invalid(InputError::at("/prior/omm", "give the prior's OMM as one JSON object")))
            }
            _ => Err(ApiError::invalid(InputError::at("/prior", "give exactly one of tle and omm"))),
        }
    }
}

/// The fitted set and how well it fits.
#[derive(Debug, Serialize, ToSchema)]
pub struct FitResponse {
    /// The fitted set as a CelesTrak OMM JSON object, which every satrack
    /// endpoint takes as `omm`; its values unrounded.
    #[schema(value_type = Object)]
    pub omm: serde_json::Value,
    /// The fitted set as TLE lines 1 and 2 with their checksums (their columns
    /// round the values); null when a value does not fit them.
    pub tle: Option<String>,
    /// For states: RMS of the position residuals, km.
    pub rms_km: Option<f64>,
    /// For states: RMS of the residuals along the fitted orbit's radial,
    /// in-track and cross-track directions, km.
    pub rms_ric_km: Option<[f64; 3]>,
    /// For states: the largest position residual, km.
    pub max_residual_km: Option<f64>,
    /// For observations: the residuals' RMS of each kind the observations
    /// have, in its unit; and `weighted`, the RMS of all in standard deviations.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rms_by_kind: Option<RmsByKind>,
    /// The iterations made.
    pub iterations: u32,
    /// Always true: a fit that does not converge is a 422.
    pub converged: bool,
    /// The covariance of the fitted unknowns.
    pub covariance: Option<CovarianceDto>,
    /// With `residuals: true`, each state's residual, fitted − given, TEME km.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub residuals_km: Option<Vec<[f64; 3]>>,
    /// The frame of the states given (TEME for observations).
    pub frame: FitFrame,
}

/// The RMS of each kind of an observation fit's residuals.
#[derive(Debug, Serialize, ToSchema)]
pub struct RmsByKind {
    /// Azimuth (as an arc) and elevation, degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub angle_deg: Option<f64>,
    /// Range, km.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub range_km: Option<f64>,
    /// Range rate, km/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub range_rate_km_s: Option<f64>,
    /// Received frequency, Hz.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frequency_hz: Option<f64>,
    /// All residuals over their standard deviations.
    pub weighted: f64,
}

/// A covariance with the names of its rows and columns.
#[derive(Debug, Serialize, ToSchema)]
pub struct CovarianceDto {
    /// The unknowns, in order: `mean_motion_rev_day`, the equinoctial `f`,
    /// `g`, `h`, `k`, `mean_longitude_rad`, and `bstar` when fitted.
    pub parameters: Vec<&'static str>,
    /// The matrix, row by row.
    pub matrix: Vec<Vec<f64>>,
}

/// Working memory per sample or measurement, bytes: its residuals and Jacobian rows.
const FIT_SAMPLE_BYTES: u64 = 512;

/// What a checked request fits: states (in TEME once checked) given in a
/// frame, or observations.
enum Data {
    States(Vec<Sample>, FitFrame),
    Observations(Vec<Station>),
}

/// A [`FitRequestDto`] whose fields are checked: the data in TEME, the
/// epoch (to the microsecond, which the OMM's epoch keeps), the prior, and
/// the data's first and last times.
struct CheckedFit {
    data: Data,
    epoch: Instant,
    prior: Option<ElementSet>,
    first: Instant,
    last: Instant,
    /// The field the data came in: `/states`, `/oem` or `/observations`.
    pointer: &'static str,
}

impl FitRequestDto {
    fn check(&self, limits: &Limits, orientation: EarthOrientation) -> Result<CheckedFit, ApiError> {
        if !(1..=MAX_ITERATIONS).contains(&self.max_iterations) {
            return Err(ApiError::invalid(InputError::at(
                "/max_iterations",
                format!("must be in [1, {MAX_ITERATIONS}], found {}", self.max_iterations),
            )));
        }
        let sources = [self.states.is_some(), self.oem.is_some(), self.observations.is_some()];
        if sources.iter().filter(|&&given| given).count() != 1 {
            return Err(ApiError::invalid(InputError::at("", "give exactly one of states, oem and observations")));
        }
        let (data, first, last, pointer) = match (&self.states, &self.oem, &self.observations) {
            (Some(states), ..) => {
                let samples = self.samples(states, limits.max_samples)?;
                let (first, last) = (samples[0].time, samples[samples.len() - 1].time);
                (Data::States(samples, self.frame.unwrap_or_default()), first, last, "/states")
            }
            (None, Some(oem), None) => {
                let (samples, frame) = self.oem_samples(oem, limits.max_samples)?;
                let (first, last) = (samples[0].time, samples[samples.len() - 1].time);
                (Data::States(samples, frame), first, last, "/oem")
            }
            (None, None, Some(observations)) => {
                let stations = self.stations(observations, limits, orientation)?;
                let times = || stations.iter().flat_map(|s| s.observations.iter().map(|o| o.time));
                let (Some(first), Some(last)) = (times().min(), times().max()) else {
                    return Err(ApiError::invalid(InputError::at("/observations", "give at least one observation")));
                };
                (Data::Observations(stations), first, last, "/observations")
            }
            _ => unreachable!("exactly one source, checked above"),
        };
        let epoch = optional_time(self.epoch.as_deref(), "/epoch")?.unwrap_or(last);
        let epoch = Instant::from_unix_nanos(epoch.unix_nanos().div_euclid(1_000) * 1_000);
        let (year, _) = epoch.year_and_day();
        if !(1957..=2056).contains(&year) {
            return Err(ApiError::invalid(InputError::at("/epoch", "must fall in 1957-2056, the years a TLE writes")));
        }
        let span_days = (last.seconds_since(first) / 86_400.0).max(epoch.seconds_since(first).abs() / 86_400.0);
        if span_days > 30.0 {
            return Err(ApiError::invalid(InputError::at(
                pointer,
                format!("the data and the epoch span {span_days:.1} days: SGP4 elements fit at most 30"),
            )));
        }
        let data = match data {
            Data::States(mut samples, frame) => {
                into_teme(&mut samples, frame.into(), orientation);
                Data::States(samples, frame)
            }
            observations => observations,
        };
        let prior = self.prior.as_ref().map(Prior::element_set).transpose()?;
        if let Some(id) = self.norad_id
            && id > 999_999_999
        {
            return Err(ApiError::invalid(InputError::at("/norad_id", "must be in [0, 999999999]")));
        }
        Ok(CheckedFit { data, epoch, prior, first, last, pointer })
    }

    /// The states, checked, in the request's frame and in their order (which
    /// [`check_samples`] checks).
    fn samples(&self, states: &[StateSample], max_samples: u64) -> Result<Vec<Sample>, ApiError> {
        count_within(states.len(), max_samples, "/states", "states", "give at least 3 states")?;
        let mut samples = Vec::with_capacity(states.len());
        for (i, state) in states.iter().enumerate() {
            let time = parse_time(&state.time, &format!("/states/{i}/time"))?;
            let position = Vector::from(state.position_km);
            let radius = position.norm();
            if !(radius.is_finite() && (6_000.0..=1.0e6).contains(&radius)) {
                return Err(ApiError::invalid(InputError::at(
                    format!("/states/{i}/position_km"),
                    format!("|r| = {radius} km: an Earth orbit's position is 6000-1000000 km from the centre"),
                )));
            }
            let velocity = state.velocity_km_s.map(Vector::from);
            if let Some(v) = velocity
                && !(v.norm().is_finite() && v.norm() < 20.0)
            {
                return Err(ApiError::invalid(InputError::at(
                    format!("/states/{i}/velocity_km_s"),
                    "|v| must be below 20 km/s",
                )));
            }
            samples.push(Sample { time, position_km: position, velocity_km_s: velocity });
        }
        check_samples(&samples).map_err(|e| fit_error(&e))?;
        Ok(samples)
    }

    /// The stations and their observations, checked (their order is the
    /// fit's to check).
    fn stations(
        &self,
        entries: &[StationObservations],
        limits: &Limits,
        orientation: EarthOrientation,
    ) -> Result<Vec<Station>, ApiError> {
        count_within(entries.len(), limits.max_stations, "/observations", "stations", "give at least one station")?;
        let total: usize = entries.iter().map(|e| e.samples.len()).sum();
        count_within(total, limits.max_samples, "/observations", "observations", "give at least one observation")?;
        let mut stations = Vec::with_capacity(entries.len());
        for (k, entry) in entries.iter().enumerate() {
            let at = |field: &str| format!("/observations/{k}/{field}");
            entry.observer.validate(&at("observer"))?;
            if let Some(f) = entry.nominal_frequency_hz
                && !(f > 0.0 && f <= 1e12)
            {
                return Err(ApiError::invalid(InputError::at(at("nominal_frequency_hz"), "must be in (0, 1e12] Hz")));
            }
            let sigma = entry.sigma.as_ref().map_or(Ok(Sigma::default()), |s| s.checked(&at("sigma")))?;
            let mut observations = Vec::with_capacity(entry.samples.len());
            for (i, sample) in entry.samples.iter().enumerate() {
                let at = |field: &str| format!("/observations/{k}/samples/{i}/{field}");
                let observation = Observation {
                    time: parse_time(&sample.time, &at("time"))?,
                    azimuth_deg: sample.azimuth_deg,
                    elevation_deg: sample.elevation_deg,
                    range_km: sample.range_km,
                    range_rate_km_s: sample.range_rate_km_s,
                    frequency_hz: sample.frequency_hz,
                };
                let ranges = [
                    ("azimuth_deg", sample.azimuth_deg, 0.0, 360.0),
                    ("elevation_deg", sample.elevation_deg, -90.0, 90.0),
                    ("range_km", sample.range_km, 1e-3, 1e6),
                    ("range_rate_km_s", sample.range_rate_km_s, -20.0, 20.0),
                    ("frequency_hz", sample.frequency_hz, 1e-3, 1e12),
                ];
                for (field, value, min, max) in ranges {
                    if let Some(value) = value
                        && !(min..=max).contains(&value)
                    {
                        return Err(ApiError::invalid(InputError::at(at(field), format!("must be in [{min}, {max}]"))));
                    }
                }
                if observation.measurements() == 0 {
                    return Err(ApiError::invalid(InputError::at(at("time"), "an observation without a measurement")));
                }
                observations.push(observation);
            }
            stations.push(Station {
                site: entry.observer.site(Earth::Wgs84).with_orientation(orientation),
                observations,
                sigma,
                nominal_frequency_hz: entry.nominal_frequency_hz,
            });
        }
        Ok(stations)
    }

    /// An OEM's states and frame, checked as `states` are.
    fn oem_samples(&self, text: &str, max_samples: u64) -> Result<(Vec<Sample>, FitFrame), ApiError> {
        let oem = read_oem(text).map_err(|e| ApiError::invalid(InputError::at("/oem", e.to_string())))?;
        let frame = FitFrame::of_oem(&oem.frame).ok_or_else(|| {
            ApiError::invalid(InputError::at(
                "/oem",
                format!("REF_FRAME {}: give states in TEME, GCRF, ICRF, EME2000 or an ITRF", oem.frame),
            ))
        })?;
        if let Some(asked) = self.frame
            && asked != frame
        {
            return Err(ApiError::invalid(InputError::at(
                "/frame",
                format!("the OEM's REF_FRAME is {}: drop frame, or give the same", oem.frame),
            )));
        }
        count_within(oem.states.len(), max_samples, "/oem", "states", "give at least 3 states")?;
        let samples: Vec<Sample> = oem
            .states
            .iter()
            .map(|s| Sample { time: s.time, position_km: s.position_km, velocity_km_s: Some(s.velocity_km_s) })
            .collect();
        if let Some(i) = samples.iter().position(|s| !(6_000.0..=1.0e6).contains(&s.position_km.norm())) {
            return Err(ApiError::invalid(InputError::at("/oem", format!("state {i}: |r| is not 6000-1000000 km"))));
        }
        check_samples(&samples).map_err(|e| ApiError::invalid(InputError::at("/oem", e.to_string())))?;
        Ok((samples, frame))
    }
}

impl From<FitFrame> for StateFrame {
    fn from(frame: FitFrame) -> Self {
        match frame {
            FitFrame::Teme => Self::Teme,
            FitFrame::Gcrf => Self::Gcrf,
            FitFrame::Eme2000 => Self::Eme2000,
            FitFrame::Itrf => Self::Itrf,
        }
    }
}

impl SigmaDto {
    /// The standard deviations, the defaults where absent; each > 0.
    fn checked(&self, pointer: &str) -> Result<Sigma, ApiError> {
        let default = Sigma::default();
        let mut sigma = default;
        for (field, value, slot) in [
            ("angle_deg", self.angle_deg, &mut sigma.angle_deg),
            ("range_km", self.range_km, &mut sigma.range_km),
            ("range_rate_km_s", self.range_rate_km_s, &mut sigma.range_rate_km_s),
            ("frequency_hz", self.frequency_hz, &mut sigma.frequency_hz),
        ] {
            if let Some(value) = value {
                if !(value > 0.0 && value <= 1e9) {
                    return Err(ApiError::invalid(InputError::at(format!("{pointer}/{field}"), "must be in (0, 1e9]")));
                }
                *slot = value;
            }
        }
        Ok(sigma)
    }
}

/// Fit SGP4 mean elements to states or to stations' observations.
///
/// Least squares (Levenberg–Marquardt): the mean motion, the equinoctial
/// elements, the mean longitude and, with `fit_bstar`, B*, at `epoch`, to
/// the positions of `states` (TEME, GCRF or ITRF), or to the azimuths,
/// elevations, ranges, range rates and received frequencies of
/// `observations` over their standard deviations, starting from the
/// `prior` (for states, without one, from the osculating elements of the
/// state nearest the epoch; docs/conventions.md, "Fitting"). The answer is
/// the set as OMM and TLE; for states the RMS overall and in radial,
/// in-track and cross-track, for observations the RMS of each kind; the
/// covariance and, with `residuals`, each state's residual. Too few states or
/// measurements, samples out of order or twice at one time, a bad prior,
/// and a fit that does not converge within `max_iterations` are each a 422
/// that says which.
#[utoipa::path(post, path = "/v1/fit", tag = "elements", operation_id = "fit_elements",
    request_body = FitRequestDto, responses((status = 200, description = "The fitted element set", body = FitResponse)))]
pub async fn fit_elements(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<FitRequestDto>,
) -> Result<Response, ApiError> {
    let orientation = state.orientation(request.earth_orientation);
    compute(&state, Pool::Own, move |job| {
        let CheckedFit { data, epoch, prior, first, last, pointer } = request.check(job.limits(), orientation)?;
        // The states' turn into TEME is done: at most 30 days of them, so at
        // most 244 GCRF nodes (GcrfTrack) or one Earth rotation a state.
        let (data, frame) = match &data {
            Data::States(samples, frame) => (FitData::States(samples), *frame),
            Data::Observations(stations) => (FitData::Observations(stations), FitFrame::Teme),
        };
        let n = data.propagations() as u64;
        let fit_bstar = request.fit_bstar.unwrap_or(last.seconds_since(first) >= 43_200.0);
        job.admit(
            fit_work(data.propagations(), request.max_iterations, fit_bstar),
            n.saturating_mul(FIT_SAMPLE_BYTES),
            pointer,
            "give fewer samples or a lower max_iterations",
        )?;
        let library =
            LibraryFit { data, epoch, fit_bstar, prior: prior.as_ref(), max_iterations: request.max_iterations };
        let mut fitted = fit(&library, &job.cancel()).map_err(|e| fit_error(&e))?;
        crate::api::http::metrics::propagations(usize::try_from(fitted.propagations).unwrap_or(usize::MAX));
        if !fitted.converged {
            return Err(ApiError::invalid(InputError::at(
                "/max_iterations",
                format!(
                    "the fit did not converge in {} iterations (RMS {:.3} {}): give a prior element set near \
                     the data, more iterations, or data that one SGP4 orbit can follow",
                    fitted.iterations,
                    fitted.rms,
                    if fitted.positions.is_some() { "km" } else { "standard deviations" }
                ),
            )));
        }
        rename(&request, &mut fitted.set.elements);
        let covariance = fitted.covariance.as_ref().map(|c| CovarianceDto {
            parameters: fitted.parameters.clone(),
            matrix: c.row_iter().map(|row| row.iter().copied().collect()).collect(),
        });
        let positions = fitted.positions.as_ref();
        Ok(Encoded::json(FitResponse {
            omm: omm_json(&fitted.set),
            tle: tle_lines(&fitted.set).map(|[line1, line2]| format!("{line1}\n{line2}")),
            rms_km: positions.map(|p| p.rms_km),
            rms_ric_km: positions.map(|p| p.rms_ric_km),
            max_residual_km: positions.map(|p| p.max_residual_km),
            rms_by_kind: fitted.observations.map(|k| RmsByKind {
                angle_deg: k.angle_deg,
                range_km: k.range_km,
                range_rate_km_s: k.range_rate_km_s,
                frequency_hz: k.frequency_hz,
                weighted: fitted.rms,
            }),
            iterations: fitted.iterations,
            converged: fitted.converged,
            covariance,
            residuals_km: positions
                .filter(|_| request.residuals)
                .map(|p| p.residuals_km.iter().map(|&d| d.into()).collect()),
            frame,
        }))
    })
    .await
}

/// The request's name, NORAD number and designator on `elements`.
fn rename(request: &FitRequestDto, elements: &mut sgp4::Elements) {
    if let Some(name) = &request.name {
        elements.object_name = Some(name.clone());
    }
    if let Some(id) = request.norad_id {
        elements.norad_id = id;
    }
    if let Some(designator) = &request.international_designator {
        elements.international_designator = Some(designator.clone());
    }
}

/// A fit's error as a 422 naming its field.
fn fit_error(error: &FitError) -> ApiError {
    let pointer = match error {
        // Whoever compute() answers (on a timeout) gets its own 503.
        FitError::Cancelled => return ApiError::unavailable(error.to_string(), 1),
        FitError::OutOfOrder { station: None, index } => format!("/states/{index}/time"),
        FitError::OutOfOrder { station: Some(k), index } => format!("/observations/{k}/samples/{index}/time"),
        FitError::NoNominalFrequency { station } => format!("/observations/{station}/nominal_frequency_hz"),
        FitError::NoPrior => "/prior".into(),
        FitError::TooFewMeasurements { .. } => "/observations".into(),
        FitError::TooFewSamples { .. } | FitError::NoFirstGuess(_) | FitError::FirstGuess(_) => "/states".into(),
    };
    ApiError::invalid(InputError::at(pointer, error.to_string()))
}

/// The routes of this resource.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(fit_elements))
}
