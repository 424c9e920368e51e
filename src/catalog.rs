//! Whole catalogs at one time: every set propagated, on all cores.

use rayon::prelude::*;

use crate::elements::CatalogEntry;
use crate::frames::{Earth, Geodetic};
use crate::propagate::{Model, Opsmode, Propagator};
use crate::time::Instant;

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

/// A set of the catalog that gave no position.
#[derive(Debug, Clone, PartialEq)]
pub struct CatalogFailure {
    /// 0-based index of the set in the catalog.
    pub index: usize,
    /// 1-based line of the set's first line in the submitted text.
    pub line: usize,
    /// Why: the parse error, or the propagation error (decay, divergence, span).
    pub reason: String,
}

/// How to propagate a catalog.
#[derive(Debug, Clone, Copy)]
pub struct CatalogOptions {
    /// The propagation model.
    pub model: Model,
    /// SGP4's operation mode.
    pub opsmode: Opsmode,
    /// The bound on |t − epoch|, days.
    pub max_days_from_epoch: f64,
    /// Earth model for the sub-satellite points.
    pub earth: Earth,
}

/// Every entry's position at `time`, in catalog order; the sets that fail (parse
/// or propagation) come back as failures and the rest are still answered.
pub fn positions(
    entries: &[CatalogEntry],
    time: Instant,
    options: CatalogOptions,
) -> Vec<Result<CatalogPosition, CatalogFailure>> {
    let gmst = time.gmst_rad();
    entries
        .par_iter()
        .map(|entry| {
            let failure = |reason: String| CatalogFailure { index: entry.index, line: entry.first_line, reason };
            let set = entry.result.as_ref().map_err(|e| failure(e.to_string()))?;
            let state = Propagator::new(set, options.model)
                .map(|p| p.with_opsmode(options.opsmode).with_max_days_from_epoch(options.max_days_from_epoch))
                .and_then(|p| p.at(time))
                .map_err(|e| failure(e.to_string()))?;
            Ok(CatalogPosition {
                index: entry.index,
                name: set.name().map(str::to_owned),
                norad_id: set.norad_id(),
                subpoint: options.earth.subpoint_of_teme(&state.position_km, gmst),
            })
        })
        .collect()
}
