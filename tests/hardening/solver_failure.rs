//! A solver failure end to end: Algorithm 1 with Clarabel capped at 2 iterations fails in a
//! trajectory block (tests/planner/algorithm.rs checks the loop itself). The plan built from it
//! is marked `solver-failure` in the plan file, with the failed block in its history, reads
//! back, and `uavsim fly` flies it (the design is the last good iterate, its audit passes) but
//! warns on stderr.

use uavsim::mission::Method;
use uavsim::mission::{Mission, Override};
use uavsim::plan::paper::{initial_design, run, Algorithm1Options, InitialPsr};
use uavsim::plan::Planning;
use uavsim::plan_file::{ConicStatus, StepStatus};
use uavsim::plan_file::{PlanFile, PlanStatus, SchemePlan, FLY_AUDIT_TOLERANCE};
use uavsim::solve::conic::ConicSettings;
use uavsim::Scheme;

#[test]
fn a_solver_failure_is_marked_in_the_plan_file_and_flagged_by_fly() {
    let m = Mission::load(None, &[Override::parse("time.slots=30").unwrap()]).unwrap();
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
    let plan = SchemePlan::from_design(&m, &m.link_model(), Scheme::Fuj, Method::Paper, design, r);
    let dir = std::env::temp_dir().join(format!("uavsim-solver-failure-{}", std::process::id()));
    let path = dir.join("failed.plan.json");
    uavsim::output::write_json(&path, &PlanFile::new(m, vec![plan])).unwrap();

    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("\"status\": \"solver-failure\""));
    let back = PlanFile::read(&path).unwrap();
    let s = &back.schemes[0];
    assert_eq!(s.status, PlanStatus::SolverFailure);
    let last = s.history.last().unwrap();
    assert_eq!(
        last.solver_status,
        StepStatus::Conic(ConicStatus::MaxIterations)
    );
    assert!(!last.accepted);
    back.check_feasible("plan", FLY_AUDIT_TOLERANCE).unwrap();

    let out = std::process::Command::new(env!("CARGO_BIN_EXE_uavsim"))
        .arg("fly")
        .arg(&path)
        .args(["--runs", "20"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("warning: FUJ: a solver failed; the plan holds the last good iterate"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
