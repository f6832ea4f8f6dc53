//! What the two trajectory blocks (q_S: P9/P11, q_J: P14) share: the route constraints as
//! cones, the variable layout and two scalar functions.
//!
//! A route q[1..N] (0-based slots 0..N-1 here) starts fixed at the launch site, so the
//! variables are q[1..N-1], two per slot (x, y). The constraints, all convex:
//! - speed `||q[n+1] - q[n]|| <= d_tilde` and landing `||end - q[N-1]|| <= d_tilde`
//!   (C6-C7 / C9-C10): second-order cones;
//! - the flying zone and, where it binds, energy harvesting: both say "stay within a disc about
//!   w_D" (C12/C13 with radius R_tilde; C15 with the other variables fixed is
//!   `d2_XD <= (F / (Psi_H - E))^(2/alpha)`), so one second-order cone with the smaller radius;
//! - **pinned slots**: with EH tight the feasible set can be a single point in some slots,
//!   which an interior-point solver handles badly (no interior: slow, `InsufficientProgress`,
//!   `NumericalError`). A slot is pinned when its disc has radius below `PINNED_RADIUS`
//!   (EH tight right above D), or when it must lie within `d_tilde` of a pinned neighbour
//!   (the launch site, the landing site, or a pinned slot) and within its disc, and the two
//!   discs only touch (lens thinner than `PINNED_LENS`): the approach and departure legs of
//!   the EH-tight baseline. A pinned slot stays at its current position (two equalities); its
//!   own disc, separation and the moves between two pinned slots hold there already and are
//!   left out;
//! - the safety distance C11, `||q - q_other|| >= D_tilde`, non-convex: `||q - o||^2` is convex
//!   in q, so its tangent at the current route q^k is a global under-estimator and
//!   `||q^k - o||^2 + 2 (q^k - o)'(q - q^k) >= D_tilde^2` is an inner approximation (a
//!   half-plane), tight at q^k. The other UAV's route `o` is fixed in the block.
//!
//! The current iterate always satisfies the block's constraints: where it breaks one by at
//! most `CURRENT_SLACK` (the audit tolerance; an earlier conic solve may leave speed or
//! EH a few 1e-9 over), that constraint is relaxed to the iterate's own value. Otherwise the
//! next solve could be infeasible outright (with EH tight the discs and the speed limits leave
//! a single point) and fail.

use super::AUDIT_TOLERANCE;
use crate::geom::Vec2;
use crate::link::{LinkModel, Scheme, SlotDesign};
use crate::solve::conic::{Affine, ConicProblem, Var, VarBlock};

/// `ln(1 + e^x)`, without overflow.
pub fn softplus(x: f64) -> f64 {
    x.max(0.0) + (-x.abs()).exp().ln_1p()
}

/// `1 / (1 + e^-x)`, the derivative of [`softplus`].
pub fn sigmoid(x: f64) -> f64 {
    if x >= 0.0 {
        1.0 / (1.0 + (-x).exp())
    } else {
        let e = x.exp();
        e / (1.0 + e)
    }
}

/// How far (length units for positions, mW for EH) the current iterate may break a route
/// constraint and still have the block's constraint relaxed to admit it: the planner's audit
/// tolerance.
pub(crate) const CURRENT_SLACK: f64 = AUDIT_TOLERANCE;

/// The radius of the disc about D that keeps `E + F d2^(-alpha/2) >= Psi_H`, for
/// `d2 = r^2 + H^2`: `sqrt((F / (Psi_H - E))^(2/alpha) - H^2)`; infinite when `E >= Psi_H` or
/// when the UAV's power does not reach D (`F = 0`: its position does not change EH).
///
/// `current` is the UAV's present distance to D and `current_ok` whether the present design
/// meets EH in this slot up to [`CURRENT_SLACK`]: then the disc is never smaller than the
/// present distance (see the module docs; also, when the UAV contributes little and
/// `Psi_H - E` is at rounding level, the quotient is noise).
pub(crate) fn eh_disc_radius(
    link: &LinkModel,
    rest_mw: f64,
    per_gain_mw: f64,
    current: f64,
    current_ok: bool,
) -> f64 {
    let deficit = link.eh_threshold_mw - rest_mw;
    if deficit <= 0.0 || per_gain_mw <= 0.0 {
        return f64::INFINITY;
    }
    let r = link.eh_reach_radius(per_gain_mw, deficit).unwrap_or(0.0);
    if current_ok {
        r.max(current)
    } else {
        r
    }
}

/// Which UAV a trajectory block moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Mover {
    Source,
    Jammer,
}

/// The EH disc of slot `s` for the UAV that moves ([`eh_disc_radius`]), everything else of the
/// slot fixed: the harvest without that UAV's signal and the harvest per unit of its path
/// gain `d2^(-alpha/2)`, from the link model.
pub(crate) fn slot_eh_disc_radius(
    link: &LinkModel,
    scheme: Scheme,
    s: &SlotDesign,
    mover: Mover,
) -> f64 {
    let (h_sd, h_jd) = link.gains_to_destination(s);
    let harvest = |g: f64| match mover {
        Mover::Source => link.harvested_from_gains(scheme, s.p_s, s.p_j, s.zeta, g, h_jd),
        Mover::Jammer => link.harvested_from_gains(scheme, s.p_s, s.p_j, s.zeta, h_sd, g),
    };
    let rest = harvest(0.0);
    let per_gain = harvest(link.beta_bar) - rest;
    let q = match mover {
        Mover::Source => s.q_s,
        Mover::Jammer => s.q_j,
    };
    eh_disc_radius(
        link,
        rest,
        per_gain,
        (q - link.destination).norm(),
        link.harvested_power(scheme, s) >= link.eh_threshold_mw - CURRENT_SLACK,
    )
}

/// A slot term whose whole range over the flying zone is below this (nats) is replaced by its
/// least value, a constant: a global lower bound tight to within this at the expansion point,
/// and no badly scaled cones (the coefficients of such terms are of order 1e-15).
pub(crate) const NEGLIGIBLE_NATS: f64 = 1e-12;

/// A disc this small pins its slot (length units); see the module docs.
pub(crate) const PINNED_RADIUS: f64 = 1e-7;

/// A slot whose disc and the reach of an already pinned neighbour overlap in a lens thinner
/// than this (length units) is pinned too; see the module docs.
pub(crate) const PINNED_LENS: f64 = 1e-8;

/// The safety-distance data of a block: the other UAV's fixed route and the expansion point.
#[derive(Debug, Clone, PartialEq)]
pub struct Separation {
    pub other: Vec<Vec2>,
    pub expansion: Vec<Vec2>,
    pub safety: f64,
}

impl Separation {
    /// The linearised C11 of slot n as `g'q + c >= 0`: `(g, c)`; relaxed to pass through the
    /// expansion point when that breaks C11 by at most `CURRENT_SLACK`.
    pub fn half_plane(&self, n: usize) -> (Vec2, f64) {
        let e = self.expansion[n] - self.other[n];
        let g = 2.0 * e;
        let at = e.norm_squared() - self.safety * self.safety;
        let mut c = at - g.dot(&self.expansion[n]);
        if at < 0.0 && e.norm() >= self.safety - CURRENT_SLACK {
            c -= at;
        }
        (g, c)
    }
}

/// The route constraints of one UAV in a trajectory block.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteConstraints {
    pub start: Vec2,
    pub end: Vec2,
    /// Per move: the bound on move n (`q[n]` to `q[n+1]` for n < N-1, the landing move from
    /// q[N-1] for n = N-1): d_tilde, relaxed to the current move where that exceeds it by at
    /// most `CURRENT_SLACK`.
    pub move_bound: Vec<f64>,
    /// The destination w_D (centre of the zone and of the EH discs).
    pub center: Vec2,
    /// Per slot: `min(R_tilde, EH radius)` (each relaxed to the current distance as above).
    pub radius: Vec<f64>,
    /// The current route (where a pinned slot stays).
    pub current: Vec<Vec2>,
    /// Per slot: whether it is pinned (slot 0, the launch site, always is).
    pub(crate) pinned: Vec<bool>,
    /// Linearised C11 (FUJ, GJT); `None` in WoJ.
    pub separation: Option<Separation>,
}

/// A slot's position in a route program: `offset + scale (x, y)` in two variables, or fixed
/// (no variables). An absent offset is exactly zero (the constant terms are then written
/// without a subtraction, so they are the same bits as the offset-free form).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SlotPosition {
    vars: Option<(Var, Var, f64)>,
    offset: Option<Vec2>,
}

impl SlotPosition {
    pub fn fixed(at: Vec2) -> SlotPosition {
        SlotPosition {
            vars: None,
            offset: Some(at),
        }
    }

    pub fn free(x: Var, y: Var, scale: f64, offset: Option<Vec2>) -> SlotPosition {
        SlotPosition {
            vars: Some((x, y, scale)),
            offset,
        }
    }
}

/// `||a - b|| <= bound` as a second-order cone.
fn add_distance_le(p: &mut ConicProblem, a: SlotPosition, b: SlotPosition, bound: f64) {
    let constant = |pick: fn(Vec2) -> f64| match (a.offset, b.offset) {
        (None, None) => 0.0,
        (None, Some(b)) => -pick(b),
        (Some(a), None) => pick(a),
        (Some(a), Some(b)) => pick(a - b),
    };
    let terms = |k: usize| -> Vec<(Var, f64)> {
        let mut t = Vec::with_capacity(2);
        if let Some((x, y, s)) = a.vars {
            t.push((if k == 0 { x } else { y }, s));
        }
        if let Some((x, y, s)) = b.vars {
            t.push((if k == 0 { x } else { y }, -s));
        }
        t
    };
    let (tx, ty) = (terms(0), terms(1));
    p.soc(
        Affine::constant(bound),
        &[
            Affine::new(&tx, constant(|v| v.x)),
            Affine::new(&ty, constant(|v| v.y)),
        ],
    );
}

/// The variables `(x, y)` of slot `n >= 1` in the route block `q` (2 per slot, slots 1..N-1).
pub(crate) fn slot_vars(q: VarBlock, n: usize) -> (Var, Var) {
    debug_assert!(n >= 1);
    (q.at(2 * (n - 1)), q.at(2 * (n - 1) + 1))
}

/// Read the route from a solution vector (slot 0 is the start).
pub(crate) fn read_route(
    q: VarBlock,
    start: Vec2,
    slots: usize,
    value: impl Fn(Var) -> f64,
) -> Vec<Vec2> {
    (0..slots)
        .map(|n| {
            if n == 0 {
                start
            } else {
                let (x, y) = slot_vars(q, n);
                Vec2::new(value(x), value(y))
            }
        })
        .collect()
}

/// Which slots are pinned (see the module docs): slot 0; discs below [`PINNED_RADIUS`]; then,
/// forward from the launch site and backward from the landing site, each slot whose disc
/// touches the reach `d` of its pinned neighbour only in a lens thinner than [`PINNED_LENS`].
fn pinned_slots(
    current: &[Vec2],
    end: Vec2,
    center: Vec2,
    radius: &[f64],
    move_bound: &[f64],
) -> Vec<bool> {
    let n = current.len();
    let mut pinned: Vec<bool> = radius.iter().map(|&r| r < PINNED_RADIUS).collect();
    pinned[0] = true;
    let touches = |anchor: Vec2, reach: f64, k: usize| {
        (anchor - center).norm() >= radius[k] + reach - PINNED_LENS
    };
    for k in 1..n {
        if pinned[k - 1] && touches(current[k - 1], move_bound[k - 1], k) {
            pinned[k] = true;
        }
    }
    if n >= 2 && touches(end, move_bound[n - 1], n - 1) {
        pinned[n - 1] = true;
    }
    for k in (1..n.saturating_sub(1)).rev() {
        if pinned[k + 1] && touches(current[k + 1], move_bound[k], k) {
            pinned[k] = true;
        }
    }
    pinned
}

impl RouteConstraints {
    /// The constraints of a route whose current value is `current`: launch `start`, landing
    /// `end`, largest move `step`, zone radius `zone` about `center`, and per-slot EH disc
    /// radii `eh_radius` (already relaxed by `eh_disc_radius`).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        start: Vec2,
        end: Vec2,
        step: f64,
        center: Vec2,
        zone: f64,
        eh_radius: &[f64],
        current: Vec<Vec2>,
        separation: Option<Separation>,
    ) -> RouteConstraints {
        let n = current.len();
        let relax = |bound: f64, now: f64| {
            if now > bound && now <= bound + CURRENT_SLACK {
                now
            } else {
                bound
            }
        };
        let move_bound: Vec<f64> = (0..n)
            .map(|k| {
                let to = if k + 1 < n { current[k + 1] } else { end };
                relax(step, (to - current[k]).norm())
            })
            .collect();
        let radius: Vec<f64> = (0..n)
            .map(|k| relax(zone, (current[k] - center).norm()).min(eh_radius[k]))
            .collect();
        let pinned = pinned_slots(&current, end, center, &radius, &move_bound);
        RouteConstraints {
            start,
            end,
            move_bound,
            center,
            radius,
            current,
            pinned,
            separation,
        }
    }

    pub fn slots(&self) -> usize {
        self.radius.len()
    }

    /// Add move `n`'s cone: from slot `n` to slot `n + 1` (or to the landing site after the
    /// last slot) within its bound, the slots at `pos`.
    pub(crate) fn add_move(
        &self,
        p: &mut ConicProblem,
        n: usize,
        pos: impl Fn(usize) -> SlotPosition,
    ) {
        let to = if n + 1 < self.slots() {
            pos(n + 1)
        } else {
            SlotPosition::fixed(self.end)
        };
        add_distance_le(p, to, pos(n), self.move_bound[n]);
    }

    /// Add slot `n`'s disc (zone, and EH where it binds) at position `at`, when bounded.
    pub(crate) fn add_disc(&self, p: &mut ConicProblem, n: usize, at: SlotPosition) {
        if self.radius[n].is_finite() {
            add_distance_le(p, at, SlotPosition::fixed(self.center), self.radius[n]);
        }
    }

    /// Add every route constraint on the route block `q` (made by `RouteConstraints::add_block`).
    pub fn add(&self, p: &mut ConicProblem, q: VarBlock) {
        let n_slots = self.slots();
        let pos = |n: usize| {
            if n == 0 {
                SlotPosition::fixed(self.start)
            } else {
                let (x, y) = slot_vars(q, n);
                SlotPosition::free(x, y, 1.0, None)
            }
        };
        // Speed: ||q[n+1] - q[n]|| <= d for n = 0..N-2, then landing.
        for n in 0..n_slots.saturating_sub(1) {
            if !(self.pinned[n] && self.pinned[n + 1]) {
                self.add_move(p, n, pos);
            }
        }
        if n_slots >= 2 && !self.pinned[n_slots - 1] {
            self.add_move(p, n_slots - 1, pos);
        }
        for n in 1..n_slots {
            let (x, y) = slot_vars(q, n);
            if self.pinned[n] {
                let at = self.current[n];
                p.zero(Affine::new(&[(x, 1.0)], -at.x));
                p.zero(Affine::new(&[(y, 1.0)], -at.y));
                continue;
            }
            self.add_disc(p, n, pos(n));
            if let Some(sep) = &self.separation {
                let (g, c) = sep.half_plane(n);
                p.nonneg(Affine::new(&[(x, g.x), (y, g.y)], c));
            }
        }
    }

    /// The route block: 2 variables per slot after the launch site (pinned ones included).
    pub(crate) fn add_block(&self, p: &mut ConicProblem) -> VarBlock {
        p.add_block("q", 2 * self.slots().saturating_sub(1))
    }

    /// The largest violation of these constraints by `route` (0 when it satisfies them):
    /// start, speed, landing, disc and linearised separation, in length units.
    pub fn violation(&self, route: &[Vec2]) -> f64 {
        let n_slots = self.slots();
        let mut worst = (route[0] - self.start).norm();
        for (n, pair) in route.windows(2).enumerate() {
            worst = worst.max((pair[1] - pair[0]).norm() - self.move_bound[n]);
        }
        worst = worst.max((self.end - route[n_slots - 1]).norm() - self.move_bound[n_slots - 1]);
        for (n, q) in route.iter().enumerate().skip(1) {
            worst = worst.max((q - self.center).norm() - self.radius[n]);
            if let Some(sep) = &self.separation {
                let (g, c) = sep.half_plane(n);
                // Scale the half-plane to a distance.
                worst = worst.max(-(g.dot(q) + c) / g.norm().max(1e-300));
            }
        }
        worst.max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn softplus_and_sigmoid_are_stable() {
        assert!((softplus(0.0) - 2f64.ln()).abs() < 1e-15);
        assert_eq!(softplus(800.0), 800.0);
        assert!(softplus(-800.0) >= 0.0 && softplus(-800.0) < 1e-300);
        assert!((sigmoid(0.0) - 0.5).abs() < 1e-15);
        assert!(sigmoid(-800.0) >= 0.0 && sigmoid(800.0) == 1.0);
        let x = 0.7;
        let h = 1e-6;
        let fd = (softplus(x + h) - softplus(x - h)) / (2.0 * h);
        assert!((fd - sigmoid(x)).abs() < 1e-9);
    }

    #[test]
    fn half_plane_is_tight_and_inside() {
        let sep = Separation {
            other: vec![Vec2::new(0.0, 0.0)],
            expansion: vec![Vec2::new(0.3, 0.1)],
            safety: 0.15,
        };
        let (g, c) = sep.half_plane(0);
        let at = g.dot(&sep.expansion[0]) + c;
        let want = sep.expansion[0].norm_squared() - 0.15 * 0.15;
        assert!((at - want).abs() < 1e-15);
        // Any point of the half-plane keeps the true safety distance.
        for i in 0..100 {
            let t = i as f64 * 0.0628;
            let q = Vec2::new(0.4 * t.cos(), 0.4 * t.sin());
            if g.dot(&q) + c >= 0.0 {
                assert!(q.norm() >= 0.15 - 1e-12);
            }
        }
    }
}
