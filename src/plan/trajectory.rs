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
//! - the safety distance C11, `||q - q_other|| >= D_tilde`, non-convex: `||q - o||^2` is convex
//!   in q, so its tangent at the current route q^k is a global under-estimator and
//!   `||q^k - o||^2 + 2 (q^k - o)'(q - q^k) >= D_tilde^2` is an inner approximation (a
//!   half-plane), tight at q^k. The other UAV's route `o` is fixed in the block.

use super::conic::{Affine, ConicProblem, Var, VarBlock};
use crate::mission::Vec2;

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

/// Harvested power (mW) by which a design may miss Psi_H through rounding alone; see
/// [`eh_disc_radius`].
pub const EH_ROUNDING_MW: f64 = 1e-15;

/// The radius of the disc about D that keeps `E + F d2^(-alpha/2) >= Psi_H`, for
/// `d2 = r^2 + H^2`: `sqrt((F / (Psi_H - E))^(2/alpha) - H^2)`; infinite when `E >= Psi_H` or
/// when the UAV's power does not reach D (`F = 0`: its position does not change EH).
///
/// `current` is the UAV's present distance to D and `current_ok` whether the present design
/// meets EH in this slot up to [`EH_ROUNDING_MW`]: then the disc is never smaller than the
/// present distance. (When the UAV contributes little and `Psi_H - E` is at rounding level,
/// the quotient is noise and could otherwise exclude the present, feasible, position.)
pub fn eh_disc_radius(
    threshold_mw: f64,
    rest_mw: f64,
    per_gain_mw: f64,
    alpha: f64,
    h: f64,
    current: f64,
    current_ok: bool,
) -> f64 {
    let deficit = threshold_mw - rest_mw;
    if deficit <= 0.0 || per_gain_mw <= 0.0 {
        return f64::INFINITY;
    }
    let d2 = (per_gain_mw / deficit).powf(2.0 / alpha);
    let r = (d2 - h * h).max(0.0).sqrt();
    if current_ok {
        r.max(current)
    } else {
        r
    }
}

/// The safety-distance data of a block: the other UAV's fixed route and the expansion point.
#[derive(Debug, Clone, PartialEq)]
pub struct Separation {
    pub other: Vec<Vec2>,
    pub expansion: Vec<Vec2>,
    pub safety: f64,
}

impl Separation {
    /// The linearised C11 of slot n as `g'q + c >= 0`: `(g, c)`.
    pub fn half_plane(&self, n: usize) -> (Vec2, f64) {
        let e = self.expansion[n] - self.other[n];
        let g = 2.0 * e;
        let c = e.norm_squared() - g.dot(&self.expansion[n]) - self.safety * self.safety;
        (g, c)
    }
}

/// The route constraints of one UAV in a trajectory block.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteConstraints {
    pub start: Vec2,
    pub end: Vec2,
    /// Largest move per slot d_tilde.
    pub step: f64,
    /// The destination w_D (centre of the zone and of the EH discs).
    pub center: Vec2,
    /// Per slot: `min(R_tilde, EH radius)`.
    pub radius: Vec<f64>,
    /// Linearised C11 (FUJ, GJT); `None` in WoJ.
    pub separation: Option<Separation>,
}

/// The variables `(x, y)` of slot `n >= 1` in the route block `q` (2 per slot, slots 1..N-1).
pub fn slot_vars(q: VarBlock, n: usize) -> (Var, Var) {
    debug_assert!(n >= 1);
    (q.at(2 * (n - 1)), q.at(2 * (n - 1) + 1))
}

/// Read the route from a solution vector (slot 0 is the start).
pub fn read_route(q: VarBlock, start: Vec2, slots: usize, value: impl Fn(Var) -> f64) -> Vec<Vec2> {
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

impl RouteConstraints {
    pub fn slots(&self) -> usize {
        self.radius.len()
    }

    /// Add every route constraint on the route block `q` (made by [`RouteConstraints::add_block`]).
    pub fn add(&self, p: &mut ConicProblem, q: VarBlock) {
        let n_slots = self.slots();
        // Speed: ||q[n+1] - q[n]|| <= d for n = 0..N-2, then landing.
        for n in 0..n_slots.saturating_sub(1) {
            let (x1, y1) = slot_vars(q, n + 1);
            if n == 0 {
                p.soc(
                    Affine::constant(self.step),
                    &[
                        Affine::new(&[(x1, 1.0)], -self.start.x),
                        Affine::new(&[(y1, 1.0)], -self.start.y),
                    ],
                );
            } else {
                let (x0, y0) = slot_vars(q, n);
                p.soc(
                    Affine::constant(self.step),
                    &[
                        Affine::new(&[(x1, 1.0), (x0, -1.0)], 0.0),
                        Affine::new(&[(y1, 1.0), (y0, -1.0)], 0.0),
                    ],
                );
            }
        }
        if n_slots >= 2 {
            let (x, y) = slot_vars(q, n_slots - 1);
            p.soc(
                Affine::constant(self.step),
                &[
                    Affine::new(&[(x, -1.0)], self.end.x),
                    Affine::new(&[(y, -1.0)], self.end.y),
                ],
            );
        }
        for n in 1..n_slots {
            let (x, y) = slot_vars(q, n);
            p.soc(
                Affine::constant(self.radius[n]),
                &[
                    Affine::new(&[(x, 1.0)], -self.center.x),
                    Affine::new(&[(y, 1.0)], -self.center.y),
                ],
            );
            if let Some(sep) = &self.separation {
                let (g, c) = sep.half_plane(n);
                p.nonneg(Affine::new(&[(x, g.x), (y, g.y)], c));
            }
        }
    }

    /// The route block: 2 variables per free slot.
    pub fn add_block(&self, p: &mut ConicProblem) -> VarBlock {
        p.add_block("q", 2 * self.slots().saturating_sub(1))
    }

    /// The largest violation of these constraints by `route` (0 when it satisfies them):
    /// start, speed, landing, disc and linearised separation, in length units.
    pub fn violation(&self, route: &[Vec2]) -> f64 {
        let n_slots = self.slots();
        let mut worst = (route[0] - self.start).norm();
        for pair in route.windows(2) {
            worst = worst.max((pair[1] - pair[0]).norm() - self.step);
        }
        worst = worst.max((self.end - route[n_slots - 1]).norm() - self.step);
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
