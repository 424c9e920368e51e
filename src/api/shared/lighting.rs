//! Light on a request: how a satellite is lit, and the Sun and brightness
//! limits of a visible-pass search.

use serde::Serialize;

use utoipa::ToSchema;

use crate::api::http::problem::{ApiError, InputError};
use crate::light::shadow::Illumination;

/// How a satellite is lit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum IlluminationName {
    /// The whole solar disc is in view (sunlit fraction 1).
    Sunlit,
    /// Part of it is (strictly between 0 and 1).
    Penumbra,
    /// None of it is (0).
    Umbra,
}

impl From<Illumination> for IlluminationName {
    fn from(state: Illumination) -> Self {
        match state {
            Illumination::Sunlit => Self::Sunlit,
            Illumination::Penumbra => Self::Penumbra,
            Illumination::Umbra => Self::Umbra,
        }
    }
}

/// The bound on `standard_magnitude`: far beyond any satellite's (the ISS is
/// −1.8, the faintest catalogued a dozen or so), but finite.
const STANDARD_MAGNITUDE_LIMIT: f64 = 30.0;

/// Checks a pass request's `max_sun_elevation_deg` and `standard_magnitude`.
///
/// # Errors
/// 422 naming the field.
pub fn check_lighting(max_sun_elevation_deg: f64, standard_magnitude: Option<f64>) -> Result<(), ApiError> {
    if !(-90.0..=90.0).contains(&max_sun_elevation_deg) {
        return Err(ApiError::invalid(InputError::at(
            "/max_sun_elevation_deg",
            format!("must be in [-90, 90] degrees, found {max_sun_elevation_deg}"),
        )));
    }
    let limit = STANDARD_MAGNITUDE_LIMIT;
    match standard_magnitude {
        Some(m) if !(-limit..=limit).contains(&m) => Err(ApiError::invalid(InputError::at(
            "/standard_magnitude",
            format!("must be in [-{limit}, {limit}], found {m}"),
        ))),
        _ => Ok(()),
    }
}

/// The default Sun limit of a visible pass: civil twilight's end.
pub fn default_max_sun_elevation() -> f64 {
    -6.0
}

/// Working memory per node of the Sun's track, bytes.
pub const SUN_NODE_BYTES: u64 = 24;
