//! Recorder timing: write the paper mission's plan (baseline method) with K flown runs per
//! scheme to MCAP and (with the `rerun` feature) .rrd, and report file sizes, the median wall
//! time of 5 writes and the median CPU time the process got for them (all threads, from
//! /proc/self/stat; 10 ms resolution), which does not depend on the machine's load.
//!
//! `cargo bench --bench record --all-features` (or `-- 3 100` to choose the K values).

#[path = "../tests/record/fixture.rs"]
mod fixture;

use std::time::Instant;
use uavsim::record::{write_recordings, Format};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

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

fn main() {
    let ks: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let ks = if ks.is_empty() { vec![3, 33, 100] } else { ks };
    let mission = fixture::paper_mission(&[]);
    let plan = fixture::baseline_plan(&mission);
    let dir = std::env::temp_dir().join(format!("uavsim-bench-record-{}", std::process::id()));
    println!(
        "paper mission, N = {}, 3 schemes; median of 5 writes",
        mission.time.slots
    );
    println!(
        "{:>16} {:>11} {:>7} {:>12} {:>9} {:>8}",
        "runs per scheme", "runs in all", "format", "bytes", "wall ms", "CPU ms"
    );
    for k in ks {
        let runs = fixture::mean_channel_runs(&plan, k);
        for format in Format::all() {
            let mut times = Vec::new();
            let mut cpu = Vec::new();
            let mut size = 0;
            for _ in 0..5 {
                let _ = std::fs::remove_dir_all(&dir);
                let (started, cpu0) = (Instant::now(), cpu_seconds());
                let paths = write_recordings(&dir, "paper", &plan, &runs, &[format]).unwrap();
                times.push(started.elapsed().as_secs_f64() * 1e3);
                cpu.push((cpu_seconds() - cpu0) * 1e3);
                size = std::fs::metadata(&paths[0]).unwrap().len();
            }
            println!(
                "{:>16} {:>11} {:>7} {:>12} {:>9.0} {:>8.0}",
                k,
                3 * k,
                format.extension(),
                size,
                median(times),
                median(cpu)
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
