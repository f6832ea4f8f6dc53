//! The loop of Algorithm 1: monotone accepted objective, audit, history bookkeeping, the
//! fixed point at the EH-tight baseline (docs/model.md section 6), the dependence on the initial
//! zeta, and the solver-failure path.

use super::common::mission;
use uavsim::audit::audit;
use uavsim::mission::Method;
use uavsim::plan::paper::{
    block_sequence, initial_design, run, Algorithm1Options, InitialPsr, ROUNDING_TOLERANCE,
};
use uavsim::plan::plan_scheme;
use uavsim::plan::Planning;
use uavsim::plan::AUDIT_TOLERANCE;
use uavsim::plan_file::Block;
use uavsim::plan_file::{ConicStatus, StepStatus};
use uavsim::plan_file::{HistoryEntry, PlanStatus};
use uavsim::solve::conic::ConicSettings;
use uavsim::Scheme;

/// Every block of every iteration is in the history in order; accepted entries never lower the
/// objective; rejected ones keep the previous objective and say why.
fn check_history(scheme: Scheme, history: &[HistoryEntry], iterations: usize) {
    assert_eq!(history[0].block, Block::Init);
    let blocks = block_sequence(scheme);
    let mut last = history[0].objective_bps_hz;
    for (i, h) in history[1..].iter().enumerate() {
        assert_eq!(h.iteration, i / blocks.len() + 1);
        assert_eq!(h.block, blocks[i % blocks.len()]);
        if h.accepted {
            assert!(
                h.objective_bps_hz >= last - ROUNDING_TOLERANCE,
                "{scheme}: accepted a decrease"
            );
        } else {
            assert_eq!(
                h.objective_bps_hz, last,
                "{scheme}: a rejected block changed the iterate"
            );
            assert!(!h.note.is_empty(), "{scheme}: rejection without a note");
        }
        last = h.objective_bps_hz;
    }
    assert_eq!(history.last().unwrap().iteration, iterations);
}

#[test]
fn paper_mission_plans_are_feasible_and_frozen_at_the_baseline() {
    let m = mission(&[]);
    let link = m.link_model();
    for &scheme in Scheme::all() {
        let base = plan_scheme(&m, scheme, Method::Baseline).unwrap();
        let plan = plan_scheme(&m, scheme, Method::Paper).unwrap();
        assert_eq!(plan.status, PlanStatus::Converged);
        assert!(
            plan.audit.max_violation <= AUDIT_TOLERANCE,
            "{scheme}: {:?}",
            plan.audit.worst()
        );
        assert!(plan.smooth_objective_bps_hz >= base.smooth_objective_bps_hz - ROUNDING_TOLERANCE);
        check_history(scheme, &plan.history, plan.iterations);
        // docs/model.md: from the EH-tight zeta the baseline is a fixed point. What moves is the
        // solver's feasibility tolerance (docs/planner.md): routes by < 1e-3, ASR by < 1e-4.
        let moved = plan
            .design
            .q_s()
            .iter()
            .zip(base.design.q_s())
            .chain(plan.design.q_j().iter().zip(base.design.q_j()))
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        assert!(moved < 1e-3, "{scheme}: moved {moved}");
        assert!((plan.asr_bps_hz - base.asr_bps_hz).abs() < 1e-4, "{scheme}");
        assert_eq!(
            plan.iterations, 1,
            "{scheme}: more than one iteration at a fixed point"
        );
        // The plan's numbers are the design's.
        assert_eq!(plan.asr_bps_hz, plan.design.asr(&link, scheme));
    }
}

#[test]
fn baseline_reproduces_the_model_cross_check() {
    // docs/model.md section 6: FUJ 8.446, GJT 0.469, WoJ 0.717 bits/s/Hz (ours: WoJ 0.71749).
    let m = mission(&[]);
    for (scheme, want) in [
        (Scheme::Fuj, 8.446),
        (Scheme::Gjt, 0.469),
        (Scheme::Woj, 0.717),
    ] {
        let p = plan_scheme(&m, scheme, Method::Baseline).unwrap();
        assert!(
            (p.asr_bps_hz - want).abs() < 1e-3,
            "{scheme}: {}",
            p.asr_bps_hz
        );
        assert_eq!(p.status, PlanStatus::NotOptimised);
    }
}

#[test]
fn from_half_the_tight_zeta_one_productive_iteration_then_frozen() {
    let m = mission(&[]);
    let link = m.link_model();
    for &scheme in Scheme::all() {
        let initial = initial_design(&Planning::nominal(&m), scheme, InitialPsr::ScaledTight(0.5));
        let before = initial.smooth_objective(&link, scheme);
        let (design, r) = run(
            &Planning::nominal(&m),
            scheme,
            initial,
            &Algorithm1Options::from_mission(&Planning::nominal(&m)),
        )
        .unwrap();
        assert_eq!(r.status, PlanStatus::Converged, "{scheme}");
        check_history(scheme, &r.history, r.iterations);
        let end_of = |k: usize| {
            r.history
                .iter()
                .rev()
                .find(|h| h.iteration == k)
                .unwrap()
                .objective_bps_hz
        };
        // The first iteration raises the objective by far more than the tolerance, the second
        // by less: the paper's rule stops after two.
        assert!(
            end_of(1) - before > 0.25,
            "{scheme}: first iteration {before} -> {}",
            end_of(1)
        );
        assert_eq!(r.iterations, 2, "{scheme}");
        assert!(end_of(2) - end_of(1) < m.planner.tolerance);
        assert!(audit(&m, scheme, &design).max_violation <= AUDIT_TOLERANCE);
    }
}

#[test]
fn an_infeasible_start_is_refused() {
    let m = mission(&[]);
    let mut d = initial_design(&Planning::nominal(&m), Scheme::Gjt, InitialPsr::EhTight);
    d.p_s_mw_mut()[3] = 5.0; // above the peak
    let err = run(
        &Planning::nominal(&m),
        Scheme::Gjt,
        d,
        &Algorithm1Options::from_mission(&Planning::nominal(&m)),
    )
    .unwrap_err();
    assert!(err.to_string().contains("C2"), "{err}");
}

#[test]
fn a_solver_failure_is_recorded_and_keeps_the_last_good_iterate() {
    let m = mission(&["time.slots=30"]);
    let link = m.link_model();
    let options = Algorithm1Options {
        conic: ConicSettings {
            max_iter: 2,
            ..ConicSettings::default()
        },
        ..Algorithm1Options::from_mission(&Planning::nominal(&m))
    };
    let initial = initial_design(
        &Planning::nominal(&m),
        Scheme::Fuj,
        InitialPsr::ScaledTight(0.5),
    );
    let (design, r) = run(&Planning::nominal(&m), Scheme::Fuj, initial, &options).unwrap();
    assert_eq!(r.status, PlanStatus::SolverFailure);
    let last = r.history.last().unwrap();
    assert!(
        last.block == Block::SourceTrajectory || last.block == Block::JammerTrajectory,
        "{}",
        last.block
    );
    assert_eq!(
        last.solver_status,
        StepStatus::Conic(ConicStatus::MaxIterations)
    );
    assert!(!last.accepted && last.note.contains("no usable solution"));
    // Nothing runs after the failure; the design returned is the last kept iterate.
    assert_eq!(r.iterations, 1);
    let kept = &r.history[r.history.len() - 2];
    assert_eq!(
        design.smooth_objective(&link, Scheme::Fuj),
        kept.objective_bps_hz
    );
    assert_eq!(last.objective_bps_hz, kept.objective_bps_hz);
    assert!(audit(&m, Scheme::Fuj, &design).max_violation <= AUDIT_TOLERANCE);
}

#[test]
fn woj_with_a_zone_too_wide_for_the_source_alone_is_refused() {
    // 8.0 is inside the two-UAV bound (9.43) but outside WoJ's (7.08): docs/model.md section 2.
    let m = mission(&["geometry.zone_radius=8.0"]);
    let err = plan_scheme(&m, Scheme::Woj, Method::Paper).unwrap_err();
    match err.innermost() {
        uavsim::error::Error::Infeasible(e) => {
            let reachable = e.reachable.expect("the largest zone WoJ reaches");
            assert!((reachable - 7.08).abs() < 0.005, "{reachable}");
        }
        other => panic!("not an infeasible mission: {other}"),
    }
    assert_eq!(err.exit_code(), uavsim::error::exit_code::BAD_INPUT);
    assert!(err.to_string().contains("7.08"), "{err}");
}

#[test]
fn the_other_missions_plan_feasibly() {
    for sets in [
        vec!["geometry.eve_estimate=[1.0, 0.0]"],
        vec!["link.path_loss_exponent=3.0"],
        vec!["geometry.eve_radius=0.6"],
        vec!["time.slots=50"],
    ] {
        let m = mission(&sets);
        for &scheme in Scheme::all() {
            let initial =
                initial_design(&Planning::nominal(&m), scheme, InitialPsr::ScaledTight(0.5));
            let (design, r) = run(
                &Planning::nominal(&m),
                scheme,
                initial,
                &Algorithm1Options::from_mission(&Planning::nominal(&m)),
            )
            .unwrap();
            assert_ne!(r.status, PlanStatus::SolverFailure, "{sets:?} {scheme}");
            check_history(scheme, &r.history, r.iterations);
            assert!(
                audit(&m, scheme, &design).max_violation <= AUDIT_TOLERANCE,
                "{sets:?} {scheme}"
            );
        }
    }
}

#[test]
fn the_initial_point_is_the_baseline_unless_it_cannot_harvest() {
    let m = mission(&[]);
    for &scheme in Scheme::all() {
        let d = initial_design(&Planning::nominal(&m), scheme, InitialPsr::EhTight);
        assert_eq!(
            d,
            uavsim::plan::baseline(&Planning::nominal(&m), scheme),
            "{scheme}"
        );
    }
    // alpha = 3: the average source power cannot power D alone near the launch site (WoJ), so
    // the source power is levelled; the budget is kept and EH met.
    let m = mission(&["link.path_loss_exponent=3.0"]);
    let base = uavsim::plan::baseline(&Planning::nominal(&m), Scheme::Woj);
    assert!(audit(&m, Scheme::Woj, &base).get("C15").unwrap().violation > 1e-3);
    let d = initial_design(&Planning::nominal(&m), Scheme::Woj, InitialPsr::EhTight);
    let a = audit(&m, Scheme::Woj, &d);
    assert!(a.max_violation <= 1e-9, "{:?}", a.worst());
    let mean = d.p_s_mw().iter().sum::<f64>() / d.slots() as f64;
    assert!((mean - m.source.average_power_mw).abs() < 1e-9);
}
