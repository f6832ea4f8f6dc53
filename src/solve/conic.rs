//! A small builder for conic programs solved with Clarabel, shared by every conic block of the
//! planners (Algorithm 1's trajectory blocks P9/P11 and P14, and the fallback of the banded method).
//!
//! Clarabel solves
//!
//! ```text
//! minimize   (1/2) x' P x + q' x
//! subject to A x + s = b,   s in K = K_1 x K_2 x ... (in row order)
//! ```
//!
//! The builder lets a block say what it means instead of filling matrices by hand:
//! - variables come in **named blocks** ([`ConicProblem::add_block`]), e.g. `q` (2 per slot) or
//!   `u` (one per slot); a [`Var`] is one scalar of a block;
//! - every cone member is an **affine expression** ([`Affine`]: constant + sum of coefficient
//!   times variable) and constraints are added **per cone**: `e = 0` ([`ConicProblem::zero`]),
//!   `e >= 0` ([`ConicProblem::nonneg`]), `||(x_1, ..., x_k)|| <= t` ([`ConicProblem::soc`]),
//!   `y exp(x / y) <= z` ([`ConicProblem::exp_cone`], Clarabel's ordering `s = (x, y, z)`), and
//!   the common case `exp(x) <= z` ([`ConicProblem::exp_le`]);
//! - the objective is linear plus an optional convex quadratic (`w x^2`, `w >= 0`, or a
//!   positive semidefinite form over a few variables).
//!
//! A member `e = c + sum a_j x_j` of a cone becomes the row `-a` of `A` with `b = c` (so that
//! `s = b - A x = e`). Rows are appended as sparse triplets; consecutive zero or nonnegative
//! rows share one cone. No allocation happens per constraint beyond the triplet vectors, which
//! [`ConicProblem::with_capacity`] can size up front.
//!
//! The solver runs quietly (`verbose = false`). Default tolerances ([`ConicSettings`]): absolute
//! and relative duality gap and primal/dual feasibility `1e-9` (Clarabel's default is `1e-8`;
//! the tighter value keeps speed and zone constraints within `1e-9`, far inside the planner's
//! audit tolerance of `1e-7`), at most 200 interior-point iterations, Clarabel's iterative
//! refinement of each linear solve on. The `eh-aware` joint step turns the refinement off
//! ([`ConicSettings::refine`]): its solution is only a proposal that the true ASR and the audit
//! judge, and without it each of its solves takes about a third less time
//! (docs/algorithm1.md, "Solver settings").

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

/// One scalar variable of a [`ConicProblem`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Var(usize);

impl Var {
    /// Its index in the solver's vector `x`.
    pub fn index(self) -> usize {
        self.0
    }
}

/// A named block of consecutive variables.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VarBlock {
    pub name: &'static str,
    start: usize,
    len: usize,
}

impl VarBlock {
    /// The `i`-th variable of the block.
    pub fn at(&self, i: usize) -> Var {
        assert!(
            i < self.len,
            "variable {i} of block {} (len {})",
            self.name,
            self.len
        );
        Var(self.start + i)
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

/// An affine expression `constant + sum coef * var`, borrowed from the caller's stack.
#[derive(Debug, Clone, Copy)]
pub struct Affine<'a> {
    pub terms: &'a [(Var, f64)],
    pub constant: f64,
}

impl<'a> Affine<'a> {
    pub const fn new(terms: &'a [(Var, f64)], constant: f64) -> Affine<'a> {
        Affine { terms, constant }
    }

    /// A constant expression.
    pub const fn constant(constant: f64) -> Affine<'static> {
        Affine {
            terms: &[],
            constant,
        }
    }

    /// The value of the expression for the variable values `x`.
    pub fn eval(&self, x: &[f64]) -> f64 {
        self.constant + self.terms.iter().map(|(v, a)| a * x[v.0]).sum::<f64>()
    }
}

/// Solver settings of the conic blocks (see the module docs for the defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConicSettings {
    /// Absolute and relative duality-gap tolerance.
    pub tol_gap: f64,
    /// Primal and dual feasibility tolerance.
    pub tol_feas: f64,
    pub max_iter: u32,
    /// Clarabel's iterative refinement of every linear solve.
    pub refine: bool,
}

impl Default for ConicSettings {
    fn default() -> Self {
        ConicSettings {
            tol_gap: 1e-9,
            tol_feas: 1e-9,
            max_iter: 200,
            refine: true,
        }
    }
}

/// What Clarabel returned.
#[derive(Debug, Clone)]
pub struct ConicSolution {
    pub x: Vec<f64>,
    pub status: SolverStatus,
    /// The primal objective `(1/2) x'Px + q'x + constant` at `x`.
    pub objective: f64,
    pub iterations: u32,
    pub solve_seconds: f64,
}

impl ConicSolution {
    pub fn value(&self, v: Var) -> f64 {
        self.x[v.0]
    }

    /// Whether `x` is a usable solution: `Solved`, or `AlmostSolved` (reduced accuracy).
    pub fn is_usable(&self) -> bool {
        matches!(
            self.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        )
    }
}

/// Sparse triplets `(row, col, value)`.
#[derive(Debug, Clone, Default)]
struct Triplets {
    rows: Vec<usize>,
    cols: Vec<usize>,
    vals: Vec<f64>,
}

impl Triplets {
    fn with_capacity(n: usize) -> Triplets {
        Triplets {
            rows: Vec::with_capacity(n),
            cols: Vec::with_capacity(n),
            vals: Vec::with_capacity(n),
        }
    }

    fn push(&mut self, r: usize, c: usize, v: f64) {
        self.rows.push(r);
        self.cols.push(c);
        self.vals.push(v);
    }
}

/// A conic program under construction.
#[derive(Debug, Clone, Default)]
pub struct ConicProblem {
    blocks: Vec<VarBlock>,
    n: usize,
    q: Vec<f64>,
    p: Triplets,
    a: Triplets,
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
    /// Constant added to the objective (reported in [`ConicSolution::objective`]).
    objective_constant: f64,
}

impl ConicProblem {
    pub fn new() -> ConicProblem {
        ConicProblem::default()
    }

    /// An empty problem with room for `vars` variables, `rows` constraint rows and `nnz`
    /// nonzeros of `A`.
    pub fn with_capacity(vars: usize, rows: usize, nnz: usize) -> ConicProblem {
        ConicProblem {
            q: Vec::with_capacity(vars),
            p: Triplets::with_capacity(vars),
            a: Triplets::with_capacity(nnz),
            b: Vec::with_capacity(rows),
            ..ConicProblem::default()
        }
    }

    /// Add a block of `len` variables named `name`.
    pub fn add_block(&mut self, name: &'static str, len: usize) -> VarBlock {
        let block = VarBlock {
            name,
            start: self.n,
            len,
        };
        self.n += len;
        self.q.resize(self.n, 0.0);
        self.blocks.push(block);
        block
    }

    /// Number of variables.
    pub fn variables(&self) -> usize {
        self.n
    }

    /// Number of constraint rows.
    pub fn rows(&self) -> usize {
        self.b.len()
    }

    pub fn blocks(&self) -> &[VarBlock] {
        &self.blocks
    }

    /// Add `coef * v` to the objective (minimised).
    pub fn minimize_linear(&mut self, v: Var, coef: f64) {
        self.q[v.0] += coef;
    }

    /// Add a constant to the objective (it does not change the solution, only the reported
    /// objective value).
    pub fn minimize_constant(&mut self, c: f64) {
        self.objective_constant += c;
    }

    /// Add `weight * v^2` to the objective (minimised); `weight >= 0` keeps it convex.
    pub fn minimize_square(&mut self, v: Var, weight: f64) {
        debug_assert!(weight >= 0.0);
        // (1/2) x'Px with P_vv = 2 weight.
        self.p.push(v.0, v.0, 2.0 * weight);
    }

    /// Add `(1/2) x_v' M x_v` to the objective (minimised), for distinct variables `vars` and a
    /// symmetric positive semidefinite `M` (`k x k`, row-major, `k = vars.len()`). Only the
    /// upper triangle is passed to Clarabel, as it requires.
    pub fn minimize_quadratic_form(&mut self, vars: &[Var], m: &[f64]) {
        let k = vars.len();
        debug_assert_eq!(m.len(), k * k);
        for i in 0..k {
            for j in i..k {
                let v = m[i * k + j];
                if v != 0.0 {
                    let (a, b) = (vars[i].0.min(vars[j].0), vars[i].0.max(vars[j].0));
                    self.p.push(a, b, v);
                }
            }
        }
    }

    fn push_row(&mut self, e: &Affine) -> usize {
        let r = self.b.len();
        for &(v, a) in e.terms {
            debug_assert!(v.0 < self.n, "variable outside the problem");
            if a != 0.0 {
                self.a.push(r, v.0, -a);
            }
        }
        self.b.push(e.constant);
        r
    }

    fn push_scalar_cone(&mut self, zero: bool) {
        match (self.cones.last_mut(), zero) {
            (Some(SupportedConeT::ZeroConeT(k)), true)
            | (Some(SupportedConeT::NonnegativeConeT(k)), false) => *k += 1,
            (_, true) => self.cones.push(SupportedConeT::ZeroConeT(1)),
            (_, false) => self.cones.push(SupportedConeT::NonnegativeConeT(1)),
        }
    }

    /// `e = 0`.
    pub fn zero(&mut self, e: Affine) {
        self.push_row(&e);
        self.push_scalar_cone(true);
    }

    /// `e >= 0`.
    pub fn nonneg(&mut self, e: Affine) {
        self.push_row(&e);
        self.push_scalar_cone(false);
    }

    /// `||(x_1, ..., x_k)||_2 <= t`.
    pub fn soc(&mut self, t: Affine, x: &[Affine]) {
        self.push_row(&t);
        for e in x {
            self.push_row(e);
        }
        self.cones
            .push(SupportedConeT::SecondOrderConeT(1 + x.len()));
    }

    /// `y exp(x / y) <= z` (with `y > 0`; the closure of the exponential cone).
    pub fn exp_cone(&mut self, x: Affine, y: Affine, z: Affine) {
        self.push_row(&x);
        self.push_row(&y);
        self.push_row(&z);
        self.cones.push(SupportedConeT::ExponentialConeT());
    }

    /// `exp(x) <= z`.
    pub fn exp_le(&mut self, x: Affine, z: Affine) {
        self.exp_cone(x, Affine::constant(1.0), z);
    }

    /// `t >= log(exp(a_1) + exp(a_2))` for affine `a_1`, `a_2` (at most 4 terms each), with one
    /// helper variable `h`: `exp(a_1 - t) <= 1 - h` and `exp(a_2 - t) <= h` (two exponential
    /// cones; adding them gives `exp(a_1 - t) + exp(a_2 - t) <= 1`, and conversely `h` can be
    /// taken as `exp(a_2 - t)`).
    pub fn log_sum_exp2_le(&mut self, a1: Affine, a2: Affine, t: Var, h: Var) {
        for (a, z) in [
            (a1, Affine::new(&[(h, -1.0)], 1.0)),
            (a2, Affine::new(&[(h, 1.0)], 0.0)),
        ] {
            // a - t as one expression: copy the terms onto the stack.
            let mut terms = [(t, 0.0); 5];
            let k = a.terms.len();
            assert!(
                k < terms.len(),
                "log_sum_exp2_le takes at most 4 terms per argument"
            );
            terms[..k].copy_from_slice(a.terms);
            terms[k] = (t, -1.0);
            self.exp_le(Affine::new(&terms[..=k], a.constant), z);
        }
    }

    /// A one-line description: variable blocks and cone counts.
    pub fn summary(&self) -> String {
        let blocks: Vec<String> = self
            .blocks
            .iter()
            .map(|b| format!("{}[{}]", b.name, b.len))
            .collect();
        let (mut zero, mut nonneg, mut soc, mut exp) = (0, 0, 0, 0);
        for c in &self.cones {
            match c {
                SupportedConeT::ZeroConeT(k) => zero += k,
                SupportedConeT::NonnegativeConeT(k) => nonneg += k,
                SupportedConeT::SecondOrderConeT(_) => soc += 1,
                SupportedConeT::ExponentialConeT() => exp += 1,
                _ => {}
            }
        }
        format!(
            "{} variables ({}), {} rows: {zero} zero, {nonneg} nonnegative, {soc} second-order, {exp} exponential cones",
            self.n,
            blocks.join(" "),
            self.b.len()
        )
    }

    /// Solve with Clarabel. A problem Clarabel refuses as malformed (a bug in the block that
    /// built it) comes back with status `Unsolved` and an empty `x`.
    pub fn solve(&self, settings: &ConicSettings) -> ConicSolution {
        let n = self.n;
        let m = self.b.len();
        let p = CscMatrix::new_from_triplets(
            n,
            n,
            self.p.rows.clone(),
            self.p.cols.clone(),
            self.p.vals.clone(),
        );
        let a = CscMatrix::new_from_triplets(
            m,
            n,
            self.a.rows.clone(),
            self.a.cols.clone(),
            self.a.vals.clone(),
        );
        let clarabel_settings = DefaultSettings {
            verbose: false,
            max_iter: settings.max_iter,
            tol_gap_abs: settings.tol_gap,
            tol_gap_rel: settings.tol_gap,
            tol_feas: settings.tol_feas,
            iterative_refinement_enable: settings.refine,
            ..DefaultSettings::default()
        };
        match DefaultSolver::new(&p, &self.q, &a, &self.b, &self.cones, clarabel_settings) {
            Ok(mut solver) => {
                solver.solve();
                let s = &solver.solution;
                ConicSolution {
                    x: s.x.clone(),
                    status: s.status,
                    objective: s.obj_val + self.objective_constant,
                    iterations: s.iterations,
                    solve_seconds: s.solve_time,
                }
            }
            Err(_) => ConicSolution {
                x: Vec::new(),
                status: SolverStatus::Unsolved,
                objective: f64::NAN,
                iterations: 0,
                solve_seconds: 0.0,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_cone_maximises_log() {
        // maximize x s.t. exp(x) <= 5  ->  x = ln 5.
        let mut p = ConicProblem::new();
        let x = p.add_block("x", 1).at(0);
        p.minimize_linear(x, -1.0);
        p.exp_le(Affine::new(&[(x, 1.0)], 0.0), Affine::constant(5.0));
        let s = p.solve(&ConicSettings::default());
        assert_eq!(s.status, SolverStatus::Solved);
        assert!((s.value(x) - 5f64.ln()).abs() < 1e-7, "{}", s.value(x));
    }

    #[test]
    fn soc_and_quadratic() {
        // minimize (x - 3)^2 + (y - 4)^2 s.t. ||(x, y)|| <= 1 -> (0.6, 0.8).
        let mut p = ConicProblem::new();
        let q = p.add_block("q", 2);
        let (x, y) = (q.at(0), q.at(1));
        p.minimize_square(x, 1.0);
        p.minimize_square(y, 1.0);
        p.minimize_linear(x, -6.0);
        p.minimize_linear(y, -8.0);
        p.soc(
            Affine::constant(1.0),
            &[Affine::new(&[(x, 1.0)], 0.0), Affine::new(&[(y, 1.0)], 0.0)],
        );
        let s = p.solve(&ConicSettings::default());
        assert_eq!(s.status, SolverStatus::Solved);
        assert!((s.value(x) - 0.6).abs() < 1e-7 && (s.value(y) - 0.8).abs() < 1e-7);
        assert!(
            (s.objective - (16.0 - 25.0)).abs() < 1e-6,
            "{}",
            s.objective
        );
    }

    #[test]
    fn log_sum_exp_epigraph_is_tight() {
        // minimize t s.t. t >= log(exp(1) + exp(x)), x = 2 (zero cone).
        let mut p = ConicProblem::new();
        let v = p.add_block("v", 3);
        let (x, t, h) = (v.at(0), v.at(1), v.at(2));
        p.minimize_linear(t, 1.0);
        p.zero(Affine::new(&[(x, 1.0)], -2.0));
        p.log_sum_exp2_le(Affine::constant(1.0), Affine::new(&[(x, 1.0)], 0.0), t, h);
        let s = p.solve(&ConicSettings::default());
        assert_eq!(s.status, SolverStatus::Solved);
        let want = (1f64.exp() + 2f64.exp()).ln();
        assert!((s.value(t) - want).abs() < 1e-7, "{} vs {want}", s.value(t));
        assert!(p.summary().contains("2 exponential"), "{}", p.summary());
    }

    #[test]
    fn quadratic_form_matches_its_minimiser() {
        // minimize (1/2) x'Mx - c'x with M = [[2, 1], [1, 3]]: x = M^-1 c; the variables are
        // passed in reverse order, so the upper triangle must be taken by index, not position.
        let mut p = ConicProblem::new();
        let v = p.add_block("v", 2);
        let (x, y) = (v.at(0), v.at(1));
        p.minimize_quadratic_form(&[y, x], &[3.0, 1.0, 1.0, 2.0]);
        p.minimize_linear(x, -1.0);
        p.minimize_linear(y, -2.0);
        let s = p.solve(&ConicSettings::default());
        assert_eq!(s.status, SolverStatus::Solved);
        // M^-1 = [[3, -1], [-1, 2]] / 5: x = (3 - 2)/5, y = (-1 + 4)/5.
        assert!((s.value(x) - 0.2).abs() < 1e-7 && (s.value(y) - 0.6).abs() < 1e-7);
    }

    #[test]
    fn scalar_cones_merge() {
        let mut p = ConicProblem::new();
        let x = p.add_block("x", 1).at(0);
        p.nonneg(Affine::new(&[(x, 1.0)], 0.0));
        p.nonneg(Affine::new(&[(x, -1.0)], 1.0));
        p.zero(Affine::new(&[(x, 1.0)], -0.5));
        assert_eq!(p.cones.len(), 2);
        let s = p.solve(&ConicSettings::default());
        assert!((s.value(x) - 0.5).abs() < 1e-8);
    }
}
