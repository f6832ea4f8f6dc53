//! Outage targets as ceilings (docs/outage.md, "Targets are ceilings"): the one-dimensional
//! search both outage planners run per slot over an outage level `p in (0, cap]`.
//!
//! A code or margin set at the quantile of level `p` trades rate for outage: a smaller `p`
//! sends less and fails less. The planners want the largest expected delivered rate with the
//! outage at or under its target, not on it, so per slot they maximise `value(p)` over
//! `(0, cap]`:
//! 1. `p = cap` (the end, where the caller can tell from the cap's evaluation that the value
//!    still rises there), then halving while the value grows (at most [`LADDER_STEPS`]
//!    halvings);
//! 2. where it peaked below `cap`, golden-section search in `ln p` between the best level's two
//!    neighbours on the ladder ([`REFINE_STEPS`] steps).
//!
//! The value is unimodal in `ln p` for the laws here (the rate term falls and the success term
//! rises, each monotone). At tight targets it falls at the first halving, and the level is the
//! cap itself for one extra evaluation; a loose target stops where failing more would deliver
//! less. A value of 0 at the cap ends the search: a smaller level only sends less.

/// The ladder's factor between levels.
const LADDER_FACTOR: f64 = 0.5;
/// Halvings of the level at most (`cap / 2^12`, far below any target used).
const LADDER_STEPS: usize = 12;
/// Golden-section steps in `ln p` between a peak's neighbours on the ladder.
const REFINE_STEPS: usize = 8;
/// The golden ratio's conjugate, `(sqrt 5 - 1) / 2`.
const GOLDEN: f64 = 0.618_033_988_749_894_9;

/// What the search found: the evaluation at the best level and at the cap.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LevelChoice<T> {
    pub(crate) best: T,
    pub(crate) at_cap: T,
}

impl<T: Copy> LevelChoice<T> {
    /// A choice of one: the cap's.
    pub(crate) fn single(t: T) -> LevelChoice<T> {
        LevelChoice { best: t, at_cap: t }
    }
}

/// Maximise `value(at(p))` over `p in (0, cap]` (module docs); `at` evaluates a level, and
/// `rising_at_cap` may tell from the cap's evaluation that the value still rises there (its
/// derivative in `p` is positive), which ends the search at the cap.
pub(crate) fn best_level<T: Copy>(
    cap: f64,
    at: impl Fn(f64) -> T,
    value: impl Fn(&T) -> f64,
    rising_at_cap: impl Fn(&T) -> bool,
) -> LevelChoice<T> {
    let at_ln = |ln_p: f64| at(ln_p.exp());
    let top = cap.ln();
    let first = at(cap);
    if value(&first) <= 0.0 || rising_at_cap(&first) {
        return LevelChoice::single(first);
    }
    let step = LADDER_FACTOR.ln();
    // (ln p, evaluation) of the best level so far; the ladder levels around it.
    let mut best = (top, first);
    let (mut above, mut below) = (None, None);
    for k in 1..=LADDER_STEPS {
        let ln_p = top + step * k as f64;
        let e = at_ln(ln_p);
        if value(&e) > value(&best.1) {
            above = Some(best.0);
            best = (ln_p, e);
        } else {
            below = Some(ln_p);
            break;
        }
    }
    let best = match (above, below) {
        (Some(hi), Some(lo)) => golden(&at_ln, &value, (lo, hi), best.1),
        _ => best.1,
    };
    LevelChoice {
        best,
        at_cap: first,
    }
}

/// Golden-section search for the largest value on `[lo, hi]` (in `ln p`), keeping `best` (a
/// point inside) unless a better one is found.
fn golden<T: Copy>(
    at: &impl Fn(f64) -> T,
    value: &impl Fn(&T) -> f64,
    (mut lo, mut hi): (f64, f64),
    mut best: T,
) -> T {
    let mut x1 = hi - GOLDEN * (hi - lo);
    let mut x2 = lo + GOLDEN * (hi - lo);
    let (mut f1, mut f2) = (at(x1), at(x2));
    for _ in 0..REFINE_STEPS {
        if value(&f1) >= value(&f2) {
            (hi, x2, f2) = (x2, x1, f1);
            x1 = hi - GOLDEN * (hi - lo);
            f1 = at(x1);
        } else {
            (lo, x1, f1) = (x1, x2, f2);
            x2 = lo + GOLDEN * (hi - lo);
            f2 = at(x2);
        }
        for f in [f1, f2] {
            if value(&f) > value(&best) {
                best = f;
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `p (1 - p)^k`-like values peak inside; the search finds the peak of a smooth unimodal
    /// function of `ln p` to well under the ladder's spacing.
    #[test]
    fn finds_an_interior_peak_and_keeps_the_cap_when_the_value_falls() {
        // Peak at p = 0.1: value = exp(-(ln p - ln 0.1)^2), positive as a rate is.
        let f = |p: f64| (-(p.ln() - 0.1f64.ln()).powi(2)).exp();
        let never = |_: &(f64, f64)| false;
        let c = best_level(0.9, |p| (p, f(p)), |t| t.1, never);
        assert!((c.best.0 / 0.1 - 1.0).abs() < 0.02, "{}", c.best.0);
        assert_eq!(c.at_cap.0, 0.9);
        // Falling below the cap: the cap itself.
        let c = best_level(0.05, |p| (p, f(p)), |t| t.1, never);
        assert_eq!(c.best.0, 0.05);
        // A value of 0 at the cap ends the search.
        let c = best_level(0.5, |p| (p, 0.0), |t| t.1, never);
        assert_eq!(c.best.0, 0.5);
        // Rising at the cap: the cap, whatever the ladder would find.
        let c = best_level(0.9, |p| (p, f(p)), |t| t.1, |_| true);
        assert_eq!(c.best.0, 0.9);
    }
}
