//! The trajectory surrogates (q_S: P9/P11, q_J: P14): global lower bounds of the true block
//! objective, tight at the expansion point, over inner approximations of the feasible set; and
//! the Clarabel blocks' results keep the audit and do not lower the true objective.

use super::common::{missions, perturb, random_design, rng, with_q_j, with_q_s};
use rand::RngExt;
use uavsim::audit::audit;
use uavsim::geom::Vec2;
use uavsim::plan::paper::jammer_trajectory::JammerTrajectorySurrogate;
use uavsim::plan::paper::source_trajectory::SourceTrajectorySurrogate;
use uavsim::plan::Planning;
use uavsim::solve::conic::ConicSettings;
use uavsim::Scheme;

const SAMPLES: u64 = 3;

#[test]
fn source_surrogate_is_a_global_lower_bound_tight_at_the_expansion_point() {
    for (name, m) in missions() {
        let link = m.link_model();
        for &scheme in Scheme::all() {
            for k in 0..SAMPLES {
                let mut r = rng(21, k);
                let d = random_design(&m, scheme, &mut r);
                let sur = SourceTrajectorySurrogate::new(&Planning::nominal(&m), scheme, &d);
                let at = sur.objective(d.q_s());
                let truth = d.smooth_objective(&link, scheme);
                assert!(
                    (at - truth).abs() < 1e-12,
                    "{name} {scheme}: {at} vs {truth} at q^k"
                );
                for size in [0.01, 0.1, 0.5, 2.0] {
                    for _ in 0..20 {
                        let q = perturb(d.q_s(), size, &mut r);
                        let s = sur.objective(&q);
                        let t = with_q_s(&d, q).smooth_objective(&link, scheme);
                        assert!(
                            s <= t + 1e-12,
                            "{name} {scheme} size {size}: surrogate {s} > true {t}"
                        );
                    }
                }
                // Per slot, including positions far away.
                for n in 0..d.slots() {
                    for _ in 0..10 {
                        let q = Vec2::new(r.random_range(-4.0..4.0), r.random_range(-4.0..4.0));
                        let s = sur.slot_surrogate_nats(n, q);
                        let mut slot = d.slot(n);
                        slot.q_s = q;
                        let t = link.smooth_secrecy_rate(scheme, &slot) * std::f64::consts::LN_2;
                        assert!(s <= t + 1e-12, "{name} {scheme} slot {n}: {s} > {t}");
                    }
                }
            }
        }
    }
}

#[test]
fn jammer_surrogate_is_a_global_lower_bound_tight_at_the_expansion_point() {
    for (name, m) in missions() {
        let link = m.link_model();
        for scheme in [Scheme::Fuj, Scheme::Gjt] {
            for k in 0..SAMPLES {
                let mut r = rng(22, k);
                let d = random_design(&m, scheme, &mut r);
                let sur = JammerTrajectorySurrogate::new(&Planning::nominal(&m), scheme, &d);
                let at = sur.objective(d.q_j());
                let truth = d.smooth_objective(&link, scheme);
                assert!(
                    (at - truth).abs() < 1e-12,
                    "{name} {scheme}: {at} vs {truth} at q^k"
                );
                for size in [0.01, 0.1, 0.5, 2.0] {
                    for _ in 0..20 {
                        let q = perturb(d.q_j(), size, &mut r);
                        let s = sur.objective(&q);
                        let t = with_q_j(&d, q).smooth_objective(&link, scheme);
                        assert!(
                            s <= t + 1e-12,
                            "{name} {scheme} size {size}: surrogate {s} > true {t}"
                        );
                    }
                }
                for n in 0..d.slots() {
                    for _ in 0..10 {
                        let q = Vec2::new(r.random_range(-4.0..4.0), r.random_range(-4.0..4.0));
                        let s = sur.slot_surrogate_nats(n, q);
                        let mut slot = d.slot(n);
                        slot.q_j = q;
                        let t = link.smooth_secrecy_rate(scheme, &slot) * std::f64::consts::LN_2;
                        assert!(s <= t + 1e-12, "{name} {scheme} slot {n}: {s} > {t}");
                    }
                }
            }
        }
    }
}

/// The discs (zone and EH) and the linearised safety distance are inner approximations: a
/// position inside them meets C12/C13, C15 and C11 of the true problem.
#[test]
fn route_constraints_are_inner_approximations() {
    for (name, m) in missions() {
        let link = m.link_model();
        for scheme in [Scheme::Fuj, Scheme::Gjt, Scheme::Woj] {
            let mut r = rng(23, 0);
            let d = random_design(&m, scheme, &mut r);
            let src = SourceTrajectorySurrogate::new(&Planning::nominal(&m), scheme, &d);
            let jam = scheme
                .has_jammer()
                .then(|| JammerTrajectorySurrogate::new(&Planning::nominal(&m), scheme, &d));
            let mut inside = 0;
            for n in 1..d.slots() {
                for _ in 0..40 {
                    let q = Vec2::new(r.random_range(-4.0..4.0), r.random_range(-4.0..4.0));
                    let mut slot = d.slot(n);
                    slot.q_s = q;
                    if (q - m.geometry.destination).norm() <= src.route.radius[n] {
                        inside += 1;
                        assert!(
                            link.harvested_power(scheme, &slot) >= link.eh_threshold_mw - 1e-15,
                            "{name} {scheme}: EH"
                        );
                        assert!(
                            (q - m.geometry.destination).norm() <= m.geometry.zone_radius + 1e-12
                        );
                    }
                    if let Some(sep) = &src.route.separation {
                        let (g, c) = sep.half_plane(n);
                        if g.dot(&q) + c >= 0.0 {
                            assert!((q - d.q_j()[n]).norm() >= m.geometry.safety_distance - 1e-12);
                        }
                    }
                    if let Some(jam) = &jam {
                        let mut slot = d.slot(n);
                        slot.q_j = q;
                        if (q - m.geometry.destination).norm() <= jam.route.radius[n] {
                            assert!(
                                link.harvested_power(scheme, &slot) >= link.eh_threshold_mw - 1e-15,
                                "{name} {scheme}: EH (q_J)"
                            );
                        }
                        let (g, c) = jam.route.separation.as_ref().unwrap().half_plane(n);
                        if g.dot(&q) + c >= 0.0 {
                            assert!((q - d.q_s()[n]).norm() >= m.geometry.safety_distance - 1e-12);
                        }
                    }
                }
            }
            assert!(inside > 0, "{name} {scheme}: no sample inside the discs");
            // The expansion point itself is feasible for the surrogate's constraints.
            assert!(src.route.violation(d.q_s()) <= 1e-12);
            if let Some(jam) = &jam {
                assert!(jam.route.violation(d.q_j()) <= 1e-12);
            }
        }
    }
}

#[test]
fn trajectory_blocks_keep_the_audit_and_do_not_lower_the_objective() {
    let settings = ConicSettings::default();
    for (name, m) in missions() {
        let link = m.link_model();
        for &scheme in Scheme::all() {
            for k in 0..2 {
                let d = random_design(&m, scheme, &mut rng(24, k));
                let before = d.smooth_objective(&link, scheme);
                let sur = SourceTrajectorySurrogate::new(&Planning::nominal(&m), scheme, &d);
                let solve = sur.solve(&settings);
                assert!(
                    solve.solution.is_usable(),
                    "{name} {scheme}: {:?}",
                    solve.solution.status
                );
                let after = with_q_s(&d, solve.route.clone());
                let a = audit(&m, scheme, &after);
                assert!(
                    a.max_violation <= 1e-7,
                    "{name} {scheme} q_S: {:?}",
                    a.worst()
                );
                let t = after.smooth_objective(&link, scheme);
                // The chain true(q*) >= surrogate(q*) >= surrogate(q^k) = true(q^k), up to the
                // solver's tolerance.
                assert!(t >= before - 1e-8, "{name} {scheme} q_S: {t} < {before}");
                let s = sur.objective(&solve.route);
                assert!(s >= before - 1e-8 && t >= s - 1e-12);
                // Clarabel's objective is the surrogate at its solution (the cones encode it).
                let reduced: f64 = (1..d.slots())
                    .map(|n| sur.slot_surrogate_nats(n, solve.route[n]))
                    .sum();
                assert!(
                    (reduced - solve.solver_surrogate_nats).abs() < 1e-6 * reduced.abs().max(1.0),
                    "{name} {scheme} q_S: Clarabel {} vs surrogate {reduced}",
                    solve.solver_surrogate_nats
                );
                if !scheme.has_jammer() {
                    continue;
                }
                let d = after;
                let before = t;
                let sur = JammerTrajectorySurrogate::new(&Planning::nominal(&m), scheme, &d);
                let solve = sur.solve(&settings);
                assert!(
                    solve.solution.is_usable(),
                    "{name} {scheme}: {:?}",
                    solve.solution.status
                );
                let after = with_q_j(&d, solve.route.clone());
                let a = audit(&m, scheme, &after);
                assert!(
                    a.max_violation <= 1e-7,
                    "{name} {scheme} q_J: {:?}",
                    a.worst()
                );
                let t = after.smooth_objective(&link, scheme);
                assert!(t >= before - 1e-8, "{name} {scheme} q_J: {t} < {before}");
                let reduced: f64 = (1..d.slots())
                    .map(|n| sur.slot_surrogate_nats(n, solve.route[n]))
                    .sum();
                assert!(
                    (reduced - solve.solver_surrogate_nats).abs() < 1e-6 * reduced.abs().max(1.0),
                    "{name} {scheme} q_J: Clarabel {} vs surrogate {reduced}",
                    solve.solver_surrogate_nats
                );
            }
        }
    }
}
