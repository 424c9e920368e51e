//! Answers in the formats other tools read: KML for Google Earth and CZML for
//! CesiumJS globes.
//!
//! Every encoder writes to an [`std::io::Write`] as it goes, taking its samples
//! from iterators where it can, so that an answer of the largest allowed size
//! never exists whole in memory.

pub mod czml;
pub mod kml;

use std::borrow::Cow;

use crate::shadow::Illumination;

/// The satellite an answer is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Satellite<'a> {
    /// Its name, if the element set had one.
    pub name: Option<&'a str>,
    /// NORAD catalog number.
    pub norad_id: u64,
}

impl Satellite<'_> {
    /// What to call it on a map: its name, or its catalog number when it has
    /// none (a two-line set).
    pub fn label(&self) -> Cow<'_, str> {
        match self.name {
            Some(name) if !name.trim().is_empty() => Cow::Borrowed(name),
            _ => Cow::Owned(format!("NORAD {}", self.norad_id)),
        }
    }
}

/// The lowercase name the JSON answers give an illumination state.
pub fn illumination_name(state: Illumination) -> &'static str {
    match state {
        Illumination::Sunlit => "sunlit",
        Illumination::Penumbra => "penumbra",
        Illumination::Umbra => "umbra",
    }
}

/// Named values shown beside a feature (KML `ExtendedData`, CZML
/// `properties`): the properties of the matching GeoJSON feature.
pub type Data = serde_json::Map<String, serde_json::Value>;

/// One line of a ground track: the parts of a path cut at ±180°, and the
/// illumination state of its samples when the track is split by it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackLine<'a> {
    /// The state, when the track is drawn one line per illumination state.
    pub illumination: Option<Illumination>,
    /// The parts, [longitude, latitude] degrees, each of two positions or more.
    pub parts: &'a [Vec<crate::geo::LonLat>],
}
