//! The stations of a pass search: one `observer`, or several `observers`, each
//! with an id the answer names its passes by.

use serde::Deserialize;
use utoipa::ToSchema;

use crate::api::http::problem::{ApiError, InputError};
use crate::api::shared::observer::{Observer, elevation_mask, station_struct};
use crate::api::shared::source::EarthName;
use crate::frames::Site;
use crate::passes::{Horizon, Rotator};

/// The longest station id, characters.
pub const MAX_STATION_ID_CHARS: usize = 64;

station_struct! {
    /// One station of a search over several.
    #[derive(Debug, Clone, Deserialize, ToSchema)]
    #[serde(deny_unknown_fields)]
    #[schema(example = json!({"id": "porto-alegre", "lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10, "min_elevation_deg": 5}))]
    pub struct Station {
        /// The station's name, 1 to 64 characters, unique in the request: the
        /// `station_id` of its passes.
        #[schema(min_length = 1, max_length = 64)]
        pub id: String,
        /// This station's least elevation, degrees in [0, 90]; the request's
        /// `min_elevation_deg` when absent.
        #[serde(default)]
        #[schema(minimum = 0.0, maximum = 90.0)]
        pub min_elevation_deg: Option<f64>,
    }
}

/// A station, checked.
#[derive(Debug, Clone)]
pub struct CheckedStation {
    /// Its id; `None` for the single `observer`.
    pub id: Option<String>,
    /// Where it is.
    pub site: Site,
    /// What a pass must clear there.
    pub horizon: Horizon,
    /// Its rotator.
    pub rotator: Option<Rotator>,
}

impl CheckedStation {
    /// The pointer of the station's `rotator`: the `index`th of `observers`,
    /// or the single `observer`.
    pub fn rotator_pointer(&self, index: usize) -> String {
        match self.id {
            Some(_) => format!("/observers/{index}/rotator"),
            None => "/observer/rotator".to_owned(),
        }
    }
}

/// Refuses the stations' rotators where the answer has no tracks to command:
/// 422 at the first, saying `why`.
///
/// # Errors
/// 422 at the first station's `rotator`.
pub fn refuse_rotators(stations: &[CheckedStation], why: &str) -> Result<(), ApiError> {
    match stations.iter().position(|s| s.rotator.is_some()) {
        Some(i) => Err(ApiError::invalid(InputError::at(stations[i].rotator_pointer(i), why))),
        None => Ok(()),
    }
}

/// Checks the stations of a search: exactly one of `observer` and `observers`;
/// ranges, masks (the request's `min_elevation_deg` for a station without its
/// own), at most `max_stations`, ids non-empty, at most
/// [`MAX_STATION_ID_CHARS`] and unique. The sites are on `earth`, and see
/// satellites through `orientation`.
///
/// # Errors
/// 422 at the offending field's pointer.
pub fn check_stations(
    observer: Option<&Observer>,
    observers: Option<&[Station]>,
    earth: EarthName,
    orientation: crate::eop::EarthOrientation,
    min_elevation_deg: f64,
    max_stations: u64,
) -> Result<Vec<CheckedStation>, ApiError> {
    let stations = match (observer, observers) {
        (Some(observer), None) => {
            let (site, horizon) = observer.station(earth, orientation, min_elevation_deg)?;
            let rotator = observer.rotator("/observer")?;
            return Ok(vec![CheckedStation { id: None, site, horizon, rotator }]);
        }
        (None, Some(stations)) => stations,
        (Some(_), Some(_)) => {
            return Err(ApiError::invalid(InputError::at("/observers", "give either observer or observers, not both")));
        }
        (None, None) => {
            return Err(ApiError::invalid(InputError::at(
                "/observer",
                "give the station: observer, or observers (a list, each with an id)",
            )));
        }
    };
    elevation_mask(min_elevation_deg, "/min_elevation_deg")?;
    if stations.is_empty() || stations.len() as u64 > max_stations {
        return Err(ApiError::invalid(InputError::at(
            "/observers",
            format!("give 1 to {max_stations} stations, found {}", stations.len()),
        )));
    }
    let mut checked: Vec<CheckedStation> = Vec::with_capacity(stations.len());
    let mut seen = std::collections::HashMap::with_capacity(stations.len());
    for (i, station) in stations.iter().enumerate() {
        let id_pointer = format!("/observers/{i}/id");
        let chars = station.id.chars().count();
        if station.id.trim().is_empty() || chars > MAX_STATION_ID_CHARS {
            return Err(ApiError::invalid(InputError::at(
                id_pointer,
                format!("a station id has 1 to {MAX_STATION_ID_CHARS} characters, not all blank; found {chars}"),
            )));
        }
        if let Some(first) = seen.insert(station.id.as_str(), i) {
            return Err(ApiError::invalid(InputError::at(
                id_pointer,
                format!("duplicate station id {:?}: /observers/{first}/id has it already", station.id),
            )));
        }
        let pointer = format!("/observers/{i}");
        station.location().validate(&pointer)?;
        let least = match station.min_elevation_deg {
            Some(least) => elevation_mask(least, &format!("{pointer}/min_elevation_deg"))?,
            None => min_elevation_deg,
        };
        checked.push(CheckedStation {
            id: Some(station.id.clone()),
            site: station.location().site(earth.into()).with_orientation(orientation),
            horizon: station.sky().horizon(&pointer, least)?,
            rotator: station.rotator(&pointer)?,
        });
    }
    Ok(checked)
}
