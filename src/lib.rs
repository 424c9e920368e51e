//! # satrack
//!
//! Satellite tracking and pointing: element sets in; orbital elements, orbit
//! geometry, ground tracks, access areas, look angles, passes and attitude
//! solutions out. This crate is the domain library, free of any web stack; the
//! HTTP service (`src/api`, behind the default `server` feature) is a thin shell
//! around it.
//!
//! ## Modules
//! * [`constants`]: the Earth and gravity constants (WGS84, WGS72, μ, the Earth's
//!   rotation rate), each with its source.
//! * [`elements`]: TLE, 3LE and OMM (JSON, CCSDS KVN and XML, CelesTrak CSV)
//!   parsing with precise errors (the thesis' Extract_Orbit).
//! * [`time`]: UTC instants, Julian dates, GMST (IAU-82).
//! * [`eop`]: the IERS Earth orientation series (UT1 − UTC, polar motion)
//!   compiled in, newer IERS files, and their values at any instant.
//! * [`propagate`]: SGP4/SDP4 (WGS72, AFSPC mode) and the thesis' two-body model
//!   behind one interface, with the decay check.
//! * [`frames`]: TEME → ECEF → WGS84 geodetic or the thesis' spherical Earth, and
//!   topocentric look angles.
//! * [`ephemeris`]: the whole chain per sample, with look angles from a site.
//! * [`doppler`]: the Doppler factor, shift and corrected frequencies of a
//!   downlink and an uplink, from the range rate.
//! * [`geo`]: ground tracks cut at the antimeridian (View_SSP) and access-area
//!   footprints for an elevation mask (View_IAA).
//! * [`orbit`]: one revolution in TEME and its reference circle (View_Orbit).
//! * [`attitude`]: pointing the boresight at a ground target (Attitude_Estimation).
//! * [`passes`]: AOS, TCA and LOS over a station, each pass's visibility by
//!   eye (windows, shadow entry and exit), and tracking tables from AOS to LOS
//!   with the fastest azimuth turn.
//! * [`search`]: the search step of an orbit's events, and root finding and
//!   maximisation on a bracket.
//! * [`catalog`]: whole catalogs, positions at one time (and what a station
//!   sees of them) or passes over stations, on all cores (whichever rayon pool the caller runs them in).
//! * [`light`]: the apparent Sun and Moon, the Earth's shadow and eclipses, a
//!   satellite's visual magnitude, and the night side with its twilight bands.
//! * [`formats`]: answers in the formats other tools read (CSV, CCSDS OEM,
//!   iCalendar, GeoJSON, KML and CZML), written as they are made.
//! * [`work`]: the cost of a computation, estimated before it starts.
//! * [`cancel`]: the token that stops a computation once started.
//!
//! ## Conventions
//! Units are in the names (`_km`, `_km_s`, `_deg`, `_rad`, `_m`, `_s`,
//! `_min`); the frames, the times and the models are set out in the
//! repository's docs/conventions.md.
#![deny(missing_docs)]

pub mod attitude;
pub mod cancel;
pub mod catalog;
pub mod conjunction;
pub mod constants;
pub mod doppler;
pub mod elements;
pub mod eop;
pub mod ephemeris;
pub mod fit;
pub mod formats;
pub mod frames;
pub mod geo;
pub mod light;
pub mod orbit;
pub mod passes;
pub mod propagate;
pub mod search;
pub mod time;
pub mod work;

// The server's modules are left out of this crate's own unit-test build:
// they are tested from tests/api/, through the library as the binary links
// it, and building them a second time with the unit tests was a third of a
// cold `cargo test`.
#[cfg(all(feature = "server", not(test)))]
pub mod api;
#[cfg(all(feature = "server", not(test)))]
pub mod config;
#[cfg(all(feature = "server", not(test)))]
pub mod drive;
