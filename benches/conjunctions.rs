//! Conjunction screening of the 2023 catalog (tests/fixtures/catalog), beside
//! the raw cost of propagating the same objects at the same knots.
//!
//! `cargo bench --bench conjunctions -- GROUP`; the figures are in
//! benches/README.md.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;

use satrack::cancel::Cancel;
use satrack::conjunction::{Assumptions, Budget, KNOT_STEP_S, Object, Screening, probability, screen};
use satrack::elements::{ElementSet, parse_catalog};
use satrack::propagate::{Model, Propagator};
use satrack::time::Instant;

fn sets() -> Vec<ElementSet> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/fixtures/catalog/active-2023-07-04.txt");
    parse_catalog(&std::fs::read_to_string(path).unwrap(), true).into_iter().filter_map(|e| e.result.ok()).collect()
}

fn objects(sets: &[ElementSet]) -> Vec<Object> {
    sets.iter().map(|set| Object::new(set, Propagator::new(set, Model::Sgp4).unwrap())).collect()
}

fn start() -> Instant {
    Instant::parse_rfc3339("2023-07-04T12:00:00Z").unwrap()
}

fn screening(days: f64) -> Screening {
    Screening {
        start: start(),
        duration_s: days * 86_400.0,
        threshold_km: 5.0,
        primaries: None,
        exclude_same_launch: false,
        assumptions: Assumptions { sigma_ric_km: [0.1, 0.3, 0.1], hard_body_radius_km: 0.02 },
        budget: Budget::unbounded(),
        cancel: Cancel::new(),
    }
}

/// The `sgp4` crate alone at every `step_s` of `days` for every set, on all
/// cores as the screening runs: the floor under any screening on that grid.
fn raw_sgp4(sets: &[ElementSet], days: f64, step_s: f64) -> usize {
    use rayon::prelude::*;
    let steps = (days * 86_400.0 / step_s) as usize;
    sets.par_iter()
        .map(|set| {
            let constants = sgp4::Constants::from_elements_afspc_compatibility_mode(&set.elements).unwrap();
            let offset = start().seconds_since(set.epoch) / 60.0;
            let minutes = |k: usize| offset + k as f64 * step_s / 60.0;
            // Outward from the epoch on each side, carrying the resonance
            // integrator's state, as the crate requires of a state it is given.
            let mut count = 0;
            let mut walk = |order: &mut dyn Iterator<Item = usize>| {
                let mut resonance = constants.initial_state();
                for k in order {
                    let t = sgp4::MinutesSinceEpoch(minutes(k));
                    count += usize::from(constants.propagate_from_state(t, resonance.as_mut(), true).is_ok());
                }
            };
            let after = (0..=steps).position(|k| minutes(k) >= 0.0).unwrap_or(steps + 1);
            walk(&mut (0..after).rev());
            walk(&mut (after..=steps));
            count
        })
        .sum()
}

fn catalog_24h(c: &mut Criterion) {
    let sets = sets();
    let mut group = c.benchmark_group("conjunctions_24h_5km");
    group.sample_size(10);
    for n in [1_000, 2_000, 4_000, sets.len()] {
        let objects = objects(&sets[..n]);
        group.bench_function(BenchmarkId::new("screen", n), |b| {
            b.iter(|| black_box(screen(&objects, &screening(1.0)).unwrap()))
        });
        group.bench_function(BenchmarkId::new("raw_sgp4_knots", n), |b| {
            b.iter(|| black_box(raw_sgp4(&sets[..n], 1.0, KNOT_STEP_S)))
        });
    }
    group.bench_function(BenchmarkId::new("raw_sgp4_10s", sets.len()), |b| {
        b.iter(|| black_box(raw_sgp4(&sets, 1.0, 10.0)))
    });
    group.finish();
}

fn window(c: &mut Criterion) {
    let sets = sets();
    let objects = objects(&sets[..2_000]);
    let mut group = c.benchmark_group("conjunctions_2000_window");
    group.sample_size(10);
    for days in [1.0, 3.0, 7.0] {
        group.bench_function(BenchmarkId::new("screen_days", days), |b| {
            b.iter(|| black_box(screen(&objects, &screening(days)).unwrap()))
        });
        group.bench_function(BenchmarkId::new("raw_sgp4_knots_days", days), |b| {
            b.iter(|| black_box(raw_sgp4(&sets[..2_000], days, KNOT_STEP_S)))
        });
    }
    group.finish();
}

/// One conjunction's Foster probability and Alfano maximum, for the
/// assumptions of the service's defaults at a 1 km miss.
fn probabilities(c: &mut Criterion) {
    use nalgebra::{Matrix2, Vector2};
    let encounter = probability::Encounter {
        miss_km: Vector2::new(0.8, 0.6),
        covariance_km2: Matrix2::new(0.02, 0.005, 0.005, 0.18),
        radius_km: 0.02,
    };
    c.bench_function("probabilities", |b| {
        b.iter(|| black_box((probability::probability(&encounter), probability::max_probability(&encounter))))
    });
}

criterion_group!(benches, catalog_24h, window, probabilities);
criterion_main!(benches);
