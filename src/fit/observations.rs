//! A station's observations of a satellite: what it measures, how each
//! measurement is weighted, and a trial orbit's residuals against them.
//!
//! The measurements are geometric, as [`Site::look_angles`] computes them
//! (no refraction, no light time): the azimuth, whose residual is taken as
//! the arc it spans, Δaz cos(elevation), the elevation, the range, the range
//! rate, and the received frequency of a downlink at the station's nominal
//! frequency f₀, f₀ (1 − ṙ/c) ([`Doppler`]).

use crate::doppler::Doppler;
use crate::frames::Site;
use crate::propagate::{PropagationError, Propagator};
use crate::time::Instant;

/// One observation: any of its measurements, at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// The time.
    pub time: Instant,
    /// Azimuth from north through east, degrees.
    pub azimuth_deg: Option<f64>,
    /// Elevation, degrees.
    pub elevation_deg: Option<f64>,
    /// Range, km.
    pub range_km: Option<f64>,
    /// Range rate, km/s (positive receding).
    pub range_rate_km_s: Option<f64>,
    /// The received frequency of the downlink, Hz.
    pub frequency_hz: Option<f64>,
}

impl Observation {
    /// How many measurements it holds.
    pub fn measurements(&self) -> usize {
        [self.azimuth_deg, self.elevation_deg, self.range_km, self.range_rate_km_s, self.frequency_hz]
            .iter()
            .filter(|m| m.is_some())
            .count()
    }
}

/// The standard deviations that weigh each kind of measurement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sigma {
    /// Azimuth (as an arc) and elevation, degrees.
    pub angle_deg: f64,
    /// Range, km.
    pub range_km: f64,
    /// Range rate, km/s.
    pub range_rate_km_s: f64,
    /// Received frequency, Hz.
    pub frequency_hz: f64,
}

impl Default for Sigma {
    /// 0.01°, 10 m, 1 m/s and 10 Hz.
    fn default() -> Self {
        Self { angle_deg: 0.01, range_km: 0.01, range_rate_km_s: 1e-3, frequency_hz: 10.0 }
    }
}

/// One station's observations, in increasing time order, each time once.
#[derive(Debug, Clone, PartialEq)]
pub struct Station {
    /// Where it is (with the Earth orientation its look angles follow).
    pub site: Site,
    /// The observations.
    pub observations: Vec<Observation>,
    /// The weights.
    pub sigma: Sigma,
    /// The nominal downlink frequency, Hz, of its `frequency_hz` measurements.
    pub nominal_frequency_hz: Option<f64>,
}

/// A kind of measurement.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Azimuth (as an arc) or elevation, degrees.
    Angle,
    /// Range, km.
    Range,
    /// Range rate, km/s.
    RangeRate,
    /// Received frequency, Hz.
    Frequency,
}

/// The RMS of the residuals of each kind, in its unit, where the
/// observations have that kind.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct KindRms {
    /// Degrees.
    pub angle_deg: Option<f64>,
    /// km.
    pub range_km: Option<f64>,
    /// km/s.
    pub range_rate_km_s: Option<f64>,
    /// Hz.
    pub frequency_hz: Option<f64>,
}

impl Station {
    /// Computed − observed for each measurement of each observation, in
    /// order, with its kind, in its unit.
    ///
    /// # Errors
    /// The propagator's, at an observation's time.
    pub fn residuals(&self, propagator: &Propagator, mut each: impl FnMut(Kind, f64)) -> Result<(), PropagationError> {
        let mut sampler = propagator.sampler();
        for observation in &self.observations {
            let teme = sampler.at(observation.time)?;
            let rotation = self.site.rotation(observation.time);
            let (r, v) = rotation.teme_to_ecef(&teme.position_km, &teme.velocity_km_s);
            let look = self.site.look_angles(&r, &v);
            if let Some(azimuth) = observation.azimuth_deg {
                let arc = (look.azimuth_deg - azimuth + 540.0).rem_euclid(360.0) - 180.0;
                each(Kind::Angle, arc * look.elevation_deg.to_radians().cos());
            }
            if let Some(elevation) = observation.elevation_deg {
                each(Kind::Angle, look.elevation_deg - elevation);
            }
            if let Some(range) = observation.range_km {
                each(Kind::Range, look.range_km - range);
            }
            if let Some(rate) = observation.range_rate_km_s {
                each(Kind::RangeRate, look.range_rate_km_s - rate);
            }
            if let (Some(frequency), Some(nominal)) = (observation.frequency_hz, self.nominal_frequency_hz) {
                each(Kind::Frequency, Doppler::new(nominal, look.range_rate_km_s).received_frequency_hz - frequency);
            }
        }
        Ok(())
    }

    /// A residual of `kind` over its standard deviation.
    pub fn weighted(&self, kind: Kind, residual: f64) -> f64 {
        residual
            / match kind {
                Kind::Angle => self.sigma.angle_deg,
                Kind::Range => self.sigma.range_km,
                Kind::RangeRate => self.sigma.range_rate_km_s,
                Kind::Frequency => self.sigma.frequency_hz,
            }
    }
}

impl KindRms {
    /// The RMS of each kind over the stations' residuals for `propagator`.
    ///
    /// # Errors
    /// The propagator's.
    pub fn of(stations: &[Station], propagator: &Propagator) -> Result<Self, PropagationError> {
        let mut sums = [(0.0, 0usize); 4];
        for station in stations {
            station.residuals(propagator, |kind, residual| {
                let slot = &mut sums[kind as usize];
                *slot = (slot.0 + residual * residual, slot.1 + 1);
            })?;
        }
        let rms = |(sum, count): (f64, usize)| (count > 0).then(|| (sum / count as f64).sqrt());
        Ok(Self {
            angle_deg: rms(sums[0]),
            range_km: rms(sums[1]),
            range_rate_km_s: rms(sums[2]),
            frequency_hz: rms(sums[3]),
        })
    }
}
