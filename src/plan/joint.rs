//! The joint trust-region step of the `eh-aware` method: all powers and both routes move at
//! once (docs/derivation.md, "The joint trust-region step").
//!
//! Block ascent cannot make a move that needs two blocks at once: a slot that must keep
//! feeding D can only fly farther from D if its power rises at the same time, and the power
//! can only rise where another slot's falls. The joint step sees those moves. With zeta
//! EH-tight (eliminated) and the transmitting slots `A` (secrecy rate > 0) fixed, it solves
//! one convex program (Clarabel) in the scaled change `delta` of every slot's `(P_S, P_J,
//! q_S, q_J)`:
//!
//! - **objective**: the quadratic model `sum_{n in A} g_n' delta_n + (1/2) delta_n' H_n^- delta_n`
//!   of `sum_n [I_M(zeta*) - I_E_max]` — gradient and Hessian by central differences of the
//!   link model's slot value (`LinkModel::eh_tight_secrecy_from_gains`), the Hessian's
//!   positive eigenvalues dropped so that the model is concave;
//! - **constraints, all conservative** (every point the program allows is feasible for (P1)
//!   with zeta*): budgets and peaks (linear), speed, landing and zone (second-order cones,
//!   exact), the safety distance linearised (`||e||^2 + 2 e'(dq_S - dq_J) >= D^2`, an inner
//!   approximation because `||.||^2` is convex), and EH through a concave lower bound of each
//!   received-power term, tight at the current point:
//!   `P u^(-a) >= V0 (1 + ln(P / P0) - a (u - u0) / u0)` with `u = ||q - w_D||^2 + H^2`,
//!   `a = alpha / 2`, `V0 = P0 u0^(-a)` (exponential cone for the logarithm, rotated
//!   second-order cone for `u`);
//! - **trust region** `|delta_i| <= rho` in scaled units (positions per `d_tilde`, powers per
//!   `max(P0, POWER_SCALE_FLOOR P_bar)`).
//!
//! [`polish`] runs the classical trust-region loop: a step is accepted when the true ASR rises
//! (by more than [`super::eh_aware::MIN_GAIN_BPS_HZ`]) and the audit passes; `rho` grows after a
//! step that gained at least 3/4 of the model's prediction and shrinks after a poor or rejected
//! one. The model need not be a bound: only the acceptance test guards the ASR.

use super::conic::{Affine, ConicProblem, ConicSettings, Var, VarBlock};
use super::trajectory::RouteConstraints;
use super::{HistoryEntry, PlanStatus};
use crate::audit::audit;
use crate::design::Design;
use crate::link::{LinkModel, Scheme};
use crate::mission::{Mission, Vec2};
use nalgebra::{DMatrix, SymmetricEigen};
use std::time::Instant;

/// Central-difference step in scaled units.
pub const FD_STEP: f64 = 1e-4;
/// Powers are scaled by `max(P0, POWER_SCALE_FLOOR * P_bar)`.
pub const POWER_SCALE_FLOOR: f64 = 0.05;
/// Initial, smallest and largest trust-region radius (scaled units).
pub const RHO_START: f64 = 0.5;
pub const RHO_MIN: f64 = 1e-6;
pub const RHO_MAX: f64 = 4.0;
/// A received-power term smaller than this share of the EH need is bounded below by 0.
const NEGLIGIBLE_TERM: f64 = 1e-9;

/// The layout of one slot's scaled variables.
#[derive(Debug, Clone, Copy)]
struct Layout {
    has_jammer: bool,
}

impl Layout {
    fn per_slot(self) -> usize {
        if self.has_jammer {
            6
        } else {
            3
        }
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

/// One slot's point and scales.
struct SlotPoint {
    x0: Vec<f64>,
    scale: Vec<f64>,
}

fn slot_point(mission: &Mission, layout: Layout, design: &Design, n: usize) -> SlotPoint {
    let step = mission.step();
    let floor_s = POWER_SCALE_FLOOR * mission.source.average_power_mw;
    let floor_j = POWER_SCALE_FLOOR * mission.jammer.average_power_mw;
    let mut x0 = vec![design.p_s_mw[n]];
    let mut scale = vec![design.p_s_mw[n].max(floor_s)];
    if layout.has_jammer {
        x0.push(design.p_j_mw[n]);
        scale.push(design.p_j_mw[n].max(floor_j));
    }
    x0.extend([design.q_s[n].x, design.q_s[n].y]);
    scale.extend([step, step]);
    if layout.has_jammer {
        x0.extend([design.q_j[n].x, design.q_j[n].y]);
        scale.extend([step, step]);
    }
    SlotPoint { x0, scale }
}

/// The slot value `I_M(zeta*) - I_E_max` (unclipped) at scaled offset `delta`, or `None` where
/// EH fails.
fn slot_value(
    link: &LinkModel,
    scheme: Scheme,
    layout: Layout,
    sp: &SlotPoint,
    q_j_fixed: Vec2,
    delta: &[f64],
) -> Option<f64> {
    let v = |i: usize| sp.x0[i] + sp.scale[i] * delta[i];
    let p_s = v(layout.p_s());
    let p_j = layout.p_j().map_or(0.0, v);
    let q_s = Vec2::new(v(layout.q_s()), v(layout.q_s() + 1));
    let q_j = layout
        .q_j()
        .map_or(q_j_fixed, |i| Vec2::new(v(i), v(i + 1)));
    let g = link.slot_gains(q_s, q_j);
    link.eh_tight_secrecy_from_gains(scheme, p_s, p_j, &g)
        .map(|(value, _)| value)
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
    for i in 0..k {
        let fp = at(&[(i, h)])?;
        let fm = at(&[(i, -h)])?;
        g[i] = (fp - fm) / (2.0 * h);
        hess[(i, i)] = (fp - 2.0 * f0 + fm) / (h * h);
        for j in 0..i {
            let fpp = at(&[(i, h), (j, h)])?;
            let fpm = at(&[(i, h), (j, -h)])?;
            let fmp = at(&[(i, -h), (j, h)])?;
            let fmm = at(&[(i, -h), (j, -h)])?;
            let c = (fpp - fpm - fmp + fmm) / (4.0 * h * h);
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
    pub fn objective(&self, link: &LinkModel, scheme: Scheme, design: &Design) -> f64 {
        match self {
            ActiveSet::Transmitting => design.asr(link, scheme),
            ActiveSet::Slots(mask) => {
                design
                    .slot_iter()
                    .zip(mask)
                    .filter(|(_, &m)| m)
                    .map(|(s, _)| link.smooth_secrecy_rate(scheme, &s))
                    .sum::<f64>()
                    / design.slots() as f64
            }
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
    /// Clarabel's settings for every joint solve.
    pub conic: ConicSettings,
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
    pub v0: f64,
    /// `u0`, the squared distance at the expansion point.
    pub u0: f64,
    /// `a = alpha / 2`.
    pub a: f64,
}

impl ReceivedTermBound {
    pub fn new(link: &LinkModel, p0: f64, u0: f64) -> ReceivedTermBound {
        ReceivedTermBound {
            v0: p0 * link.mean_gain_for_squared_distance(u0),
            u0,
            a: 0.5 * link.path_loss_exponent,
        }
    }

    /// The bound as `constant + coef_t t + coef_w w` with `t = ln(P / P0)`, `w = u`.
    pub fn coefficients(&self) -> (f64, f64, f64) {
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
    /// Clarabel's status.
    pub status: String,
}

/// One joint trust-region step of radius `rho` from `design` (zeta EH-tight).
pub fn joint_step(
    mission: &Mission,
    scheme: Scheme,
    design: &Design,
    active: &ActiveSet,
    rho: f64,
    conic: &ConicSettings,
) -> JointStep {
    let link = LinkModel::new(mission);
    let layout = Layout {
        has_jammer: scheme.has_jammer(),
    };
    let k = layout.per_slot();
    let n_slots = design.slots();
    let points: Vec<SlotPoint> = (0..n_slots)
        .map(|n| slot_point(mission, layout, design, n))
        .collect();
    let mut p = ConicProblem::new();
    let d: VarBlock = p.add_block("delta", k * n_slots);
    let var = |n: usize, i: usize| d.at(n * k + i);
    // Objective over the transmitting slots.
    let mut models: Vec<Option<(Vec<f64>, DMatrix<f64>)>> = Vec::with_capacity(n_slots);
    for (n, sp) in points.iter().enumerate() {
        let value = |delta: &[f64]| slot_value(&link, scheme, layout, sp, design.q_j[n], delta);
        let in_objective = match active {
            ActiveSet::Transmitting => value(&vec![0.0; k]).is_some_and(|v| v > 0.0),
            ActiveSet::Slots(mask) => mask[n],
        };
        let model = if in_objective {
            concave_model(value, k)
        } else {
            None
        };
        if let Some((g, h)) = &model {
            let vars: Vec<Var> = (0..k).map(|i| var(n, i)).collect();
            for (i, v) in vars.iter().enumerate() {
                p.minimize_linear(*v, -g[i]);
            }
            let m: Vec<f64> = (0..k)
                .flat_map(|i| (0..k).map(move |j| (i, j)))
                .map(|(i, j)| -h[(i, j)])
                .collect();
            p.minimize_quadratic_form(&vars, &m);
        }
        models.push(model);
    }
    // Trust region and the launch slot.
    for n in 0..n_slots {
        for i in 0..k {
            let is_position = i >= layout.q_s();
            if n == 0 && is_position {
                p.zero(Affine::new(&[(var(n, i), 1.0)], 0.0));
                continue;
            }
            p.nonneg(Affine::new(&[(var(n, i), -1.0)], rho));
            p.nonneg(Affine::new(&[(var(n, i), 1.0)], rho));
        }
    }
    // Powers: 0 <= P <= P_hat and the budget, each relaxed to the current value if over.
    let mut power_rows = vec![(
        layout.p_s(),
        mission.source.peak_power_mw,
        mission.source.average_power_mw,
    )];
    if let Some(i) = layout.p_j() {
        power_rows.push((
            i,
            mission.jammer.peak_power_mw,
            mission.jammer.average_power_mw,
        ));
    }
    for &(i, peak, average) in &power_rows {
        let mut budget_terms = Vec::with_capacity(n_slots);
        let mut current = 0.0;
        for (n, sp) in points.iter().enumerate() {
            let (x0, s) = (sp.x0[i], sp.scale[i]);
            current += x0;
            p.nonneg(Affine::new(&[(var(n, i), s)], x0));
            p.nonneg(Affine::new(&[(var(n, i), -s)], peak.max(x0) - x0));
            budget_terms.push((var(n, i), -s));
        }
        let budget = (average * n_slots as f64).max(current);
        p.nonneg(Affine::new(&budget_terms, budget - current));
    }
    // Routes: speed, landing and zone, exact (no EH discs: EH is below).
    let g = &mission.geometry;
    let routes: Vec<(usize, Vec2, Vec2, &[Vec2])> = {
        let mut r = vec![(
            layout.q_s(),
            mission.source.start,
            mission.source.end,
            &design.q_s[..],
        )];
        if let Some(i) = layout.q_j() {
            r.push((i, mission.jammer.start, mission.jammer.end, &design.q_j[..]));
        }
        r
    };
    let no_disc = vec![f64::INFINITY; n_slots];
    for &(i, start, end, route) in &routes {
        let rc = RouteConstraints::new(
            start,
            end,
            mission.step(),
            g.destination,
            g.zone_radius,
            &no_disc,
            route.to_vec(),
            None,
        );
        let s = mission.step();
        for n in 0..n_slots {
            let (x, y) = (var(n, i), var(n, i + 1));
            // Move n: q[n] -> q[n+1] (or the landing site after the last slot).
            if n + 1 < n_slots {
                let (x1, y1) = (var(n + 1, i), var(n + 1, i + 1));
                let dq = route[n + 1] - route[n];
                p.soc(
                    Affine::constant(rc.move_bound[n]),
                    &[
                        Affine::new(&[(x1, s), (x, -s)], dq.x),
                        Affine::new(&[(y1, s), (y, -s)], dq.y),
                    ],
                );
            } else {
                let dq = end - route[n];
                p.soc(
                    Affine::constant(rc.move_bound[n]),
                    &[Affine::new(&[(x, -s)], dq.x), Affine::new(&[(y, -s)], dq.y)],
                );
            }
            if n > 0 {
                let off = route[n] - g.destination;
                p.soc(
                    Affine::constant(rc.radius[n]),
                    &[Affine::new(&[(x, s)], off.x), Affine::new(&[(y, s)], off.y)],
                );
            }
        }
    }
    // Safety distance, linearised (inner approximation), relaxed to the current value.
    if let (Some(j), true) = (layout.q_j(), scheme.has_jammer()) {
        let i = layout.q_s();
        let s = mission.step();
        for n in 1..n_slots {
            let e = design.q_s[n] - design.q_j[n];
            let need = (g.safety_distance * g.safety_distance).min(e.norm_squared());
            p.nonneg(Affine::new(
                &[
                    (var(n, i), 2.0 * e.x * s),
                    (var(n, i + 1), 2.0 * e.y * s),
                    (var(n, j), -2.0 * e.x * s),
                    (var(n, j + 1), -2.0 * e.y * s),
                ],
                e.norm_squared() - need,
            ));
        }
    }
    // EH through the concave lower bound of each received-power term.
    let need_mw = link.eh_power_needed_mw();
    let h2 = link.altitude * link.altitude;
    // (slot, power variable, position variable, bound)
    let mut eh_terms: Vec<(usize, usize, usize, ReceivedTermBound)> = Vec::new();
    for (n, sp) in points.iter().enumerate() {
        let mut pairs = vec![(layout.p_s(), layout.q_s())];
        if let (Some(pj), Some(qj)) = (layout.p_j(), layout.q_j()) {
            pairs.push((pj, qj));
        }
        for (pi, qi) in pairs {
            let q = Vec2::new(sp.x0[qi], sp.x0[qi + 1]);
            let u0 = (q - g.destination).norm_squared() + h2;
            let bound = ReceivedTermBound::new(&link, sp.x0[pi], u0);
            if bound.v0 > NEGLIGIBLE_TERM * need_mw.max(0.0) && sp.x0[pi] > 0.0 {
                eh_terms.push((n, pi, qi, bound));
            }
        }
    }
    let aux = p.add_block("eh", 2 * eh_terms.len());
    let mut by_slot: Vec<Vec<(Var, f64)>> = vec![Vec::new(); n_slots];
    let mut constant = vec![0.0; n_slots];
    // Per slot, the bound's value at the current point: the sum of its terms' V0.
    let mut current = vec![0.0; n_slots];
    for (m, &(n, pi, qi, bound)) in eh_terms.iter().enumerate() {
        let (t, w) = (aux.at(2 * m), aux.at(2 * m + 1));
        let sp = &points[n];
        // exp(t) <= P / P0 = 1 + (s / P0) delta_P.
        p.exp_le(
            Affine::new(&[(t, 1.0)], 0.0),
            Affine::new(&[(var(n, pi), sp.scale[pi] / sp.x0[pi])], 1.0),
        );
        // w - H^2 >= ||q - w_D||^2 (rotated cone): ||(2 (q - w_D), y - 1)|| <= y + 1.
        let s = sp.scale[qi];
        let off = Vec2::new(sp.x0[qi], sp.x0[qi + 1]) - g.destination;
        p.soc(
            Affine::new(&[(w, 1.0)], 1.0 - h2),
            &[
                Affine::new(&[(var(n, qi), 2.0 * s)], 2.0 * off.x),
                Affine::new(&[(var(n, qi + 1), 2.0 * s)], 2.0 * off.y),
                Affine::new(&[(w, 1.0)], -1.0 - h2),
            ],
        );
        let (c, ct, cw) = bound.coefficients();
        by_slot[n].push((t, ct));
        by_slot[n].push((w, cw));
        constant[n] += c;
        current[n] += bound.v0;
    }
    for n in 0..n_slots {
        // Relaxed to the current value where the design meets EH only to rounding.
        let rhs = need_mw.min(current[n]);
        if by_slot[n].is_empty() {
            continue;
        }
        p.nonneg(Affine::new(&by_slot[n], constant[n] - rhs));
    }
    let sol = p.solve(conic);
    let status = sol.status.to_string();
    if !sol.is_usable() {
        return JointStep {
            candidate: None,
            predicted_gain_bps_hz: 0.0,
            status,
        };
    }
    let delta = |n: usize, i: usize| sol.value(var(n, i));
    let mut predicted = 0.0;
    for (n, model) in models.iter().enumerate() {
        if let Some((gr, h)) = model {
            let dv: Vec<f64> = (0..k).map(|i| delta(n, i)).collect();
            for i in 0..k {
                predicted += gr[i] * dv[i];
                for j in 0..k {
                    predicted += 0.5 * dv[i] * h[(i, j)] * dv[j];
                }
            }
        }
    }
    let mut cand = design.clone();
    for (n, sp) in points.iter().enumerate() {
        let v = |i: usize| sp.x0[i] + sp.scale[i] * delta(n, i);
        cand.p_s_mw[n] = v(layout.p_s()).max(0.0);
        if let Some(i) = layout.p_j() {
            cand.p_j_mw[n] = v(i).max(0.0);
        }
        if n > 0 {
            cand.q_s[n] = Vec2::new(v(layout.q_s()), v(layout.q_s() + 1));
            if let Some(i) = layout.q_j() {
                cand.q_j[n] = Vec2::new(v(i), v(i + 1));
            }
        }
    }
    cand.set_eh_tight_psr(&link, scheme);
    JointStep {
        candidate: Some(cand),
        predicted_gain_bps_hz: predicted / n_slots as f64,
        status,
    }
}

/// The trust-region loop from `design` (feasible, zeta EH-tight), maximising `active`'s
/// objective: at most `settings.max_steps` joint steps, each recorded in `history` (when
/// given) as block "joint"; returns the end design and whether the loop converged (trust
/// region below [`RHO_MIN`] or predicted gain below `stop_gain`), or `SolverFailure` when the
/// trust region collapsed on solves that gave no usable solution (the design is then the last
/// good iterate).
pub fn polish(
    mission: &Mission,
    scheme: Scheme,
    design: Design,
    active: &ActiveSet,
    settings: &PolishSettings,
    mut history: Option<(&mut Vec<HistoryEntry>, usize, &str)>,
) -> (Design, PlanStatus) {
    let link = LinkModel::new(mission);
    let mut design = design;
    let mut value = active.objective(&link, scheme, &design);
    let mut rho = RHO_START;
    for _ in 0..settings.max_steps {
        let t = Instant::now();
        let step = joint_step(mission, scheme, &design, active, rho, &settings.conic);
        let failed = step.candidate.is_none();
        let predicted = step.predicted_gain_bps_hz;
        let mut accepted = false;
        let mut note = format!("trust radius {rho:.3e}");
        match step.candidate {
            None => {
                note.push_str("; no solution, previous iterate kept");
                rho *= 0.25;
            }
            Some(c) => {
                let v = active.objective(&link, scheme, &c);
                let ok = audit(mission, scheme, &c).passes(settings.audit_tolerance);
                let gain = v - value;
                if ok && gain > settings.min_gain {
                    design = c;
                    value = v;
                    accepted = true;
                    if gain >= 0.75 * predicted {
                        rho = (2.0 * rho).min(RHO_MAX);
                    } else if gain < 0.25 * predicted {
                        rho *= 0.5;
                    }
                } else {
                    note.push_str(&format!(
                        "; rejected: objective would be {v:.6}{}",
                        if ok { "" } else { ", audit fails" }
                    ));
                    rho *= 0.25;
                }
            }
        }
        if let Some((h, iteration, start_note)) = history.as_mut() {
            h.push(HistoryEntry {
                iteration: *iteration,
                block: "joint".into(),
                asr_bps_hz: design.asr(&link, scheme),
                objective_bps_hz: design.smooth_objective(&link, scheme),
                solver_status: step.status.clone(),
                seconds: t.elapsed().as_secs_f64(),
                accepted,
                note: format!("{start_note}; {note}"),
            });
        }
        if rho < RHO_MIN && failed {
            return (design, PlanStatus::SolverFailure);
        }
        if rho < RHO_MIN || (!failed && predicted >= 0.0 && predicted < settings.stop_gain) {
            return (design, PlanStatus::Converged);
        }
    }
    (design, PlanStatus::MaxIterations)
}
