//! What a station sees above it: its horizon mask, the elevation threshold
//! a pass must clear, and the atmosphere's refraction.
//!
//! The threshold at azimuth A is max(`min_elevation_deg`, mask(A)), the mask
//! interpolated linearly between its neighbours in azimuth, through north.
//! With refraction the elevation compared with it is the apparent one: the
//! geometric elevation h raised by the atmosphere's bending R(h), with R(h)
//! held at R(−1°) below −1°, where both models leave their domain.

use crate::work::Work;

/// The evaluations a root find of an azimuth crossing takes at most.
pub const VERTEX_EVALUATIONS: u64 = 8;
/// Most points a mask has.
pub const MAX_MASK_POINTS: usize = 3_600;
/// The lowest and highest elevation of a mask point, degrees.
pub const MASK_ELEVATION_RANGE_DEG: (f64, f64) = (-5.0, 90.0);
/// Below this geometric elevation, degrees, the refraction is the one here.
pub const LOWEST_REFRACTED_DEG: f64 = -1.0;
/// The apparent elevation of the radio model is solved to this, degrees.
const RADIO_TOLERANCE_DEG: f64 = 1e-9;

/// Why a mask was refused, with the index of the point at fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MaskError {
    /// Too few or too many points.
    #[error("a horizon mask has 2 to {MAX_MASK_POINTS} points, found {0}")]
    Count(usize),
    /// An azimuth outside [0, 360) or an elevation outside [−5, 90].
    #[error("point {index}: {what}")]
    OutOfRange {
        /// The point.
        index: usize,
        /// What is wrong with it.
        what: String,
    },
    /// Two points at one azimuth.
    #[error("points {first} and {index} are both at azimuth {azimuth_deg}°")]
    Repeated {
        /// The earlier point.
        first: usize,
        /// The later one.
        index: usize,
        /// Their azimuth, degrees.
        azimuth_deg: f64,
    },
}

impl MaskError {
    /// The index of the point at fault, when one is.
    pub fn index(&self) -> Option<usize> {
        match self {
            Self::Count(_) => None,
            Self::OutOfRange { index, .. } | Self::Repeated { index, .. } => Some(*index),
        }
    }
}

/// A horizon mask: the elevation of what stands around the station, by azimuth.
#[derive(Debug, Clone, PartialEq)]
pub struct HorizonMask {
    /// (azimuth, elevation), degrees, by increasing azimuth.
    points: Vec<(f64, f64)>,
    lowest_deg: f64,
}

impl HorizonMask {
    /// The mask through `points`, (azimuth, elevation) in degrees, in any order.
    ///
    /// # Errors
    /// Fewer than 2 or more than [`MAX_MASK_POINTS`] points, an azimuth outside
    /// [0, 360), an elevation outside [−5, 90], or two points at one azimuth.
    pub fn new(points: &[(f64, f64)]) -> Result<Self, MaskError> {
        if !(2..=MAX_MASK_POINTS).contains(&points.len()) {
            return Err(MaskError::Count(points.len()));
        }
        let (low, high) = MASK_ELEVATION_RANGE_DEG;
        for (index, &(azimuth, elevation)) in points.iter().enumerate() {
            if !(0.0..360.0).contains(&azimuth) {
                let what = format!("the azimuth must be in [0, 360) degrees, found {azimuth}");
                return Err(MaskError::OutOfRange { index, what });
            }
            if !(low..=high).contains(&elevation) {
                let what = format!("the elevation must be in [{low}, {high}] degrees, found {elevation}");
                return Err(MaskError::OutOfRange { index, what });
            }
        }
        let mut order: Vec<usize> = (0..points.len()).collect();
        order.sort_by(|&a, &b| points[a].0.total_cmp(&points[b].0).then(a.cmp(&b)));
        for pair in order.windows(2) {
            if points[pair[0]].0 == points[pair[1]].0 {
                let (first, index) = (pair[0].min(pair[1]), pair[0].max(pair[1]));
                return Err(MaskError::Repeated { first, index, azimuth_deg: points[index].0 });
            }
        }
        let points: Vec<(f64, f64)> = order.iter().map(|&i| points[i]).collect();
        let lowest_deg = points.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        Ok(Self { points, lowest_deg })
    }

    /// The mask's points, (azimuth, elevation) in degrees, by increasing azimuth.
    pub fn points(&self) -> &[(f64, f64)] {
        &self.points
    }

    /// The mask's elevation at `azimuth_deg` (any value; taken modulo 360),
    /// degrees: linear between the neighbouring points, through north.
    pub fn at(&self, azimuth_deg: f64) -> f64 {
        let azimuth = azimuth_deg.rem_euclid(360.0);
        let points = &self.points;
        let after = points.partition_point(|p| p.0 <= azimuth);
        let (a, b) = match after {
            0 => {
                let last = points[points.len() - 1];
                ((last.0 - 360.0, last.1), points[0])
            }
            n if n == points.len() => {
                let first = points[0];
                (points[n - 1], (first.0 + 360.0, first.1))
            }
            n => (points[n - 1], points[n]),
        };
        a.1 + (b.1 - a.1) * (azimuth - a.0) / (b.0 - a.0)
    }

    /// The mask's lowest elevation, degrees.
    pub fn lowest_deg(&self) -> f64 {
        self.lowest_deg
    }
}

/// The atmosphere's refraction of a station's elevations.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub enum Refraction {
    /// None: elevations are geometric.
    #[default]
    None,
    /// Optical (Sæmundsson 1986, Meeus eq. 16.4), for a pressure and a
    /// temperature.
    Optical {
        /// Air pressure at the station, hPa.
        pressure_hpa: f64,
        /// Air temperature at the station, °C.
        temperature_c: f64,
    },
    /// Radio (ITU-R P.834-9 §1), for the station's height.
    Radio {
        /// The station's height, km, clamped to [0, 3].
        height_km: f64,
    },
}

impl Refraction {
    /// The apparent elevation of a geometric one, degrees.
    pub fn apparent_deg(&self, geometric_deg: f64) -> f64 {
        match *self {
            Self::None => geometric_deg,
            _ if geometric_deg < LOWEST_REFRACTED_DEG => geometric_deg + self.bending_deg(LOWEST_REFRACTED_DEG),
            _ => geometric_deg + self.bending_deg(geometric_deg),
        }
    }

    /// The elevations reported for a geometric one, degrees: the apparent
    /// one, and beside it the geometric one when the air bends (none
    /// without refraction).
    pub fn reported_deg(&self, geometric_deg: f64) -> (f64, Option<f64>) {
        (self.apparent_deg(geometric_deg), (*self != Self::None).then_some(geometric_deg))
    }

    /// The bending at the geometric elevation `h` ≥ −1°, degrees.
    fn bending_deg(&self, h: f64) -> f64 {
        match *self {
            Self::None => 0.0,
            Self::Optical { pressure_hpa, temperature_c } => {
                let tangent = (h + 10.3 / (h + 5.11)).to_radians().tan();
                let arcmin = (pressure_hpa / 1010.0) * (283.0 / (273.0 + temperature_c)) * (1.02 / tangent + 0.0019279);
                arcmin / 60.0
            }
            Self::Radio { height_km } => radio_apparent_deg(h, height_km.clamp(0.0, 3.0)) - h,
        }
    }

    /// The largest bending at any elevation, degrees (its value at −1°: both
    /// models bend less the higher the line of sight).
    pub fn largest_deg(&self) -> f64 {
        self.bending_deg(LOWEST_REFRACTED_DEG).max(0.0)
    }
}

/// ITU-R P.834's τ(H, θ), degrees, for the apparent elevation θ in degrees.
fn radio_tau_deg(height_km: f64, theta: f64) -> f64 {
    let h = height_km;
    1.0 / (1.314
        + 0.6437 * theta
        + 0.02869 * theta * theta
        + h * (0.2305 + 0.09428 * theta + 0.01096 * theta * theta)
        + 0.008349 * h * h)
}

/// The apparent elevation θ that solves θ − τ(H, θ) = h, degrees: the fixed
/// point θ = h + τ(θ), which contracts (|dτ/dθ| ≤ 0.4 from −1° up), taken by
/// Newton's steps.
fn radio_apparent_deg(h: f64, height_km: f64) -> f64 {
    let mut theta = h + radio_tau_deg(height_km, h);
    for _ in 0..64 {
        let tau = radio_tau_deg(height_km, theta);
        // dτ/dθ = −τ² (0.6437 + 2·0.02869 θ + H (0.09428 + 2·0.01096 θ)).
        let slope = -tau * tau * (0.6437 + 0.05738 * theta + height_km * (0.09428 + 0.02192 * theta));
        let step = (theta - tau - h) / (1.0 - slope);
        theta -= step;
        if step.abs() < RADIO_TOLERANCE_DEG {
            break;
        }
    }
    theta
}

/// What a pass must clear at a station: the elevation threshold, the mask and
/// the refraction of the elevation compared with them.
#[derive(Debug, Clone, PartialEq)]
pub struct Horizon {
    /// The least elevation, degrees, whatever the mask.
    pub min_elevation_deg: f64,
    /// What stands around the station.
    pub mask: Option<HorizonMask>,
    /// How the atmosphere raises the elevations.
    pub refraction: Refraction,
}

impl Horizon {
    /// A bare horizon: `min_elevation_deg` all round, geometric elevations.
    pub fn flat(min_elevation_deg: f64) -> Self {
        Self { min_elevation_deg, mask: None, refraction: Refraction::None }
    }

    /// The threshold at `azimuth_deg`, degrees.
    pub fn threshold_deg(&self, azimuth_deg: f64) -> f64 {
        match &self.mask {
            Some(mask) => self.min_elevation_deg.max(mask.at(azimuth_deg)),
            None => self.min_elevation_deg,
        }
    }

    /// The threshold's lowest value all round, degrees.
    pub fn lowest_threshold_deg(&self) -> f64 {
        self.mask.as_ref().map_or(self.min_elevation_deg, |mask| self.min_elevation_deg.max(mask.lowest_deg()))
    }

    /// The lowest geometric elevation at which a pass can be under way, degrees.
    pub fn lowest_geometric_deg(&self) -> f64 {
        self.lowest_threshold_deg() - self.refraction.largest_deg()
    }

    /// The work of a search over this horizon, given the same search's over a
    /// bare one and the revolutions in its window: a mask that matters looks
    /// up the threshold at every evaluation (an azimuth and a binary search
    /// over its points), counted as a quarter of a propagation more, and may
    /// root-find, once a revolution, where the azimuth crosses each of its
    /// points ([`VERTEX_EVALUATIONS`] each).
    pub fn search_work(&self, bare: Work, revolutions: u64) -> Work {
        match &self.mask {
            Some(mask) if self.varies_with_azimuth() => {
                let crossings = revolutions.saturating_mul(mask.points.len() as u64);
                bare + Work(bare.0 / 4) + Work::evaluations(crossings.saturating_mul(VERTEX_EVALUATIONS))
            }
            _ => bare,
        }
    }

    /// Whether the threshold depends on the azimuth.
    pub fn varies_with_azimuth(&self) -> bool {
        self.mask.as_ref().is_some_and(|mask| mask.points.iter().any(|p| p.1 > self.min_elevation_deg))
    }
}

impl From<f64> for Horizon {
    fn from(min_elevation_deg: f64) -> Self {
        Self::flat(min_elevation_deg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mask_is_linear_between_its_points_through_north() {
        let mask = HorizonMask::new(&[(90.0, 10.0), (350.0, 2.0), (10.0, 6.0)]).unwrap();
        assert_eq!(mask.points(), &[(10.0, 6.0), (90.0, 10.0), (350.0, 2.0)]);
        for (azimuth, expected) in [
            (10.0, 6.0),
            (50.0, 8.0),
            (90.0, 10.0),
            (220.0, 6.0),
            (350.0, 2.0),
            (0.0, 4.0),
            (5.0, 5.0),
            (355.0, 3.0),
            (-5.0, 3.0),
            (720.0, 4.0),
        ] {
            assert!((mask.at(azimuth) - expected).abs() < 1e-12, "{azimuth}: {} against {expected}", mask.at(azimuth));
        }
        assert_eq!(mask.lowest_deg(), 2.0);
        let horizon = Horizon { min_elevation_deg: 5.0, mask: Some(mask), refraction: Refraction::None };
        assert_eq!((horizon.threshold_deg(350.0), horizon.threshold_deg(90.0)), (5.0, 10.0));
        assert_eq!(horizon.lowest_threshold_deg(), 5.0);
        assert!(horizon.varies_with_azimuth());
    }

    #[test]
    fn bad_masks_are_refused_naming_the_point() {
        assert_eq!(HorizonMask::new(&[(0.0, 1.0)]), Err(MaskError::Count(1)));
        assert_eq!(HorizonMask::new(&vec![(0.0, 0.0); 3_601]).unwrap_err(), MaskError::Count(3_601));
        assert_eq!(HorizonMask::new(&[(0.0, 1.0), (360.0, 1.0)]).unwrap_err().index(), Some(1));
        assert_eq!(HorizonMask::new(&[(0.0, 1.0), (-0.5, 1.0)]).unwrap_err().index(), Some(1));
        assert_eq!(HorizonMask::new(&[(0.0, -5.1), (1.0, 1.0)]).unwrap_err().index(), Some(0));
        assert_eq!(HorizonMask::new(&[(0.0, f64::NAN), (1.0, 1.0)]).unwrap_err().index(), Some(0));
        assert_eq!(
            HorizonMask::new(&[(10.0, 1.0), (20.0, 1.0), (10.0, 3.0)]),
            Err(MaskError::Repeated { first: 0, index: 2, azimuth_deg: 10.0 })
        );
        assert!(HorizonMask::new(&[(0.0, -5.0), (359.999, 90.0)]).is_ok());
    }

    /// The two models against their formulas written out again here.
    #[test]
    fn refraction_follows_the_two_formulas() {
        let optical = Refraction::Optical { pressure_hpa: 1010.0, temperature_c: 10.0 };
        for h in [-1.0, -0.5, 0.0, 0.5, 1.0, 5.0, 10.0, 30.0, 45.0, 60.0, 89.0, 90.0] {
            let r = (1.02 / (h + 10.3 / (h + 5.11_f64)).to_radians().tan() + 0.0019279) / 60.0;
            assert!((optical.apparent_deg(h) - (h + r)).abs() < 1e-9, "{h}");
        }
        // About 29′ at the horizon, and 1′ at 45°, as Meeus tabulates.
        assert!((optical.apparent_deg(0.0) * 60.0 - 29.0).abs() < 0.1, "{}", optical.apparent_deg(0.0));
        assert!(((optical.apparent_deg(45.0) - 45.0) * 60.0 - 1.0).abs() < 0.05, "{}", optical.apparent_deg(45.0));
        assert!(optical.apparent_deg(90.0) - 90.0 < 1e-6 && optical.apparent_deg(90.0) >= 90.0 - 1e-6);
        // Pressure and temperature scale the bending.
        let thin = Refraction::Optical { pressure_hpa: 505.0, temperature_c: 10.0 };
        assert!((thin.apparent_deg(2.0) - 2.0 - 0.5 * (optical.apparent_deg(2.0) - 2.0)).abs() < 1e-12);
        let warm = Refraction::Optical { pressure_hpa: 1010.0, temperature_c: 37.0 };
        assert!((warm.apparent_deg(2.0) - 2.0 - (283.0 / 310.0) * (optical.apparent_deg(2.0) - 2.0)).abs() < 1e-12);
        // Below −1° the bending at −1°.
        let at_minus_one = optical.apparent_deg(-1.0) + 1.0;
        assert!((optical.apparent_deg(-3.0) - (-3.0 + at_minus_one)).abs() < 1e-12);
        assert!((optical.largest_deg() - at_minus_one).abs() < 1e-12);

        for height_km in [0.0, 0.5, 3.0] {
            let radio = Refraction::Radio { height_km };
            for h in [-1.0, -0.3, 0.0, 1.0, 3.0, 10.0, 30.0, 60.0, 90.0] {
                let theta = radio.apparent_deg(h);
                let tau = 1.0
                    / (1.314
                        + 0.6437 * theta
                        + 0.02869 * theta * theta
                        + height_km * (0.2305 + 0.09428 * theta + 0.01096 * theta * theta)
                        + 0.008349 * height_km * height_km);
                assert!((theta - tau - h).abs() < 1e-9, "{height_km} km, {h}°: {theta} − {tau} ≠ {h}");
                assert!(theta > h);
            }
            let below = radio.apparent_deg(-2.0) + 2.0;
            assert!((below - (radio.apparent_deg(-1.0) + 1.0)).abs() < 1e-12);
        }
        // Heights past 3 km are taken as 3 km.
        assert_eq!(
            Refraction::Radio { height_km: 9.0 }.apparent_deg(1.0),
            Refraction::Radio { height_km: 3.0 }.apparent_deg(1.0)
        );
        // The radio bending at the horizon at sea level: 1/1.314 at θ = 0 less a little.
        let sea = Refraction::Radio { height_km: 0.0 }.apparent_deg(0.0);
        assert!((0.5..0.76).contains(&sea), "{sea}");
        assert_eq!(Refraction::None.apparent_deg(-7.0), -7.0);
    }

    #[test]
    fn both_models_bend_less_the_higher_the_line_of_sight() {
        for refraction in
            [Refraction::Optical { pressure_hpa: 1010.0, temperature_c: 10.0 }, Refraction::Radio { height_km: 0.2 }]
        {
            let mut last = f64::INFINITY;
            for k in 0..=910 {
                let h = -1.0 + 0.1 * f64::from(k);
                let bending = refraction.apparent_deg(h) - h;
                assert!(bending <= last + 1e-12 && bending > -1e-6, "{refraction:?} at {h}: {bending}");
                last = bending;
            }
            assert!((refraction.largest_deg() - (refraction.apparent_deg(-1.0) + 1.0)).abs() < 1e-12);
        }
    }
}
