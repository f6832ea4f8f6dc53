//! Recorder timing and memory (docs/performance.md, "Recorders"), two parts:
//!
//! 1. **Writing.** The paper mission's plan (baseline method) with K flown runs per scheme,
//!    written to both formats together (MCAP and, with the `rerun` feature, .rrd) by
//!    [`write_recordings`]: median wall and CPU time of 3 writes, slot records per second
//!    (3 K N flown slot records; the plan's 3 N planned ones are not counted), and each file's
//!    size and bytes per slot record.
//! 2. **Peak memory.** `uavsim plan-and-fly --set planner.method="baseline" --runs K
//!    --record-runs K` as a child process: its wall time and peak resident set (`wait4`'s
//!    `ru_maxrss`), median of 3; the recordings stream to disk, so it grows with K only by
//!    one scheme's runs. Measured first, while this process is small (a child's `ru_maxrss`
//!    includes what it shared with this process when spawned).
//!
//! `cargo bench --bench record` (or `-- 100 1000` to choose the K values; `--write-only`,
//! `--memory-only` for one part).

mod common;
use common::median;

#[path = "../tests/record/fixture.rs"]
mod fixture;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Instant;
use uavsim::record::{write_recordings, Format};

/// Repetitions per measurement (the median is reported).
const REPEATS: usize = 3;

/// CPU time of this process, all threads (s): utime + stime from /proc/self/stat.
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the command name (which is in parentheses and may hold spaces).
    let rest = stat.rsplit_once(')').map(|(_, r)| r).unwrap_or("");
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| {
        fields
            .get(i)
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    // utime and stime are fields 14 and 15 of the file, 12 and 13 after the name.
    (ticks(11) + ticks(12)) / 100.0
}

fn write_part(ks: &[usize], dir: &Path) {
    let mission = fixture::paper_mission(&[]);
    let plan = fixture::baseline_plan(&mission);
    let n = mission.time.slots;
    let formats = Format::all();
    println!(
        "\nwriting: paper mission, N = {n}, 3 schemes, both formats together, median of {REPEATS}"
    );
    println!(
        "{:>6} {:>12} {:>9} {:>8} {:>14}  files (bytes, bytes per slot record)",
        "K", "slot records", "wall ms", "CPU ms", "records/s"
    );
    for &k in ks {
        let runs = fixture::mean_channel_runs(&plan, k);
        let records = 3 * k * n;
        let (mut wall, mut cpu, mut sizes) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..REPEATS {
            let _ = std::fs::remove_dir_all(dir);
            let (started, cpu0) = (Instant::now(), cpu_seconds());
            let paths = write_recordings(dir, "paper", &plan, &runs, &formats).unwrap();
            wall.push(started.elapsed().as_secs_f64());
            cpu.push(cpu_seconds() - cpu0);
            sizes = paths
                .iter()
                .map(|p| std::fs::metadata(p).unwrap().len())
                .collect();
        }
        let wall = median(wall);
        let files: Vec<String> = formats
            .iter()
            .zip(&sizes)
            .map(|(f, s)| {
                let per = *s as f64 / records.max(1) as f64;
                format!("{} {s} ({per:.1})", f.extension())
            })
            .collect();
        println!(
            "{k:>6} {records:>12} {:>9.0} {:>8.0} {:>14.0}  {}",
            wall * 1e3,
            median(cpu) * 1e3,
            records as f64 / wall,
            files.join(", ")
        );
    }
}

/// Run `plan-and-fly` with K runs and K recorded runs; (wall s, peak RSS in MB).
// The child is reaped by `wait4` (which also gives its own peak RSS), not by `Child::wait`.
#[allow(clippy::zombie_processes)]
fn plan_and_fly(k: usize, dir: &Path) -> (f64, f64) {
    let _ = std::fs::remove_dir_all(dir);
    let started = Instant::now();
    let child = Command::new(env!("CARGO_BIN_EXE_uavsim"))
        .args(["plan-and-fly", "--set", "planner.method=\"baseline\""])
        .args(["--runs", &k.to_string(), "--record-runs", &k.to_string()])
        .arg("--out")
        .arg(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("the uavsim binary runs");
    let mut status = 0;
    // SAFETY: an all-zero rusage is a valid value for wait4 to fill.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: waits for our own child once (the Child is not waited for again).
    let pid = unsafe { libc::wait4(child.id() as i32, &mut status, 0, &mut usage) };
    assert!(
        pid > 0 && status == 0,
        "plan-and-fly failed (status {status})"
    );
    // ru_maxrss is in kilobytes on Linux.
    (
        started.elapsed().as_secs_f64(),
        usage.ru_maxrss as f64 / 1024.0,
    )
}

/// This process's peak resident set (MB), `VmHWM` of /proc/self/status: the floor under a
/// child's `ru_maxrss`.
fn own_peak_rss_mb() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

fn memory_part(ks: &[usize], dir: &Path) {
    println!(
        "plan-and-fly --set planner.method=\"baseline\" --runs K --record-runs K: median of \
         {REPEATS} (this process: {:.1} MB peak)",
        own_peak_rss_mb()
    );
    println!("{:>6} {:>9} {:>14}", "K", "wall s", "peak RSS MB");
    for &k in ks {
        let runs: Vec<(f64, f64)> = (0..REPEATS).map(|_| plan_and_fly(k, dir)).collect();
        println!(
            "{k:>6} {:>9.2} {:>14.1}",
            median(runs.iter().map(|r| r.0).collect()),
            median(runs.iter().map(|r| r.1).collect())
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let ks: Vec<usize> = args.iter().filter_map(|a| a.parse().ok()).collect();
    let ks = if ks.is_empty() {
        vec![10, 100, 300, 1000]
    } else {
        ks
    };
    let dir = std::env::temp_dir().join(format!("uavsim-bench-record-{}", std::process::id()));
    // Memory first: a child's ru_maxrss counts the pages it shared with this process when it
    // was spawned, so this process must still be small (the write part holds K runs).
    if !args.iter().any(|a| a == "--write-only") {
        memory_part(&ks, &dir);
    }
    if !args.iter().any(|a| a == "--memory-only") {
        write_part(&ks, &dir);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
