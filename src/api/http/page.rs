//! `GET /` and `GET /static/…`: the offline map page, embedded in the binary.

use axum::Router;
use axum::extract::Path;
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::get;

use crate::api::http::problem::ApiError;

/// Browsers run a module script only when it is served with a JavaScript media
/// type (RFC 9239).
pub const JAVASCRIPT: &str = "text/javascript; charset=utf-8";

/// One of the page's ES modules, embedded from `static/` under its own name.
macro_rules! module {
    ($name:literal) => {
        ($name, JAVASCRIPT, include_bytes!(concat!("../../../static/", $name)))
    };
}

/// The page's files: name, media type, content. `index.html` loads `app.js` as a
/// module, and the modules import one another by relative URL.
const FILES: &[(&str, &str, &[u8])] = &[
    ("index.html", "text/html; charset=utf-8", include_bytes!("../../../static/index.html")),
    ("app.css", "text/css; charset=utf-8", include_bytes!("../../../static/app.css")),
    ("land.geojson", "application/geo+json", include_bytes!("../../../static/land.geojson")),
    module!("app.js"),
    module!("api.js"),
    module!("catalog.js"),
    module!("dom.js"),
    module!("form.js"),
    module!("format.js"),
    module!("globe.js"),
    module!("live.js"),
    module!("map.js"),
    module!("player.js"),
    module!("problems.js"),
    module!("results.js"),
    module!("skyplot.js"),
    module!("state.js"),
    module!("station.js"),
    module!("track.js"),
];

fn file(name: &str) -> Response {
    match FILES.iter().find(|(file, _, _)| *file == name) {
        Some((_, media_type, body)) => {
            ([(header::CONTENT_TYPE, *media_type), (header::CACHE_CONTROL, "no-cache")], *body).into_response()
        }
        None => ApiError::status(StatusCode::NOT_FOUND, format!("no file /static/{name}")).into_response(),
    }
}

/// The page's routes (not in the OpenAPI document: they serve a page, not the API).
pub fn router<S: Clone + Send + Sync + 'static>() -> Router<S> {
    Router::new()
        .route("/", get(|| async { file("index.html") }))
        .route("/static/{name}", get(|Path(name): Path<String>| async move { file(&name) }))
}
