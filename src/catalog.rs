//! Whole catalogs: every set's position at one time (and how a station sees
//! it), or every set's passes over one station, on all cores of the rayon pool
//! the caller runs them in.

use rayon::prelude::*;

use crate::cancel::Cancel;
use crate::elements::CatalogEntry;
use crate::elements::ElementSet;
use crate::frames::{Earth, EarthOrientation, EarthRotation, Geodetic, LookAngles, Site};
use crate::light::shadow::EarthShadow;
use crate::passes::{Horizon, Lighting, Pass};
use crate::propagate::{Model, Opsmode, PropagationError, Propagator};
use crate::time::Instant;
use crate::work::Work;

/// Where one satellite of a catalog is.
#[derive(Debug, Clone, PartialEq)]
pub struct CatalogPosition {
    /// 0-based index of the set in the catalog.
    pub index: usize,
    /// The satellite's name, if the set had one.
    pub name: Option<String>,
    /// NORAD catalog number.
    pub norad_id: u64,
    /// The sub-satellite point and height.
    pub subpoint: Geodetic,
}

/// One satellite of a catalog as a station sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct CatalogSighting {
    /// Where it is.
    pub position: CatalogPosition,
    /// Its azimuth, elevation, range and range rate from the station: the
    /// apparent elevation with the horizon's refraction.
    pub look: LookAngles,
    /// With the horizon's refraction: the geometric elevation, degrees.
    pub geometric_elevation_deg: Option<f64>,
    /// The fraction of the solar disc it sees past the Earth, in [0, 1]
    /// ([`sunlit_fraction`]).
    pub sunlit_fraction: f64,
}

/// What a station sees of a catalog at one time ([`Catalog::overhead`]): the
/// satellites kept, read highest first, and the sets that failed.
///
/// The sightings stay where their propagation wrote them, in catalog order,
/// and are read through their order by elevation: moving each one into place
/// cost more than sorting them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Overhead {
    /// Every set's sighting (none below the mask) or failure, in catalog order.
    found: Vec<Result<Option<CatalogSighting>, CatalogFailure>>,
    /// The places in `found` of the sightings kept, highest first (ties by index).
    order: Vec<usize>,
}

impl Overhead {
    /// How many satellites were kept.
    pub fn len(&self) -> usize {
        self.order.len()
    }

    /// Whether none was.
    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }

    /// The `rank`-th highest satellite kept, from 0.
    pub fn get(&self, rank: usize) -> Option<&CatalogSighting> {
        self.found.get(*self.order.get(rank)?)?.as_ref().ok()?.as_ref()
    }

    /// The satellites kept, highest first (ties by index).
    pub fn sightings(&self) -> impl Iterator<Item = &CatalogSighting> {
        (0..self.len()).filter_map(|rank| self.get(rank))
    }

    /// The sets that gave no position, in catalog order.
    pub fn failures(&self) -> impl Iterator<Item = &CatalogFailure> {
        self.found.iter().filter_map(|result| result.as_ref().err())
    }
}

/// A set of the catalog that gave no position.
#[derive(Debug, Clone, PartialEq)]
pub struct CatalogFailure {
    /// 0-based index of the set in the catalog.
    pub index: usize,
    /// 1-based line of the set's first line in the submitted text (none for
    /// a set from a JSON array).
    pub line: Option<usize>,
    /// Why: the parse error, or the propagation error (decay, divergence, span).
    pub reason: String,
}

/// How to propagate a catalog.
#[derive(Debug, Clone)]
pub struct CatalogOptions {
    /// The propagation model.
    pub model: Model,
    /// SGP4's operation mode.
    pub opsmode: Opsmode,
    /// The bound on |t − epoch|, days.
    pub max_days_from_epoch: f64,
    /// Stops the work (every propagator carries it, and each set checks it first).
    pub cancel: Cancel,
}

impl CatalogOptions {
    /// The propagator of `set` under these options.
    ///
    /// # Errors
    /// As [`Propagator::new`].
    pub fn propagator(&self, set: &ElementSet) -> Result<Propagator, PropagationError> {
        Ok(Propagator::new(set, self.model)?
            .with_opsmode(self.opsmode)
            .with_max_days_from_epoch(self.max_days_from_epoch)
            .with_cancel(self.cancel.clone()))
    }
}

impl Default for CatalogOptions {
    /// The service's defaults: SGP4 in AFSPC mode, up to ten years (3,650
    /// days) from each epoch, with a token of its own.
    fn default() -> Self {
        Self { model: Model::Sgp4, opsmode: Opsmode::Afspc, max_days_from_epoch: 3650.0, cancel: Cancel::new() }
    }
}

/// A catalog ready to propagate: each entry's set (borrowed) and propagator, or why it has
/// none. Made once, it is estimated ([`Catalog::positions_work`],
/// [`Catalog::passes_work`]) and then propagated without building anything again.
#[derive(Debug, Clone)]
pub struct Catalog<'a> {
    members: Vec<Result<Member<'a>, CatalogFailure>>,
    cancel: Cancel,
}

#[derive(Debug, Clone)]
struct Member<'a> {
    index: usize,
    line: Option<usize>,
    set: &'a ElementSet,
    propagator: Propagator,
}

impl Member<'_> {
    fn failure(&self, error: &PropagationError) -> CatalogFailure {
        CatalogFailure { index: self.index, line: self.line, reason: error.to_string() }
    }
}

impl<'a> Catalog<'a> {
    /// Builds every entry's propagator, on all cores of the current rayon pool.
    pub fn new(entries: &'a [CatalogEntry], options: &CatalogOptions) -> Self {
        let members = entries
            .par_iter()
            .map(|entry| {
                let failure = |reason: String| CatalogFailure { index: entry.index, line: entry.first_line, reason };
                if options.cancel.is_cancelled() {
                    return Err(failure(PropagationError::Cancelled.to_string()));
                }
                let set = entry.result.as_ref().map_err(|e| failure(e.to_string()))?;
                let propagator = options.propagator(set).map_err(|e| failure(e.to_string()))?;
                Ok(Member { index: entry.index, line: entry.first_line, set, propagator })
            })
            .collect();
        Self { members, cancel: options.cancel.clone() }
    }

    /// How many entries the catalog has (with or without a propagator).
    pub fn len(&self) -> usize {
        self.members.len()
    }

    /// Whether the catalog has no entries.
    pub fn is_empty(&self) -> bool {
        self.members.is_empty()
    }

    fn ready(&self) -> impl Iterator<Item = &Member<'a>> {
        self.members.iter().filter_map(|m| m.as_ref().ok())
    }

    /// The work of [`Catalog::positions`] at `time`.
    pub fn positions_work(&self, time: Instant) -> Work {
        self.ready().map(|m| m.propagator.sampling_work(1, time, time)).sum()
    }

    /// The work of [`Catalog::passes`] from `start` to `stop`.
    pub fn passes_work(&self, start: Instant, stop: Instant) -> Work {
        self.ready().map(|m| crate::passes::search_work(m.set, &m.propagator, start, stop)).sum()
    }

    /// The work of [`Catalog::visible_passes`] from `start` to `stop` over a
    /// bare horizon: every set's search with visibility, and the one Sun track
    /// they share.
    pub fn visible_passes_work(&self, start: Instant, stop: Instant) -> Work {
        self.search_work(&[&Horizon::flat(0.0)], start, stop)
    }

    /// The work of [`Catalog::visible_passes_over`] `stations` from `start` to
    /// `stop`: every set's search with visibility over each station (with its
    /// horizon: [`Horizon::search_work`]), and the one Sun track they all share.
    pub fn visible_passes_over_work(&self, stations: &[(Site, Horizon)], start: Instant, stop: Instant) -> Work {
        let horizons: Vec<&Horizon> = stations.iter().map(|(_, horizon)| horizon).collect();
        self.search_work(&horizons, start, stop)
    }

    /// Every set's search with visibility over each of `horizons`, and the Sun track.
    fn search_work(&self, horizons: &[&Horizon], start: Instant, stop: Instant) -> Work {
        let searches: Work = self
            .ready()
            .map(|m| {
                let bare = crate::passes::visible_search_work(m.set, &m.propagator, start, stop);
                let revolutions = crate::passes::revolutions(m.set, start, stop);
                horizons.iter().map(|horizon| horizon.search_work(bare, revolutions)).sum::<Work>()
            })
            .sum();
        searches + Lighting::sun_work(start, stop)
    }

    /// About how many passes [`Catalog::passes`] from `start` to `stop` can find:
    /// one per revolution and two more, per set. A station sees a satellite at
    /// most once a revolution, except for the passes a Molniya's slow apogee
    /// splits in two; over the real catalog for a day this is 2.8 times the
    /// passes found (132,810 against 47,057 over Porto Alegre).
    pub fn passes_bound(&self, start: Instant, stop: Instant) -> u64 {
        self.ready().map(|m| crate::passes::revolutions(m.set, start, stop)).sum()
    }

    /// Every entry's position at `time`, in catalog order, over `earth`; the
    /// sets that fail (parse or propagation) come back as failures and the rest
    /// are still answered.
    ///
    /// # Errors
    /// [`PropagationError::Cancelled`] when the catalog's token was raised.
    pub fn positions(
        &self,
        time: Instant,
        earth: Earth,
        orientation: EarthOrientation,
    ) -> Result<Vec<Result<CatalogPosition, CatalogFailure>>, PropagationError> {
        let rotation = EarthRotation::at(time, orientation);
        self.each(|member| {
            let state = member.propagator.at(time).map_err(|e| member.failure(&e))?;
            Ok(CatalogPosition {
                index: member.index,
                name: member.set.name().map(str::to_owned),
                norad_id: member.set.norad_id(),
                subpoint: earth.subpoint_of_teme(&state.position_km, &rotation),
            })
        })
    }

    /// Every entry as `site` sees it at `time` (N2YO's "above"): its position
    /// over `earth`, look angles and sunlit fraction, with the Sun computed once
    /// for all of them. With a `horizon`, only the sets at or above its threshold
    /// are kept, and the others cost no more than their propagation. The
    /// sightings come highest first, ties by index; the sets that fail are
    /// listed and the rest are still answered.
    ///
    /// # Errors
    /// [`PropagationError::Cancelled`] when the catalog's token was raised.
    ///
    /// # Example
    /// ```
    /// use satrack::{catalog::{Catalog, CatalogOptions}, elements::parse_catalog, frames::{Earth, Site}};
    /// use satrack::{light::shadow::EarthShadow, passes::Horizon, time::Instant};
    /// let entries = parse_catalog("ISS (ZARYA)\n\
    ///     1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
    ///     2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577\n", true);
    /// let catalog = Catalog::new(&entries, &CatalogOptions::default());
    /// let site = Site::new(Earth::Wgs84, -30.0346, -51.2177, 10.0);
    /// let time = Instant::parse_rfc3339("2023-07-05T12:00:00Z")?;
    /// let all = catalog.overhead(time, Earth::Wgs84, &site, None, EarthShadow::Ellipsoid)?;
    /// assert_eq!(all.len(), 1);
    /// let above = catalog.overhead(time, Earth::Wgs84, &site, Some(&Horizon::flat(0.0)), EarthShadow::Ellipsoid)?;
    /// assert_eq!(above.len(), usize::from(all.get(0).unwrap().look.elevation_deg >= 0.0));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn overhead(
        &self,
        time: Instant,
        earth: Earth,
        site: &Site,
        horizon: Option<&Horizon>,
        shadow: EarthShadow,
    ) -> Result<Overhead, PropagationError> {
        let rotation = site.rotation(time);
        let sun = crate::light::sky::sun(time).position_teme_km;
        let found = self.each(|member| {
            let state = member.propagator.at(time).map_err(|e| member.failure(&e))?;
            let (r, v) = rotation.teme_to_ecef(&state.position_km, &state.velocity_km_s);
            let mut look = site.look_angles(&r, &v);
            let (apparent, geometric_elevation_deg) =
                horizon.map_or((look.elevation_deg, None), |h| h.refraction.reported_deg(look.elevation_deg));
            look.elevation_deg = apparent;
            if horizon.is_some_and(|h| look.elevation_deg < h.threshold_deg(look.azimuth_deg)) {
                return Ok(None);
            }
            Ok(Some(CatalogSighting {
                position: CatalogPosition {
                    index: member.index,
                    name: member.set.name().map(str::to_owned),
                    norad_id: member.set.norad_id(),
                    subpoint: earth.subpoint_of_teme(&state.position_km, &rotation),
                },
                look,
                geometric_elevation_deg,
                sunlit_fraction: shadow.sunlit_fraction(&state.position_km, &sun),
            }))
        })?;
        // Sized once: a filter_map's collect cannot know its length, and grew
        // the vector by copies.
        let mut order = Vec::with_capacity(found.len());
        order.extend(found.iter().enumerate().filter_map(|(at, result)| {
            let elevation_deg = result.as_ref().ok()?.as_ref()?.look.elevation_deg;
            Some((elevation_band(elevation_deg), highest_first(elevation_deg), at))
        }));
        sort_highest_first(&mut order);
        Ok(Overhead { order: order.into_iter().map(|(_, _, at)| at).collect(), found })
    }

    /// Every entry's passes over `site` between `start` and `stop` at or above
    /// the `horizon`'s threshold, in catalog order; the sets that fail (parse or
    /// propagation, e.g. a decay inside the window) come back as failures and
    /// the rest are still answered.
    ///
    /// # Errors
    /// [`PropagationError::Cancelled`] when the catalog's token was raised.
    ///
    /// # Example
    /// ```
    /// use satrack::{catalog::{Catalog, CatalogOptions}, elements::parse_catalog, frames::{Earth, Site}};
    /// use satrack::passes::Horizon;
    /// let entries = parse_catalog("ISS (ZARYA)\n\
    ///     1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
    ///     2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577\n", true);
    /// let catalog = Catalog::new(&entries, &CatalogOptions::default());
    /// let site = Site::new(Earth::Wgs84, -30.0346, -51.2177, 10.0);
    /// let start = entries[0].result.as_ref().unwrap().epoch;
    /// let stop = start.checked_add_seconds(86_400.0).unwrap();
    /// let found = catalog.passes(&site, start, stop, &Horizon::flat(10.0))?;
    /// assert!(!found[0].as_ref().unwrap().passes.is_empty());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn passes(
        &self,
        site: &Site,
        start: Instant,
        stop: Instant,
        horizon: &Horizon,
    ) -> Result<Vec<Result<CatalogPasses, CatalogFailure>>, PropagationError> {
        Ok(self.search(&[(*site, horizon.clone())], start, stop, None)?.into_iter().next().unwrap_or_default())
    }

    /// As [`Catalog::passes`], each pass with its visibility under `lighting`
    /// (whose Sun track all the sets share); with `lighting.visible_only`,
    /// only the visible passes.
    ///
    /// # Errors
    /// [`PropagationError::Cancelled`] when the catalog's token was raised.
    pub fn visible_passes(
        &self,
        site: &Site,
        start: Instant,
        stop: Instant,
        horizon: &Horizon,
        lighting: &Lighting<'_>,
    ) -> Result<Vec<Result<CatalogPasses, CatalogFailure>>, PropagationError> {
        self.visible_passes_over(&[(*site, horizon.clone())], start, stop, lighting)
            .map(|found| found.into_iter().next().unwrap_or_default())
    }

    /// [`Catalog::visible_passes`] over each of `stations` (a site and its
    /// elevation mask), all in one sweep of the catalog: each set's
    /// propagator searches every station in turn. The answer has one list per
    /// station, in their order, each what [`Catalog::visible_passes`] over
    /// that station alone gives.
    ///
    /// # Errors
    /// [`PropagationError::Cancelled`] when the catalog's token was raised.
    pub fn visible_passes_over(
        &self,
        stations: &[(Site, Horizon)],
        start: Instant,
        stop: Instant,
        lighting: &Lighting<'_>,
    ) -> Result<Vec<Vec<Result<CatalogPasses, CatalogFailure>>>, PropagationError> {
        self.search(stations, start, stop, Some(lighting))
    }

    /// The search over every station, transposed to one list per station.
    fn search(
        &self,
        stations: &[(Site, Horizon)],
        start: Instant,
        stop: Instant,
        lighting: Option<&Lighting<'_>>,
    ) -> Result<Vec<Vec<Result<CatalogPasses, CatalogFailure>>>, PropagationError> {
        let found = self.each(|member| {
            let (set, propagator) = (member.set, &member.propagator);
            let over = |(site, horizon): &(Site, Horizon)| {
                let found = match lighting {
                    Some(lighting) => {
                        crate::passes::visible_passes(set, propagator, site, start, stop, horizon, lighting)
                    }
                    None => crate::passes::passes(set, propagator, site, start, stop, horizon),
                }
                .map_err(|e| member.failure(&e))?;
                Ok(CatalogPasses {
                    index: member.index,
                    name: member.set.name().map(str::to_owned),
                    norad_id: member.set.norad_id(),
                    passes: found,
                })
            };
            Ok(stations.iter().map(over).collect::<Vec<_>>())
        })?;
        let mut by_station: Vec<Vec<_>> = stations.iter().map(|_| Vec::with_capacity(found.len())).collect();
        for member in found {
            match member {
                Ok(over) => by_station.iter_mut().zip(over).for_each(|(list, result)| list.push(result)),
                Err(failure) => by_station.iter_mut().for_each(|list| list.push(Err(failure.clone()))),
            }
        }
        Ok(by_station)
    }

    /// `work` for every member that has a propagator, on all cores, in catalog
    /// order; members whose work has not started when the token is raised are
    /// failures, and so is the whole when it was raised.
    fn each<T: Send>(
        &self,
        work: impl Fn(&Member<'a>) -> Result<T, CatalogFailure> + Sync,
    ) -> Result<Vec<Result<T, CatalogFailure>>, PropagationError> {
        let found: Vec<_> = self
            .members
            .par_iter()
            .map(|member| {
                let member = member.as_ref().map_err(Clone::clone)?;
                if self.cancel.is_cancelled() {
                    return Err(member.failure(&PropagationError::Cancelled));
                }
                work(member)
            })
            .collect();
        if self.cancel.is_cancelled() { Err(PropagationError::Cancelled) } else { Ok(found) }
    }
}

/// Sorts sightings' (band, exact key, place) highest first, ties by place. A
/// comparison sort of the whole catalog cost a third of the overhead; instead
/// a radix sort by the 16-bit band (two passes), then each band, a handful of
/// sightings at most, by the exact key and the place.
fn sort_highest_first(order: &mut [(u16, u64, usize)]) {
    radsort::sort_by_key(order, |&(band, _, _)| band);
    for band in order.chunk_by_mut(|a, b| a.0 == b.0) {
        // Most bands hold one sighting: the call to sort it cost as much as
        // the radix sort.
        if band.len() > 1 {
            band.sort_unstable();
        }
    }
}

/// The 1/360° band of an elevation, higher elevations in lower bands: a
/// coarse sort key that fits 16 bits (the saturating cast puts anything out
/// of [−90°, 90°] in the end bands).
fn elevation_band(elevation_deg: f64) -> u16 {
    ((90.0 - elevation_deg) * 360.0) as u16
}

/// A sort key that puts higher elevations first: the IEEE 754 total order of
/// the value's bits (sign flipped for positives, all bits for negatives), reversed.
fn highest_first(elevation_deg: f64) -> u64 {
    let bits = elevation_deg.to_bits();
    let ascending = if bits >> 63 == 1 { !bits } else { bits | 1 << 63 };
    !ascending
}

/// The passes of one satellite of a catalog.
#[derive(Debug, Clone, PartialEq)]
pub struct CatalogPasses {
    /// 0-based index of the set in the catalog.
    pub index: usize,
    /// The satellite's name, if the set had one.
    pub name: Option<String>,
    /// NORAD catalog number.
    pub norad_id: u64,
    /// Its passes, in time order (see [`crate::passes::passes`]).
    pub passes: Vec<Pass>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::parse_catalog;

    /// Equal elevations (the same set three times) keep catalog order, and
    /// elevations a hair apart inside one 1/360° band, or either side of a
    /// band's edge, still come highest first.
    #[test]
    fn overhead_order_is_exact_within_and_across_bands() {
        let iss = "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n\
                   2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577\n";
        let gps = "1 41019U 15062A   23185.34937224 -.00000035  00000+0  00000+0 0  9999\n\
                   2 41019  56.1073  72.7422 0087088 221.4946 137.8968  2.00562186 56195\n";
        let entries = parse_catalog(&[gps, iss, gps, iss, iss].concat(), true);
        let catalog = Catalog::new(&entries, &CatalogOptions::default());
        let time = Instant::parse_rfc3339("2023-07-05T12:00:00Z").unwrap();
        let site = Site::new(Earth::Wgs84, -30.0346, -51.2177, 10.0);
        let found = catalog.overhead(time, Earth::Wgs84, &site, None, EarthShadow::Ellipsoid).unwrap();
        let order: Vec<usize> = found.sightings().map(|s| s.position.index).collect();
        let (gps_el, iss_el) = (found.get(0).unwrap().look.elevation_deg, found.get(4).unwrap().look.elevation_deg);
        let expected = if gps_el > iss_el { [0, 2, 1, 3, 4] } else { [1, 3, 4, 0, 2] };
        assert_eq!(order, expected, "GPS at {gps_el}°, ISS at {iss_el}°");

        let mut keys: Vec<(u16, u64, usize)> =
            [10.0, 10.0 + 1e-12, 10.0 - 1e-12, 10.0 + 1.0 / 360.0, -90.0, 90.0, 10.0]
                .iter()
                .enumerate()
                .map(|(at, &el)| (elevation_band(el), highest_first(el), at))
                .collect();
        sort_highest_first(&mut keys);
        let sorted: Vec<usize> = keys.iter().map(|&(_, _, at)| at).collect();
        assert_eq!(sorted, [5, 3, 1, 0, 6, 2, 4]);
    }
}
