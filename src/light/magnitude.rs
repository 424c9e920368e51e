//! How bright a satellite looks: its phase angle and visual magnitude.
//!
//! The magnitude follows the convention of Heavens-Above and of McCants'
//! lists: a *standard magnitude* m₀, the magnitude at 1,000 km and a 90° phase
//! angle, scaled by distance and by the phase function of a diffusely
//! reflecting sphere,
//!
//! m = m₀ + 5 log₁₀(ρ / 1000 km) − 2.5 log₁₀((π − φ) cos φ + sin φ),
//!
//! with ρ the range and φ the phase angle: the angle at the satellite between
//! the Sun and the observer. At φ = 90° the phase term is 0; a fully lit
//! satellite (φ = 0) is 2.5 log₁₀ π = 1.24 magnitudes brighter.

use crate::frames::Vector;

/// The angle at the satellite between the directions to the Sun and to the
/// observer, degrees in [0, 180] (all positions in one frame, km).
///
/// # Example
/// ```
/// use satrack::{frames::Vector, light::magnitude::phase_angle_deg};
/// let satellite = Vector::new(7_000.0, 0.0, 0.0);
/// // The observer straight below, the Sun far off along +y: a quarter phase.
/// let phase = phase_angle_deg(&satellite, &Vector::new(6_378.0, 0.0, 0.0), &Vector::new(0.0, 1.5e8, 0.0));
/// assert!((phase - 90.0).abs() < 0.01);
/// ```
pub fn phase_angle_deg(satellite_km: &Vector, observer_km: &Vector, sun_km: &Vector) -> f64 {
    (sun_km - satellite_km).angle(&(observer_km - satellite_km)).to_degrees()
}

/// The visual magnitude of a satellite of standard magnitude
/// `standard_magnitude` seen at `range_km` and phase angle `phase_angle_deg`.
///
/// # Example
/// ```
/// use satrack::light::magnitude::magnitude;
/// // The definition of the standard magnitude: 1,000 km, 90° phase.
/// assert!((magnitude(-1.8, 1_000.0, 90.0) - -1.8).abs() < 1e-12);
/// ```
pub fn magnitude(standard_magnitude: f64, range_km: f64, phase_angle_deg: f64) -> f64 {
    let phi = phase_angle_deg.to_radians();
    let phase = (std::f64::consts::PI - phi) * phi.cos() + phi.sin();
    standard_magnitude + 5.0 * (range_km / 1_000.0).log10() - 2.5 * phase.log10()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_and_phase_scale_as_the_convention_says() {
        // Ten times farther is five magnitudes fainter.
        assert!((magnitude(0.0, 10_000.0, 90.0) - 5.0).abs() < 1e-12);
        // Full phase: 2.5 log10(π) brighter than at 90°.
        assert!((magnitude(0.0, 1_000.0, 0.0) + 2.5 * std::f64::consts::PI.log10()).abs() < 1e-12);
        // Fainter as the phase angle grows, all the way round.
        let values: Vec<f64> = (0..=170).map(|deg| magnitude(0.0, 1_000.0, f64::from(deg))).collect();
        assert!(values.windows(2).all(|w| w[0] < w[1]));
    }
}
