//! Interrupting `uavsim plan-and-fly` with SIGINT and SIGKILL at moments spread over a run
//! (while planning, flying, recording; by polling for its files and by timers over a measured
//! run), then `--resume`:
//! - every file under a final name is whole at every moment (the plan file reads with
//!   `PlanFile::read` and passes the feasibility check, the summary parses, the MCAP has its
//!   summary section and footer and every message decodes, the .rrd has its stream footer);
//! - SIGINT exits 130 and leaves no temporary file; the temporaries of a SIGKILL are removed
//!   (and named) by the next run;
//! - the resumed run reuses a finished plan file (bytes unchanged) or plans when there is none,
//!   and its plan (up to wall-clock planning times), summary and MCAP equal an uninterrupted
//!   run's byte for byte. Rerun's row and chunk ids are time-based, so .rrd bytes differ
//!   between any two runs (docs/viewing.md): on the real path the resumed .rrd passes
//!   tools/check_recordings against its plan with the same content digest as the uninterrupted
//!   one; elsewhere it is checked for structure.

use crate::sweep::{read, s, send_signal, temporaries, uavsim_ok, BIN};
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};
use uavsim::plan_and_fly::Outputs;
use uavsim::plan_file::{PlanFile, FLY_AUDIT_TOLERANCE};

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("hardening")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The paper mission's output names in `dir`.
fn outputs(dir: &Path) -> Outputs {
    Outputs::new(dir, "paper")
}

fn names_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

/// An MCAP file that a reader can use: magic at both ends, the summary section with its
/// statistics, and every message (in every chunk) decodes, as many as the statistics say.
fn check_mcap(path: &Path) {
    let bytes = read(path);
    let summary = mcap::Summary::read(&bytes)
        .unwrap_or_else(|e| panic!("{}: no readable summary: {e}", path.display()))
        .unwrap_or_else(|| panic!("{}: no summary section", path.display()));
    let stats = summary.stats.expect("the MCAP summary has statistics");
    let mut messages = 0u64;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        m.unwrap_or_else(|e| panic!("{}: message {messages}: {e}", path.display()));
        messages += 1;
    }
    assert!(messages > 0, "{}: no messages", path.display());
    assert_eq!(messages, stats.message_count, "{}", path.display());
}

/// A .rrd file that ends cleanly: the RRF2 stream header, and the stream footer (one entry,
/// `RRF2FOOT`) pointing at the RRD footer that ends right before it.
fn check_rrd(path: &Path) {
    let b = read(path);
    let n = b.len();
    assert!(n > 12 + 32, "{}: {n} bytes", path.display());
    assert_eq!(&b[..4], b"RRF2", "{}: stream header", path.display());
    assert_eq!(&b[n - 12..n - 4], b"RRF2FOOT", "{}: footer", path.display());
    assert_eq!(u32::from_le_bytes(b[n - 4..].try_into().unwrap()), 1);
    let start = u64::from_le_bytes(b[n - 32..n - 24].try_into().unwrap());
    let len = u64::from_le_bytes(b[n - 24..n - 16].try_into().unwrap());
    assert_eq!(
        start + len,
        (n - 32) as u64,
        "{}: the RRD footer must end where the stream footer starts",
        path.display()
    );
}

/// Every file under a final name in a plan-and-fly output directory is whole, and they appear
/// in the order they are written (plan, summary, recordings). Returns the final files present.
fn check_final_files(out: &Outputs) -> Vec<String> {
    let mut present = Vec::new();
    if out.plan.exists() {
        let file = PlanFile::read(&out.plan)
            .unwrap_or_else(|e| panic!("a partial plan file under its final name: {e}"));
        file.check_feasible("plan", FLY_AUDIT_TOLERANCE).unwrap();
        assert_eq!(file.schemes.len(), 3);
        present.push("plan".to_string());
    }
    if out.summary.exists() {
        let bytes = read(&out.summary);
        let summary: uavsim::sim::montecarlo::Summary = serde_json::from_slice(&bytes)
            .unwrap_or_else(|e| panic!("a partial summary under its final name: {e}"));
        assert_eq!(summary.schemes.len(), 3);
        assert!(bytes.ends_with(b"}\n"));
        assert!(out.plan.exists(), "a summary without its plan file");
        present.push("summary".to_string());
    }
    for path in out.recordings() {
        if !path.exists() {
            continue;
        }
        match path.extension().and_then(|e| e.to_str()) {
            Some("mcap") => check_mcap(&path),
            Some("rrd") => check_rrd(&path),
            other => panic!("unexpected recording {other:?}"),
        }
        assert!(out.summary.exists(), "a recording without its summary");
        present.push(path.extension().unwrap().to_string_lossy().into_owned());
    }
    present
}

/// When to send the signal.
#[derive(Debug, Clone, Copy)]
enum Moment {
    /// As soon as the plan file is there (the Monte Carlo is running).
    PlanWritten,
    /// As soon as the summary is there (the recordings are next).
    SummaryWritten,
    /// As soon as the recordings' temporary files are there (recording).
    RecordingStarted,
    /// This long after the start.
    After(Duration),
}

/// What an interrupted run left.
struct Interrupted {
    /// What the run was doing when signalled, from the files there just before the signal.
    phase: &'static str,
    status: ExitStatus,
    /// Whether the signal reached a running process (not one that had finished already).
    interrupted: bool,
}

fn phase_of(out: &Outputs, names: &[String]) -> &'static str {
    let recording = names
        .iter()
        .any(|n| n.contains(".mcap") || n.contains(".rrd"));
    if recording {
        "recording"
    } else if out.summary.exists() {
        "summary written"
    } else if out.plan.exists() {
        "flying"
    } else {
        "planning"
    }
}

/// Start `plan-and-fly --out DIR ARGS`, send `signal` at `moment`, wait for the end.
fn interrupt(out: &Outputs, args: &[&str], moment: Moment, signal: i32) -> Interrupted {
    let mut child = Command::new(BIN)
        .arg("plan-and-fly")
        .arg("--out")
        .arg(&out.dir)
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let started = Instant::now();
    let mut phase = "after the end";
    let mut interrupted = false;
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        let hit = match moment {
            Moment::PlanWritten => out.plan.exists(),
            Moment::SummaryWritten => out.summary.exists(),
            Moment::RecordingStarted => temporaries(&out.dir).iter().any(|n| n.contains(".mcap")),
            Moment::After(d) => started.elapsed() >= d,
        };
        if hit {
            phase = phase_of(out, &names_in(&out.dir));
            send_signal(&child, signal);
            interrupted = true;
            break;
        }
        assert!(
            started.elapsed() < Duration::from_secs(600),
            "the moment {moment:?} never came"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    let status = child.wait().unwrap();
    // A signal that arrived as the process was exiting of itself is no interruption.
    let interrupted = interrupted && !status.success();
    if !interrupted {
        phase = "after the end";
    }
    Interrupted {
        phase,
        status,
        interrupted,
    }
}

/// `plan-and-fly --out DIR ARGS --resume`; returns its stderr and how long it took.
fn resume(out: &Outputs, args: &[&str]) -> (String, Duration) {
    let mut all = vec!["plan-and-fly", "--out", s(&out.dir), "--resume"];
    all.extend_from_slice(args);
    let started = Instant::now();
    let r = uavsim_ok(&all, &[]);
    (
        String::from_utf8_lossy(&r.stderr).into_owned(),
        started.elapsed(),
    )
}

/// The plan file without its wall-clock planning times, as JSON.
fn timeless_plan(path: &Path) -> String {
    serde_json::to_string(&PlanFile::read(path).unwrap().without_wall_clock()).unwrap()
}

/// After an interruption (its state checked), resume and compare with the clean run. Returns
/// a line for the report and how long the resumed run took.
fn check_interrupted_then_resume(
    label: &str,
    out: &Outputs,
    clean: &Outputs,
    args: &[&str],
    signal: i32,
    run: &Interrupted,
) -> (String, Duration) {
    let present = check_final_files(out);
    let left = temporaries(&out.dir);
    if run.interrupted {
        if signal == libc::SIGINT {
            assert_eq!(run.status.code(), Some(130), "{:?}", run.status);
            assert_eq!(left, Vec::<String>::new(), "SIGINT left temporaries");
        } else {
            assert_eq!(run.status.signal(), Some(signal), "{:?}", run.status);
        }
    } else {
        assert!(run.status.success(), "{:?}", run.status);
    }
    let plan_before = out.plan.exists().then(|| read(&out.plan));

    let (stderr, took) = resume(out, args);
    if let Some(before) = plan_before {
        assert!(stderr.contains("resume: reusing"), "{stderr}");
        assert!(
            read(&out.plan) == before,
            "a reused plan file is left as it is"
        );
    } else {
        assert!(
            stderr.contains("resume: planning: no plan file"),
            "{stderr}"
        );
    }
    for t in &left {
        assert!(
            stderr.contains(&format!("removed {}", out.dir.join(t).display())),
            "{t}: {stderr}"
        );
    }
    assert_eq!(temporaries(&out.dir), Vec::<String>::new());
    assert_eq!(check_final_files(out).len(), 2 + out.recordings().len());
    assert_eq!(timeless_plan(&out.plan), timeless_plan(&clean.plan));
    assert_eq!(read(&out.summary), read(&clean.summary), "summary bytes");
    for (a, b) in out.recordings().iter().zip(clean.recordings()) {
        if a.extension().is_some_and(|e| e == "mcap") {
            assert!(
                read(a) == read(&b),
                "{} differs from the clean run",
                a.display()
            );
        }
    }
    let signal = if signal == libc::SIGINT {
        "SIGINT"
    } else {
        "SIGKILL"
    };
    let ended = match (run.status.code(), run.status.signal()) {
        (Some(code), _) => format!("exit {code}"),
        (None, Some(s)) => format!("signal {s}"),
        _ => "?".to_string(),
    };
    let line = format!(
        "{label:<16} {signal:<8} hit {:<16} {ended:<10} final files {present:?}, temporaries {}",
        run.phase,
        left.len()
    );
    (line, took)
}

/// The real path: the paper mission with its own method (eh-aware), runs and recordings.
/// SIGINT while planning, SIGKILL while planning, then a resumed run killed (SIGKILL) as soon
/// as its plan file is there, then a resume that reuses that plan: the files of an
/// uninterrupted run.
#[test]
fn plan_and_fly_interrupted_while_planning_and_flying_resumes_to_the_same_files() {
    let dir = scratch("interrupt-paper");
    let clean = outputs(&dir.join("clean"));
    // The clean run, timing when its plan file appears.
    let started = Instant::now();
    let mut child = Command::new(BIN)
        .args(["plan-and-fly", "--out", s(&clean.dir)])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut planning = None;
    while child.try_wait().unwrap().is_none() {
        if planning.is_none() && clean.plan.exists() {
            planning = Some(started.elapsed());
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    assert!(child.wait().unwrap().success());
    let planning = planning.unwrap_or_else(|| started.elapsed());
    assert_eq!(
        check_final_files(&clean).len(),
        2 + clean.recordings().len()
    );

    let out = outputs(&dir.join("interrupted"));
    let mut report = Vec::new();
    let at = Moment::After(planning.mul_f64(0.3));
    let run = interrupt(&out, &[], at, libc::SIGINT);
    assert!(
        run.interrupted,
        "the run ended before 30% of the planning time"
    );
    assert_eq!(run.phase, "planning");
    assert_eq!(run.status.code(), Some(130));
    assert_eq!(
        names_in(&out.dir),
        Vec::<String>::new(),
        "SIGINT left files"
    );
    // The same moment with SIGKILL (and --resume, with nothing to resume).
    let run = interrupt(&out, &["--resume"], at, libc::SIGKILL);
    assert!(
        run.interrupted,
        "the run ended before 30% of the planning time"
    );
    assert_eq!(run.phase, "planning");
    assert_eq!(run.status.signal(), Some(libc::SIGKILL));
    assert_eq!(
        names_in(&out.dir),
        Vec::<String>::new(),
        "SIGKILL left files"
    );

    let run = interrupt(&out, &["--resume"], Moment::PlanWritten, libc::SIGKILL);
    assert!(run.interrupted, "the run ended before it was killed");
    let (line, _) =
        check_interrupted_then_resume("plan written", &out, &clean, &[], libc::SIGKILL, &run);
    report.push(line);
    if cfg!(feature = "rerun") {
        // The Rerun recording's contents, with the checker the record tests use.
        let rrd_digest = |o: &Outputs| {
            let rrd = o.dir.join("paper.rrd");
            let args: Vec<&std::ffi::OsStr> = vec![
                "--plan".as_ref(),
                o.plan.as_os_str(),
                "--rrd".as_ref(),
                rrd.as_os_str(),
            ];
            let (ok, text) = crate::record::run_checker(&args);
            assert!(ok, "the checker rejected {}:\n{text}", rrd.display());
            crate::record::digest(&text, "rrd")
        };
        assert_eq!(
            rrd_digest(&out),
            rrd_digest(&clean),
            "the .rrd contents differ"
        );
    }
    eprintln!(
        "plan-and-fly (paper mission, eh-aware): planning took {planning:?}; SIGINT and SIGKILL at {at:?} (planning), then:\n{}",
        report.join("\n")
    );
}

/// Both signals at six moments of a cheap run (the baseline method, so that flying and
/// recording take most of it): when the plan file appears (flying), when the summary appears,
/// when recording starts, and at 25%, 50% and 75% of the run's length, measured by the latest
/// uninterrupted (resumed) run so that the moments follow the machine's load.
#[test]
fn plan_and_fly_interrupted_at_any_moment_leaves_whole_files_and_resumes_to_the_same_files() {
    let dir = scratch("interrupt-moments");
    let args = [
        "--set",
        "planner.method=\"baseline\"",
        "--runs",
        "10000",
        "--record-runs",
        "20",
    ];
    let clean = outputs(&dir.join("clean"));
    let mut all = vec!["plan-and-fly", "--out", s(&clean.dir)];
    all.extend_from_slice(&args);
    let started = Instant::now();
    uavsim_ok(&all, &[]);
    let mut length = started.elapsed();
    assert_eq!(
        check_final_files(&clean).len(),
        2 + clean.recordings().len()
    );

    let moments: [(&str, Option<f64>); 6] = [
        ("plan written", None),
        ("summary written", None),
        ("recording", None),
        ("25% of the run", Some(0.25)),
        ("50% of the run", Some(0.50)),
        ("75% of the run", Some(0.75)),
    ];
    let mut report = Vec::new();
    let mut interrupted = 0;
    for signal in [libc::SIGINT, libc::SIGKILL] {
        for (i, (name, fraction)) in moments.iter().enumerate() {
            let moment = match (i, fraction) {
                (_, Some(f)) => Moment::After(length.mul_f64(*f)),
                (0, None) => Moment::PlanWritten,
                (1, None) => Moment::SummaryWritten,
                _ => Moment::RecordingStarted,
            };
            let out = outputs(&dir.join(format!("run-{signal}-{i}")));
            let run = interrupt(&out, &args, moment, signal);
            interrupted += usize::from(run.interrupted);
            let (line, took) =
                check_interrupted_then_resume(name, &out, &clean, &args, signal, &run);
            report.push(line);
            length = took;
        }
    }
    eprintln!(
        "plan-and-fly (baseline, 10000 runs, 20 recorded): {interrupted} of {} signals interrupted a running process:\n{}",
        2 * moments.len(),
        report.join("\n")
    );
    // The polled moments find the process running (flying and recording take the better part
    // of a second each); a timed one may come after the end when the load drops.
    assert!(
        interrupted >= 6,
        "{interrupted} interruptions:\n{}",
        report.join("\n")
    );
}

/// `--resume` with a plan file of another mission plans again and says why.
#[test]
fn resume_plans_again_for_another_mission_and_says_why() {
    let dir = scratch("interrupt-other");
    let out = outputs(&dir);
    let base = [
        "--set",
        "planner.method=\"baseline\"",
        "--runs",
        "50",
        "--record-runs",
        "1",
    ];
    let mut first = vec!["plan-and-fly", "--out", s(&dir)];
    first.extend_from_slice(&base);
    uavsim_ok(&first, &[]);
    let mut other = base.to_vec();
    other.extend(["--set", "geometry.eve_radius=0.4"]);
    let (stderr, _) = resume(&out, &other);
    assert!(
        stderr.contains(
            "was planned for another mission: geometry.eve_radius is 0.3 there, 0.4 here"
        ),
        "{stderr}"
    );
    let file = PlanFile::read(&out.plan).unwrap();
    assert_eq!(file.mission.geometry.eve_radius, Some(0.4));
    // The same mission again: reused.
    let (stderr, _) = resume(&out, &other);
    assert!(stderr.contains("resume: reusing"), "{stderr}");
}
