//! `GET /` and `GET /static/…`: the offline map page, embedded in the binary.

use axum::Router;
use axum::extract::Path;
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::get;

use crate::api::http::problem::ApiError;

/// Browsers run a module script only when it is served with a JavaScript media
/// type (RFC 9239).
const JAVASCRIPT: &str = "text/javascript; charset=utf-8";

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

#[cfg(test)]
mod tests {
    use std::collections::BTreeSet;

    use axum::body::{Body, to_bytes};
    use axum::http::Request;
    use tower::ServiceExt;

    use super::*;

    /// GETs `path` from the page's router: status, media type, body.
    async fn get(path: &str) -> (StatusCode, String, String) {
        let request = Request::get(path).body(Body::empty()).unwrap();
        let response = router::<()>().oneshot(request).await.unwrap();
        let status = response.status();
        let media_type =
            response.headers().get(header::CONTENT_TYPE).map(|v| v.to_str().unwrap().to_owned()).unwrap_or_default();
        let body = to_bytes(response.into_body(), usize::MAX).await.unwrap();
        (status, media_type, String::from_utf8(body.to_vec()).unwrap())
    }

    /// The text between each `start` and the next `end` in `text`.
    fn between<'a>(text: &'a str, start: &str, end: char) -> Vec<&'a str> {
        text.split(start).skip(1).map(|rest| rest.split(end).next().unwrap_or_default()).collect()
    }

    /// From index.html's one module script through every import: each is a
    /// served JavaScript file on the page's own origin, and every script in
    /// static/ is reached (a module left out of FILES would break the page; one
    /// nothing imports is dead).
    #[tokio::test]
    async fn the_module_graph_is_served_and_complete() {
        let (status, _, html) = get("/").await;
        assert_eq!(status, StatusCode::OK);
        assert_eq!(between(&html, "<script", '>'), [r#" type="module" src="/static/app.js""#]);

        let mut reached = BTreeSet::new();
        let mut pending = vec!["app.js".to_owned()];
        while let Some(name) = pending.pop() {
            if !reached.insert(name.clone()) {
                continue;
            }
            let (status, media_type, source) = get(&format!("/static/{name}")).await;
            assert_eq!(status, StatusCode::OK, "{name}");
            assert_eq!(media_type, JAVASCRIPT, "{name}");
            for specifier in between(&source, " from '", '\'') {
                let imported = specifier.strip_prefix("./").unwrap_or_else(|| panic!("{name} imports {specifier}"));
                assert!(!imported.contains('/'), "{name} imports {specifier}");
                pending.push(imported.to_owned());
            }
        }

        let scripts: BTreeSet<String> = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/static"))
            .unwrap()
            .map(|entry| entry.unwrap().file_name().into_string().unwrap())
            .filter(|name| name.ends_with(".js"))
            .collect();
        assert_eq!(reached, scripts);
    }
}
