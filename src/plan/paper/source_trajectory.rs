//! The source trajectory block of Algorithm 1 (the paper's P9 for FUJ/GJT, P11 for WoJ), with
//! docs/model.md's corrections, solved as one conic program with Clarabel. docs/algorithm1.md has
//! the derivation; in short, with the powers, zeta and the jammer route fixed, slot n
//! contributes (nats)
//!
//! ```text
//! ln(1 + A_n T^(-alpha/2)) - ln(1 + B_n U^(-alpha/2)),
//! T = ||q - w_D||^2 + H^2,  U = ([||q - w_E_hat|| - R_E]_+)^2 + H^2,
//! ```
//!
//! and the surrogate, a global lower bound tight at the current route q^k, is
//! - main term: convex and decreasing in T, replaced by its tangent in T at `T^k`,
//!   `ln(1 + A (T^k)^(-a)) - kappa_n (T - T^k)`, `kappa_n >= 0` — a concave quadratic in q;
//! - eavesdropper term: `-ln(1 + B U^(-a))` increases with U, so any `U' <= U` bounds it
//!   below. `psi(q) = ([||q - w_E_hat|| - R_E]_+)^2` is convex, so its tangent at q^k is
//!   below it: `U' = L(q) = H^2 + psi(q^k) + grad psi(q^k)'(q - q^k)`. In the log-variable
//!   `u` with `e^u <= L(q)` (an exponential cone) the term is `-ln(1 + e^(ln B - a u))`, a
//!   negated log-sum-exp: an epigraph variable `s >= log(e^0 + e^(ln B - a u))` (two more
//!   exponential cones) makes it exact.
//!
//! Constraints: the route cones of [`crate::plan::route`], with EH (C15) as a disc about D:
//! `C_n T^(-a) + D_n >= Psi_H` is `T <= (C_n / (Psi_H - D_n))^(2/alpha)`.

use crate::design::Design;
use crate::geom::Vec2;
use crate::link::{EveDisc, LinkModel, Scheme, SlotDesign};
use crate::plan::context::Planning;
use crate::plan::route::{
    read_route, slot_eh_disc_radius, slot_vars, Mover, RouteConstraints, Separation,
    NEGLIGIBLE_NATS,
};
use crate::solve::conic::{Affine, ConicProblem, ConicSettings, ConicSolution, VarBlock};

/// The eavesdropper term of one more disc contending for a slot's largest eavesdropper rate
/// (several eavesdroppers): `-ln(1 + B U'^(-alpha/2))` with its own linearised `U' = L(q)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SourceEveTerm {
    /// `B`: its worst-case eavesdropper SINR per unit of `U^(-alpha/2)`.
    pub eve_per_gain: f64,
    /// The tangent of its `psi` at the expansion point.
    pub psi_at_expansion: f64,
    pub psi_gradient: Vec2,
}

/// The per-slot data of the surrogate.
#[derive(Debug, Clone, PartialEq)]
pub struct SourceSlot {
    /// `A_n`: main-link SINR per unit of `T^(-alpha/2)`.
    pub(crate) main_per_gain: f64,
    /// `T^k`, the squared distance to D at the expansion point.
    pub expansion_d2: f64,
    /// `ln(1 + A_n (T^k)^(-a))` (nats).
    pub main_at_expansion: f64,
    /// `kappa_n = -d/dT ln(1 + A T^(-a))` at `T^k` (>= 0).
    pub main_slope: f64,
    /// `B_n`: worst-case eavesdropper SINR per unit of `U^(-alpha/2)`.
    pub eve_per_gain: f64,
    /// The constant that replaces negligible terms (see `NEGLIGIBLE_NATS`), nats.
    pub constant_nats: f64,
    /// The tangent of psi at the expansion point: `psi(q^k)` and its gradient.
    pub psi_at_expansion: f64,
    pub psi_gradient: Vec2,
    pub expansion: Vec2,
    /// With several eavesdroppers, the other discs contending for the slot's largest
    /// eavesdropper rate ([`LinkModel::contending_discs`]); the slot's eavesdropper term is
    /// the largest over all of them, one epigraph variable for them all.
    pub more_eves: Vec<SourceEveTerm>,
}

impl SourceSlot {
    /// `L(q)`, the linearised lower bound of `U(q)`.
    pub fn eve_distance_bound(&self, q: Vec2, altitude: f64) -> f64 {
        let first = self.eve_terms().next().expect("the first disc's term");
        first.distance_bound(q, self.expansion, altitude)
    }

    /// The eavesdropper terms: the first disc's, then the others', as `(B, psi^k, grad psi^k)`.
    fn eve_terms(&self) -> impl Iterator<Item = SourceEveTerm> + '_ {
        std::iter::once(SourceEveTerm {
            eve_per_gain: self.eve_per_gain,
            psi_at_expansion: self.psi_at_expansion,
            psi_gradient: self.psi_gradient,
        })
        .chain(self.more_eves.iter().copied())
    }
}

impl SourceEveTerm {
    /// Disc `disc`'s term for a source at `q_s` with SINR per unit gain `per_gain`: the tangent
    /// of `psi(q) = ([||q - w_E_hat|| - R_E]_+)^2` at `q_s`.
    fn at(disc: &EveDisc, q_s: Vec2, per_gain: f64) -> SourceEveTerm {
        let (r_s, _) = disc.worst_case_distances(q_s, q_s);
        let off = q_s - disc.estimate;
        let rho = off.norm();
        let (psi, grad) = if rho > disc.radius {
            (r_s * r_s, off * (2.0 * r_s / rho))
        } else {
            (0.0, Vec2::zeros())
        };
        SourceEveTerm {
            eve_per_gain: per_gain,
            psi_at_expansion: psi,
            psi_gradient: grad,
        }
    }

    /// `L(q)` of this term.
    fn distance_bound(&self, q: Vec2, expansion: Vec2, altitude: f64) -> f64 {
        altitude * altitude + self.psi_at_expansion + self.psi_gradient.dot(&(q - expansion))
    }
}

/// The surrogate of the q_S block at an expansion point.
#[derive(Debug, Clone, PartialEq)]
pub struct SourceTrajectorySurrogate {
    pub scheme: Scheme,
    pub slots: Vec<SourceSlot>,
    pub route: RouteConstraints,
    /// `a = alpha / 2`.
    pub half_alpha: f64,
    pub altitude: f64,
    pub destination: Vec2,
}

/// A trajectory surrogate of the smooth objective, `(1/N) sum_n` of the slots' surrogates
/// (nats) converted to bits/s/Hz.
pub(crate) fn route_objective_bps_hz(slots: usize, slot_nats: impl Fn(usize) -> f64) -> f64 {
    let sum: f64 = (0..slots).map(slot_nats).sum();
    sum / (slots as f64 * std::f64::consts::LN_2)
}

/// What a trajectory block's solve returned.
#[derive(Debug, Clone)]
pub struct TrajectorySolve {
    /// The new route (slot 0 is the launch site); meaningful when the solution is usable.
    pub route: Vec<Vec2>,
    /// The surrogate's value at the solution according to Clarabel (nats, over the free slots).
    pub solver_surrogate_nats: f64,
    pub solution: ConicSolution,
    /// [`ConicProblem::summary`] of the program solved.
    pub(crate) problem_summary: String,
}

impl TrajectorySolve {
    /// Solve a trajectory program whose route variables are `q` and read the route back
    /// (empty when the solver returned no usable point).
    pub fn of(
        p: &ConicProblem,
        q: VarBlock,
        start: Vec2,
        slots: usize,
        settings: &ConicSettings,
    ) -> TrajectorySolve {
        let solution = p.solve(settings);
        let route = if solution.x.len() == p.variables() {
            read_route(q, start, slots, |v| solution.value(v))
        } else {
            Vec::new()
        };
        TrajectorySolve {
            route,
            solver_surrogate_nats: -solution.objective,
            problem_summary: p.summary(),
            solution,
        }
    }
}

/// Slot `s`'s terms of the surrogate, expanded at its source position.
fn source_slot(link: &LinkModel, scheme: Scheme, s: &SlotDesign) -> SourceSlot {
    let a = 0.5 * link.path_loss_exponent;
    let h = link.altitude;
    let n0 = link.noise_mw;
    let g = link.slot_gains(s.q_s, s.q_j);
    let contending = link.contending_discs(scheme, s.p_s, s.p_j, &g);
    let disc = link.eves[contending[0]];
    let per_gain = |k: usize| {
        let (_, h_je) = g.eve_pair(k);
        s.p_s * link.beta_bar / (link.eve_jamming_mw(scheme, s.p_j, h_je) + n0)
    };
    let (r_s, _) = disc.worst_case_distances(s.q_s, s.q_j);
    let jam_d = link.destination_jamming_mw(scheme, s.p_j, s.zeta, g.h_jd);
    let mut main_per_gain = s.zeta * s.p_s * link.beta_bar / (jam_d + n0);
    let mut eve_per_gain = per_gain(contending[0]);
    let several = contending.len() > 1;
    // T, U >= H^2: the main term lies in (0, ln(1 + A H^-alpha)], the eavesdropper's in
    // [-ln(1 + B H^-alpha), 0). Negligible ranges become their least value.
    let h_alpha = (h * h).powf(-a);
    let mut constant_nats = 0.0;
    if (main_per_gain * h_alpha).ln_1p() < NEGLIGIBLE_NATS {
        main_per_gain = 0.0;
    }
    // With several contending discs every term stays (their largest is one epigraph).
    if !several && (eve_per_gain * h_alpha).ln_1p() < NEGLIGIBLE_NATS {
        constant_nats -= (eve_per_gain * h_alpha).ln_1p();
        eve_per_gain = 0.0;
    }
    let more_eves = contending[1..]
        .iter()
        .map(|&k| SourceEveTerm::at(&link.eves[k], s.q_s, per_gain(k)))
        .filter(|t| t.eve_per_gain > 0.0)
        .collect();
    let t = link.squared_distance_at((s.q_s - link.destination).norm());
    let ta = t.powf(a);
    let off = s.q_s - disc.estimate;
    let rho = off.norm();
    let (psi, grad) = if rho > disc.radius {
        (r_s * r_s, off * (2.0 * r_s / rho))
    } else {
        (0.0, Vec2::zeros())
    };
    SourceSlot {
        main_per_gain,
        expansion_d2: t,
        main_at_expansion: (main_per_gain / ta).ln_1p(),
        main_slope: a * main_per_gain / (t * (ta + main_per_gain)),
        eve_per_gain,
        constant_nats,
        psi_at_expansion: psi,
        psi_gradient: grad,
        expansion: s.q_s,
        more_eves,
    }
}

impl SourceTrajectorySurrogate {
    /// The surrogate of `design`'s q_S block, expanded at `design.q_s()`.
    pub fn new(planning: &Planning, scheme: Scheme, design: &Design) -> SourceTrajectorySurrogate {
        let mission = planning.mission;
        let link = planning.link;
        let slots = design
            .slot_iter()
            .map(|s| source_slot(&link, scheme, &s))
            .collect();
        // EH (C15) as a disc about D: `D + C g_SD >= Psi_H` with D the harvest without the
        // source's signal and C the harvest per unit of g_SD = T^(-a).
        let radius: Vec<f64> = design
            .slot_iter()
            .map(|s| slot_eh_disc_radius(&link, scheme, &s, Mover::Source))
            .collect();
        let separation = scheme.has_jammer().then(|| Separation {
            other: design.q_j().to_vec(),
            expansion: design.q_s().to_vec(),
            safety: mission.geometry.safety_distance,
        });
        SourceTrajectorySurrogate {
            scheme,
            slots,
            route: RouteConstraints::new(
                mission.source.start,
                mission.source.end,
                mission.step(),
                link.destination,
                mission.geometry.zone_radius,
                &radius,
                design.q_s().to_vec(),
                separation,
            ),
            half_alpha: 0.5 * link.path_loss_exponent,
            altitude: link.altitude,
            destination: link.destination,
        }
    }

    /// Slot n's surrogate at position q (nats); `-inf` where `L(q) <= 0` (outside its domain).
    pub fn slot_surrogate_nats(&self, n: usize, q: Vec2) -> f64 {
        let s = &self.slots[n];
        let t = (q - self.destination).norm_squared() + self.altitude * self.altitude;
        let main = s.constant_nats + s.main_at_expansion - s.main_slope * (t - s.expansion_d2);
        if s.eve_per_gain <= 0.0 {
            return main;
        }
        let mut eve = f64::NEG_INFINITY;
        for term in s.eve_terms() {
            let l = term.distance_bound(q, s.expansion, self.altitude);
            if l <= 0.0 {
                return f64::NEG_INFINITY;
            }
            eve = eve.max((term.eve_per_gain * l.powf(-self.half_alpha)).ln_1p());
        }
        main - eve
    }

    /// The surrogate of the smooth objective `(1/N) sum (I_M - I_E_max)` (bits/s/Hz) as a
    /// function of the source route, everything else fixed.
    pub fn objective(&self, route: &[Vec2]) -> f64 {
        route_objective_bps_hz(self.slots.len(), |n| self.slot_surrogate_nats(n, route[n]))
    }

    /// The conic program: maximise the surrogate over the route (as a minimisation of its
    /// negative over the free slots 1..N-1), and the route block.
    pub fn problem(&self) -> (ConicProblem, VarBlock) {
        let n_slots = self.slots.len();
        let active = (1..n_slots)
            .filter(|&n| self.slots[n].eve_per_gain > 0.0)
            .count();
        let mut p = ConicProblem::with_capacity(
            2 * n_slots + 3 * active,
            8 * n_slots + 9 * active,
            12 * n_slots + 14 * active,
        );
        let more: usize = (1..n_slots)
            .filter(|&n| self.slots[n].eve_per_gain > 0.0)
            .map(|n| self.slots[n].more_eves.len())
            .sum();
        let q = self.route.add_block(&mut p);
        let u = p.add_block("u", active);
        let s = p.add_block("s", active);
        let h = p.add_block("h", active);
        let u_more = p.add_block("u_more", more);
        let h_more = p.add_block("h_more", more);
        let mut m = 0;
        self.route.add(&mut p, q);
        let (a, hh) = (self.half_alpha, self.altitude * self.altitude);
        let w = self.destination;
        let mut k = 0;
        for n in 1..n_slots {
            let sl = &self.slots[n];
            let (x, y) = slot_vars(q, n);
            // -(main surrogate) = kappa ||q - w_D||^2 + kappa (H^2 - T^k) - main(T^k).
            let kappa = sl.main_slope;
            if kappa > 0.0 {
                p.minimize_square(x, kappa);
                p.minimize_square(y, kappa);
                p.minimize_linear(x, -2.0 * kappa * w.x);
                p.minimize_linear(y, -2.0 * kappa * w.y);
            }
            p.minimize_constant(
                kappa * (w.norm_squared() + hh - sl.expansion_d2)
                    - sl.main_at_expansion
                    - sl.constant_nats,
            );
            if sl.eve_per_gain <= 0.0 {
                continue;
            }
            let sk = s.at(k);
            // Per term (several contending discs: one each, the same s, s >= their largest).
            for (i, term) in sl.eve_terms().enumerate() {
                let (ui, hi) = if i == 0 {
                    (u.at(k), h.at(k))
                } else {
                    m += 1;
                    (u_more.at(m - 1), h_more.at(m - 1))
                };
                // e^u <= L(q) = g'q + (H^2 + psi^k - g'q^k).
                let g = term.psi_gradient;
                let c = hh + term.psi_at_expansion - g.dot(&sl.expansion);
                p.exp_le(
                    Affine::new(&[(ui, 1.0)], 0.0),
                    Affine::new(&[(x, g.x), (y, g.y)], c),
                );
                // s >= log(e^0 + e^(ln B - a u)) = ln(1 + B e^(-a u)).
                p.log_sum_exp2_le(
                    Affine::constant(0.0),
                    Affine::new(&[(ui, -a)], term.eve_per_gain.ln()),
                    sk,
                    hi,
                );
            }
            p.minimize_linear(sk, 1.0);
            k += 1;
        }
        (p, q)
    }

    /// Build and solve the conic program.
    pub fn solve(&self, settings: &ConicSettings) -> TrajectorySolve {
        let (p, q) = self.problem();
        TrajectorySolve::of(&p, q, self.route.start, self.slots.len(), settings)
    }
}
