//! Geometry on the map: ground tracks (the thesis' View_SSP) and access-area
//! footprints (View_IAA), as GeoJSON geometries cut at the antimeridian.

pub mod footprint;
pub mod track;

/// A longitude/latitude pair in degrees, GeoJSON order.
pub type LonLat = [f64; 2];
