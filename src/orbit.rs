//! Orbit geometry for a 3-D view (the thesis' View_Orbit).

use crate::elements::ElementSet;
use crate::frames::Vector;
use crate::propagate::{Model, PropagationError, Propagator};
use crate::time::Instant;

/// One revolution of an orbit and its reference circle, in TEME (km).
#[derive(Debug, Clone, PartialEq)]
pub struct OrbitGeometry {
    /// Points over one revolution.
    pub path_km: Vec<Vector>,
    /// The equatorial circle of radius a, as many points.
    pub reference_circle_km: Vec<Vector>,
}

/// `points` positions over one revolution and the equatorial circle of the same
/// semi-major axis.
///
/// For the kepler model, as the thesis: r = a(1 − e²)/(1 + e cos ν) in the orbit
/// plane for ν = 0, 2π/points, … (from perigee), rotated by RAAN about Z, i about
/// the new X and ω about the new Z. For SGP4: the propagated positions at `time`,
/// `time` + T/points, …, T = 1440/n minutes (the perturbed path does not close
/// exactly).
///
/// # Errors
/// The propagator's errors (SGP4 only).
pub fn orbit_geometry(
    set: &ElementSet,
    propagator: &Propagator,
    model: Model,
    time: Instant,
    points: usize,
) -> Result<OrbitGeometry, PropagationError> {
    let a = set.semi_major_axis_km();
    let e = &set.elements;
    let n = points.max(1);
    let path_km = match model {
        Model::Kepler => {
            let (so, co) = e.right_ascension.to_radians().sin_cos();
            let (si, ci) = e.inclination.to_radians().sin_cos();
            let (sw, cw) = e.argument_of_perigee.to_radians().sin_cos();
            let p_axis = Vector::new(co * cw - so * sw * ci, so * cw + co * sw * ci, sw * si);
            let q_axis = Vector::new(-co * sw - so * cw * ci, -so * sw + co * cw * ci, cw * si);
            let semi_latus = a * (1.0 - e.eccentricity * e.eccentricity);
            (0..n)
                .map(|k| {
                    let nu = std::f64::consts::TAU * k as f64 / n as f64;
                    let (s, c) = nu.sin_cos();
                    let r = semi_latus / (1.0 + e.eccentricity * c);
                    p_axis * (r * c) + q_axis * (r * s)
                })
                .collect()
        }
        Model::Sgp4 => {
            let period_s = set.period_min() * 60.0;
            let times: Vec<Instant> =
                (0..n).map(|k| time.checked_add_seconds(period_s * k as f64 / n as f64).unwrap_or(time)).collect();
            // Outward from the epoch: a revolution before it would otherwise
            // restart the resonance integrator at every point.
            propagator.states(&times)?.into_iter().map(|state| state.position_km).collect()
        }
    };
    let reference_circle_km = (0..n)
        .map(|k| {
            let theta = std::f64::consts::TAU * k as f64 / n as f64;
            Vector::new(a * theta.cos(), a * theta.sin(), 0.0)
        })
        .collect();
    Ok(OrbitGeometry { path_km, reference_circle_km })
}
