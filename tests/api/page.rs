//! The map page as the service serves it.

use std::collections::BTreeSet;

use axum::http::StatusCode;
use satrack::api::http::page::JAVASCRIPT;

use crate::common::{Reply, get};

/// The page's `path`: status, media type, text.
async fn page(path: &str) -> (StatusCode, String, String) {
    let Reply { status, content_type, body, .. } = get(path).await;
    (status, content_type, String::from_utf8(body).unwrap())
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
    let (status, _, html) = page("/").await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(between(&html, "<script", '>'), [r#" type="module" src="/static/app.js""#]);

    let mut reached = BTreeSet::new();
    let mut pending = vec!["app.js".to_owned()];
    while let Some(name) = pending.pop() {
        if !reached.insert(name.clone()) {
            continue;
        }
        let (status, media_type, source) = page(&format!("/static/{name}")).await;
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
