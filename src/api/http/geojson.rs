//! GeoJSON (RFC 7946) answers: their media type, the schemas that document
//! them, and the FeatureCollection written as its features are made.

use serde::Serialize;
use utoipa::ToSchema;

/// The media type of GeoJSON (RFC 7946).
pub const GEO_JSON: &str = "application/geo+json";

/// The `type` of an RFC 7946 FeatureCollection.
#[derive(ToSchema)]
pub enum FeatureCollectionType {
    /// The only value.
    FeatureCollection,
}

/// The `type` of an RFC 7946 Feature.
#[derive(Serialize, ToSchema)]
pub enum FeatureType {
    /// The only value.
    Feature,
}

/// The `type` of a [`Point`].
#[derive(Serialize, ToSchema)]
pub enum PointType {
    /// The only value.
    Point,
}

/// The `type` of a [`MultiLineString`].
#[derive(ToSchema)]
pub enum MultiLineStringType {
    /// The only value.
    MultiLineString,
}

/// The `type` of a [`Polygon`].
#[derive(ToSchema)]
pub enum PolygonType {
    /// The only value.
    Polygon,
}

/// The `type` of a [`MultiPolygon`].
#[derive(ToSchema)]
pub enum MultiPolygonType {
    /// The only value.
    MultiPolygon,
}

// The geometry types below document what the `geojson` crate writes, so that
// generated clients get typed coordinates; a position is [longitude, latitude]
// in degrees (RFC 7946 §3.1.1), longitudes in [−180, 180].

/// An RFC 7946 Point (§3.1.2).
#[derive(Serialize, ToSchema)]
pub struct Point {
    /// Always "Point".
    pub r#type: PointType,
    /// [longitude, latitude], degrees.
    #[schema(min_items = 2, max_items = 2)]
    pub coordinates: [f64; 2],
}

/// An RFC 7946 MultiLineString (§3.1.5): lines of two or more positions.
#[derive(ToSchema)]
pub struct MultiLineString {
    /// Always "MultiLineString".
    pub r#type: MultiLineStringType,
    /// Lines × positions × [longitude, latitude], degrees.
    pub coordinates: Vec<Vec<[f64; 2]>>,
}

/// An RFC 7946 Polygon (§3.1.6): closed rings, the exterior counter-clockwise.
#[derive(ToSchema)]
pub struct Polygon {
    /// Always "Polygon".
    pub r#type: PolygonType,
    /// Rings × positions × [longitude, latitude], degrees; each ring's last
    /// position is its first.
    pub coordinates: Vec<Vec<[f64; 2]>>,
}

/// An RFC 7946 MultiPolygon (§3.1.7): an area cut at ±180°, one Polygon a side.
#[derive(ToSchema)]
pub struct MultiPolygon {
    /// Always "MultiPolygon".
    pub r#type: MultiPolygonType,
    /// Polygons × rings × positions × [longitude, latitude], degrees.
    pub coordinates: Vec<Vec<Vec<[f64; 2]>>>,
}

/// The geometry of an area: [`area_geometry`]'s Polygon or MultiPolygon.
#[derive(ToSchema)]
#[serde(untagged)]
pub enum Area {
    /// One polygon.
    Polygon(Polygon),
    /// Two, cut at ±180°.
    MultiPolygon(MultiPolygon),
}

/// The poles an area contains: one (it closes along that pole's latitude) or
/// both (the whole map less what the boundary encloses).
#[derive(ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum Pole {
    /// The North pole.
    North,
    /// The South pole.
    South,
    /// Both poles: the area is more than a hemisphere.
    Both,
}
