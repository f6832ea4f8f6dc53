//! The power blocks: P2 (source) is solved to global optimality by its closed form; P4 (jammer)
//! is a lower bound of P3 tight at the expansion point, solved exactly by its closed form; both
//! keep the audit and do not lower the smooth objective.

use super::common::{missions, random_design, rng};
use rand::RngExt;
use uavsim::audit::audit;
use uavsim::plan::paper::power::{
    allocate_source_power, jammer_power_block, source_power_block, SourcePowerSlot,
};
use uavsim::plan::Planning;
use uavsim::Scheme;

const SAMPLES: u64 = 4;
const GRID: usize = 4001;

fn grid(lo: f64, hi: f64) -> impl Iterator<Item = f64> {
    (0..GRID).map(move |i| lo + (hi - lo) * i as f64 / (GRID - 1) as f64)
}

#[test]
fn source_power_is_globally_optimal_for_p2() {
    for (name, m) in missions() {
        let budget = m.source.average_power_mw * m.time.slots as f64;
        let peak = m.source.peak_power_mw;
        for &scheme in Scheme::all() {
            for k in 0..SAMPLES {
                let mut r = rng(11, k);
                let d = random_design(&m, scheme, &mut r);
                let (slots, alloc) = source_power_block(&Planning::nominal(&m), scheme, &d);
                let p = &alloc.power_mw;
                let lambda = alloc.multiplier;
                // Feasible: EH lower bound, peak, budget.
                for (s, &pn) in slots.iter().zip(p) {
                    assert!(pn >= s.lower_mw - 1e-15 && pn <= peak.max(s.lower_mw) + 1e-15);
                }
                let total: f64 = p.iter().sum();
                assert!(total <= budget * (1.0 + 1e-12), "{name} {scheme}: budget");
                // Complementary slackness: a positive multiplier only with the budget spent.
                assert!(
                    lambda == 0.0 || (budget - total).abs() <= 1e-9 * budget,
                    "{name} {scheme}: lambda {lambda} with {total} of {budget}"
                );
                // Each slot maximises its Lagrangian f_n(P) - lambda P over [lb_n, P_hat]: checked
                // against a fine grid. With complementary slackness this makes the allocation
                // the global optimum of P2 (weak duality), although P2 is not concave.
                for (n, s) in slots.iter().enumerate() {
                    let best = s.objective(p[n]) - lambda * p[n];
                    for x in grid(s.lower_mw, peak.max(s.lower_mw)) {
                        assert!(
                            s.objective(x) - lambda * x <= best + 1e-11,
                            "{name} {scheme} sample {k} slot {n}: grid point {x} beats {}",
                            p[n]
                        );
                    }
                }
                // And no random feasible allocation does better.
                let value =
                    |q: &[f64]| -> f64 { slots.iter().zip(q).map(|(s, &x)| s.objective(x)).sum() };
                let opt = value(p);
                for _ in 0..200 {
                    let mut q: Vec<f64> = slots
                        .iter()
                        .map(|s| r.random_range(s.lower_mw..=peak.max(s.lower_mw)))
                        .collect();
                    let lb: f64 = slots.iter().map(|s| s.lower_mw).sum();
                    let sum: f64 = q.iter().sum();
                    if sum > budget {
                        // Shrink the part above the lower bounds onto the budget.
                        let f = (budget - lb) / (sum - lb);
                        for (x, s) in q.iter_mut().zip(&slots) {
                            *x = s.lower_mw + (*x - s.lower_mw) * f;
                        }
                    }
                    assert!(
                        value(&q) <= opt + 1e-9,
                        "{name} {scheme}: random allocation beats P2's"
                    );
                }
            }
        }
    }
}

/// The same multiplier logic with a brute-force per-slot search: for each multiplier, each slot
/// takes its best grid point; bisection on the multiplier meets the budget. The closed form must
/// be at least as good.
#[test]
fn source_power_beats_a_brute_force_dual_search() {
    let (name, m) = &missions()[0];
    let budget = m.source.average_power_mw * m.time.slots as f64;
    let peak = m.source.peak_power_mw;
    for &scheme in Scheme::all() {
        for k in 0..2 {
            let d = random_design(m, scheme, &mut rng(12, k));
            let (slots, alloc) = source_power_block(&Planning::nominal(m), scheme, &d);
            let brute = |lambda: f64| -> Vec<f64> {
                slots
                    .iter()
                    .map(|s| {
                        grid(s.lower_mw, peak.max(s.lower_mw))
                            .map(|x| (s.objective(x) - lambda * x, x))
                            .fold(
                                (f64::NEG_INFINITY, 0.0),
                                |a, b| if b.0 > a.0 { b } else { a },
                            )
                            .1
                    })
                    .collect()
            };
            let sum = |p: &[f64]| p.iter().sum::<f64>();
            let mut p_brute = brute(0.0);
            if sum(&p_brute) > budget {
                let (mut lo, mut hi) = (0.0, 1.0);
                while sum(&brute(hi)) > budget {
                    hi *= 2.0;
                }
                for _ in 0..40 {
                    let mid = 0.5 * (lo + hi);
                    if sum(&brute(mid)) > budget {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                p_brute = brute(hi);
            }
            let value =
                |p: &[f64]| -> f64 { slots.iter().zip(p).map(|(s, &x)| s.objective(x)).sum() };
            assert!(sum(&p_brute) <= budget * (1.0 + 1e-12));
            assert!(
                value(&alloc.power_mw) >= value(&p_brute) - 1e-12,
                "{name} {scheme}: closed form {} < brute force {}",
                value(&alloc.power_mw),
                value(&p_brute)
            );
            // ... and the brute force comes close (the grid is fine), so the two agree.
            assert!(
                value(&alloc.power_mw) - value(&p_brute)
                    < 1e-3 * value(&alloc.power_mw).abs().max(1.0)
            );
        }
    }
}

#[test]
fn source_power_handles_the_degenerate_slots() {
    // A <= B: lower bound; lambda = 0 with a slack budget: the peak.
    let s = |a: f64, b: f64, lb: f64| SourcePowerSlot {
        main_per_mw: a,
        eve_per_mw: b,
        harvest_per_mw: 1.0,
        harvest_rest_mw: 0.0,
        lower_mw: lb,
    };
    let slots = [s(10.0, 20.0, 0.3), s(100.0, 1.0, 0.0), s(0.0, 1.0, 0.0)];
    let alloc = allocate_source_power(&slots, 100.0, 2.0);
    assert_eq!(alloc.multiplier, 0.0);
    assert_eq!(alloc.power_mw, vec![0.3, 2.0, 0.0]);
    // A tight budget: all of it goes to the only useful slot, up to what is left.
    let alloc = allocate_source_power(&slots, 1.3, 2.0);
    assert!(
        (alloc.power_mw[1] - 1.0).abs() < 1e-12,
        "{:?}",
        alloc.power_mw
    );
    // B = 0 is plain water-filling: P = 1/lambda - 1/A.
    let one = [s(4.0, 0.0, 0.0), s(1.0, 0.0, 0.0)];
    let alloc = allocate_source_power(&one, 1.0, 10.0);
    let l = alloc.multiplier;
    assert!((alloc.power_mw[0] - (1.0 / l - 0.25)).abs() < 1e-9);
    assert!((alloc.power_mw[1] - (1.0 / l - 1.0).max(0.0)).abs() < 1e-9);
}

#[test]
fn jammer_surrogate_is_a_tight_lower_bound_and_solved_exactly() {
    for (name, m) in missions() {
        let link = m.link_model();
        let budget = m.jammer.average_power_mw * m.time.slots as f64;
        let peak = m.jammer.peak_power_mw;
        for scheme in [Scheme::Fuj, Scheme::Gjt] {
            for k in 0..SAMPLES {
                let mut r = rng(13, k);
                let d = random_design(&m, scheme, &mut r);
                let (slots, alloc) = jammer_power_block(&Planning::nominal(&m), scheme, &d);
                let nu = alloc.multiplier;
                let p = &alloc.power_mw;
                for (n, s) in slots.iter().enumerate() {
                    // Lower bound everywhere, equal at the expansion point.
                    assert!(
                        (s.surrogate(d.p_j_mw()[n]) - s.objective(d.p_j_mw()[n])).abs() < 1e-13
                    );
                    for _ in 0..50 {
                        let x = r.random_range(0.0..peak);
                        assert!(
                            s.surrogate(x) <= s.objective(x) + 1e-13,
                            "{name} {scheme}: surrogate above P3"
                        );
                    }
                    // The closed form maximises the slot's Lagrangian of P4.
                    let best = s.surrogate(p[n]) - nu * p[n];
                    for x in grid(s.lower_mw, peak.max(s.lower_mw)) {
                        assert!(
                            s.surrogate(x) - nu * x <= best + 1e-11,
                            "{name} {scheme} slot {n}"
                        );
                    }
                }
                let total: f64 = p.iter().sum();
                assert!(total <= budget * (1.0 + 1e-12));
                assert!(nu == 0.0 || (budget - total).abs() <= 1e-9 * budget);
                // The block keeps the audit and does not lower the smooth objective.
                let mut after = d.clone();
                after.p_j_mw_mut().copy_from_slice(p);
                assert!(audit(&m, scheme, &after).max_violation <= 1e-9);
                assert!(
                    after.smooth_objective(&link, scheme)
                        >= d.smooth_objective(&link, scheme) - 1e-12,
                    "{name} {scheme}: P_J block lowered the objective"
                );
            }
        }
    }
}

#[test]
fn source_power_block_keeps_the_audit_and_the_objective() {
    for (name, m) in missions() {
        let link = m.link_model();
        for &scheme in Scheme::all() {
            for k in 0..SAMPLES {
                let d = random_design(&m, scheme, &mut rng(14, k));
                let (_, alloc) = source_power_block(&Planning::nominal(&m), scheme, &d);
                let mut after = d.clone();
                after.p_s_mw_mut().copy_from_slice(&alloc.power_mw);
                let a = audit(&m, scheme, &after);
                assert!(a.max_violation <= 1e-9, "{name} {scheme}: {:?}", a.worst());
                assert!(
                    after.smooth_objective(&link, scheme)
                        >= d.smooth_objective(&link, scheme) - 1e-12
                );
            }
        }
    }
}

#[test]
fn psr_block_is_eh_tight_and_does_not_lower_the_objective() {
    for (name, m) in missions() {
        let link = m.link_model();
        for &scheme in Scheme::all() {
            for k in 0..SAMPLES {
                let d = random_design(&m, scheme, &mut rng(15, k));
                let mut after = d.clone();
                after.set_eh_tight_psr(&link, scheme);
                let a = audit(&m, scheme, &after);
                assert!(a.max_violation <= 1e-12, "{name} {scheme}: {:?}", a.worst());
                // Tight: zeta cannot grow in any slot without breaking EH.
                for s in after.slot_iter() {
                    let h = link.harvested_power(scheme, &s);
                    assert!(s.zeta == 0.0 || (h - link.eh_threshold_mw).abs() < 1e-12);
                }
                for (z0, z1) in d.zeta().iter().zip(after.zeta()) {
                    assert!(
                        z1 >= z0,
                        "{name} {scheme}: the tight zeta is the largest feasible"
                    );
                }
                assert!(after.smooth_objective(&link, scheme) >= d.smooth_objective(&link, scheme));
            }
        }
    }
}
