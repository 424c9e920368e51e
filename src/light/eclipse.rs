//! Eclipses: when a satellite enters and leaves the Earth's penumbra and umbra.
//!
//! The shadow is that of [`crate::light::shadow`], of the ellipsoid or the
//! sphere ([`EarthShadow`]): from the satellite, the Sun's disc (angular
//! radius a) and the Earth's (b, its limb toward the Sun) with centres c apart. The satellite
//! is in the penumbra or deeper while c < a + b, and in the umbra while
//! c < b − a. Both margins are smooth functions of time; the search samples
//! them on a grid of the pass search's step (two degrees of true anomaly at
//! perigee, at most 300 s: 1° of a GEO orbit), refines every sign change to
//! 0.01 s (Illinois false position), and refines every local minimum that stays
//! positive on the grid (Brent's search), so that a grazing eclipse shorter
//! than a step is still found.

use crate::elements::ElementSet;
use crate::frames::Vector;
use crate::light::shadow::EarthShadow;
use crate::propagate::{PropagationError, Propagator};
use crate::search::{bracketed_root, brent_maximum, search_step_s};
use crate::time::Instant;

/// Events are refined to this many seconds.
const TOLERANCE_S: f64 = 0.01;

/// One eclipse: its events, each `None` where it lies outside the window or
/// does not happen (a graze through the penumbra has no umbra).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Eclipse {
    /// The satellite enters the penumbra (the solar disc starts to be covered).
    pub penumbra_entry: Option<Instant>,
    /// It enters the umbra (the whole disc is covered).
    pub umbra_entry: Option<Instant>,
    /// It leaves the umbra.
    pub umbra_exit: Option<Instant>,
    /// It leaves the penumbra (the whole disc is in view again).
    pub penumbra_exit: Option<Instant>,
}

/// The eclipses of the satellite between `start` and `stop`, in time order,
/// with the Sun's geocentric TEME position given by `sun_teme_km`, in the
/// shadow of `shadow`.
///
/// # Errors
/// A [`PropagationError`] met while sampling.
pub fn eclipses(
    set: &ElementSet,
    propagator: &Propagator,
    sun_teme_km: impl Fn(Instant) -> Vector,
    start: Instant,
    stop: Instant,
    shadow: EarthShadow,
) -> Result<Vec<Eclipse>, PropagationError> {
    let span = stop.seconds_since(start).max(0.0);
    let step = search_step_s(set).min(span.max(1.0));
    let count = (span / step).ceil() as usize + 1;
    let offsets: Vec<f64> = (0..count).map(|k| (k as f64 * step).min(span)).collect();
    let time = |t: f64| start.checked_add_seconds(t).unwrap_or(start);
    let times: Vec<Instant> = offsets.iter().map(|&t| time(t)).collect();
    let states = propagator.states(&times)?;
    let grid: Vec<(f64, f64)> =
        states.iter().zip(&times).map(|(state, &t)| shadow.edges(&state.position_km, &sun_teme_km(t))).collect();
    // Refinements start from the integrator state at the window's end nearer
    // the epoch, so that a resonant orbit far from its epoch does not walk out
    // from the epoch again for every evaluation.
    let epoch = propagator.epoch();
    let mut base = propagator.sampler();
    if start >= epoch {
        base.at(start)?;
    } else if stop <= epoch {
        base.at(stop)?;
    }
    let at = |t: f64| -> Result<(f64, f64), PropagationError> {
        let instant = time(t);
        Ok(shadow.edges(&base.clone().at(instant)?.position_km, &sun_teme_km(instant)))
    };

    // Crossings of each margin: (time, entering).
    let mut events: Vec<(f64, usize, bool)> = Vec::new();
    for (which, pick) in [(0usize, (|m: (f64, f64)| m.0) as fn((f64, f64)) -> f64), (1, |m: (f64, f64)| m.1)] {
        let f = |t: f64| at(t).map(pick);
        for i in 0..count.saturating_sub(1) {
            let (t0, t1) = (offsets[i], offsets[i + 1]);
            let (f0, f1) = (pick(grid[i]), pick(grid[i + 1]));
            if (f0 >= 0.0) != (f1 >= 0.0) {
                events.push((bracketed_root(f, (t0, f0), (t1, f1), TOLERANCE_S)?, which, f1 < 0.0));
            } else if i > 0 && f0 >= 0.0 {
                // A dip below zero between samples: the grid's local minimum.
                let fp = pick(grid[i - 1]);
                if f0 <= fp && f0 <= f1 {
                    let (tm, neg) = brent_maximum(|t| f(t).map(|v| -v), offsets[i - 1], t1, TOLERANCE_S)?;
                    if -neg < 0.0 {
                        events.push((bracketed_root(f, (offsets[i - 1], fp), (tm, -neg), TOLERANCE_S)?, which, true));
                        events.push((bracketed_root(f, (tm, -neg), (t1, f1), TOLERANCE_S)?, which, false));
                    }
                }
            }
        }
    }
    events.sort_by(|a, b| a.0.total_cmp(&b.0));

    // Assemble: an eclipse runs from the penumbra entry (or the window start,
    // when it starts in shadow) to the penumbra exit (or the window end).
    let mut found = Vec::new();
    let mut current = (grid.first().is_some_and(|m| m.0 < 0.0)).then_some(Eclipse {
        penumbra_entry: None,
        umbra_entry: None,
        umbra_exit: None,
        penumbra_exit: None,
    });
    for (t, which, entering) in events {
        let instant = Some(time(t));
        match (which, entering, current.as_mut()) {
            (0, true, None) => {
                current =
                    Some(Eclipse { penumbra_entry: instant, umbra_entry: None, umbra_exit: None, penumbra_exit: None })
            }
            (0, false, Some(eclipse)) => {
                eclipse.penumbra_exit = instant;
                found.push(*eclipse);
                current = None;
            }
            (1, true, Some(eclipse)) => eclipse.umbra_entry = instant,
            (1, false, Some(eclipse)) => eclipse.umbra_exit = instant,
            _ => {}
        }
    }
    found.extend(current);
    Ok(found)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::parse_tle;
    use crate::propagate::{Model, PropagationError, Sampler, StateVector};
    use std::cell::RefCell;

    /// The states along a scan that steps forward and bisects within its
    /// last step: the resonance integrator walks out from the epoch once a
    /// scan rather than at every call, as `Propagator::at` does.
    struct Walk<'a> {
        propagator: &'a Propagator,
        /// The sampler at the scan's front, and that front's time.
        ahead: (Sampler<'a>, Instant),
        /// The sampler before the last step forward, and its time.
        behind: (Sampler<'a>, Instant),
    }

    impl<'a> Walk<'a> {
        fn new(propagator: &'a Propagator) -> Self {
            let origin = Instant::parse_rfc3339("1957-10-04T00:00:00Z").unwrap();
            Self { propagator, ahead: (propagator.sampler(), origin), behind: (propagator.sampler(), origin) }
        }

        fn at(&mut self, time: Instant) -> Result<StateVector, PropagationError> {
            if time >= self.ahead.1 {
                self.behind = self.ahead.clone();
                self.ahead.1 = time;
                self.ahead.0.at(time)
            } else if time >= self.behind.1 {
                self.behind.0.clone().at(time)
            } else {
                // A new scan from its start.
                *self = Self::new(self.propagator);
                self.at(time)
            }
        }
    }

    /// Times where `lit(t)` changes over [0, span], by a 1 s scan and bisection
    /// to 1 ms: the reference the search is held to.
    fn scanned(lit: impl Fn(f64) -> bool, span: f64) -> Vec<(f64, bool)> {
        let mut changes = Vec::new();
        let mut previous = lit(0.0);
        let mut t = 1.0;
        while t <= span {
            let now = lit(t);
            if now != previous {
                let (mut a, mut b) = (t - 1.0, t);
                while b - a > 1e-3 {
                    let m = 0.5 * (a + b);
                    if lit(m) == previous { a = m } else { b = m }
                }
                changes.push((0.5 * (a + b), now));
                previous = now;
            }
            t += 1.0;
        }
        changes
    }

    const ISS: &str = "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
                       2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";

    #[test]
    fn events_match_a_fine_scan_of_the_sunlit_fraction() {
        // A Sun fixed far off near the orbit's plane: one eclipse a revolution.
        let sun = Vector::new(0.3, 0.9, 0.3).normalize() * 1.496e8;
        let found = checked_against_a_scan(ISS, "2023-07-05T02:37:56Z", 0.25, |_| sun);
        assert!(found.len() >= 3, "{} eclipses", found.len());
    }

    #[test]
    fn a_window_that_starts_or_ends_in_shadow_says_so() {
        let set = parse_tle(ISS, true).unwrap();
        let propagator = Propagator::new(&set, Model::Sgp4).unwrap();
        let sun = Vector::new(0.3, 0.9, 0.3).normalize() * 1.496e8;
        let day = set.epoch.checked_add_seconds(6.0 * 3_600.0).unwrap();
        let all = eclipses(&set, &propagator, |_| sun, set.epoch, day, EarthShadow::Ellipsoid).unwrap();
        let first = all.iter().find(|e| e.penumbra_entry.is_some() && e.umbra_entry.is_some()).unwrap();
        // From the middle of its umbra to before its exit from the penumbra.
        let (umbra_in, umbra_out) = (first.umbra_entry.unwrap(), first.umbra_exit.unwrap());
        let middle = umbra_in.checked_add_seconds(0.5 * umbra_out.seconds_since(umbra_in)).unwrap();
        let before_exit = first.penumbra_exit.unwrap().checked_add_seconds(-2.0).unwrap();
        let cut = eclipses(&set, &propagator, |_| sun, middle, before_exit, EarthShadow::Ellipsoid).unwrap();
        assert_eq!(cut.len(), 1);
        assert_eq!((cut[0].penumbra_entry, cut[0].umbra_entry, cut[0].penumbra_exit), (None, None, None));
        let exit = cut[0].umbra_exit.unwrap();
        assert!((exit.seconds_since(umbra_out)).abs() < 0.02, "{exit} against {umbra_out}");
    }

    /// The eclipses of `tle` over `days` from `start` with the Sun at `sun`,
    /// each event checked against a 1 s scan of the sunlit fraction.
    fn checked_against_a_scan(tle: &str, start: &str, days: f64, sun: impl Fn(Instant) -> Vector) -> Vec<Eclipse> {
        let set = parse_tle(tle, true).unwrap();
        let propagator = Propagator::new(&set, Model::Sgp4).unwrap();
        let start = Instant::parse_rfc3339(start).unwrap();
        let span = days * 86_400.0;
        let found =
            eclipses(&set, &propagator, &sun, start, start.checked_add_seconds(span).unwrap(), EarthShadow::Ellipsoid)
                .unwrap();
        let walk = RefCell::new(Walk::new(&propagator));
        let fraction = |t: f64| {
            let time = start.checked_add_seconds(t).unwrap();
            EarthShadow::Ellipsoid.sunlit_fraction(&walk.borrow_mut().at(time).unwrap().position_km, &sun(time))
        };
        let offset = |i: Option<Instant>| i.map(|i| i.seconds_since(start));
        let reference: Vec<(f64, bool)> =
            scanned(|t| fraction(t) >= 1.0, span).into_iter().chain(scanned(|t| fraction(t) > 0.0, span)).collect();
        let mut ours: Vec<f64> = found
            .iter()
            .flat_map(|e| [e.penumbra_entry, e.umbra_entry, e.umbra_exit, e.penumbra_exit])
            .filter_map(offset)
            .collect();
        let mut theirs: Vec<f64> = reference.iter().map(|&(t, _)| t).collect();
        ours.sort_by(f64::total_cmp);
        theirs.sort_by(f64::total_cmp);
        assert_eq!(ours.len(), theirs.len(), "{ours:?} against {theirs:?}");
        for (a, b) in ours.iter().zip(&theirs) {
            assert!((a - b).abs() < 0.1, "{a} against {b}");
        }
        found
    }

    /// [`checked_against_a_scan`] with the real Sun as the service's searches
    /// take it: a [`SunTrack`](crate::light::sky::SunTrack) over the span,
    /// whose nodes are the series' exact positions (the track's own test
    /// holds it to them).
    fn checked_against_the_real_sun(tle: &str, start: &str, days: f64) -> Vec<Eclipse> {
        let from = Instant::parse_rfc3339(start).unwrap();
        let sun = crate::light::sky::SunTrack::new(from, from.checked_add_seconds(days * 86_400.0).unwrap());
        checked_against_a_scan(tle, start, days, |time| sun.at(time))
    }

    const INTELSAT_901: &str = "1 26824U 01024A   23184.62650263 -.00000195  00000+0  00000+0 0  9991\n\
                                2 26824   0.0344 277.1105 0001318 192.7429   9.5756  1.00269622 80766";

    #[test]
    fn a_geostationary_satellite_is_eclipsed_near_the_equinoxes_only() {
        // Around the September equinox: one eclipse a night, about 70 minutes of umbra.
        let equinox = checked_against_the_real_sun(INTELSAT_901, "2023-09-22T00:00:00Z", 3.0);
        assert_eq!(equinox.len(), 3);
        for eclipse in &equinox {
            let umbra = eclipse.umbra_exit.unwrap().seconds_since(eclipse.umbra_entry.unwrap());
            assert!((60.0 * 60.0..72.0 * 60.0).contains(&umbra), "{umbra} s of umbra");
        }
        // At the June solstice the anti-solar direction stands 23° from the GEO
        // ring, and the Earth seen from GEO is only 8.7° in radius.
        assert!(checked_against_the_real_sun(INTELSAT_901, "2023-06-20T00:00:00Z", 3.0).is_empty());
    }

    #[test]
    fn a_molniya_orbit_matches_the_scan() {
        let meridian_7 = "1 40296U 14069A   23185.47041009 -.00000155  00000+0  00000+0 0  9995\n\
                          2 40296  63.6127 339.5984 7126346 273.6989  14.7283  2.00604662 63585";
        let found = checked_against_the_real_sun(meridian_7, "2023-07-05T00:00:00Z", 4.0);
        assert!(!found.is_empty());
    }

    /// No eclipse of the real catalog's deep-space objects (GEO, Molniya and
    /// other HEO, navigation MEO) is missed, nor any event misplaced: a day
    /// across the 2023 September equinox, when every GEO object is eclipsed,
    /// scanned every 30 s with each change refined by bisection.
    #[test]
    fn the_deep_space_catalog_matches_a_fine_scan_at_the_equinox() {
        use rayon::prelude::*;
        const STEP_S: f64 = 30.0;
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/catalog/active-2023-07-04.txt");
        let catalog = crate::elements::parse_catalog(&std::fs::read_to_string(path).unwrap(), true);
        let deep: Vec<&ElementSet> =
            catalog.iter().filter_map(|entry| entry.result.as_ref().ok()).filter(|set| set.deep_space()).collect();
        assert_eq!(deep.len(), 772);
        let start = Instant::parse_rfc3339("2023-09-23T00:00:00Z").unwrap();
        let span = 86_400.0;
        let stop = start.checked_add_seconds(span).unwrap();
        let sun = crate::light::sky::SunTrack::new(start, stop);
        // Per object: (events compared, events only the search found, eclipses).
        let counts: Vec<(usize, usize, usize)> = deep
            .par_iter()
            .filter_map(|set| {
                let propagator = Propagator::new(set, Model::Sgp4).ok()?;
                let walk = RefCell::new(Walk::new(&propagator));
                let fraction = |t: f64| -> Option<f64> {
                    let time = start.checked_add_seconds(t).unwrap();
                    Some(
                        EarthShadow::Ellipsoid
                            .sunlit_fraction(&walk.borrow_mut().at(time).ok()?.position_km, &sun.at(time)),
                    )
                };
                // Decayed or failing objects are not what this test is about.
                fraction(0.0)?;
                fraction(span)?;
                let found = eclipses(set, &propagator, |t| sun.at(t), start, stop, EarthShadow::Ellipsoid).unwrap();
                // (time, is the umbra's boundary, entering) from the scan.
                let mut theirs: Vec<(f64, bool, bool)> = Vec::new();
                for (umbra, shadowed) in [(false, (|f: f64| f < 1.0) as fn(f64) -> bool), (true, |f: f64| f <= 0.0)] {
                    let lit = |t: f64| shadowed(fraction(t).unwrap());
                    let mut previous = lit(0.0);
                    let mut t = 0.0;
                    while t < span {
                        let next = (t + STEP_S).min(span);
                        let now = lit(next);
                        if now != previous {
                            let (mut a, mut b) = (t, next);
                            while b - a > 1e-3 {
                                let m = 0.5 * (a + b);
                                if lit(m) == previous { a = m } else { b = m }
                            }
                            theirs.push((0.5 * (a + b), umbra, now));
                            previous = now;
                        }
                        t = next;
                    }
                }
                let ours: Vec<(f64, bool, bool)> = found
                    .iter()
                    .flat_map(|e| {
                        [(e.penumbra_entry, false, true), (e.umbra_entry, true, true), (e.umbra_exit, true, false)]
                            .into_iter()
                            .chain([(e.penumbra_exit, false, false)])
                    })
                    .filter_map(|(time, umbra, entering)| Some((time?.seconds_since(start), umbra, entering)))
                    .collect();
                // Every change the scan saw, the search found, to 0.1 s.
                for &(t, umbra, entering) in &theirs {
                    assert!(
                        ours.iter().any(|&(u, k, e)| k == umbra && e == entering && (u - t).abs() < 0.1),
                        "{}: the scan's {} {} at {t:.3} s is not among {ours:?}",
                        set.norad_id(),
                        if umbra { "umbra" } else { "penumbra" },
                        if entering { "entry" } else { "exit" },
                    );
                }
                // What the search found beyond the scan lies between two of its
                // own events closer than a scan step (the scan stepped over it),
                // and the fraction there says so.
                let extra: Vec<_> = ours
                    .iter()
                    .filter(|&&(u, k, e)| !theirs.iter().any(|&(t, kk, ee)| kk == k && ee == e && (u - t).abs() < 0.1))
                    .collect();
                for &&(u, umbra, entering) in &extra {
                    let partner = ours.iter().find(|&&(v, k, e)| k == umbra && e != entering && (v - u).abs() < STEP_S);
                    let &(v, ..) = partner.unwrap_or_else(|| panic!("{}: an unmatched event at {u} s", set.norad_id()));
                    let middle = fraction(0.5 * (u + v)).unwrap();
                    let inside = entering == (v > u);
                    let shadowed = if umbra { middle <= 0.0 } else { middle < 1.0 };
                    assert_eq!(shadowed, inside, "{}: the short event at {u} s", set.norad_id());
                }
                Some((theirs.len(), extra.len(), found.len()))
            })
            .collect();
        let objects = counts.len();
        let (events, extra, found) = counts.iter().fold((0, 0, 0), |s, c| (s.0 + c.0, s.1 + c.1, s.2 + c.2));
        let eclipsed = counts.iter().filter(|c| c.2 > 0).count();
        // Measured: all 772 propagate, 628 are eclipsed, 817 eclipses, 3,128 events.
        assert!(objects >= 760, "{objects} objects");
        assert!(eclipsed >= 600 && found >= 800 && events >= 3_000, "{eclipsed} eclipsed, {found}, {events} events");
        assert!(extra <= events / 100, "{extra} events the scan did not see");
    }

    /// Orekit 13's EclipseDetector on a OneAxisEllipsoid (WGS84, and f = 0
    /// for the sphere) with the same apparent Sun (DE421 through Skyfield,
    /// tabulated; tests/fixtures/shadow/generate.py): every penumbra and
    /// umbra entry and exit of a polar LEO, the ISS, a GEO satellite near the
    /// equinox and a Molniya orbit within 0.1 s, for both shapes. The sphere
    /// differs from the ellipsoid by seconds (up to 12.8 s on the ISS's
    /// grazing July eclipses), which the test states too.
    #[test]
    fn events_match_orekits_eclipse_detector_on_the_ellipsoid_and_the_sphere() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/shadow/orekit.json");
        let fixture: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let mut worst_shape_gap = 0.0f64;
        for case in fixture["cases"].as_array().unwrap() {
            let id = case["id"].as_str().unwrap();
            let set = parse_tle(case["tle"].as_str().unwrap(), true).unwrap();
            let propagator = Propagator::new(&set, Model::Sgp4).unwrap();
            let start = Instant::parse_rfc3339(case["start"].as_str().unwrap()).unwrap();
            let stop = start.checked_add_seconds(case["duration_s"].as_f64().unwrap()).unwrap();
            let sun = TabulatedSun::of(&case["sun"], start);
            let mut found_by_shape = Vec::new();
            for (shadow, name) in [(EarthShadow::Ellipsoid, "ellipsoid"), (EarthShadow::Sphere, "sphere")] {
                let found = eclipses(&set, &propagator, |t| sun.at(t), start, stop, shadow).unwrap();
                let offsets = |events: [Option<Instant>; 2]| -> Vec<f64> {
                    events.iter().flatten().map(|t| t.seconds_since(start)).collect()
                };
                let ours: Vec<(&str, Vec<f64>)> = vec![
                    ("penumbra", found.iter().flat_map(|e| offsets([e.penumbra_entry, e.penumbra_exit])).collect()),
                    ("umbra", found.iter().flat_map(|e| offsets([e.umbra_entry, e.umbra_exit])).collect()),
                ];
                let mut worst = 0.0f64;
                for (kind, ours) in &ours {
                    let theirs: Vec<f64> = case["orekit"][name][kind]
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|e| e["offset_s"].as_f64().unwrap())
                        .collect();
                    assert_eq!(ours.len(), theirs.len(), "{id} {name} {kind}: {ours:?} against {theirs:?}");
                    for (a, b) in ours.iter().zip(&theirs) {
                        worst = worst.max((a - b).abs());
                    }
                }
                eprintln!("{id} {name}: {} eclipses, events within {worst:.4} s of Orekit's", found.len());
                assert!(worst < 0.1, "{id} {name}: {worst} s from Orekit");
                found_by_shape.push(ours);
            }
            for ((_, ellipsoid), (_, sphere)) in found_by_shape[0].iter().zip(&found_by_shape[1]) {
                for (a, b) in ellipsoid.iter().zip(sphere) {
                    worst_shape_gap = worst_shape_gap.max((a - b).abs());
                }
            }
        }
        eprintln!("the sphere's events are up to {worst_shape_gap:.1} s from the ellipsoid's");
        assert!(worst_shape_gap > 5.0, "the two shapes should differ by seconds: {worst_shape_gap} s");
    }

    /// The fixture's Sun table, interpolated by Lagrange over the 8 nodes
    /// around each time, as its generator interpolates it for Orekit.
    struct TabulatedSun {
        start: Instant,
        first_offset_s: f64,
        step_s: f64,
        nodes: Vec<Vector>,
    }

    impl TabulatedSun {
        fn of(table: &serde_json::Value, start: Instant) -> Self {
            let nodes = table["position_teme_km"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| Vector::from_iterator(v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap())))
                .collect();
            Self {
                start,
                first_offset_s: table["first_offset_s"].as_f64().unwrap(),
                step_s: table["step_s"].as_f64().unwrap(),
                nodes,
            }
        }

        fn at(&self, time: Instant) -> Vector {
            const NODES: usize = 8;
            let t = time.seconds_since(self.start) - self.first_offset_s;
            let below = (t / self.step_s).floor() as isize - NODES as isize / 2 + 1;
            let k = below.clamp(0, (self.nodes.len() - NODES) as isize) as usize;
            let mut sum = Vector::zeros();
            for i in k..k + NODES {
                let mut weight = 1.0;
                for j in k..k + NODES {
                    if j != i {
                        weight *= (t - j as f64 * self.step_s) / ((i as f64 - j as f64) * self.step_s);
                    }
                }
                sum += self.nodes[i] * weight;
            }
            sum
        }
    }
}
