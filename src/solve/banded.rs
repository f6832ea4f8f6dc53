//! A primal-dual interior-point method for the smooth convex programs whose variables come in
//! **slots** coupled only to their neighbours: the `eh-aware` joint step
//! (docs/banded.md).
//!
//! The program, in `x = (x_0, ..., x_{N-1})`, `k` variables per slot:
//!
//! ```text
//! minimize   sum_n  q_n' x_n + (1/2) x_n' P_n x_n            (P_n positive semidefinite)
//! subject to c_i(x) <= 0                                      (rows, convex)
//!            x_j = 0                                          (fixed variables)
//! c_i(x) = constant + a' x + sum_m w_m ||A_m x + b_m||^2 - sum_l t_l ln(1 + alpha_l x_l)
//! ```
//!
//! with `w_m, t_l >= 0` ([`ConvexRow`]). A row is **local** when every variable it touches
//! lies in one slot or in two neighbouring ones. The others must be linear (**dense** rows: the
//! power budgets); [`BandedProgram::solve`] makes each local first, with one running-sum
//! variable per slot (`BandedProgram::chained`). (The Woodbury identity on the dense rows'
//! rank-one terms is cheaper, but it needs the band alone to be well conditioned, which fails
//! where only a budget bounds a variable.)
//!
//! The method is the classical infeasible-start primal-dual one with slacks, `c(x) + s = 0`,
//! `s, z > 0`, and Mehrotra's predictor-corrector. Eliminating the slack and multiplier steps
//! leaves, for the target complementarity `w`,
//!
//! ```text
//! (P + sum_i z_i H_i + J' Z S^-1 J) dx = -r_d - J' S^-1 (w + Z r_p)
//! ds = -r_p - J dx,    dz = S^-1 (w + Z r_p + Z J dx)
//! ```
//!
//! (`r_d = grad f + J' z`, `r_p = c + s`, `H_i` the Hessian of row `i`). With local rows the
//! matrix is block tridiagonal in the slots: a block Cholesky factorisation solves it in
//! `O(N k^3)`, so an iteration costs `O(N)`. The step keeps `s` and `z` inside their orthant
//! (fraction to the boundary [`STEP_TO_BOUNDARY`]) and `x` inside the logarithms' domain.

use super::conic::{Affine, ConicProblem, Var, VarBlock};

/// The share of the distance to the boundary of `s > 0`, `z > 0` a step may take.
pub const STEP_TO_BOUNDARY: f64 = 0.995;
/// Every row's initial multiplier. The joint program's objective gradients are of order 10 to
/// 50 per scaled unit; multipliers of that order balance the dual residual from the start
/// (measured on the paper mission: GJT's 124 solves took 1684 interior-point iterations with
/// 1, 1336 with 30; FUJ's 18 took 258 and 162).
pub const INITIAL_MULTIPLIER: f64 = 30.0;
/// The least initial slack of a row (rows are scaled so that their values are of order 1).
pub const INITIAL_SLACK_FLOOR: f64 = 1e-2;
/// A point whose residuals are within this multiple of the tolerance is
/// [`BandedStatus::AlmostSolved`].
pub const ALMOST_SOLVED_SHARE: f64 = 1e2;
/// Once almost solved, the method stops when its best residual has not halved over this many
/// iterations (the accuracy of the reduced Newton system's solution limits the residuals).
const STAGNATION_WINDOW: usize = 5;
/// A step shorter than this (for both the primal and the dual part) ends the method.
const STALLED_STEP: f64 = 1e-8;
/// The least centring target, as a share of the tolerance.
const MU_FLOOR_SHARE: f64 = 0.01;
/// Added to the diagonal of the reduced Newton matrix (scaled units).
const REGULARISATION: f64 = 1e-11;
/// A Cholesky factorisation that fails is retried with this much more regularisation, at most
/// [`MAX_REGULARISATION_RETRIES`] times.
const REGULARISATION_GROWTH: f64 = 100.0;
const MAX_REGULARISATION_RETRIES: usize = 4;

/// One term `w ||A x + b||^2` of a row: `parts` are the components `(a_r' x + b_r)` as sparse
/// coefficients and a constant.
#[derive(Debug, Clone, PartialEq)]
pub struct Square {
    pub weight: f64,
    pub parts: Vec<(Vec<(usize, f64)>, f64)>,
}

/// One term `- t ln(1 + alpha x_var)` of a row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogTerm {
    pub var: usize,
    pub coef: f64,
    pub alpha: f64,
}

/// A convex row `c(x) <= 0` (see the module docs).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ConvexRow {
    pub constant: f64,
    pub linear: Vec<(usize, f64)>,
    pub squares: Vec<Square>,
    pub logs: Vec<LogTerm>,
}

fn dot(terms: &[(usize, f64)], x: &[f64]) -> f64 {
    terms.iter().map(|&(j, a)| a * x[j]).sum()
}

impl ConvexRow {
    /// `a' x + b <= 0`.
    pub fn linear(terms: Vec<(usize, f64)>, constant: f64) -> ConvexRow {
        ConvexRow {
            constant,
            linear: terms,
            ..ConvexRow::default()
        }
    }

    /// `||A x + b||^2 <= bound^2`.
    pub fn norm_le(parts: Vec<(Vec<(usize, f64)>, f64)>, bound: f64) -> ConvexRow {
        ConvexRow {
            constant: -bound * bound,
            squares: vec![Square { weight: 1.0, parts }],
            ..ConvexRow::default()
        }
    }

    /// The row times `factor > 0` (the same constraint, scaled).
    pub fn scaled(mut self, factor: f64) -> ConvexRow {
        self.constant *= factor;
        self.linear.iter_mut().for_each(|t| t.1 *= factor);
        self.squares.iter_mut().for_each(|s| s.weight *= factor);
        self.logs.iter_mut().for_each(|l| l.coef *= factor);
        self
    }

    /// Every variable the row touches, in the order of its gradient's terms: the linear
    /// ones, each square's parts, the logarithms (an index may repeat).
    fn variables(&self) -> impl Iterator<Item = usize> + '_ {
        let lin = self.linear.iter().map(|t| t.0);
        let sq = self
            .squares
            .iter()
            .flat_map(|s| s.parts.iter().flat_map(|p| p.0.iter().map(|t| t.0)));
        lin.chain(sq).chain(self.logs.iter().map(|l| l.var))
    }

    fn is_linear(&self) -> bool {
        self.squares.is_empty() && self.logs.is_empty()
    }

    /// `c(x)`; infinite outside the logarithms' domain.
    pub fn value(&self, x: &[f64]) -> f64 {
        let mut c = self.constant + dot(&self.linear, x);
        for s in &self.squares {
            c += s.weight
                * s.parts
                    .iter()
                    .map(|(t, b)| (dot(t, x) + b).powi(2))
                    .sum::<f64>();
        }
        for l in &self.logs {
            let arg = 1.0 + l.alpha * x[l.var];
            if arg <= 0.0 {
                return f64::INFINITY;
            }
            c -= l.coef * arg.ln();
        }
        c
    }

    /// `c(x)`, and its gradient at `x` appended to `out` as sparse terms, one per variable of
    /// [`ConvexRow::variables`] in its order (an index may repeat; the terms add up); `c` is
    /// infinite outside the logarithms' domain.
    fn value_and_gradient(&self, x: &[f64], out: &mut Vec<(usize, f64)>) -> f64 {
        // The value by the same operations in the same order as `value`: the same bits.
        let mut c = self.constant + dot(&self.linear, x);
        out.extend_from_slice(&self.linear);
        for s in &self.squares {
            let mut sum = 0.0;
            for (t, b) in &s.parts {
                let r = dot(t, x) + b;
                sum += r * r;
                let g = 2.0 * s.weight * r;
                out.extend(t.iter().map(|&(j, a)| (j, g * a)));
            }
            c += s.weight * sum;
        }
        let mut outside = false;
        for l in &self.logs {
            let arg = 1.0 + l.alpha * x[l.var];
            outside |= arg <= 0.0;
            c -= l.coef * arg.ln();
            out.push((l.var, -l.coef * l.alpha / arg));
        }
        if outside {
            f64::INFINITY
        } else {
            c
        }
    }
}

/// A symmetric block-tridiagonal matrix: the diagonal blocks (slot n with itself), then the
/// upper ones (slot n with slot n + 1), `k x k` each, row-major, in one flat array.
#[derive(Debug, Clone)]
struct Band {
    k: usize,
    slots: usize,
    data: Vec<f64>,
}

/// The [`Band::position`]s of a program's rows ([`BandedProgram::assembly`]): row `i`'s are
/// `positions[start[i]..start[i + 1]]`.
struct Assembly {
    positions: Vec<usize>,
    start: Vec<usize>,
}

/// A [`Band`] position that is not stored (a lower block: its mirror in the upper one is).
const NOT_STORED: usize = usize::MAX;

impl Band {
    fn zeros(slots: usize, k: usize) -> Band {
        Band {
            k,
            slots,
            data: vec![0.0; (2 * slots).saturating_sub(1) * k * k],
        }
    }

    fn diag(&self, n: usize) -> &[f64] {
        let kk = self.k * self.k;
        &self.data[n * kk..(n + 1) * kk]
    }

    fn diag_mut(&mut self, n: usize) -> &mut [f64] {
        let kk = self.k * self.k;
        &mut self.data[n * kk..(n + 1) * kk]
    }

    fn upper(&self, n: usize) -> &[f64] {
        let kk = self.k * self.k;
        let at = (self.slots + n) * kk;
        &self.data[at..at + kk]
    }

    fn upper_mut(&mut self, n: usize) -> &mut [f64] {
        let kk = self.k * self.k;
        let at = (self.slots + n) * kk;
        &mut self.data[at..at + kk]
    }

    /// Where entry `(i, j)` (variables `i = (slot, index)`, likewise `j`) is stored, or
    /// [`NOT_STORED`]: only `(j, i)` is, or the slots are further apart.
    fn position(&self, (si, ii): (usize, usize), (sj, jj): (usize, usize)) -> usize {
        let kk = self.k * self.k;
        let within = ii * self.k + jj;
        if si == sj {
            si * kk + within
        } else if sj == si + 1 {
            (self.slots + si) * kk + within
        } else {
            NOT_STORED
        }
    }

    /// Add `v` at a [`Band::position`].
    fn add_at(&mut self, position: usize, v: f64) {
        if position != NOT_STORED {
            self.data[position] += v;
        }
    }

    /// Fixed variables: their rows and columns become those of the identity.
    fn fix(&mut self, fixed: &[bool]) {
        let k = self.k;
        for (j, _) in fixed.iter().enumerate().filter(|(_, f)| **f) {
            let (s, i) = (j / k, j % k);
            let d = self.diag_mut(s);
            for c in 0..k {
                d[i * k + c] = 0.0;
                d[c * k + i] = 0.0;
            }
            d[i * k + i] = 1.0;
            if s + 1 < self.slots {
                self.upper_mut(s)[i * k..(i + 1) * k].fill(0.0);
            }
            if s > 0 {
                let u = self.upper_mut(s - 1);
                for r in 0..k {
                    u[r * k + i] = 0.0;
                }
            }
        }
    }

    /// The block Cholesky factorisation `M = L L'`: per slot the lower factor `L_n` of
    /// `S_n = D_n - V_{n-1}' V_{n-1}` and `V_n = L_n^-1 B_n` (`L`'s block below `L_n` is
    /// `V_n'`); `None` when a Schur block is not positive definite.
    fn factor(&self, regularisation: f64) -> Option<BandFactor> {
        let (k, slots) = (self.k, self.slots);
        let kk = k * k;
        let mut chol = vec![0.0; slots * kk];
        let mut v = vec![0.0; slots.saturating_sub(1) * kk];
        let mut s = vec![0.0; kk];
        for n in 0..slots {
            s.copy_from_slice(self.diag(n));
            for i in 0..k {
                s[i * k + i] += regularisation;
            }
            if n > 0 {
                // S_n -= V_{n-1}' V_{n-1}, row by row of V (the lower triangle only: the
                // Cholesky factorisation reads no more).
                for row in v[(n - 1) * kk..n * kk].chunks_exact(k) {
                    for (i, &a) in row.iter().enumerate() {
                        if a != 0.0 {
                            let si = &mut s[i * k..i * k + i + 1];
                            for (sij, &b) in si.iter_mut().zip(row) {
                                *sij -= a * b;
                            }
                        }
                    }
                }
            }
            let l = &mut chol[n * kk..(n + 1) * kk];
            small_cholesky(&s, k, l)?;
            if n + 1 < slots {
                // V_n = L_n^-1 B_n, by forward substitution on all columns at once.
                let vn = &mut v[n * kk..(n + 1) * kk];
                vn.copy_from_slice(self.upper(n));
                for i in 0..k {
                    let (done, rest) = vn.split_at_mut(i * k);
                    let vi = &mut rest[..k];
                    for (p, vp) in done.chunks_exact(k).enumerate() {
                        let lip = l[i * k + p];
                        if lip != 0.0 {
                            for (a, &b) in vi.iter_mut().zip(vp) {
                                *a -= lip * b;
                            }
                        }
                    }
                    let d = l[i * k + i];
                    vi.iter_mut().for_each(|a| *a /= d);
                }
            }
        }
        Some(BandFactor { k, slots, chol, v })
    }
}

/// The lower Cholesky factor `L` (row-major, `k x k`) of the positive definite `a`; `None`
/// when `a` is not.
fn small_cholesky(a: &[f64], k: usize, l: &mut [f64]) -> Option<()> {
    l.fill(0.0);
    for j in 0..k {
        let mut d = a[j * k + j];
        for p in 0..j {
            d -= l[j * k + p] * l[j * k + p];
        }
        if d <= 0.0 || !d.is_finite() {
            return None;
        }
        let d = d.sqrt();
        l[j * k + j] = d;
        for i in j + 1..k {
            let mut v = a[i * k + j];
            for p in 0..j {
                v -= l[i * k + p] * l[j * k + p];
            }
            l[i * k + j] = v / d;
        }
    }
    Some(())
}

/// Solve `L y = b` in place.
fn forward_solve(l: &[f64], k: usize, b: &mut [f64]) {
    for i in 0..k {
        let mut v = b[i];
        for p in 0..i {
            v -= l[i * k + p] * b[p];
        }
        b[i] = v / l[i * k + i];
    }
}

/// Solve `L' x = b` in place.
fn backward_solve(l: &[f64], k: usize, b: &mut [f64]) {
    for i in (0..k).rev() {
        let mut v = b[i];
        for p in i + 1..k {
            v -= l[p * k + i] * b[p];
        }
        b[i] = v / l[i * k + i];
    }
}

/// The factors of a [`Band`] ([`Band::factor`]).
struct BandFactor {
    k: usize,
    slots: usize,
    chol: Vec<f64>,
    v: Vec<f64>,
}

impl BandFactor {
    /// Solve `M x = r`: forward `y_n = L_n^-1 (r_n - V_{n-1}' y_{n-1})`, backward
    /// `x_n = L_n'^-1 (y_n - V_n x_{n+1})`.
    fn solve(&self, r: &[f64]) -> Vec<f64> {
        let (k, slots) = (self.k, self.slots);
        let kk = k * k;
        let mut w = r.to_vec();
        for n in 0..slots {
            if n > 0 {
                // y_n = r_n - V_{n-1}' y_{n-1}, by rows of V.
                let vp = &self.v[(n - 1) * kk..n * kk];
                let (done, rest) = w.split_at_mut(n * k);
                let (prev, yn) = (&done[(n - 1) * k..], &mut rest[..k]);
                for (row, &a) in vp.chunks_exact(k).zip(prev) {
                    for (y, &b) in yn.iter_mut().zip(row) {
                        *y -= b * a;
                    }
                }
            }
            forward_solve(
                &self.chol[n * kk..(n + 1) * kk],
                k,
                &mut w[n * k..(n + 1) * k],
            );
        }
        for n in (0..slots).rev() {
            if n + 1 < slots {
                let vn = &self.v[n * kk..(n + 1) * kk];
                let (head, tail) = w.split_at_mut((n + 1) * k);
                let next = &tail[..k];
                let yn = &mut head[n * k..];
                for (y, row) in yn.iter_mut().zip(vn.chunks_exact(k)) {
                    *y -= dot_dense(row, next);
                }
            }
            backward_solve(
                &self.chol[n * kk..(n + 1) * kk],
                k,
                &mut w[n * k..(n + 1) * k],
            );
        }
        w
    }
}

/// How a [`BandedProgram::solve`] ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BandedStatus {
    /// Primal and dual residuals and the complementarity below the tolerance.
    Solved,
    /// The residuals reached only [`ALMOST_SOLVED_SHARE`] times the tolerance before the
    /// method stalled or hit its cap: usable, at reduced accuracy (the best point seen).
    AlmostSolved,
    /// The iteration cap was reached first.
    MaxIterations,
    /// A factorisation failed, the step stalled, the start lies outside a logarithm's
    /// domain, or a dense row is not linear.
    NumericalError,
}

/// Settings of [`BandedProgram::solve`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandedSettings {
    /// Primal residual, relative dual residual and mean complementarity tolerance (the rows'
    /// scaled units).
    pub tolerance: f64,
    pub max_iterations: usize,
}

impl Default for BandedSettings {
    fn default() -> Self {
        BandedSettings {
            tolerance: 1e-8,
            max_iterations: 100,
        }
    }
}

/// A solve's result.
#[derive(Debug, Clone)]
pub struct BandedSolution {
    pub x: Vec<f64>,
    pub status: BandedStatus,
    pub iterations: usize,
}

/// The program (see the module docs), built row by row.
#[derive(Debug, Clone)]
pub struct BandedProgram {
    slots: usize,
    k: usize,
    linear: Vec<f64>,
    /// Per slot, `P_n` row-major.
    quadratic: Vec<Vec<f64>>,
    fixed: Vec<bool>,
    rows: Vec<ConvexRow>,
}

/// The iterate of the interior-point method.
struct Point {
    x: Vec<f64>,
    s: Vec<f64>,
    z: Vec<f64>,
}

/// The residuals of a point ([`BandedProgram::residuals`]).
struct Residuals {
    r_d: Vec<f64>,
    r_p: Vec<f64>,
    mu: f64,
    worst: f64,
}

/// One Newton direction.
struct Direction {
    dx: Vec<f64>,
    ds: Vec<f64>,
    dz: Vec<f64>,
}

/// Per row at the current point: value and gradient.
struct Linearisation {
    c: Vec<f64>,
    /// Row `i`'s gradient is `terms[start[i]..start[i + 1]]`.
    terms: Vec<(usize, f64)>,
    start: Vec<usize>,
}

impl Linearisation {
    fn grad(&self, i: usize) -> &[(usize, f64)] {
        &self.terms[self.start[i]..self.start[i + 1]]
    }

    fn grads(&self) -> impl Iterator<Item = &[(usize, f64)]> {
        (0..self.c.len()).map(|i| self.grad(i))
    }
}

/// The largest `alpha <= 1` with `v + alpha dv >= (1 - STEP_TO_BOUNDARY) v`.
fn step_to_boundary(v: &[f64], dv: &[f64]) -> f64 {
    v.iter().zip(dv).fold(1.0, |a: f64, (&vi, &di)| {
        if di < 0.0 {
            a.min(-STEP_TO_BOUNDARY * vi / di)
        } else {
            a
        }
    })
}

impl BandedProgram {
    pub fn new(slots: usize, per_slot: usize) -> BandedProgram {
        BandedProgram {
            slots,
            k: per_slot,
            linear: vec![0.0; slots * per_slot],
            quadratic: vec![vec![0.0; per_slot * per_slot]; slots],
            fixed: vec![false; slots * per_slot],
            rows: Vec::new(),
        }
    }

    pub fn variables(&self) -> usize {
        self.slots * self.k
    }

    pub fn rows(&self) -> &[ConvexRow] {
        &self.rows
    }

    /// Add `coef x_j` to the objective.
    pub fn minimize_linear(&mut self, j: usize, coef: f64) {
        self.linear[j] += coef;
    }

    /// Add `(1/2) x_n' M x_n` (M positive semidefinite, row-major `k x k`) for slot `n`.
    pub fn minimize_quadratic_form(&mut self, n: usize, m: &[f64]) {
        for (p, v) in self.quadratic[n].iter_mut().zip(m) {
            *p += v;
        }
    }

    /// Fix `x_j = 0`.
    pub fn fix(&mut self, j: usize) {
        self.fixed[j] = true;
    }

    /// Add `row <= 0`.
    pub fn add_row(&mut self, row: ConvexRow) {
        self.rows.push(row);
    }

    /// Whether the row touches slots more than one apart.
    fn is_dense(&self, row: &ConvexRow) -> bool {
        let (lo, hi) = row.variables().fold((usize::MAX, 0), |(lo, hi), j| {
            (lo.min(j / self.k), hi.max(j / self.k))
        });
        hi > lo + 1 && lo != usize::MAX
    }

    /// The objective `q'x + (1/2) x'Px`.
    pub fn objective(&self, x: &[f64]) -> f64 {
        let k = self.k;
        let mut f = dot_dense(&self.linear, x);
        for (n, m) in self.quadratic.iter().enumerate() {
            let xn = &x[n * k..(n + 1) * k];
            for i in 0..k {
                for j in 0..k {
                    f += 0.5 * xn[i] * m[i * k + j] * xn[j];
                }
            }
        }
        f
    }

    /// The objective's gradient `q + P x`.
    fn objective_gradient(&self, x: &[f64]) -> Vec<f64> {
        let k = self.k;
        let mut g = self.linear.clone();
        for (n, m) in self.quadratic.iter().enumerate() {
            for i in 0..k {
                g[n * k + i] += (0..k).map(|j| m[i * k + j] * x[n * k + j]).sum::<f64>();
            }
        }
        g
    }

    fn linearise(&self, x: &[f64]) -> Linearisation {
        let mut terms = Vec::with_capacity(8 * self.rows.len());
        let mut start = Vec::with_capacity(self.rows.len() + 1);
        let mut c = Vec::with_capacity(self.rows.len());
        for row in &self.rows {
            start.push(terms.len());
            c.push(row.value_and_gradient(x, &mut terms));
        }
        start.push(terms.len());
        Linearisation { c, terms, start }
    }

    /// Solve from `x = 0`. The rows should be scaled so that their values are of order 1.
    /// Dense rows are first made local (`BandedProgram::chained`).
    pub fn solve(&self, settings: &BandedSettings) -> BandedSolution {
        let dense: Vec<usize> = (0..self.rows.len())
            .filter(|&i| self.is_dense(&self.rows[i]))
            .collect();
        if dense.is_empty() {
            return self.solve_local(settings);
        }
        // Only a linear row can be chained: a dense row with a square or a logarithm is not a
        // program of this method (none is built; Clarabel would take it).
        if dense.iter().any(|&i| !self.rows[i].is_linear()) {
            return self.ended(vec![0.0; self.variables()], BandedStatus::NumericalError, 0);
        }
        let chained = self.chained(&dense);
        let mut sol = chained.solve_local(settings);
        let (k, kc) = (self.k, chained.k);
        sol.x = (0..self.variables())
            .map(|j| sol.x[(j / k) * kc + j % k])
            .collect();
        sol
    }

    /// The same program with every dense (linear) row `a'x + b <= 0` made local: one more
    /// variable per slot and dense row, the running sum `y_n >= y_{n-1} + a_n' x_n`
    /// (`y_{-1} = 0`), and `y_{N-1} + b <= 0`. A point meets the dense row if and only if some
    /// running sums meet these rows (take `y_n` equal to the partial sums).
    fn chained(&self, dense: &[usize]) -> BandedProgram {
        let (k, kc) = (self.k, self.k + dense.len());
        let at = |j: usize| (j / k) * kc + j % k;
        let y = |r: usize, n: usize| n * kc + k + r;
        let mut c = BandedProgram::new(self.slots, kc);
        for j in 0..self.variables() {
            c.linear[at(j)] = self.linear[j];
            c.fixed[at(j)] = self.fixed[j];
        }
        for (n, m) in self.quadratic.iter().enumerate() {
            for i in 0..k {
                for jj in 0..k {
                    c.quadratic[n][i * kc + jj] = m[i * k + jj];
                }
            }
        }
        let remap = |terms: &[(usize, f64)]| terms.iter().map(|&(j, a)| (at(j), a)).collect();
        for (i, row) in self.rows.iter().enumerate() {
            if let Some(r) = dense.iter().position(|&d| d == i) {
                let mut per_slot: Vec<Vec<(usize, f64)>> = vec![Vec::new(); self.slots];
                for &(j, a) in &row.linear {
                    per_slot[j / k].push((at(j), a));
                }
                for (n, mut terms) in per_slot.into_iter().enumerate() {
                    terms.push((y(r, n), -1.0));
                    if n > 0 {
                        terms.push((y(r, n - 1), 1.0));
                    }
                    c.rows.push(ConvexRow::linear(terms, 0.0));
                }
                let last = vec![(y(r, self.slots - 1), 1.0)];
                c.rows.push(ConvexRow::linear(last, row.constant));
                continue;
            }
            c.rows.push(ConvexRow {
                constant: row.constant,
                linear: remap(&row.linear),
                squares: row
                    .squares
                    .iter()
                    .map(|sq| Square {
                        weight: sq.weight,
                        parts: sq.parts.iter().map(|(t, b)| (remap(t), *b)).collect(),
                    })
                    .collect(),
                logs: row
                    .logs
                    .iter()
                    .map(|l| LogTerm {
                        var: at(l.var),
                        ..*l
                    })
                    .collect(),
            });
        }
        c
    }

    /// [`BandedProgram::solve`] for a program whose rows are all local.
    fn solve_local(&self, settings: &BandedSettings) -> BandedSolution {
        let m = self.rows.len();
        let x = vec![0.0; self.variables()];
        let mut lin = self.linearise(&x);
        if lin.c.iter().any(|c| !c.is_finite()) {
            return self.ended(x, BandedStatus::NumericalError, 0);
        }
        let s = lin
            .c
            .iter()
            .map(|c| (-c).max(INITIAL_SLACK_FLOOR))
            .collect();
        let mut pt = Point {
            x,
            s,
            z: vec![INITIAL_MULTIPLIER; m],
        };
        let dual_scale = self.linear.iter().fold(1.0_f64, |a, v| a.max(v.abs()));
        let assembly = self.assembly();
        // The best point so far and its residual.
        let mut best: (f64, Vec<f64>) = (f64::INFINITY, pt.x.clone());
        let (mut ended, mut iterations) = (BandedStatus::MaxIterations, settings.max_iterations);
        let mut improved_at = 0;
        for iteration in 0..settings.max_iterations {
            let res = self.residuals(&pt, &lin, dual_scale);
            if res.worst <= settings.tolerance {
                return self.ended(pt.x, BandedStatus::Solved, iteration);
            }
            if res.worst < 0.5 * best.0 {
                improved_at = iteration;
            }
            if res.worst < best.0 {
                best = (res.worst, pt.x.clone());
            }
            let near = best.0 <= ALMOST_SOLVED_SHARE * settings.tolerance;
            let stalled = near && iteration >= improved_at + STAGNATION_WINDOW;
            let next = if stalled {
                None
            } else {
                self.advance(&mut pt, &lin, &res, &assembly, settings.tolerance)
            };
            let Some(next) = next else {
                let status = if stalled {
                    BandedStatus::MaxIterations
                } else {
                    BandedStatus::NumericalError
                };
                (ended, iterations) = (status, iteration);
                break;
            };
            lin = next;
        }
        if best.0 <= ALMOST_SOLVED_SHARE * settings.tolerance {
            ended = BandedStatus::AlmostSolved;
        }
        self.ended(best.1, ended, iterations)
    }

    /// The residuals at `pt`: dual `grad f + J' z` (zero at the fixed variables), primal
    /// `c + s`, the mean complementarity, and the largest of the three measures (the dual one
    /// per `dual_scale`, the objective's largest linear coefficient and at least 1).
    fn residuals(&self, pt: &Point, lin: &Linearisation, dual_scale: f64) -> Residuals {
        let mut r_d = self.objective_gradient(&pt.x);
        for (g, zi) in lin.grads().zip(&pt.z) {
            for &(j, a) in g {
                r_d[j] += zi * a;
            }
        }
        for (j, _) in self.fixed.iter().enumerate().filter(|(_, f)| **f) {
            r_d[j] = 0.0;
        }
        let r_p: Vec<f64> = lin.c.iter().zip(&pt.s).map(|(c, s)| c + s).collect();
        let mu = dot_dense(&pt.s, &pt.z) / pt.s.len().max(1) as f64;
        let worst = max_abs(&r_p).max(max_abs(&r_d) / dual_scale).max(mu);
        Residuals {
            r_d,
            r_p,
            mu,
            worst,
        }
    }

    /// One predictor-corrector iteration from `pt` (moved in place); the linearisation at the
    /// new point, or `None` when the factorisation fails or the step stalls.
    fn advance(
        &self,
        pt: &mut Point,
        lin: &Linearisation,
        res: &Residuals,
        assembly: &Assembly,
        tolerance: f64,
    ) -> Option<Linearisation> {
        let m = pt.s.len();
        let newton = self.newton_matrix(pt, lin, assembly)?;
        // Predictor (target 0), then the corrector with Mehrotra's centring.
        let target: Vec<f64> = pt.s.iter().zip(&pt.z).map(|(s, z)| -s * z).collect();
        let aff = newton.direction(pt, lin, res, &target);
        let a_p = step_to_boundary(&pt.s, &aff.ds);
        let a_d = step_to_boundary(&pt.z, &aff.dz);
        let mu_aff = (0..m)
            .map(|i| (pt.s[i] + a_p * aff.ds[i]) * (pt.z[i] + a_d * aff.dz[i]))
            .sum::<f64>()
            / m.max(1) as f64;
        let sigma = (mu_aff / res.mu).clamp(0.0, 1.0).powi(3);
        // The centring target never drops below a share of the tolerance: where the rows'
        // curvature keeps the primal residual behind, complementarity far below it only ruins
        // the conditioning of the next factorisation.
        let mu_target = (sigma * res.mu).max(MU_FLOOR_SHARE * tolerance);
        let target: Vec<f64> = (0..m)
            .map(|i| mu_target - pt.s[i] * pt.z[i] - aff.ds[i] * aff.dz[i])
            .collect();
        let d = newton.direction(pt, lin, res, &target);
        let mut a_p = step_to_boundary(&pt.s, &d.ds);
        let a_d = step_to_boundary(&pt.z, &d.dz);
        // Stay inside the logarithms' domain.
        let moved =
            |a: f64| -> Vec<f64> { pt.x.iter().zip(&d.dx).map(|(x, dx)| x + a * dx).collect() };
        let mut x_new = moved(a_p);
        let mut next = self.linearise(&x_new);
        while next.c.iter().any(|c| !c.is_finite()) && a_p >= STALLED_STEP {
            a_p *= 0.5;
            x_new = moved(a_p);
            next = self.linearise(&x_new);
        }
        if a_p < STALLED_STEP && a_d < STALLED_STEP || next.c.iter().any(|c| !c.is_finite()) {
            return None;
        }
        pt.x = x_new;
        for i in 0..m {
            pt.s[i] += a_p * d.ds[i];
            pt.z[i] += a_d * d.dz[i];
        }
        Some(next)
    }

    fn ended(&self, x: Vec<f64>, status: BandedStatus, iterations: usize) -> BandedSolution {
        BandedSolution {
            x,
            status,
            iterations,
        }
    }

    /// Where every row's Hessian and gradient products land in the [`Band`] of the reduced
    /// Newton matrix, in the order [`BandedProgram::newton_matrix`] adds them: per row the
    /// pairs of each square's parts, its logarithms' diagonal entries, then the pairs of its
    /// gradient's terms (one per variable of [`ConvexRow::variables`], in its order).
    fn assembly(&self) -> Assembly {
        // Only the shape matters for positions.
        let band = Band {
            k: self.k,
            slots: self.slots,
            data: Vec::new(),
        };
        let place = |j: usize| (j / self.k, j % self.k);
        let mut positions = Vec::new();
        let mut start = Vec::with_capacity(self.rows.len() + 1);
        let mut vars = Vec::new();
        for row in &self.rows {
            start.push(positions.len());
            for sq in &row.squares {
                for (t, _) in &sq.parts {
                    for &(i, _) in t {
                        positions.extend(t.iter().map(|&(j, _)| band.position(place(i), place(j))));
                    }
                }
            }
            positions.extend(
                row.logs
                    .iter()
                    .map(|l| band.position(place(l.var), place(l.var))),
            );
            vars.clear();
            vars.extend(row.variables());
            for &i in &vars {
                positions.extend(vars.iter().map(|&j| band.position(place(i), place(j))));
            }
        }
        start.push(positions.len());
        Assembly { positions, start }
    }

    /// The reduced Newton matrix `P + sum z_i H_i + J' Z S^-1 J` (all rows local), factored.
    fn newton_matrix<'a>(
        &'a self,
        pt: &Point,
        lin: &Linearisation,
        assembly: &Assembly,
    ) -> Option<Newton<'a>> {
        let k = self.k;
        let mut band = Band::zeros(self.slots, k);
        for (n, m) in self.quadratic.iter().enumerate() {
            for (d, v) in band.diag_mut(n).iter_mut().zip(m) {
                *d += v;
            }
        }
        for (i, row) in self.rows.iter().enumerate() {
            let mut at = assembly.positions[assembly.start[i]..assembly.start[i + 1]].iter();
            let mut add = |v: f64| band.add_at(*at.next().expect("an assembly position"), v);
            let z = pt.z[i];
            for sq in &row.squares {
                let w = 2.0 * z * sq.weight;
                for (t, _) in &sq.parts {
                    for &(_, a) in t {
                        let wa = w * a;
                        t.iter().for_each(|&(_, b)| add(wa * b));
                    }
                }
            }
            for l in &row.logs {
                let arg = 1.0 + l.alpha * pt.x[l.var];
                add(z * l.coef * l.alpha * l.alpha / (arg * arg));
            }
            let (g, w) = (lin.grad(i), z / pt.s[i]);
            for &(_, a) in g {
                let wa = w * a;
                g.iter().for_each(|&(_, b)| add(wa * b));
            }
        }
        band.fix(&self.fixed);
        let mut reg = REGULARISATION;
        let mut factor = band.factor(reg);
        for _ in 0..MAX_REGULARISATION_RETRIES {
            if factor.is_some() {
                break;
            }
            reg *= REGULARISATION_GROWTH;
            factor = band.factor(reg);
        }
        Some(Newton {
            program: self,
            factor: factor?,
        })
    }

    /// The same program for Clarabel (the fallback when this method fails, and the check of
    /// its answers): the variables are the block `x`, in order; a row with one square and a
    /// negative constant is a second-order cone, a linear row a nonnegative one, and any other
    /// row gets one helper per square (`h >= ||A x + b||^2`, a rotated cone) and per
    /// logarithm (`exp(t) <= 1 + alpha x`, an exponential cone).
    pub fn to_conic(&self) -> (ConicProblem, VarBlock) {
        let mut p = ConicProblem::new();
        let x = p.add_block("x", self.variables());
        let k = self.k;
        for (j, &c) in self.linear.iter().enumerate() {
            if c != 0.0 {
                p.minimize_linear(x.at(j), c);
            }
        }
        for (n, m) in self.quadratic.iter().enumerate() {
            if m.iter().any(|v| *v != 0.0) {
                let vars: Vec<Var> = (0..k).map(|i| x.at(n * k + i)).collect();
                p.minimize_quadratic_form(&vars, m);
            }
        }
        for (j, _) in self.fixed.iter().enumerate().filter(|(_, f)| **f) {
            p.zero(Affine::new(&[(x.at(j), 1.0)], 0.0));
        }
        let vars = |terms: &[(usize, f64)], factor: f64| -> Vec<(Var, f64)> {
            terms.iter().map(|&(j, a)| (x.at(j), factor * a)).collect()
        };
        for row in &self.rows {
            if row.is_linear() {
                p.nonneg(Affine::new(&vars(&row.linear, -1.0), -row.constant));
                continue;
            }
            let single_cone = row.linear.is_empty()
                && row.logs.is_empty()
                && row.squares.len() == 1
                && row.constant < 0.0;
            if single_cone {
                let sq = &row.squares[0];
                let parts: Vec<Vec<(Var, f64)>> =
                    sq.parts.iter().map(|(t, _)| vars(t, 1.0)).collect();
                let affine: Vec<Affine> = parts
                    .iter()
                    .zip(&sq.parts)
                    .map(|(t, (_, b))| Affine::new(t, *b))
                    .collect();
                p.soc(
                    Affine::constant((-row.constant / sq.weight).sqrt()),
                    &affine,
                );
                continue;
            }
            // -c(x) >= 0 with helpers for the squares and the logarithms.
            let mut terms = vars(&row.linear, -1.0);
            let helpers = p.add_block("h", row.squares.len() + row.logs.len());
            for (m, sq) in row.squares.iter().enumerate() {
                let h = helpers.at(m);
                // h >= ||u||^2:  ||(2 u, h - 1)|| <= h + 1.
                let parts: Vec<Vec<(Var, f64)>> =
                    sq.parts.iter().map(|(t, _)| vars(t, 2.0)).collect();
                let mut affine: Vec<Affine> = parts
                    .iter()
                    .zip(&sq.parts)
                    .map(|(t, (_, b))| Affine::new(t, 2.0 * b))
                    .collect();
                let h_only = [(h, 1.0)];
                affine.push(Affine::new(&h_only, -1.0));
                p.soc(Affine::new(&h_only, 1.0), &affine);
                terms.push((h, -sq.weight));
            }
            for (l, log) in row.logs.iter().enumerate() {
                let t = helpers.at(row.squares.len() + l);
                p.exp_le(
                    Affine::new(&[(t, 1.0)], 0.0),
                    Affine::new(&[(x.at(log.var), log.alpha)], 1.0),
                );
                terms.push((t, log.coef));
            }
            p.nonneg(Affine::new(&terms, -row.constant));
        }
        (p, x)
    }
}

/// A factored reduced Newton matrix.
struct Newton<'a> {
    program: &'a BandedProgram,
    factor: BandFactor,
}

impl Newton<'_> {
    /// The Newton direction for the complementarity target `target`.
    fn direction(
        &self,
        pt: &Point,
        lin: &Linearisation,
        res: &Residuals,
        target: &[f64],
    ) -> Direction {
        let (r_d, r_p) = (&res.r_d, &res.r_p);
        let p = self.program;
        let m = p.rows.len();
        // rhs = -r_d - J' S^-1 (w + Z r_p)
        let mut rhs: Vec<f64> = r_d.iter().map(|v| -v).collect();
        let weights: Vec<f64> = (0..m)
            .map(|i| (target[i] + pt.z[i] * r_p[i]) / pt.s[i])
            .collect();
        for (g, w) in lin.grads().zip(&weights) {
            for &(j, a) in g {
                rhs[j] -= a * w;
            }
        }
        for (j, f) in p.fixed.iter().enumerate() {
            if *f {
                rhs[j] = 0.0;
            }
        }
        let dx = self.factor.solve(&rhs);
        let jdx: Vec<f64> = lin.grads().map(|g| dot(g, &dx)).collect();
        let ds: Vec<f64> = (0..m).map(|i| -r_p[i] - jdx[i]).collect();
        let dz: Vec<f64> = (0..m)
            .map(|i| (target[i] + pt.z[i] * r_p[i] + pt.z[i] * jdx[i]) / pt.s[i])
            .collect();
        Direction { dx, ds, dz }
    }
}

fn dot_dense(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a, x| a.max(x.abs()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A chain of 2-D points, each within `r` of its neighbour, pulled toward targets: the
    /// solution of min sum ||x_n - t_n||^2 under ||x_{n+1} - x_n|| <= r, x_0 = 0, checked
    /// for feasibility and for the first-order conditions through a perturbation test.
    #[test]
    fn chain_with_distance_rows_is_solved_to_its_optimum() {
        let slots = 20;
        let mut p = BandedProgram::new(slots, 2);
        p.fix(0);
        p.fix(1);
        for n in 1..slots {
            let target = (n as f64 * 0.3, (n as f64).sin());
            p.minimize_linear(2 * n, -2.0 * target.0);
            p.minimize_linear(2 * n + 1, -2.0 * target.1);
            p.minimize_quadratic_form(n, &[2.0, 0.0, 0.0, 2.0]);
        }
        for n in 0..slots - 1 {
            let parts = vec![
                (vec![(2 * n + 2, 1.0), (2 * n, -1.0)], 0.0),
                (vec![(2 * n + 3, 1.0), (2 * n + 1, -1.0)], 0.0),
            ];
            p.add_row(ConvexRow::norm_le(parts, 0.2).scaled(1.0 / 0.04));
        }
        // A dense row: the x coordinates sum to at most 10.
        p.add_row(ConvexRow::linear(
            (0..slots).map(|n| (2 * n, 1.0)).collect(),
            -10.0,
        ));
        let sol = p.solve(&BandedSettings::default());
        assert_eq!(sol.status, BandedStatus::Solved);
        for row in p.rows() {
            assert!(
                row.value(&sol.x) <= 1e-8,
                "row broken: {}",
                row.value(&sol.x)
            );
        }
        let f0 = p.objective(&sol.x);
        // No feasible point nearby is better: shrink random moves into the feasible set.
        for trial in 0..200 {
            let mut y = sol.x.clone();
            for (j, v) in y.iter_mut().enumerate().skip(2) {
                *v += 1e-3 * (((trial * 31 + j * 17) % 13) as f64 - 6.0) / 6.0;
            }
            let feasible = p.rows().iter().all(|r| r.value(&y) <= 0.0);
            if feasible {
                assert!(p.objective(&y) >= f0 - 1e-9, "a better feasible point");
            }
        }
    }

    /// A dense row (all slots) at the optimum: `min -sum x` over the simplex `sum x <= 1`,
    /// `x >= 0`, whose optimal value is -1 (any point of the face).
    #[test]
    fn a_dense_row_is_met_and_binds_at_the_optimum() {
        let slots = 30;
        let mut p = BandedProgram::new(slots, 1);
        for j in 0..slots {
            p.minimize_linear(j, -1.0);
            p.add_row(ConvexRow::linear(vec![(j, -1.0)], 0.0));
        }
        p.add_row(ConvexRow::linear(
            (0..slots).map(|j| (j, 1.0)).collect(),
            -1.0,
        ));
        let sol = p.solve(&BandedSettings::default());
        assert_eq!(sol.status, BandedStatus::Solved);
        assert!(
            (p.objective(&sol.x) + 1.0).abs() < 1e-7,
            "{}",
            p.objective(&sol.x)
        );
        assert!(sol.x.iter().all(|&x| x >= -1e-9));
    }

    /// A logarithm row: `min x^2` under `ln(1 + 2 x) >= 1`, whose optimum is `(e - 1) / 2`;
    /// and Clarabel on the same program ([`BandedProgram::to_conic`]) agrees.
    #[test]
    fn a_logarithm_row_binds_where_it_should_and_clarabel_agrees() {
        let mut p = BandedProgram::new(1, 1);
        p.minimize_quadratic_form(0, &[2.0]);
        p.add_row(ConvexRow {
            constant: 1.0,
            logs: vec![LogTerm {
                var: 0,
                coef: 1.0,
                alpha: 2.0,
            }],
            ..ConvexRow::default()
        });
        let sol = p.solve(&BandedSettings::default());
        assert_eq!(sol.status, BandedStatus::Solved);
        let want = (std::f64::consts::E - 1.0) / 2.0;
        assert!((sol.x[0] - want).abs() < 1e-7, "{} vs {want}", sol.x[0]);
        let (conic, x) = p.to_conic();
        let c = conic.solve(&crate::solve::conic::ConicSettings::default());
        assert!(c.is_usable());
        assert!(
            (c.value(x.at(0)) - want).abs() < 1e-6,
            "Clarabel: {}",
            c.value(x.at(0))
        );
    }

    /// A dense row that is not linear cannot be chained: the method says so (the joint step
    /// then hands the program to Clarabel) instead of dropping the row's curvature.
    #[test]
    fn a_dense_nonlinear_row_is_refused_not_dropped() {
        let slots = 5;
        let mut p = BandedProgram::new(slots, 1);
        let parts = vec![(vec![(0, 1.0), (slots - 1, 1.0)], 0.0)];
        p.add_row(ConvexRow::norm_le(parts, 1.0));
        let sol = p.solve(&BandedSettings::default());
        assert_eq!(sol.status, BandedStatus::NumericalError);
        assert_eq!(sol.iterations, 0);
    }
}
