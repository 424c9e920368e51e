//! The HTTP plumbing: serving connections, reading bodies within their
//! bounds, problem documents, metrics, the map page and the OpenAPI document.

pub mod body;
pub mod examples;
pub mod geojson;
pub mod metrics;
pub mod openapi;
pub mod page;
pub mod problem;
pub mod serve;
