//! The energy harvester at D: the map `Phi` from the power into the harvester,
//! `P = (1 - zeta) C` (mW), to the harvested power (mW), and its inverse
//! (docs/model.md, "The harvester").
//!
//! - **Linear:** `Phi(P) = eta P`, the paper's model.
//! - **Logistic** (Boshkovska et al., IEEE Commun. Lett. 2015):
//!   `Phi(P) = (M / (1 + exp(-a (P - b))) - M Omega) / (1 - Omega)`, `Omega = 1 / (1 + exp(a b))`,
//!   with the saturation `M` (mW), the steepness `a` (1/mW) and the midpoint `b` (mW). The
//!   algebraically equal form `Phi(P) = M (1 - exp(-a P)) / (1 + exp(a (b - P)))` is what is
//!   computed: it has no cancellation near `P = 0`, where the letter's form subtracts two
//!   nearly equal numbers. Its inverse, for `0 <= y < M`, is
//!   `P = ln(1 + y (1 + exp(a b)) / (M - y)) / a`; no input reaches `y >= M`.
//!
//! Both maps are increasing with `Phi(0) = 0`, so the EH constraint `Phi((1 - zeta) C) >= Psi_H`
//! is exactly `(1 - zeta) C >= Phi^-1(Psi_H)`: linear in the received power whatever the
//! harvester. That is what lets every planner plan a logistic harvester as the linear one of
//! the same need ([`Harvester::planning_equivalent`]).

/// Largest `a b` the logistic may have: `exp(a b)` must stay finite.
pub const MAX_LOGISTIC_STEEPNESS_TIMES_MIDPOINT: f64 = 700.0;

/// The parameters of the logistic harvester.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Logistic {
    /// Saturation `M`: the most the harvester can ever give (mW).
    pub max_mw: f64,
    /// Steepness `a` (1/mW).
    pub steepness_per_mw: f64,
    /// Midpoint `b` of the sigmoid (mW).
    pub midpoint_mw: f64,
}

impl Logistic {
    /// `Phi(P)` (mW) for an input `P >= 0` (mW).
    pub fn output_mw(&self, input_mw: f64) -> f64 {
        let a = self.steepness_per_mw;
        -self.max_mw * (-a * input_mw).exp_m1() / (1.0 + (a * (self.midpoint_mw - input_mw)).exp())
    }

    /// The least input (mW) that yields `output_mw`: infinite for `output_mw >= M`, 0 for
    /// `output_mw <= 0`.
    pub fn input_needed_mw(&self, output_mw: f64) -> f64 {
        if output_mw <= 0.0 {
            return 0.0;
        }
        if output_mw >= self.max_mw {
            return f64::INFINITY;
        }
        let a = self.steepness_per_mw;
        let e_ab = (a * self.midpoint_mw).exp();
        (output_mw * (1.0 + e_ab) / (self.max_mw - output_mw)).ln_1p() / a
    }
}

/// The harvester's model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Harvester {
    /// `Phi(P) = eta P`.
    Linear { efficiency: f64 },
    /// The logistic of Boshkovska et al.
    Logistic(Logistic),
}

impl Harvester {
    /// `Phi(P)`: the harvested power (mW) for an input `P` (mW).
    pub fn output_mw(&self, input_mw: f64) -> f64 {
        match self {
            Harvester::Linear { efficiency } => efficiency * input_mw,
            Harvester::Logistic(l) => l.output_mw(input_mw),
        }
    }

    /// `Phi^-1(y)`: the least input (mW) that harvests `output_mw`; infinite where no input
    /// can.
    pub fn input_needed_mw(&self, output_mw: f64) -> f64 {
        match self {
            Harvester::Linear { efficiency } => output_mw / efficiency,
            Harvester::Logistic(l) => l.input_needed_mw(output_mw),
        }
    }

    /// The linear efficiency, where the harvester is linear.
    pub fn linear_efficiency(&self) -> Option<f64> {
        match self {
            Harvester::Linear { efficiency } => Some(*efficiency),
            Harvester::Logistic(_) => None,
        }
    }

    /// The linear harvester that meets a threshold `threshold_mw` exactly where this one
    /// does: the secant efficiency `Psi / Phi^-1(Psi)`. Since both are increasing and vanish
    /// at 0, `Phi(P) >= Psi` iff `(Psi / Phi^-1(Psi)) P >= Psi`, so every EH constraint and
    /// EH outage at `Psi` is the same under both. A linear harvester is its own equivalent.
    pub fn planning_equivalent(&self, threshold_mw: f64) -> Harvester {
        match self {
            Harvester::Linear { .. } => *self,
            Harvester::Logistic(l) => Harvester::Linear {
                efficiency: threshold_mw / l.input_needed_mw(threshold_mw),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The letter's values in mW: M = 24 mW, a = 150 /W, b = 14 mW.
    fn letter() -> Logistic {
        Logistic {
            max_mw: 24.0,
            steepness_per_mw: 0.15,
            midpoint_mw: 14.0,
        }
    }

    /// The letter's own form, `(M / (1 + exp(-a (P - b))) - M Omega) / (1 - Omega)`.
    fn letter_form(l: &Logistic, p: f64) -> f64 {
        let omega = 1.0 / (1.0 + (l.steepness_per_mw * l.midpoint_mw).exp());
        let sigmoid = 1.0 / (1.0 + (-l.steepness_per_mw * (p - l.midpoint_mw)).exp());
        (l.max_mw * sigmoid - l.max_mw * omega) / (1.0 - omega)
    }

    #[test]
    fn computed_form_is_the_letters_form() {
        let l = letter();
        for p in [0.5, 1.0, 5.0, 14.0, 30.0, 100.0, 500.0] {
            let (ours, theirs) = (l.output_mw(p), letter_form(&l, p));
            assert!(
                (ours - theirs).abs() <= 1e-12 * theirs,
                "P = {p}: {ours} vs {theirs}"
            );
        }
        assert_eq!(l.output_mw(0.0), 0.0);
        assert!(l.output_mw(1e4) <= l.max_mw);
    }

    #[test]
    fn inverse_undoes_the_map() {
        let l = letter();
        for p in [1e-9, 1e-4, 0.01, 0.3, 2.0, 14.0, 40.0] {
            let back = l.input_needed_mw(l.output_mw(p));
            assert!((back - p).abs() <= 1e-9 * p, "P = {p}: back {back}");
        }
        assert_eq!(l.input_needed_mw(24.0), f64::INFINITY);
        assert_eq!(l.input_needed_mw(0.0), 0.0);
    }

    #[test]
    fn small_steepness_tends_to_the_linear_model() {
        let eta = 0.7;
        for a in [1e-3_f64, 1e-6] {
            let b: f64 = 14.0;
            let omega = 1.0 / (1.0 + (a * b).exp());
            let l = Logistic {
                max_mw: eta / (a * omega),
                steepness_per_mw: a,
                midpoint_mw: b,
            };
            for p in [0.01, 0.5, 2.0] {
                let rel = (l.output_mw(p) - eta * p).abs() / (eta * p);
                assert!(rel <= 2.0 * a * p, "a = {a}, P = {p}: relative {rel}");
            }
        }
    }

    #[test]
    fn planning_equivalent_meets_the_threshold_where_the_logistic_does() {
        let h = Harvester::Logistic(letter());
        let psi = 0.01;
        let eq = h.planning_equivalent(psi);
        let need = h.input_needed_mw(psi);
        assert!((eq.output_mw(need) - psi).abs() <= 1e-15);
        for f in [0.5, 0.999, 1.001, 2.0] {
            let p = need * f;
            assert_eq!(h.output_mw(p) >= psi, eq.output_mw(p) >= psi, "factor {f}");
        }
    }
}
