//! The probability of collision of a conjunction, in the encounter plane.
//!
//! At TCA the relative motion is taken as straight (the short-encounter
//! assumption of every 2-D method): the pair collides when the secondary's
//! position relative to the primary passes within the hard-body radius R of
//! it, which in the plane normal to the relative velocity is the disc
//! |x| ≤ R. With x ~ N(m, C), m the miss vector and C the two objects'
//! position covariances added and projected on that plane, Foster's
//! probability (Foster & Estes 1992) is
//!
//! Pc = ∫_{|x| ≤ R} exp(−½ (x − m)ᵀ C⁻¹ (x − m)) / (2π √det C) dx.
//!
//! [`probability`] integrates it in one dimension (the other in erf).
//!
//! [`max_probability`] is Alfano's maximum (2005) of Pc over covariances
//! s·C, s > 0: the largest probability the geometry allows whatever the
//! covariance's size, as CelesTrak's SOCRATES reports it.

use nalgebra::{Matrix2, Matrix3, Vector2};

use crate::frames::Vector;
use crate::propagate::StateVector;

/// A conjunction reduced to its encounter plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Encounter {
    /// The miss vector in the plane, km.
    pub miss_km: Vector2<f64>,
    /// The combined position covariance in the plane, km².
    pub covariance_km2: Matrix2<f64>,
    /// The combined hard-body radius, km.
    pub radius_km: f64,
}

/// The covariance of a position whose 1-σ errors are `sigma_ric_km` in the
/// radial, in-track, cross-track frame of `state`, in TEME, km².
pub fn teme_covariance(state: &StateVector, sigma_ric_km: [f64; 3]) -> Matrix3<f64> {
    let to_ric = super::ric_frame(state);
    let ric = Matrix3::from_diagonal(&Vector::from(sigma_ric_km.map(|s| s * s)));
    to_ric.transpose() * ric * to_ric
}

impl Encounter {
    /// The encounter of two objects at TCA, each with 1-σ position errors
    /// `sigma_ric_km` in its own radial, in-track, cross-track frame, and a
    /// combined hard-body radius `radius_km`. The plane's first axis is along
    /// the miss vector (projected on the plane), the second along v × that.
    pub fn new(primary: &StateVector, secondary: &StateVector, sigma_ric_km: [f64; 3], radius_km: f64) -> Self {
        let relative = secondary.position_km - primary.position_km;
        let speed = secondary.velocity_km_s - primary.velocity_km_s;
        let along = if speed.norm() > 0.0 { speed.normalize() } else { Vector::z() };
        let in_plane = relative - along * relative.dot(&along);
        let first = if in_plane.norm() > 0.0 {
            in_plane.normalize()
        } else {
            // A direct hit: any axis of the plane.
            let helper = if along.x.abs() < 0.9 { Vector::x() } else { Vector::y() };
            along.cross(&helper).normalize()
        };
        let second = along.cross(&first);
        let combined = teme_covariance(primary, sigma_ric_km) + teme_covariance(secondary, sigma_ric_km);
        let plane = nalgebra::Matrix2x3::from_rows(&[first.transpose(), second.transpose()]);
        Self {
            miss_km: Vector2::new(in_plane.norm(), 0.0),
            covariance_km2: plane * combined * plane.transpose(),
            radius_km,
        }
    }

    /// The same encounter with the covariance scaled by `scale`.
    pub fn scaled(&self, scale: f64) -> Self {
        Self { covariance_km2: self.covariance_km2 * scale, ..*self }
    }
}

/// The most panels of [`probability`]'s quadrature: enough for a hard body
/// 600 times the smaller σ (past that its accuracy falls below 1e-6).
pub const MAX_PANELS: usize = 1_024;

/// Foster's probability of collision of `encounter`, in [0, 1] (NaN for a
/// covariance that is not positive definite).
///
/// In the covariance's principal axes the two coordinates are independent:
/// Pc = ∫_{−R}^{R} N(x; mₓ, σₓ) · P(|y| ≤ √(R² − x²) | y ~ N(m_y, σ_y)) dx, the
/// inner probability a difference of erf (Alfano 2005's one-dimensional form).
/// With x = R sin φ the integrand is smooth on [−π/2, π/2]; composite
/// 16-point Gauss–Legendre takes panels enough that the Gaussian changes by
/// at most e² across each (the narrower σ, and a far miss's slope, need more).
pub fn probability(encounter: &Encounter) -> f64 {
    let eigen = nalgebra::SymmetricEigen::new(encounter.covariance_km2);
    let (vx, vy) = (eigen.eigenvalues[0], eigen.eigenvalues[1]);
    if !(vx > 0.0 && vy > 0.0) {
        return f64::NAN;
    }
    let miss = eigen.eigenvectors.transpose() * encounter.miss_km;
    let (sx, sy) = (vx.sqrt(), vy.sqrt());
    let r = encounter.radius_km;
    let scale = std::f64::consts::SQRT_2 * sy;
    let density = |x: f64| {
        let half = (r * r - x * x).max(0.0).sqrt();
        // erf(b) − erf(a) with erfc where both are near ±1, keeping the tails.
        let (a, b) = ((-half - miss.y) / scale, (half - miss.y) / scale);
        let band = if a > 0.0 {
            libm::erfc(a) - libm::erfc(b)
        } else if b < 0.0 {
            libm::erfc(-b) - libm::erfc(-a)
        } else {
            libm::erf(b) - libm::erf(a)
        };
        0.5 * band * (-(x - miss.x).powi(2) / (2.0 * vx)).exp()
    };
    let steepness = (r / sx).max(r / sy).max(r * miss.x.abs() / vx).max(r * miss.y.abs() / vy);
    let panels = ((std::f64::consts::PI * steepness / 2.0).ceil() as usize).clamp(1, MAX_PANELS);
    let (nodes, weights) = gauss_legendre_16();
    let half_pi = std::f64::consts::FRAC_PI_2;
    let width = std::f64::consts::PI / panels as f64;
    let mut sum = 0.0;
    for panel in 0..panels {
        let centre = -half_pi + (panel as f64 + 0.5) * width;
        for (node, weight) in nodes.iter().zip(weights) {
            let phi = centre + 0.5 * width * node;
            sum += weight * density(r * phi.sin()) * r * phi.cos();
        }
    }
    let pc = sum * 0.5 * width / ((2.0 * std::f64::consts::PI).sqrt() * sx);
    pc.clamp(0.0, 1.0)
}

/// The nodes and weights of 16-point Gauss–Legendre quadrature on [−1, 1]:
/// the roots of P₁₆ by Newton's method from Tricomi's estimates.
fn gauss_legendre_16() -> &'static ([f64; 16], [f64; 16]) {
    static RULE: std::sync::OnceLock<([f64; 16], [f64; 16])> = std::sync::OnceLock::new();
    RULE.get_or_init(|| {
        const N: usize = 16;
        let (mut nodes, mut weights) = ([0.0; N], [0.0; N]);
        for i in 0..N {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (N as f64 + 0.5)).cos();
            let mut derivative = 0.0;
            for _ in 0..100 {
                // P_N(x) and P_N'(x) by the three-term recurrence.
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=N {
                    let k = k as f64;
                    (p0, p1) = (p1, ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k);
                }
                derivative = N as f64 * (x * p1 - p0) / (x * x - 1.0);
                let step = p1 / derivative;
                x -= step;
                if step.abs() < 1e-16 {
                    break;
                }
            }
            nodes[i] = x;
            weights[i] = 2.0 / ((1.0 - x * x) * derivative * derivative);
        }
        (nodes, weights)
    })
}

/// Alfano's maximum probability: the largest [`probability`] of the
/// encounter with its covariance scaled by any s > 0, and that s. A miss
/// inside the hard body has no maximum short of s → 0, where Pc → 1: (1, 0).
///
/// Pc(s) rises from 0 and falls back to 0 with one maximum, near the s at
/// which the miss is √2 standard deviations off (exactly there for a small
/// hard body, and below it for a larger one); Brent's method finds it in
/// ln s from e⁻⁶ to e⁴ times that.
pub fn max_probability(encounter: &Encounter) -> (f64, f64) {
    if encounter.miss_km.norm() <= encounter.radius_km {
        return (1.0, 0.0);
    }
    let mahalanobis = encounter
        .covariance_km2
        .try_inverse()
        .map_or(f64::NAN, |inverse| encounter.miss_km.dot(&(inverse * encounter.miss_km)));
    if !mahalanobis.is_finite() || mahalanobis <= 0.0 {
        return (f64::NAN, f64::NAN);
    }
    let centre = (mahalanobis / 2.0).ln();
    let at = |log_scale: f64| Ok::<f64, std::convert::Infallible>(probability(&encounter.scaled(log_scale.exp())));
    let (x, p) =
        crate::search::brent_maximum(at, centre - 6.0, centre + 4.0, 1e-10).unwrap_or_else(|never| match never {});
    (p, x.exp())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pc by a direct integration of the Gaussian over the disc, apart from
    /// the closed form along rays: x = R sin φ, y = R cos φ · t, composite
    /// Gauss–Legendre (8 nodes a panel) in φ and t.
    fn direct(e: &Encounter, panels: usize) -> f64 {
        let inverse = e.covariance_km2.try_inverse().unwrap();
        let norm = 1.0 / (2.0 * std::f64::consts::PI * e.covariance_km2.determinant().sqrt());
        let (nodes, weights) = gauss_legendre_8();
        let integrate = |f: &dyn Fn(f64) -> f64, a: f64, b: f64| -> f64 {
            let width = (b - a) / panels as f64;
            (0..panels)
                .map(|p| {
                    let (lo, hi) = (a + p as f64 * width, a + (p + 1) as f64 * width);
                    nodes.iter().zip(weights).map(|(x, w)| w * f(0.5 * (lo + hi) + 0.5 * (hi - lo) * x)).sum::<f64>()
                        * 0.5
                        * (hi - lo)
                })
                .sum()
        };
        let r = e.radius_km;
        let half = std::f64::consts::FRAC_PI_2;
        norm * integrate(
            &|phi: f64| {
                let (x, h) = (r * phi.sin(), r * phi.cos());
                h * r
                    * phi.cos()
                    * integrate(
                        &|t: f64| {
                            let d = Vector2::new(x, h * t) - e.miss_km;
                            (-0.5 * d.dot(&(inverse * d))).exp()
                        },
                        -1.0,
                        1.0,
                    )
            },
            -half,
            half,
        )
    }

    fn gauss_legendre_8() -> ([f64; 8], [f64; 8]) {
        let x = [0.183_434_642_495_649_8, 0.525_532_409_916_329, 0.796_666_477_413_626_7, 0.960_289_856_497_536_3];
        let w = [0.362_683_783_378_362, 0.313_706_645_877_887_3, 0.222_381_034_453_374_5, 0.101_228_536_290_376_3];
        ([-x[3], -x[2], -x[1], -x[0], x[0], x[1], x[2], x[3]], [w[3], w[2], w[1], w[0], w[0], w[1], w[2], w[3]])
    }

    fn encounter(miss: [f64; 2], sigma: [f64; 2], angle_deg: f64, radius_km: f64) -> Encounter {
        let (s, c) = angle_deg.to_radians().sin_cos();
        let rotation = Matrix2::new(c, -s, s, c);
        let covariance =
            rotation * Matrix2::from_diagonal(&Vector2::new(sigma[0].powi(2), sigma[1].powi(2))) * rotation.transpose();
        Encounter { miss_km: Vector2::from(miss), covariance_km2: covariance, radius_km }
    }

    #[test]
    fn foster_matches_a_direct_integration() {
        let cases = [
            encounter([0.0, 0.0], [0.1, 0.1], 0.0, 0.02),
            encounter([0.3, 0.0], [0.1, 0.3], 30.0, 0.02),
            encounter([1.0, 0.2], [0.2, 0.6], -50.0, 0.05),
            encounter([0.05, 0.01], [0.02, 0.3], 10.0, 0.1),
            encounter([0.5, 0.0], [0.3, 0.1], 80.0, 0.02),
            encounter([1.5, 0.4], [0.3, 0.5], 20.0, 0.02),
            encounter([0.01, 0.0], [0.005, 0.05], 0.0, 0.2),
        ];
        for e in cases {
            let (found, expected) = (probability(&e), direct(&e, 64));
            assert!(expected > 1e-30, "{e:?}: {expected}");
            assert!((found - expected).abs() <= 1e-6 * expected, "{e:?}: {found} against {expected}");
        }
        // Centred and isotropic: 1 − exp(−R²/2σ²).
        let e = encounter([0.0, 0.0], [0.1, 0.1], 0.0, 0.05);
        let exact = 1.0 - (-0.5f64 * (0.05f64 / 0.1).powi(2)).exp();
        assert!((probability(&e) - exact).abs() <= 1e-12 * exact);
    }

    #[test]
    fn the_maximum_is_the_peak_of_a_scan_over_the_scale() {
        for e in [
            encounter([0.3, 0.0], [0.1, 0.3], 30.0, 0.02),
            encounter([2.0, 0.5], [0.3, 0.1], 80.0, 0.02),
            encounter([5.0, 0.0], [0.1, 0.3], 0.0, 0.02),
            encounter([0.3, 0.1], [0.1, 0.2], 45.0, 0.2),
        ] {
            let (found, scale) = max_probability(&e);
            let scan = (0..4_000)
                .map(|k| probability(&e.scaled((-8.0 + 16.0 * k as f64 / 4_000.0).exp() * scale)))
                .fold(0.0, f64::max);
            assert!(found >= scan * (1.0 - 1e-9), "{e:?}: {found} under the scan's {scan}");
            assert!(found <= scan * (1.0 + 1e-6), "{e:?}: {found} over the scan's {scan}");
        }
        // A miss inside the hard body: the supremum, 1.
        assert_eq!(max_probability(&encounter([0.01, 0.0], [0.1, 0.1], 0.0, 0.02)).0, 1.0);
    }
}
