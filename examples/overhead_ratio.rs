//! The overhead bound's two comparisons timed interleaved, for a machine
//! whose speed drifts within a criterion run (the figures of benches/README.md): the
//! whole catalog's positions against what a station sees of it, as library
//! calls (the best of `rounds` rounds of five) and as `POST /v1/positions`
//! requests answered by the router in this process (the median and the
//! least of `rounds`).
//!
//! `cargo run --release --example overhead_ratio -- library|request [rounds]`;
//! `RAYON_NUM_THREADS=1` puts the library calls on one thread.

use std::hint::black_box;
use std::time::Instant as Clock;

use axum::body::Body;
use axum::http::{Request, StatusCode, header};
use http_body_util::BodyExt;
use tower::ServiceExt;

use satrack::catalog::{Catalog, CatalogOptions};
use satrack::elements::parse_catalog;
use satrack::frames::{Earth, Site};
use satrack::light::shadow::EarthShadow;
use satrack::passes::Horizon;
use satrack::time::Instant;

const TIME: &str = "2023-07-05T12:00:00Z";
const PORTO_ALEGRE: (f64, f64, f64) = (-30.0346, -51.2177, 10.0);

fn main() {
    let mut args = std::env::args().skip(1);
    let what = args.next().unwrap_or_else(|| "library".into());
    let rounds: usize = args.next().and_then(|n| n.parse().ok()).unwrap_or(101);
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/catalog/active-2023-07-04.txt");
    let tle = std::fs::read_to_string(path).expect("the catalog fixture");
    match what.as_str() {
        "library" => library(&tle, rounds),
        "request" => request(&tle, rounds),
        other => eprintln!("{other}: library or request"),
    }
}

/// The seconds `run` takes, the mean of five calls.
fn time_of(mut run: impl FnMut()) -> f64 {
    let start = Clock::now();
    for _ in 0..5 {
        run();
    }
    start.elapsed().as_secs_f64() / 5.0
}

fn library(tle: &str, rounds: usize) {
    let entries = parse_catalog(tle, true);
    let catalog = Catalog::new(&entries, &CatalogOptions::default());
    let (lat_deg, lon_deg, alt_m) = PORTO_ALEGRE;
    let site = Site::new(Earth::Wgs84, lat_deg, lon_deg, alt_m);
    let time = Instant::parse_rfc3339(TIME).expect("a time");
    let (mut positions, mut all, mut above) = (f64::MAX, f64::MAX, f64::MAX);
    for _ in 0..rounds {
        positions =
            positions.min(time_of(|| drop(black_box(catalog.positions(time, Earth::Wgs84, Default::default())))));
        all = all.min(time_of(|| {
            drop(black_box(catalog.overhead(time, Earth::Wgs84, &site, None, EarthShadow::Ellipsoid)))
        }));
        above = above.min(time_of(|| {
            drop(black_box(catalog.overhead(
                time,
                Earth::Wgs84,
                &site,
                Some(&Horizon::flat(0.0)),
                EarthShadow::Ellipsoid,
            )))
        }));
    }
    println!(
        "best of {rounds}: positions {:.3} ms, overhead {:.3} ms ({:.3}×), at or above 0° {:.3} ms ({:.3}×)",
        positions * 1e3,
        all * 1e3,
        all / positions,
        above * 1e3,
        above / positions
    );
}

fn request(tle: &str, rounds: usize) {
    let runtime = tokio::runtime::Builder::new_multi_thread().enable_all().build().expect("a runtime");
    let app = satrack::api::app(&satrack::config::Config::default());
    let mut body = serde_json::json!({"tle": tle, "time": TIME});
    let positions = body.to_string();
    let (lat_deg, lon_deg, alt_m) = PORTO_ALEGRE;
    body["observer"] = serde_json::json!({"lat_deg": lat_deg, "lon_deg": lon_deg, "alt_m": alt_m});
    let overhead = body.to_string();
    let answer = |body: &str| {
        let request = Request::post("/v1/positions")
            .header(header::CONTENT_TYPE, "application/json")
            .body(Body::from(body.to_owned()))
            .expect("a request");
        let start = Clock::now();
        runtime.block_on(async {
            let response = app.clone().oneshot(request).await.expect("the router is infallible");
            assert_eq!(response.status(), StatusCode::OK);
            black_box(response.into_body().collect().await.expect("a body").to_bytes());
        });
        start.elapsed().as_secs_f64()
    };
    let (mut plain, mut seen) = (Vec::new(), Vec::new());
    for _ in 0..rounds {
        plain.push(answer(&positions));
        seen.push(answer(&overhead));
    }
    // The median and the least.
    let summary = |mut times: Vec<f64>| {
        times.sort_by(f64::total_cmp);
        (times[times.len() / 2], times[0])
    };
    let (plain, seen) = (summary(plain), summary(seen));
    println!(
        "median of {rounds}: positions {:.2} ms, with an observer {:.2} ms ({:.3}×); least: {:.2} ms, {:.2} ms ({:.3}×)",
        plain.0 * 1e3,
        seen.0 * 1e3,
        seen.0 / plain.0,
        plain.1 * 1e3,
        seen.1 * 1e3,
        seen.1 / plain.1
    );
}
