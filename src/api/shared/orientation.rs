//! The Earth orientation of an answer: what `earth_orientation` a request
//! took ([`crate::api::AppState::orientation`]) and what the answer says of
//! the series' values it used ([`EopName`]).

use serde::Serialize;
use utoipa::ToSchema;

use crate::config::EarthOrientationName;
use crate::eop::{EarthOrientation, EopStatus};
use crate::time::Instant;

/// How the Earth orientation of an answer was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum EopName {
    /// `earth_orientation: none`: UT1 = UTC, no polar motion.
    None,
    /// Every time of the answer lies within the series' measured days.
    Measured,
    /// Some lie within its predictions (the year after the last measured day).
    Predicted,
    /// Some lie before its first day or past its last: the nearest values
    /// were held.
    Extrapolated,
}

impl EopName {
    /// The worst status of the times from `first` to `last` under
    /// `orientation` (a series' status changes only at its ends and at its
    /// last measured day, so the ends of the span decide).
    pub fn over(orientation: EarthOrientation, first: Instant, last: Instant) -> Self {
        match orientation {
            EarthOrientation::None => Self::None,
            EarthOrientation::Iers(series) => match series.status(first).max(series.status(last)) {
                EopStatus::Measured => Self::Measured,
                EopStatus::Predicted => Self::Predicted,
                EopStatus::Extrapolated => Self::Extrapolated,
            },
        }
    }

    /// The worst status of `times` (any order); `measured` for none at all.
    pub fn of_times(orientation: EarthOrientation, times: &[Instant]) -> Self {
        match (times.iter().min(), times.iter().max(), orientation) {
            (_, _, EarthOrientation::None) => Self::None,
            (Some(&first), Some(&last), _) => Self::over(orientation, first, last),
            _ => Self::Measured,
        }
    }
}

/// The Earth orientation an answer followed, in its header.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, ToSchema)]
pub struct OrientationUsed {
    /// The request's `earth_orientation`, or the server's default.
    pub earth_orientation: EarthOrientationName,
    /// How the series' values were found for the answer's times.
    pub eop: EopName,
}

impl OrientationUsed {
    /// For the times from `first` to `last`.
    pub fn over(orientation: EarthOrientation, first: Instant, last: Instant) -> Self {
        Self { earth_orientation: name(orientation), eop: EopName::over(orientation, first, last) }
    }

    /// For `times` (any order).
    pub fn of_times(orientation: EarthOrientation, times: &[Instant]) -> Self {
        Self { earth_orientation: name(orientation), eop: EopName::of_times(orientation, times) }
    }
}

/// The request-side name of `orientation`.
fn name(orientation: EarthOrientation) -> EarthOrientationName {
    match orientation {
        EarthOrientation::None => EarthOrientationName::None,
        EarthOrientation::Iers(_) => EarthOrientationName::Iers,
    }
}
