//! The joint trust-region step and the mode search of `eh-aware`
//! (src/plan/eh_aware/joint.rs, src/plan/eh_aware/mode_search.rs): the EH surrogate is a
//! global lower bound of the received power, tight at the expansion point; every candidate of the joint program passes the audit (the
//! constraints are conservative) on random designs of five missions; the finite-difference
//! model returns a quadratic's gradient and concave part; the loop never lowers the ASR and
//! escapes the EH freeze of the baseline; a solver failure is reported; and mode switches keep
//! budgets and EH.

use super::common::{mission, missions, random_design, rng};
use rand::RngExt;
use uavsim::audit::audit;
use uavsim::plan::context::Planning;
use uavsim::plan::eh_aware::joint::{
    concave_model, joint_step, joint_step_in, polish, ActiveSet, JointSolvers, PolishSettings,
    ReceivedTermBound,
};
use uavsim::plan::eh_aware::mode_search::{moves, switch_slots};
use uavsim::plan::eh_aware::polish_settings;
use uavsim::plan::paper::{initial_design, InitialPsr};
use uavsim::plan::AUDIT_TOLERANCE;
use uavsim::plan_file::PlanStatus;
use uavsim::plan_file::{Block, ConicStatus, StepStatus};
use uavsim::solve::banded::BandedSettings;
use uavsim::solve::conic::ConicSettings;
use uavsim::{Design, Scheme};

/// A random design with zeta EH-tight (as every design of `eh-aware` is).
fn tight_random_design(m: &uavsim::mission::Mission, scheme: Scheme, seed: u64) -> Design {
    let mut r = rng(seed, scheme as u64);
    let mut d = random_design(m, scheme, &mut r);
    d.set_eh_tight_psr(&m.link_model(), scheme);
    d
}

#[test]
fn received_term_bound_is_a_global_lower_bound_tight_at_the_expansion_point() {
    let mut checked = 0;
    for (name, m) in missions() {
        let link = m.link_model();
        let h2 = m.geometry.altitude.powi(2);
        let mut r = rng(71, 0);
        for _ in 0..2000 {
            let p0 = r.random_range(1e-4..2.0);
            let u0 = h2 + r.random_range(0.0..14.0);
            let b = ReceivedTermBound::new(&link, p0, u0, link.mean_gain_for_squared_distance(u0));
            // Tight at the expansion point.
            let at = p0 * link.mean_gain_for_squared_distance(u0);
            assert!((b.value(1.0, u0) - at).abs() <= 1e-12 * at, "{name}");
            // Below the true term everywhere (powers from 1e-3 to 100 times, any distance).
            let ratio = 10f64.powf(r.random_range(-3.0..2.0));
            let u = h2 + r.random_range(0.0..14.0);
            let truth = p0 * ratio * link.mean_gain_for_squared_distance(u);
            assert!(
                b.value(ratio, u) <= truth * (1.0 + 1e-12) + 1e-18,
                "{name}: bound {} above {truth} at ratio {ratio}, u {u} (p0 {p0}, u0 {u0})",
                b.value(ratio, u)
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 10_000);
}

#[test]
fn concave_model_returns_a_quadratics_gradient_and_concave_part() {
    // f(x) = c'x + (1/2) x'Hx with H indefinite: eigenvalues -2 and +1 (vectors (1,1)/sqrt2,
    // (1,-1)/sqrt2); the model must return c and the part with eigenvalue -2 only.
    let c = [0.3, -0.7];
    let h = [[-0.5, -1.5], [-1.5, -0.5]];
    let f = |x: &[f64]| {
        Some(
            c[0] * x[0]
                + c[1] * x[1]
                + 0.5
                    * (h[0][0] * x[0] * x[0] + 2.0 * h[0][1] * x[0] * x[1] + h[1][1] * x[1] * x[1]),
        )
    };
    let (g, m) = concave_model(f, 2).unwrap();
    assert!(
        (g[0] - c[0]).abs() < 1e-8 && (g[1] - c[1]).abs() < 1e-8,
        "{g:?}"
    );
    // -2 * (1,1)(1,1)'/2 = [[-1, -1], [-1, -1]].
    for i in 0..2 {
        for j in 0..2 {
            assert!((m[(i, j)] + 1.0).abs() < 1e-5, "{m}");
        }
    }
    // EH failing at a stencil point gives no model.
    assert!(concave_model(|x: &[f64]| (x[0] < 1e-5).then_some(0.0), 1).is_none());
}

#[test]
fn joint_candidates_pass_the_audit_on_random_designs() {
    let solvers = JointSolvers::default();
    let mut solved = 0;
    let mut banded = 0;
    for (name, m) in missions() {
        for &scheme in Scheme::all() {
            for (seed, rho) in [(81, 0.05), (82, 0.5), (83, 4.0)] {
                let d = tight_random_design(&m, scheme, seed);
                let step = joint_step(
                    &Planning::nominal(&m),
                    scheme,
                    &d,
                    &ActiveSet::Transmitting,
                    rho,
                    &solvers,
                );
                banded += usize::from(step.status == StepStatus::Banded);
                let cand = step.candidate.unwrap_or_else(|| {
                    panic!("{name} {scheme} rho {rho}: not solved ({})", step.status)
                });
                solved += 1;
                let a = audit(&m, scheme, &cand);
                assert!(
                    a.passes(AUDIT_TOLERANCE),
                    "{name} {scheme} rho {rho}: {:?}",
                    a.worst()
                );
                // The zero step is feasible, so the model's optimum predicts no loss.
                assert!(step.predicted_gain_bps_hz >= -1e-9, "{name} {scheme}");
                // Routes start at the launch sites.
                assert_eq!(cand.q_s()[0], d.q_s()[0]);
                assert_eq!(cand.q_j()[0], d.q_j()[0]);
            }
        }
    }
    assert_eq!(solved, 45);
    // Clarabel takes over only where the banded method fails: it should be rare.
    assert!(banded >= 40, "the banded method solved only {banded} of 45");
}

/// Both solvers of the joint step on the same programs: the banded method's optimum has the
/// objective Clarabel's has (the model's predicted gain), and its candidate passes the audit.
#[test]
fn the_banded_method_and_clarabel_reach_the_same_joint_optimum() {
    let clarabel_only = JointSolvers {
        banded: BandedSettings {
            max_iterations: 0,
            ..BandedSettings::default()
        },
        ..JointSolvers::default()
    };
    let mut compared = 0;
    for (name, m) in missions() {
        let planning = Planning::nominal(&m);
        for &scheme in Scheme::all() {
            for (seed, rho) in [(84, 0.05), (85, 0.5), (86, 4.0)] {
                let d = tight_random_design(&m, scheme, seed);
                let step = |s: &JointSolvers| {
                    joint_step(&planning, scheme, &d, &ActiveSet::Transmitting, rho, s)
                };
                let (banded, clarabel) = (step(&JointSolvers::default()), step(&clarabel_only));
                assert_ne!(clarabel.status, StepStatus::Banded);
                // Full accuracy, or reduced (its residuals 100 times the tolerance).
                let share = match banded.status {
                    StepStatus::Banded => 1e-7,
                    StepStatus::BandedAlmostSolved => 1e-5,
                    _ => continue,
                };
                if clarabel.candidate.is_none() {
                    continue;
                }
                compared += 1;
                let (pb, pc) = (banded.predicted_gain_bps_hz, clarabel.predicted_gain_bps_hz);
                assert!(
                    (pb - pc).abs() <= share * pc.abs().max(1e-3),
                    "{name} {scheme} rho {rho}: predicted gain {pb} (banded) vs {pc} (Clarabel)"
                );
                // The optimum need not be unique (slots outside the objective, flat model
                // directions): both candidates are feasible, with the same model value.
                let b = banded.candidate.unwrap();
                let a = audit(&m, scheme, &b);
                assert!(
                    a.passes(AUDIT_TOLERANCE),
                    "{name} {scheme} rho {rho}: {:?}",
                    a.worst()
                );
            }
        }
    }
    assert!(compared >= 40, "compared only {compared} of 45");
}

#[test]
fn polish_never_lowers_the_asr_and_escapes_the_eh_freeze() {
    // The baseline is a fixed point of Algorithm 1 (docs/planner.md); the joint loop must move
    // it, every accepted step must gain and pass the audit, rejected ones keep the iterate.
    let m = mission(&["time.slots=40"]);
    let link = m.link_model();
    for &scheme in Scheme::all() {
        let start = initial_design(&Planning::nominal(&m), scheme, InitialPsr::EhTight);
        let a0 = start.asr(&link, scheme);
        let mut history = Vec::new();
        let (end, _) = polish(
            &Planning::nominal(&m),
            scheme,
            start,
            &ActiveSet::Transmitting,
            &polish_settings(),
            Some((&mut history, 1, "start: baseline")),
        );
        assert!(audit(&m, scheme, &end).passes(AUDIT_TOLERANCE), "{scheme}");
        let a1 = end.asr(&link, scheme);
        assert!(a1 > a0 + 1e-3, "{scheme}: {a0} -> {a1}");
        let mut last = a0;
        for e in &history {
            assert_eq!(e.block, Block::Joint);
            if e.accepted {
                assert!(e.asr_bps_hz > last, "{scheme}: accepted without gain");
            } else {
                assert_eq!(e.asr_bps_hz, last, "{scheme}: rejected step moved");
                assert!(!e.note.is_empty());
            }
            last = e.asr_bps_hz;
        }
        assert_eq!(last, a1);
    }
}

/// A step restricted to a window of slots (the mode search's trials) moves those slots only,
/// and its candidate still passes the audit: the slots outside are constants of its program
/// (their moves to and from the window, the budgets' remainders).
#[test]
fn a_windowed_joint_step_moves_only_its_slots_and_stays_feasible() {
    for (name, m) in missions() {
        let planning = Planning::nominal(&m);
        for &scheme in Scheme::all() {
            let d = tight_random_design(&m, scheme, 87);
            let window = 10..25;
            let step = joint_step_in(
                &planning,
                scheme,
                &d,
                &ActiveSet::Transmitting,
                4.0,
                &JointSolvers::default(),
                window.clone(),
            );
            let cand = step
                .candidate
                .unwrap_or_else(|| panic!("{name} {scheme}: not solved ({})", step.status));
            let a = audit(&m, scheme, &cand);
            assert!(
                a.passes(AUDIT_TOLERANCE),
                "{name} {scheme}: {:?}",
                a.worst()
            );
            let mut moved = false;
            for n in 0..d.slots() {
                let same = cand.q_s()[n] == d.q_s()[n]
                    && cand.q_j()[n] == d.q_j()[n]
                    && cand.p_s_mw()[n] == d.p_s_mw()[n]
                    && cand.p_j_mw()[n] == d.p_j_mw()[n];
                if !window.contains(&n) {
                    assert!(same, "{name} {scheme}: slot {n} outside the window moved");
                } else {
                    moved |= !same;
                }
            }
            assert!(moved, "{name} {scheme}: nothing in the window moved");
        }
    }
}

/// Both solvers of the joint step allowed one iteration: every solve fails.
fn capped_solvers() -> JointSolvers {
    JointSolvers {
        banded: BandedSettings {
            max_iterations: 1,
            ..BandedSettings::default()
        },
        conic: ConicSettings {
            max_iter: 1,
            ..ConicSettings::default()
        },
    }
}

#[test]
fn a_failed_joint_solve_is_reported_not_used() {
    let m = mission(&["time.slots=30"]);
    let d = tight_random_design(&m, Scheme::Gjt, 91);
    let capped = capped_solvers();
    let step = joint_step(
        &Planning::nominal(&m),
        Scheme::Gjt,
        &d,
        &ActiveSet::Transmitting,
        1.0,
        &capped,
    );
    assert!(step.candidate.is_none());
    assert_eq!(step.status, StepStatus::Conic(ConicStatus::MaxIterations));
}

#[test]
fn a_joint_loop_whose_solver_always_fails_reports_it_and_keeps_its_start() {
    let m = mission(&["time.slots=30"]);
    let start = tight_random_design(&m, Scheme::Fuj, 92);
    let settings = PolishSettings {
        solvers: capped_solvers(),
        ..polish_settings()
    };
    let mut history = Vec::new();
    let (end, status) = polish(
        &Planning::nominal(&m),
        Scheme::Fuj,
        start.clone(),
        &ActiveSet::Transmitting,
        &settings,
        Some((&mut history, 1, "start: random")),
    );
    assert_eq!(status, PlanStatus::SolverFailure);
    assert_eq!(end, start);
    assert!(!history.is_empty());
    for e in &history {
        assert!(!e.accepted);
        assert_eq!(
            e.solver_status,
            StepStatus::Conic(ConicStatus::MaxIterations)
        );
        assert!(e.note.contains("no solution"), "{}", e.note);
    }
}

#[test]
fn mode_switches_keep_budgets_and_eh() {
    // The moves of a pattern: each boundary, both ways, sizes 1, 2, ... up to N/10.
    let pattern = [
        false, false, true, true, true, true, false, false, false, false,
    ];
    let mv = moves(&pattern);
    // Boundaries at 2 and 6, one size (N/10 = 1), two directions.
    assert_eq!(mv.len(), 4);
    assert_eq!(mv[0].moved, vec![2]);
    assert!(!mv[0].to_transmitting && mv[0].from == 1);
    assert_eq!(mv[1].moved, vec![1]);
    assert!(mv[1].to_transmitting && mv[1].from == 2);
    // On random designs every switch that succeeds passes the audit.
    let mut switched = 0;
    for (name, m) in missions() {
        for &scheme in Scheme::all() {
            let d = tight_random_design(&m, scheme, 93);
            let mut r = rng(94, scheme as u64);
            for _ in 0..5 {
                let n = d.slots();
                let k = r.random_range(1..6usize);
                let at = r.random_range(0..n - k);
                let moved: Vec<usize> = (at..at + k).collect();
                let from = if at > 0 { at - 1 } else { at + k };
                if let Some(s) = switch_slots(&Planning::nominal(&m), scheme, &d, &moved, from) {
                    let a = audit(&m, scheme, &s);
                    assert!(a.passes(1e-9), "{name} {scheme}: {:?}", a.worst());
                    switched += 1;
                }
            }
        }
    }
    assert!(switched >= 50, "{switched}");
}
