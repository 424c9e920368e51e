//! When a pass can be seen by eye (Heavens-Above's convention, docs/conventions.md): the
//! satellite above the mask, lit (`sunlit_fraction` ≥ 0.5) and the observer's
//! Sun at or below a limit (−6° by default: the end of civil twilight).
//!
//! Inside a pass the elevation is above the mask throughout (the search made
//! the pass so), which leaves two conditions, each a smooth margin that is
//! non-negative when it holds:
//! * the shadow margin of [`EarthShadow::margin`] (ν − 0.5, continued
//!   linearly beyond the penumbra), from the satellite's position;
//! * the Sun margin, the limit minus the observer's Sun elevation: no
//!   propagation, only the shared [`SunTrack`].
//!
//! Both are taken on the pass search's own samples inside the pass (their
//! TEME positions are kept), with AOS, TCA and LOS added, the Sun margin only
//! when the Sun can reach the limit within the pass; every sign change is
//! refined by Illinois false position to [`TOLERANCE_S`], and every local
//! extremum of a margin that does not change sign on the samples is refined by
//! Brent's search, so that a crossing pair between two samples (a graze of the
//! shadow's edge, a Sun that touches the limit) is found as the pass search
//! finds a grazing pass. The windows are then the stretches where both hold.
//! A pass whose Sun margin stays negative throughout is daylight and, when only
//! visible passes are asked for, is dropped before any shadow work.

use super::{Horizon, Look, Pass, PassEnds, Search};
use crate::elements::ElementSet;
use crate::frames::{Earth, Site, Vector, ecef_to_geodetic};
use crate::light::magnitude::{magnitude, phase_angle_deg};
use crate::light::shadow::EarthShadow;
use crate::light::sky::SunTrack;
use crate::propagate::{PropagationError, Propagator};
use crate::search::{bracketed_root, brent_maximum};
use crate::time::Instant;
use crate::work::Work;

/// Window ends, shadow crossings and extrema are refined to this many seconds.
pub const TOLERANCE_S: f64 = 0.01;

/// The fastest the observer's Sun elevation can change, degrees a second: the
/// Sun's direction turns in the Earth's frame at the Earth's rotation rate
/// (0.004178°/s) plus its own motion along the ecliptic (0.0000114°/s); a
/// margin of 1% above their sum.
const SUN_ELEVATION_RATE_DEG_S: f64 = 0.00423;

/// The cost of one exact Sun position ([`crate::light::sky::sun`]: the VSOP87 and
/// nutation series), in propagations: the ratio of their benchmarks
/// (benches/README.md, "Units of work"), rounded up.
const SUN_NODE: u64 = 10;

/// What decides whether a pass is visible.
#[derive(Debug, Clone, Copy)]
pub struct Lighting<'a> {
    /// The Sun over the search window (shared by all the satellites of a catalog).
    pub sun: &'a SunTrack,
    /// The highest observer's Sun elevation at which a pass counts as visible, degrees.
    pub max_sun_elevation_deg: f64,
    /// The satellite's magnitude at 1,000 km and 90° phase angle, for the
    /// windows' brightest magnitudes; `None` leaves them out.
    pub standard_magnitude: Option<f64>,
    /// Keep only the visible passes (and skip the shadow work of daylight ones).
    pub visible_only: bool,
    /// The body whose shadow decides whether the satellite is lit.
    pub shadow: EarthShadow,
}

impl Lighting<'_> {
    /// The work of the Sun's track from `start` to `stop` ([`SunTrack::new`]),
    /// done once however many searches share it.
    pub fn sun_work(start: Instant, stop: Instant) -> Work {
        Work::evaluations(SunTrack::node_count(start, stop) * SUN_NODE)
    }
}

/// How a pass can be seen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VisibilityType {
    /// It has at least one [`VisibleWindow`].
    Visible,
    /// The observer's Sun is above the limit throughout.
    Daylight,
    /// The Sun allows part of the pass, but the satellite is in shadow throughout that part.
    Eclipsed,
}

/// The visibility of one pass.
#[derive(Debug, Clone, PartialEq)]
pub struct Visibility {
    /// Visible, daylight or eclipsed.
    pub kind: VisibilityType,
    /// The observer's Sun elevation at AOS (topocentric, geometric, no refraction), degrees.
    pub sun_elevation_aos_deg: f64,
    /// The observer's Sun elevation at TCA, degrees.
    pub sun_elevation_tca_deg: f64,
    /// The observer's Sun elevation at LOS, degrees.
    pub sun_elevation_los_deg: f64,
    /// The maximal intervals in which the satellite can be seen, in time order.
    pub windows: Vec<VisibleWindow>,
    /// The first time inside the pass the sunlit fraction falls through 0.5.
    pub shadow_entry: Option<Instant>,
    /// The first time inside the pass the sunlit fraction rises through 0.5.
    pub shadow_exit: Option<Instant>,
}

/// A maximal interval of a pass in which the satellite can be seen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VisibleWindow {
    /// Its start.
    pub start: Instant,
    /// The time of the highest elevation inside it (TCA only when TCA is inside).
    pub highest: Instant,
    /// Its end.
    pub end: Instant,
    /// Elevation at the start, degrees.
    pub start_elevation_deg: f64,
    /// Elevation at the highest point, degrees.
    pub highest_elevation_deg: f64,
    /// Elevation at the end, degrees.
    pub end_elevation_deg: f64,
    /// Azimuth at the start, degrees from north through east.
    pub start_azimuth_deg: f64,
    /// Azimuth at the highest point, degrees.
    pub highest_azimuth_deg: f64,
    /// Azimuth at the end, degrees.
    pub end_azimuth_deg: f64,
    /// The least (brightest) visual magnitude inside the window, when a
    /// standard magnitude was given.
    pub brightest_magnitude: Option<f64>,
}

/// As [`passes`](super::passes), with each pass's [`Visibility`] under `lighting`; when
/// `lighting.visible_only`, only the passes of type
/// [`VisibilityType::Visible`].
///
/// # Errors
/// A [`PropagationError`] met while sampling (e.g. the satellite decays).
///
/// # Example
/// ```
/// use satrack::{elements::parse_tle, frames::{Earth, Site}, propagate::{Model, Propagator}, time::Instant};
/// use satrack::{light::{shadow::EarthShadow, sky::SunTrack}, passes::{Horizon, Lighting, visible_passes}};
/// let set = parse_tle("1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
///                      2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577", true)?;
/// let propagator = Propagator::new(&set, Model::Sgp4)?;
/// let site = Site::new(Earth::Wgs84, 48.8566, 2.3522, 35.0); // Paris
/// let start = Instant::parse_rfc3339("2023-07-05T00:00:00Z")?;
/// let stop = start.checked_add_seconds(86_400.0).unwrap();
/// let sun = SunTrack::new(start, stop);
/// let lighting = Lighting { sun: &sun, max_sun_elevation_deg: -6.0, standard_magnitude: Some(-1.8), visible_only: true, shadow: EarthShadow::Ellipsoid };
/// let found = visible_passes(&set, &propagator, &site, start, stop, &Horizon::flat(10.0), &lighting)?;
/// assert!(found.iter().all(|p| !p.visibility.as_ref().unwrap().windows.is_empty()));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn visible_passes(
    set: &ElementSet,
    propagator: &Propagator,
    site: &Site,
    start: Instant,
    stop: Instant,
    horizon: &Horizon,
    lighting: &Lighting<'_>,
) -> Result<Vec<Pass>, PropagationError> {
    super::search(set, propagator, site, start, stop, horizon, Some(lighting))
}

/// The work of [`visible_passes`] from `start` to `stop`: that of the search
/// ([`search_work`](super::search_work)) and a third of its grid more for the visibility. Over the
/// real catalog the visibility made 6 evaluations a pass (283,000 for the
/// 47,057 passes of a day over Porto Alegre, where the search made 3.6
/// million), but its Sun and shadow margins at every sample inside a pass
/// cost more: in all it added 20–30% to the search's time, where a third of
/// the grid adds 27% to its estimate. The Sun's track is shared and counted
/// by its caller ([`Lighting::sun_work`]).
pub fn visible_search_work(set: &ElementSet, propagator: &Propagator, start: Instant, stop: Instant) -> Work {
    let grid = super::search_samples(set, stop.seconds_since(start)) as u64;
    super::search_work(set, propagator, start, stop) + Work::evaluations(grid / 3)
}

/// The crossings of zero of a margin `f` sampled as `values` at `times`
/// (increasing): (time, rising), in time order. A sign change between two
/// samples is refined to a root; a local extremum on the same side as both
/// its neighbours is refined, and when it reaches the other side, the two
/// crossings around it are found.
fn crossings(
    times: &[f64],
    values: &[f64],
    mut f: impl FnMut(f64) -> Result<f64, PropagationError>,
) -> Result<Vec<(f64, bool)>, PropagationError> {
    let mut found = Vec::new();
    for i in 0..times.len().saturating_sub(1) {
        let (f0, f1) = (values[i], values[i + 1]);
        if (f0 >= 0.0) != (f1 >= 0.0) {
            found.push((bracketed_root(&mut f, (times[i], f0), (times[i + 1], f1), TOLERANCE_S)?, f1 >= 0.0));
        } else if i > 0 {
            let fp = values[i - 1];
            let is_max = f0 >= fp && f0 >= f1 && f0 < 0.0 && fp < 0.0;
            let is_min = f0 <= fp && f0 <= f1 && f0 >= 0.0 && fp >= 0.0;
            if !(is_max || is_min) {
                continue;
            }
            let sign = if is_max { 1.0 } else { -1.0 };
            let (tp, t1) = (times[i - 1], times[i + 1]);
            let (tm, fm) = brent_maximum(|t| Ok(sign * f(t)?), tp, t1, TOLERANCE_S)?;
            let fm = sign * fm;
            if (fm >= 0.0) == is_max {
                found.push((bracketed_root(&mut f, (tp, fp), (tm, fm), TOLERANCE_S)?, is_max));
                found.push((bracketed_root(&mut f, (tm, fm), (t1, f1), TOLERANCE_S)?, !is_max));
            }
        }
    }
    found.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(found)
}

impl Search<'_> {
    /// The Sun's TEME position at `t` seconds from the window start, km.
    fn sun_teme(&self, lighting: &Lighting<'_>, t: f64) -> Vector {
        lighting.sun.at(self.elevation.time(t))
    }

    /// The observer's Sun elevation at `t` from `observer`, degrees.
    fn sun_elevation_deg(&self, lighting: &Lighting<'_>, observer: &Site, t: f64) -> f64 {
        let time = self.elevation.time(t);
        observer.elevation_deg(&observer.rotation(time).position(&lighting.sun.at(time)))
    }

    /// The observer's position in TEME at `t`, km.
    fn site_teme(&self, t: f64) -> Vector {
        let site = self.elevation.site;
        site.rotation(self.elevation.time(t)).position_in_teme(&site.position_km)
    }

    /// The Sun margin at `t`: non-negative while the Sun allows a sighting.
    fn sun_margin(&self, lighting: &Lighting<'_>, observer: &Site, t: f64) -> f64 {
        lighting.max_sun_elevation_deg - self.sun_elevation_deg(lighting, observer, t)
    }

    /// The shadow margin at `t`, propagating where no sample has it.
    fn shadow_margin_at(&self, lighting: &Lighting<'_>, t: f64) -> Result<f64, PropagationError> {
        Ok(lighting.shadow.margin(&self.look_at(t)?.teme_km, &self.sun_teme(lighting, t)))
    }

    /// The visibility of the pass between `ends`; `None` for a pass that is not
    /// visible when only visible ones are wanted.
    pub(super) fn visibility(
        &self,
        ends: &PassEnds,
        lighting: &Lighting<'_>,
    ) -> Result<Option<Visibility>, PropagationError> {
        let (aos, los) = (ends.aos.0, ends.los.0);
        let inside = self.grid.partition_point(|&g| g <= aos)..self.grid.partition_point(|&g| g < los);
        let mut nodes = vec![ends.aos, ends.tca, ends.los];
        nodes.extend(inside.filter_map(|i| self.looks[i].map(|look| (self.grid[i], look))));
        nodes.sort_by(|a, b| a.0.total_cmp(&b.0));
        nodes.dedup_by(|a, b| a.0 == b.0);
        let times: Vec<f64> = nodes.iter().map(|n| n.0).collect();
        // The observer's Sun is taken along the WGS84 normal, also
        // for a site placed on the sphere, whose own vertical is its radius.
        let place = ecef_to_geodetic(&self.elevation.site.position_km);
        let observer = &Site::new(Earth::Wgs84, place.lat_deg, place.lon_deg, place.alt_km * 1_000.0);

        // The Sun margin, sampled only when it can change sign in the pass.
        let sun_at_aos = self.sun_margin(lighting, observer, aos);
        let sun_crossings = if sun_at_aos.abs() > SUN_ELEVATION_RATE_DEG_S * (los - aos) {
            Vec::new()
        } else {
            let sun: Vec<f64> = times.iter().map(|&t| self.sun_margin(lighting, observer, t)).collect();
            crossings(&times, &sun, |t| Ok(self.sun_margin(lighting, observer, t)))?
        };
        let daylight = sun_crossings.is_empty() && sun_at_aos < 0.0;
        if daylight && lighting.visible_only {
            return Ok(None);
        }
        let shadow: Vec<f64> =
            nodes.iter().map(|(t, look)| lighting.shadow.margin(&look.teme_km, &self.sun_teme(lighting, *t))).collect();
        let shadow_crossings = crossings(&times, &shadow, |t| self.shadow_margin_at(lighting, t))?;

        // Where both margins are non-negative, from AOS to LOS.
        let mut events: Vec<(f64, bool, bool)> =
            shadow_crossings.iter().map(|&(t, rising)| (t, true, rising)).collect();
        events.extend(sun_crossings.iter().map(|&(t, rising)| (t, false, rising)));
        events.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (mut lit, mut allowed) = (shadow[0] >= 0.0, sun_at_aos >= 0.0);
        let mut open = (lit && allowed).then_some(aos);
        let mut spans = Vec::new();
        for (t, is_shadow, rising) in events {
            if is_shadow {
                lit = rising;
            } else {
                allowed = rising;
            }
            match (open, lit && allowed) {
                (None, true) => open = Some(t),
                (Some(start), false) => {
                    spans.push((start, t));
                    open = None;
                }
                _ => {}
            }
        }
        spans.extend(open.map(|start| (start, los)));
        spans.retain(|(start, end)| end > start);
        let windows = spans
            .into_iter()
            .map(|span| self.window(&nodes, span, ends.tca, lighting))
            .collect::<Result<Vec<_>, _>>()?;

        let kind = if !windows.is_empty() {
            VisibilityType::Visible
        } else if daylight {
            VisibilityType::Daylight
        } else {
            VisibilityType::Eclipsed
        };
        if lighting.visible_only && kind != VisibilityType::Visible {
            return Ok(None);
        }
        let first =
            |rising: bool| shadow_crossings.iter().find(|c| c.1 == rising).map(|&(t, _)| self.elevation.time(t));
        Ok(Some(Visibility {
            kind,
            sun_elevation_aos_deg: self.sun_elevation_deg(lighting, observer, aos),
            sun_elevation_tca_deg: self.sun_elevation_deg(lighting, observer, ends.tca.0),
            sun_elevation_los_deg: self.sun_elevation_deg(lighting, observer, los),
            windows,
            shadow_entry: first(false),
            shadow_exit: first(true),
        }))
    }

    /// The greatest of `value` over [start, end]: at an end, or at the best
    /// of `nodes` inside refined between its neighbours (or between the ends
    /// when no node lies inside). `value` comes from a look, as `(t, look)`.
    fn best_in(
        &self,
        nodes: &[(f64, Look)],
        (start, end): (f64, f64),
        ends: [(f64, Look); 2],
        value: impl Fn(f64, &Look) -> f64,
    ) -> Result<(f64, Look), PropagationError> {
        let mut candidates = ends.to_vec();
        let inside = nodes.partition_point(|n| n.0 <= start)..nodes.partition_point(|n| n.0 < end);
        let best = inside.max_by(|&i, &j| value(nodes[i].0, &nodes[i].1).total_cmp(&value(nodes[j].0, &nodes[j].1)));
        let (a, b) = match best {
            Some(k) => {
                candidates.push(nodes[k]);
                (nodes[k - 1].0.max(start), nodes[k + 1].0.min(end))
            }
            None => (start, end),
        };
        if b > a {
            let (t, _) = brent_maximum(|t| Ok(value(t, &self.look_at(t)?)), a, b, TOLERANCE_S)?;
            candidates.push((t, self.look_at(t)?));
        }
        Ok(candidates.into_iter().max_by(|x, y| value(x.0, &x.1).total_cmp(&value(y.0, &y.1))).unwrap_or(ends[0]))
    }

    /// The window over `span`: its ends, highest point and brightest magnitude.
    fn window(
        &self,
        nodes: &[(f64, Look)],
        (start, end): (f64, f64),
        tca: (f64, Look),
        lighting: &Lighting<'_>,
    ) -> Result<VisibleWindow, PropagationError> {
        let ends = [(start, self.look_at(start)?), (end, self.look_at(end)?)];
        // TCA is the pass's highest point, so the window's too when inside it.
        let highest = if (start..=end).contains(&tca.0) {
            tca
        } else {
            self.best_in(nodes, (start, end), ends, |_, look| look.elevation_deg)?
        };
        let brightest_magnitude = match lighting.standard_magnitude {
            Some(standard) => {
                let brightness = |t: f64, look: &Look| {
                    let site = self.site_teme(t);
                    let range_km = (look.teme_km - site).norm();
                    -magnitude(standard, range_km, phase_angle_deg(&look.teme_km, &site, &self.sun_teme(lighting, t)))
                };
                let (t, look) = self.best_in(nodes, (start, end), ends, brightness)?;
                Some(-brightness(t, &look))
            }
            None => None,
        };
        let [(_, first), (_, last)] = ends;
        Ok(VisibleWindow {
            start: self.elevation.time(start),
            highest: self.elevation.time(highest.0),
            end: self.elevation.time(end),
            start_elevation_deg: first.elevation_deg,
            highest_elevation_deg: highest.1.elevation_deg,
            end_elevation_deg: last.elevation_deg,
            start_azimuth_deg: first.azimuth_deg(),
            highest_azimuth_deg: highest.1.azimuth_deg(),
            end_azimuth_deg: last.azimuth_deg(),
            brightest_magnitude,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The crossings of `f` sampled at `times`.
    fn of(f: impl Fn(f64) -> f64, times: &[f64]) -> Vec<(f64, bool)> {
        let values: Vec<f64> = times.iter().map(|&t| f(t)).collect();
        crossings(times, &values, |t| Ok(f(t))).unwrap()
    }

    #[test]
    fn a_crossing_pair_between_samples_is_found_around_the_samples_extremum() {
        // A peak of 0.01 at t = 5.3 that no sample sees: the samples at 0, 5
        // and 10 are all below zero, the one at 5 the highest.
        let peak = of(|t| 0.01 - (t - 5.3) * (t - 5.3), &[0.0, 5.0, 10.0]);
        assert_eq!(peak.len(), 2, "{peak:?}");
        assert!((peak[0].0 - 5.2).abs() < TOLERANCE_S && peak[0].1);
        assert!((peak[1].0 - 5.4).abs() < TOLERANCE_S && !peak[1].1);
        // A dip the samples miss likewise, and a plain sign change.
        let dip = of(|t| (t - 5.3) * (t - 5.3) - 0.01, &[0.0, 5.0, 10.0]);
        assert_eq!(dip.iter().map(|c| c.1).collect::<Vec<_>>(), [false, true]);
        let rise = of(|t| t - 2.5, &[0.0, 5.0, 10.0]);
        assert_eq!(rise.len(), 1);
        assert!((rise[0].0 - 2.5).abs() < TOLERANCE_S && rise[0].1);
        // A peak that stays below zero has no crossing.
        assert!(of(|t| -0.01 - (t - 5.3) * (t - 5.3), &[0.0, 5.0, 10.0]).is_empty());
    }
}
