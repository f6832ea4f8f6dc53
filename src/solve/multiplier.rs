//! Bisection on a budget multiplier, shared by every power allocation of the planners.
//!
//! A budget `sum_n P_n <= B` is dualised with a price `m >= 0`: each slot responds to `m` with
//! a power that does not increase with `m`, so the spend is non-increasing in `m` and the least
//! price whose responses fit the budget is found by bisection. [`least_fitting`] first takes
//! `m = 0` when that fits (the budget is slack), then grows a bracket `hi` geometrically until
//! `fits(hi)`, then halves `[0, hi]` a fixed number of times, keeping `hi` on the feasible side;
//! the result is that `hi`, so the responses it gives always fit.

/// How the bracket of a multiplier bisection is grown and refined.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bisection {
    /// The first upper end tried.
    pub start: f64,
    /// The factor by which the upper end grows while it does not fit.
    pub growth: f64,
    /// The largest number of growths before giving up.
    pub max_growths: usize,
    /// The halvings of the bracket (stopping early once it no longer shrinks).
    pub steps: usize,
}

/// The least multiplier `m >= 0`, to the bisection's accuracy, with `fits(m)`, where `fits` is
/// monotone (false below some `m*`, true above); `None` when no upper end within the growths
/// fits.
pub fn least_fitting(bisection: Bisection, mut fits: impl FnMut(f64) -> bool) -> Option<f64> {
    if fits(0.0) {
        return Some(0.0);
    }
    let mut hi = bisection.start;
    for growth in 0..=bisection.max_growths {
        if fits(hi) {
            break;
        }
        if growth == bisection.max_growths {
            return None;
        }
        hi *= bisection.growth;
    }
    let mut lo = 0.0;
    for _ in 0..bisection.steps {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if fits(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    const B: Bisection = Bisection {
        start: 1.0,
        growth: 4.0,
        max_growths: 40,
        steps: 80,
    };

    #[test]
    fn finds_the_threshold_from_above() {
        for t in [0.0, 1e-9, 0.3, 1.0, 17.5, 1e6] {
            let m = least_fitting(B, |m| m >= t).unwrap();
            assert!(m >= t && m <= t + 1e-12 * t.max(1.0), "{t} -> {m}");
        }
    }

    #[test]
    fn gives_up_when_nothing_fits() {
        assert_eq!(least_fitting(B, |_| false), None);
    }
}
