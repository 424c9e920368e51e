//! Fitting SGP4 mean elements to states or to a station's observations:
//! the inverse of propagation.
//!
//! The unknowns are the mean elements at the fit's epoch in equinoctial form,
//! which has no singularity at zero eccentricity or inclination: the mean
//! motion n (rev/day), f = e cos(ω + Ω), g = e sin(ω + Ω),
//! h = tan(i/2) cos Ω, k = tan(i/2) sin Ω, the mean longitude
//! L = M + ω + Ω (rad), and optionally B* (1/Earth radii). The fit minimises
//! the sum of the squared position differences, km², between SGP4's TEME
//! positions and the samples', every sample weighted alike; or, for
//! observations, the sum of the squared residuals over their standard
//! deviations ([`observations`]). The method is Levenberg–Marquardt on the
//! normal equations with Marquardt's scaling and a Jacobian of forward
//! differences.
//!
//! The first guess is the prior's elements when one is given at the epoch;
//! else the osculating elements of the prior's state at the epoch, or of the
//! sample nearest the epoch (carried to it by two-body motion), which SGP4's
//! mean elements differ from by J₂'s short periods (some km in the
//! semi-major axis): the iterations take those out. Observations need a prior.

pub mod observations;

use nalgebra::{DMatrix, DVector, Matrix3};

pub use observations::{KindRms, Observation, Sigma, Station};

use crate::cancel::Cancel;
use crate::elements::ElementSet;
use crate::frames::{EarthOrientation, EarthRotation, GcrfTrack, Vector, eme2000_to_gcrf};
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

/// What a fit is fitted to.
#[derive(Debug, Clone, Copy)]
pub enum FitData<'a> {
    /// TEME positions, in increasing time order, each time once.
    States(&'a [Sample]),
    /// Stations' observations.
    Observations(&'a [Station]),
}

impl FitData<'_> {
    /// The propagations of one evaluation: one per sample or observation.
    pub fn propagations(&self) -> usize {
        match self {
            Self::States(samples) => samples.len(),
            Self::Observations(stations) => stations.iter().map(|s| s.observations.len()).sum(),
        }
    }
}

/// What a fit is asked.
#[derive(Debug, Clone)]
pub struct FitRequest<'a> {
    /// The data.
    pub data: FitData<'a>,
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

/// How well a fit meets states.
#[derive(Debug, Clone)]
pub struct PositionFit {
    /// RMS of the position residuals, km.
    pub rms_km: f64,
    /// RMS of the residuals along the fitted orbit's radial, in-track and
    /// cross-track directions, km.
    pub rms_ric_km: [f64; 3],
    /// The largest position residual, km.
    pub max_residual_km: f64,
    /// Each sample's residual, fitted − sample, TEME km.
    pub residuals_km: Vec<Vector>,
}

/// The result of a fit.
#[derive(Debug, Clone)]
pub struct Fit {
    /// The fitted set.
    pub set: ElementSet,
    /// For states: the position residuals.
    pub positions: Option<PositionFit>,
    /// For observations: the RMS of each kind of residual.
    pub observations: Option<KindRms>,
    /// The RMS of the residuals minimised: km for states (per sample), in
    /// standard deviations for observations (per measurement).
    pub rms: f64,
    /// The iterations made.
    pub iterations: u32,
    /// Whether the cost settled (a step lowered it by less than 1e-12 of it,
    /// or no step lowered it) within the iterations allowed.
    pub converged: bool,
    /// The names of the fitted unknowns, in the covariance's order.
    pub parameters: Vec<&'static str>,
    /// Their covariance: for states σ² (JᵀJ)⁻¹ with σ² the residuals'
    /// variance per component, for observations (JᵀJ)⁻¹ of the residuals
    /// over their standard deviations; `None` when JᵀJ is singular.
    pub covariance: Option<DMatrix<f64>>,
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
        /// The station, for observations.
        station: Option<usize>,
        /// The first sample out of order.
        index: usize,
    },
    /// Observations with fewer measurements than the unknowns.
    #[error("{found} measurements: a fit of {unknowns} unknowns needs at least as many")]
    TooFewMeasurements {
        /// How many were given.
        found: usize,
        /// The unknowns.
        unknowns: usize,
    },
    /// Observations without a prior.
    #[error("a fit to observations starts from a prior element set: give one")]
    NoPrior,
    /// Frequencies without the nominal frequency they are the Doppler of.
    #[error("station {station} has frequency_hz samples but no nominal_frequency_hz")]
    NoNominalFrequency {
        /// The station.
        station: usize,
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

/// The most work of a fit, in propagations of every sample (or
/// observation): the first guess's residuals; per iteration the Jacobian
/// (one per unknown) and up to [`TRIES`] steps; then the covariance's
/// Jacobian and the last residuals.
pub fn fit_work(samples: usize, max_iterations: u32, fit_bstar: bool) -> Work {
    let unknowns = if fit_bstar { 7 } else { 6 };
    let passes = u64::from(max_iterations).saturating_mul(unknowns + TRIES).saturating_add(unknowns + 2);
    Work::evaluations((samples as u64).saturating_mul(passes))
}

/// The unknowns' names, in order.
const NAMES: [&str; 7] = ["mean_motion_rev_day", "f", "g", "h", "k", "mean_longitude_rad", "bstar"];

/// The frame of states given to a fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StateFrame {
    /// SGP4's own frame: nothing to turn.
    Teme,
    /// The GCRF ([`crate::frames::GcrfRotation`]).
    Gcrf,
    /// The mean equator and equinox of J2000.0: the GCRF turned by the frame
    /// bias ([`eme2000_to_gcrf`]).
    Eme2000,
    /// Earth-fixed: the ITRF, or the pseudo-Earth-fixed frame under
    /// [`EarthOrientation::None`] ([`EarthRotation`]).
    Itrf,
}

/// `samples` (in increasing time order) turned from `frame` into TEME:
/// celestial states through one [`GcrfTrack`] over their span (EME2000 first
/// through the frame bias), Earth-fixed ones through the Earth's rotation at
/// each. Velocities that are absent stay absent.
pub fn into_teme(samples: &mut [Sample], frame: StateFrame, orientation: EarthOrientation) {
    let (Some(first), Some(last)) = (samples.first().map(|s| s.time), samples.last().map(|s| s.time)) else {
        return;
    };
    let track = match frame {
        StateFrame::Teme => return,
        StateFrame::Gcrf | StateFrame::Eme2000 => Some(GcrfTrack::new(first, last)),
        StateFrame::Itrf => None,
    };
    let bias = if frame == StateFrame::Eme2000 { eme2000_to_gcrf() } else { Matrix3::identity() };
    for sample in samples {
        let (r, v) = (sample.position_km, sample.velocity_km_s.unwrap_or_default());
        let (r, v) = match &track {
            Some(track) => track.at(sample.time, orientation).state_in_teme(&(bias * r), &(bias * v)),
            None => EarthRotation::at(sample.time, orientation).state_in_teme(&r, &v),
        };
        sample.position_km = r;
        sample.velocity_km_s = sample.velocity_km_s.map(|_| v);
    }
}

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
        Some(index) => Err(FitError::OutOfOrder { station: None, index: index + 1 }),
        None => Ok(()),
    }
}

/// Checks what a fit asks of observations: each station's in increasing
/// time order, each time once, with a nominal frequency where they have
/// frequencies, and at least `unknowns` measurements in all.
///
/// # Errors
/// [`FitError::OutOfOrder`], [`FitError::NoNominalFrequency`],
/// [`FitError::TooFewMeasurements`].
pub fn check_observations(stations: &[Station], unknowns: usize) -> Result<(), FitError> {
    for (k, station) in stations.iter().enumerate() {
        if let Some(index) = station.observations.windows(2).position(|pair| pair[1].time <= pair[0].time) {
            return Err(FitError::OutOfOrder { station: Some(k), index: index + 1 });
        }
        if station.nominal_frequency_hz.is_none() && station.observations.iter().any(|o| o.frequency_hz.is_some()) {
            return Err(FitError::NoNominalFrequency { station: k });
        }
    }
    let found: usize = stations.iter().flat_map(|s| &s.observations).map(Observation::measurements).sum();
    if found < unknowns {
        return Err(FitError::TooFewMeasurements { found, unknowns });
    }
    Ok(())
}

/// Fits SGP4 mean elements to `request`'s samples.
///
/// # Errors
/// [`FitError`]: too few samples, out of order, no first guess, or cancelled.
pub fn fit(request: &FitRequest<'_>, cancel: &Cancel) -> Result<Fit, FitError> {
    let unknowns = if request.fit_bstar { 7 } else { 6 };
    match request.data {
        FitData::States(samples) => check_samples(samples)?,
        FitData::Observations(stations) => check_observations(stations, unknowns)?,
    }
    let template = template(request);
    let mut x = match (request.prior, request.data) {
        (Some(prior), _) => prior_guess(prior, request.epoch)?,
        (None, FitData::States(samples)) => first_guess(samples, request.epoch)?,
        (None, FitData::Observations(_)) => return Err(FitError::NoPrior),
    };
    x[6] = request.prior.map_or(0.0, |p| p.elements.drag_term);
    let propagations = std::cell::Cell::new(0u64);
    let evaluate = |x: &[f64; 7]| {
        propagations.set(propagations.get() + request.data.propagations() as u64);
        residuals(&template, x, request.data)
    };
    let mut r = evaluate(&x).map_err(FitError::FirstGuess)?;
    let mut cost = r.norm_squared();
    // B*, the least determined unknown (nil for some deep-space orbits), is
    // freed once the other six have settled.
    let (mut iterations, mut converged) = (0, false);
    for stage in if request.fit_bstar { [6, 7].as_slice() } else { [6].as_slice() } {
        let left = request.max_iterations - iterations;
        let (made, settled) = descend(&evaluate, &mut x, &mut r, &mut cost, *stage, left, cancel)?;
        (iterations, converged) = (iterations + made, settled);
        if !settled {
            break;
        }
    }
    let set = elements_of(&template, &x);
    let fitted = Propagator::new(&set, Model::Sgp4).map_err(FitError::FirstGuess)?.without_cancel();
    let dof = (r.len() as f64 - unknowns as f64).max(1.0);
    let (positions, observations, scale, equations) = match request.data {
        FitData::States(samples) => (Some(position_fit(&fitted, samples, &r)), None, cost / dof, samples.len()),
        FitData::Observations(stations) => {
            (None, Some(KindRms::of(stations, &fitted).map_err(FitError::FirstGuess)?), 1.0, r.len())
        }
    };
    propagations.set(propagations.get() + request.data.propagations() as u64);
    let covariance = jacobian(&evaluate, &x, &r, unknowns)
        .and_then(|jacobian| (jacobian.transpose() * jacobian).try_inverse().map(|inverse| inverse * scale));
    Ok(Fit {
        set,
        positions,
        observations,
        rms: (cost / equations as f64).sqrt(),
        iterations,
        converged,
        parameters: NAMES[..unknowns].to_vec(),
        covariance,
        propagations: propagations.get(),
    })
}

/// Levenberg–Marquardt over the first `unknowns` of `x` for at most
/// `max_iterations`, from `x` with residuals `r` and cost |r|²: the
/// iterations made and whether the cost settled (a step lowered it by less
/// than 1e-12 of it, or none of [`TRIES`] steps lowered it).
fn descend(
    evaluate: &impl Fn(&[f64; 7]) -> Result<DVector<f64>, PropagationError>,
    x: &mut [f64; 7],
    r: &mut DVector<f64>,
    cost: &mut f64,
    unknowns: usize,
    max_iterations: u32,
    cancel: &Cancel,
) -> Result<(u32, bool), FitError> {
    let mut lambda = 1e-3;
    for iteration in 1..=max_iterations {
        if cancel.is_cancelled() {
            return Err(FitError::Cancelled);
        }
        let Some(jacobian) = jacobian(evaluate, x, r, unknowns) else { return Ok((iteration, false)) };
        let jtj = jacobian.transpose() * &jacobian;
        let jtr = jacobian.transpose() * &*r;
        let mut settled = true;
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
            let mut trial = *x;
            for j in 0..unknowns {
                trial[j] += step[j];
            }
            match evaluate(&trial) {
                Ok(r_trial) if r_trial.norm_squared() < *cost => {
                    let new_cost = r_trial.norm_squared();
                    settled = (*cost - new_cost) <= 1e-12 * *cost;
                    (*x, *r, *cost) = (trial, r_trial, new_cost);
                    lambda = (lambda / 10.0).max(1e-12);
                    break;
                }
                _ => lambda *= 10.0,
            }
        }
        // Settled: a step that gained next to nothing, or no step lowers the
        // cost (a minimum, to the Jacobian's precision).
        if settled {
            return Ok((iteration, true));
        }
    }
    Ok((max_iterations, false))
}

/// The position residuals `r` of the fitted orbit: their RMS, in radial,
/// in-track and cross-track too, and the largest.
fn position_fit(fitted: &Propagator, samples: &[Sample], r: &DVector<f64>) -> PositionFit {
    let mut sampler = fitted.sampler();
    let mut residuals_km = Vec::with_capacity(samples.len());
    let mut ric = [0.0; 3];
    for (k, sample) in samples.iter().enumerate() {
        let d = Vector::new(r[3 * k], r[3 * k + 1], r[3 * k + 2]);
        if let Ok(state) = sampler.at(sample.time) {
            let d_ric = ric_frame(&state) * d;
            for (sum, c) in ric.iter_mut().zip(d_ric.iter()) {
                *sum += c * c;
            }
        }
        residuals_km.push(d);
    }
    let n = samples.len() as f64;
    PositionFit {
        rms_km: (r.norm_squared() / n).sqrt(),
        rms_ric_km: ric.map(|s| (s / n).sqrt()),
        max_residual_km: residuals_km.iter().map(|d| d.norm()).fold(0.0, f64::max),
        residuals_km,
    }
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

/// The residuals of a trial, stacked: fitted − sample positions, km, or
/// the observations' residuals over their standard deviations; an error
/// where SGP4 cannot run (a trial step to a decaying or hyperbolic orbit).
fn residuals(template: &Template, x: &[f64; 7], data: FitData<'_>) -> Result<DVector<f64>, PropagationError> {
    let e = x[1].hypot(x[2]);
    if !(x[0] > 0.0 && (0.0..1.0).contains(&e) && x[6].is_finite()) {
        return Err(PropagationError::Elements {
            model: "sgp4",
            reason: "a trial step left the elliptic orbits".into(),
        });
    }
    let propagator = Propagator::new(&elements_of(template, x), Model::Sgp4)?.without_cancel();
    match data {
        FitData::States(samples) => {
            let mut sampler = propagator.sampler();
            let mut r = DVector::zeros(3 * samples.len());
            for (k, sample) in samples.iter().enumerate() {
                let d = sampler.at(sample.time)?.position_km - sample.position_km;
                r.fixed_rows_mut::<3>(3 * k).copy_from(&d);
            }
            Ok(r)
        }
        FitData::Observations(stations) => {
            let mut r = Vec::new();
            for station in stations {
                station.residuals(&propagator, |kind, residual| r.push(station.weighted(kind, residual)))?;
            }
            Ok(DVector::from_vec(r))
        }
    }
}

/// The Jacobian of the residuals by forward differences, `None` where a
/// perturbed set cannot be propagated.
fn jacobian(
    evaluate: &impl Fn(&[f64; 7]) -> Result<DVector<f64>, PropagationError>,
    x: &[f64; 7],
    r: &DVector<f64>,
    unknowns: usize,
) -> Option<DMatrix<f64>> {
    // Steps of 1e-7 of n (rev/day), 1e-9 of the equinoctial elements, 1e-7
    // rad of L, and 1e-6 of B* (1/Earth radii): B*'s effect is small, and
    // under a deep-space orbit a smaller step is lost in the rounding of r.
    let steps = [1e-7 * x[0].abs().max(0.1), 1e-9, 1e-9, 1e-9, 1e-9, 1e-7, 1e-6];
    let mut jacobian = DMatrix::zeros(r.len(), unknowns);
    for j in 0..unknowns {
        let h = steps[j];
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

/// The prior as unknowns at `epoch`: its own elements at its epoch, else the
/// osculating elements of its SGP4 state there (its mean elements at
/// another epoch differ from the fit's by the secular rates).
fn prior_guess(prior: &ElementSet, epoch: Instant) -> Result<[f64; 7], FitError> {
    if prior.epoch == epoch {
        return Ok(equinoctial(&prior.elements));
    }
    let propagator = Propagator::new(prior, Model::Sgp4).map_err(FitError::FirstGuess)?.without_cancel();
    let state = propagator.at(epoch).map_err(FitError::FirstGuess)?;
    osculating(&state.position_km, &state.velocity_km_s, 0.0)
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
    osculating(&sample.position_km, &velocity, epoch.seconds_since(sample.time))
}

/// The osculating elements of the state r, v as unknowns, carried `dt_s`
/// seconds on by two-body motion (B* 0).
fn osculating(r: &Vector, v: &Vector, dt_s: f64) -> Result<[f64; 7], FitError> {
    let (r, v) = (*r, *v);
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
    let mean_longitude = mean_anomaly + perigee + n_rad_s * dt_s;
    let rev_day = n_rad_s * 86_400.0 / std::f64::consts::TAU;
    // The equinoctial h, k of the fit are tan(i/2) cos Ω, tan(i/2) sin Ω.
    Ok([rev_day, f, g, hh, kk, mean_longitude, 0.0])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::parse_tle;

    /// A fit whose token is cancelled stops before its first step and says
    /// so: the service cancels the token when the client leaves or the
    /// request's time runs out.
    #[test]
    fn a_cancelled_fit_stops() {
        let text = "ISS\n1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";
        let truth = parse_tle(text, true).unwrap();
        let propagator = Propagator::new(&truth, Model::Sgp4).unwrap();
        let times: Vec<Instant> =
            (0..=60).map(|k| truth.epoch.checked_add_seconds(60.0 * f64::from(k)).unwrap()).collect();
        let samples: Vec<Sample> = times
            .iter()
            .zip(propagator.states(&times).unwrap())
            .map(|(&time, s)| Sample { time, position_km: s.position_km, velocity_km_s: Some(s.velocity_km_s) })
            .collect();
        let request = FitRequest {
            data: FitData::States(&samples),
            epoch: truth.epoch,
            fit_bstar: false,
            prior: None,
            max_iterations: 30,
        };
        assert!(fit(&request, &Cancel::new()).is_ok());
        let cancel = Cancel::new();
        cancel.cancel();
        assert!(matches!(fit(&request, &cancel), Err(FitError::Cancelled)));
    }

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
            let request = FitRequest {
                data: FitData::States(&positions),
                epoch,
                fit_bstar: true,
                prior: None,
                max_iterations: 30,
            };
            let from_positions = fit(&request, &Cancel::new()).unwrap();
            assert!(
                from_positions.rms < 1e-3,
                "{}: from positions, RMS {} km",
                truth.name().unwrap(),
                from_positions.rms
            );
            let request =
                FitRequest { data: FitData::States(&samples), epoch, fit_bstar: true, prior: None, max_iterations: 30 };
            let fit = fit(&request, &Cancel::new()).unwrap();
            eprintln!(
                "{}: RMS {:.3} m in {} iterations (converged {}), n {:.8} vs {:.8}, e {:.7} vs {:.7}, B* {:e} vs {:e}",
                truth.name().unwrap(),
                fit.rms * 1e3,
                fit.iterations,
                fit.converged,
                fit.set.elements.mean_motion,
                truth.elements.mean_motion,
                fit.set.elements.eccentricity,
                truth.elements.eccentricity,
                fit.set.elements.drag_term,
                truth.elements.drag_term
            );
            assert!(fit.rms < 1e-3, "{}: RMS {} m", truth.name().unwrap(), fit.rms * 1e3);
            assert!(fit.converged);
        }
    }
}

#[cfg(test)]
mod observed {
    use super::*;
    use crate::doppler::Doppler;
    use crate::elements::parse_tle;
    use crate::frames::{Earth, Site};

    const ISS: &str = "ISS\n1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";

    /// Deterministic standard normal deviates: xorshift64* and Box–Muller.
    struct Noise(u64);

    impl Noise {
        fn uniform(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            ((self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        }

        fn normal(&mut self) -> f64 {
            (-2.0 * self.uniform().ln()).sqrt() * (std::f64::consts::TAU * self.uniform()).cos()
        }
    }

    /// Simulated azimuths, elevations, range rates and Doppler (437.8 MHz)
    /// of the ISS every 10 s above 10°, with Gaussian noise of the default
    /// standard deviations (0.01°, 1 m/s, 10 Hz), over its first three passes
    /// above 10° of the day over two stations, Porto Alegre and Cachoeira
    /// Paulista (each sees at least one). The prior is the truth with its epoch state moved
    /// 10 km along-track. The fit recovers the truth's positions over the
    /// passes: their RMS error is within 3× the one its covariance predicts
    /// (√ trace G C Gᵀ, G = ∂r/∂x), and each kind's RMS residual is the noise's.
    #[test]
    fn observations_of_three_passes_recover_the_orbit() {
        let truth = parse_tle(ISS, true).unwrap();
        let truth_propagator = Propagator::new(&truth, Model::Sgp4).unwrap();
        let sites =
            [Site::new(Earth::Wgs84, -30.0346, -51.2177, 10.0), Site::new(Earth::Wgs84, -22.6823, -44.9846, 570.0)];
        let sigma = Sigma::default();
        let nominal = 437.8e6;
        let mut noise = Noise(0x9e37_79b9_7f4a_7c15);
        let mut stations: Vec<Station> = sites
            .iter()
            .map(|&site| Station { site, observations: Vec::new(), sigma, nominal_frequency_hz: Some(nominal) })
            .collect();
        // Scan a day at 10 s; keep the samples of the first three passes.
        let (mut passes, mut in_view) = (0, [false; 2]);
        'scan: for k in 0..8_640 {
            let time = truth.epoch.checked_add_seconds(10.0 * f64::from(k)).unwrap();
            let teme = truth_propagator.at(time).unwrap();
            for (s, station) in stations.iter_mut().enumerate() {
                let (r, v) = station.site.rotation(time).teme_to_ecef(&teme.position_km, &teme.velocity_km_s);
                let look = station.site.look_angles(&r, &v);
                let visible = look.elevation_deg > 10.0;
                if in_view[s] && !visible {
                    passes += 1;
                    if passes == 3 {
                        break 'scan;
                    }
                }
                in_view[s] = visible;
                if visible {
                    let rate = look.range_rate_km_s + sigma.range_rate_km_s * noise.normal();
                    let cos_el = look.elevation_deg.to_radians().cos();
                    station.observations.push(Observation {
                        time,
                        azimuth_deg: Some(look.azimuth_deg + sigma.angle_deg * noise.normal() / cos_el),
                        elevation_deg: Some(look.elevation_deg + sigma.angle_deg * noise.normal()),
                        range_km: None,
                        range_rate_km_s: Some(rate),
                        frequency_hz: Some(
                            Doppler::new(nominal, look.range_rate_km_s).received_frequency_hz
                                + sigma.frequency_hz * noise.normal(),
                        ),
                    });
                }
            }
        }
        assert_eq!(passes, 3);
        assert!(stations.iter().all(|s| !s.observations.is_empty()), "both stations see a pass");

        // The prior: the epoch state 10 km along-track, as mean longitude.
        let mut prior = truth.clone();
        let shift_deg = (10.0 / truth.semi_major_axis_km()).to_degrees();
        prior.elements.mean_anomaly = (prior.elements.mean_anomaly + shift_deg).rem_euclid(360.0);
        let request = FitRequest {
            data: FitData::Observations(&stations),
            epoch: truth.epoch,
            fit_bstar: false,
            prior: Some(&prior),
            max_iterations: 30,
        };
        let fitted = fit(&request, &Cancel::new()).unwrap();
        assert!(fitted.converged);
        let kinds = fitted.observations.unwrap();

        // The position error over the passes against the covariance's.
        let template = template(&request);
        let x = equinoctial(&fitted.set.elements);
        let covariance = fitted.covariance.unwrap();
        let at = |x: &[f64; 7], time| {
            Propagator::new(&elements_of(&template, x), Model::Sgp4).unwrap().at(time).unwrap().position_km
        };
        let (mut error2, mut predicted2, mut count) = (0.0, 0.0, 0);
        for observation in stations.iter().flat_map(|s| &s.observations) {
            let r = at(&x, observation.time);
            error2 += (r - truth_propagator.at(observation.time).unwrap().position_km).norm_squared();
            let mut g = DMatrix::zeros(3, 6);
            let scale = [x[0].abs(), 1e-2, 1e-2, 1e-2, 1e-2, 1.0];
            for j in 0..6 {
                let h = 1e-7 * scale[j];
                let mut shifted = x;
                shifted[j] += h;
                g.set_column(j, &((at(&shifted, observation.time) - r) / h));
            }
            predicted2 += (&g * &covariance * g.transpose()).trace();
            count += 1;
        }
        let (error, predicted) = ((error2 / f64::from(count)).sqrt(), (predicted2 / f64::from(count)).sqrt());
        eprintln!(
            "{count} observations, {} iterations: position error {:.1} m RMS, predicted {:.1} m; RMS angle {:.4}°, \
             range rate {:.2} m/s, frequency {:.1} Hz",
            fitted.iterations,
            error * 1e3,
            predicted * 1e3,
            kinds.angle_deg.unwrap(),
            kinds.range_rate_km_s.unwrap() * 1e3,
            kinds.frequency_hz.unwrap()
        );
        assert!(error <= 3.0 * predicted, "error {error} km, predicted {predicted} km");
        for (rms, sigma) in [
            (kinds.angle_deg.unwrap(), sigma.angle_deg),
            (kinds.range_rate_km_s.unwrap(), sigma.range_rate_km_s),
            (kinds.frequency_hz.unwrap(), sigma.frequency_hz),
        ] {
            assert!((0.8..1.2).contains(&(rms / sigma)), "RMS {rms} for σ {sigma}");
        }
        // The truth is 10 km from the prior, and the fit far nearer it.
        assert!(error < 1.0, "{error} km");
    }
}
