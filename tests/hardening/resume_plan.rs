//! Which plan files `plan-and-fly --resume` reuses (`uavsim::plan_and_fly::reusable_plan`): only
//! one planned for the same mission and method, whole, with FUJ, GJT and WoJ, and feasible;
//! every refusal says why, naming the file.

use std::path::Path;
use uavsim::mission::Method;
use uavsim::mission::{Mission, Override};
use uavsim::plan::plan_schemes;
use uavsim::plan_and_fly::reusable_plan;
use uavsim::plan_file::PlanFile;
use uavsim::Scheme;

fn mission(sets: &[&str]) -> Mission {
    let mut all = vec!["planner.method=\"baseline\"", "time.slots=20"];
    all.extend_from_slice(sets);
    let overrides: Vec<Override> = all.iter().map(|s| Override::parse(s).unwrap()).collect();
    Mission::load(None, &overrides).unwrap()
}

fn write(path: &Path, value: &impl serde::Serialize) {
    std::fs::write(path, serde_json::to_string_pretty(value).unwrap()).unwrap();
}

fn refusal(path: &Path, m: &Mission) -> String {
    let why = reusable_plan(path, m).expect_err("the plan must not be reused");
    assert!(why.contains(&path.display().to_string()), "{why}");
    why
}

#[test]
fn resume_reuses_only_a_whole_feasible_plan_of_the_same_mission_and_method() {
    let dir = std::env::temp_dir().join(format!("uavsim-resume-plan-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let m = mission(&[]);
    let plans = plan_schemes(&m, Scheme::all(), Method::Baseline).unwrap();
    let file = PlanFile::new(m.clone(), plans);
    let good = dir.join("good.plan.json");
    uavsim::output::write_json(&good, &file).unwrap();
    let reused = reusable_plan(&good, &m).unwrap();
    assert_eq!(reused, file);

    // None there.
    let why = refusal(&dir.join("missing.plan.json"), &m);
    assert!(why.contains("no plan file"), "{why}");

    // Another mission: an override changed (the first differing key is named).
    let why = refusal(&good, &mission(&["geometry.safety_distance=0.25"]));
    assert!(
        why.contains("another mission: geometry.safety_distance is 0.15 there, 0.25 here"),
        "{why}"
    );
    // Another method asked for by the mission.
    let why = refusal(&good, &mission(&["planner.method=\"paper\""]));
    assert!(why.contains("planner.method"), "{why}");

    // A scheme planned with another method than its mission's.
    let mut v = serde_json::to_value(&file).unwrap();
    v["schemes"][1]["method"] = "paper".into();
    let p = dir.join("method.plan.json");
    write(&p, &v);
    let why = refusal(&p, &m);
    assert!(
        why.contains("GJT was planned with the paper method, the mission asks for baseline"),
        "{why}"
    );

    // Not the three schemes of plan-and-fly.
    let only_fuj = PlanFile::new(m.clone(), vec![file.schemes[0].clone()]);
    let p = dir.join("fuj.plan.json");
    write(&p, &only_fuj);
    let why = refusal(&p, &m);
    assert!(why.contains("holds the schemes [FUJ]"), "{why}");

    // Truncated, and of another format version: the reader's own errors.
    let text = std::fs::read_to_string(&good).unwrap();
    let p = dir.join("truncated.plan.json");
    std::fs::write(&p, &text[..text.len() / 3]).unwrap();
    let why = refusal(&p, &m);
    assert!(why.contains("not valid JSON"), "{why}");
    let mut v = serde_json::to_value(&file).unwrap();
    v["format_version"] = 2.into();
    let p = dir.join("version.plan.json");
    write(&p, &v);
    let why = refusal(&p, &m);
    assert!(why.contains("format_version = 2"), "{why}");

    // A design that breaks C2 although its stored audit says it is fine.
    let mut v = serde_json::to_value(&file).unwrap();
    v["schemes"][2]["p_s_mw"][5] = 5.0.into();
    let p = dir.join("infeasible.plan.json");
    write(&p, &v);
    let why = refusal(&p, &m);
    assert!(
        why.contains("schemes[2] (WoJ)") && why.contains("C2"),
        "{why}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
