//! The map page as its router serves it.

use std::collections::BTreeSet;

use axum::body::{Body, to_bytes};
use axum::http::Request;
use tower::ServiceExt;

use axum::http::{StatusCode, header};
use satrack::api::http::page::router;

const JAVASCRIPT: &str = "text/javascript; charset=utf-8";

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
