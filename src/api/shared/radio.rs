//! The Doppler fields of a sample with look angles, and the `frequency_hz` that asks for them.

use serde::Serialize;
use utoipa::ToSchema;

use crate::api::http::problem::{ApiError, InputError};
use crate::doppler::Doppler;

/// The highest `frequency_hz` accepted, Hz: 1 THz, past every radio and
/// millimetre-wave link (optical links have no use for a Doppler table in Hz).
pub const MAX_FREQUENCY_HZ: f64 = 1e12;

/// Checks a request's `frequency_hz`: positive, at most [`MAX_FREQUENCY_HZ`],
/// and asked with an observer (`has_observer`) to see the Doppler from.
///
/// # Errors
/// 422 at `/frequency_hz`.
pub fn check_frequency(frequency_hz: Option<f64>, has_observer: bool) -> Result<(), ApiError> {
    let Some(f) = frequency_hz else { return Ok(()) };
    // JSON has no NaN or infinity; the bound keeps f·ṙ/c finite all the same.
    if !(f > 0.0 && f <= MAX_FREQUENCY_HZ) {
        return Err(ApiError::invalid(InputError::at(
            "/frequency_hz",
            format!("must be positive and at most {MAX_FREQUENCY_HZ:e} Hz, found {f}"),
        )));
    }
    if !has_observer {
        return Err(ApiError::invalid(InputError::at(
            "/frequency_hz",
            "a Doppler shift is seen from a station: give an observer too",
        )));
    }
    Ok(())
}

/// A sample's Doppler fields, present when the request gave `frequency_hz`.
#[derive(Debug, Default, Serialize, ToSchema)]
pub struct DopplerDto {
    /// With `frequency_hz`: 1 − ṙ/c, the factor the downlink is received with
    /// (above 1 while the satellite approaches, ṙ < 0).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub doppler_factor: Option<f64>,
    /// With `frequency_hz`: −f·ṙ/c, Hz; positive while the satellite approaches.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub doppler_shift_hz: Option<f64>,
    /// With `frequency_hz`: f + doppler_shift_hz, what the station receives of
    /// a downlink transmitted at f, Hz (higher while approaching).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub received_frequency_hz: Option<f64>,
    /// With `frequency_hz`: f / (1 − ṙ/c), what the station transmits so that
    /// the satellite hears f, Hz (lower while approaching).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub uplink_frequency_hz: Option<f64>,
}

impl DopplerDto {
    /// The fields at range rate `range_rate_km_s` for `frequency_hz`; none without one.
    pub fn new(frequency_hz: Option<f64>, range_rate_km_s: f64) -> Self {
        frequency_hz.map_or_else(Self::default, |f| Doppler::new(f, range_rate_km_s).into())
    }
}

impl From<Doppler> for DopplerDto {
    fn from(d: Doppler) -> Self {
        Self {
            doppler_factor: Some(d.factor),
            doppler_shift_hz: Some(d.shift_hz),
            received_frequency_hz: Some(d.received_frequency_hz),
            uplink_frequency_hz: Some(d.uplink_frequency_hz),
        }
    }
}
