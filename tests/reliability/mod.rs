//! Reliable plans (docs/outage.md): fixed-rate wiretap codes flown by the simulator, and
//! outage-constrained plans whose predicted outages the Monte Carlo confirms.
//!
//! Everything here goes through the binary, as a user would: `plan-and-fly` with targets,
//! then the plan file's `reliability` (the predictions) against the summary (the measured
//! shares over 4000 runs).

mod baseline;
mod ceilings;
mod feedback;
mod floor;
mod nominal;

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The paper mission and four variants: eve estimate moved, larger R_E, alpha = 3, longer
/// mission.
pub const MISSIONS: [(&str, &[&str]); 5] = [
    ("paper", &[]),
    ("eve_moved", &["geometry.eve_estimate=[0.8, 0.0]"]),
    ("radius05", &["geometry.eve_radius=0.5"]),
    ("alpha3", &["link.path_loss_exponent=3.0"]),
    ("longer", &["time.duration_s=2.5", "time.slots=125"]),
];

/// The targets of the issue: connection 5%, secrecy 5%, EH 25%.
pub const TARGETS: [&str; 3] = [
    "planner.connection_outage_max=0.05",
    "planner.secrecy_outage_max=0.05",
    "planner.eh_outage_max=0.25",
];

/// Monte Carlo runs of the checks.
pub const RUNS: &str = "4000";

pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("uavsim-rel-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `uavsim plan-and-fly` with `sets` (and more arguments) into `dir`.
pub fn plan_and_fly(dir: &Path, sets: &[&str], more: &[&str]) -> Output {
    plan_and_fly_on(dir, sets, more, None)
}

/// [`plan_and_fly`] on `threads` rayon threads (`None`: the machine's).
pub fn plan_and_fly_on(dir: &Path, sets: &[&str], more: &[&str], threads: Option<&str>) -> Output {
    plan_and_fly_mission(dir, None, sets, more, threads)
}

/// [`plan_and_fly_on`] of the mission file `mission` (`None`: the embedded paper mission).
pub fn plan_and_fly_mission(
    dir: &Path,
    mission: Option<&Path>,
    sets: &[&str],
    more: &[&str],
    threads: Option<&str>,
) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_uavsim"));
    if let Some(t) = threads {
        cmd.env("RAYON_NUM_THREADS", t);
    }
    cmd.arg("plan-and-fly");
    cmd.args(mission);
    for s in sets {
        cmd.args(["--set", s]);
    }
    cmd.args(more)
        .args(["--record-runs", "0", "--out"])
        .arg(dir);
    cmd.output().expect("run uavsim")
}

pub fn read_json(path: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(path).unwrap_or_else(|e| panic!("{path:?}: {e}")))
        .unwrap()
}

/// A measured share's mean and standard error (per-run shares: their mean and sd / sqrt(runs)).
fn measured(summary_scheme: &Value, key: &str, runs: f64) -> (f64, f64) {
    let d = &summary_scheme["distributions"][key];
    let mean = d["mean"].as_f64().unwrap_or(0.0);
    let se = d["std"].as_f64().unwrap_or(0.0) / runs.sqrt();
    (mean, se)
}

#[test]
fn targets_are_met_and_predictions_agree_on_five_missions() {
    let checked: usize = MISSIONS
        .iter()
        .map(|(name, variant)| check_fixed_rate_targets(name, None, variant))
        .sum();
    assert_eq!(checked, 15);
}

/// The mission file of the non-linear harvester, in the repository.
pub fn nonlinear_eh_mission() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("missions/nonlinear-eh.toml")
}

/// The logistic harvester (missions/nonlinear-eh.toml) with fixed rates: the same checks as
/// on the five missions.
#[test]
fn targets_are_met_and_predictions_agree_with_a_logistic_harvester() {
    let file = nonlinear_eh_mission();
    assert_eq!(
        check_fixed_rate_targets("nonlinear-eh", Some(&file), &[]),
        3
    );
}

/// The mission file of two eavesdroppers, in the repository.
pub fn two_eves_mission() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("missions/two-eves.toml")
}

/// Two eavesdroppers (missions/two-eves.toml) with fixed rates: the same checks as on the
/// five missions (a slot leaks when either eavesdropper decodes; the predictions multiply
/// their no-leak probabilities).
#[test]
fn targets_are_met_and_predictions_agree_with_two_eavesdroppers() {
    let file = two_eves_mission();
    assert_eq!(check_fixed_rate_targets("two-eves", Some(&file), &[]), 3);
}

/// `plan-and-fly` of the mission (`file`, else the paper's) with the variant `variant` and the
/// issue's [`TARGETS`], 4000 runs: every prediction within max(1 point, 3 SE) of its
/// measurement and every target met at the measurement's 95 % upper bound; an unreachable
/// target is retried at the smallest value the refusal names. Returns the schemes checked.
fn check_fixed_rate_targets(name: &str, file: Option<&Path>, variant: &[&str]) -> usize {
    let runs: f64 = RUNS.parse().unwrap();
    let dir = scratch(name);
    let mut sets: Vec<&str> = variant.to_vec();
    sets.extend(TARGETS);
    let fly = |sets: &[&str]| plan_and_fly_mission(&dir, file, sets, &["--runs", RUNS], None);
    let mut out = fly(&sets);
    let mut retried = Vec::new();
    // An unreachable target is refused (exit 2) naming the key, the target and the smallest
    // value this planner reaches (per scheme); that value, set as the target, is then met.
    while out.status.code() == Some(2) && retried.len() < 3 {
        let err = String::from_utf8_lossy(&out.stderr).to_string();
        let (key, smallest) = refusal(&err).unwrap_or_else(|| panic!("{name}: {err}"));
        sets.retain(|s| !s.starts_with(key.as_str()));
        retried.push(format!("{key}={smallest}"));
        let mut again = sets.clone();
        again.extend(retried.iter().map(String::as_str));
        out = fly(&again);
    }
    let why = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{name} (retried {retried:?}): {why}");
    let stem = uavsim::mission::Mission::load(file, &[])
        .expect("the mission loads")
        .name;
    let plan = read_json(&dir.join(format!("{stem}.plan.json")));
    let summary = read_json(&dir.join(format!("{stem}.summary.json")));
    let mut checked = 0;
    for (p, s) in plan["schemes"]
        .as_array()
        .unwrap()
        .iter()
        .zip(summary["schemes"].as_array().unwrap())
    {
        check_fixed_rate_scheme(name, p, s, runs);
        checked += 1;
    }
    let _ = std::fs::remove_dir_all(&dir);
    checked
}

/// One scheme's predictions (plan file `p`) against its measurements (summary `s`).
fn check_fixed_rate_scheme(name: &str, p: &Value, s: &Value, runs: f64) {
    let scheme = p["scheme"].as_str().unwrap();
    let rel = &p["reliability"];
    assert!(rel.is_object(), "{name} {scheme}: no reliability object");
    for (target_key, predicted_key, measured_key) in [
        (
            "connection_outage_max",
            "connection_outage",
            "connection_outage_probability",
        ),
        (
            "secrecy_outage_max",
            "secrecy_outage",
            "secrecy_outage_probability",
        ),
        ("eh_outage_max", "eh_outage", "eh_outage_probability"),
    ] {
        let (m, se) = measured(s, measured_key, runs);
        let predicted = rel[predicted_key].as_f64().unwrap();
        // Predicted = measured, within 1 point or 3 standard errors.
        let tol = (0.01f64).max(3.0 * se);
        assert!(
            (predicted - m).abs() <= tol,
            "{name} {scheme} {predicted_key}: predicted {predicted:.4}, measured {m:.4} +- {se:.4}"
        );
        // The target holds at the 95% upper bound of the measured share (the secrecy target
        // binds the worst eavesdropper, which bounds the uniform one).
        let target = rel["targets"][target_key].as_f64().unwrap();
        let upper = m + 1.96 * se;
        assert!(
            upper <= target,
            "{name} {scheme} {measured_key}: 95% upper bound {upper:.4} above the target {target}"
        );
        if measured_key == "secrecy_outage_probability" {
            let worst = rel["secrecy_outage_worst"].as_f64().unwrap();
            assert!(
                worst <= target + 1e-12 && worst + 1e-12 >= predicted,
                "{name} {scheme}: worst {worst} uniform {predicted}"
            );
        }
    }
    println!("{name} {scheme}: predictions confirmed");
}

/// The key and the smallest target of a refusal: "... planner.eh_outage_max = 0.25: ... the
/// smallest target this planner reaches is X ...".
fn refusal(stderr: &str) -> Option<(String, f64)> {
    // The refusal is the error line (warnings about other schemes may come before it).
    let err = stderr.lines().find(|l| l.starts_with("error:"))?;
    let key = err
        .split_whitespace()
        .find(|w| w.starts_with("planner.") && w.ends_with("_outage_max"))?
        .to_string();
    let at = err.find("reaches is ")? + "reaches is ".len();
    let value = err[at..]
        .split(|c: char| !(c.is_ascii_digit() || c == '.'))
        .next()?
        .parse()
        .ok()?;
    Some((key, value))
}
