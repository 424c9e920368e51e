//! Fitting SGP4 mean elements to states: the inverse of propagation.
//!
//! The unknowns are the mean elements at the fit's epoch in equinoctial form,
//! which has no singularity at zero eccentricity or inclination: the mean
//! motion n (rev/day), f = e cos(ω + Ω), g = e sin(ω + Ω),
//! h = tan(i/2) cos Ω, k = tan(i/2) sin Ω, the mean longitude
//! L = M + ω + Ω (rad), and optionally B* (1/Earth radii). The fit minimises
//! the sum of the squared position differences, km², between SGP4's TEME
//! positions and the samples', every sample weighted alike, by
//! Levenberg–Marquardt on the normal equations with Marquardt's scaling and
//! a Jacobian of forward differences.
//!
//! The first guess is the prior's elements when one is given, else the
//! osculating elements of the sample nearest the epoch (propagated to it by
//! two-body motion), which SGP4's mean elements differ from by J₂'s short
//! periods (some km in the semi-major axis): the iterations take those out.

use nalgebra::{DMatrix, DVector, Matrix3};

use crate::cancel::Cancel;
use crate::elements::ElementSet;
use crate::frames::Vector;
use crate::propagate::{Model, PropagationError, Propagator, StateVector};
use crate::time::Instant;
use crate::work::Work;

/// WGS72's μ, km³/s², the constant SGP4 runs on.
const MU_KM3_S2: f64 = 398_600.8;

/// The fewest samples a fit takes: the unknowns are 7 and each sample gives
/// three equations, so three samples fix them; more say how well.
pub const MIN_SAMPLES: usize = 3;

/// One position to fit, TEME.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// The time.
    pub time: Instant,
    /// TEME position, km.
    pub position_km: Vector,
    /// TEME velocity, km/s, where known: used for the first guess only.
    pub velocity_km_s: Option<Vector>,
}

/// What a fit is asked.
#[derive(Debug, Clone)]
pub struct FitRequest<'a> {
    /// The samples, in increasing time order, each time once.
    pub samples: &'a [Sample],
    /// The epoch of the fitted elements.
    pub epoch: Instant,
    /// Whether B* is fitted; else it stays the prior's (0 without a prior).
    pub fit_bstar: bool,
    /// The set to start from, whose identity (name, NORAD number,
    /// designator) the result keeps.
    pub prior: Option<&'a ElementSet>,
    /// The most iterations.
    pub max_iterations: u32,
}

/// The result of a fit.
#[derive(Debug, Clone)]
pub struct Fit {
    /// The fitted set.
    pub set: ElementSet,
    /// RMS of the position residuals, km.
    pub rms_km: f64,
    /// RMS of the residuals along the fitted orbit's radial, in-track and
    /// cross-track directions, km.
    pub rms_ric_km: [f64; 3],
    /// The largest position residual, km.
    pub max_residual_km: f64,
    /// The iterations made.
    pub iterations: u32,
    /// Whether the RMS settled (a relative change below 1e-9 with a step
    /// that was accepted) within the iterations allowed.
    pub converged: bool,
    /// The names of the fitted unknowns, in the covariance's order.
    pub parameters: Vec<&'static str>,
    /// Their covariance, σ² (JᵀJ)⁻¹ with σ² the residuals' variance per
    /// component; `None` when JᵀJ is singular.
    pub covariance: Option<DMatrix<f64>>,
    /// Each sample's residual, fitted − sample, TEME km.
    pub residuals_km: Vec<Vector>,
    /// The propagations the fit made.
    pub propagations: u64,
}

/// Why a fit failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// Fewer samples than [`MIN_SAMPLES`].
    #[error("{found} samples: a fit needs at least {MIN_SAMPLES}")]
    TooFewSamples {
        /// How many were given.
        found: usize,
    },
    /// Samples out of time order or twice at one time.
    #[error(
        "sample {index} is at or before the one before it: give the samples in increasing time order, each time once"
    )]
    OutOfOrder {
        /// The first sample out of order.
        index: usize,
    },
    /// No first guess: the sample's state is not an ellipse.
    #[error("the states give no elliptic orbit to start from ({0}); give a prior element set")]
    NoFirstGuess(String),
    /// The model cannot be evaluated at the first guess.
    #[error("the first guess cannot be propagated: {0}")]
    FirstGuess(PropagationError),
    /// The work was abandoned.
    #[error("the fit was cancelled")]
    Cancelled,
}

/// The most steps an iteration tries, each with a larger damping, before
/// it takes the cost for a minimum.
const TRIES: u64 = 10;

/// The most work of a fit, in propagations of every sample: the first
/// guess's residuals; per iteration the Jacobian (one per unknown) and up to
/// [`TRIES`] steps; then the covariance's Jacobian and the last residuals.
pub fn fit_work(samples: usize, max_iterations: u32, fit_bstar: bool) -> Work {
    let unknowns = if fit_bstar { 7 } else { 6 };
    let passes = u64::from(max_iterations).saturating_mul(unknowns + TRIES).saturating_add(unknowns + 2);
    Work::evaluations((samples as u64).saturating_mul(passes))
}

/// The unknowns' names, in order.
const NAMES: [&str; 7] = ["mean_motion_rev_day", "f", "g", "h", "k", "mean_longitude_rad", "bstar"];

/// Checks what a fit asks of its samples: at least [`MIN_SAMPLES`], in
/// increasing time order, each time once.
///
/// # Errors
/// [`FitError::TooFewSamples`], [`FitError::OutOfOrder`].
pub fn check_samples(samples: &[Sample]) -> Result<(), FitError> {
    if samples.len() < MIN_SAMPLES {
        return Err(FitError::TooFewSamples { found: samples.len() });
    }
    match samples.windows(2).position(|pair| pair[1].time <= pair[0].time) {
        Some(index) => Err(FitError::OutOfOrder { index: index + 1 }),
        None => Ok(()),
    }
}

/// Fits SGP4 mean elements to `request`'s samples.
///
/// # Errors
/// [`FitError`]: too few samples, out of order, no first guess, or cancelled.
pub fn fit(request: &FitRequest<'_>, cancel: &Cancel) -> Result<Fit, FitError> {
    let samples = request.samples;
    check_samples(samples)?;
    let template = template(request);
    let unknowns = if request.fit_bstar { 7 } else { 6 };
    let mut x = match request.prior {
        Some(prior) => equinoctial(&prior.elements),
        None => first_guess(samples, request.epoch)?,
    };
    x[6] = request.prior.map_or(0.0, |p| p.elements.drag_term);
    let propagations = std::cell::Cell::new(0u64);
    let evaluate = |x: &[f64; 7]| {
        propagations.set(propagations.get() + samples.len() as u64);
        residuals(&template, x, samples)
    };
    let mut r = evaluate(&x).map_err(FitError::FirstGuess)?;
    let mut cost = r.norm_squared();
    let mut lambda = 1e-3;
    let (mut iterations, mut converged) = (0, false);
    while iterations < request.max_iterations {
        if cancel.is_cancelled() {
            return Err(FitError::Cancelled);
        }
        iterations += 1;
        let Some(jacobian) = jacobian(&evaluate, &x, &r, unknowns) else { break };
        let jtj = jacobian.transpose() * &jacobian;
        let jtr = jacobian.transpose() * &r;
        let mut accepted = false;
        for _ in 0..TRIES {
            if cancel.is_cancelled() {
                return Err(FitError::Cancelled);
            }
            let mut damped = jtj.clone();
            for j in 0..unknowns {
                damped[(j, j)] += lambda * jtj[(j, j)].max(1e-30);
            }
            let Some(step) = damped.cholesky().map(|c| c.solve(&(-&jtr))) else {
                lambda *= 10.0;
                continue;
            };
            let mut trial = x;
            for j in 0..unknowns {
                trial[j] += step[j];
            }
            match evaluate(&trial) {
                Ok(r_trial) if r_trial.norm_squared() < cost => {
                    let new_cost = r_trial.norm_squared();
                    converged = (cost - new_cost) <= 1e-9 * cost;
                    (x, r, cost) = (trial, r_trial, new_cost);
                    lambda = (lambda / 10.0).max(1e-12);
                    accepted = true;
                    break;
                }
                _ => lambda *= 10.0,
            }
        }
        if !accepted {
            // No step lowers the cost: a minimum, to the Jacobian's precision.
            converged = true;
        }
        if converged {
            break;
        }
    }
    let set = elements_of(&template, &x);
    let fitted = Propagator::new(&set, Model::Sgp4).map_err(FitError::FirstGuess)?.without_cancel();
    let mut sampler = fitted.sampler();
    let mut residuals_km = Vec::with_capacity(samples.len());
    let mut ric = [0.0; 3];
    for (k, sample) in samples.iter().enumerate() {
        let d = Vector::new(r[3 * k], r[3 * k + 1], r[3 * k + 2]);
        if let Ok(state) = sampler.at(sample.time) {
            let frame = ric_frame(&state);
            let d_ric = frame * d;
            for (sum, c) in ric.iter_mut().zip(d_ric.iter()) {
                *sum += c * c;
            }
        }
        residuals_km.push(d);
    }
    let n = samples.len() as f64;
    let covariance = jacobian(&evaluate, &x, &r, unknowns).and_then(|jacobian| {
        let dof = (r.len() as f64 - unknowns as f64).max(1.0);
        (jacobian.transpose() * jacobian).try_inverse().map(|inverse| inverse * (cost / dof))
    });
    Ok(Fit {
        set,
        rms_km: (cost / n).sqrt(),
        rms_ric_km: ric.map(|s| (s / n).sqrt()),
        max_residual_km: residuals_km.iter().map(|d| d.norm()).fold(0.0, f64::max),
        iterations,
        converged,
        parameters: NAMES[..unknowns].to_vec(),
        covariance,
        residuals_km,
        propagations: propagations.get() + samples.len() as u64,
    })
}

/// The rows of the radial, in-track (along the velocity's part normal to r)
/// and cross-track unit vectors of `state`.
fn ric_frame(state: &StateVector) -> Matrix3<f64> {
    let radial = state.position_km.normalize();
    let cross = state.position_km.cross(&state.velocity_km_s).normalize();
    let in_track = cross.cross(&radial);
    Matrix3::from_rows(&[radial.transpose(), in_track.transpose(), cross.transpose()])
}

/// The elements the fit does not change: the identity of the prior (or an
/// unnamed object 0), the epoch, and zero ṅ and n̈ (SGP4 does not use them).
fn template(request: &FitRequest<'_>) -> Template {
    let mut elements = match request.prior {
        Some(prior) => prior.elements.clone(),
        None => sgp4::Elements {
            object_name: None,
            international_designator: None,
            norad_id: 0,
            classification: sgp4::Classification::Unclassified,
            datetime: request.epoch.to_datetime().naive_utc(),
            mean_motion_dot: 0.0,
            mean_motion_ddot: 0.0,
            drag_term: 0.0,
            element_set_number: 999,
            inclination: 0.0,
            right_ascension: 0.0,
            eccentricity: 0.0,
            argument_of_perigee: 0.0,
            mean_anomaly: 0.0,
            mean_motion: 15.0,
            revolution_number: 0,
            ephemeris_type: 0,
        },
    };
    elements.datetime = request.epoch.to_datetime().naive_utc();
    elements.mean_motion_dot = 0.0;
    elements.mean_motion_ddot = 0.0;
    elements.ephemeris_type = 0;
    Template { elements, epoch: request.epoch }
}

/// What every trial set shares.
struct Template {
    elements: sgp4::Elements,
    epoch: Instant,
}

/// A set's elements as the unknowns, with its B*. A prior at another
/// epoch is taken as it is: its mean elements at the new epoch differ by
/// the secular rates, which the first iterations correct.
fn equinoctial(elements: &sgp4::Elements) -> [f64; 7] {
    let (i, raan, argp, m) = (
        elements.inclination.to_radians(),
        elements.right_ascension.to_radians(),
        elements.argument_of_perigee.to_radians(),
        elements.mean_anomaly.to_radians(),
    );
    let e = elements.eccentricity;
    let t = (i / 2.0).tan();
    [
        elements.mean_motion,
        e * (argp + raan).cos(),
        e * (argp + raan).sin(),
        t * raan.cos(),
        t * raan.sin(),
        m + argp + raan,
        elements.drag_term,
    ]
}

/// The unknowns as elements on `template`.
fn elements_of(template: &Template, x: &[f64; 7]) -> ElementSet {
    let mut elements = template.elements.clone();
    let e = x[1].hypot(x[2]);
    let perigee_longitude = x[2].atan2(x[1]);
    let raan = x[4].atan2(x[3]);
    let degrees = |angle: f64| angle.to_degrees().rem_euclid(360.0);
    elements.mean_motion = x[0];
    elements.eccentricity = e;
    elements.inclination = 2.0 * x[3].hypot(x[4]).atan().to_degrees();
    elements.right_ascension = degrees(raan);
    elements.argument_of_perigee = degrees(perigee_longitude - raan);
    elements.mean_anomaly = degrees(x[5] - perigee_longitude);
    elements.drag_term = x[6];
    let epoch = template.epoch;
    let (epoch_year, epoch_day) = epoch.year_and_day();
    ElementSet { elements, epoch, epoch_year, epoch_day }
}

/// Fitted − sample positions, stacked, km; an error where SGP4 cannot run
/// (a trial step to a decaying or hyperbolic orbit).
fn residuals(template: &Template, x: &[f64; 7], samples: &[Sample]) -> Result<DVector<f64>, PropagationError> {
    let e = x[1].hypot(x[2]);
    if !(x[0] > 0.0 && (0.0..1.0).contains(&e) && x[6].is_finite()) {
        return Err(PropagationError::Elements {
            model: "sgp4",
            reason: "a trial step left the elliptic orbits".into(),
        });
    }
    let propagator = Propagator::new(&elements_of(template, x), Model::Sgp4)?.without_cancel();
    let mut sampler = propagator.sampler();
    let mut r = DVector::zeros(3 * samples.len());
    for (k, sample) in samples.iter().enumerate() {
        let d = sampler.at(sample.time)?.position_km - sample.position_km;
        r.fixed_rows_mut::<3>(3 * k).copy_from(&d);
    }
    Ok(r)
}

/// The Jacobian of the residuals by forward differences, `None` where a
/// perturbed set cannot be propagated.
fn jacobian(
    evaluate: &impl Fn(&[f64; 7]) -> Result<DVector<f64>, PropagationError>,
    x: &[f64; 7],
    r: &DVector<f64>,
    unknowns: usize,
) -> Option<DMatrix<f64>> {
    // Steps of about 1e-7 of each unknown's scale: n in rev/day, the
    // equinoctial elements, L in radians, B* in 1/Earth radii.
    let scale = [x[0].abs().max(0.1), 1e-2, 1e-2, 1e-2, 1e-2, 1.0, 1e-3];
    let mut jacobian = DMatrix::zeros(r.len(), unknowns);
    for j in 0..unknowns {
        let h = 1e-7 * scale[j];
        let mut shifted = *x;
        shifted[j] += h;
        let column = (evaluate(&shifted).ok()? - r) / h;
        jacobian.set_column(j, &column);
    }
    Some(jacobian)
}

/// The velocity at `r2` of the two-body orbit through three coplanar
/// positions: Gibbs' method (Vallado, *Fundamentals of Astrodynamics*, Alg. 54).
fn gibbs(r1: &Vector, r2: &Vector, r3: &Vector) -> Vector {
    let (n1, n2, n3) = (r1.norm(), r2.norm(), r3.norm());
    let (z12, z23, z31) = (r1.cross(r2), r2.cross(r3), r3.cross(r1));
    let n = z23 * n1 + z31 * n2 + z12 * n3;
    let d = z12 + z23 + z31;
    let s = r1 * (n2 - n3) + r2 * (n3 - n1) + r3 * (n1 - n2);
    let b = d.cross(r2);
    let l = (MU_KM3_S2 / (n.norm() * d.norm())).sqrt();
    b * (l / n2) + s * l
}

/// The osculating elements of the sample nearest `epoch`, carried to it by
/// two-body motion, as unknowns (B* 0); a sample without a velocity takes
/// the one its neighbours' positions give.
fn first_guess(samples: &[Sample], epoch: Instant) -> Result<[f64; 7], FitError> {
    let nearest = (0..samples.len())
        .min_by(|&a, &b| {
            let da = samples[a].time.seconds_since(epoch).abs();
            let db = samples[b].time.seconds_since(epoch).abs();
            da.total_cmp(&db)
        })
        .unwrap_or(0);
    let mut sample = samples[nearest];
    let velocity = match sample.velocity_km_s {
        Some(v) => v,
        None => {
            // The middle of three positions around the nearest: by Gibbs'
            // method where they are some degrees apart, by the central
            // difference over a short arc.
            let middle = nearest.clamp(1, samples.len() - 2);
            let [a, b, c] = [&samples[middle - 1], &samples[middle], &samples[middle + 1]];
            let (r1, r2, r3) = (a.position_km, b.position_km, c.position_km);
            let v2 = if r1.angle(&r3) > 3f64.to_radians() {
                gibbs(&r1, &r2, &r3)
            } else {
                (r3 - r1) / c.time.seconds_since(a.time)
            };
            sample = *b;
            v2
        }
    };
    let (r, v) = (sample.position_km, velocity);
    let (rn, v2) = (r.norm(), v.norm_squared());
    let a = 1.0 / (2.0 / rn - v2 / MU_KM3_S2);
    let h = r.cross(&v);
    let e_vec = v.cross(&h) / MU_KM3_S2 - r / rn;
    let e = e_vec.norm();
    if !(a > 0.0 && a.is_finite() && e < 1.0) {
        return Err(FitError::NoFirstGuess(format!("a = {a:.1} km, e = {e:.3}")));
    }
    let w = h.normalize();
    // Equinoctial (prograde): h, k from the orbit normal; f, g from the
    // eccentricity vector in the equinoctial frame; L from the true longitude.
    let (hh, kk) = (-w.y / (1.0 + w.z), w.x / (1.0 + w.z));
    let scale = 1.0 / (1.0 + hh * hh + kk * kk);
    let fhat = Vector::new(1.0 - kk * kk + hh * hh, 2.0 * hh * kk, -2.0 * kk) * scale;
    let ghat = Vector::new(2.0 * hh * kk, 1.0 + kk * kk - hh * hh, 2.0 * hh) * scale;
    let (f, g) = (e_vec.dot(&fhat), e_vec.dot(&ghat));
    let true_longitude = r.dot(&ghat).atan2(r.dot(&fhat));
    // True → eccentric → mean longitude.
    let perigee = g.atan2(f);
    let nu = true_longitude - perigee;
    let big_e = 2.0 * (((1.0 - e) / (1.0 + e)).sqrt() * (nu / 2.0).tan()).atan();
    let mean_anomaly = big_e - e * big_e.sin();
    let n_rad_s = (MU_KM3_S2 / (a * a * a)).sqrt();
    let mean_longitude = mean_anomaly + perigee + n_rad_s * epoch.seconds_since(sample.time);
    let rev_day = n_rad_s * 86_400.0 / std::f64::consts::TAU;
    // The equinoctial h, k of the fit are tan(i/2) cos Ω, tan(i/2) sin Ω.
    Ok([rev_day, f, g, hh, kk, mean_longitude, 0.0])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::parse_tle;

    /// A set's own SGP4 states over a day at 60 s from its epoch fit back
    /// from the osculating state alone (no prior) to within 1 m RMS, with B*,
    /// for a LEO, a GEO and a Molniya set (SDP4).
    #[test]
    fn a_sets_own_states_fit_back_to_it() {
        let sets = [
            "ISS\n1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577",
            "GOES 16\n1 41866U 16071A   23185.47719677 -.00000245  00000+0  00000+0 0  9997\n2 41866   0.0197 202.1675 0000558 272.1560 264.4918  1.00271333 24288",
            "MERIDIAN 10\n1 52145U 22030A   23184.25829086  .00000229  00000+0  00000+0 0  9993\n2 52145  62.6623 259.2839 7023638 272.9164  15.8963  2.00625553  9359",
        ];
        for text in sets {
            let truth = parse_tle(text, true).unwrap();
            let propagator = Propagator::new(&truth, Model::Sgp4).unwrap();
            let times: Vec<Instant> =
                (0..=1440).map(|k| truth.epoch.checked_add_seconds(60.0 * f64::from(k)).unwrap()).collect();
            let states = propagator.states(&times).unwrap();
            let samples: Vec<Sample> = times
                .iter()
                .zip(&states)
                .map(|(&time, s)| Sample { time, position_km: s.position_km, velocity_km_s: Some(s.velocity_km_s) })
                .collect();
            // At the set's own epoch SGP4's secular drag terms, polynomials in
            // the time from it, can be met exactly.
            let epoch = truth.epoch;
            // Without velocities too (the first guess from Gibbs' method), at 600 s.
            let positions: Vec<Sample> =
                samples.iter().step_by(10).map(|s| Sample { velocity_km_s: None, ..*s }).collect();
            let request = FitRequest { samples: &positions, epoch, fit_bstar: true, prior: None, max_iterations: 30 };
            let from_positions = fit(&request, &Cancel::new()).unwrap();
            assert!(
                from_positions.rms_km < 1e-3,
                "{}: from positions, RMS {} km",
                truth.name().unwrap(),
                from_positions.rms_km
            );
            let request = FitRequest { samples: &samples, epoch, fit_bstar: true, prior: None, max_iterations: 30 };
            let fit = fit(&request, &Cancel::new()).unwrap();
            eprintln!(
                "{}: RMS {:.3} m in {} iterations (converged {}), n {:.8} vs {:.8}, e {:.7} vs {:.7}, B* {:e} vs {:e}",
                truth.name().unwrap(),
                fit.rms_km * 1e3,
                fit.iterations,
                fit.converged,
                fit.set.elements.mean_motion,
                truth.elements.mean_motion,
                fit.set.elements.eccentricity,
                truth.elements.eccentricity,
                fit.set.elements.drag_term,
                truth.elements.drag_term
            );
            assert!(fit.rms_km < 1e-3, "{}: RMS {} m", truth.name().unwrap(), fit.rms_km * 1e3);
            assert!(fit.converged);
        }
    }
}
