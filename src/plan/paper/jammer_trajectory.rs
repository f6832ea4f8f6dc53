//! The jammer trajectory block of Algorithm 1 (the paper's P14, FUJ and GJT), with docs/model.md's
//! corrections, solved as one conic program with Clarabel. docs/algorithm1.md has the
//! derivation. With powers, zeta and the source route fixed, slot n contributes (nats)
//!
//! ```text
//! ln(1 + a / (b S^(-a') + 1)) - ln(1 + c / (d V^(-a') + 1)),   a' = alpha / 2,
//! S = ||q - w_D||^2 + H^2,  V = (||q - w_E_hat|| + R_E)^2 + H^2,
//! ```
//!
//! (the first term only in GJT, where the jamming hits D; in FUJ it does not depend on q).
//! In the log-variables `w = ln S`, `v = ln V` each term is a difference of softplus
//! functions `sp(x) = ln(1 + e^x)`:
//! - main: `ln(1+a) + sp(z1 - a' w) - sp(z2 - a' w)`, `z1 = ln(b / (1+a))`, `z2 = ln b`; it
//!   increases with S, so any `w` with `e^w <= S` bounds it below; `S(q)` is convex, so its
//!   tangent `S_lin(q) <= S(q)` and `e^w <= S_lin(q)` (an exponential cone) is an inner
//!   approximation; the convex `sp(z1 - a' w)` is replaced by its tangent at `w^k`, the concave
//!   `-sp(z2 - a' w)` is kept (a log-sum-exp epigraph, two exponential cones);
//! - eavesdropper: `-ln(1+c) - sp(z3 - a' v) + sp(z4 - a' v)`, `z3 = ln(d / (1+c))`,
//!   `z4 = ln d`; it decreases with V, so any `v` with `e^v >= V` bounds it below; `e^v` is
//!   convex, so `e^v >= e^(v^k) (1 + v - v^k)` and `V(q) <= e^(v^k) (1 + v - v^k)` (a
//!   second-order cone on `rho >= ||q - w_E_hat||`) is an inner approximation; the convex
//!   `sp(z4 - a' v)` is replaced by its tangent at `v^k`, the concave `-sp(z3 - a' v)` kept.
//!
//! Constraints: the route cones of [`crate::plan::route`]; EH (C15) bounds the true distance,
//! `||q - w_D||^2 + H^2 <= (F / (Psi_H - E))^(2/alpha)` (docs/model.md correction iii).

use super::source_trajectory::{route_objective_bps_hz, TrajectorySolve};
use crate::design::Design;
use crate::geom::Vec2;
use crate::link::{EveDisc, LinkModel, Scheme, SlotDesign};
use crate::plan::context::Planning;
use crate::plan::route::{
    sigmoid, slot_eh_disc_radius, slot_vars, softplus, Mover, RouteConstraints, Separation,
    NEGLIGIBLE_NATS,
};
use crate::solve::conic::{Affine, ConicProblem, ConicSettings, Var, VarBlock};

/// The main-link term of slot n (GJT, when both `a > 0` and `b > 0`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JammerMainTerm {
    /// `a`: main-link SNR without jamming.
    pub snr: f64,
    /// `b`: jamming-to-noise ratio at D per unit of `S^(-alpha/2)` (times zeta).
    pub jam_per_gain: f64,
    /// `w^k = ln S^k`.
    pub expansion_log_d2: f64,
    /// Tangent of `S(q)` at `q^k`: `S_lin(q) = grad'q + offset`.
    pub d2_gradient: Vec2,
    pub d2_offset: f64,
}

/// The eavesdropper term of slot n (when both `c > 0` and `d > 0`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JammerEveTerm {
    /// `c`: worst-case eavesdropper SNR without jamming.
    pub snr: f64,
    /// `d`: jamming-to-noise ratio per unit of `V^(-alpha/2)`.
    pub jam_per_gain: f64,
    /// `v^k = ln V^k`.
    pub expansion_log_d2: f64,
}

/// The per-slot data of the surrogate; a term is `None` when it does not depend on `q_J`,
/// and then `constant_nats` holds its (true) value.
#[derive(Debug, Clone, PartialEq)]
pub struct JammerSlot {
    pub main: Option<JammerMainTerm>,
    pub eve: Option<JammerEveTerm>,
    pub constant_nats: f64,
    /// The disc of `eve`: the one whose worst-case eavesdropper rate is the slot's largest.
    pub eve_disc: EveDisc,
    /// With several eavesdroppers, the other discs contending for the slot's largest
    /// eavesdropper rate ([`LinkModel::contending_discs`]) and their terms: the slot's
    /// eavesdropper term is the largest of all, through one epigraph variable.
    pub more_eves: Vec<(JammerEveTerm, EveDisc)>,
}

impl JammerMainTerm {
    fn z1(&self) -> f64 {
        (self.jam_per_gain / (1.0 + self.snr)).ln()
    }
    fn z2(&self) -> f64 {
        self.jam_per_gain.ln()
    }
    /// The surrogate as a function of `w`: `ln(1+a) + sp(z1 - a'w^k) - a' s1 (w - w^k) -
    /// sp(z2 - a'w)`, `s1 = sigmoid(z1 - a' w^k)`.
    pub fn surrogate(&self, w: f64, a: f64) -> f64 {
        let wk = self.expansion_log_d2;
        let x1 = self.z1() - a * wk;
        self.snr.ln_1p() + softplus(x1) - a * sigmoid(x1) * (w - wk) - softplus(self.z2() - a * w)
    }
    /// The maximiser of [`JammerMainTerm::surrogate`] over `w`: `w^k + ln(1+a)/a'`.
    pub fn peak(&self, a: f64) -> f64 {
        self.expansion_log_d2 + self.snr.ln_1p() / a
    }
}

impl JammerEveTerm {
    fn z3(&self) -> f64 {
        (self.jam_per_gain / (1.0 + self.snr)).ln()
    }
    fn z4(&self) -> f64 {
        self.jam_per_gain.ln()
    }
    /// The surrogate as a function of `v`: `-ln(1+c) - sp(z3 - a'v) + sp(z4 - a'v^k) -
    /// a' s4 (v - v^k)`, `s4 = sigmoid(z4 - a' v^k)`.
    pub fn surrogate(&self, v: f64, a: f64) -> f64 {
        let vk = self.expansion_log_d2;
        let x4 = self.z4() - a * vk;
        -self.snr.ln_1p() - softplus(self.z3() - a * v) + softplus(x4) - a * sigmoid(x4) * (v - vk)
    }
    /// The maximiser over `v`: `v^k - ln(1+c)/a'`.
    pub fn peak(&self, a: f64) -> f64 {
        self.expansion_log_d2 - self.snr.ln_1p() / a
    }
    /// The least `v` the linearised constraint allows for a squared distance `V`:
    /// `V <= e^(v^k)(1 + v - v^k)`.
    pub(crate) fn least_log(&self, v_true: f64) -> f64 {
        self.expansion_log_d2 - 1.0 + v_true * (-self.expansion_log_d2).exp()
    }
}

/// The variables of one eavesdropper term of a slot: `v = ln V`, `rho >= ||q - w_E_hat||`,
/// the log-sum-exp epigraph `t` and its helper.
#[derive(Debug, Clone, Copy)]
struct EveVars {
    v: Var,
    rho: Var,
    t: Var,
    h: Var,
}

/// The surrogate of the q_J block at an expansion point.
#[derive(Debug, Clone, PartialEq)]
pub struct JammerTrajectorySurrogate {
    pub scheme: Scheme,
    pub slots: Vec<JammerSlot>,
    pub route: RouteConstraints,
    pub half_alpha: f64,
    pub altitude: f64,
}

/// Slot `s`'s terms of the surrogate, expanded at its jammer position.
fn jammer_slot(link: &LinkModel, scheme: Scheme, s: &SlotDesign) -> JammerSlot {
    let a = 0.5 * link.path_loss_exponent;
    let h = link.altitude;
    let n0 = link.noise_mw;
    let g = link.slot_gains(s.q_s, s.q_j);
    let contending = link.contending_discs(scheme, s.p_s, s.p_j, &g);
    let disc = link.eves[contending[0]];
    let (h_sd, (h_se, _)) = (g.h_sd, g.eve_pair(contending[0]));
    let (_, r_j) = disc.worst_case_distances(s.q_s, s.q_j);
    let snr_d = s.zeta * s.p_s * h_sd / n0;
    // The jamming per unit of path gain at D (GJT only) and at E.
    let jam_d = link.destination_jamming_mw(scheme, s.p_j, s.zeta, link.beta_bar) / n0;
    let snr_e = s.p_s * h_se / n0;
    let jam_e = link.eve_jamming_mw(scheme, s.p_j, link.beta_bar) / n0;
    let mut constant_nats = 0.0;
    let d2 = link.squared_distance_at((s.q_j - link.destination).norm());
    // The main term lies in [ln(1 + a / (b H^-alpha + 1)), ln(1 + a)] (S >= H^2), the
    // eavesdropper's in [-ln(1 + c), -ln(1 + c / (d V_min^-alpha/2 + 1))] with
    // V_min = R_E^2 + H^2; a negligible range becomes its least value.
    let main_low = (snr_d / (jam_d * (h * h).powf(-a) + 1.0)).ln_1p();
    let v_min = link.squared_distance_at(disc.radius);
    let eve_high = -(snr_e / (jam_e * v_min.powf(-a) + 1.0)).ln_1p();
    let main = if snr_d > 0.0 && jam_d > 0.0 && snr_d.ln_1p() - main_low >= NEGLIGIBLE_NATS {
        let e = s.q_j - link.destination;
        Some(JammerMainTerm {
            snr: snr_d,
            jam_per_gain: jam_d,
            expansion_log_d2: d2.ln(),
            d2_gradient: 2.0 * e,
            d2_offset: d2 - 2.0 * e.dot(&s.q_j),
        })
    } else {
        // b = 0: ln(1 + a); a = 0: 0; else the least value.
        constant_nats += main_low;
        None
    };
    if contending.len() > 1 {
        let (eve, more_eves) =
            contending_eve_terms(link, s, &contending, jam_e, &mut constant_nats);
        return JammerSlot {
            main,
            eve,
            constant_nats,
            eve_disc: disc,
            more_eves,
        };
    }
    let eve = if snr_e > 0.0 && jam_e > 0.0 && eve_high + snr_e.ln_1p() >= NEGLIGIBLE_NATS {
        Some(JammerEveTerm {
            snr: snr_e,
            jam_per_gain: jam_e,
            expansion_log_d2: link.squared_distance_at(r_j).ln(),
        })
    } else {
        constant_nats -= snr_e.ln_1p();
        None
    };
    JammerSlot {
        main,
        eve,
        constant_nats,
        eve_disc: disc,
        more_eves: Vec::new(),
    }
}

/// The eavesdropper terms of a slot with several contending discs (`contending`, the largest
/// first): every disc's term where the jammer jams (`jam_e > 0`), none negligible-dropped
/// (their largest is one epigraph); without jamming no term depends on `q_J`, and the largest
/// of their constant values goes into `constant_nats`.
fn contending_eve_terms(
    link: &LinkModel,
    s: &SlotDesign,
    contending: &[usize],
    jam_e: f64,
    constant_nats: &mut f64,
) -> (Option<JammerEveTerm>, Vec<(JammerEveTerm, EveDisc)>) {
    let n0 = link.noise_mw;
    let g = link.slot_gains(s.q_s, s.q_j);
    let term = |k: usize| {
        let disc = link.eves[k];
        let (h_se, _) = g.eve_pair(k);
        let (_, r_j) = disc.worst_case_distances(s.q_s, s.q_j);
        let snr = s.p_s * h_se / n0;
        let term = JammerEveTerm {
            snr,
            jam_per_gain: jam_e,
            expansion_log_d2: link.squared_distance_at(r_j).ln(),
        };
        (term, disc)
    };
    let terms: Vec<(JammerEveTerm, EveDisc)> = contending.iter().map(|&k| term(k)).collect();
    if jam_e <= 0.0 || terms[0].0.snr <= 0.0 {
        *constant_nats -= terms.iter().map(|(t, _)| t.snr.ln_1p()).fold(0.0, f64::max);
        return (None, Vec::new());
    }
    let more = terms[1..]
        .iter()
        .copied()
        .filter(|(t, _)| t.snr > 0.0)
        .collect();
    (Some(terms[0].0), more)
}

impl JammerTrajectorySurrogate {
    /// The surrogate of `design`'s q_J block (FUJ or GJT), expanded at `design.q_j()`.
    pub fn new(planning: &Planning, scheme: Scheme, design: &Design) -> JammerTrajectorySurrogate {
        let mission = planning.mission;
        debug_assert!(scheme.has_jammer());
        let link = planning.link;
        let slots = design
            .slot_iter()
            .map(|s| jammer_slot(&link, scheme, &s))
            .collect();
        // EH (C15) bounds the true distance to D (docs/model.md, section 6, correction 3).
        let radius: Vec<f64> = design
            .slot_iter()
            .map(|s| slot_eh_disc_radius(&link, scheme, &s, Mover::Jammer))
            .collect();
        let zone = mission.geometry.zone_radius;
        let (a, h) = (0.5 * link.path_loss_exponent, link.altitude);
        JammerTrajectorySurrogate {
            scheme,
            slots,
            route: RouteConstraints::new(
                mission.jammer.start,
                mission.jammer.end,
                mission.step(),
                link.destination,
                zone,
                &radius,
                design.q_j().to_vec(),
                Some(Separation {
                    other: design.q_s().to_vec(),
                    expansion: design.q_j().to_vec(),
                    safety: mission.geometry.safety_distance,
                }),
            ),
            half_alpha: a,
            altitude: h,
        }
    }

    /// Slot n's surrogate at position q with the best slack values (nats); `-inf` where
    /// `S_lin(q) <= 0`.
    pub fn slot_surrogate_nats(&self, n: usize, q: Vec2) -> f64 {
        let s = &self.slots[n];
        let a = self.half_alpha;
        let mut value = s.constant_nats;
        if let Some(m) = &s.main {
            let s_lin = m.d2_gradient.dot(&q) + m.d2_offset;
            if s_lin <= 0.0 {
                return f64::NEG_INFINITY;
            }
            value += m.surrogate(s_lin.ln().min(m.peak(a)), a);
        }
        if let Some(e) = &s.eve {
            // The largest eavesdropper term is the least of the (negated) surrogates.
            let mut eve = f64::INFINITY;
            for (e, disc) in
                std::iter::once((e, &s.eve_disc)).chain(s.more_eves.iter().map(|(t, d)| (t, d)))
            {
                let r = disc.farthest_from(q);
                let v_true = r * r + self.altitude * self.altitude;
                eve = eve.min(e.surrogate(e.least_log(v_true).max(e.peak(a)), a));
            }
            value += eve;
        }
        value
    }

    /// The surrogate of the smooth objective (bits/s/Hz) as a function of the jammer route.
    pub fn objective(&self, route: &[Vec2]) -> f64 {
        route_objective_bps_hz(self.slots.len(), |n| self.slot_surrogate_nats(n, route[n]))
    }

    /// The conic program and its route block.
    pub fn problem(&self) -> (ConicProblem, VarBlock) {
        let n_slots = self.slots.len();
        let free = || self.slots.iter().skip(1);
        let n_main = free().filter(|s| s.main.is_some()).count();
        let n_eve: usize = free()
            .filter(|s| s.eve.is_some())
            .map(|s| 1 + s.more_eves.len())
            .sum();
        let n_max = free()
            .filter(|s| s.eve.is_some() && !s.more_eves.is_empty())
            .count();
        let mut p = ConicProblem::with_capacity(
            2 * n_slots + 3 * n_main + 4 * n_eve,
            8 * n_slots + 9 * n_main + 13 * n_eve,
            12 * n_slots + 14 * n_main + 22 * n_eve,
        );
        let q = self.route.add_block(&mut p);
        let w = p.add_block("w", n_main);
        let t1 = p.add_block("t_main", n_main);
        let h1 = p.add_block("h_main", n_main);
        let v = p.add_block("v", n_eve);
        let rho = p.add_block("rho", n_eve);
        let t2 = p.add_block("t_eve", n_eve);
        let h2 = p.add_block("h_eve", n_eve);
        let largest = p.add_block("eve_max", n_max);
        self.route.add(&mut p, q);
        let a = self.half_alpha;
        let (mut i, mut j, mut l) = (0, 0, 0);
        for n in 1..n_slots {
            let sl = &self.slots[n];
            let (x, y) = slot_vars(q, n);
            p.minimize_constant(-sl.constant_nats);
            if let Some(m) = &sl.main {
                let (wi, ti) = (w.at(i), t1.at(i));
                let wk = m.expansion_log_d2;
                let x1 = m.z1() - a * wk;
                let slope = a * sigmoid(x1);
                // -(surrogate) = a' s1 w + t - (ln(1+a) + sp(x1) + a' s1 w^k).
                p.minimize_linear(wi, slope);
                p.minimize_linear(ti, 1.0);
                p.minimize_constant(-(m.snr.ln_1p() + softplus(x1) + slope * wk));
                // e^w <= S_lin(q).
                let g = m.d2_gradient;
                p.exp_le(
                    Affine::new(&[(wi, 1.0)], 0.0),
                    Affine::new(&[(x, g.x), (y, g.y)], m.d2_offset),
                );
                // t >= ln(1 + e^(z2 - a' w)).
                p.log_sum_exp2_le(
                    Affine::constant(0.0),
                    Affine::new(&[(wi, -a)], m.z2()),
                    ti,
                    h1.at(i),
                );
                i += 1;
            }
            if let Some(e) = &sl.eve {
                let terms = std::iter::once((e, &sl.eve_disc))
                    .chain(sl.more_eves.iter().map(|(t, d)| (t, d)));
                let mut objectives = Vec::new();
                for (e, disc) in terms {
                    let vars = EveVars {
                        v: v.at(j),
                        rho: rho.at(j),
                        t: t2.at(j),
                        h: h2.at(j),
                    };
                    objectives.push(self.add_eve_term(&mut p, e, disc, (x, y), vars));
                    j += 1;
                }
                if let [(terms, constant)] = objectives.as_slice() {
                    for &(var, coef) in terms {
                        p.minimize_linear(var, coef);
                    }
                    p.minimize_constant(*constant);
                } else {
                    // Several contending discs: an epigraph of the largest negated surrogate.
                    let m = largest.at(l);
                    p.minimize_linear(m, 1.0);
                    for (terms, constant) in &objectives {
                        let mut at = vec![(m, 1.0)];
                        at.extend(terms.iter().map(|&(var, coef)| (var, -coef)));
                        p.nonneg(Affine::new(&at, -constant));
                    }
                    l += 1;
                }
            }
        }
        (p, q)
    }

    /// One eavesdropper term's cones in `vars` for the slot position `(x, y)`, returning the
    /// negated surrogate `t + a' s4 v + ln(1+c) - sp(x4) - a' s4 v^k` as linear terms and a
    /// constant.
    fn add_eve_term(
        &self,
        p: &mut ConicProblem,
        e: &JammerEveTerm,
        disc: &EveDisc,
        (x, y): (Var, Var),
        vars: EveVars,
    ) -> (Vec<(Var, f64)>, f64) {
        let a = self.half_alpha;
        let EveVars {
            v: vj,
            rho: rj,
            t: tj,
            h,
        } = vars;
        let vk = e.expansion_log_d2;
        let x4 = e.z4() - a * vk;
        let slope = a * sigmoid(x4);
        // rho >= ||q - w_E_hat||.
        let we = disc.estimate;
        p.soc(
            Affine::new(&[(rj, 1.0)], 0.0),
            &[
                Affine::new(&[(x, 1.0)], -we.x),
                Affine::new(&[(y, 1.0)], -we.y),
            ],
        );
        // (rho + R_E)^2 + H^2 <= L(v) = e^(v^k) (1 + v - v^k), as the rotated cone
        // ||(2 (rho + R_E), 2H, L - 1)|| <= L + 1.
        let ek = vk.exp();
        let l0 = ek * (1.0 - vk);
        p.soc(
            Affine::new(&[(vj, ek)], l0 + 1.0),
            &[
                Affine::new(&[(rj, 2.0)], 2.0 * disc.radius),
                Affine::constant(2.0 * self.altitude),
                Affine::new(&[(vj, ek)], l0 - 1.0),
            ],
        );
        // t >= ln(1 + e^(z3 - a' v)).
        p.log_sum_exp2_le(
            Affine::constant(0.0),
            Affine::new(&[(vj, -a)], e.z3()),
            tj,
            h,
        );
        (
            vec![(tj, 1.0), (vj, slope)],
            e.snr.ln_1p() - softplus(x4) - slope * vk,
        )
    }

    /// Build and solve the conic program.
    pub fn solve(&self, settings: &ConicSettings) -> TrajectorySolve {
        let (p, q) = self.problem();
        TrajectorySolve::of(&p, q, self.route.start, self.slots.len(), settings)
    }
}
