//! The integration tests: the service through `app().oneshot(…)`, and the library
//! against committed reference fixtures (tests/fixtures, made by generate.py).

mod attitude;
mod catalog;
mod common;
mod compression;
mod connections;
mod cost;
mod doppler;
mod drive;
mod elements;
mod formats;
mod formats_kml;
mod geometry;
mod horizon;
mod hostile;
mod land;
mod lighting;
mod links;
mod malformed;
mod night;
mod omm;
mod openapi;
mod overhead;
mod passes;
mod problems;
mod process;
mod propagation;
mod properties;
mod rotator;
mod schemas;
mod service;
mod sky;
mod stations;
mod stream;
mod tracks;
mod visibility;
