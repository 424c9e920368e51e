//! What every answer about one satellite begins with: which satellite
//! ([`SatelliteHeader`]), and for an answer over a window, its span ([`Span`]).
//! Responses flatten them, so their fields sit at the top of the answer.

use serde::Serialize;
use utoipa::ToSchema;

use crate::elements::ElementSet;
use crate::time::Instant;

/// Which satellite an answer is of.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct SatelliteHeader {
    /// The element set's name (a 3LE's name line, an OMM's OBJECT_NAME), or
    /// null when it has none.
    #[schema(required = true)]
    pub name: Option<String>,
    /// The NORAD catalog number (Alpha-5 numbers decoded: T0000 = 270000).
    pub norad_id: u64,
}

impl SatelliteHeader {
    /// The header of `set`'s satellite.
    pub fn of(set: &ElementSet) -> Self {
        Self { name: set.name().map(str::to_owned), norad_id: set.norad_id() }
    }
}

/// The span of time an answer covers.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct Span {
    /// Its start, RFC 3339.
    #[schema(format = DateTime)]
    pub start: String,
    /// Its end, RFC 3339.
    #[schema(format = DateTime)]
    pub stop: String,
}

impl Span {
    /// From `start` to `stop`.
    pub fn new(start: Instant, stop: Instant) -> Self {
        Self { start: start.to_string(), stop: stop.to_string() }
    }
}
