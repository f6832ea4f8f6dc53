//! tools/cluster/slurm-sweep.sh on a real one-node Slurm cluster (Debian's slurm, started and
//! stopped by tools/cluster/slurm-local.sh), each case ending in `--wait`'s report:
//! - three shards, submitted with `--export=NONE --cpus 2`: every task runs with 2 threads,
//!   and the merged results.csv, manifest.json and plot are byte-identical to an unsharded
//!   run's;
//! - a task requeued mid-run (`scontrol requeue`): it resumes from its journal, its log keeps
//!   both runs (appended), and the merge is byte-identical again;
//! - a task that fails (its part directory holds a journal of another sweep): Slurm cancels
//!   the merge job instead of leaving it pending, `--wait` reports the task and the merge and
//!   exits 1, and `--tasks 1` redoes that task alone and merges byte-identical;
//! - a bad sweep file: exit 2 before anything is submitted.
//!
//! Opt-in, because it needs root, installs Debian packages and writes /etc/slurm: set
//! `UAVSIM_SLURM_TEST=1` (CI does, in .ci/run). Otherwise it prints how to run it and passes.

use crate::sweep::{assert_same_file, s, scratch, small_sweep, uavsim_ok, write, BIN};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The variable that enables this test.
pub const ENABLE_VAR: &str = "UAVSIM_SLURM_TEST";

/// How long one sweep may take on the cluster before the test gives up.
const SWEEP_TIMEOUT: Duration = Duration::from_secs(240);

/// How long after a requeue the test lets the task start again (see its use).
const REQUEUE_SETTLE: Duration = Duration::from_secs(3);

/// The point delay of the requeued sweep: long enough to requeue its task mid-run.
const REQUEUE_POINT_DELAY_MS: &str = "2000";

fn tool(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tools/cluster")
        .join(name)
}

/// Say something on the terminal even without `--nocapture` (bypasses the test capture).
fn say(text: &str) {
    let _ = writeln!(std::io::stderr(), "{text}");
}

/// The cluster: started by `slurm-local.sh start`, stopped (jobs cancelled, every daemon it
/// started stopped) when dropped, also when an assertion fails.
struct Cluster;

impl Cluster {
    fn start() -> Cluster {
        let out = Command::new("bash")
            .arg(tool("slurm-local.sh"))
            .arg("start")
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "slurm-local.sh start: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        Cluster
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = Command::new("bash")
            .arg(tool("slurm-local.sh"))
            .arg("stop")
            .status();
    }
}

/// `slurm-sweep.sh ARGS` with UAVSIM set, waiting for it (it is always run with `--wait`).
fn sweep_script(args: &[&str], env: &[(&str, &str)]) -> Output {
    let child = script_command(args, env).spawn().unwrap();
    wait_with_timeout(child, args)
}

fn script_command(args: &[&str], env: &[(&str, &str)]) -> Command {
    let mut c = Command::new("bash");
    c.arg(tool("slurm-sweep.sh"))
        .args(args)
        .env("UAVSIM", BIN)
        .env("POLL_S", "1")
        .envs(env.iter().copied())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    c
}

/// Wait for the script, killing it (and only it) after [`SWEEP_TIMEOUT`].
fn wait_with_timeout(mut child: std::process::Child, args: &[&str]) -> Output {
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > SWEEP_TIMEOUT {
            let _ = child.kill();
            let out = child.wait_with_output().unwrap();
            panic!(
                "slurm-sweep.sh {args:?} did not finish in {SWEEP_TIMEOUT:?}: {}",
                String::from_utf8_lossy(&out.stdout)
            );
        }
        std::thread::sleep(Duration::from_millis(200));
    }
    child.wait_with_output().unwrap()
}

/// What `slurm-local.sh status` says: "NAME: running, pid P (started by this script)" or
/// "NAME: not running" per daemon.
fn local_status() -> String {
    let out = Command::new("bash")
        .arg(tool("slurm-local.sh"))
        .arg("status")
        .output()
        .unwrap();
    text(&out.stdout)
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The merged output equals an unsharded run of the same sweep, byte for byte.
fn assert_merge_is_the_unsharded_run(dir: &Path, sweep: &Path, out: &Path) {
    let whole = dir.join(format!(
        "{}-whole",
        out.file_name().unwrap().to_string_lossy()
    ));
    uavsim_ok(&["sweep", s(sweep), "--out", s(&whole)], &[]);
    for f in [
        "results.csv",
        "manifest.json",
        "asr-vs-eve-radius.svg",
        "asr-vs-eve-radius.png",
    ] {
        assert_same_file(&whole.join(f), &out.join("merged").join(f));
    }
}

fn scontrol(args: &[&str]) -> String {
    let out = Command::new("scontrol").args(args).output().unwrap();
    text(&out.stdout)
}

/// Poll `ready` every 100 ms for up to a minute.
fn wait_until(what: &str, mut ready: impl FnMut() -> bool) {
    let start = Instant::now();
    while !ready() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "timed out waiting for {what}"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
}

fn three_shards_with_export_none(dir: &Path) {
    let sweep = write(
        dir,
        "three.toml",
        &small_sweep("three", 11, "[0.1, 0.2, 0.3, 0.4, 0.5]"),
    );
    let out = dir.join("three");
    let r = sweep_script(
        &["--wait", "--cpus", "2", s(&sweep), "3", s(&out)],
        &[("SBATCH_ARGS", "--export=NONE")],
    );
    let report = text(&r.stdout);
    assert!(r.status.success(), "{report}\n{}", text(&r.stderr));
    for k in 0..3 {
        assert!(
            report.contains(&format!("task {k} (shard {k}/3): COMPLETED, exit 0")),
            "{report}"
        );
        let log = std::fs::read_to_string(out.join(format!("logs/shard-{k}.log"))).unwrap();
        assert!(
            log.contains("2 thread(s)"),
            "--cpus 2 gives 2 threads: {log}"
        );
    }
    assert!(report.contains("merge: COMPLETED, exit 0"), "{report}");
    assert_merge_is_the_unsharded_run(dir, &sweep, &out);
}

/// The array job id from the script's first line, "submitted array job ID (...".
fn array_id(first_line: &str) -> String {
    first_line
        .strip_prefix("submitted array job ")
        .and_then(|rest| rest.split_whitespace().next())
        .unwrap_or_else(|| panic!("no array job id in {first_line:?}"))
        .to_string()
}

fn lines_in(path: &Path) -> usize {
    std::fs::read_to_string(path).map_or(0, |t| t.lines().count())
}

fn a_requeued_task_resumes_from_its_journal(dir: &Path) {
    let sweep = write(
        dir,
        "requeue.toml",
        &small_sweep("requeue", 12, "[0.1, 0.2, 0.3, 0.4]"),
    );
    let out = dir.join("requeue");
    let args = ["--wait", s(&sweep), "2", s(&out)];
    let mut child = script_command(
        &args,
        &[("UAVSIM_SWEEP_POINT_DELAY_MS", REQUEUE_POINT_DELAY_MS)],
    )
    .spawn()
    .unwrap();
    let mut stdout = BufReader::new(child.stdout.take().unwrap());
    let mut first = String::new();
    stdout.read_line(&mut first).unwrap();
    let task = format!("{}_1", array_id(&first));
    // Requeue task 1 once its first point is journaled (the header and one line).
    let journal = out.join("parts/1/journal.jsonl");
    wait_until("task 1's first point", || lines_in(&journal) >= 2);
    scontrol(&["requeue", &task]);
    let requeued = Instant::now();
    // A requeued task is held (BeginTime, about two minutes): release it once it is pending,
    // and not within REQUEUE_SETTLE of the requeue: slurmd refuses to launch a job in the
    // second it was killed ("Job N already killed, do not launch batch job"), and the task
    // would fail.
    wait_until("the requeued task to be pending", || {
        scontrol(&["-o", "show", "job", &task]).contains("JobState=PENDING")
    });
    std::thread::sleep(REQUEUE_SETTLE.saturating_sub(requeued.elapsed()));
    scontrol(&["update", &format!("JobId={task}"), "StartTime=now"]);
    let mut rest = String::new();
    let reader = std::thread::spawn(move || {
        let _ = std::io::Read::read_to_string(&mut stdout, &mut rest);
        rest
    });
    let r = wait_with_timeout(child, &args);
    let report = first + &reader.join().unwrap();
    assert!(r.status.success(), "{report}\n{}", text(&r.stderr));
    assert!(
        report.contains("task 1 (shard 1/2): COMPLETED, exit 0"),
        "{report}"
    );
    let log = std::fs::read_to_string(out.join("logs/shard-1.log")).unwrap();
    assert_eq!(
        log.matches("== task 1 ").count(),
        2,
        "both runs in the log: {log}"
    );
    assert!(log.contains("restart 1"), "{log}");
    let summary = log
        .lines()
        .rfind(|l| l.starts_with("sweep requeue shard 1/2"))
        .unwrap_or_else(|| panic!("no summary line: {log}"));
    let from_journal: usize = summary
        .split(" evaluated, ")
        .nth(1)
        .and_then(|t| t.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{summary}"));
    assert!(from_journal >= 1, "the requeued run resumed: {summary}");
    assert_merge_is_the_unsharded_run(dir, &sweep, &out);
}

fn a_failed_task_cancels_the_merge_and_is_redone_alone(dir: &Path) {
    let values = "[0.1, 0.2, 0.3]";
    let sweep = write(dir, "fail.toml", &small_sweep("fail", 13, values));
    let other = write(dir, "other.toml", &small_sweep("fail", 14, values));
    let out = dir.join("fail");
    // Part 1 holds the journal of another sweep (another seed): task 1 refuses it (exit 2).
    let part = out.join("parts/1");
    uavsim_ok(
        &["sweep", s(&other), "--shard", "1/3", "--out", s(&part)],
        &[],
    );
    let r = sweep_script(&["--wait", s(&sweep), "3", s(&out)], &[]);
    let report = text(&r.stdout);
    assert_eq!(r.status.code(), Some(1), "{report}\n{}", text(&r.stderr));
    assert!(
        report.contains("task 1 (shard 1/3): FAILED, exit 2"),
        "{report}"
    );
    assert!(
        report.contains("task 0 (shard 0/3): COMPLETED, exit 0"),
        "{report}"
    );
    assert!(report.contains("merge: CANCELLED"), "{report}");
    let queue = Command::new("squeue").args(["-h"]).output().unwrap();
    assert_eq!(text(&queue.stdout), "", "no merge job left pending");

    std::fs::remove_dir_all(&part).unwrap();
    let r = sweep_script(&["--wait", "--tasks", "1", s(&sweep), "3", s(&out)], &[]);
    let report = text(&r.stdout);
    assert!(r.status.success(), "{report}\n{}", text(&r.stderr));
    assert!(
        !report.contains("task 0"),
        "only task 1 ran again: {report}"
    );
    assert_merge_is_the_unsharded_run(dir, &sweep, &out);
}

fn a_bad_sweep_file_submits_nothing(dir: &Path) {
    let bad = write(dir, "bad.toml", &small_sweep("bad", 15, "[0.1, \"wide\"]"));
    let out = dir.join("bad");
    let r = sweep_script(&["--wait", s(&bad), "3", s(&out)], &[]);
    assert_eq!(r.status.code(), Some(2));
    assert!(text(&r.stderr).contains("parameter[0].values[1]"));
    assert!(!text(&r.stdout).contains("submitted"));
    assert!(!out.exists(), "nothing created before the check");
}

/// One case of the test, run on the cluster in the scratch directory.
type Case = fn(&Path);

#[test]
fn slurm_sweeps_on_a_real_cluster_merge_to_the_bytes_of_an_unsharded_run() {
    if std::env::var(ENABLE_VAR).as_deref() != Ok("1") {
        say(&format!(
            "note: skipped the real-Slurm test (tests/cluster/slurm.rs): it needs root, installs \
             Debian's slurm packages and writes /etc/slurm. Run it with\n  sudo \
             {ENABLE_VAR}=1 cargo test --release --test lib -- cluster::slurm"
        ));
        return;
    }
    // SAFETY: geteuid has no preconditions.
    assert_eq!(unsafe { libc::geteuid() }, 0, "{ENABLE_VAR}=1 needs root");
    let dir = scratch("slurm-real");
    let start = Instant::now();
    let cluster = Cluster::start();
    let mut times = vec![("start", start.elapsed())];
    let status = local_status();
    for daemon in ["munged", "slurmctld", "slurmd"] {
        assert!(status.contains(&format!("{daemon}: running")), "{status}");
    }
    let ours: Vec<String> = status
        .lines()
        .filter(|l| l.contains("(started by this script)"))
        .filter_map(|l| l.split(':').next())
        .map(String::from)
        .collect();
    let cases: [(&str, Case); 4] = [
        ("three shards", three_shards_with_export_none),
        ("requeue", a_requeued_task_resumes_from_its_journal),
        (
            "failed task",
            a_failed_task_cancels_the_merge_and_is_redone_alone,
        ),
        ("bad file", a_bad_sweep_file_submits_nothing),
    ];
    for (name, case) in cases {
        let t = Instant::now();
        case(&dir);
        times.push((name, t.elapsed()));
    }
    let t = Instant::now();
    drop(cluster);
    times.push(("stop", t.elapsed()));
    // Every daemon the script started is stopped (one running before it is left alone).
    let status = local_status();
    for daemon in ours {
        assert!(
            status.contains(&format!("{daemon}: not running")),
            "{status}"
        );
    }
    let shown: Vec<String> = times
        .iter()
        .map(|(n, d)| format!("{n} {:.1} s", d.as_secs_f64()))
        .collect();
    say(&format!("real Slurm: {}", shown.join(", ")));
}
