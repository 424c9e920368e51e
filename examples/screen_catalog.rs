//! Screens the committed 2023 catalog all against all over a day at 5 km and
//! prints what the screening found and how long it took.
//!
//! `cargo run --release --example screen_catalog [objects] [hours]`
use satrack::conjunction::{Object, Screening, screen};
use satrack::elements::{ReadLimits, read_catalog};
use satrack::propagate::{Model, Propagator};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let objects: usize = args.next().map_or(Ok(usize::MAX), |a| a.parse())?;
    let hours: f64 = args.next().map_or(Ok(24.0), |a| a.parse())?;
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/catalog/active-2023-07-04.txt"))?;
    let entries = read_catalog(&text, true, ReadLimits::unbounded())?;
    let sets: Vec<_> = entries.iter().filter_map(|e| e.result.as_ref().ok()).take(objects).collect();
    let objects: Vec<Object> =
        sets.iter().filter_map(|set| Some(Object::new(set, Propagator::new(set, Model::Sgp4).ok()?))).collect();
    let start = satrack::time::Instant::parse_rfc3339("2023-07-04T12:00:00Z")?;
    let screening = Screening {
        start,
        duration_s: hours * 3600.0,
        threshold_km: 5.0,
        primaries: None,
        exclude_same_launch: false,
        assumptions: satrack::conjunction::Assumptions { sigma_ric_km: [0.1, 0.3, 0.1], hard_body_radius_km: 0.02 },
        budget: satrack::conjunction::Budget::unbounded(),
        cancel: satrack::cancel::Cancel::new(),
    };
    let clock = std::time::Instant::now();
    let screened = screen(&objects, &screening)?;
    let elapsed = clock.elapsed();
    println!(
        "{} objects, {hours} h: {} conjunctions, {} failed, {} pair tests, {} candidates, {} refinement propagations, {:.3} s",
        objects.len(),
        screened.conjunctions.len(),
        screened.failed.len(),
        screened.pair_tests,
        screened.candidates,
        screened.refinement,
        elapsed.as_secs_f64()
    );
    let shown = if args.next().as_deref() == Some("all") { usize::MAX } else { 5 };
    for c in screened.conjunctions.iter().take(shown) {
        println!(
            "{} {} {} {:.3} km {:.3} km/s",
            c.tca.to_rfc3339_tenth_millis(),
            objects[c.primary].norad_id,
            objects[c.secondary].norad_id,
            c.miss_km,
            c.relative_speed_km_s()
        );
    }
    Ok(())
}
