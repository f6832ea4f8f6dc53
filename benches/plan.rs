//! Planner benchmark: a whole plan per scheme and method, several repetitions, medians
//! (docs/performance.md, "Planner").
//!
//! ```text
//! cargo bench --no-default-features --bench plan [-- REPETITIONS [EH_AWARE_REPETITIONS]]
//! ```
//!
//! Workloads per scheme and N (100, 300): `baseline`, `paper` and `eh-aware` are `uavsim plan
//! --method ...` for one scheme (one thread); `tight/2` is Algorithm 1 from the baseline with
//! half the EH-tight zeta, where its blocks have work to do. `eh-aware` takes seconds, so it has
//! its own (smaller) repetition count, 3 by default.

mod common;
use common::median;
use uavsim::plan::Planning;

use std::time::Instant;
use uavsim::mission::Method;
use uavsim::mission::{Mission, Override};
use uavsim::plan::paper::{initial_design, run, Algorithm1Options, InitialPsr};
use uavsim::plan::plan_scheme;
use uavsim::Scheme;

fn main() {
    let counts: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let reps = counts.first().copied().unwrap_or(5);
    let eh_reps = counts.get(1).copied().unwrap_or(3);
    println!("planner benchmark: {reps} repetitions ({eh_reps} for eh-aware), medians (seconds)");
    println!(
        "{:<9} {:>5} {:<8} {:>10} {:>10} {:>10} {:>6} {:>8}",
        "workload", "N", "scheme", "median s", "min s", "max s", "iters", "ASR"
    );
    for slots in [100usize, 300] {
        let m = Mission::load(
            None,
            &[Override::parse(&format!("time.slots={slots}")).unwrap()],
        )
        .unwrap();
        for &scheme in Scheme::all() {
            for workload in ["baseline", "paper", "tight/2", "eh-aware"] {
                let n = if workload == "eh-aware" {
                    eh_reps
                } else {
                    reps
                };
                let mut times = Vec::with_capacity(n);
                let mut last = (0, 0.0);
                for _ in 0..n {
                    let t = Instant::now();
                    if workload == "tight/2" {
                        let init = initial_design(
                            &Planning::nominal(&m),
                            scheme,
                            InitialPsr::ScaledTight(0.5),
                        );
                        let (d, r) = run(
                            &Planning::nominal(&m),
                            scheme,
                            init,
                            &Algorithm1Options::from_mission(&Planning::nominal(&m)),
                        )
                        .unwrap();
                        last = (r.iterations, d.asr(&m.link_model(), scheme));
                    } else {
                        let method = Method::parse(workload).unwrap();
                        let p = plan_scheme(&m, scheme, method).unwrap();
                        last = (p.iterations, p.asr_bps_hz);
                    }
                    times.push(t.elapsed().as_secs_f64());
                }
                let (lo, hi) = (
                    times.iter().cloned().fold(f64::INFINITY, f64::min),
                    times.iter().cloned().fold(0.0, f64::max),
                );
                println!(
                    "{:<9} {:>5} {:<8} {:>10.4} {:>10.4} {:>10.4} {:>6} {:>8.4}",
                    workload,
                    slots,
                    scheme.name(),
                    median(times),
                    lo,
                    hi,
                    last.0,
                    last.1
                );
            }
        }
    }
}
