//! Cost per sample of the raw `sgp4` crate next to satrack's chain, so that the
//! overhead of everything around propagation shows as a ratio.
//!
//! * `raw_sgp4`: the crate's `propagate_afspc_compatibility_mode` alone.
//! * `satrack_teme`: satrack's sampler (guards, decay check, resonance state).
//! * `full_point`: propagate + GMST + TEME→ECEF + WGS84 geodetic (an ephemeris point).
//! * `full_point_with_observer`: the same plus look angles from a site.
//! * `full_point_with_illumination`: a full point and its lighting (the sunlit
//!   fraction, with the Sun from a `SunTrack` over the day).
//! * `full_point_with_observer_and_illumination`: the same with look angles,
//!   the Sun's elevation, the phase angle and the magnitude.
//! * `sun_track_24h`: making that `SunTrack` (25 exact Suns), once a request.
//! * `service_ephemeris_with_observer`: what `/v1/ephemeris` runs: a
//!   propagator with a cancel token, the states evaluated first, then the rest
//!   of the chain and the lighting, with a standard magnitude.
//!
//! Then a 24 h ground track, and the passes of the whole 8,109-object catalog
//! over one station for 24 h (on all cores), the same for the 12 h of a night
//! without and with visibility (`visible_only`), the whole catalog's positions
//! next to what a station sees of it (`catalog_overhead`), the same two as
//! whole `/v1/positions` requests answered by the router in-process
//! (`catalog_positions_request`), the cost of a
//! step of SDP4's resonance integrator, and the parse of that catalog as TLEs
//! and as OMM in each encoding (`catalog_parse`; the OMM JSON array from the
//! `serde_json::Value` the request body already is).
//!
//! `track_14d_1s`: the tracking tables at 1 s of every ISS pass over Porto
//! Alegre in 14 days (`passes::track`: the samples and the azimuth rate's
//! refinements), next to the library calls behind `/v1/ephemeris` with an
//! observer (`ephemeris::ephemeris`: the states, then the chain with look
//! angles) at the same times.
//!
//! `ephemeris_encoding_100k`: the largest ephemeris one request may ask for,
//! encoded as JSON, CSV and OEM, and as CSV through the `csv` crate's writer instead.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

use satrack::cancel::Cancel;
use satrack::catalog::{Catalog, CatalogOptions};
use satrack::elements::{parse_catalog, parse_omm_catalog, parse_tle};
use satrack::ephemeris::{ephemeris, lighting, point, point_from_state};
use satrack::frames::{Earth, EarthOrientation, Site};
use satrack::geo::track::{ground_track, split_at_antimeridian};
use satrack::light::shadow::EarthShadow;
use satrack::light::sky::SunTrack;
use satrack::passes::{Horizon, HorizonMask, Lighting, Refraction, passes, track, track_times};
use satrack::propagate::{Model, Propagator};
use satrack::time::{Instant, time_grid};

const CASES: [(&str, &str); 2] = [
    (
        "leo_iss",
        "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
         2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577",
    ),
    (
        "deep_gps",
        "1 41019U 15062A   23185.34937224 -.00000035  00000+0  00000+0 0  9999\n\
         2 41019  56.1073  72.7422 0087088 221.4946 137.8968  2.00562186 56195",
    ),
];

/// The service's default Earth orientation: ITRF under the IERS series.
fn iers() -> EarthOrientation {
    EarthOrientation::Iers(satrack::eop::built_in())
}

/// The thesis' station, seeing satellites through [`iers`].
fn porto_alegre() -> Site {
    Site::new(Earth::Wgs84, -30.0346, -51.2177, 10.0).with_orientation(iers())
}

/// One day of samples, one a minute.
const SAMPLES: usize = 1_440;

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("per_sample");
    group.throughput(Throughput::Elements(SAMPLES as u64));
    for (name, text) in CASES {
        let set = parse_tle(text, true).unwrap();
        let constants = sgp4::Constants::from_elements_afspc_compatibility_mode(&set.elements).unwrap();
        let propagator = Propagator::new(&set, Model::Sgp4).unwrap();
        let iers = iers();
        let site = porto_alegre();
        let times: Vec<_> = (0..SAMPLES).map(|k| set.epoch.checked_add_seconds(60.0 * k as f64).unwrap()).collect();
        group.bench_function(BenchmarkId::new("raw_sgp4", name), |b| {
            b.iter(|| {
                for k in 0..SAMPLES {
                    black_box(constants.propagate_afspc_compatibility_mode(sgp4::MinutesSinceEpoch(k as f64)).unwrap());
                }
            })
        });
        group.bench_function(BenchmarkId::new("satrack_teme", name), |b| {
            b.iter(|| {
                let mut sampler = propagator.sampler();
                for &t in &times {
                    black_box(sampler.at(t).unwrap());
                }
            })
        });
        group.bench_function(BenchmarkId::new("full_point", name), |b| {
            b.iter(|| {
                let mut sampler = propagator.sampler();
                for &t in &times {
                    black_box(point(&mut sampler, t, Earth::Wgs84, iers, None).unwrap());
                }
            })
        });
        group.bench_function(BenchmarkId::new("full_point_without_eop", name), |b| {
            b.iter(|| {
                let mut sampler = propagator.sampler();
                for &t in &times {
                    black_box(point(&mut sampler, t, Earth::Wgs84, EarthOrientation::None, None).unwrap());
                }
            })
        });
        group.bench_function(BenchmarkId::new("full_point_with_observer", name), |b| {
            b.iter(|| {
                let mut sampler = propagator.sampler();
                for &t in &times {
                    black_box(point(&mut sampler, t, Earth::Wgs84, iers, Some(&site)).unwrap());
                }
            })
        });
        let (first, last) = (times[0], times[SAMPLES - 1]);
        // The Sun's track is made once a request; the per-point benches take it
        // made, and `sun_track_24h` measures the making.
        let sun = SunTrack::new(first, last);
        group.bench_function(BenchmarkId::new("full_point_with_illumination", name), |b| {
            b.iter(|| {
                let mut sampler = propagator.sampler();
                for &t in &times {
                    let p = point(&mut sampler, t, Earth::Wgs84, iers, None).unwrap();
                    black_box(lighting(&p, &sun.at(t), EarthShadow::Ellipsoid, None, None));
                    black_box(p);
                }
            })
        });
        group.bench_function(BenchmarkId::new("full_point_with_observer_and_illumination", name), |b| {
            b.iter(|| {
                let mut sampler = propagator.sampler();
                for &t in &times {
                    let p = point(&mut sampler, t, Earth::Wgs84, iers, Some(&site)).unwrap();
                    black_box(lighting(&p, &sun.at(t), EarthShadow::Ellipsoid, Some(&site), Some(-1.8)));
                    black_box(p);
                }
            })
        });
        group.bench_function(BenchmarkId::new("sun_track_24h", name), |b| {
            b.iter(|| black_box(SunTrack::new(first, last)))
        });
        // What /v1/ephemeris does: a propagator carrying a cancel token, the states
        // first (Propagator::states), then the rest of the chain per point.
        let cancellable = propagator.clone().with_cancel(Cancel::new());
        group.bench_function(BenchmarkId::new("service_ephemeris_with_observer", name), |b| {
            b.iter(|| {
                let sun = SunTrack::new(first, last);
                let states = cancellable.states(&times).unwrap();
                for (&t, state) in times.iter().zip(states) {
                    let p = point_from_state(t, state, Earth::Wgs84, iers, Some(&site));
                    black_box(lighting(&p, &sun.at(t), EarthShadow::Ellipsoid, Some(&site), Some(-1.8)));
                    black_box(p);
                }
            })
        });
    }
    group.finish();
}

/// A 24 h ground track at 10 s (8,641 samples) through the library, next to the
/// raw propagation of the same samples.
fn ground_track_24h(c: &mut Criterion) {
    const STEP_S: f64 = 10.0;
    const COUNT: usize = 8_641;
    let mut group = c.benchmark_group("ground_track_24h_10s");
    group.throughput(Throughput::Elements(COUNT as u64));
    let set = parse_tle(CASES[0].1, true).unwrap();
    let constants = sgp4::Constants::from_elements_afspc_compatibility_mode(&set.elements).unwrap();
    let propagator = Propagator::new(&set, Model::Sgp4).unwrap();
    let times = time_grid(set.epoch, set.epoch.checked_add_seconds(86_400.0).unwrap(), STEP_S, 100_000).unwrap();
    assert_eq!(times.len(), COUNT);
    group.bench_function("raw_sgp4", |b| {
        b.iter(|| {
            for k in 0..COUNT {
                let minutes = k as f64 * STEP_S / 60.0;
                black_box(constants.propagate_afspc_compatibility_mode(sgp4::MinutesSinceEpoch(minutes)).unwrap());
            }
        })
    });
    group.bench_function("track_samples", |b| {
        b.iter(|| black_box(ground_track(&propagator, &times, Earth::Wgs84, iers()).unwrap()))
    });
    group.bench_function("track_geojson_parts", |b| {
        b.iter(|| {
            let samples = ground_track(&propagator, &times, Earth::Wgs84, iers()).unwrap();
            let path: Vec<[f64; 2]> = samples.iter().map(|s| [s.lon_deg, s.lat_deg]).collect();
            black_box(split_at_antimeridian(&path))
        })
    });
    group.finish();
}

/// The 8,109-object catalog of the fixtures, parsed.
fn catalog_entries() -> Vec<satrack::elements::CatalogEntry> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/fixtures/catalog/active-2023-07-04.txt");
    parse_catalog(&std::fs::read_to_string(path).unwrap(), true)
}

/// Every pass of the real catalog over Porto Alegre at 0° for the day after it
/// was fetched.
fn catalog_passes_24h(c: &mut Criterion) {
    let entries = catalog_entries();
    let site = porto_alegre();
    let start = Instant::parse_rfc3339("2023-07-05T00:00:00Z").unwrap();
    let stop = start.checked_add_seconds(86_400.0).unwrap();
    let options = CatalogOptions::default();
    let catalog = Catalog::new(&entries, &options);
    let mut group = c.benchmark_group("catalog_passes_24h");
    group.sample_size(10).measurement_time(std::time::Duration::from_secs(15));
    group.throughput(Throughput::Elements(catalog.len() as u64));
    group.bench_function("porto_alegre_0deg", |b| {
        b.iter(|| black_box(catalog.passes(&site, start, stop, &Horizon::flat(0.0)).unwrap()))
    });
    // Hills all round (a 360-point mask from 0° to 8°), with radio refraction.
    let hills: Vec<(f64, f64)> =
        (0..360).map(|a| (f64::from(a), 4.0 + 4.0 * (3.0 * f64::from(a).to_radians()).sin())).collect();
    let masked = Horizon {
        min_elevation_deg: 0.0,
        mask: Some(HorizonMask::new(&hills).unwrap()),
        refraction: Refraction::Radio { height_km: 0.01 },
    };
    group.bench_function("porto_alegre_masked", |b| {
        b.iter(|| black_box(catalog.passes(&site, start, stop, &masked).unwrap()))
    });
    group.finish();
}

/// The real catalog over Porto Alegre at 0° for the 12 h of a winter night
/// (18:00 to 06:00 local time): the plain search, and the search with each
/// pass's visibility keeping only the visible passes (the Sun track built
/// inside, as a request builds it).
fn catalog_passes_12h(c: &mut Criterion) {
    let entries = catalog_entries();
    let site = porto_alegre();
    let start = Instant::parse_rfc3339("2023-07-04T21:00:00Z").unwrap();
    let stop = start.checked_add_seconds(43_200.0).unwrap();
    let options = CatalogOptions::default();
    let catalog = Catalog::new(&entries, &options);
    let mut group = c.benchmark_group("catalog_passes_12h");
    group.sample_size(10).measurement_time(std::time::Duration::from_secs(15));
    group.throughput(Throughput::Elements(catalog.len() as u64));
    group.bench_function("porto_alegre_night_plain", |b| {
        b.iter(|| black_box(catalog.passes(&site, start, stop, &Horizon::flat(0.0)).unwrap()))
    });
    group.bench_function("porto_alegre_night_visible_only", |b| {
        b.iter(|| {
            let sun = SunTrack::new(start, stop);
            let lighting = Lighting {
                sun: &sun,
                max_sun_elevation_deg: -6.0,
                standard_magnitude: None,
                visible_only: true,
                shadow: EarthShadow::Ellipsoid,
            };
            black_box(catalog.visible_passes(&site, start, stop, &Horizon::flat(0.0), &lighting).unwrap())
        })
    });
    group.finish();
}

/// The whole catalog at one time (on all cores): `/v1/positions` without an
/// observer (`Catalog::positions`), and with one (`Catalog::overhead`: look
/// angles, the Sun once, each set's sunlit fraction, the sort by elevation),
/// with no mask and at 0°.
fn catalog_overhead(c: &mut Criterion) {
    let entries = catalog_entries();
    let site = porto_alegre();
    let time = Instant::parse_rfc3339("2023-07-05T12:00:00Z").unwrap();
    let options = CatalogOptions::default();
    let catalog = Catalog::new(&entries, &options);
    let mut group = c.benchmark_group("catalog_overhead");
    group.sample_size(20).measurement_time(std::time::Duration::from_secs(4));
    group.throughput(Throughput::Elements(catalog.len() as u64));
    group.bench_function("positions", |b| b.iter(|| black_box(catalog.positions(time, Earth::Wgs84, iers()).unwrap())));
    group.bench_function("overhead_all", |b| {
        b.iter(|| black_box(catalog.overhead(time, Earth::Wgs84, &site, None, EarthShadow::Ellipsoid).unwrap()))
    });
    group.bench_function("overhead_above_0deg", |b| {
        b.iter(|| {
            black_box(
                catalog.overhead(time, Earth::Wgs84, &site, Some(&Horizon::flat(0.0)), EarthShadow::Ellipsoid).unwrap(),
            )
        })
    });
    group.finish();
}

/// The two requests of the overhead bound, answered in full by the service's
/// router in this process (no socket between): `POST /v1/positions` with the
/// whole catalog's 8,109 TLEs, without an observer and with one (every set,
/// highest first), each body read to its end. Everything the request costs is
/// in it: reading the JSON and the TLEs, the propagators, the propagation,
/// the look angles and their order, and the GeoJSON written out.
fn catalog_positions_requests(c: &mut Criterion) {
    use axum::body::Body;
    use axum::http::{Request, StatusCode, header};
    use http_body_util::BodyExt;
    use tower::ServiceExt;

    let runtime = tokio::runtime::Builder::new_multi_thread().enable_all().build().unwrap();
    let app = satrack::api::app(&satrack::config::Config::default());
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/fixtures/catalog/active-2023-07-04.txt");
    let tle = std::fs::read_to_string(path).unwrap();
    let positions = serde_json::json!({"tle": tle, "time": "2023-07-05T12:00:00Z"}).to_string();
    let mut overhead: serde_json::Value = serde_json::from_str(&positions).unwrap();
    overhead["observer"] = serde_json::json!({"lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10});
    let overhead = overhead.to_string();
    let answer = |body: &str| {
        let request = Request::post("/v1/positions")
            .header(header::CONTENT_TYPE, "application/json")
            .body(Body::from(body.to_owned()))
            .unwrap();
        runtime.block_on(async {
            let response = app.clone().oneshot(request).await.unwrap();
            assert_eq!(response.status(), StatusCode::OK);
            response.into_body().collect().await.unwrap().to_bytes().len()
        })
    };
    let mut group = c.benchmark_group("catalog_positions_request");
    group.sample_size(20).measurement_time(std::time::Duration::from_secs(10));
    group.throughput(Throughput::Elements(8_109));
    group.bench_function("positions", |b| b.iter(|| black_box(answer(&positions))));
    group.bench_function("overhead_all", |b| b.iter(|| black_box(answer(&overhead))));
    group.finish();
}

/// One walk of SDP4's resonance integrator from the epoch out ten years (7,300
/// steps of 720 min) for a Molniya orbit: the cost `work::RESONANCE_STEP`
/// weighs against a propagation.
fn resonance_step(c: &mut Criterion) {
    let set = parse_tle(
        "1 40296U 14069A   23185.47041009 -.00000155  00000+0  00000+0 0  9995\n\
         2 40296  63.6127 339.5984 7126346 273.6989  14.7283  2.00604662 63585",
        true,
    )
    .unwrap();
    let propagator = Propagator::new(&set, Model::Sgp4).unwrap();
    let ten_years = set.epoch.checked_add_seconds(3_650.0 * 86_400.0).unwrap();
    let mut group = c.benchmark_group("resonance_step");
    group.throughput(Throughput::Elements(7_300));
    group.bench_function("molniya_walk_10_years", |b| b.iter(|| black_box(propagator.at(ten_years).unwrap())));
    group.finish();
}

fn track_14d_1s(c: &mut Criterion) {
    let set = parse_tle(CASES[0].1, true).unwrap();
    let propagator = Propagator::new(&set, Model::Sgp4).unwrap();
    let site = porto_alegre();
    let stop = set.epoch.checked_add_seconds(14.0 * 86_400.0).unwrap();
    let found = passes(&set, &propagator, &site, set.epoch, stop, &Horizon::flat(0.0)).unwrap();
    let times: Vec<Instant> = found.iter().flat_map(|p| track_times(p.aos, p.los, 1.0)).collect();
    let mut group = c.benchmark_group("track_14d_1s");
    group.sample_size(20);
    group.throughput(Throughput::Elements(times.len() as u64));
    group.bench_function("tracks", |b| {
        b.iter(|| {
            for p in &found {
                black_box(track(&propagator, &site, p.aos, p.tca, p.los, 1.0).unwrap());
            }
        })
    });
    group.bench_function("ephemeris_with_observer", |b| {
        b.iter(|| black_box(ephemeris(&propagator, &times, Earth::Wgs84, iers(), Some(&site)).unwrap()))
    });
    group.finish();
}

/// The 8,109-object catalog parsed from TLEs and from OMM in each encoding
/// (tests/fixtures/omm, written by tests/fixtures/generate_omm.py).
fn catalog_parse(c: &mut Criterion) {
    use std::io::Read;
    let fixture = |name: &str| {
        let path = format!("{}/../tests/fixtures/{name}", env!("CARGO_MANIFEST_DIR"));
        let mut text = String::new();
        if name.ends_with(".gz") {
            flate2::read::GzDecoder::new(std::fs::File::open(&path).unwrap()).read_to_string(&mut text).unwrap();
        } else {
            text = std::fs::read_to_string(&path).unwrap();
        }
        text
    };
    let tle = fixture("catalog/active-2023-07-04.txt");
    let mut group = c.benchmark_group("catalog_parse");
    group.sample_size(20);
    group.throughput(Throughput::Elements(8_109));
    group.bench_function("tle", |b| b.iter(|| black_box(parse_catalog(black_box(&tle), true))));
    for encoding in ["xml", "kvn", "csv", "json"] {
        let text = fixture(&format!("omm/active-2023-07-04.{encoding}.gz"));
        // The JSON text of a request's `omm`: the array, or a string holding the text.
        let omm = if encoding == "json" { text } else { serde_json::Value::String(text).to_string() };
        group.bench_function(format!("omm_{encoding}"), |b| {
            b.iter(|| black_box(parse_omm_catalog(black_box(&omm)).unwrap()))
        });
    }
    group.finish();
}

/// 100,000 ephemeris points with look angles and lighting (a little over a
/// day at 1 s, the most one request may ask for) encoded as `/v1/ephemeris`
/// encodes them: JSON (the points' DTOs through serde_json), CSV and OEM
/// (`formats`), and the same CSV records through the `csv` crate's `Writer`
/// for comparison. The points are made once, so only the encoding is timed;
/// each writes into a reused buffer, as the service's chunk writer is one.
fn ephemeris_encoding_100k(c: &mut Criterion) {
    use satrack::api::routes::ephemeris::EphemerisPointDto;
    use satrack::formats::csv::EphemerisColumns;
    use satrack::formats::oem::OemObject;
    const COUNT: usize = 100_000;
    let set = parse_tle(CASES[0].1, true).unwrap();
    let propagator = Propagator::new(&set, Model::Sgp4).unwrap();
    let site = porto_alegre();
    let stop = set.epoch.checked_add_seconds((COUNT - 1) as f64).unwrap();
    let times = time_grid(set.epoch, stop, 1.0, COUNT).unwrap();
    let sun = SunTrack::new(set.epoch, stop);
    let states = propagator.states(&times).unwrap();
    let points: Vec<_> = times
        .iter()
        .zip(&states)
        .map(|(&t, &state)| {
            let p = point_from_state(t, state, Earth::Wgs84, iers(), Some(&site));
            (p, lighting(&p, &sun.at(t), EarthShadow::Ellipsoid, Some(&site), None))
        })
        .collect();
    let mut out: Vec<u8> = Vec::with_capacity(64 << 20);
    let mut group = c.benchmark_group("ephemeris_encoding_100k");
    group.sample_size(10);
    group.throughput(Throughput::Elements(COUNT as u64));
    group.bench_function("json", |b| {
        b.iter(|| {
            out.clear();
            let dtos = points.iter().map(|(p, lit)| {
                EphemerisPointDto::new(p, lit, Default::default(), false, None, None, Default::default())
            });
            serde_json::to_writer(&mut out, &satrack::formats::geojson::LazySeq::new(dtos)).unwrap();
            black_box(out.len())
        })
    });
    let columns = EphemerisColumns { observer: true, ..Default::default() };
    group.bench_function("csv", |b| {
        b.iter(|| {
            out.clear();
            satrack::formats::csv::ephemeris(&mut out, columns, points.iter().map(|&(p, lit)| (p, lit, None))).unwrap();
            black_box(out.len())
        })
    });
    group.bench_function("csv_crate_writer", |b| {
        b.iter(|| {
            out.clear();
            let mut writer = csv::WriterBuilder::new().terminator(csv::Terminator::CRLF).from_writer(&mut out);
            let mut number = zmij::Buffer::new();
            for (p, lit) in &points {
                writer.write_field(p.time.to_string()).unwrap();
                let vectors = [p.teme.position_km, p.teme.velocity_km_s, p.ecef.position_km, p.ecef.velocity_km_s];
                let look = p.look.unwrap();
                let seen = lit.seen.unwrap();
                let scalars = [p.subpoint.lat_deg, p.subpoint.lon_deg, p.subpoint.alt_km, look.azimuth_deg];
                for x in vectors.iter().flat_map(|v| v.iter()).chain(&scalars) {
                    writer.write_field(number.format(*x)).unwrap();
                }
                for x in [look.elevation_deg, look.range_km, look.range_rate_km_s] {
                    writer.write_field(number.format(x)).unwrap();
                }
                writer.write_field("sunlit").unwrap();
                for x in [lit.sunlit_fraction, seen.sun_elevation_deg, seen.phase_angle_deg] {
                    writer.write_field(number.format(x)).unwrap();
                }
                writer.write_record(None::<&[u8]>).unwrap();
            }
            writer.flush().unwrap();
            drop(writer);
            black_box(out.len())
        })
    });
    let object = OemObject { name: "ISS (ZARYA)", id: "1998-067A", comment: "SGP4 states in TEME" };
    group.bench_function("oem", |b| {
        b.iter(|| {
            out.clear();
            satrack::formats::oem::ephemeris(&mut out, &object, set.epoch, "TEME", &times, &states).unwrap();
            black_box(out.len())
        })
    });
    group.finish();
}

/// TEME → GCRF at one instant ([`satrack::frames::GcrfRotation::at`]: the
/// IAU 2006/2000A X, Y, s series and the ERA), against one raw SGP4
/// propagation of the ISS: the ratio is what a GCRF state costs in
/// propagations (`work::GCRF_ROTATION`).
fn gcrf_rotation(c: &mut Criterion) {
    let set = parse_tle(CASES[0].1, true).unwrap();
    let constants = sgp4::Constants::from_elements_afspc_compatibility_mode(&set.elements).unwrap();
    let iers = iers();
    let mut group = c.benchmark_group("gcrf_rotation");
    group.bench_function("raw_sgp4", |b| {
        b.iter(|| black_box(constants.propagate_afspc_compatibility_mode(sgp4::MinutesSinceEpoch(black_box(90.0)))))
    });
    group.bench_function("teme_to_gcrf", |b| {
        b.iter(|| black_box(satrack::frames::GcrfRotation::at(black_box(set.epoch), iers)))
    });
    group.finish();
}

/// The shadow alone, the ellipsoid's beside the sphere's: the sunlit
/// fraction and the visibility margin of the ISS's states over a day at 60 s
/// (a third of them in the shadow), the Sun's positions made beforehand.
fn shadow(c: &mut Criterion) {
    let set = parse_tle(CASES[0].1, true).unwrap();
    let propagator = Propagator::new(&set, Model::Sgp4).unwrap();
    let times: Vec<_> = (0..SAMPLES).map(|k| set.epoch.checked_add_seconds(60.0 * k as f64).unwrap()).collect();
    let states = propagator.states(&times).unwrap();
    let track = SunTrack::new(times[0], times[SAMPLES - 1]);
    let pairs: Vec<_> = states.iter().zip(&times).map(|(s, &t)| (s.position_km, track.at(t))).collect();
    let mut group = c.benchmark_group("shadow");
    group.throughput(Throughput::Elements(SAMPLES as u64));
    for (shadow, name) in [(EarthShadow::Sphere, "sphere"), (EarthShadow::Ellipsoid, "ellipsoid")] {
        group.bench_function(BenchmarkId::new("sunlit_fraction", name), |b| {
            b.iter(|| pairs.iter().map(|(r, sun)| shadow.sunlit_fraction(black_box(r), sun)).sum::<f64>())
        });
        group.bench_function(BenchmarkId::new("margin", name), |b| {
            b.iter(|| pairs.iter().map(|(r, sun)| shadow.margin(black_box(r), sun)).sum::<f64>())
        });
    }
    group.finish();
}

/// `/v1/fit`'s work on a truth that is not SGP4: a day of Orekit's
/// numerical states at 60 s (1,441, tests/fixtures/fit/orekit.json) fit from
/// no prior with B*, for the ISS-like and the GPS-like orbits; the fixture
/// holds Orekit's own times for the same fits.
fn fit_numerical_day(c: &mut Criterion) {
    use satrack::fit::{FitData, FitRequest, Sample, fit};
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/fixtures/fit/orekit.json");
    let fixture: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let vector = |v: &serde_json::Value| {
        satrack::frames::Vector::from_iterator(v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()))
    };
    let mut group = c.benchmark_group("fit_numerical_day");
    group.sample_size(10);
    for orbit in fixture["orbits"].as_array().unwrap().iter().filter(|o| o["id"] != "sun_synchronous") {
        let samples: Vec<Sample> = orbit["samples"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| Sample {
                time: Instant::parse_rfc3339(s["time"].as_str().unwrap()).unwrap(),
                position_km: vector(&s["position_km"]),
                velocity_km_s: Some(vector(&s["velocity_km_s"])),
            })
            .collect();
        let request = FitRequest {
            data: FitData::States(&samples),
            epoch: samples[0].time,
            fit_bstar: true,
            prior: None,
            max_iterations: 50,
        };
        let once = fit(&request, &Cancel::new()).unwrap();
        println!("{}: {} propagations, {} iterations", orbit["id"], once.propagations, once.iterations);
        group.bench_function(orbit["id"].as_str().unwrap(), |b| {
            b.iter(|| black_box(fit(&request, &Cancel::new()).unwrap().rms))
        });
    }
    group.finish();
}

criterion_group!(
    benches,
    gcrf_rotation,
    fit_numerical_day,
    shadow,
    bench,
    ground_track_24h,
    catalog_passes_24h,
    catalog_passes_12h,
    catalog_overhead,
    catalog_positions_requests,
    resonance_step,
    track_14d_1s,
    catalog_parse,
    ephemeris_encoding_100k
);
criterion_main!(benches);
