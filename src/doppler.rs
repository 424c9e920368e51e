//! The Doppler shift of a radio link between a satellite and a ground station.
//!
//! Every function takes the range rate ṙ in the station's rotating frame, what
//! [`crate::frames::Site::look_angles`] gives as `range_rate_km_s`: positive
//! while the satellite recedes, negative while it approaches. To first order in
//! ṙ/c (ṙ is below 1e-4 c for any Earth orbit, so the second order is under
//! 1e-8 of the shift):
//!
//! * the factor a frequency is received with is 1 − ṙ/c;
//! * a downlink transmitted at f is received at f + Δf with Δf = −f ṙ/c, so
//!   an approaching satellite (ṙ < 0) is heard *higher* than it transmits;
//! * an uplink the satellite is to hear at f must be sent at f / (1 − ṙ/c),
//!   *lower* than f while it approaches.
//!
//! c is [`SPEED_OF_LIGHT_KM_S`].

use crate::constants::SPEED_OF_LIGHT_KM_S;

/// The factor 1 − ṙ/c a frequency is received with, for a range rate `range_rate_km_s`.
///
/// # Example
/// ```
/// use satrack::doppler::doppler_factor;
/// // Approaching at 7 km/s: received 23 parts per million higher.
/// assert!((doppler_factor(-7.0) - (1.0 + 7.0 / 299_792.458)).abs() < 1e-15);
/// ```
#[inline]
pub fn doppler_factor(range_rate_km_s: f64) -> f64 {
    1.0 - range_rate_km_s / SPEED_OF_LIGHT_KM_S
}

/// The shift Δf = −f ṙ/c, Hz, of a downlink transmitted at `frequency_hz`:
/// positive while the satellite approaches.
///
/// # Example
/// ```
/// use satrack::doppler::doppler_shift_hz;
/// // 437 MHz from a LEO approaching at 6 km/s: about +8.7 kHz.
/// let shift = doppler_shift_hz(437e6, -6.0);
/// assert!((shift - 8_746.0).abs() < 1.0);
/// ```
#[inline]
pub fn doppler_shift_hz(frequency_hz: f64, range_rate_km_s: f64) -> f64 {
    -frequency_hz * range_rate_km_s / SPEED_OF_LIGHT_KM_S
}

/// The frequency a downlink transmitted at `frequency_hz` is received at,
/// f + Δf, Hz.
///
/// # Example
/// ```
/// use satrack::doppler::{doppler_shift_hz, received_frequency_hz};
/// assert_eq!(received_frequency_hz(145.8e6, 3.0), 145.8e6 + doppler_shift_hz(145.8e6, 3.0));
/// ```
#[inline]
pub fn received_frequency_hz(frequency_hz: f64, range_rate_km_s: f64) -> f64 {
    frequency_hz + doppler_shift_hz(frequency_hz, range_rate_km_s)
}

/// The frequency to transmit an uplink at so that the satellite hears
/// `frequency_hz`: f / (1 − ṙ/c), Hz.
///
/// # Example
/// ```
/// use satrack::doppler::{doppler_factor, uplink_frequency_hz};
/// // What is sent, shifted on the way up, arrives at f.
/// let sent = uplink_frequency_hz(2.1e9, -5.0);
/// assert!((sent * doppler_factor(-5.0) - 2.1e9).abs() < 1e-6);
/// ```
#[inline]
pub fn uplink_frequency_hz(frequency_hz: f64, range_rate_km_s: f64) -> f64 {
    frequency_hz / doppler_factor(range_rate_km_s)
}

/// The Doppler quantities of one sample, for a nominal frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Doppler {
    /// 1 − ṙ/c ([`doppler_factor`]).
    pub factor: f64,
    /// −f ṙ/c, Hz ([`doppler_shift_hz`]).
    pub shift_hz: f64,
    /// f + shift, Hz ([`received_frequency_hz`]).
    pub received_frequency_hz: f64,
    /// f / (1 − ṙ/c), Hz ([`uplink_frequency_hz`]).
    pub uplink_frequency_hz: f64,
}

impl Doppler {
    /// The four quantities for a link at `frequency_hz` and a range rate
    /// `range_rate_km_s` (the station's rotating frame, positive receding).
    ///
    /// # Example
    /// ```
    /// use satrack::doppler::Doppler;
    /// let d = Doppler::new(437e6, -6.0);
    /// assert!(d.shift_hz > 0.0 && d.received_frequency_hz > 437e6 && d.uplink_frequency_hz < 437e6);
    /// ```
    #[inline]
    pub fn new(frequency_hz: f64, range_rate_km_s: f64) -> Self {
        Self {
            factor: doppler_factor(range_rate_km_s),
            shift_hz: doppler_shift_hz(frequency_hz, range_rate_km_s),
            received_frequency_hz: received_frequency_hz(frequency_hz, range_rate_km_s),
            uplink_frequency_hz: uplink_frequency_hz(frequency_hz, range_rate_km_s),
        }
    }
}

/// A radio link to a satellite: the frequency it transmits on, and the one
/// it listens on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Link {
    /// What the satellite transmits, Hz.
    pub downlink_hz: f64,
    /// What the satellite is to hear, Hz.
    pub uplink_hz: Option<f64>,
}

/// What a station tunes a link to at one range rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tuning {
    /// The receiver: f_d (1 − ṙ/c), Hz.
    pub downlink_rx_hz: f64,
    /// The transmitter: f_u / (1 − ṙ/c), Hz, so that the satellite hears f_u.
    pub uplink_tx_hz: Option<f64>,
}

impl Link {
    /// The tuning at range rate `range_rate_km_s`: both ends held fixed at
    /// the satellite, the rule for linear transponders.
    ///
    /// # Example
    /// ```
    /// use satrack::doppler::Link;
    /// let link = Link { downlink_hz: 435e6, uplink_hz: Some(145.9e6) };
    /// let tuning = link.tuning(-6.0);
    /// assert!(tuning.downlink_rx_hz > 435e6 && tuning.uplink_tx_hz.unwrap() < 145.9e6);
    /// ```
    #[inline]
    pub fn tuning(&self, range_rate_km_s: f64) -> Tuning {
        Tuning {
            downlink_rx_hz: received_frequency_hz(self.downlink_hz, range_rate_km_s),
            uplink_tx_hz: self.uplink_hz.map(|f| uplink_frequency_hz(f, range_rate_km_s)),
        }
    }

    /// The range rates (lo, hi), km/s, between which neither of the link's
    /// tunings has moved `step_hz` from what it is at `range_rate_km_s`:
    /// both are monotone in ṙ, so a range rate leaves the band exactly when
    /// one of them has moved `step_hz`. The receiver moves by f_d Δṙ/c; the
    /// transmitter reaches t₀ ± step where 1 − ṙ/c = f_u / (t₀ ± step).
    ///
    /// # Example
    /// ```
    /// use satrack::doppler::Link;
    /// let link = Link { downlink_hz: 437e6, uplink_hz: None };
    /// let (lo, hi) = link.retune_band(-2.0, 100.0);
    /// assert!((link.tuning(hi).downlink_rx_hz - link.tuning(-2.0).downlink_rx_hz + 100.0).abs() < 1e-6);
    /// assert!(lo < -2.0 && -2.0 < hi);
    /// ```
    pub fn retune_band(&self, range_rate_km_s: f64, step_hz: f64) -> (f64, f64) {
        let c = SPEED_OF_LIGHT_KM_S;
        let half = step_hz * c / self.downlink_hz;
        let (mut lo, mut hi) = (range_rate_km_s - half, range_rate_km_s + half);
        if let Some(f) = self.uplink_hz {
            let sent = uplink_frequency_hz(f, range_rate_km_s);
            hi = hi.min(c * (1.0 - f / (sent + step_hz)));
            if sent > step_hz {
                lo = lo.max(c * (1.0 - f / (sent - step_hz)));
            }
        }
        (lo, hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signs_follow_the_direction_of_motion() {
        let approaching = Doppler::new(1e9, -7.0);
        assert!(approaching.factor > 1.0 && approaching.shift_hz > 0.0);
        assert!(approaching.received_frequency_hz > 1e9 && approaching.uplink_frequency_hz < 1e9);
        let receding = Doppler::new(1e9, 7.0);
        assert!(receding.factor < 1.0 && receding.shift_hz < 0.0);
        assert!(receding.received_frequency_hz < 1e9 && receding.uplink_frequency_hz > 1e9);
        let still = Doppler::new(1e9, 0.0);
        assert_eq!((still.factor, still.shift_hz, still.uplink_frequency_hz), (1.0, 0.0, 1e9));
    }

    /// At the band's ends the link's tuning has moved the step, on the
    /// downlink or the uplink, whichever gets there first; inside, neither.
    #[test]
    fn a_retune_band_ends_where_a_tuning_has_moved_the_step() {
        for link in [
            Link { downlink_hz: 2.2e9, uplink_hz: None },
            Link { downlink_hz: 435e6, uplink_hz: Some(145.9e6) },
            Link { downlink_hz: 145.9e6, uplink_hz: Some(1.2e9) },
        ] {
            for (rate, step) in [(-7.0, 50.0), (0.0, 1.0), (6.5, 1000.0)] {
                let (lo, hi) = link.retune_band(rate, step);
                let at = link.tuning(rate);
                let moved = |r: f64| {
                    let t = link.tuning(r);
                    let up = match (t.uplink_tx_hz, at.uplink_tx_hz) {
                        (Some(a), Some(b)) => (a - b).abs(),
                        _ => 0.0,
                    };
                    (t.downlink_rx_hz - at.downlink_rx_hz).abs().max(up)
                };
                for end in [lo, hi] {
                    assert!((moved(end) - step).abs() < 1e-6 * step, "{link:?} {rate} {step}: {}", moved(end));
                }
                for k in 1..10 {
                    assert!(moved(lo + (hi - lo) * k as f64 / 10.0) < step);
                }
            }
        }
    }

    #[test]
    fn the_received_frequency_is_the_factor_times_the_nominal_one() {
        for rate in [-10.0, -3.2, 0.5, 8.0] {
            let d = Doppler::new(8.4e9, rate);
            assert!((d.received_frequency_hz - 8.4e9 * d.factor).abs() < 1e-5, "{rate}");
            assert!((d.uplink_frequency_hz * d.factor - 8.4e9).abs() < 1e-5, "{rate}");
        }
    }
}
