//! tools/cluster/slurm-sweep.sh on a real one-node Slurm cluster (Debian's slurm, started and
//! stopped by tools/cluster/slurm-local.sh with `MinJobAge=5`, so that Slurm forgets a finished
//! job within seconds, as it does after 300 s by default), each case ending in `--wait`'s
//! report:
//! - three shards, submitted with `--export=NONE --cpus 2`: every task runs with 2 threads,
//!   and the merged results.csv, manifest.json and plot are byte-identical to an unsharded
//!   run's;
//! - a task requeued mid-run (`scontrol requeue`): it resumes from its journal, its log keeps
//!   both runs (appended), and the merge is byte-identical again;
//! - a task that fails (its part directory holds a journal of another sweep): Slurm cancels
//!   the merge job instead of leaving it pending, `--wait` reports the task and the merge and
//!   exits 1, and `--tasks 1` redoes that task alone and merges byte-identical;
//! - a bad sweep file: exit 2 before anything is submitted;
//! - A: a task that failed long before the others end is reported FAILED, although Slurm has
//!   forgotten it by then (checked: `scontrol` no longer knows it while the others run);
//! - B: every record of the sweep dropped between two looks (`POLL_S` longer than the sweep):
//!   `--wait` ends, reporting each task and the merge from the state files the jobs wrote,
//!   for a sweep that succeeds and for one with a failed task (its merge never ran);
//! - `--wait-limit`: a sweep that cannot start (`--begin` an hour away) ends `--wait` after
//!   its limit with exit 3, having said why the tasks pend;
//! - C: `--tasks 1` while the first array's other tasks still run: the new merge waits for
//!   them too and merges byte-identical; the first merge is reported as replaced; a task still
//!   queued cannot be resubmitted; `--merge-only` refuses a missing part, then merges again;
//! - D: SBATCH_ARRAY_ARGS and SBATCH_MERGE_ARGS reach their own job only (time limits, a
//!   merge name), `--throttle 1` throttles the array, the merge stays one job with the
//!   script's dependency, and options the script owns are refused before sbatch;
//! - E: a second submission into a folder whose jobs are queued is refused, naming them;
//!   jobs are named after their folder.
//!
//! It needs root, installs Debian packages and writes /etc/slurm, so it is `#[ignore]`d:
//! `cargo test` lists it as ignored, and CI (.ci/run, as root) runs it with `--ignored`:
//!   sudo cargo test --release --all-features --test lib -- cluster::slurm --ignored --nocapture
//! Run that way without root, it fails and says why. `UAVSIM_SLURM_CASES=C,D` runs only the
//! cases whose names begin so (see the list in the test).

use crate::sweep::{assert_same_file, s, scratch, small_sweep, uavsim_ok, write, BIN};
use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// slurm.conf's MinJobAge for this test: Slurm forgets a finished job this many seconds after
/// it ends (then its purge runs within a few seconds more).
const MIN_JOB_AGE: &str = "5";

/// `POLL_S` for case B: longer than a small sweep takes plus MinJobAge and the purge, so that
/// every record of the sweep is gone at `--wait`'s second look.
const POLL_S_B: &str = "30";

/// How long one sweep may take on the cluster before the test gives up.
const SWEEP_TIMEOUT: Duration = Duration::from_secs(240);

/// How long after a requeue the test lets the task start again (see its use).
const REQUEUE_SETTLE: Duration = Duration::from_secs(3);

/// The point delay of the requeued sweep: long enough to requeue its task mid-run.
const REQUEUE_POINT_DELAY_MS: &str = "2000";

/// The point delay of the sweeps whose tasks must still run while the test acts (A, C): two
/// points per task, so a task runs about 16 s.
const LONG_POINT_DELAY_MS: &str = "8000";

fn tool(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tools/cluster")
        .join(name)
}

/// Say something on the terminal even without `--nocapture` (bypasses the test capture).
fn say(text: &str) {
    let _ = writeln!(std::io::stderr(), "{text}");
}

/// The cluster: started by `slurm-local.sh start` (with [`MIN_JOB_AGE`]), stopped (jobs
/// cancelled, every daemon it started stopped) when dropped, also when an assertion fails.
struct Cluster;

impl Cluster {
    fn start() -> Cluster {
        let out = Command::new("bash")
            .arg(tool("slurm-local.sh"))
            .arg("start")
            .env("MIN_JOB_AGE", MIN_JOB_AGE)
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

/// `slurm-sweep.sh ARGS` with UAVSIM set, waiting for it.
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
fn wait_with_timeout(mut child: Child, args: &[&str]) -> Output {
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

/// A `--wait` run in the background: its first line (the submission) read, the rest read
/// by [`Background::finish`].
struct Background {
    child: Child,
    first: String,
    rest: std::thread::JoinHandle<String>,
    args: Vec<String>,
}

impl Background {
    fn spawn(args: &[&str], env: &[(&str, &str)]) -> Background {
        let mut child = script_command(args, env).spawn().unwrap();
        let mut stdout = BufReader::new(child.stdout.take().unwrap());
        let mut first = String::new();
        stdout.read_line(&mut first).unwrap();
        let rest = std::thread::spawn(move || {
            let mut rest = String::new();
            let _ = stdout.read_to_string(&mut rest);
            rest
        });
        Background {
            child,
            first,
            rest,
            args: args.iter().map(|a| a.to_string()).collect(),
        }
    }

    /// The array job id of the submission.
    fn array_id(&self) -> String {
        array_id(&self.first)
    }

    /// Wait for it: (exit code, the whole stdout, stderr).
    fn finish(self) -> (Option<i32>, String, String) {
        let args: Vec<&str> = self.args.iter().map(String::as_str).collect();
        let r = wait_with_timeout(self.child, &args);
        let report = self.first + &self.rest.join().unwrap();
        (r.status.code(), report, text(&r.stderr))
    }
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
    if !whole.exists() {
        uavsim_ok(&["sweep", s(sweep), "--out", s(&whole)], &[]);
    }
    for f in [
        "results.csv",
        "manifest.json",
        "asr-vs-eve-radius.svg",
        "asr-vs-eve-radius.png",
    ] {
        assert_same_file(&whole.join(f), &out.join("merged").join(f));
    }
}

/// `scontrol ARGS`: its stdout, or "" when it fails (a job Slurm no longer knows).
fn scontrol(args: &[&str]) -> String {
    let out = Command::new("scontrol").args(args).output().unwrap();
    text(&out.stdout)
}

/// The jobs in the queue, one "ID NAME" line each (array tasks one line each).
fn queue() -> String {
    let out = Command::new("squeue")
        .args(["-h", "-r", "-o", "%i %j"])
        .output()
        .unwrap();
    text(&out.stdout)
}

/// Cancel every job and wait until the queue is empty.
fn cancel_all() {
    let ids: Vec<String> = queue()
        .lines()
        .filter_map(|l| l.split_whitespace().next().map(String::from))
        .collect();
    if !ids.is_empty() {
        Command::new("scancel").args(&ids).status().unwrap();
    }
    wait_until("an empty queue", || queue().trim().is_empty());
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

/// The array job id from the script's first line, "submitted array job ID (...".
fn array_id(first_line: &str) -> String {
    first_line
        .strip_prefix("submitted array job ")
        .and_then(|rest| rest.split_whitespace().next())
        .unwrap_or_else(|| panic!("no array job id in {first_line:?}"))
        .to_string()
}

/// The merge job id from the script's first line, "... and merge job ID; ...".
fn merge_id(first_line: &str) -> String {
    first_line
        .split(" merge job ")
        .nth(1)
        .and_then(|rest| rest.split(|c: char| !c.is_ascii_digit()).next())
        .filter(|id| !id.is_empty())
        .unwrap_or_else(|| panic!("no merge job id in {first_line:?}"))
        .to_string()
}

fn lines_in(path: &Path) -> usize {
    std::fs::read_to_string(path).map_or(0, |t| t.lines().count())
}

/// Give part `k` of `out` the journal of another sweep (another seed): the task refuses it
/// at once (exit 2).
fn foreign_part(dir: &Path, out: &Path, name: &str, values: &str, k: usize, shards: usize) {
    let other = write(
        dir,
        &format!("{name}-other.toml"),
        &small_sweep(name, 99, values),
    );
    let shard = format!("{k}/{shards}");
    let part = out.join("parts").join(k.to_string());
    uavsim_ok(
        &["sweep", s(&other), "--shard", &shard, "--out", s(&part)],
        &[],
    );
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

fn a_requeued_task_resumes_from_its_journal(dir: &Path) {
    let sweep = write(
        dir,
        "requeue.toml",
        &small_sweep("requeue", 12, "[0.1, 0.2, 0.3, 0.4]"),
    );
    let out = dir.join("requeue");
    let run = Background::spawn(
        &["--wait", s(&sweep), "2", s(&out)],
        &[("UAVSIM_SWEEP_POINT_DELAY_MS", REQUEUE_POINT_DELAY_MS)],
    );
    let task = format!("{}_1", run.array_id());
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
    let (code, report, err) = run.finish();
    assert_eq!(code, Some(0), "{report}\n{err}");
    assert!(
        report.contains("task 1 (shard 1/2): COMPLETED, exit 0"),
        "{report}"
    );
    // --wait said why the task waited while it was held.
    assert!(
        err.contains(&format!("task 1 (job {task}): PENDING")),
        "{err}"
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
    let out = dir.join("fail");
    // Part 1 holds the journal of another sweep: task 1 refuses it (exit 2).
    foreign_part(dir, &out, "fail", values, 1, 3);
    let r = sweep_script(&["--wait", s(&sweep), "3", s(&out)], &[]);
    let report = text(&r.stdout);
    let err = text(&r.stderr);
    assert_eq!(r.status.code(), Some(1), "{report}\n{err}");
    assert!(
        report.contains("task 1 (shard 1/3): FAILED, exit 2"),
        "{report}"
    );
    assert!(
        report.contains("task 0 (shard 0/3): COMPLETED, exit 0"),
        "{report}"
    );
    assert!(report.contains("merge: CANCELLED"), "{report}");
    assert!(report.contains("it never ran (no log)"), "{report}");
    // The hint names the failed task, not "LIST".
    assert!(err.contains("--tasks 1 "), "{err}");
    assert_eq!(queue(), "", "no merge job left pending");

    std::fs::remove_dir_all(out.join("parts/1")).unwrap();
    let r = sweep_script(&["--wait", "--tasks", "1", s(&sweep), "3", s(&out)], &[]);
    let report = text(&r.stdout);
    assert!(r.status.success(), "{report}\n{}", text(&r.stderr));
    assert!(
        !report.contains("task 0 (shard") && !report.contains("task 2 (shard"),
        "only task 1 ran again: {report}"
    );
    assert!(
        report.contains("task(s) 0,2: finished before this submission"),
        "{report}"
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

/// Whether Slurm still knows JOB (`scontrol show job` finds it).
fn slurm_knows(job: &str) -> bool {
    Command::new("scontrol")
        .args(["-o", "show", "job", job])
        .output()
        .unwrap()
        .status
        .success()
}

/// A: task 1 fails at once; Slurm forgets it while tasks 0 and 2 still run; `--wait` still
/// reports it FAILED.
fn a_forgotten_failed_task_is_reported(dir: &Path) {
    let values = "[0.1, 0.2, 0.3, 0.4, 0.5, 0.6]";
    let sweep = write(dir, "forgot.toml", &small_sweep("forgot", 16, values));
    let out = dir.join("forgot");
    foreign_part(dir, &out, "forgot", values, 1, 3);
    let run = Background::spawn(
        &["--wait", s(&sweep), "3", s(&out)],
        &[("UAVSIM_SWEEP_POINT_DELAY_MS", LONG_POINT_DELAY_MS)],
    );
    let array = run.array_id();
    let (task1, task0) = (format!("{array}_1"), format!("{array}_0"));
    wait_until("Slurm to forget the failed task 1", || !slurm_knows(&task1));
    assert!(
        scontrol(&["-o", "show", "job", &task0]).contains("JobState=RUNNING"),
        "task 0 still runs when Slurm has forgotten task 1"
    );
    let (code, report, err) = run.finish();
    assert_eq!(code, Some(1), "{report}\n{err}");
    assert!(
        report.contains("task 1 (shard 1/3): FAILED, exit 2"),
        "{report}"
    );
    assert!(
        report.contains("journal"),
        "the failure's own line: {report}"
    );
    for k in [0, 2] {
        assert!(
            report.contains(&format!("task {k} (shard {k}/3): COMPLETED, exit 0")),
            "{report}"
        );
    }
    assert!(report.contains("merge: CANCELLED"), "{report}");
}

/// B: `--wait`'s second look comes after Slurm has forgotten every job of the sweep: it ends,
/// and reports each job from its state file.
fn b_a_sweep_forgotten_between_two_looks_is_reported(dir: &Path) {
    let values = "[0.1, 0.2, 0.3]";
    let sweep = write(dir, "gone.toml", &small_sweep("gone", 17, values));
    let (out, failing) = (dir.join("gone"), dir.join("gone-failed"));
    // Two sweeps at once: one that succeeds, and one whose task 1 fails (its merge never
    // runs and leaves nothing).
    foreign_part(dir, &failing, "gone", values, 1, 2);
    let start = Instant::now();
    let poll = [("POLL_S", POLL_S_B)];
    let good = Background::spawn(&["--wait", s(&sweep), "2", s(&out)], &poll);
    let bad = Background::spawn(&["--wait", s(&sweep), "2", s(&failing)], &poll);
    let (code, report, err) = good.finish();
    assert_eq!(code, Some(0), "{report}\n{err}");
    let poll_s: u64 = POLL_S_B.parse().unwrap();
    assert!(
        start.elapsed() < Duration::from_secs(3 * poll_s),
        "--wait ended after its second look"
    );
    let forgotten = "(Slurm no longer lists the job: from its state file)";
    for k in [0, 1] {
        assert!(
            report.contains(&format!(
                "task {k} (shard {k}/2): COMPLETED, exit 0, log {}/logs/shard-{k}.log {forgotten}",
                out.display()
            )),
            "{report}"
        );
    }
    assert!(
        report.contains(&format!(
            "merge: COMPLETED, exit 0: {}/merged {forgotten}",
            out.display()
        )),
        "{report}"
    );
    assert_merge_is_the_unsharded_run(dir, &sweep, &out);

    let (code, report, err) = bad.finish();
    assert_eq!(code, Some(1), "{report}\n{err}");
    assert!(
        report.contains("task 1 (shard 1/2): FAILED, exit 2") && report.contains(forgotten),
        "{report}"
    );
    assert!(
        report.contains("merge: NOT RUN")
            && report.contains("(Slurm no longer lists the job, and it left no state file)"),
        "{report}"
    );
}

/// `--wait-limit`: tasks that cannot start for an hour; `--wait` ends after 5 s with exit 3.
fn the_wait_has_a_limit_of_its_own(dir: &Path) {
    let sweep = write(dir, "later.toml", &small_sweep("later", 18, "[0.1, 0.2]"));
    let out = dir.join("later");
    let start = Instant::now();
    let r = sweep_script(
        &["--wait", "--wait-limit", "5s", s(&sweep), "2", s(&out)],
        &[("SBATCH_ARRAY_ARGS", "--begin=now+3600")],
    );
    let took = start.elapsed();
    let (report, err) = (text(&r.stdout), text(&r.stderr));
    assert_eq!(r.status.code(), Some(3), "{report}\n{err}");
    assert!(took < Duration::from_secs(20), "took {took:?}");
    assert!(
        report.contains("task 0 (shard 0/2): still PENDING (BeginTime"),
        "{report}"
    );
    assert!(err.contains("--wait-limit 5s ran out"), "{err}");
    assert!(
        err.contains("PENDING (BeginTime: held until its begin time"),
        "{err}"
    );
    cancel_all();
}

/// C: `--tasks 1` while tasks 0 and 2 of the first array still run, and `--merge-only`.
fn c_a_task_redone_while_the_others_run(dir: &Path) {
    let values = "[0.1, 0.2, 0.3, 0.4, 0.5, 0.6]";
    let sweep = write(dir, "beside.toml", &small_sweep("beside", 19, values));
    let out = dir.join("beside");
    foreign_part(dir, &out, "beside", values, 1, 3);
    let delay = [("UAVSIM_SWEEP_POINT_DELAY_MS", LONG_POINT_DELAY_MS)];
    let first = Background::spawn(&["--wait", s(&sweep), "3", s(&out)], &delay);
    let array = first.array_id();
    let first_merge = merge_id(&first.first);
    let state1 = out.join(format!("slurm/{array}.1.state"));
    wait_until("task 1 to fail", || {
        std::fs::read_to_string(&state1).is_ok_and(|t| t.starts_with("state=FAILED"))
    });
    // Refused while tasks 0 and 2 run: a merge lacking part 1, a task still queued, and a
    // plain submission into the busy folder.
    let r = sweep_script(&["--merge-only", s(&sweep), "3", s(&out)], &[]);
    let err = text(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(
        err.contains("task(s) 1 have no finished part") && err.contains("--tasks 1"),
        "{err}"
    );
    let r = sweep_script(&["--tasks", "0", s(&sweep), "3", s(&out)], &[]);
    let err = text(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(
        err.contains(&format!("task 0 is still queued as job {array}_0")),
        "{err}"
    );

    std::fs::remove_dir_all(out.join("parts/1")).unwrap();
    let r = sweep_script(&["--wait", "--tasks", "1", s(&sweep), "3", s(&out)], &delay);
    let report = text(&r.stdout);
    assert_eq!(r.status.code(), Some(0), "{report}\n{}", text(&r.stderr));
    assert!(
        report.contains(&format!(
            "cancelled the pending merge job {first_merge} of an earlier submission"
        )),
        "{report}"
    );
    assert!(
        report.contains(&format!(
            "the merge also waits for the tasks still queued from an earlier submission: {array}_0 {array}_2"
        )),
        "{report}"
    );
    for k in 0..3 {
        assert!(
            report.contains(&format!("task {k} (shard {k}/3): COMPLETED, exit 0")),
            "{report}"
        );
    }
    assert!(report.contains("merge: COMPLETED, exit 0"), "{report}");
    assert_merge_is_the_unsharded_run(dir, &sweep, &out);
    let second_merge = report
        .lines()
        .find(|l| l.starts_with("submitted array job "))
        .map(merge_id)
        .unwrap_or_else(|| panic!("no submission line: {report}"));
    let (code, report, err) = first.finish();
    assert_eq!(code, Some(1), "{report}\n{err}");
    assert!(
        report.contains("task 1 (shard 1/3): FAILED, exit 2"),
        "{report}"
    );
    assert!(
        report.contains(&format!(
            "merge: CANCELLED, exit 0 (replaced by merge job {second_merge} of a later submission)"
        )),
        "{report}"
    );

    // Merge only, on finished parts: the merged output again.
    std::fs::remove_dir_all(out.join("merged")).unwrap();
    let r = sweep_script(&["--wait", "--merge-only", s(&sweep), "3", s(&out)], &[]);
    let report = text(&r.stdout);
    assert_eq!(r.status.code(), Some(0), "{report}\n{}", text(&r.stderr));
    assert!(report.starts_with("submitted merge job "), "{report}");
    assert!(
        report.contains("task(s) 0,1,2: finished before this submission"),
        "{report}"
    );
    assert_merge_is_the_unsharded_run(dir, &sweep, &out);
}

/// The first line of `scontrol -o show job JOB` (a pending array: its one record).
fn job_record(job: &str) -> String {
    scontrol(&["-o", "show", "job", job])
        .lines()
        .next()
        .unwrap_or_default()
        .to_string()
}

/// D and E: each job's own options, the throttle, refused options; a busy folder, job names.
fn d_e_options_per_job_and_one_submission_per_folder(dir: &Path) {
    let sweep = write(
        dir,
        "opts.toml",
        &small_sweep("opts", 20, "[0.1, 0.2, 0.3]"),
    );
    let out = dir.join("opts");
    // Held (--hold), so that the jobs stay queued while they are looked at.
    let env = [
        ("SBATCH_ARGS", "--hold"),
        ("SBATCH_ARRAY_ARGS", "--time=00:10:00"),
        ("SBATCH_MERGE_ARGS", "--time=00:05:00 --job-name=opts-merge"),
    ];
    let r = sweep_script(&["--throttle", "1", s(&sweep), "3", s(&out)], &env);
    let report = text(&r.stdout);
    assert!(r.status.success(), "{report}\n{}", text(&r.stderr));
    let (array, merge) = (array_id(&report), merge_id(&report));
    let a = job_record(&array);
    for field in [
        "JobName=uavsim-opts ",
        "TimeLimit=00:10:00 ",
        "ArrayTaskThrottle=1 ",
    ] {
        assert!(a.contains(field), "{field}: {a}");
    }
    let m = job_record(&merge);
    for field in [
        "JobName=opts-merge ",
        "TimeLimit=00:05:00 ",
        &format!("Dependency=afterok:{array}_*"),
    ] {
        assert!(m.contains(field), "{field}: {m}");
    }
    assert!(!m.contains("ArrayTaskId="), "the merge is one job: {m}");

    // E: a second submission into the folder is refused, naming the queued jobs; the queue
    // is as it was. Another folder takes its own name.
    let before = queue();
    let r = sweep_script(&[s(&sweep), "3", s(&out)], &[]);
    let err = text(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(
        err.contains(&format!("{} is busy", out.display()))
            && err.contains(&format!("task 0 as job {array}_0 (PENDING)"))
            && err.contains(&format!("the merge as job {merge} (PENDING)")),
        "{err}"
    );
    assert_eq!(queue(), before, "nothing submitted");
    let other = dir.join("opts-b");
    let r = sweep_script(&[s(&sweep), "3", s(&other)], &[("SBATCH_ARGS", "--hold")]);
    assert!(r.status.success(), "{}", text(&r.stderr));
    let names = queue();
    for name in [
        "uavsim-opts",
        "opts-merge",
        "uavsim-opts-b",
        "uavsim-opts-b-merge",
    ] {
        assert!(
            names.lines().any(|l| l.ends_with(&format!(" {name}"))),
            "{name}: {names}"
        );
    }
    cancel_all();

    // D: options the script sets itself are refused, before anything is submitted.
    for (var, value, says) in [
        (
            "SBATCH_ARGS",
            "--dependency=afterany:1",
            "sets --dependency",
        ),
        ("SBATCH_ARRAY_ARGS", "--array=0-2%1", "use --throttle N"),
        ("SBATCH_MERGE_ARGS", "--array=0", "sets --array"),
    ] {
        let r = sweep_script(&[s(&sweep), "3", s(&dir.join("refused"))], &[(var, value)]);
        let err = text(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{var}={value}: {err}");
        assert!(
            err.contains(var) && err.contains(says),
            "{var}={value}: {err}"
        );
        assert_eq!(queue(), "", "{var}={value} submitted a job");
    }
}

/// One case of the test, run on the cluster in the scratch directory.
type Case = fn(&Path);

#[test]
#[ignore = "needs root: installs Debian's slurm, writes /etc/slurm, starts a one-node cluster; \
            .ci/run runs it with --ignored"]
fn slurm_sweeps_on_a_real_cluster_report_every_job_and_merge_to_the_bytes_of_an_unsharded_run() {
    // SAFETY: geteuid has no preconditions.
    assert_eq!(
        unsafe { libc::geteuid() },
        0,
        "the real-Slurm test needs root (it installs Debian's slurm packages and writes \
         /etc/slurm): run it as root, as .ci/run does"
    );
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
    let cases: [(&str, Case); 9] = [
        ("three shards", three_shards_with_export_none),
        ("requeue", a_requeued_task_resumes_from_its_journal),
        (
            "failed task",
            a_failed_task_cancels_the_merge_and_is_redone_alone,
        ),
        ("bad file", a_bad_sweep_file_submits_nothing),
        ("A forgotten task", a_forgotten_failed_task_is_reported),
        (
            "B forgotten sweep",
            b_a_sweep_forgotten_between_two_looks_is_reported,
        ),
        ("wait limit", the_wait_has_a_limit_of_its_own),
        ("C tasks beside", c_a_task_redone_while_the_others_run),
        (
            "D, E options and busy folder",
            d_e_options_per_job_and_one_submission_per_folder,
        ),
    ];
    // UAVSIM_SLURM_CASES=C,D (names' beginnings) runs only those cases: for working on one.
    let only = std::env::var("UAVSIM_SLURM_CASES").unwrap_or_default();
    for (name, case) in cases {
        if !only.is_empty() && !only.split(',').any(|o| name.starts_with(o)) {
            continue;
        }
        let t = Instant::now();
        case(&dir);
        times.push((name, t.elapsed()));
        say(&format!(
            "real Slurm: {name} passed ({:.1} s)",
            t.elapsed().as_secs_f64()
        ));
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
