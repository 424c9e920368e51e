//! The routes, one file per route family named after its URL: the handler
//! and its own request and response types.

pub mod attitude;
pub mod catalog_passes;
pub mod conjunctions;
pub mod eclipses;
pub mod elements;
pub mod ephemeris;
pub mod fit;
pub mod footprint;
pub mod ground_track;
pub mod orbit;
pub mod passes;
pub mod positions;
pub mod service;
pub mod sky;
pub mod terminator;
pub mod track_stream;
