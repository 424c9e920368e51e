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
//! * [`sky`]: the apparent Sun and Moon in TEME (Meeus' series), with distance,
//!   right ascension and declination of date.
//! * [`propagate`]: SGP4/SDP4 (WGS72, AFSPC mode) and the thesis' two-body model
//!   behind one interface, with the decay check.
//! * [`frames`]: TEME → ECEF → WGS84 geodetic or the thesis' spherical Earth, and
//!   topocentric look angles.
//! * [`ephemeris`]: the whole chain per sample, with look angles from a site.
//! * [`doppler`]: the Doppler factor, shift and corrected frequencies of a
//!   downlink and an uplink, from the range rate.
//! * [`geo`]: ground tracks cut at the antimeridian (View_SSP), access-area
//!   footprints for an elevation mask (View_IAA), and the night side with its
//!   twilight bands.
//! * [`orbit`]: one revolution in TEME and its reference circle (View_Orbit).
//! * [`attitude`]: pointing the boresight at a ground target (Attitude_Estimation).
//! * [`passes`]: AOS, TCA and LOS over a station, each pass's visibility by
//!   eye (windows, shadow entry and exit), and tracking tables from AOS to LOS
//!   with the fastest azimuth turn.
//! * [`catalog`]: whole catalogs, positions at one time (and what a station
//!   sees of them) or passes over stations, on all cores (whichever rayon pool the caller runs them in).
//! * [`formats`]: answers in the formats other tools read (CSV and the other
//!   text encodings; KML and CZML drawings), written as they are made.
//! * [`eclipse`]: entries into and exits from the Earth's penumbra and umbra.
//! * [`magnitude`]: a satellite's phase angle and visual magnitude.
//! * [`shadow`]: the Earth's conical umbra and penumbra, and the sunlit
//!   fraction of the solar disc a satellite sees.
//! * [`formats`]: answers as CSV (RFC 4180), CCSDS OEM and iCalendar,
//!   written as they stream.
//! * [`work`]: the cost of a computation, estimated before it starts, and the
//!   token that stops it once started.
//!
//! ## Conventions
//! * Units are in the names: `_km`, `_km_s`, `_deg`, `_rad`, `_m`, `_s`, `_min`.
//! * SGP4 output is TEME. ECEF is TEME rotated about Z by GMST (IAU-82) with
//!   UT1 = UTC and no polar motion: up to 17 m of frame error at the surface and
//!   about 50 m at GEO, plus at most 0.0038° of Earth rotation from
//!   |UT1 − UTC| ≤ 0.9 s.
//! * Times are UTC [`time::Instant`]s, nanosecond resolution, leap seconds not counted.
#![deny(missing_docs)]

pub mod attitude;
pub mod catalog;
pub mod constants;
pub mod doppler;
pub mod eclipse;
pub mod elements;
pub mod ephemeris;
pub mod formats;
pub mod frames;
pub mod geo;
pub mod magnitude;
pub mod orbit;
pub mod passes;
pub mod propagate;
pub mod shadow;
pub mod sky;
pub mod time;
pub mod work;

#[cfg(feature = "server")]
pub mod api;
#[cfg(feature = "server")]
pub mod config;
