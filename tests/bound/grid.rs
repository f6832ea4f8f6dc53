//! The bound against an independent brute-force optimum of tiny missions (N = 3): every route
//! on a lattice that keeps the speed, launch, landing and zone constraints, every power
//! sequence on a grid within the budgets, zeta EH-tight, the safety distance kept; the grid's
//! best design (a feasible design, so at most the optimum) must be at most the bound.

use super::common::mission;
use uavsim::audit::audit;
use uavsim::bound::{default_options, scheme_bound};
use uavsim::geom::Vec2;
use uavsim::link::SlotDesign;
use uavsim::{Design, Mission, Scheme};

/// Three slots of step 0.4 (T = 0.24 s at 5 per s), short routes near D.
fn tiny() -> Mission {
    mission(&[
        "time.slots=3",
        "time.duration_s=0.24",
        "source.start=[0.0, 1.0]",
        "source.end=[0.4, 1.0]",
        "jammer.start=[1.2, -0.6]",
        "jammer.end=[1.6, -0.6]",
    ])
}

/// Every route `start, q1, q2` with `q1`, `q2` on the lattice `start + h (i, j)` that keeps
/// C5-C7 and the zone (with a hair of margin so that rounding cannot break them).
fn routes(m: &Mission, start: Vec2, end: Vec2, h: f64) -> Vec<[Vec2; 3]> {
    let d = m.step() * (1.0 - 1e-9);
    let zone = m.geometry.zone_radius * (1.0 - 1e-9);
    let k = (d / h).floor() as i32;
    let near = |c: Vec2| -> Vec<Vec2> {
        let mut v = Vec::new();
        for i in -2 * k..=2 * k {
            for j in -2 * k..=2 * k {
                let q = start + Vec2::new(i as f64 * h, j as f64 * h);
                if (q - c).norm() <= d && (q - m.geometry.destination).norm() <= zone {
                    v.push(q);
                }
            }
        }
        v
    };
    let mut out = Vec::new();
    for q1 in near(start) {
        for q2 in near(q1) {
            if (q2 - end).norm() <= d {
                out.push([start, q1, q2]);
            }
        }
    }
    out
}

/// Every power triple with values `k * step` (up to the peak) whose mean is within the budget.
fn powers(average: f64, peak: f64, step: f64) -> Vec<[f64; 3]> {
    let levels: Vec<f64> = (0..)
        .map(|k| k as f64 * step)
        .take_while(|&p| p <= peak)
        .collect();
    let mut out = Vec::new();
    for &a in &levels {
        for &b in &levels {
            for &c in &levels {
                if a + b + c <= 3.0 * average {
                    out.push([a, b, c]);
                }
            }
        }
    }
    out
}

/// The slot's true secrecy rate with zeta EH-tight, `None` when EH or the safety distance
/// fails.
fn slot_value(
    m: &Mission,
    scheme: Scheme,
    p_s: f64,
    p_j: f64,
    q_s: Vec2,
    q_j: Vec2,
) -> Option<(f64, f64)> {
    let link = m.link_model();
    if scheme.has_jammer() && (q_s - q_j).norm() < m.geometry.safety_distance {
        return None;
    }
    let mut s = SlotDesign {
        p_s,
        p_j,
        zeta: 0.0,
        q_s,
        q_j,
    };
    s.zeta = link.eh_tight_psr(scheme, &s);
    (link.harvested_power(scheme, &s) >= link.eh_threshold_mw * (1.0 - 1e-12))
        .then(|| (link.secrecy_rate(scheme, &s), s.zeta))
}

/// The grid's best design of `scheme` and its ASR.
fn grid_optimum(m: &Mission, scheme: Scheme, h: f64, step: f64) -> (f64, Design) {
    let source = routes(m, m.source.start, m.source.end, h);
    let jammer = if scheme.has_jammer() {
        routes(m, m.jammer.start, m.jammer.end, h)
    } else {
        vec![[m.jammer.start, m.jammer.start, m.jammer.start]]
    };
    let p_s = powers(m.source.average_power_mw, m.source.peak_power_mw, step);
    let p_j = if scheme.has_jammer() {
        powers(m.jammer.average_power_mw, m.jammer.peak_power_mw, step)
    } else {
        vec![[0.0; 3]]
    };
    let mut best = (f64::NEG_INFINITY, None);
    for rs in &source {
        for rj in &jammer {
            for ps in &p_s {
                for pj in &p_j {
                    let slots: Option<Vec<(f64, f64)>> = (0..3)
                        .map(|n| slot_value(m, scheme, ps[n], pj[n], rs[n], rj[n]))
                        .collect();
                    let Some(slots) = slots else { continue };
                    let asr = slots.iter().map(|s| s.0).sum::<f64>() / 3.0;
                    if asr > best.0 {
                        let zeta = slots.iter().map(|s| s.1).collect();
                        best = (asr, Some((rs, rj, ps, pj, zeta)));
                    }
                }
            }
        }
    }
    let (rs, rj, ps, pj, zeta) = best.1.expect("a feasible grid point");
    let design = Design::new(ps.to_vec(), pj.to_vec(), zeta, rs.to_vec(), rj.to_vec());
    (best.0, design)
}

#[test]
fn bound_is_at_or_above_the_brute_force_grid_optimum_of_tiny_missions() {
    let m = tiny();
    for &scheme in Scheme::all() {
        let (h, step) = if scheme.has_jammer() {
            (0.2, 0.5)
        } else {
            (0.1, 0.125)
        };
        let (asr, design) = grid_optimum(&m, scheme, h, step);
        let a = audit(&m, scheme, &design);
        assert!(
            a.passes(1e-9),
            "{scheme}: the grid's best design breaks C1-C15 by {}",
            a.max_violation
        );
        assert!((design.asr(&m.link_model(), scheme) - asr).abs() < 1e-12);
        let bound = scheme_bound(
            &uavsim::plan::Planning::nominal(&m),
            scheme,
            &default_options(),
        );
        eprintln!(
            "tiny {scheme}: grid optimum {asr:.5}, bound {:.5}",
            bound.upper_bound_bps_hz
        );
        assert!(
            asr <= bound.upper_bound_bps_hz,
            "{scheme}: grid optimum {asr} above the bound {}",
            bound.upper_bound_bps_hz
        );
    }
}
