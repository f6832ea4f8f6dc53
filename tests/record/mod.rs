//! Recorders: MCAP and Rerun files of the paper mission, checked by the readers users rely on
//! (tools/check_recordings: Foxglove's `mcap` library against the official Foxglove schemas,
//! rerun-sdk 0.36.3), deterministic and atomic.
//!
//! The checker is required: when it cannot run (no python3, no network for its first
//! install) these tests fail, they do not skip. The tests that open the recordings in the real
//! viewers (`viewers`) are `#[ignore]`d (listed as ignored by `cargo test`); `.ci/run` runs
//! them with `--ignored`.

pub mod fixture;
pub mod viewers;

use std::path::{Path, PathBuf};
use std::process::Command;
use uavsim::error::Result;
use uavsim::plan_file::PlanFile;
use uavsim::record::{
    write_recordings, write_recordings_with, Format, MissionRecord, RecordEnd, SchemeRecord, Sink,
};
use uavsim::sim::flight::FlownRun;

pub const REPO: &str = env!("CARGO_MANIFEST_DIR");

pub fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("record")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The inputs of a recording, written beside it for the checker.
struct Inputs {
    plan: PlanFile,
    runs: Vec<FlownRun>,
    plan_path: PathBuf,
    runs_path: PathBuf,
}

fn paper_inputs(dir: &Path, runs_per_scheme: usize) -> Inputs {
    let mission = fixture::paper_mission(&[]);
    let plan = fixture::baseline_plan(&mission);
    let runs = fixture::mean_channel_runs(&plan, runs_per_scheme);
    let plan_path = dir.join("plan.json");
    let runs_path = dir.join("runs.json");
    std::fs::write(&plan_path, serde_json::to_string_pretty(&plan).unwrap()).unwrap();
    std::fs::write(&runs_path, serde_json::to_string(&runs).unwrap()).unwrap();
    Inputs {
        plan,
        runs,
        plan_path,
        runs_path,
    }
}

pub fn recording(dir: &Path, ext: &str) -> PathBuf {
    dir.join(format!("paper.{ext}"))
}

/// Run tools/check_recordings/run.sh; returns (success, stdout + stderr).
pub fn run_checker(args: &[&std::ffi::OsStr]) -> (bool, String) {
    let script = Path::new(REPO).join("tools/check_recordings/run.sh");
    let out = Command::new("bash")
        .arg(&script)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", script.display()));
    let text =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    (out.status.success(), text)
}

pub fn checker_args(dir: &Path, plan: &Path, runs: &Path) -> Vec<std::ffi::OsString> {
    let mut args: Vec<std::ffi::OsString> = vec![
        "--plan".into(),
        plan.into(),
        "--runs".into(),
        runs.into(),
        "--mcap".into(),
        recording(dir, "mcap").into(),
        "--layout".into(),
        Path::new(REPO).join("tools/foxglove-layout.json").into(),
    ];
    if cfg!(feature = "rerun") {
        args.push("--rrd".into());
        args.push(recording(dir, "rrd").into());
    }
    args
}

fn check(dir: &Path, plan: &Path, runs: &Path) -> (bool, String) {
    check_with(checker_args(dir, plan, runs))
}

fn check_with(args: Vec<std::ffi::OsString>) -> (bool, String) {
    let refs: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_os_str()).collect();
    run_checker(&refs)
}

/// The content digest (`mcap` or `rrd`) the checker printed.
pub fn digest(output: &str, which: &str) -> String {
    let key = format!("{which} content digest: ");
    output
        .lines()
        .find_map(|l| l.strip_prefix(&key))
        .unwrap_or_else(|| panic!("no {which} digest in the checker output:\n{output}"))
        .trim()
        .to_string()
}

#[test]
fn recordings_pass_the_checker_and_repeat_exactly() {
    let a = scratch("repeat-a");
    let b = scratch("repeat-b");
    let inputs_a = paper_inputs(&a, 3);
    let inputs_b = paper_inputs(&b, 3);
    let formats = Format::all();
    let written = write_recordings(&a, "paper", &inputs_a.plan, &inputs_a.runs, &formats).unwrap();
    assert_eq!(written.len(), formats.len());
    write_recordings(&b, "paper", &inputs_b.plan, &inputs_b.runs, &formats).unwrap();

    let (ok_a, out_a) = check(&a, &inputs_a.plan_path, &inputs_a.runs_path);
    assert!(ok_a, "the checker rejected the recordings:\n{out_a}");
    assert!(out_a.contains(" 0 failed"), "{out_a}");
    let (ok_b, out_b) = check(&b, &inputs_b.plan_path, &inputs_b.runs_path);
    assert!(ok_b, "the checker rejected the second recordings:\n{out_b}");

    // Same inputs: byte-identical MCAP files, and the same decoded contents of both formats.
    let mcap_a = std::fs::read(recording(&a, "mcap")).unwrap();
    let mcap_b = std::fs::read(recording(&b, "mcap")).unwrap();
    assert!(mcap_a == mcap_b, "the MCAP files differ");
    assert_eq!(digest(&out_a, "mcap"), digest(&out_b, "mcap"));
    if cfg!(feature = "rerun") {
        assert_eq!(digest(&out_a, "rrd"), digest(&out_b, "rrd"));
    }
}

#[test]
fn the_checker_rejects_recordings_that_disagree_with_the_plan() {
    let dir = scratch("disagree");
    let inputs = paper_inputs(&dir, 1);
    write_recordings(&dir, "paper", &inputs.plan, &inputs.runs, &Format::all()).unwrap();

    // A plan that differs from the recorded one in a single P_S value.
    let mut other = inputs.plan.clone();
    other.schemes[1].design.p_s_mw_mut()[10] *= 1.0 + 1e-9;
    let other_plan = dir.join("other-plan.json");
    std::fs::write(&other_plan, serde_json::to_string(&other).unwrap()).unwrap();
    let (ok, out) = check(&dir, &other_plan, &inputs.runs_path);
    assert!(
        !ok,
        "the checker accepted a plan that was not recorded:\n{out}"
    );
    assert!(out.contains("p_s_mw"), "{out}");
    if cfg!(feature = "rerun") {
        assert!(
            out.contains("rrd /plots/powers/GJT/plan p_s_mw n=10"),
            "{out}"
        );
    }

    // Runs that differ from the recorded ones in one LoS state.
    let mut runs = inputs.runs.clone();
    let los = &mut runs[2].slots[5].los.source_eve;
    *los = !*los;
    let other_runs = dir.join("other-runs.json");
    std::fs::write(&other_runs, serde_json::to_string(&runs).unwrap()).unwrap();
    let (ok, out) = check(&dir, &inputs.plan_path, &other_runs);
    assert!(
        !ok,
        "the checker accepted runs that were not recorded:\n{out}"
    );
    assert!(out.contains("LoS source_eve"), "{out}");
}

/// A sink that fails at a given scheme, to interrupt a recording half-way.
struct FailAt(usize);

impl Sink for FailAt {
    fn begin(&mut self, _: &MissionRecord) -> Result<()> {
        Ok(())
    }
    fn scheme(&mut self, r: &SchemeRecord) -> Result<()> {
        if self.0 == 0 {
            uavsim::bail!("interrupted at {}", r.scheme());
        }
        self.0 -= 1;
        Ok(())
    }
    fn finish(self: Box<Self>, _: &RecordEnd) -> Result<()> {
        Ok(())
    }
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn an_error_leaves_no_file_under_a_final_name() {
    let dir = scratch("atomic");
    let inputs = paper_inputs(&dir, 2);
    let formats = Format::all();
    let out = dir.join("out");

    // Interrupted half-way: nothing appears, not even a temporary file.
    let err = write_recordings_with(
        &out,
        "paper",
        &inputs.plan,
        &inputs.runs,
        &formats,
        vec![Box::new(FailAt(1))],
    )
    .unwrap_err();
    assert!(format!("{err:#}").contains("interrupted at GJT"), "{err:#}");
    assert_eq!(files_in(&out), Vec::<String>::new());

    // A complete recording, then an interrupted one over it: the first stays whole.
    let written = write_recordings(&out, "paper", &inputs.plan, &inputs.runs, &formats).unwrap();
    let before: Vec<Vec<u8>> = written.iter().map(|p| std::fs::read(p).unwrap()).collect();
    let names = files_in(&out);
    assert_eq!(names.len(), formats.len());
    write_recordings_with(
        &out,
        "paper",
        &inputs.plan,
        &inputs.runs[..1],
        &formats,
        vec![Box::new(FailAt(2))],
    )
    .unwrap_err();
    assert_eq!(files_in(&out), names);
    for (p, b) in written.iter().zip(&before) {
        assert!(&std::fs::read(p).unwrap() == b, "{} changed", p.display());
    }

    // Runs that do not fit the plan are refused before any file is opened.
    let mut bad = inputs.runs.clone();
    bad[0].slots.truncate(10);
    let fresh = dir.join("fresh");
    let err = write_recordings(&fresh, "paper", &inputs.plan, &bad, &formats).unwrap_err();
    assert!(err.input().is_some(), "{err}");
    assert!(!fresh.exists() || files_in(&fresh).is_empty());
}

#[test]
fn the_record_command_writes_both_files_and_refuses_bad_runs() {
    let dir = scratch("command");
    let inputs = paper_inputs(&dir, 1);
    let out = dir.join("out");
    let status = Command::new(env!("CARGO_BIN_EXE_uavsim"))
        .arg("record")
        .arg(&inputs.plan_path)
        .arg("--runs")
        .arg(&inputs.runs_path)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(status.status.success(), "{status:?}");
    let stdout = String::from_utf8_lossy(&status.stdout);
    for f in Format::all() {
        let path = out.join(format!("paper.{}", f.extension()));
        assert!(path.is_file(), "{} missing", path.display());
        assert!(stdout.contains(&path.display().to_string()), "{stdout}");
    }
    // The MCAP of the command is the library's.
    let lib = dir.join("lib");
    write_recordings(&lib, "paper", &inputs.plan, &inputs.runs, &[Format::Mcap]).unwrap();
    assert!(
        std::fs::read(lib.join("paper.mcap")).unwrap()
            == std::fs::read(out.join("paper.mcap")).unwrap()
    );

    // A runs file whose runs do not fit the plan: bad input (exit 2), nothing written.
    let mut runs = inputs.runs.clone();
    runs[0].slots.pop();
    let bad = dir.join("bad-runs.json");
    std::fs::write(&bad, serde_json::to_string(&runs).unwrap()).unwrap();
    let out2 = dir.join("out2");
    let status = Command::new(env!("CARGO_BIN_EXE_uavsim"))
        .arg("record")
        .arg(&inputs.plan_path)
        .arg("--runs")
        .arg(&bad)
        .arg("--out")
        .arg(&out2)
        .output()
        .unwrap();
    assert_eq!(status.status.code(), Some(2), "{status:?}");
    let stderr = String::from_utf8_lossy(&status.stderr);
    assert!(stderr.contains("runs[0]"), "{stderr}");
    assert!(!out2.exists() || files_in(&out2).is_empty());
}

#[test]
fn plan_and_fly_records_its_monte_carlo_runs() {
    use uavsim::channel::Channel;
    use uavsim::sim::flight::Flight;
    use uavsim::sim::montecarlo::run_outcome;
    use uavsim::sim::montecarlo::MonteCarloOptions;

    let dir = scratch("plan-and-fly");
    let out = Command::new(env!("CARGO_BIN_EXE_uavsim"))
        .args(["plan-and-fly", "--set", "planner.method=\"baseline\""])
        .args(["--runs", "20", "--record-runs", "2", "--seed", "7", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{out:?}");
    let plan_path = dir.join("paper.plan.json");
    let plan = PlanFile::read(&plan_path).unwrap();
    for f in Format::all() {
        assert!(recording(&dir, f.extension()).is_file());
    }

    // The recorded runs are runs 0 and 1 of the Monte Carlo (seed 7, stochastic channel).
    let options = MonteCarloOptions {
        runs: 20,
        seed: 7,
        mode: uavsim::channel::ChannelMode::Stochastic,
        rates: uavsim::link::RateModel::Fixed,
    };
    let runs = uavsim::record::sampled_runs(&plan, &options, 2);
    assert_eq!(runs.len(), 6);
    let channel = Channel::new(&plan.mission, options.mode);
    for r in &runs {
        let s = plan.schemes.iter().find(|s| s.scheme == r.scheme).unwrap();
        let o = run_outcome(
            &Flight::of_plan(&plan.mission, s, options.rates, channel),
            7,
            r.run,
        );
        assert_eq!((o.eve_x, o.eve_y), (r.eve_position.x, r.eve_position.y));
        let asr = r.slots.iter().map(|s| s.secrecy_bps_hz).sum::<f64>() / r.slots.len() as f64;
        approx::assert_relative_eq!(asr, o.asr_bps_hz, max_relative = 1e-12);
    }
    let runs_path = dir.join("runs.json");
    std::fs::write(&runs_path, serde_json::to_string(&runs).unwrap()).unwrap();
    let mut args = checker_args(&dir, &plan_path, &runs_path);
    args.extend(["--seed".into(), "7".into()]);
    let (ok, text) = check_with(args);
    assert!(
        ok,
        "the checker rejected plan-and-fly's recordings:\n{text}"
    );

    // More recorded runs than flown ones: bad input.
    let out = Command::new(env!("CARGO_BIN_EXE_uavsim"))
        .args(["plan-and-fly", "--set", "planner.method=\"baseline\""])
        .args(["--runs", "2", "--record-runs", "3", "--out"])
        .arg(dir.join("bad"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    assert!(String::from_utf8_lossy(&out.stderr).contains("--record-runs"));
    // Refused before any work: no plan, summary or recording.
    assert!(!dir.join("bad").exists());
}

/// Two eavesdroppers (missions/two-eves.toml): the recordings of `plan-and-fly` draw every
/// disc and every run's every true eavesdropper, each slot's links go to the strongest of
/// them, and both files pass the same readers (Foxglove's `mcap` library and the official
/// schemas, rerun-sdk) against the plan and the flown runs.
#[test]
fn recordings_of_two_eavesdroppers_draw_every_disc_and_eavesdropper() {
    let dir = scratch("two-eves");
    let mission = Path::new(REPO).join("missions/two-eves.toml");
    let out = Command::new(env!("CARGO_BIN_EXE_uavsim"))
        .arg("plan-and-fly")
        .arg(&mission)
        .args(["--runs", "20", "--record-runs", "2", "--seed", "7", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{out:?}");
    let plan_path = dir.join("two-eves.plan.json");
    let plan = PlanFile::read(&plan_path).unwrap();
    let options = uavsim::sim::montecarlo::MonteCarloOptions {
        runs: 20,
        seed: 7,
        mode: uavsim::channel::ChannelMode::Stochastic,
        rates: uavsim::link::RateModel::Fixed,
    };
    let runs = uavsim::record::sampled_runs(&plan, &options, 2);
    assert_eq!(runs.len(), 6);
    // Both eavesdroppers of every run, and the second is the strongest in some slots.
    assert!(runs.iter().all(|r| r.other_eve_positions.len() == 1));
    assert!(runs
        .iter()
        .any(|r| r.slots.iter().any(|s| s.eve_index == 1)));
    let runs_path = dir.join("runs.json");
    std::fs::write(&runs_path, serde_json::to_string(&runs).unwrap()).unwrap();
    let name = |ext: &str| dir.join(format!("two-eves.{ext}"));
    let mut args: Vec<std::ffi::OsString> = vec![
        "--plan".into(),
        plan_path.clone().into(),
        "--runs".into(),
        runs_path.into(),
        "--mcap".into(),
        name("mcap").into(),
        "--layout".into(),
        Path::new(REPO).join("tools/foxglove-layout.json").into(),
        "--seed".into(),
        "7".into(),
    ];
    if cfg!(feature = "rerun") {
        args.push("--rrd".into());
        args.push(name("rrd").into());
    }
    let (ok, text) = check_with(args.clone());
    assert!(
        ok,
        "the checker rejected the two-eavesdropper recordings:\n{text}"
    );
    assert!(text.contains(" 0 failed"), "{text}");
    // The same recordings against a plan whose second disc lies elsewhere: rejected, in both
    // files, naming the disc.
    let mut moved: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&plan_path).unwrap()).unwrap();
    moved["mission"]["eavesdropper"][1]["estimate"] = serde_json::json!([-1.0, 1.0]);
    let moved_path = dir.join("moved.plan.json");
    std::fs::write(&moved_path, serde_json::to_string(&moved).unwrap()).unwrap();
    let moved_args = |file: &str, recording: PathBuf| -> Vec<std::ffi::OsString> {
        vec![
            "--plan".into(),
            moved_path.clone().into(),
            file.into(),
            recording.into(),
            "--seed".into(),
            "7".into(),
        ]
    };
    let (ok, text) = check_with(moved_args("--mcap", name("mcap")));
    assert!(!ok, "a moved disc passed the MCAP checks:\n{text}");
    assert!(text.contains("eve_estimate_disc_2 centred"), "{text}");
    if cfg!(feature = "rerun") {
        let (ok, text) = check_with(moved_args("--rrd", name("rrd")));
        assert!(!ok, "a moved disc passed the rrd checks:\n{text}");
        assert!(text.contains("rrd /world/eve_estimate/e2 radius"), "{text}");
    }
}

/// The layout file with `edit` applied, written to `dir`.
fn edited_layout(dir: &Path, name: &str, edit: impl FnOnce(&mut serde_json::Value)) -> PathBuf {
    let path = Path::new(REPO).join("tools/foxglove-layout.json");
    let mut layout: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    edit(&mut layout);
    let out = dir.join(name);
    std::fs::write(&out, serde_json::to_string_pretty(&layout).unwrap()).unwrap();
    out
}

#[test]
fn the_layout_check_fails_when_a_layout_topic_field_or_frame_is_not_in_the_file() {
    let dir = scratch("layout");
    let inputs = paper_inputs(&dir, 1);
    write_recordings(&dir, "paper", &inputs.plan, &inputs.runs, &[Format::Mcap]).unwrap();
    let mcap_check = |layout: &Path| {
        check_with(vec![
            "--plan".into(),
            inputs.plan_path.clone().into(),
            "--mcap".into(),
            recording(&dir, "mcap").into(),
            "--no-rerun-import".into(),
            "--layout".into(),
            layout.into(),
        ])
    };
    let shipped = Path::new(REPO).join("tools/foxglove-layout.json");
    let (ok, out) = mcap_check(&shipped);
    assert!(ok, "the shipped layout does not fit the recording:\n{out}");

    let field = edited_layout(&dir, "field.json", |l| {
        l["configById"]["Plot!rates"]["paths"][0]["value"] = "/FUJ/plan/slot.i_m_bps_hz".into();
    });
    let (ok, out) = mcap_check(&field);
    assert!(
        !ok && out.contains("/FUJ/plan/slot.i_m_bps_hz is a recorded field"),
        "{out}"
    );

    let topic = edited_layout(&dir, "topic.json", |l| {
        l["configById"]["3D!scenegjt"]["topics"]["/GJT/plan/markers"] =
            serde_json::json!({"visible": true});
    });
    let (ok, out) = mcap_check(&topic);
    assert!(
        !ok && out.contains("topic /GJT/plan/markers is recorded"),
        "{out}"
    );

    let frame = edited_layout(&dir, "frame.json", |l| {
        l["configById"]["3D!scenewoj"]["transforms"]["frame:FUJ/source"] =
            serde_json::json!({"visible": true});
    });
    let (ok, out) = mcap_check(&frame);
    assert!(
        !ok && out.contains("only its scheme's frames are visible"),
        "{out}"
    );
}
