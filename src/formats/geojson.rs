//! GeoJSON (RFC 7946) answers written as they are made: feature collections
//! whose features come from an iterator, area geometries, and the catalog
//! positions' features written straight to bytes on the catalog's threads.

use std::io::Write;

use geojson::{Geometry, GeometryValue, JsonObject};
use rayon::prelude::*;
use serde::Serialize;

use super::csv::PositionRecord;
use super::{illumination_name, push_f64};
use crate::cancel::Cancel;
use crate::doppler::Doppler;
use crate::elements::CatalogEntry;
use crate::frames::Geodetic;
use crate::geo::footprint;
use crate::light::shadow::Illumination;

/// A sequence serialised from an iterator as it is written, so that an answer's
/// items never all exist at once.
pub struct LazySeq<I>(std::cell::RefCell<Option<I>>);

impl<I> LazySeq<I> {
    /// The items of `iter`, in order.
    pub fn new(iter: I) -> Self {
        Self(std::cell::RefCell::new(Some(iter)))
    }
}

impl<I> Serialize for LazySeq<I>
where
    I: Iterator,
    I::Item: Serialize,
{
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self.0.borrow_mut().take() {
            Some(iter) => serializer.collect_seq(iter),
            None => Err(serde::ser::Error::custom("a lazy sequence is written once")),
        }
    }
}

/// The geometry of an area drawn as polygons (each an exterior ring, closed,
/// counter-clockwise, then its holes, clockwise): a Polygon for one, a
/// MultiPolygon for several (an area cut at ±180°), none for none (an empty
/// area).
pub fn area_geometry(polygons: &[footprint::Polygon]) -> Option<Geometry> {
    match polygons {
        [] => None,
        [polygon] => Some(Geometry::new(GeometryValue::new_polygon(polygon.clone()))),
        _ => Some(Geometry::new(GeometryValue::new_multi_polygon(polygons.iter().cloned()))),
    }
}

/// A feature's properties from a `json!` object (anything else is none).
pub fn properties(value: serde_json::Value) -> Option<JsonObject> {
    match value {
        serde_json::Value::Object(map) => Some(map),
        _ => None,
    }
}

/// An RFC 7946 FeatureCollection whose features are written as they are made,
/// with foreign members beside them: the `geojson` crate's features, or
/// typed ones that write no JSON map of their own.
#[derive(Serialize)]
#[serde(bound = "")]
pub struct LazyFeatureCollection<I: Iterator<Item: Serialize>> {
    #[serde(rename = "type")]
    kind: &'static str,
    features: LazySeq<I>,
    #[serde(flatten)]
    foreign: JsonObject,
}

impl<I: Iterator<Item: Serialize>> LazyFeatureCollection<I> {
    /// The collection of `features`, with `foreign` members.
    pub fn new(features: I, foreign: JsonObject) -> Self {
        Self { kind: "FeatureCollection", features: LazySeq::new(features), foreign }
    }
}

/// Features of a positions answer one catalog thread writes at a time:
/// pieces of 25–50 KB, 64 for the whole catalog.
pub const FEATURES_PER_PIECE: usize = 128;

/// An upper bound on a position feature's JSON but for its name's: its keys,
/// two integers of at most 20 characters and twelve numbers of at most 24
/// come to 643 bytes.
pub const FEATURE_JSON_BYTES: u64 = 1024;

/// At most the bytes [`features_json`] writes of `entries`: each feature's,
/// and its name escaped, at most six bytes for each of its bytes.
pub fn features_json_bytes(entries: &[CatalogEntry]) -> u64 {
    let name_bytes = |entry: &CatalogEntry| entry.result.as_ref().ok().and_then(|set| set.name()).map_or(0, str::len);
    entries.iter().map(|entry| FEATURE_JSON_BYTES + 6 * name_bytes(entry) as u64).sum()
}

/// The JSON of the features of `record(0..places)` (those that have one), on
/// the catalog's threads, each piece [`FEATURES_PER_PIECE`] places of the
/// answer, each feature preceded by a comma; none once `cancel` is raised.
///
/// Each feature is what serde_json writes of the service's `PositionFeature` but
/// with the keys and punctuation copied as the constants they are: serde's
/// key escaping and token writes, on the one thread that writes the answer,
/// cost the overhead answer (twice the fields) more than its look angles.
pub fn features_json<'a>(
    places: usize,
    record: impl Fn(usize) -> Option<PositionRecord<'a>> + Sync,
    frequency_hz: Option<f64>,
    cancel: &Cancel,
) -> Vec<Vec<u8>> {
    (0..places.div_ceil(FEATURES_PER_PIECE))
        .into_par_iter()
        .map(|piece| {
            if cancel.is_cancelled() {
                return Vec::new();
            }
            let mut json = Vec::with_capacity(FEATURES_PER_PIECE * 512);
            for place in piece * FEATURES_PER_PIECE..places.min((piece + 1) * FEATURES_PER_PIECE) {
                if let Some(record) = record(place) {
                    json.push(b',');
                    push_feature(&mut json, record, frequency_hz);
                }
            }
            json
        })
        .collect()
}

/// Writes the FeatureCollection of the features in `pieces`
/// ([`features_json`]) with `foreign` members, as serde_json writes a
/// [`LazyFeatureCollection`] of them.
pub fn write_positions(out: &mut dyn Write, pieces: &[Vec<u8>], foreign: &JsonObject) -> std::io::Result<()> {
    out.write_all(br#"{"type":"FeatureCollection","features":["#)?;
    let mut pieces = pieces.iter().filter(|piece| !piece.is_empty());
    if let Some(first) = pieces.next() {
        out.write_all(&first[1..])?;
    }
    for piece in pieces {
        out.write_all(piece)?;
    }
    let mut json = vec![b']'];
    for (key, value) in foreign {
        json.push(b',');
        push_json(&mut json, key);
        json.push(b':');
        push_json(&mut json, value);
    }
    json.push(b'}');
    out.write_all(&json)
}

/// Appends what serde_json writes of the service's `PositionFeature` of
/// `record`, with the Doppler of a link at `frequency_hz`.
pub fn push_feature(json: &mut Vec<u8>, record: PositionRecord<'_>, frequency_hz: Option<f64>) {
    let (position, seen) = record.parts();
    let Geodetic { lat_deg, lon_deg, alt_km } = position.subpoint;
    json.extend_from_slice(br#"{"type":"Feature","geometry":{"type":"Point","coordinates":["#);
    push_number(json, lon_deg);
    json.push(b',');
    push_number(json, lat_deg);
    json.extend_from_slice(br#"]},"properties":{"index":"#);
    json.extend_from_slice(itoa::Buffer::new().format(position.index).as_bytes());
    json.extend_from_slice(br#","name":"#);
    push_json(json, &position.name);
    json.extend_from_slice(br#","norad_id":"#);
    json.extend_from_slice(itoa::Buffer::new().format(position.norad_id).as_bytes());
    push_field(json, br#","alt_km":"#, alt_km);
    if let Some(seen) = seen {
        let look = &seen.look;
        push_field(json, br#","azimuth_deg":"#, look.azimuth_deg);
        push_field(json, br#","elevation_deg":"#, look.elevation_deg);
        if let Some(geometric) = seen.geometric_elevation_deg {
            push_field(json, br#","geometric_elevation_deg":"#, geometric);
        }
        push_field(json, br#","range_km":"#, look.range_km);
        push_field(json, br#","range_rate_km_s":"#, look.range_rate_km_s);
        push_field(json, br#","sunlit_fraction":"#, seen.sunlit_fraction);
        json.extend_from_slice(br#","illumination":""#);
        json.extend_from_slice(illumination_name(Illumination::of(seen.sunlit_fraction)).as_bytes());
        json.push(b'"');
        if let Some(frequency_hz) = frequency_hz {
            let doppler = Doppler::new(frequency_hz, look.range_rate_km_s);
            push_field(json, br#","doppler_factor":"#, doppler.factor);
            push_field(json, br#","doppler_shift_hz":"#, doppler.shift_hz);
            push_field(json, br#","received_frequency_hz":"#, doppler.received_frequency_hz);
            push_field(json, br#","uplink_frequency_hz":"#, doppler.uplink_frequency_hz);
        }
    }
    json.extend_from_slice(b"}}");
}

/// Appends `key` (its comma, quotes and colon included) and `value`.
fn push_field(json: &mut Vec<u8>, key: &[u8], value: f64) {
    json.extend_from_slice(key);
    push_number(json, value);
}

/// Appends `value` as serde_json does: [`push_f64`]'s text, `null` for a
/// value that is not finite.
fn push_number(json: &mut Vec<u8>, value: f64) {
    if value.is_finite() {
        push_f64(json, value);
    } else {
        json.extend_from_slice(b"null");
    }
}

/// Appends `value` as serde_json writes it (strings escaped).
fn push_json(json: &mut Vec<u8>, value: &impl Serialize) {
    // A string, a name or a JSON value goes into a Vec without an error.
    let _ = serde_json::to_writer(json, value);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catalog::{CatalogPosition, CatalogSighting};
    use crate::frames::LookAngles;

    /// The memory admitted for a feature holds the longest there is: every
    /// number as long as an `f64` prints, the integers at their largest.
    #[test]
    fn the_longest_feature_is_within_its_bound() {
        let longest = -1.234_567_890_123_456_7e-300;
        assert_eq!(zmij::Buffer::new().format_finite(longest).len(), 24);
        let seen = CatalogSighting {
            position: CatalogPosition {
                index: usize::MAX,
                name: None,
                norad_id: u64::MAX,
                subpoint: Geodetic { lat_deg: longest, lon_deg: longest, alt_km: longest },
            },
            look: LookAngles {
                azimuth_deg: longest,
                elevation_deg: longest,
                range_km: longest,
                range_rate_km_s: longest,
            },
            geometric_elevation_deg: Some(longest),
            sunlit_fraction: longest,
        };
        let mut json = vec![b','];
        push_feature(&mut json, PositionRecord::Sighting(&seen), Some(longest));
        assert!(json.len() as u64 <= FEATURE_JSON_BYTES, "{}", json.len());
        assert!(json.len() > 600, "{}", String::from_utf8_lossy(&json));
    }

    /// Once the request is abandoned no feature is written.
    #[test]
    fn abandoned_positions_write_no_feature() {
        let cancel = Cancel::new();
        cancel.cancel();
        let position = CatalogPosition {
            index: 0,
            name: None,
            norad_id: 25544,
            subpoint: Geodetic { lat_deg: 0.0, lon_deg: 0.0, alt_km: 400.0 },
        };
        let pieces = features_json(1_000, |_| Some(PositionRecord::Position(&position)), None, &cancel);
        assert!(pieces.iter().all(Vec::is_empty));
    }
}
