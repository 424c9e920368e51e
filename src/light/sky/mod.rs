//! The Sun and the Moon: geocentric apparent positions in TEME.
//!
//! [`sun`] and [`moon`] give what an almanac (or Skyfield's `.apparent()`) gives:
//! the direction in which the body is seen from the Earth's centre, corrected for
//! light time and aberration and referred to the equator and equinox of date,
//! together with the distance. The positions are in TEME, the frame of SGP4's
//! output, so they combine with [`crate::propagate`]'s state vectors directly.
//!
//! # Series
//! Meeus, *Astronomical Algorithms*, 2nd ed. (Willmann-Bell, 1998), all in TT
//! ([`Instant::tt_julian_centuries`]; TDB is taken as TT):
//! * the Sun, ch. 25 "higher accuracy": the Earth's heliocentric longitude,
//!   latitude and radius vector by VSOP87 as Meeus truncates it (Appendix III,
//!   in the submodule `earth`), turned into the geocentric Sun, reduced to the
//!   FK5 system (Eq. 32.3), then the nutation in longitude and the annual
//!   aberration −20.4898″ / R for the apparent longitude;
//! * the Moon, ch. 47: ELP-2000/82 truncated as Meeus gives it, the whole of
//!   Tables 47.A (longitude and distance, 60 terms each) and 47.B (latitude,
//!   60 terms) with the additive terms of Venus, Jupiter and the flattening
//!   (A1, A2, A3); Meeus' mean longitude L′ already contains the light time, and
//!   the apparent longitude is λ + Δψ;
//! * nutation, ch. 22: the 13 largest terms of Table 22.A (IAU 1980, down to
//!   0.0123″), which leaves under 0.1″ in Δψ and Δε, and the mean obliquity
//!   of Eq. 22.2.
//!
//! A series rather than a crate: `astro` (Meeus in Rust) was last released in
//! 2016; `vsop87` has the planets but no Moon, nutation or aberration;
//! `siderust` is AGPL, which this MIT crate cannot take in; `stem-branch` is
//! young and built around a calendar. These three chapters are short published
//! tables, typed in as data, and need no ephemeris file.
//!
//! # Frames
//! Meeus' apparent right ascension and declination are referred to the true
//! equator and the true equinox of date, and [`Body`] reports them so. TEME has
//! the same (true) equator but measures right ascension from the *mean*
//! equinox, the one of GMST. Sidereal time is the hour angle of the equinox, and
//! GAST = GMST + Δψ cos ε (the equation of the equinoxes), so the true equinox
//! lies Δψ cos ε west of the mean one. An hour angle is the same whichever
//! equinox it is counted from, GMST − α_TEME = GAST − α_true, hence
//! α_TEME = α_true − Δψ cos ε: the TEME vector is the true-of-date one turned
//! about Z by −Δψ cos ε (as Skyfield's `TEME` frame has it, `rot_z(GMST − GAST)`).
//!
//! # Accuracy
//! Against JPL DE421 through Skyfield (`tests/fixtures/sky_reference.json`,
//! 300 instants 1950–2050, `tests/api/sky.rs`), the worst errors measured are:
//! Sun direction 0.00020° (0.71″; right ascension 0.00022°, declination
//! 0.00008°), Sun distance 0.00024 %; Moon direction 0.0033° (12″; right
//! ascension 0.0036°, declination 0.0009°), Moon distance 0.012 %. Required:
//! Sun ≤ 0.01°, Moon ≤ 0.05°, distances ≤ 0.1 %.

mod earth;

use crate::frames::Vector;
use crate::time::Instant;

/// The astronomical unit, km (IAU 2012 Resolution B2).
pub const ASTRONOMICAL_UNIT_KM: f64 = 149_597_870.7;

/// The years, first and last, over which the series are checked against JPL
/// DE421 (`tests/fixtures/sky_reference.json`): the span a request with no
/// element set to bound its times may ask for.
pub const CHECKED_YEARS: std::ops::RangeInclusive<i32> = 1950..=2050;

/// A body's geocentric apparent position at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// Position in TEME (true equator, mean equinox of date), km.
    pub position_teme_km: Vector,
    /// Distance from the Earth's centre, km.
    pub distance_km: f64,
    /// Apparent right ascension, true equator and true equinox of date, degrees in [0, 360).
    pub right_ascension_deg: f64,
    /// Apparent declination, true equator of date, degrees.
    pub declination_deg: f64,
}

/// The apparent geocentric Sun at `time` (Meeus ch. 25 by VSOP87, with ch. 22's nutation).
///
/// # Example
/// ```
/// use satrack::{light::sky, time::Instant};
/// // Meeus' Example 25.b: 1992-10-13 0h TD (TD − UT was 59.184 s then),
/// // apparent α = 198.378178°, δ = −7.783871°, R = 0.99760775 AU.
/// let sun = sky::sun(Instant::parse_rfc3339("1992-10-12T23:59:00.816Z")?);
/// assert!((sun.right_ascension_deg - 198.378178).abs() < 5e-5);
/// assert!((sun.declination_deg - -7.783871).abs() < 5e-5);
/// assert!((sun.distance_km / sky::ASTRONOMICAL_UNIT_KM - 0.99760775).abs() < 1e-7);
/// # Ok::<(), satrack::time::TimeError>(())
/// ```
pub fn sun(time: Instant) -> Body {
    let t = time.tt_julian_centuries();
    let nutation = Nutation::at(t);
    let arcsec = |x: f64| (x / 3600.0).to_radians();
    // The Earth by VSOP87, turned around: the geometric Sun (Meeus ch. 25).
    let (l, b, r_au) = earth::heliocentric(t / 10.0);
    let theta = l + std::f64::consts::PI;
    let beta = -b;
    // Eq. 32.3: from VSOP87's dynamical equinox and ecliptic to FK5's.
    let lambda_fk5 = theta - (1.397 * t + 0.000_31 * t * t).to_radians();
    let theta = theta + arcsec(-0.090_33);
    let beta = beta + arcsec(0.039_16 * (lambda_fk5.cos() - lambda_fk5.sin()));
    // Apparent: nutation in longitude and the annual aberration, 20.4898″ / R
    // (which also covers the Sun's light time).
    let lambda = theta + nutation.dpsi_rad - arcsec(20.4898 / r_au);
    from_ecliptic(lambda, beta, r_au * ASTRONOMICAL_UNIT_KM, &nutation)
}

/// The apparent geocentric Moon at `time` (Meeus ch. 47 with ch. 22's nutation).
///
/// # Example
/// ```
/// use satrack::{light::sky, time::Instant};
/// // Meeus' Example 47.a: 1992-04-12 0h TD, apparent α = 134.688470°,
/// // δ = 13.768368°, Δ = 368409.7 km (TD − UT was 58.184 s then).
/// let moon = sky::moon(Instant::parse_rfc3339("1992-04-11T23:59:01.816Z")?);
/// assert!((moon.right_ascension_deg - 134.688470).abs() < 1e-4);
/// assert!((moon.declination_deg - 13.768368).abs() < 1e-4);
/// assert!((moon.distance_km - 368_409.7).abs() < 0.1);
/// # Ok::<(), satrack::time::TimeError>(())
/// ```
pub fn moon(time: Instant) -> Body {
    let t = time.tt_julian_centuries();
    let nutation = Nutation::at(t);
    // Eqs. 47.1–47.5: the Moon's mean longitude (with light time), mean
    // elongation, the Sun's and the Moon's mean anomalies, argument of latitude.
    let lp = 218.316_447_7 + t * (481_267.881_234_21 + t * (-0.001_578_6 + t * (1.0 / 538_841.0 - t / 65_194_000.0)));
    let d = 297.850_192_1 + t * (445_267.111_403_4 + t * (-0.001_881_9 + t * (1.0 / 545_868.0 - t / 113_065_000.0)));
    let m = 357.529_109_2 + t * (35_999.050_290_9 + t * (-0.000_153_6 + t / 24_490_000.0));
    let mp = 134.963_396_4 + t * (477_198.867_505_5 + t * (0.008_741_4 + t * (1.0 / 69_699.0 - t / 14_712_000.0)));
    let f = 93.272_095_0 + t * (483_202.017_523_3 + t * (-0.003_653_9 + t * (-1.0 / 3_526_000.0 + t / 863_310_000.0)));
    let a1 = 119.75 + 131.849 * t;
    let a2 = 53.09 + 479_264.290 * t;
    let a3 = 313.45 + 481_266.484 * t;
    // Eq. 47.6: terms in M carry the decreasing eccentricity of the Earth's orbit.
    let e = 1.0 - t * (0.002_516 + t * 0.000_007_4);
    let eccentricity = |m_multiple: i8| match m_multiple.unsigned_abs() {
        0 => 1.0,
        1 => e,
        _ => e * e,
    };
    let argument = |[kd, km, kmp, kf]: [i8; 4]| {
        (f64::from(kd) * d + f64::from(km) * m + f64::from(kmp) * mp + f64::from(kf) * f).to_radians()
    };
    let sin_deg = |x: f64| x.to_radians().sin();

    // Σl and Σb in 1e-6°, Σr in 1e-3 km.
    let mut sum_l = 3958.0 * sin_deg(a1) + 1962.0 * sin_deg(lp - f) + 318.0 * sin_deg(a2);
    let mut sum_r = 0.0;
    for &(multiples, l, r) in &LONGITUDE_DISTANCE {
        let (s, c) = argument(multiples).sin_cos();
        let k = eccentricity(multiples[1]);
        sum_l += f64::from(l) * k * s;
        sum_r += f64::from(r) * k * c;
    }
    let mut sum_b = -2235.0 * sin_deg(lp)
        + 382.0 * sin_deg(a3)
        + 175.0 * sin_deg(a1 - f)
        + 175.0 * sin_deg(a1 + f)
        + 127.0 * sin_deg(lp - mp)
        - 115.0 * sin_deg(lp + mp);
    for &(multiples, b) in &LATITUDE {
        sum_b += f64::from(b) * eccentricity(multiples[1]) * argument(multiples).sin();
    }

    let lambda = (lp + sum_l * 1e-6).to_radians() + nutation.dpsi_rad;
    let beta = (sum_b * 1e-6).to_radians();
    let distance_km = 385_000.56 + sum_r * 1e-3;
    from_ecliptic(lambda, beta, distance_km, &nutation)
}

/// The Moon's phase: the angle at the Moon between the Sun and the Earth,
/// degrees in [0, 180], and the illuminated fraction of its disc,
/// (1 + cos i) / 2 (Meeus ch. 48, Eqs. 48.1 and 48.3, from the geocentric
/// positions).
///
/// # Example
/// ```
/// use satrack::{light::sky, time::Instant};
/// // The full Moon of 2024-03-25 (07:00 UTC): nearly all of the disc is lit.
/// let t = Instant::parse_rfc3339("2024-03-25T07:00:00Z")?;
/// let (phase_angle_deg, fraction) = sky::moon_phase(&sky::moon(t), &sky::sun(t));
/// assert!(phase_angle_deg < 5.0 && fraction > 0.99);
/// # Ok::<(), satrack::time::TimeError>(())
/// ```
pub fn moon_phase(moon: &Body, sun: &Body) -> (f64, f64) {
    let i = (sun.position_teme_km - moon.position_teme_km).angle(&(-moon.position_teme_km));
    (i.to_degrees(), (1.0 + i.cos()) / 2.0)
}

/// The Sun's TEME position over a span of time, for many samples: exact
/// positions ([`sun`]) at nodes an hour apart, linearly interpolated between.
///
/// The Sun moves 0.041° an hour along a nearly circular path, so the chord
/// between two nodes stays close to the arc: over 14 days the direction
/// stays within 2.2e-8° of [`sun`]'s (measured; the test holds it to 1e-7°) and the
/// distance within 1e-7 of it, where the series' own error is 0.0002°.
/// An interpolated position costs two multiplications a coordinate where
/// [`sun`] sums the VSOP87 and nutation series: what lets every sample of an
/// ephemeris or a pass search have its own Sun. Outside the span, [`SunTrack::at`]
/// computes the Sun afresh.
#[derive(Debug, Clone)]
pub struct SunTrack {
    start: Instant,
    nodes: Vec<Vector>,
}

impl SunTrack {
    /// Seconds between nodes.
    pub const STEP_S: f64 = 3_600.0;

    /// A track covering `start` to `stop` (the same instant, or `stop`
    /// before `start`, gives a track of one node).
    ///
    /// # Example
    /// ```
    /// use satrack::{light::sky::{SunTrack, sun}, time::Instant};
    /// let start = Instant::parse_rfc3339("2024-03-20T00:00:00Z")?;
    /// let track = SunTrack::new(start, start.checked_add_seconds(86_400.0).unwrap());
    /// let noon = start.checked_add_seconds(43_210.0).unwrap();
    /// let exact = sun(noon).position_teme_km;
    /// assert!(track.at(noon).angle(&exact).to_degrees() < 1e-5);
    /// # Ok::<(), satrack::time::TimeError>(())
    /// ```
    pub fn new(start: Instant, stop: Instant) -> Self {
        let span = stop.seconds_since(start).max(0.0);
        let count = (span / Self::STEP_S).ceil() as usize + 1;
        let nodes = (0..count)
            .map_while(|k| start.checked_add_seconds(k as f64 * Self::STEP_S))
            .map(|time| sun(time).position_teme_km)
            .collect();
        Self { start, nodes }
    }

    /// How many exact Sun positions [`SunTrack::new`] computes for the span:
    /// a request's cost model counts them.
    pub fn node_count(start: Instant, stop: Instant) -> u64 {
        (stop.seconds_since(start).max(0.0) / Self::STEP_S).ceil() as u64 + 1
    }

    /// The Sun's geocentric TEME position at `time`, km.
    pub fn at(&self, time: Instant) -> Vector {
        let offset = time.seconds_since(self.start) / Self::STEP_S;
        let last = self.nodes.len().saturating_sub(1);
        if !(offset >= 0.0 && offset <= last as f64) {
            return sun(time).position_teme_km;
        }
        let i = (offset.floor() as usize).min(last.saturating_sub(1));
        let Some(next) = self.nodes.get(i + 1) else { return self.nodes[i] };
        let f = offset - i as f64;
        self.nodes[i] * (1.0 - f) + next * f
    }
}

/// Apparent ecliptic coordinates of date (λ including Δψ) to a [`Body`]: Meeus
/// Eqs. 13.3–13.4 with the true obliquity, then the equation of the equinoxes
/// for TEME (see the module documentation).
fn from_ecliptic(lambda_rad: f64, beta_rad: f64, distance_km: f64, nutation: &Nutation) -> Body {
    let (sin_eps, cos_eps) = nutation.true_obliquity_rad.sin_cos();
    let (sin_l, cos_l) = lambda_rad.sin_cos();
    let (sin_b, cos_b) = beta_rad.sin_cos();
    // Unit vector, true equator and equinox of date.
    let x = cos_b * cos_l;
    let y = cos_b * sin_l * cos_eps - sin_b * sin_eps;
    let z = cos_b * sin_l * sin_eps + sin_b * cos_eps;
    let right_ascension_deg = y.atan2(x).to_degrees().rem_euclid(360.0);
    let declination_deg = z.clamp(-1.0, 1.0).asin().to_degrees();
    let (sin_q, cos_q) = (nutation.dpsi_rad * cos_eps).sin_cos();
    // Turned about Z by −Δψ cos ε: right ascension from the mean equinox.
    let teme = Vector::new(x * cos_q + y * sin_q, y * cos_q - x * sin_q, z);
    Body { position_teme_km: teme * distance_km, distance_km, right_ascension_deg, declination_deg }
}

/// Nutation in longitude and the true obliquity of the ecliptic (Meeus ch. 22).
struct Nutation {
    dpsi_rad: f64,
    true_obliquity_rad: f64,
}

impl Nutation {
    fn at(t: f64) -> Self {
        // The fundamental arguments of ch. 22 (IAU 1980), degrees.
        let d = 297.850_36 + t * (445_267.111_480 + t * (-0.001_914_2 + t / 189_474.0));
        let m = 357.527_72 + t * (35_999.050_340 + t * (-0.000_160_3 - t / 300_000.0));
        let mp = 134.962_98 + t * (477_198.867_398 + t * (0.008_697_2 + t / 56_250.0));
        let f = 93.271_91 + t * (483_202.017_538 + t * (-0.003_682_5 + t / 327_270.0));
        let omega = 125.044_52 + t * (-1_934.136_261 + t * (0.002_070_8 + t / 450_000.0));
        let (mut dpsi, mut deps) = (0.0, 0.0);
        for &([kd, km, kmp, kf, ko], psi, psi_t, eps, eps_t) in &NUTATION {
            let arg = (f64::from(kd) * d
                + f64::from(km) * m
                + f64::from(kmp) * mp
                + f64::from(kf) * f
                + f64::from(ko) * omega)
                .to_radians();
            dpsi += (psi + psi_t * t) * arg.sin();
            deps += (eps + eps_t * t) * arg.cos();
        }
        // Table units are 0.0001″; Eq. 22.2 gives the mean obliquity in arcseconds.
        let arcsec = |x: f64| (x / 3600.0).to_radians();
        let mean_obliquity = 84_381.448 - t * (46.815_0 + t * (0.000_59 - t * 0.001_813));
        Self { dpsi_rad: arcsec(dpsi * 1e-4), true_obliquity_rad: arcsec(mean_obliquity + deps * 1e-4) }
    }
}

/// Meeus Table 22.A, the 13 largest terms: multiples of (D, M, M′, F, Ω), then
/// Δψ (sine) and Δε (cosine) coefficients in 0.0001″, each constant and per
/// Julian century.
const NUTATION: [([i8; 5], f64, f64, f64, f64); 13] = [
    ([0, 0, 0, 0, 1], -171_996.0, -174.2, 92_025.0, 8.9),
    ([-2, 0, 0, 2, 2], -13_187.0, -1.6, 5_736.0, -3.1),
    ([0, 0, 0, 2, 2], -2_274.0, -0.2, 977.0, -0.5),
    ([0, 0, 0, 0, 2], 2_062.0, 0.2, -895.0, 0.5),
    ([0, 1, 0, 0, 0], 1_426.0, -3.4, 54.0, -0.1),
    ([0, 0, 1, 0, 0], 712.0, 0.1, -7.0, 0.0),
    ([-2, 1, 0, 2, 2], -517.0, 1.2, 224.0, -0.6),
    ([0, 0, 0, 2, 1], -386.0, -0.4, 200.0, 0.0),
    ([0, 0, 1, 2, 2], -301.0, 0.0, 129.0, -0.1),
    ([-2, -1, 0, 2, 2], 217.0, -0.5, -95.0, 0.3),
    ([-2, 0, 1, 0, 0], -158.0, 0.0, 0.0, 0.0),
    ([-2, 0, 0, 2, 1], 129.0, 0.1, -70.0, 0.0),
    ([0, 0, -1, 2, 2], 123.0, 0.0, -53.0, 0.0),
];

/// Meeus Table 47.A: multiples of (D, M, M′, F), then the longitude (sine,
/// 1e-6°) and distance (cosine, 1e-3 km) coefficients.
#[rustfmt::skip]
const LONGITUDE_DISTANCE: [([i8; 4], i32, i32); 60] = [
    ([0, 0, 1, 0], 6_288_774, -20_905_355),
    ([2, 0, -1, 0], 1_274_027, -3_699_111),
    ([2, 0, 0, 0], 658_314, -2_955_968),
    ([0, 0, 2, 0], 213_618, -569_925),
    ([0, 1, 0, 0], -185_116, 48_888),
    ([0, 0, 0, 2], -114_332, -3_149),
    ([2, 0, -2, 0], 58_793, 246_158),
    ([2, -1, -1, 0], 57_066, -152_138),
    ([2, 0, 1, 0], 53_322, -170_733),
    ([2, -1, 0, 0], 45_758, -204_586),
    ([0, 1, -1, 0], -40_923, -129_620),
    ([1, 0, 0, 0], -34_720, 108_743),
    ([0, 1, 1, 0], -30_383, 104_755),
    ([2, 0, 0, -2], 15_327, 10_321),
    ([0, 0, 1, 2], -12_528, 0),
    ([0, 0, 1, -2], 10_980, 79_661),
    ([4, 0, -1, 0], 10_675, -34_782),
    ([0, 0, 3, 0], 10_034, -23_210),
    ([4, 0, -2, 0], 8_548, -21_636),
    ([2, 1, -1, 0], -7_888, 24_208),
    ([2, 1, 0, 0], -6_766, 30_824),
    ([1, 0, -1, 0], -5_163, -8_379),
    ([1, 1, 0, 0], 4_987, -16_675),
    ([2, -1, 1, 0], 4_036, -12_831),
    ([2, 0, 2, 0], 3_994, -10_445),
    ([4, 0, 0, 0], 3_861, -11_650),
    ([2, 0, -3, 0], 3_665, 14_403),
    ([0, 1, -2, 0], -2_689, -7_003),
    ([2, 0, -1, 2], -2_602, 0),
    ([2, -1, -2, 0], 2_390, 10_056),
    ([1, 0, 1, 0], -2_348, 6_322),
    ([2, -2, 0, 0], 2_236, -9_884),
    ([0, 1, 2, 0], -2_120, 5_751),
    ([0, 2, 0, 0], -2_069, 0),
    ([2, -2, -1, 0], 2_048, -4_950),
    ([2, 0, 1, -2], -1_773, 4_130),
    ([2, 0, 0, 2], -1_595, 0),
    ([4, -1, -1, 0], 1_215, -3_958),
    ([0, 0, 2, 2], -1_110, 0),
    ([3, 0, -1, 0], -892, 3_258),
    ([2, 1, 1, 0], -810, 2_616),
    ([4, -1, -2, 0], 759, -1_897),
    ([0, 2, -1, 0], -713, -2_117),
    ([2, 2, -1, 0], -700, 2_354),
    ([2, 1, -2, 0], 691, 0),
    ([2, -1, 0, -2], 596, 0),
    ([4, 0, 1, 0], 549, -1_423),
    ([0, 0, 4, 0], 537, -1_117),
    ([4, -1, 0, 0], 520, -1_571),
    ([1, 0, -2, 0], -487, -1_739),
    ([2, 1, 0, -2], -399, 0),
    ([0, 0, 2, -2], -381, -4_421),
    ([1, 1, 1, 0], 351, 0),
    ([3, 0, -2, 0], -340, 0),
    ([4, 0, -3, 0], 330, 0),
    ([2, -1, 2, 0], 327, 0),
    ([0, 2, 1, 0], -323, 1_165),
    ([1, 1, -1, 0], 299, 0),
    ([2, 0, 3, 0], 294, 0),
    ([2, 0, -1, -2], 0, 8_752),
];

/// Meeus Table 47.B: multiples of (D, M, M′, F), then the latitude (sine, 1e-6°)
/// coefficient.
#[rustfmt::skip]
const LATITUDE: [([i8; 4], i32); 60] = [
    ([0, 0, 0, 1], 5_128_122),
    ([0, 0, 1, 1], 280_602),
    ([0, 0, 1, -1], 277_693),
    ([2, 0, 0, -1], 173_237),
    ([2, 0, -1, 1], 55_413),
    ([2, 0, -1, -1], 46_271),
    ([2, 0, 0, 1], 32_573),
    ([0, 0, 2, 1], 17_198),
    ([2, 0, 1, -1], 9_266),
    ([0, 0, 2, -1], 8_822),
    ([2, -1, 0, -1], 8_216),
    ([2, 0, -2, -1], 4_324),
    ([2, 0, 1, 1], 4_200),
    ([2, 1, 0, -1], -3_359),
    ([2, -1, -1, 1], 2_463),
    ([2, -1, 0, 1], 2_211),
    ([2, -1, -1, -1], 2_065),
    ([0, 1, -1, -1], -1_870),
    ([4, 0, -1, -1], 1_828),
    ([0, 1, 0, 1], -1_794),
    ([0, 0, 0, 3], -1_749),
    ([0, 1, -1, 1], -1_565),
    ([1, 0, 0, 1], -1_491),
    ([0, 1, 1, 1], -1_475),
    ([0, 1, 1, -1], -1_410),
    ([0, 1, 0, -1], -1_344),
    ([1, 0, 0, -1], -1_335),
    ([0, 0, 3, 1], 1_107),
    ([4, 0, 0, -1], 1_021),
    ([4, 0, -1, 1], 833),
    ([0, 0, 1, -3], 777),
    ([4, 0, -2, 1], 671),
    ([2, 0, 0, -3], 607),
    ([2, 0, 2, -1], 596),
    ([2, -1, 1, -1], 491),
    ([2, 0, -2, 1], -451),
    ([0, 0, 3, -1], 439),
    ([2, 0, 2, 1], 422),
    ([2, 0, -3, -1], 421),
    ([2, 1, -1, 1], -366),
    ([2, 1, 0, 1], -351),
    ([4, 0, 0, 1], 331),
    ([2, -1, 1, 1], 315),
    ([2, -2, 0, -1], 302),
    ([0, 0, 1, 3], -283),
    ([2, 1, 1, -1], -229),
    ([1, 1, 0, -1], 223),
    ([1, 1, 0, 1], 223),
    ([0, 1, -2, -1], -220),
    ([2, 1, -1, -1], -220),
    ([1, 0, 1, 1], -185),
    ([2, -1, -2, -1], 181),
    ([0, 1, 2, 1], -177),
    ([4, 0, -2, -1], 176),
    ([4, -1, -1, -1], 166),
    ([1, 0, 1, -1], -164),
    ([4, 0, 1, -1], 132),
    ([1, 0, -1, -1], -119),
    ([4, -1, 0, -1], 115),
    ([2, -2, 0, 1], 107),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_track_stays_on_the_series_between_and_beyond_its_nodes() {
        let start = Instant::parse_rfc3339("2023-07-04T05:17:00Z").unwrap();
        let stop = start.checked_add_seconds(14.0 * 86_400.0).unwrap();
        let track = SunTrack::new(start, stop);
        assert_eq!(track.nodes.len() as u64, SunTrack::node_count(start, stop));
        let mut checked = 0;
        // Every 7 minutes 13 s, so that the samples fall all over the hours,
        // and a day past each end (computed afresh).
        for k in -200..3_000 {
            let time = start.checked_add_seconds(f64::from(k) * 433.0).unwrap();
            let (ours, exact) = (track.at(time), sun(time).position_teme_km);
            // The angle from the cross product: acos loses digits this small.
            let angle_deg = ours.cross(&exact).norm().atan2(ours.dot(&exact)).to_degrees();
            assert!(angle_deg < 1e-7, "{time}: {angle_deg}°");
            assert!((ours.norm() / exact.norm() - 1.0).abs() < 1e-7, "{time}");
            checked += 1;
        }
        assert_eq!(checked, 3_200);
        let single = SunTrack::new(start, start);
        assert_eq!(single.at(start), sun(start).position_teme_km);
    }
}
