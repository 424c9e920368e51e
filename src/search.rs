//! Finding the times of events: the step at which an orbit's events are
//! sampled, and root finding and maximisation on a bracket, for functions whose
//! evaluation may fail (a propagation error ends the search). Pass and eclipse
//! searches share them.

use crate::elements::ElementSet;

/// The search step for an orbit, seconds: two degrees of mean anomaly scaled down
/// by the perigee rate factor, within [1, 300] s.
pub fn search_step_s(set: &ElementSet) -> f64 {
    let e = set.elements.eccentricity;
    let perigee_rate_factor = (1.0 + e).powi(2) / (1.0 - e * e).powf(1.5);
    (set.period_min() * 60.0 / 180.0 / perigee_rate_factor).clamp(1.0, 300.0)
}

/// The root of `f` in [a, b], where `fa` = f(a) and `fb` = f(b) lie on opposite
/// sides of zero (zero counting as positive), to within `tolerance`.
///
/// The Illinois variant of false position (Dowell & Jarratt, BIT 11:168, 1971):
/// when the same end moves twice, the other end's value is halved, which gives
/// superlinear convergence. Each point is kept `tolerance`/2 inside the bracket,
/// so the last step straddles the root, and a bisection step is taken whenever
/// two steps have not halved the bracket, so the cost is never more than about
/// three times that of bisection.
pub(crate) fn bracketed_root<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    (mut a, mut fa): (f64, f64),
    (mut b, mut fb): (f64, f64),
    tolerance: f64,
) -> Result<f64, E> {
    let mut moved_a_last = None;
    let mut widths = [f64::INFINITY; 2];
    while b - a > tolerance {
        let width = b - a;
        let c = if width > 0.5 * widths[0] {
            0.5 * (a + b)
        } else {
            let secant = a - fa * (b - a) / (fb - fa);
            // NaN (both values zero) falls back to the midpoint.
            if secant.is_nan() { 0.5 * (a + b) } else { secant.clamp(a + 0.5 * tolerance, b - 0.5 * tolerance) }
        };
        widths = [widths[1], width];
        let fc = f(c)?;
        if (fc >= 0.0) == (fa >= 0.0) {
            a = c;
            fa = fc;
            if moved_a_last == Some(true) {
                fb *= 0.5;
            }
            moved_a_last = Some(true);
        } else {
            b = c;
            fb = fc;
            if moved_a_last == Some(false) {
                fa *= 0.5;
            }
            moved_a_last = Some(false);
        }
    }
    Ok(0.5 * (a + b))
}

/// The maximum of `f` in [a, b] to within `tolerance`: (x, f(x)).
///
/// Brent's method (Algorithms for Minimization without Derivatives, 1973,
/// ch. 5; netlib `fmin`): parabolic interpolation through the three best points,
/// golden-section steps when the parabola is not trusted. The tolerance is
/// absolute: `x` is an offset from an arbitrary origin, so fmin's term relative
/// to |x| would only blur it.
pub(crate) fn brent_maximum<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    mut a: f64,
    mut b: f64,
    tolerance: f64,
) -> Result<(f64, f64), E> {
    const GOLDEN: f64 = 0.381_966_011_250_105_1; // (3 − √5) / 2
    let tol1 = tolerance / 3.0;
    let tol2 = 2.0 * tol1;
    let mut x = a + GOLDEN * (b - a);
    let (mut w, mut v) = (x, x);
    // fmin minimises: work with −f.
    let mut fx = -f(x)?;
    let (mut fw, mut fv) = (fx, fx);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    loop {
        let xm = 0.5 * (a + b);
        if (x - xm).abs() <= tol2 - 0.5 * (b - a) {
            return Ok((x, -fx));
        }
        let mut parabolic = false;
        if e.abs() > tol1 {
            let r = (x - w) * (fx - fv);
            let q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            let mut q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            let previous = e;
            e = d;
            if p.abs() < (0.5 * q * previous).abs() && p > q * (a - x) && p < q * (b - x) {
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = tol1.copysign(xm - x);
                }
                parabolic = true;
            }
        }
        if !parabolic {
            e = if x >= xm { a - x } else { b - x };
            d = GOLDEN * e;
        }
        let u = if d.abs() >= tol1 { x + d } else { x + tol1.copysign(d) };
        let fu = -f(u)?;
        if fu <= fx {
            if u >= x {
                a = x;
            } else {
                b = x;
            }
            (v, fv, w, fw, x, fx) = (w, fw, x, fx, u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv, w, fw) = (w, fw, u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::convert::Infallible;

    /// Counts the evaluations of `f`.
    fn counted<'a>(
        f: impl Fn(f64) -> f64 + 'a,
        count: &'a mut usize,
    ) -> impl FnMut(f64) -> Result<f64, Infallible> + 'a {
        move |t| {
            *count += 1;
            Ok(f(t))
        }
    }

    #[test]
    fn illinois_converges_fast_on_smooth_functions() {
        // The shape of an elevation near AOS: a slow rise through zero.
        let f = |t: f64| (t / 150.0).sin() - 0.25;
        let root = 150.0 * 0.25f64.asin();
        for (a, b) in [(0.0, 60.0), (20.0, 50.0), (37.8, 37.95)] {
            let mut count = 0;
            let t = bracketed_root(counted(f, &mut count), (a, f(a)), (b, f(b)), 1e-4).unwrap();
            assert!((t - root).abs() <= 0.5e-4, "[{a}, {b}]: {t} against {root}");
            assert!(count <= 8, "[{a}, {b}]: {count} evaluations");
        }
    }

    #[test]
    fn illinois_falls_back_to_bisection_on_a_jump() {
        // False position alone would crawl towards the jump from one side.
        let f = |t: f64| if t < 17.3 { -1e-9 } else { 1e9 };
        let mut count = 0;
        let t = bracketed_root(counted(f, &mut count), (0.0, f(0.0)), (60.0, f(60.0)), 1e-4).unwrap();
        assert!((t - 17.3).abs() <= 1e-4, "{t}");
        // Bisection would take ⌈log2(60 / 1e-4)⌉ = 20.
        assert!(count <= 60, "{count} evaluations");
    }

    #[test]
    fn brent_finds_sharp_and_flat_peaks() {
        for (name, f, peak) in [
            ("parabola", (|t: f64| -(t - 12.345).powi(2)) as fn(f64) -> f64, 12.345),
            ("zenith pass", |t: f64| 90.0 - (t - 3.21).abs().powf(1.2) * 0.5, 3.21),
            ("flat apogee", |t: f64| 60.0 - 1e-6 * (t - 21.0).powi(2), 21.0),
        ] {
            let mut count = 0;
            let (t, value) = brent_maximum(counted(f, &mut count), 0.0, 30.0, 1e-3).unwrap();
            assert_eq!(value, f(t), "{name}");
            assert!((t - peak).abs() <= 1e-3, "{name}: {t} against {peak}");
            // Golden section alone would take ⌈log(30 / 1e-3) / log 1.618⌉ = 22.
            assert!(count <= 40, "{name}: {count} evaluations");
        }
    }
}
