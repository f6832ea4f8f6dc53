//! The joint trust-region step of the `eh-aware` method: all powers and both routes move at
//! once (docs/eh-aware.md, "The joint trust-region step").
//!
//! Block ascent cannot make a move that needs two blocks at once: a slot that must keep
//! feeding D can only fly farther from D if its power rises at the same time, and the power
//! can only rise where another slot's falls. The joint step sees those moves. With zeta
//! EH-tight (eliminated) and the transmitting slots `A` (secrecy rate > 0) fixed, it solves
//! one convex program in the scaled change `delta` of every slot's `(P_S, P_J, q_S, q_J)`,
//! with the banded interior-point method of [`crate::solve::banded`] (every row touches one
//! slot or two neighbours, apart from the two budgets; Clarabel solves the same rows where
//! that method fails, [`JointSolvers`]):
//!
//! - **objective**: the quadratic model `sum_{n in A} g_n' delta_n + (1/2) delta_n' H_n^- delta_n`
//!   of `sum_n [I_M(zeta*) - I_E_max]` — gradient and Hessian by central differences of the
//!   link model's slot value (`LinkModel::eh_tight_secrecy_from_gains`), the Hessian's
//!   positive eigenvalues dropped so that the model is concave;
//! - **constraints, all conservative** (every point the program allows is feasible for (P1)
//!   with zeta*): budgets and peaks (linear), speed, landing and zone (squared distances,
//!   exact), the safety distance linearised (`||e||^2 + 2 e'(dq_S - dq_J) >= D^2`, an inner
//!   approximation because `||.||^2` is convex), and EH through a concave lower bound of each
//!   received-power term, tight at the current point:
//!   `P u^(-a) >= V0 (1 + ln(P / P0) - a (u - u0) / u0)` with `u = ||q - w_D||^2 + H^2`,
//!   `a = alpha / 2`, `V0 = P0 u0^(-a)`: one smooth concave row per slot (for Clarabel an
//!   exponential cone for each logarithm and a rotated second-order cone for each `u`);
//! - **trust region** `|delta_i| <= rho` in scaled units (positions per
//!   `position_scale`, `V T / 100` at every N; powers per `max(P0, POWER_SCALE_FLOOR P_bar)`).
//!
//! Every row is scaled so that its values are of order 1 (per its bound, budget, or the EH
//! bound's current value): the banded method's tolerances are in those units. A **window**
//! ([`joint_step_in`], [`PolishSettings::window`]) restricts the step to a run of slots; the
//! others are constants of the program (the mode search's trials).
//!
//! [`polish`] runs the classical trust-region loop: a step is accepted when the true ASR rises
//! (by more than [`super::MIN_GAIN_BPS_HZ`]) and the audit passes; `rho` grows after a
//! step that gained at least 3/4 of the model's prediction and shrinks after a poor or rejected
//! one. The model need not be a bound: only the acceptance test guards the ASR.

use crate::design::Design;
use crate::geom::Vec2;
use crate::link::{LinkModel, Scheme};
use crate::mission::Mission;
use crate::plan::context::Planning;
use crate::plan::executor::{AcceptRule, Iterate, TrustRegion, Verdict};
use crate::plan::route::RouteConstraints;
use crate::plan_file::history::{Block, HistoryEntry, PlanStatus, StepStatus};
use crate::solve::banded::{
    BandedProgram, BandedSettings, BandedStatus, ConvexRow, LogTerm, Square,
};
use crate::solve::conic::ConicSettings;
use nalgebra::{DMatrix, SymmetricEigen};
use std::ops::Range;
use std::time::Instant;

/// Central-difference step in scaled units.
pub(crate) const FD_STEP: f64 = 1e-4;
/// Powers are scaled by `max(P0, POWER_SCALE_FLOOR * P_bar)`.
pub(crate) const POWER_SCALE_FLOOR: f64 = 0.05;
/// Initial, smallest and largest trust-region radius (scaled units).
pub(crate) const RHO_START: f64 = 0.5;
pub(crate) const RHO_MIN: f64 = 1e-6;
pub(crate) const RHO_MAX: f64 = 4.0;
/// A received-power term smaller than this share of the EH need is bounded below by 0.
const NEGLIGIBLE_TERM: f64 = 1e-9;

/// The layout of one slot's scaled variables: the design's, and with several eavesdroppers
/// the epigraph variable `t` of the largest eavesdropper rate.
#[derive(Debug, Clone, Copy)]
struct Layout {
    has_jammer: bool,
    epigraph: bool,
}

impl Layout {
    /// The design's variables of a slot: powers and positions.
    fn design_vars(self) -> usize {
        if self.has_jammer {
            6
        } else {
            3
        }
    }
    fn per_slot(self) -> usize {
        self.design_vars() + usize::from(self.epigraph)
    }
    /// The epigraph variable: the change of the slot's largest eavesdropper rate.
    fn t(self) -> Option<usize> {
        self.epigraph.then(|| self.design_vars())
    }
    fn p_s(self) -> usize {
        0
    }
    fn p_j(self) -> Option<usize> {
        self.has_jammer.then_some(1)
    }
    fn q_s(self) -> usize {
        if self.has_jammer {
            2
        } else {
            1
        }
    }
    fn q_j(self) -> Option<usize> {
        self.has_jammer.then_some(4)
    }
}

/// Positions are scaled by the distance flown at full speed in this share of the mission
/// (`V T / 100`: one slot's move at N = 100). The scale does not shrink with the slot length:
/// a slot's model is as good over a length at every N, so a trust region reaches as far at
/// N = 1000 as at N = 100 (scaled by the slot's move, the loop needed about N / 100 times as
/// many steps to move a route as far).
pub(crate) const POSITION_SCALE_SHARE: f64 = 0.01;

/// The length of one scaled position unit ([`POSITION_SCALE_SHARE`]).
pub(crate) fn position_scale(planning: &Planning) -> f64 {
    let mission = planning.mission;
    mission.geometry.max_speed * mission.time.duration_s * POSITION_SCALE_SHARE
}

/// How far a position can move within the trust region `rho` (the box's half diagonal, in
/// length units; positions are scaled by `scale`).
fn reach(rho: f64, scale: f64) -> f64 {
    rho * scale * std::f64::consts::SQRT_2
}

/// One slot's point and scales.
struct SlotPoint {
    x0: Vec<f64>,
    scale: Vec<f64>,
}

fn slot_point(planning: &Planning, layout: Layout, design: &Design, n: usize) -> SlotPoint {
    let mission = planning.mission;
    let position = position_scale(planning);
    let floor_s = POWER_SCALE_FLOOR * mission.source.average_power_mw;
    let floor_j = POWER_SCALE_FLOOR * mission.jammer.average_power_mw;
    let mut x0 = vec![design.p_s_mw()[n]];
    let mut scale = vec![design.p_s_mw()[n].max(floor_s)];
    if layout.has_jammer {
        x0.push(design.p_j_mw()[n]);
        scale.push(design.p_j_mw()[n].max(floor_j));
    }
    x0.extend([design.q_s()[n].x, design.q_s()[n].y]);
    scale.extend([position, position]);
    if layout.has_jammer {
        x0.extend([design.q_j()[n].x, design.q_j()[n].y]);
        scale.extend([position, position]);
    }
    SlotPoint { x0, scale }
}

/// Which part of a slot's value [`value_at_offset`] gives.
#[derive(Debug, Clone, Copy, PartialEq)]
enum SlotTerm {
    /// `I_M(zeta*) - I_E_max`.
    Secrecy,
    /// `I_M(zeta*)` alone.
    Main,
    /// Disc `k`'s worst-case eavesdropper rate alone.
    Eve(usize),
}

/// The slot value `I_M(zeta*) - I_E_max` (unclipped), or one of its terms (`term`), at scaled
/// offset `delta`; `None` where EH fails.
fn value_at_offset(
    planning: &Planning,
    scheme: Scheme,
    layout: Layout,
    (n, sp): (usize, &SlotPoint),
    q_j_fixed: Vec2,
    delta: &[f64],
    term: SlotTerm,
) -> Option<f64> {
    let v = |i: usize| sp.x0[i] + sp.scale[i] * delta[i];
    let p_s = v(layout.p_s());
    let p_j = layout.p_j().map_or(0.0, v);
    let q_s = Vec2::new(v(layout.q_s()), v(layout.q_s() + 1));
    let q_j = layout
        .q_j()
        .map_or(q_j_fixed, |i| Vec2::new(v(i), v(i + 1)));
    let g = planning.slot_gains(n, q_s, q_j);
    let link = &planning.link;
    let (secrecy, zeta) = link.eh_tight_secrecy_from_gains(scheme, p_s, p_j, &g)?;
    Some(match term {
        SlotTerm::Secrecy => secrecy,
        SlotTerm::Main => link.main_rate_from_gains(scheme, p_s, p_j, zeta, g.h_sd, g.h_jd),
        SlotTerm::Eve(k) => {
            let (h_se, h_je) = g.eve_pairs().nth(k).expect("a disc of the mission");
            link.eve_rate_from_gains(scheme, p_s, p_j, h_se, h_je)
        }
    })
}

/// Gradient and concave part of the Hessian of the slot value at the point (scaled units), by
/// central differences; `None` when EH fails at a stencil point.
pub fn concave_model(
    value: impl Fn(&[f64]) -> Option<f64>,
    k: usize,
) -> Option<(Vec<f64>, DMatrix<f64>)> {
    let h = FD_STEP;
    let at = |moves: &[(usize, f64)]| {
        let mut d = vec![0.0; k];
        for &(i, s) in moves {
            d[i] += s;
        }
        value(&d)
    };
    let f0 = at(&[])?;
    let mut g = vec![0.0; k];
    let mut hess = DMatrix::zeros(k, k);
    let (mut fp, mut fm) = (vec![0.0; k], vec![0.0; k]);
    for i in 0..k {
        fp[i] = at(&[(i, h)])?;
        fm[i] = at(&[(i, -h)])?;
        g[i] = (fp[i] - fm[i]) / (2.0 * h);
        hess[(i, i)] = (fp[i] - 2.0 * f0 + fm[i]) / (h * h);
        // The mixed partial from the two diagonal points and the axis points already
        // evaluated (second order, like the four-point stencil, with two evaluations less).
        for j in 0..i {
            let fpp = at(&[(i, h), (j, h)])?;
            let fmm = at(&[(i, -h), (j, -h)])?;
            let c = (fpp - fp[i] - fp[j] + 2.0 * f0 - fm[i] - fm[j] + fmm) / (2.0 * h * h);
            hess[(i, j)] = c;
            hess[(j, i)] = c;
        }
    }
    let eig = SymmetricEigen::new(hess);
    let clipped = eig.eigenvalues.map(|l| l.min(0.0));
    let concave =
        &eig.eigenvectors * DMatrix::from_diagonal(&clipped) * eig.eigenvectors.transpose();
    Some((g, concave))
}

/// The convex quadratic model of `value` at the point (its value, gradient and the Hessian's
/// positive eigenpairs, by the central differences of [`concave_model`] of `-value`).
fn convex_model(value: impl Fn(&[f64]) -> Option<f64>, k: usize) -> Option<ConvexModel> {
    let neg = |d: &[f64]| value(d).map(|v| -v);
    let f0 = value(&vec![0.0; k])?;
    let (g, h) = concave_model(neg, k)?;
    let eig = SymmetricEigen::new(-h);
    let pairs = (0..k)
        .filter(|&i| eig.eigenvalues[i] > 0.0)
        .map(|i| {
            (
                eig.eigenvalues[i],
                eig.eigenvectors.column(i).iter().copied().collect(),
            )
        })
        .collect();
    Some(ConvexModel {
        value: f0,
        gradient: g.iter().map(|x| -x).collect(),
        curvature: pairs,
    })
}

/// `value + gradient' d + (1/2) sum_i lambda_i (v_i' d)^2`, `lambda_i > 0`.
struct ConvexModel {
    value: f64,
    gradient: Vec<f64>,
    curvature: Vec<(f64, Vec<f64>)>,
}

/// Which slots the joint step's objective counts.
#[derive(Debug, Clone, PartialEq)]
pub enum ActiveSet {
    /// The slots whose secrecy rate is > 0 at the current point; the loop maximises the true
    /// ASR.
    Transmitting,
    /// The marked slots, whatever their rate; the loop maximises `(1/N) sum_marked (I_M -
    /// I_E_max)` (the mode search's trial of a transmitting/energy-only pattern).
    Slots(Vec<bool>),
}

impl ActiveSet {
    /// The value the loop maximises (bits/s/Hz).
    pub fn objective(&self, planning: &Planning, scheme: Scheme, design: &Design) -> f64 {
        match self {
            ActiveSet::Transmitting => planning.asr(scheme, design),
            ActiveSet::Slots(mask) => {
                (0..design.slots())
                    .filter(|&n| mask[n])
                    .map(|n| planning.smooth_secrecy(scheme, n, &design.slot(n)))
                    .sum::<f64>()
                    / design.slots() as f64
            }
        }
    }
}

/// The solvers of a joint step: the banded interior-point method, then Clarabel on the same
/// program where the first does not solve it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointSolvers {
    pub banded: BandedSettings,
    pub conic: ConicSettings,
}

impl Default for JointSolvers {
    /// The banded method's defaults; Clarabel without iterative refinement (a joint step's
    /// solution is only a proposal that the true ASR and the audit judge).
    fn default() -> Self {
        JointSolvers {
            banded: BandedSettings::default(),
            conic: ConicSettings {
                refine: false,
                ..ConicSettings::default()
            },
        }
    }
}

/// The settings of a [`polish`] run.
#[derive(Debug, Clone)]
pub struct PolishSettings {
    pub max_steps: usize,
    /// A step is accepted when it raises the objective by more than this (bits/s/Hz).
    pub min_gain: f64,
    /// The loop stops when the model predicts less than this (bits/s/Hz).
    pub stop_gain: f64,
    pub audit_tolerance: f64,
    /// The solvers of every joint step.
    pub solvers: JointSolvers,
    /// The slots that move (`None`: all).
    pub window: Option<Range<usize>>,
}

/// The concave lower bound of one received-power term `P g(u)`, `g(u) = beta_bar u^(-a)`,
/// `u = ||q - w_D||^2 + H^2`, expanded at `(P0, u0)`:
/// `P g(u) >= V0 (1 + ln(P / P0) - a (u - u0) / u0)` with `V0 = P0 g(u0)`.
///
/// Proof: `P g(u) = exp(z)` with `z = ln P + ln beta_bar - a ln u`; `exp(z) >= exp(z0) (1 + z -
/// z0)` (tangent of a convex function), and `1 + z - z0` only decreases when `ln u` is replaced
/// by its tangent `ln u0 + (u - u0) / u0 >= ln u` (concavity of `ln`). Tight at `(P0, u0)`. In
/// the program `ln(P / P0)` is a variable `t` under `exp(t) <= P / P0` and `u` a variable `w`
/// over `||q - w_D||^2 + H^2`; both can only lower the bound, so it stays a lower bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReceivedTermBound {
    /// `V0 = P0 g(u0)` (mW).
    pub(crate) v0: f64,
    /// `u0`, the squared distance at the expansion point.
    pub u0: f64,
    /// `a = alpha / 2`.
    pub a: f64,
}

impl ReceivedTermBound {
    /// The bound of a term whose gain at `u0` is `gain_u0` (the planning gain; for the mean
    /// channel `beta_bar u0^(-a)`, for which the bound is proved).
    pub fn new(link: &LinkModel, p0: f64, u0: f64, gain_u0: f64) -> ReceivedTermBound {
        ReceivedTermBound {
            v0: p0 * gain_u0,
            u0,
            a: 0.5 * link.path_loss_exponent,
        }
    }

    /// The bound as `constant + coef_t t + coef_w w` with `t = ln(P / P0)`, `w = u`.
    pub(crate) fn coefficients(&self) -> (f64, f64, f64) {
        (
            self.v0 * (1.0 + self.a),
            self.v0,
            -self.a * self.v0 / self.u0,
        )
    }

    /// The bound's value at power ratio `P / P0` and squared distance `u` (mW).
    pub fn value(&self, power_ratio: f64, u: f64) -> f64 {
        let (c, ct, cw) = self.coefficients();
        c + ct * power_ratio.ln() + cw * u
    }
}

/// The outcome of one joint step.
pub struct JointStep {
    /// The candidate design (zeta EH-tight), when the program was solved.
    pub candidate: Option<Design>,
    /// The model's predicted gain in the ASR (bits/s/Hz).
    pub predicted_gain_bps_hz: f64,
    /// The solver's status (the banded method's, or Clarabel's where it took over).
    pub status: StepStatus,
}

/// The program of one joint step under construction: the scaled change `delta` of every
/// slot's variables about the current point, variable `n k + i` the `i`-th of slot `n`
/// ([`Layout`]). Every row is scaled so that its values are of order 1 (the banded
/// solver's tolerances are in those units).
struct JointProgram<'a> {
    planning: &'a Planning<'a>,
    mission: &'a Mission,
    link: LinkModel,
    scheme: Scheme,
    design: &'a Design,
    layout: Layout,
    points: Vec<SlotPoint>,
    /// Per slot, the discs contending for its largest eavesdropper rate
    /// ([`Planning::contending_discs`]); the epigraph holds them where there are several.
    contenders: Vec<Vec<usize>>,
    /// The slots that move; the others stay as they are (constants of the program).
    window: Range<usize>,
    p: BandedProgram,
}

/// Per slot, the concave quadratic model (gradient, Hessian) of a slot in the objective.
type SlotModels = Vec<Option<(Vec<f64>, DMatrix<f64>)>>;

/// One coordinate of a position as sparse terms and a constant.
type Coordinate = (Vec<(usize, f64)>, f64);

impl<'a> JointProgram<'a> {
    fn new(
        planning: &'a Planning<'a>,
        scheme: Scheme,
        design: &'a Design,
        window: Range<usize>,
    ) -> JointProgram<'a> {
        let mission = planning.mission;
        let n_slots = design.slots();
        let contenders: Vec<Vec<usize>> = (0..n_slots)
            .map(|n| planning.contending_discs(scheme, n, &design.slot(n)))
            .collect();
        let layout = Layout {
            has_jammer: scheme.has_jammer(),
            epigraph: window.clone().any(|n| contenders[n].len() > 1),
        };
        let points = (0..n_slots)
            .map(|n| slot_point(planning, layout, design, n))
            .collect();
        JointProgram {
            planning,
            mission,
            link: planning.link,
            scheme,
            design,
            layout,
            points,
            contenders,
            p: BandedProgram::new(window.len(), layout.per_slot()),
            window,
        }
    }

    /// The variable `i` of slot `n` (in the window).
    fn var(&self, n: usize, i: usize) -> usize {
        debug_assert!(self.window.contains(&n));
        (n - self.window.start) * self.layout.per_slot() + i
    }

    fn slots(&self) -> usize {
        self.points.len()
    }

    /// The position of slot `n` whose x coordinate is variable `i` of the slot, relative to
    /// `origin`: `(x, y)` as coordinates.
    fn position(&self, n: usize, i: usize, origin: Vec2) -> [Coordinate; 2] {
        let sp = &self.points[n];
        let moves = self.window.contains(&n);
        [0, 1].map(|c| {
            let terms = if moves {
                vec![(self.var(n, i + c), sp.scale[i + c])]
            } else {
                Vec::new()
            };
            (terms, sp.x0[i + c] - origin[c])
        })
    }

    /// The objective over the active slots: each slot's concave quadratic model. With several
    /// eavesdroppers, the main rate's concave model minus the epigraph variable `t` of the
    /// largest eavesdropper rate, over one convex row per disc
    /// ([`JointProgram::add_eve_epigraph`]).
    fn add_objective(&mut self, active: &ActiveSet) -> SlotModels {
        let k = self.layout.design_vars();
        let per_slot = self.layout.per_slot();
        let mut models = Vec::with_capacity(self.slots());
        for n in 0..self.slots() {
            let sp = &self.points[n];
            let q_j_fixed = self.design.q_j()[n];
            let (planning, scheme, layout) = (self.planning, self.scheme, self.layout);
            let term_value = |term: SlotTerm| {
                move |delta: &[f64]| {
                    value_at_offset(planning, scheme, layout, (n, sp), q_j_fixed, delta, term)
                }
            };
            let value = term_value(SlotTerm::Secrecy);
            let in_objective = self.window.contains(&n)
                && match active {
                    ActiveSet::Transmitting => value(&vec![0.0; k]).is_some_and(|v| v > 0.0),
                    ActiveSet::Slots(mask) => mask[n],
                };
            let contending = &self.contenders[n];
            let (model, eves) = match (in_objective, contending.len() > 1) {
                (false, _) => (None, None),
                (true, false) => (concave_model(value, k), None),
                (true, true) => {
                    // A slot without every model (EH fails at a stencil point) stays out.
                    let eves: Option<Vec<ConvexModel>> = contending
                        .iter()
                        .map(|&d| convex_model(term_value(SlotTerm::Eve(d)), k))
                        .collect();
                    match eves {
                        Some(eves) => (concave_model(term_value(SlotTerm::Main), k), Some(eves)),
                        None => (None, None),
                    }
                }
            };
            match (&model, &eves, layout.t()) {
                (Some(_), Some(eves), _) => self.add_eve_epigraph(n, eves),
                // A moving slot outside the objective has no use for its epigraph variable.
                (_, _, Some(t)) if self.window.contains(&n) => {
                    let v = self.var(n, t);
                    self.p.fix(v);
                }
                _ => {}
            }
            if let Some((g, h)) = &model {
                for (i, gi) in g.iter().enumerate() {
                    self.p.minimize_linear(self.var(n, i), -gi);
                }
                let m: Vec<f64> = (0..per_slot)
                    .flat_map(|i| (0..per_slot).map(move |j| (i, j)))
                    .map(|(i, j)| if i < k && j < k { -h[(i, j)] } else { 0.0 })
                    .collect();
                self.p.minimize_quadratic_form(n - self.window.start, &m);
            }
            models.push(model);
        }
        models
    }

    /// Slot `n`'s epigraph of its largest eavesdropper rate: `t >= e_k - e_max` for every
    /// disc `k`, `e_k` its convex quadratic model (`e_max` the largest at the current point,
    /// so `t = 0` there), and `t` in the objective.
    fn add_eve_epigraph(&mut self, n: usize, eves: &[ConvexModel]) {
        let t = self.var(n, self.layout.t().expect("an epigraph variable"));
        let e_max = eves
            .iter()
            .map(|e| e.value)
            .fold(f64::NEG_INFINITY, f64::max);
        self.p.minimize_linear(t, 1.0);
        for e in eves {
            let mut terms: Vec<(usize, f64)> = e
                .gradient
                .iter()
                .enumerate()
                .map(|(i, &g)| (self.var(n, i), g))
                .collect();
            terms.push((t, -1.0));
            let mut row = ConvexRow::linear(terms, e.value - e_max);
            for (lambda, v) in &e.curvature {
                let part: Vec<(usize, f64)> = v
                    .iter()
                    .enumerate()
                    .map(|(i, &c)| (self.var(n, i), c))
                    .collect();
                row.squares.push(Square {
                    weight: 0.5 * lambda,
                    parts: vec![(part, 0.0)],
                });
            }
            self.p.add_row(row);
        }
    }

    /// The trust region `|delta_i| <= rho` (for a power intersected with `0 <= P <= P_hat`,
    /// `P_hat` relaxed to the current value if over: one pair of rows per variable, each per
    /// the box's width), and the launch slot's positions fixed.
    fn add_box(&mut self, rho: f64) {
        let m = self.mission;
        let mut peaks = vec![(self.layout.p_s(), m.source.peak_power_mw)];
        if let Some(i) = self.layout.p_j() {
            peaks.push((i, m.jammer.peak_power_mw));
        }
        for n in self.window.clone() {
            for i in 0..self.layout.design_vars() {
                let v = self.var(n, i);
                let is_position = i >= self.layout.q_s();
                let (mut lo, mut hi) = (-rho, rho);
                if let Some(&(_, peak)) = peaks.iter().find(|(k, _)| *k == i) {
                    let (x0, s) = (self.points[n].x0[i], self.points[n].scale[i]);
                    lo = lo.max(-x0 / s);
                    hi = hi.min((peak.max(x0) - x0) / s);
                }
                if (n == 0 && is_position) || hi <= lo {
                    self.p.fix(v);
                    continue;
                }
                let per_width = 1.0 / (hi - lo);
                self.p
                    .add_row(ConvexRow::linear(vec![(v, -1.0)], lo).scaled(per_width));
                self.p
                    .add_row(ConvexRow::linear(vec![(v, 1.0)], -hi).scaled(per_width));
            }
        }
    }

    /// The power budgets, each relaxed to the current total if over (per the budget).
    fn add_budgets(&mut self) {
        let m = self.mission;
        let mut rows = vec![(self.layout.p_s(), m.source.average_power_mw)];
        if let Some(i) = self.layout.p_j() {
            rows.push((i, m.jammer.average_power_mw));
        }
        let n_slots = self.slots();
        for (i, average) in rows {
            let mut budget_terms = Vec::with_capacity(n_slots);
            let mut current = 0.0;
            for n in 0..n_slots {
                let (x0, s) = (self.points[n].x0[i], self.points[n].scale[i]);
                current += x0;
                if self.window.contains(&n) {
                    budget_terms.push((self.var(n, i), s));
                }
            }
            let budget = (average * n_slots as f64).max(current);
            let row = ConvexRow::linear(budget_terms, current - budget);
            self.p
                .add_row(row.scaled(1.0 / budget.max(f64::MIN_POSITIVE)));
        }
    }

    /// Routes: speed, landing and zone, exact (no EH discs: EH is [`Self::add_eh`]); each row
    /// per its squared bound.
    fn add_routes(&mut self) {
        let m = self.mission;
        let mut routes = vec![(
            self.layout.q_s(),
            m.source.start,
            m.source.end,
            self.design.q_s(),
        )];
        if let Some(i) = self.layout.q_j() {
            routes.push((i, m.jammer.start, m.jammer.end, self.design.q_j()));
        }
        let n_slots = self.slots();
        let no_disc = vec![f64::INFINITY; n_slots];
        let step = m.step();
        let origin = Vec2::new(0.0, 0.0);
        for (i, start, end, route) in routes {
            let rc = RouteConstraints::new(
                start,
                end,
                step,
                m.geometry.destination,
                m.geometry.zone_radius,
                &no_disc,
                route.to_vec(),
                None,
            );
            for n in 0..n_slots {
                // Move n: from slot n to slot n + 1, or to the landing site; a move between
                // two slots outside the window stays as it is.
                if !self.window.contains(&n) && !self.window.contains(&(n + 1)) {
                    continue;
                }
                let from = self.position(n, i, origin);
                let to = if n + 1 < n_slots {
                    self.position(n + 1, i, origin)
                } else {
                    [(Vec::new(), rc.end.x), (Vec::new(), rc.end.y)]
                };
                let parts = to
                    .into_iter()
                    .zip(from)
                    .map(|((mut t, bt), (f, bf))| {
                        t.extend(f.into_iter().map(|(j, a)| (j, -a)));
                        (t, bt - bf)
                    })
                    .collect();
                let bound = rc.move_bound[n];
                self.p
                    .add_row(ConvexRow::norm_le(parts, bound).scaled(1.0 / (bound * bound)));
                if n > 0 && self.window.contains(&n) && rc.radius[n].is_finite() {
                    let r = rc.radius[n];
                    let parts = self.position(n, i, rc.center).to_vec();
                    self.p
                        .add_row(ConvexRow::norm_le(parts, r).scaled(1.0 / (r * r)));
                }
            }
        }
    }

    /// The safety distance, linearised (an inner approximation), relaxed to the current value;
    /// left out in a slot where no point of the trust region `rho` can break it.
    fn add_safety(&mut self, rho: f64) {
        let (Some(j), true) = (self.layout.q_j(), self.scheme.has_jammer()) else {
            return;
        };
        let i = self.layout.q_s();
        let s = position_scale(self.planning);
        let safety = self.mission.geometry.safety_distance;
        for n in self.window.clone().filter(|&n| n >= 1) {
            let e = self.design.q_s()[n] - self.design.q_j()[n];
            let need = (safety * safety).min(e.norm_squared());
            // |2 e' (dq_S - dq_J)| <= 2 ||e|| * 2 * reach over the trust region.
            if e.norm_squared() - 4.0 * e.norm() * reach(rho, s) > need {
                continue;
            }
            // -(||e||^2 - need + 2 e' (dq_S - dq_J)) <= 0.
            let terms = vec![
                (self.var(n, i), -2.0 * e.x * s),
                (self.var(n, i + 1), -2.0 * e.y * s),
                (self.var(n, j), 2.0 * e.x * s),
                (self.var(n, j + 1), 2.0 * e.y * s),
            ];
            let row = ConvexRow::linear(terms, need - e.norm_squared());
            self.p
                .add_row(row.scaled(1.0 / (safety * safety).max(f64::MIN_POSITIVE)));
        }
    }

    /// The received-power terms EH bounds: `(slot, power variable, position variable, bound)`.
    fn eh_terms(&self) -> Vec<(usize, usize, usize, ReceivedTermBound)> {
        let need_mw = self.link.eh_power_needed_mw();
        let h2 = self.link.altitude * self.link.altitude;
        let w_d = self.mission.geometry.destination;
        let mut terms = Vec::new();
        for n in self.window.clone() {
            let sp = &self.points[n];
            let mut pairs = vec![(self.layout.p_s(), self.layout.q_s())];
            if let (Some(pj), Some(qj)) = (self.layout.p_j(), self.layout.q_j()) {
                pairs.push((pj, qj));
            }
            for (pi, qi) in pairs {
                let q = Vec2::new(sp.x0[qi], sp.x0[qi + 1]);
                let u0 = (q - w_d).norm_squared() + h2;
                let gain = self.planning.harvest_gain(n, u0);
                let bound = ReceivedTermBound::new(&self.link, sp.x0[pi], u0, gain);
                if bound.v0 > NEGLIGIBLE_TERM * need_mw.max(0.0) && sp.x0[pi] > 0.0 {
                    terms.push((n, pi, qi, bound));
                }
            }
        }
        terms
    }

    /// EH through the concave lower bound of each received-power term, per slot
    /// `sum_terms [c + c_t ln(P / P0) + c_w (||q - w_D||^2 + H^2)] >= need`, as a row per the
    /// bound's value at the current point.
    fn add_eh(&mut self) {
        let need_mw = self.link.eh_power_needed_mw();
        let h2 = self.link.altitude * self.link.altitude;
        let w_d = self.mission.geometry.destination;
        let n_slots = self.slots();
        let mut rows: Vec<ConvexRow> = vec![ConvexRow::default(); n_slots];
        // Per slot, the bound's value at the current point: the sum of its terms' V0.
        let mut current = vec![0.0; n_slots];
        for (n, pi, qi, bound) in self.eh_terms() {
            let sp = &self.points[n];
            let (c, ct, cw) = bound.coefficients();
            let row = &mut rows[n];
            row.constant -= c + cw * h2;
            row.logs.push(LogTerm {
                var: self.var(n, pi),
                coef: ct,
                alpha: sp.scale[pi] / sp.x0[pi],
            });
            row.squares.push(Square {
                weight: -cw,
                parts: self.position(n, qi, w_d).to_vec(),
            });
            current[n] += bound.v0;
        }
        for (n, mut row) in rows.into_iter().enumerate() {
            if row.logs.is_empty() {
                continue;
            }
            // Relaxed to the current value where the design meets EH only to rounding.
            row.constant += need_mw.min(current[n]);
            self.p.add_row(row.scaled(1.0 / current[n]));
        }
    }

    /// Solve (the banded interior-point method; Clarabel on the same program where it fails),
    /// and read the candidate design and the model's predicted gain.
    fn solve(self, models: &SlotModels, solvers: &JointSolvers) -> JointStep {
        let banded = self.p.solve(&solvers.banded);
        let banded_status = match banded.status {
            BandedStatus::Solved => Some(StepStatus::Banded),
            BandedStatus::AlmostSolved => Some(StepStatus::BandedAlmostSolved),
            BandedStatus::MaxIterations | BandedStatus::NumericalError => None,
        };
        let (x, status) = if let Some(status) = banded_status {
            (banded.x, status)
        } else {
            let (problem, block) = self.p.to_conic();
            let sol = problem.solve(&solvers.conic);
            let status = StepStatus::from(sol.status);
            if !sol.is_usable() {
                return JointStep {
                    candidate: None,
                    predicted_gain_bps_hz: 0.0,
                    status,
                };
            }
            let x = (0..block.len()).map(|j| sol.value(block.at(j))).collect();
            (x, status)
        };
        let k = self.layout.per_slot();
        let lo = self.window.start;
        let delta = |n: usize, i: usize| x[(n - lo) * k + i];
        let mut predicted = 0.0;
        let vars = self.layout.design_vars();
        for (n, model) in models.iter().enumerate() {
            if let Some((gr, h)) = model {
                let dv: Vec<f64> = (0..vars).map(|i| delta(n, i)).collect();
                for i in 0..vars {
                    predicted += gr[i] * dv[i];
                    for j in 0..vars {
                        predicted += 0.5 * dv[i] * h[(i, j)] * dv[j];
                    }
                }
                if let (Some(t), true) = (self.layout.t(), self.contenders[n].len() > 1) {
                    predicted -= delta(n, t);
                }
            }
        }
        let layout = self.layout;
        let mut cand = self.design.clone();
        for n in self.window.clone() {
            let sp = &self.points[n];
            let v = |i: usize| sp.x0[i] + sp.scale[i] * delta(n, i);
            cand.p_s_mw_mut()[n] = v(layout.p_s()).max(0.0);
            if let Some(i) = layout.p_j() {
                cand.p_j_mw_mut()[n] = v(i).max(0.0);
            }
            if n > 0 {
                cand.q_s_mut()[n] = Vec2::new(v(layout.q_s()), v(layout.q_s() + 1));
                if let Some(i) = layout.q_j() {
                    cand.q_j_mut()[n] = Vec2::new(v(i), v(i + 1));
                }
            }
        }
        self.planning.set_eh_tight_psr(self.scheme, &mut cand);
        JointStep {
            candidate: Some(cand),
            predicted_gain_bps_hz: predicted / self.slots() as f64,
            status,
        }
    }
}

/// One joint trust-region step of radius `rho` from `design` (zeta EH-tight).
pub fn joint_step(
    planning: &Planning,
    scheme: Scheme,
    design: &Design,
    active: &ActiveSet,
    rho: f64,
    solvers: &JointSolvers,
) -> JointStep {
    joint_step_in(
        planning,
        scheme,
        design,
        active,
        rho,
        solvers,
        0..design.slots(),
    )
}

/// [`joint_step`] moving only the slots of `window` (the others stay as they are).
pub fn joint_step_in(
    planning: &Planning,
    scheme: Scheme,
    design: &Design,
    active: &ActiveSet,
    rho: f64,
    solvers: &JointSolvers,
    window: Range<usize>,
) -> JointStep {
    let mut program = JointProgram::new(planning, scheme, design, window);
    let models = program.add_objective(active);
    program.add_box(rho);
    program.add_budgets();
    program.add_routes();
    program.add_safety(rho);
    program.add_eh();
    program.solve(&models, solvers)
}

/// The note of a joint step that was not kept.
fn joint_note(rho: f64, verdict: &Verdict, value: f64) -> String {
    let mut note = format!("trust radius {rho:.3e}");
    match verdict {
        Verdict::Accepted => {}
        Verdict::NoCandidate => note.push_str("; no solution, previous iterate kept"),
        Verdict::BreaksAudit(_) => note.push_str(&format!(
            "; rejected: objective would be {value:.6}, audit fails"
        )),
        Verdict::NotBetter => note.push_str(&format!("; rejected: objective would be {value:.6}")),
    }
    note
}

/// The trust-region loop from `design` (feasible, zeta EH-tight), maximising `active`'s
/// objective: at most `settings.max_steps` joint steps, each recorded in `history` (when
/// given) as block "joint"; returns the end design and whether the loop converged (trust
/// region below `RHO_MIN` or predicted gain below `stop_gain`), or `SolverFailure` when the
/// trust region collapsed on solves that gave no usable solution (the design is then the last
/// good iterate).
pub fn polish(
    planning: &Planning,
    scheme: Scheme,
    design: Design,
    active: &ActiveSet,
    settings: &PolishSettings,
    mut history: Option<(&mut Vec<HistoryEntry>, usize, &str)>,
) -> (Design, PlanStatus) {
    let objective = |_: &LinkModel, d: &Design| active.objective(planning, scheme, d);
    let rule = AcceptRule::improves(settings.min_gain);
    let tol = settings.audit_tolerance;
    let mut it = Iterate::new(planning, scheme, design, tol, rule, objective);
    let mut region = TrustRegion::new(RHO_START, RHO_MAX);
    for _ in 0..settings.max_steps {
        let t = Instant::now();
        let rho = region.rho;
        let window = settings.window.clone().unwrap_or(0..it.design.slots());
        let step = joint_step_in(
            planning,
            scheme,
            &it.design,
            active,
            rho,
            &settings.solvers,
            window,
        );
        let failed = step.candidate.is_none();
        let predicted = step.predicted_gain_bps_hz;
        let judged = it.judge(step.candidate, objective);
        if judged.verdict.accepted() {
            region.accepted(judged.value - judged.previous, predicted);
        } else {
            region.rejected();
        }
        if let Some((h, iteration, start_note)) = history.as_mut() {
            let note = format!(
                "{start_note}; {}",
                joint_note(rho, &judged.verdict, judged.value)
            );
            let accepted = judged.verdict.accepted();
            h.push(it.entry(*iteration, Block::Joint, step.status, t, accepted, note));
        }
        if region.rho < RHO_MIN && failed {
            return (it.design, PlanStatus::SolverFailure);
        }
        if region.rho < RHO_MIN || (!failed && predicted >= 0.0 && predicted < settings.stop_gain) {
            return (it.design, PlanStatus::Converged);
        }
    }
    (it.design, PlanStatus::MaxIterations)
}
