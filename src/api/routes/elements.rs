//! `POST /v1/elements`: the thesis' Extract_Orbit.

use axum::extract::State;
use axum::response::Response;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;
use utoipa_axum::{router::OpenApiRouter, routes};

use crate::api::AppState;
use crate::api::http::body::ApiJson;
use crate::api::http::problem::ApiError;
use crate::api::runtime::compute::{Encoded, Pool, compute};
use crate::api::shared::header::SatelliteHeader;
use crate::api::shared::request::request;
use crate::api::shared::source::{HasOrbitSource, ISS_2008};
use crate::elements::ElementSet;
use crate::work::Work;

request! {
    /// An element set to read.
    #[derive(Debug, Deserialize, ToSchema)]
    #[schema(example = json!({
        "tle": ISS_2008
    }))]
    pub struct ElementsRequest {
        source: orbit,
        groups: [],
    }
}

/// The element set's mean elements and the quantities derived from them.
#[derive(Debug, Serialize, ToSchema)]
pub struct ElementsResponse {
    /// Which satellite.
    #[serde(flatten)]
    pub satellite: SatelliteHeader,
    /// U, C or S.
    pub classification: String,
    /// COSPAR international designator, e.g. 1998-067A.
    pub international_designator: Option<String>,
    /// The epoch, RFC 3339 UTC.
    #[schema(format = DateTime)]
    pub epoch: String,
    /// The epoch's four-digit year.
    pub epoch_year: i32,
    /// The epoch's day of year with fraction (1.0 = January 1, 0h UTC).
    pub epoch_day: f64,
    /// Mean motion, revolutions per day.
    pub mean_motion_rev_per_day: f64,
    /// First derivative of the mean motion divided by 2, rev/day² (as in the TLE).
    pub mean_motion_dot: f64,
    /// Second derivative of the mean motion divided by 6, rev/day³ (as in the TLE).
    pub mean_motion_ddot: f64,
    /// B* drag term, 1/Earth radii.
    pub bstar: f64,
    /// Ephemeris type (0 for SGP4 element sets).
    pub ephemeris_type: u8,
    /// Element set number.
    pub element_set_number: u64,
    /// Revolution number at epoch.
    pub revolution_number: u64,
    /// Inclination, degrees (TEME).
    pub inclination_deg: f64,
    /// Right ascension of the ascending node, degrees (TEME).
    pub raan_deg: f64,
    /// Eccentricity.
    pub eccentricity: f64,
    /// Argument of perigee, degrees.
    pub arg_perigee_deg: f64,
    /// Mean anomaly, degrees.
    pub mean_anomaly_deg: f64,
    /// Semi-major axis from the mean motion by Kepler's third law,
    /// a = (μ/(2πn/86400)²)^(1/3), μ = 398600.4418 km³/s², km.
    pub semi_major_axis_km: f64,
    /// Period 1440/n, minutes.
    pub period_min: f64,
    /// Apogee altitude a(1 + e) − 6378.137 km, km.
    pub apogee_altitude_km: f64,
    /// Perigee altitude a(1 − e) − 6378.137 km, km.
    pub perigee_altitude_km: f64,
    /// Whether SGP4 uses its deep-space branch (SDP4): period ≥ 225 min.
    pub deep_space: bool,
    /// The thesis' KE vector, in its order: [a km, e, RAAN °, i °, ω °, M °, epoch year, epoch day].
    pub ke: [f64; 8],
}

impl From<&ElementSet> for ElementsResponse {
    fn from(set: &ElementSet) -> Self {
        let e = &set.elements;
        Self {
            satellite: SatelliteHeader::of(set),
            classification: set.classification().to_string(),
            international_designator: e.international_designator.clone(),
            epoch: set.epoch.to_string(),
            epoch_year: set.epoch_year,
            epoch_day: set.epoch_day,
            mean_motion_rev_per_day: e.mean_motion,
            mean_motion_dot: e.mean_motion_dot,
            mean_motion_ddot: e.mean_motion_ddot,
            bstar: e.drag_term,
            ephemeris_type: e.ephemeris_type,
            element_set_number: e.element_set_number,
            revolution_number: e.revolution_number,
            inclination_deg: e.inclination,
            raan_deg: e.right_ascension,
            eccentricity: e.eccentricity,
            arg_perigee_deg: e.argument_of_perigee,
            mean_anomaly_deg: e.mean_anomaly,
            semi_major_axis_km: set.semi_major_axis_km(),
            period_min: set.period_min(),
            apogee_altitude_km: set.apogee_altitude_km(),
            perigee_altitude_km: set.perigee_altitude_km(),
            deep_space: set.deep_space(),
            ke: set.ke(),
        }
    }
}

/// Read an element set (Extract_Orbit).
///
/// Parses a TLE, 3LE or OMM object and returns its mean elements, the semi-major
/// axis from Kepler's third law, period, apogee and perigee altitudes and the
/// thesis' KE vector. With `strict: true` (the default) TLE lines must be
/// column-exact with valid checksums; errors name the line, the columns, the
/// field, what was found and what was expected.
#[utoipa::path(
    post,
    path = "/v1/elements",
    tag = "elements",
    operation_id = "compute_elements",
    request_body = ElementsRequest,
    responses((status = 200, description = "The element set", body = ElementsResponse)),
)]
pub async fn compute_elements(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<ElementsRequest>,
) -> Result<Response, ApiError> {
    compute(&state, Pool::Own, move |job| {
        job.admit(Work::default(), 0, "", "")?;
        let set = request.source().element_set()?;
        Ok(Encoded::json(ElementsResponse::from(&set)))
    })
    .await
}

/// The routes of this resource.
pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(compute_elements))
}
