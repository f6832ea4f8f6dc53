//! The Clarabel blocks against an independent solve of the same convex surrogate: a
//! log-barrier method with damped Newton steps (dense, analytic derivatives) on a small N,
//! written here from the surrogate's definition — the softplus terms and the exponential and
//! quadratic constraints as smooth functions, not as cones. The two optima must agree to
//! 1e-5 (nats, summed over the slots).

// Slot loops index several parallel arrays by the slot number, as the math does.
#![allow(clippy::needless_range_loop)]

use super::common::{mission, rng};
use nalgebra::{DMatrix, DVector};
use rand::RngExt;
use uavsim::audit::audit;
use uavsim::geom::Vec2;
use uavsim::mission::Mission;
use uavsim::plan::paper::jammer_trajectory::JammerTrajectorySurrogate;
use uavsim::plan::paper::source_trajectory::SourceTrajectorySurrogate;
use uavsim::plan::route::{sigmoid, softplus, RouteConstraints};
use uavsim::plan::Planning;
use uavsim::solve::conic::ConicSettings;
use uavsim::{Design, Scheme};

/// Value, gradient and Hessian of a smooth function of a few of the variables (sparse:
/// unlisted entries are 0; repeated entries add up).
#[derive(Default)]
struct Smooth {
    value: f64,
    grad: Vec<(usize, f64)>,
    hess: Vec<(usize, usize, f64)>,
}

impl Smooth {
    fn zero(_n: usize) -> Smooth {
        Smooth::default()
    }
    fn add_g(&mut self, i: usize, v: f64) {
        self.grad.push((i, v));
    }
    fn add_h(&mut self, i: usize, j: usize, v: f64) {
        self.hess.push((i, j, v));
    }
}

/// The dense objects a barrier step needs.
struct Dense {
    value: f64,
    grad: DVector<f64>,
    hess: DMatrix<f64>,
}

type Fun = Box<dyn Fn(&DVector<f64>) -> Smooth>;

/// maximize sum(objective) s.t. every constraint > 0, by the barrier method.
struct BarrierProblem {
    n: usize,
    objective: Vec<Fun>,
    constraints: Vec<Fun>,
}

impl BarrierProblem {
    /// `t * (-objective) - sum ln g`; `None` outside the domain.
    fn phi(&self, x: &DVector<f64>, t: f64) -> Option<Dense> {
        let n = self.n;
        let mut out = Dense {
            value: 0.0,
            grad: DVector::zeros(n),
            hess: DMatrix::zeros(n, n),
        };
        for f in &self.objective {
            let s = f(x);
            if !s.value.is_finite() {
                return None;
            }
            out.value -= t * s.value;
            for &(i, v) in &s.grad {
                out.grad[i] -= t * v;
            }
            for &(i, j, v) in &s.hess {
                out.hess[(i, j)] -= t * v;
            }
        }
        let mut g = DVector::zeros(n);
        for c in &self.constraints {
            let s = c(x);
            if s.value.is_nan() || s.value <= 0.0 {
                return None;
            }
            out.value -= s.value.ln();
            g.fill(0.0);
            for &(i, v) in &s.grad {
                g[i] += v;
            }
            let mut seen: Vec<usize> = s.grad.iter().map(|e| e.0).collect();
            seen.sort_unstable();
            seen.dedup();
            for &i in &seen {
                out.grad[i] -= g[i] / s.value;
            }
            for &i in &seen {
                for &j in &seen {
                    out.hess[(i, j)] += g[i] * g[j] / (s.value * s.value);
                }
            }
            for &(i, j, v) in &s.hess {
                out.hess[(i, j)] -= v / s.value;
            }
        }
        Some(out)
    }

    fn objective_value(&self, x: &DVector<f64>) -> f64 {
        self.objective.iter().map(|f| f(x).value).sum()
    }

    fn solve(&self, mut x: DVector<f64>) -> DVector<f64> {
        assert!(
            self.phi(&x, 1.0).is_some(),
            "the start must be strictly feasible"
        );
        let m = self.constraints.len() as f64;
        let mut t = 1.0;
        while m / t > 1e-11 {
            for _newton in 0..200 {
                let s = self.phi(&x, t).unwrap();
                let h = s.hess.clone() + DMatrix::identity(self.n, self.n) * 1e-14;
                let dx = match h.clone().cholesky() {
                    Some(c) => c.solve(&(-&s.grad)),
                    None => h.lu().solve(&(-&s.grad)).unwrap(),
                };
                let decrement = -s.grad.dot(&dx);
                if decrement / 2.0 <= 1e-12 {
                    break;
                }
                let mut step = 1.0;
                loop {
                    let y = &x + step * &dx;
                    if let Some(sy) = self.phi(&y, t) {
                        if sy.value <= s.value - 0.25 * step * decrement {
                            x = y;
                            break;
                        }
                    }
                    step *= 0.5;
                    if step < 1e-14 {
                        break;
                    }
                }
                if step < 1e-14 {
                    break;
                }
            }
            t *= 8.0;
        }
        x
    }
}

/// `c - ||(x_i, x_j) - p||^2` (`p` constant) or `c - ||(x_i, x_j) - (x_k, x_l)||^2`.
fn disc(n: usize, i: usize, other: Option<usize>, p: Vec2, c: f64) -> Fun {
    Box::new(move |x| {
        let mut s = Smooth::zero(n);
        let (ox, oy) = match other {
            Some(k) => (x[k], x[k + 1]),
            None => (p.x, p.y),
        };
        let (dx, dy) = (x[i] - ox, x[i + 1] - oy);
        s.value = c - dx * dx - dy * dy;
        s.add_g(i, -2.0 * dx);
        s.add_g(i + 1, -2.0 * dy);
        s.add_h(i, i, -2.0);
        s.add_h(i + 1, i + 1, -2.0);
        if let Some(k) = other {
            s.add_g(k, 2.0 * dx);
            s.add_g(k + 1, 2.0 * dy);
            s.add_h(k, k, -2.0);
            s.add_h(k + 1, k + 1, -2.0);
            s.add_h(i, k, 2.0);
            s.add_h(k, i, 2.0);
            s.add_h(i + 1, k + 1, 2.0);
            s.add_h(k + 1, i + 1, 2.0);
        }
        s
    })
}

/// `g'(x_i, x_j) + c`.
fn half_plane(n: usize, i: usize, g: Vec2, c: f64) -> Fun {
    Box::new(move |x| {
        let mut s = Smooth::zero(n);
        s.value = g.x * x[i] + g.y * x[i + 1] + c;
        s.add_g(i, g.x);
        s.add_g(i + 1, g.y);
        s
    })
}

/// The route constraints of a block as smooth barriers on the position variables `pos(n)`.
fn route_barriers(n: usize, route: &RouteConstraints, pos: &dyn Fn(usize) -> usize) -> Vec<Fun> {
    let slots = route.slots();
    let d2 = |k: usize| route.move_bound[k].powi(2);
    let mut out = Vec::new();
    out.push(disc(n, pos(1), None, route.start, d2(0)));
    for k in 1..slots - 1 {
        out.push(disc(n, pos(k + 1), Some(pos(k)), Vec2::zeros(), d2(k)));
    }
    out.push(disc(n, pos(slots - 1), None, route.end, d2(slots - 1)));
    for k in 1..slots {
        if route.radius[k].is_finite() {
            out.push(disc(n, pos(k), None, route.center, route.radius[k].powi(2)));
        }
        if let Some(sep) = &route.separation {
            let (g, c) = sep.half_plane(k);
            out.push(half_plane(n, pos(k), g, c));
        }
    }
    out
}

/// A design strictly inside every constraint: straight routes at uniform speed with small
/// random wiggles, random powers, zeta half its EH-tight value.
fn interior_design(m: &Mission, scheme: Scheme, seed: u64) -> Design {
    let mut r = rng(seed, 0);
    let n = m.time.slots;
    let line = |a: Vec2, b: Vec2, r: &mut rand::rngs::ChaCha8Rng| -> Vec<Vec2> {
        (0..n)
            .map(|k| {
                let p = a + (b - a) * (k as f64 / n as f64);
                if k == 0 {
                    p
                } else {
                    p + Vec2::new(r.random_range(-0.05..0.05), r.random_range(-0.05..0.05))
                }
            })
            .collect()
    };
    let q_s = line(m.source.start, m.source.end, &mut r);
    let q_j = line(m.jammer.start, m.jammer.end, &mut r);
    let p = |r: &mut rand::rngs::ChaCha8Rng, avg: f64| -> Vec<f64> {
        (0..n).map(|_| avg * r.random_range(0.5..1.0)).collect()
    };
    let p_s_mw = p(&mut r, m.source.average_power_mw);
    let p_j_mw = if scheme.has_jammer() {
        p(&mut r, m.jammer.average_power_mw)
    } else {
        vec![0.0; n]
    };
    let mut d = Design::new(p_s_mw, p_j_mw, vec![0.0; n], q_s, q_j);
    let link = m.link_model();
    d.set_eh_tight_psr(&link, scheme);
    d.zeta_mut().iter_mut().for_each(|z| *z *= 0.5);
    d
}

/// The small test mission: N = 10 slots (so the dense barrier method is cheap), budgets
/// raised so the random powers fit.
fn small_mission() -> Mission {
    mission(&[
        "time.slots=10",
        "source.average_power_mw=1.2",
        "jammer.average_power_mw=1.2",
    ])
}

#[test]
fn source_block_agrees_with_a_barrier_method() {
    let m = small_mission();
    for &scheme in Scheme::all() {
        for seed in 0..3 {
            let d = interior_design(&m, scheme, 100 + seed);
            let a = audit(&m, scheme, &d);
            assert!(
                a.max_violation == 0.0,
                "{scheme}: start not feasible: {:?}",
                a.worst()
            );
            let sur = SourceTrajectorySurrogate::new(&Planning::nominal(&m), scheme, &d);
            let clarabel = sur.solve(&ConicSettings::default());
            assert!(clarabel.solution.is_usable());

            // Variables: (x, y) of slots 1..N-1.
            let slots = d.slots();
            let n = 2 * (slots - 1);
            let pos = |k: usize| 2 * (k - 1);
            let mut objective: Vec<Fun> = Vec::new();
            let mut constraints = route_barriers(n, &sur.route, &pos);
            for k in 1..slots {
                let sl = sur.slots[k].clone();
                let sl_after = sl.clone();
                let i = pos(k);
                let (a, h, w) = (sur.half_alpha, sur.altitude, sur.destination);
                // -kappa (||q - w_D||^2 + H^2 - T^k) + main(T^k) - ln(1 + B L(q)^-a).
                objective.push(Box::new(move |x| {
                    let mut s = Smooth::zero(n);
                    let q = Vec2::new(x[i], x[i + 1]);
                    let kappa = sl.main_slope;
                    let t = (q - w).norm_squared() + h * h;
                    s.value = sl.main_at_expansion - kappa * (t - sl.expansion_d2);
                    s.add_g(i, -2.0 * kappa * (q.x - w.x));
                    s.add_g(i + 1, -2.0 * kappa * (q.y - w.y));
                    s.add_h(i, i, -2.0 * kappa);
                    s.add_h(i + 1, i + 1, -2.0 * kappa);
                    if sl.eve_per_gain > 0.0 {
                        let l = sl.eve_distance_bound(q, h);
                        if l <= 0.0 {
                            s.value = f64::NEG_INFINITY;
                            return s;
                        }
                        let b = sl.eve_per_gain;
                        let la = l.powf(a);
                        s.value -= (b / la).ln_1p();
                        let d1 = a * b / (l * (la + b));
                        let d2 = -a * b * ((a + 1.0) * la + b) / (l * (la + b)).powi(2);
                        let g = sl.psi_gradient;
                        s.add_g(i, d1 * g.x);
                        s.add_g(i + 1, d1 * g.y);
                        s.add_h(i, i, d2 * g.x * g.x);
                        s.add_h(i, i + 1, d2 * g.x * g.y);
                        s.add_h(i + 1, i, d2 * g.x * g.y);
                        s.add_h(i + 1, i + 1, d2 * g.y * g.y);
                    }
                    s
                }));
                if sl_after.eve_per_gain > 0.0 {
                    let g = sl_after.psi_gradient;
                    let c = h * h + sl_after.psi_at_expansion - g.dot(&sl_after.expansion);
                    constraints.push(half_plane(n, i, g, c));
                }
            }
            let problem = BarrierProblem {
                n,
                objective,
                constraints,
            };
            let x0 = DVector::from_iterator(n, d.q_s()[1..].iter().flat_map(|q| [q.x, q.y]));
            let x = problem.solve(x0);
            let barrier_route: Vec<Vec2> = std::iter::once(d.q_s()[0])
                .chain((1..slots).map(|k| Vec2::new(x[pos(k)], x[pos(k) + 1])))
                .collect();
            let value = |route: &[Vec2]| -> f64 {
                (1..slots)
                    .map(|k| sur.slot_surrogate_nats(k, route[k]))
                    .sum()
            };
            let (vb, vc) = (value(&barrier_route), value(&clarabel.route));
            assert!(
                (problem.objective_value(&x) - vb).abs() < 1e-9,
                "the barrier objective is the surrogate"
            );
            assert!(
                (vb - vc).abs() < 1e-5,
                "{scheme} seed {seed}: barrier {vb} vs Clarabel {vc}"
            );
            // The surrogate is strictly concave here (kappa > 0): the maximisers agree too.
            let gap = barrier_route
                .iter()
                .zip(&clarabel.route)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max);
            eprintln!(
                "q_S {scheme} seed {seed}: surrogate barrier {vb:.10} Clarabel {vc:.10} (diff {:.1e}), route gap {gap:.1e}, start {:.10}",
                vb - vc,
                value(d.q_s())
            );
            assert!(gap < 2e-4, "{scheme} seed {seed}: routes differ by {gap}");
        }
    }
}

#[test]
fn jammer_block_agrees_with_a_barrier_method() {
    let m = small_mission();
    for scheme in [Scheme::Fuj, Scheme::Gjt] {
        for seed in 0..3 {
            let d = interior_design(&m, scheme, 200 + seed);
            assert!(audit(&m, scheme, &d).max_violation == 0.0);
            let sur = JammerTrajectorySurrogate::new(&Planning::nominal(&m), scheme, &d);
            let clarabel = sur.solve(&ConicSettings::default());
            assert!(clarabel.solution.is_usable());

            // Variables per free slot: x, y, then w (main term), v and rho (eavesdropper term).
            let slots = d.slots();
            let mut index = vec![[usize::MAX; 5]; slots];
            let mut n = 0;
            for k in 1..slots {
                index[k][0] = n;
                n += 2;
                if sur.slots[k].main.is_some() {
                    index[k][2] = n;
                    n += 1;
                }
                if sur.slots[k].eve.is_some() {
                    index[k][3] = n;
                    index[k][4] = n + 1;
                    n += 2;
                }
            }
            let pos = |k: usize| index[k][0];
            let mut objective: Vec<Fun> = Vec::new();
            let mut constraints = route_barriers(n, &sur.route, &pos);
            let a = sur.half_alpha;
            let mut x0 = DVector::zeros(n);
            for k in 1..slots {
                let i = pos(k);
                x0[i] = d.q_j()[k].x;
                x0[i + 1] = d.q_j()[k].y;
                let sl = sur.slots[k].clone();
                if let Some(mt) = sl.main {
                    let wi = index[k][2];
                    x0[wi] = mt.expansion_log_d2 - 0.1;
                    let z2 = mt.jam_per_gain.ln();
                    objective.push(Box::new(move |x| {
                        let mut s = Smooth::zero(n);
                        s.value = mt.surrogate(x[wi], a);
                        let sg = sigmoid(z2 - a * x[wi]);
                        let s1 = sigmoid(
                            (mt.jam_per_gain / (1.0 + mt.snr)).ln() - a * mt.expansion_log_d2,
                        );
                        s.add_g(wi, -a * s1 + a * sg);
                        s.add_h(wi, wi, -a * a * sg * (1.0 - sg));
                        s
                    }));
                    // S_lin(q) - e^w > 0.
                    constraints.push(Box::new(move |x| {
                        let mut s = Smooth::zero(n);
                        let ew = x[wi].exp();
                        let g = mt.d2_gradient;
                        s.value = g.x * x[i] + g.y * x[i + 1] + mt.d2_offset - ew;
                        s.add_g(i, g.x);
                        s.add_g(i + 1, g.y);
                        s.add_g(wi, -ew);
                        s.add_h(wi, wi, -ew);
                        s
                    }));
                }
                if let Some(et) = sl.eve {
                    let (vi, ri) = (index[k][3], index[k][4]);
                    let rho0 = (d.q_j()[k] - sl.eve_disc.estimate).norm() + 0.05;
                    x0[vi] = et.expansion_log_d2 + 0.1;
                    x0[ri] = rho0;
                    let z3 = (et.jam_per_gain / (1.0 + et.snr)).ln();
                    let s4 = sigmoid(et.jam_per_gain.ln() - a * et.expansion_log_d2);
                    objective.push(Box::new(move |x| {
                        let mut s = Smooth::zero(n);
                        s.value = et.surrogate(x[vi], a);
                        let sg = sigmoid(z3 - a * x[vi]);
                        s.add_g(vi, a * sg - a * s4);
                        s.add_h(vi, vi, -a * a * sg * (1.0 - sg));
                        s
                    }));
                    // rho^2 - ||q - w_E||^2 > 0 (the second-order cone's barrier) and rho > 0.
                    let we = sl.eve_disc.estimate;
                    constraints.push(Box::new(move |x| {
                        let mut s = Smooth::zero(n);
                        let (dx, dy) = (x[i] - we.x, x[i + 1] - we.y);
                        s.value = x[ri] * x[ri] - dx * dx - dy * dy;
                        s.add_g(ri, 2.0 * x[ri]);
                        s.add_g(i, -2.0 * dx);
                        s.add_g(i + 1, -2.0 * dy);
                        s.add_h(ri, ri, 2.0);
                        s.add_h(i, i, -2.0);
                        s.add_h(i + 1, i + 1, -2.0);
                        s
                    }));
                    constraints.push(Box::new(move |x| {
                        let mut s = Smooth::zero(n);
                        s.value = x[ri];
                        s.add_g(ri, 1.0);
                        s
                    }));
                    // e^(v^k) (1 + v - v^k) - (rho + R_E)^2 - H^2 > 0.
                    let (re, h) = (sl.eve_disc.radius, sur.altitude);
                    constraints.push(Box::new(move |x| {
                        let mut s = Smooth::zero(n);
                        let vk = et.expansion_log_d2;
                        let ek = vk.exp();
                        let r = x[ri] + re;
                        s.value = ek * (1.0 + x[vi] - vk) - r * r - h * h;
                        s.add_g(vi, ek);
                        s.add_g(ri, -2.0 * r);
                        s.add_h(ri, ri, -2.0);
                        s
                    }));
                }
            }
            let constant: f64 = (1..slots).map(|k| sur.slots[k].constant_nats).sum();
            let problem = BarrierProblem {
                n,
                objective,
                constraints,
            };
            let x = problem.solve(x0);
            let barrier_route: Vec<Vec2> = std::iter::once(d.q_j()[0])
                .chain((1..slots).map(|k| Vec2::new(x[pos(k)], x[pos(k) + 1])))
                .collect();
            let value = |route: &[Vec2]| -> f64 {
                (1..slots)
                    .map(|k| sur.slot_surrogate_nats(k, route[k]))
                    .sum()
            };
            let (vb, vc) = (value(&barrier_route), value(&clarabel.route));
            let gap = barrier_route
                .iter()
                .zip(&clarabel.route)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max);
            eprintln!(
                "q_J {scheme} seed {seed}: surrogate barrier {vb:.10} Clarabel {vc:.10} (diff {:.1e}), route gap {gap:.1e}, start {:.10}",
                vb - vc,
                value(d.q_j())
            );
            // The lifted barrier optimum equals the reduced surrogate at its route.
            assert!((problem.objective_value(&x) + constant - vb).abs() < 1e-6);
            assert!(
                (vb - vc).abs() < 1e-5,
                "{scheme} seed {seed}: barrier {vb} vs Clarabel {vc}"
            );
        }
    }
}

#[test]
fn softplus_helpers_match_their_definitions() {
    for x in [-30.0, -1.0, 0.0, 0.5, 30.0] {
        let f: f64 = x;
        assert!((softplus(f) - f.exp().ln_1p()).abs() < 1e-12);
        assert!((sigmoid(f) - 1.0 / (1.0 + (-f).exp())).abs() < 1e-15);
    }
}
