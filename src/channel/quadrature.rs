//! Numerical integration and root finding for the outage distributions (docs/outage.md,
//! "Quadrature" and "Quantiles").
//!
//! - [`integrate`]: globally adaptive Gauss–Kronrod (7-point Gauss, 15-point Kronrod, the
//!   QUADPACK `qk15` rule and its error estimate `v min(1, (200 |K15 - G7| / v)^1.5)`, `v` the
//!   integrand's mean absolute deviation on the panel, floored at `50 eps int |f|`): the
//!   interval with the largest estimate is bisected until the sum of the estimates is below
//!   the absolute tolerance or [`MAX_INTERVALS`] intervals exist.
//! - [`kronrod_nodes`]: the fixed 15-point rule on an interval (the disc's radial rule).
//! - [`brent_root`]: Brent's method (bisection, secant and inverse quadratic interpolation)
//!   on a bracket with a sign change, to an absolute tolerance in `x`.

/// Abscissae of the 15-point Kronrod rule on [-1, 1] (non-negative half, descending); the odd
/// indices 1, 3, 5 and the centre 7 are the 7-point Gauss nodes.
const XGK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
/// Kronrod weights of [`XGK`].
const WGK: [f64; 8] = [
    0.022_935_322_010_529_225,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_18,
    0.140_653_259_715_525_92,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_83,
];
/// Gauss weights of the nodes `XGK[1], XGK[3], XGK[5], XGK[7]`.
const WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// Most intervals the adaptive integrator keeps (it stops refining there).
pub(crate) const MAX_INTERVALS: usize = 64;
/// Most iterations of [`brent_root`].
const BRENT_MAX_ITERATIONS: usize = 200;

/// One interval with its K15 value and error estimate.
#[derive(Debug, Clone, Copy)]
struct Panel {
    lo: f64,
    hi: f64,
    value: f64,
    error: f64,
}

fn gauss_kronrod(f: &mut impl FnMut(f64) -> f64, lo: f64, hi: f64) -> Panel {
    let centre = 0.5 * (lo + hi);
    let half = 0.5 * (hi - lo);
    let fc = f(centre);
    let mut values = [(fc, fc); 7];
    let (mut kronrod, mut gauss) = (WGK[7] * fc, WG[3] * fc);
    let mut abs_sum = WGK[7] * fc.abs();
    for (i, (&x, &w)) in XGK[..7].iter().zip(&WGK[..7]).enumerate() {
        let (f1, f2) = (f(centre - half * x), f(centre + half * x));
        values[i] = (f1, f2);
        kronrod += w * (f1 + f2);
        abs_sum += w * (f1.abs() + f2.abs());
        if i % 2 == 1 {
            gauss += WG[i / 2] * (f1 + f2);
        }
    }
    // QUADPACK's estimate: |K15 - G7| scaled by the integrand's variation on the panel.
    let mean = 0.5 * kronrod;
    let mut variation = WGK[7] * (fc - mean).abs();
    for (i, &(f1, f2)) in values.iter().enumerate() {
        variation += WGK[i] * ((f1 - mean).abs() + (f2 - mean).abs());
    }
    let (variation, abs_sum) = (variation * half, abs_sum * half);
    let mut error = ((kronrod - gauss) * half).abs();
    if variation > 0.0 && error > 0.0 {
        error = variation * (200.0 * error / variation).powf(1.5).min(1.0);
    }
    if abs_sum > f64::MIN_POSITIVE / (50.0 * f64::EPSILON) {
        error = error.max(50.0 * f64::EPSILON * abs_sum);
    }
    Panel {
        lo,
        hi,
        value: kronrod * half,
        error,
    }
}

/// Result of [`integrate`]: the value and the sum of the panels' error estimates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Integral {
    pub value: f64,
    pub error: f64,
}

/// `int f` over the consecutive intervals of `breaks` (ascending), adaptive to the absolute
/// tolerance `abs_tol` on the summed error estimate.
pub(crate) fn integrate(mut f: impl FnMut(f64) -> f64, breaks: &[f64], abs_tol: f64) -> Integral {
    let mut panels = [Panel {
        lo: 0.0,
        hi: 0.0,
        value: 0.0,
        error: 0.0,
    }; MAX_INTERVALS];
    let mut n = 0;
    for w in breaks.windows(2) {
        if w[1] > w[0] && n < MAX_INTERVALS {
            panels[n] = gauss_kronrod(&mut f, w[0], w[1]);
            n += 1;
        }
    }
    loop {
        let error: f64 = panels[..n].iter().map(|p| p.error).sum();
        if error <= abs_tol || n >= MAX_INTERVALS {
            return Integral {
                value: panels[..n].iter().map(|p| p.value).sum(),
                error,
            };
        }
        let worst = (0..n)
            .max_by(|&i, &j| panels[i].error.total_cmp(&panels[j].error))
            .expect("at least one panel while the error is positive");
        let Panel { lo, hi, .. } = panels[worst];
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            // The interval cannot be split in f64: accept its estimate.
            panels[worst].error = 0.0;
            continue;
        }
        panels[worst] = gauss_kronrod(&mut f, lo, mid);
        panels[n] = gauss_kronrod(&mut f, mid, hi);
        n += 1;
    }
}

/// The 15 nodes and weights of the Kronrod rule on `[lo, hi]` (a fixed rule of degree 22).
pub(crate) fn kronrod_nodes(lo: f64, hi: f64) -> [(f64, f64); 15] {
    let centre = 0.5 * (lo + hi);
    let half = 0.5 * (hi - lo);
    let mut out = [(centre, WGK[7] * half); 15];
    for i in 0..7 {
        out[2 * i] = (centre - half * XGK[i], WGK[i] * half);
        out[2 * i + 1] = (centre + half * XGK[i], WGK[i] * half);
    }
    out
}

/// A root of `f` in `[lo, hi]` where `f(lo) = f_lo` and `f(hi) = f_hi` have opposite signs
/// (or one is zero), to within `x_tol` (Brent's method). The root returned is the end of the
/// final bracket at which `f >= 0`, so for an increasing `f` it is at or just above the root.
pub(crate) fn brent_root(
    mut f: impl FnMut(f64) -> f64,
    lo: f64,
    hi: f64,
    f_lo: f64,
    f_hi: f64,
    x_tol: f64,
) -> f64 {
    let (mut a, mut b, mut fa, mut fb) = (lo, hi, f_lo, f_hi);
    if fa == 0.0 {
        return a;
    }
    if fb == 0.0 {
        return b;
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..BRENT_MAX_ITERATIONS {
        if (fb > 0.0) == (fc > 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * x_tol;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            break;
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q) = if a == c {
                (2.0 * m * s, 1.0 - s)
            } else {
                let q = fa / fc;
                let r = fb / fc;
                (
                    s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0)),
                    (q - 1.0) * (r - 1.0) * (s - 1.0),
                )
            };
            if p > 0.0 {
                q = -q;
            }
            p = p.abs();
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b);
    }
    // b and c bracket the root; return the end where f >= 0.
    if fb >= 0.0 || fc < 0.0 {
        b
    } else {
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kronrod_rule_is_exact_to_degree_22_and_gauss_to_13() {
        for deg in 0..=22 {
            let exact = if deg % 2 == 0 {
                2.0 / (deg as f64 + 1.0)
            } else {
                0.0
            };
            let p = gauss_kronrod(&mut |x: f64| x.powi(deg), -1.0, 1.0);
            assert!((p.value - exact).abs() < 1e-14, "K15 degree {deg}");
            if deg <= 13 {
                // G7 is exact too: only the rounding floor remains.
                assert!(p.error < 1e-13, "G7 degree {deg}: {}", p.error);
            }
        }
    }

    #[test]
    fn adaptive_integral_resolves_a_sharp_step() {
        // int_0^10 of a logistic step of width 1e-3 at 3.7: 10 - 3.7 to 1e-10.
        let r = integrate(
            |x| 1.0 / (1.0 + (-(x - 3.7) / 1e-3).exp()),
            &[0.0, 10.0],
            1e-12,
        );
        assert!((r.value - 6.3).abs() < 1e-9, "{r:?}");
    }

    #[test]
    fn brent_finds_a_root() {
        let f = |x: f64| x.powi(3) - 2.0;
        let x = brent_root(f, 0.0, 2.0, f(0.0), f(2.0), 1e-14);
        assert!((x - 2f64.cbrt()).abs() < 1e-13);
    }
}
