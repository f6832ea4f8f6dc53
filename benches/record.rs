//! Recorder timing: write the paper mission's plan (baseline method) with K flown runs per
//! scheme to MCAP and (with the `rerun` feature) .rrd, and report file sizes and the median
//! write time of several repetitions.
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

fn main() {
    let ks: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let ks = if ks.is_empty() { vec![3, 100] } else { ks };
    let mission = fixture::paper_mission(&[]);
    let plan = fixture::baseline_plan(&mission);
    let dir = std::env::temp_dir().join(format!("uavsim-bench-record-{}", std::process::id()));
    println!(
        "paper mission, N = {}, 3 schemes; median of 5 writes",
        mission.time.slots
    );
    println!(
        "{:>18} {:>8} {:>12} {:>10}",
        "runs per scheme", "format", "bytes", "write ms"
    );
    for k in ks {
        let runs = fixture::mean_channel_runs(&plan, k);
        for format in Format::all() {
            let mut times = Vec::new();
            let mut size = 0;
            for _ in 0..5 {
                let _ = std::fs::remove_dir_all(&dir);
                let started = Instant::now();
                let paths = write_recordings(&dir, "paper", &plan, &runs, &[format]).unwrap();
                times.push(started.elapsed().as_secs_f64() * 1e3);
                size = std::fs::metadata(&paths[0]).unwrap().len();
            }
            println!(
                "{:>18} {:>8} {:>12} {:>10.1}",
                k,
                format.extension(),
                size,
                median(times)
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
