//! The Marcum Q-function of order 1 and the Rician power law built on it (docs/outage.md,
//! "Marcum Q").
//!
//! `Q_1(a, b) = P(X > b^2)` for `X` noncentral chi-square with 2 degrees of freedom and
//! noncentrality `a^2`; `P_1(a, b) = 1 - Q_1(a, b)`. Both come from the Neumann series
//!
//! ```text
//! Q_1(a, b) = e^{-(a-b)^2/2} sum_{k>=0} (a/b)^k  Ĩ_k(ab)
//! P_1(a, b) = e^{-(a-b)^2/2} sum_{k>=1} (b/a)^k  Ĩ_k(ab)
//! ```
//!
//! with the scaled modified Bessel functions `Ĩ_k(z) = e^{-z} I_k(z)`. Both series hold for all
//! `a, b > 0` (their sum is the generating function `sum_k t^k I_k(z) = e^{z (t + 1/t)/2}`) and
//! have positive terms, so whichever of `Q_1`, `P_1` is the smaller is summed directly, never
//! obtained by cancellation: the result has full relative accuracy in both tails. The `Ĩ_k`
//! come from Miller's backward recurrence `I_{k-1} = (2k/z) I_k + I_{k+1}`, started at
//! `miller_start` (where `I_k / I_0 < 1e-17`) and normalised by `Ĩ_0 + 2 sum_{k>=1} Ĩ_k = 1`;
//! the weighted sums are accumulated in the same backward pass (Horner's rule), so one call
//! costs `25 + 9 sqrt(ab)` multiply-adds, one `exp` and no allocation.
//!
//! The Rician power `G = |g|^2` of unit mean and factor `K` has
//! `P(G <= u) = P_1(sqrt(2K), sqrt(2(K+1)u))` and density
//! `(K+1) e^{-(a-b)^2/2} Ĩ_0(ab)` at the same `a`, `b` (the series' `Ĩ_0` is reused).

/// Terms of Miller's recurrence beyond `MILLER_SQRT_TERMS * sqrt(z)`.
const MILLER_BASE_TERMS: f64 = 25.0;
/// `I_k(z) / I_0(z)` is about `exp(-k^2 / 2z)` for large `z`: `9 sqrt(z)` terms reach `e^-40`.
const MILLER_SQRT_TERMS: f64 = 9.0;
/// Rescale the backward recurrence when a value exceeds this (it grows towards `k = 0`).
const RESCALE_ABOVE: f64 = 1e250;
const RESCALE_BY: f64 = 1e-250;
/// Below this `ab` one of `a`, `b` is below `1e-100`: leading-order forms are exact in f64.
const TINY_PRODUCT: f64 = 1e-200;
/// For `b > a` and `b` below this, `P_1` may be small: sum its series directly (ratio `b/a`).
const SMALL_B: f64 = 1.5;
/// `Q_1(a, b) <= exp(-(b-a)^2/2)` for `b >= a`: `b - a = sqrt(2 * 40)` bounds the tail by
/// `e^-40 = 4e-18` (the truncation of integrals over a Rician power, [`RicianPower::upper_limit`]).
const TAIL_EXPONENT: f64 = 40.0;

/// `Q_1(a, b)`, `P_1(a, b) = 1 - Q_1(a, b)` (each to full relative accuracy) and the scaled
/// Bessel function `e^{-ab} I_0(ab)` of the same call.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Marcum {
    pub q: f64,
    pub p: f64,
    pub(crate) scaled_i0: f64,
}

/// Start index of Miller's backward recurrence for argument `z`.
pub(crate) fn miller_start(z: f64) -> usize {
    (MILLER_BASE_TERMS + MILLER_SQRT_TERMS * z.sqrt()).ceil() as usize
}

/// Backward recurrence for `Ĩ_k(z)`, `z > 0`: returns `(sum_{k>=1} r^{k-1} Ĩ_k(z), Ĩ_0(z))`.
fn bessel_series(z: f64, r: f64) -> (f64, f64) {
    let (tail, i0, _) = bessel_series_with_ratio(z, r);
    (tail, i0)
}

/// [`bessel_series`] and the ratio `I_1(z) / I_0(z)` of the same pass.
fn bessel_series_with_ratio(z: f64, r: f64) -> (f64, f64, f64) {
    let n = miller_start(z);
    let two_over_z = 2.0 / z;
    let (mut j_next, mut j) = (0.0f64, 1.0f64); // J_{k+1}, J_k (proportional to I_{k+1}, I_k)
    let (mut horner, mut norm) = (0.0f64, 0.0f64);
    for k in (1..=n).rev() {
        horner = j + r * horner;
        norm += 2.0 * j;
        let j_prev = k as f64 * two_over_z * j + j_next;
        j_next = j;
        j = j_prev;
        if j > RESCALE_ABOVE {
            j *= RESCALE_BY;
            j_next *= RESCALE_BY;
            horner *= RESCALE_BY;
            norm *= RESCALE_BY;
        }
    }
    norm += j;
    (horner / norm, j / norm, j_next / j)
}

/// Nodes of the `ln Ĩ_0` table per unit of `z`.
const SCALED_I0_NODES_PER_UNIT: f64 = 256.0;
/// The table covers `[0, SCALED_I0_TABLE_TOP)`; above it the asymptotic series has converged
/// to below `1e-17` within [`ASYMPTOTIC_MAX_TERMS`] terms (its error is about `e^{-2z}`).
const SCALED_I0_TABLE_TOP: f64 = 32.0;
/// Most terms of the asymptotic series of `Ĩ_0` (at `z = 32` it needs about 20).
const ASYMPTOTIC_MAX_TERMS: usize = 40;
/// Relative size of the last term kept of the asymptotic series.
const ASYMPTOTIC_TERM_TOLERANCE: f64 = 1e-18;

/// `ln Ĩ_0(z)` and its derivative `I_1(z) / I_0(z) - 1` at the nodes `z_i = i / 256` of
/// `[0, 32]`, from the backward recurrence (exact to rounding).
struct ScaledI0Table {
    ln: Vec<f64>,
    slope: Vec<f64>,
}

fn scaled_i0_table() -> &'static ScaledI0Table {
    static TABLE: std::sync::OnceLock<ScaledI0Table> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let nodes = (SCALED_I0_TABLE_TOP * SCALED_I0_NODES_PER_UNIT) as usize + 2;
        let (mut ln, mut slope) = (Vec::with_capacity(nodes), Vec::with_capacity(nodes));
        ln.push(0.0);
        slope.push(-1.0);
        for i in 1..nodes {
            let z = i as f64 / SCALED_I0_NODES_PER_UNIT;
            let (_, i0, ratio) = bessel_series_with_ratio(z, 0.0);
            ln.push(i0.ln());
            slope.push(ratio - 1.0);
        }
        ScaledI0Table { ln, slope }
    })
}

/// `ln Ĩ_0(z) = ln(e^{-z} I_0(z))` for `z >= 0`, fast, to an absolute `3e-13` (a relative
/// `3e-13` on `Ĩ_0`): below `z = 32` by cubic Hermite interpolation of `ln Ĩ_0` between the table's nodes (its error is at most
/// `h^4 max|f''''| / 384` with `h = 1/256` and `|f''''| <= 3/8`), above it by the asymptotic
/// series `(2 pi z)^{-1/2} sum_k c_k z^{-k}`, `c_0 = 1`, `c_k = c_{k-1} (2k-1)^2 / (8k)`.
/// What the densities in the outage integrals use ([`RicianPower::pdf`], in logarithm);
/// [`marcum_q1`]'s own `Ĩ_0` is exact.
pub(crate) fn ln_scaled_i0(z: f64) -> f64 {
    if z < SCALED_I0_TABLE_TOP {
        let t = scaled_i0_table();
        let x = z * SCALED_I0_NODES_PER_UNIT;
        let i = x as usize;
        let u = x - i as f64;
        let h = 1.0 / SCALED_I0_NODES_PER_UNIT;
        let (f0, f1) = (t.ln[i], t.ln[i + 1]);
        let (d0, d1) = (t.slope[i] * h, t.slope[i + 1] * h);
        // Hermite basis in u in [0, 1).
        let u2 = u * u;
        let u3 = u2 * u;
        let h00 = 2.0 * u3 - 3.0 * u2 + 1.0;
        let h10 = u3 - 2.0 * u2 + u;
        let h01 = 3.0 * u2 - 2.0 * u3;
        let h11 = u3 - u2;
        h00 * f0 + h10 * d0 + h01 * f1 + h11 * d1
    } else {
        let inv = 1.0 / z;
        let (mut term, mut sum) = (1.0f64, 1.0f64);
        for k in 1..=ASYMPTOTIC_MAX_TERMS {
            let odd = (2 * k - 1) as f64;
            term *= odd * odd / (8.0 * k as f64) * inv;
            sum += term;
            if term < ASYMPTOTIC_TERM_TOLERANCE * sum {
                break;
            }
        }
        sum.ln() - 0.5 * (2.0 * std::f64::consts::PI * z).ln()
    }
}

/// The Marcum Q-function `Q_1(a, b)` and its complement, for `a, b >= 0`.
pub fn marcum_q1(a: f64, b: f64) -> Marcum {
    if b == 0.0 {
        return Marcum {
            q: 1.0,
            p: 0.0,
            scaled_i0: 1.0,
        };
    }
    let z = a * b;
    if a == 0.0 || z < TINY_PRODUCT {
        // a = 0 is Rayleigh; otherwise the smaller argument is below 1e-100 and the leading
        // order is exact in f64.
        let half_b2 = 0.5 * b * b;
        let (q, p) = if b > a {
            ((-half_b2).exp(), -(-half_b2).exp_m1())
        } else {
            let p = (-0.5 * a * a).exp() * -(-half_b2).exp_m1();
            (1.0 - p, p)
        };
        return Marcum {
            q,
            p,
            scaled_i0: 1.0,
        };
    }
    let prefactor = (-0.5 * (a - b) * (a - b)).exp();
    let (q, p, scaled_i0) = if b > a && b >= SMALL_B {
        let r = a / b;
        let (tail, i0) = bessel_series(z, r);
        let q = prefactor * (i0 + r * tail);
        (q, 1.0 - q, i0)
    } else {
        let r = b / a;
        let (tail, i0) = bessel_series(z, r);
        let p = prefactor * r * tail;
        (1.0 - p, p, i0)
    };
    Marcum {
        q: q.clamp(0.0, 1.0),
        p: p.clamp(0.0, 1.0),
        scaled_i0,
    }
}

/// The small-scale power `|g|^2` of a Rician link with factor `K` (linear), unit mean.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RicianPower {
    /// Factor K (linear).
    pub k: f64,
    /// `sqrt(2K)`: the first Marcum argument.
    a: f64,
    /// `2(K+1)`: the second Marcum argument is `sqrt(2(K+1)u)`.
    two_k_plus_1: f64,
}

/// CDF, survival function and density of a distribution at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointLaw {
    /// `P(X <= x)`.
    pub cdf: f64,
    /// `P(X > x)`.
    pub ccdf: f64,
    /// Density at `x`.
    pub pdf: f64,
}

impl RicianPower {
    pub fn new(k: f64) -> RicianPower {
        RicianPower {
            k,
            a: (2.0 * k).sqrt(),
            two_k_plus_1: 2.0 * (k + 1.0),
        }
    }

    /// `P(|g|^2 <= u)`, `P(|g|^2 > u)` and the density at `u >= 0`, from one Marcum call.
    pub fn at(&self, u: f64) -> PointLaw {
        if u <= 0.0 {
            return PointLaw {
                cdf: 0.0,
                ccdf: 1.0,
                pdf: if u == 0.0 {
                    0.5 * self.two_k_plus_1 * (-self.k).exp()
                } else {
                    0.0
                },
            };
        }
        let b = (self.two_k_plus_1 * u).sqrt();
        let m = marcum_q1(self.a, b);
        PointLaw {
            cdf: m.p,
            ccdf: m.q,
            pdf: 0.5 * self.two_k_plus_1 * (-0.5 * (self.a - b) * (self.a - b)).exp() * m.scaled_i0,
        }
    }

    /// The density at `u >= 0` alone, `(K+1) e^{-(a-b)^2/2} Ĩ_0(ab)` with the fast
    /// `ln_scaled_i0` (relative error below `1e-12`): what the outage integrals' integrands use,
    /// about ten times cheaper than [`RicianPower::at`], whose Marcum call they do not need.
    pub fn pdf(&self, u: f64) -> f64 {
        if u <= 0.0 {
            return self.at(u).pdf;
        }
        let b = (self.two_k_plus_1 * u).sqrt();
        let exponent = -0.5 * (self.a - b) * (self.a - b) + ln_scaled_i0(self.a * b);
        0.5 * self.two_k_plus_1 * exponent.exp()
    }

    /// A power above which the probability is below `e^-40` (`4e-18`), from the bound
    /// `Q_1(a, b) <= exp(-(b-a)^2/2)`, `b >= a`.
    pub fn upper_limit(&self) -> f64 {
        let b = self.a + (2.0 * TAIL_EXPONENT).sqrt();
        b * b / self.two_k_plus_1
    }

    /// Laplace transform `E[exp(-s |g|^2)] = (K+1)/(K+1+s) exp(-K s/(K+1+s))`, `s >= 0`.
    pub(crate) fn laplace(&self, s: f64) -> f64 {
        let k1 = 0.5 * self.two_k_plus_1;
        k1 / (k1 + s) * (-self.k * s / (k1 + s)).exp()
    }

    /// Standard deviation of the power, `sqrt(2K+1)/(K+1)`.
    pub(crate) fn std_dev(&self) -> f64 {
        (2.0 * self.k + 1.0).sqrt() / (0.5 * self.two_k_plus_1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_arguments_give_the_closed_form() {
        // Q_1(a, a) = (1 + e^{-a^2} I_0(a^2)) / 2; the series' own Ĩ_0 at z = a^2.
        for a in [0.3f64, 1.0, 4.0, 30.0] {
            let m = marcum_q1(a, a);
            assert!((m.q - 0.5 * (1.0 + m.scaled_i0)).abs() < 1e-14, "a = {a}");
        }
    }

    #[test]
    fn fast_scaled_i0_is_the_recurrences_to_a_relative_3e_13() {
        let mut worst: f64 = 0.0;
        // Nodes, midpoints and irrational points of the table, and the asymptotic range.
        let mut zs: Vec<f64> = (1..40_000)
            .map(|i| i as f64 * 0.000_817 * std::f64::consts::E)
            .collect();
        zs.extend([1e-9, 1e-4, 0.5, 31.999, 32.0, 32.001, 40.0, 100.0, 1e3, 1e5]);
        for z in zs {
            let (_, exact, _) = bessel_series_with_ratio(z, 0.0);
            let fast = ln_scaled_i0(z).exp();
            let rel = (fast - exact).abs() / exact;
            worst = worst.max(rel);
            assert!(
                rel <= 3e-13,
                "z = {z}: {fast} vs {exact} (relative {rel:e})"
            );
        }
        println!("worst relative error {worst:e}");
        assert!(worst > 0.0, "the fast form is not the recurrence itself");
    }

    #[test]
    fn fast_density_is_the_marcum_calls() {
        for k in [0.5, 10.0, 100.0] {
            let r = RicianPower::new(k);
            for i in 0..2000 {
                let u = i as f64 * r.upper_limit() / 2000.0;
                let (fast, exact) = (r.pdf(u), r.at(u).pdf);
                assert!(
                    (fast - exact).abs() <= 1e-12 * exact.max(1e-300),
                    "K = {k}, u = {u}: {fast} vs {exact}"
                );
            }
        }
    }

    #[test]
    fn complement_sums_to_one() {
        for (a, b) in [(1.0, 0.2), (2.0, 3.0), (10.0, 9.0), (0.1, 0.5), (5.0, 20.0)] {
            let m = marcum_q1(a, b);
            assert!((m.p + m.q - 1.0).abs() < 1e-14, "({a}, {b})");
        }
    }
}
