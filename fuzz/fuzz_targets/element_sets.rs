//! Fuzzes the element-set parsers (TLE/3LE strict and lenient, catalogs, OMM) and
//! the propagation of whatever they accept: nothing may panic or hang.
#![no_main]

use libfuzzer_sys::fuzz_target;
use satrack::elements::{ReadLimits, parse_catalog, parse_omm, parse_tle, read_omm_catalog};
use satrack::propagate::{Model, Propagator};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    for strict in [true, false] {
        if let Ok(set) = parse_tle(text, strict) {
            for model in [Model::Sgp4, Model::Kepler] {
                if let Ok(propagator) = Propagator::new(&set, model) {
                    let _ = propagator.at(set.epoch);
                    if let Some(later) = set.epoch.checked_add_seconds(86_400.0) {
                        let _ = propagator.at(later);
                    }
                }
            }
        }
        let _ = parse_catalog(text, strict);
    }
    // The OMM readers take the JSON text of `omm`, which the service has
    // checked is JSON; they must not fail on any text all the same.
    let _ = parse_omm(text);
    let _ = read_omm_catalog(text, ReadLimits { max_sets: 64, ..ReadLimits::unbounded() });
});
