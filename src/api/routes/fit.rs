//! `POST /v1/fit`: SGP4 mean elements fitted to states, the inverse of an ephemeris.

use axum::extract::State;
use axum::response::Response;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;
use utoipa_axum::{router::OpenApiRouter, routes};

use crate::api::AppState;
use crate::api::http::body::ApiJson;
use crate::api::http::problem::{ApiError, InputError};
use crate::api::runtime::compute::{Encoded, Pool, compute};
use crate::api::shared::request::request;
use crate::api::shared::source::{OmmField, count_within};
use crate::api::shared::time::{optional_time, parse_time};
use crate::elements::write::{omm_json, tle_lines};
use crate::elements::{ElementSet, parse_omm, parse_tle};
use crate::eop::EarthOrientation;
use crate::fit::{FitError, FitRequest as LibraryFit, Sample, check_samples, fit, fit_work};
use crate::frames::{EarthRotation, GcrfRotation, GcrfTrack, Vector};
use crate::time::Instant;
use crate::work::Work;

/// The most iterations a fit may ask for.
const MAX_ITERATIONS: u32 = 50;

fn default_iterations() -> u32 {
    25
}

request! {
    /// A fit: `states` in a frame, and optionally a `prior` element set to
    /// start from and to take the object's identity from.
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
        /// and at most max_samples.
        pub states: Vec<StateSample>,
        /// The frame of `states`: `TEME`, `GCRF` or `ITRF` (the ITRF under
        /// `earth_orientation: iers`, the pseudo-Earth-fixed frame under `none`).
        #[serde(default)]
        pub frame: FitFrame,
        /// The element set to start from (`tle` or `omm`); without it the
        /// fit starts from the osculating elements of the state nearest the epoch.
        #[serde(default)]
        pub prior: Option<Prior>,
        /// The fitted elements' epoch (RFC 3339); the last state's time when absent.
        #[serde(default)]
        #[schema(format = DateTime)]
        pub epoch: Option<String>,
        /// Whether B* is fitted; by default when the states span 12 h or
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
    pub position_km: [f64; 3],
    /// Velocity, km/s, in the request's `frame` (for an ITRF state, relative
    /// to the rotating Earth); only the first guess uses it.
    #[serde(default)]
    pub velocity_km_s: Option<[f64; 3]>,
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
    /// RMS of the position residuals, km.
    pub rms_km: f64,
    /// RMS of the residuals along the fitted orbit's radial, in-track and
    /// cross-track directions, km.
    pub rms_ric_km: [f64; 3],
    /// The largest position residual, km.
    pub max_residual_km: f64,
    /// The iterations made.
    pub iterations: u32,
    /// Always true: a fit that does not converge is a 422.
    pub converged: bool,
    /// The covariance of the fitted unknowns.
    pub covariance: Option<CovarianceDto>,
    /// With `residuals: true`, each state's residual, fitted − given, TEME km.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub residuals_km: Option<Vec<[f64; 3]>>,
    /// The frame of the states given.
    pub frame: FitFrame,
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

/// Working memory per state, bytes: its residuals and Jacobian rows.
const FIT_SAMPLE_BYTES: u64 = 512;

impl FitRequestDto {
    /// The states in TEME, the epoch (to the microsecond, which the OMM's
    /// epoch keeps) and the prior, checked.
    fn check(
        &self,
        max_samples: u64,
        orientation: EarthOrientation,
    ) -> Result<(Vec<Sample>, Instant, Option<ElementSet>), ApiError> {
        count_within(self.states.len(), max_samples, "/states", "states", "give at least 3 states")?;
        if !(1..=MAX_ITERATIONS).contains(&self.max_iterations) {
            return Err(ApiError::invalid(InputError::at(
                "/max_iterations",
                format!("must be in [1, {MAX_ITERATIONS}], found {}", self.max_iterations),
            )));
        }
        let mut samples = Vec::with_capacity(self.states.len());
        for (i, state) in self.states.iter().enumerate() {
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
        let last = samples[samples.len() - 1].time;
        let epoch = optional_time(self.epoch.as_deref(), "/epoch")?.unwrap_or(last);
        let epoch = Instant::from_unix_nanos(epoch.unix_nanos().div_euclid(1_000) * 1_000);
        let (year, _) = epoch.year_and_day();
        if !(1957..=2056).contains(&year) {
            return Err(ApiError::invalid(InputError::at("/epoch", "must fall in 1957-2056, the years a TLE writes")));
        }
        let span_days =
            (last.seconds_since(samples[0].time) / 86_400.0).max(epoch.seconds_since(samples[0].time).abs() / 86_400.0);
        if span_days > 30.0 {
            return Err(ApiError::invalid(InputError::at(
                "/states",
                format!("the states and the epoch span {span_days:.1} days: SGP4 elements fit at most 30"),
            )));
        }
        self.to_teme(&mut samples, orientation);
        let prior = match &self.prior {
            None => None,
            Some(prior) => Some(prior.element_set()?),
        };
        if let Some(id) = self.norad_id
            && id > 999_999_999
        {
            return Err(ApiError::invalid(InputError::at("/norad_id", "must be in [0, 999999999]")));
        }
        Ok((samples, epoch, prior))
    }

    /// The samples turned from the request's frame into TEME.
    fn to_teme(&self, samples: &mut [Sample], orientation: EarthOrientation) {
        let (first, last) = (samples[0].time, samples[samples.len() - 1].time);
        let track = (self.frame == FitFrame::Gcrf).then(|| GcrfTrack::new(first, last));
        for sample in samples {
            let v = sample.velocity_km_s.unwrap_or_default();
            let (r, v) = match (self.frame, &track) {
                (FitFrame::Teme, _) => continue,
                (FitFrame::Gcrf, Some(track)) => {
                    track.at(sample.time, orientation).state_in_teme(&sample.position_km, &v)
                }
                (FitFrame::Gcrf, None) => {
                    GcrfRotation::at(sample.time, orientation).state_in_teme(&sample.position_km, &v)
                }
                (FitFrame::Itrf, _) => {
                    EarthRotation::at(sample.time, orientation).state_in_teme(&sample.position_km, &v)
                }
            };
            sample.position_km = r;
            sample.velocity_km_s = sample.velocity_km_s.map(|_| v);
        }
    }
}

/// Fit SGP4 mean elements to states.
///
/// Least squares (Levenberg–Marquardt) on the positions: the mean motion,
/// the equinoctial elements, the mean longitude and, with `fit_bstar`, B*,
/// at `epoch`, starting from the `prior` or from the osculating elements of
/// the state nearest the epoch (docs/conventions.md, "Fitting"). The answer
/// is the set as OMM and TLE, the RMS overall and in radial, in-track and
/// cross-track, the covariance and, with `residuals`, each residual. Too few
/// states, states out of order or twice at one time, a bad prior, and a fit
/// that does not converge within `max_iterations` are each a 422 that says
/// which.
#[utoipa::path(post, path = "/v1/fit", tag = "elements", operation_id = "fit_elements",
    request_body = FitRequestDto, responses((status = 200, description = "The fitted element set", body = FitResponse)))]
pub async fn fit_elements(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<FitRequestDto>,
) -> Result<Response, ApiError> {
    let orientation = state.orientation(request.earth_orientation);
    compute(&state, Pool::Own, move |job| {
        let (samples, epoch, prior) = request.check(job.limits().max_samples, orientation)?;
        let n = samples.len() as u64;
        let span_s = samples[samples.len() - 1].time.seconds_since(samples[0].time);
        let fit_bstar = request.fit_bstar.unwrap_or(span_s >= 43_200.0);
        let (first, last) = (samples[0].time, samples[samples.len() - 1].time);
        let frames_work = match request.frame {
            FitFrame::Gcrf => Work::gcrf_rotations(GcrfTrack::node_count(first, last)),
            _ => Work::evaluations(n),
        };
        job.admit(
            fit_work(samples.len(), request.max_iterations, fit_bstar) + frames_work,
            n * FIT_SAMPLE_BYTES,
            "/states",
            "give fewer states or a lower max_iterations",
        )?;
        let library = LibraryFit {
            samples: &samples,
            epoch,
            fit_bstar,
            prior: prior.as_ref(),
            max_iterations: request.max_iterations,
        };
        let mut fitted = fit(&library, &job.cancel()).map_err(|e| fit_error(&e))?;
        crate::api::http::metrics::propagations(usize::try_from(fitted.propagations).unwrap_or(usize::MAX));
        if !fitted.converged {
            return Err(ApiError::invalid(InputError::at(
                "/max_iterations",
                format!(
                    "the fit did not converge in {} iterations (RMS {:.3} km): give a prior element set near \
                     the states, more iterations, or states that one SGP4 orbit can follow",
                    fitted.iterations, fitted.rms_km
                ),
            )));
        }
        rename(&request, &mut fitted.set.elements);
        let covariance = fitted.covariance.as_ref().map(|c| CovarianceDto {
            parameters: fitted.parameters.clone(),
            matrix: c.row_iter().map(|row| row.iter().copied().collect()).collect(),
        });
        Ok(Encoded::json(FitResponse {
            omm: omm_json(&fitted.set),
            tle: tle_lines(&fitted.set).map(|[line1, line2]| format!("{line1}\n{line2}")),
            rms_km: fitted.rms_km,
            rms_ric_km: fitted.rms_ric_km,
            max_residual_km: fitted.max_residual_km,
            iterations: fitted.iterations,
            converged: fitted.converged,
            covariance,
            residuals_km: request.residuals.then(|| fitted.residuals_km.iter().map(|&d| d.into()).collect()),
            frame: request.frame,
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

/// A fit's error as a 422 naming the states.
fn fit_error(error: &FitError) -> ApiError {
    match error {
        // Whoever compute() answers (on a timeout) gets its own 503.
        FitError::Cancelled => ApiError::unavailable(error.to_string(), 1),
        FitError::OutOfOrder { index } => {
            ApiError::invalid(InputError::at(format!("/states/{index}/time"), error.to_string()))
        }
        _ => ApiError::invalid(InputError::at("/states", error.to_string())),
    }
}

/// The routes of this resource.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(fit_elements))
}
