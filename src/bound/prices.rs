//! Choosing the budget prices `(lambda_S, lambda_J)` at which the dual is evaluated
//! (docs/bound.md, "Minimising the dual").
//!
//! Every evaluation of the dual at any price is a valid bound, so the choice of prices affects
//! only how tight the bound is, never whether it holds. The prices come from a *lower model*
//! of the dual: every point a branch and bound meets in slot n (a feasible point with its
//! secrecy rate and powers) gives `phi_n(lambda) >= secrecy - lambda . P` for every `lambda`,
//! so
//!
//! ```text
//! g_lo(lambda) = lambda . P_bar + (1/N) sum_n max_{x in archive_n} (secrecy_x - lambda . P_x)
//! ```
//!
//! is a convex piecewise-linear function below `g` (up to the geometry's slack). Its minimiser
//! over a box `[0, cap]^2` (nested golden sections: convex in each coordinate, and the
//! minimum over `lambda_S` is convex in `lambda_J`) is the next price. Coarse evaluations refine
//! the model until the price settles; one fine evaluation at the final price gives the bound.

use super::dual::{DualValue, SchemeProblem};
use super::inner::{InnerOptions, Prices, SlotPoint};

/// Golden-section iterations per coordinate (the bracket shrinks by `0.618^GOLDEN_STEPS`).
const GOLDEN_STEPS: usize = 40;
/// Initial upper end of each price's bracket (bits/s/Hz per mW); doubled while the minimiser
/// sits at it.
const INITIAL_PRICE_CAP: f64 = 16.0;
/// Largest price cap tried.
const MAX_PRICE_CAP: f64 = 1.0e6;

/// How the prices are searched and the dual evaluated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchOptions {
    /// The inner tolerance of the evaluations that refine the lower model.
    pub coarse: InnerOptions,
    /// The inner tolerance of the final evaluation.
    pub fine: InnerOptions,
    /// At most this many coarse evaluations.
    pub max_coarse: usize,
    /// Stop refining when the price moves by less than this (relative to `1 + |lambda|`).
    pub price_tolerance: f64,
    /// A second pass over the final evaluation's capped inner problems, where they cost the
    /// bound too much (`None`: no second pass).
    pub refine: Option<Refinement>,
}

/// The second pass of the final evaluation: the budget spent where the gap is. When the inner
/// problems that stopped at the cell cap make up more than `cost_share_above` of the bound
/// (their bound's excess over their best point, [`SchemeProblem::capped_cost`]), each of them
/// is solved again with `max_cells` cells, from its best point, and keeps the lower of its two
/// bounds (both are valid).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Refinement {
    pub cost_share_above: f64,
    pub max_cells: usize,
}

/// The result of the search: the evaluation with the lowest bound, how many were made, and
/// how many inner problems the second pass solved again (0 when it did not run).
#[derive(Debug, Clone, PartialEq)]
pub struct SearchResult {
    pub best: DualValue,
    pub evaluations: usize,
    pub refined: usize,
}

/// The lower model of the dual: per group, the points met so far, reduced to those that no
/// other point dominates (higher secrecy at no more power).
struct LowerModel<'p> {
    problem: &'p SchemeProblem,
    points: Vec<Vec<SlotPoint>>,
}

impl<'p> LowerModel<'p> {
    fn new(problem: &'p SchemeProblem) -> Self {
        LowerModel {
            problem,
            points: vec![Vec::new(); problem.groups.len()],
        }
    }

    /// Add an evaluation's archives.
    fn add(&mut self, value: &DualValue) {
        for (points, inner) in self.points.iter_mut().zip(&value.inner) {
            points.extend_from_slice(&inner.archive);
            *points = undominated(std::mem::take(points));
        }
    }

    /// `g_lo(lambda)`.
    fn value(&self, prices: Prices) -> f64 {
        let p = self.problem;
        let mut sum = 0.0;
        for ((_, members), points) in p.groups.iter().zip(&self.points) {
            let best = points
                .iter()
                .map(|x| x.value(prices))
                .fold(f64::NEG_INFINITY, f64::max);
            sum += members.len() as f64 * best;
        }
        prices.source * p.average_s_mw + prices.jammer * p.average_j_mw + sum / p.slots as f64
    }

    /// The minimiser of `g_lo` over `[0, cap]` per price (the jammer's only with a jammer).
    fn minimiser(&self) -> Prices {
        let with_jammer = self.problem.scheme.has_jammer();
        let mut cap = INITIAL_PRICE_CAP;
        loop {
            let best_source = |jammer: f64| {
                let source = golden(0.0, cap, |s| self.value(Prices { source: s, jammer }));
                (source, self.value(Prices { source, jammer }))
            };
            let jammer = if with_jammer {
                golden(0.0, cap, |j| best_source(j).1)
            } else {
                0.0
            };
            let source = best_source(jammer).0;
            let at_cap = source > 0.99 * cap || jammer > 0.99 * cap;
            if !at_cap || cap >= MAX_PRICE_CAP {
                return Prices { source, jammer };
            }
            cap *= 4.0;
        }
    }
}

/// The points of `points` that no other dominates (secrecy at least as high with both powers
/// at most as high, one of the three strictly), in a deterministic order.
fn undominated(mut points: Vec<SlotPoint>) -> Vec<SlotPoint> {
    points.sort_by(|a, b| {
        b.secrecy_bps_hz
            .total_cmp(&a.secrecy_bps_hz)
            .then(a.p_s_mw.total_cmp(&b.p_s_mw))
            .then(a.p_j_mw.total_cmp(&b.p_j_mw))
    });
    let mut kept: Vec<SlotPoint> = Vec::new();
    for x in points {
        let dominated = kept
            .iter()
            .any(|k| k.p_s_mw <= x.p_s_mw && k.p_j_mw <= x.p_j_mw);
        if !dominated {
            kept.push(x);
        }
    }
    kept
}

/// The minimiser of a convex function on `[lo, hi]` by golden sections.
fn golden(mut lo: f64, mut hi: f64, f: impl Fn(f64) -> f64) -> f64 {
    let ratio = 0.5 * (5f64.sqrt() - 1.0);
    let mut a = hi - ratio * (hi - lo);
    let mut b = lo + ratio * (hi - lo);
    let (mut fa, mut fb) = (f(a), f(b));
    for _ in 0..GOLDEN_STEPS {
        if fa <= fb {
            hi = b;
            b = a;
            fb = fa;
            a = hi - ratio * (hi - lo);
            fa = f(a);
        } else {
            lo = a;
            a = b;
            fa = fb;
            b = lo + ratio * (hi - lo);
            fb = f(b);
        }
    }
    // The ends are candidates too (a minimum at 0 is common: a budget that does not bind).
    [
        (lo, f(lo)),
        (0.5 * (lo + hi), f(0.5 * (lo + hi))),
        (hi, f(hi)),
    ]
    .into_iter()
    .min_by(|x, y| x.1.total_cmp(&y.1))
    .map_or(lo, |x| x.0)
}

/// The best starting points of each group at `prices`: the model's best point per group.
fn starts(model: &LowerModel, prices: Prices) -> Vec<Vec<SlotPoint>> {
    model
        .points
        .iter()
        .map(|points| {
            points
                .iter()
                .max_by(|a, b| a.value(prices).total_cmp(&b.value(prices)))
                .into_iter()
                .copied()
                .collect()
        })
        .collect()
}

/// Search the prices and evaluate the dual there; the evaluation with the lowest bound.
pub fn search(problem: &SchemeProblem, options: &SearchOptions) -> SearchResult {
    let mut model = LowerModel::new(problem);
    let first = Prices {
        source: 1.0,
        jammer: if problem.scheme.has_jammer() {
            1.0
        } else {
            0.0
        },
    };
    let mut value = problem.evaluate(first, &options.coarse, &[]);
    model.add(&value);
    let mut best = value.clone();
    let mut evaluations = 1;
    let moved = |a: Prices, b: Prices| {
        let rel = |x: f64, y: f64| (x - y).abs() / (1.0 + x.abs().max(y.abs()));
        rel(a.source, b.source).max(rel(a.jammer, b.jammer)) > options.price_tolerance
    };
    for _ in 1..options.max_coarse {
        let next = model.minimiser();
        if !moved(next, value.prices) {
            break;
        }
        value = problem.evaluate(next, &options.coarse, &starts(&model, next));
        model.add(&value);
        evaluations += 1;
        if value.upper_bps_hz < best.upper_bps_hz {
            best = value.clone();
        }
    }
    let prices = model.minimiser();
    let mut fine = problem.evaluate(prices, &options.fine, &starts(&model, prices));
    evaluations += 1;
    let mut refined = 0;
    if let Some(r) = options.refine {
        if problem.capped_cost(&fine) > r.cost_share_above * fine.upper_bps_hz {
            let again = InnerOptions {
                max_cells: r.max_cells,
                ..options.fine
            };
            refined = problem.refine_capped(&mut fine, &again);
        }
    }
    if fine.upper_bps_hz < best.upper_bps_hz {
        best = fine;
    } else {
        refined = 0;
    }
    SearchResult {
        best,
        evaluations,
        refined,
    }
}
