//! Planner benchmark: a whole plan per scheme at N = 100 and N = 400, several repetitions,
//! medians (docs/performance.md, "Planner").
//!
//! ```text
//! cargo bench --no-default-features --bench plan [-- REPETITIONS]
//! ```
//!
//! Two workloads per scheme and N: `plan` is `uavsim plan --method paper` (Algorithm 1 from the
//! paper's initial point, the EH-tight baseline, with the mission's stopping rule); `tight/2` is
//! Algorithm 1 from the baseline with half the EH-tight zeta, where the blocks have work to do.

use std::time::Instant;
use uavsim::mission::{Mission, Override};
use uavsim::plan::algorithm1::{initial_design, run, InitialPsr, Options};
use uavsim::plan::{plan_scheme, Method};
use uavsim::Scheme;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn main() {
    let reps: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(5);
    println!("planner benchmark: {reps} repetitions, medians (seconds)");
    println!(
        "{:<8} {:>5} {:<8} {:>10} {:>10} {:>10} {:>6} {:>8}",
        "workload", "N", "scheme", "median s", "min s", "max s", "iters", "ASR"
    );
    for slots in [100usize, 400] {
        let m = Mission::load(
            None,
            &[Override::parse(&format!("time.slots={slots}")).unwrap()],
        )
        .unwrap();
        for scheme in Scheme::ALL {
            for workload in ["plan", "tight/2"] {
                let mut times = Vec::with_capacity(reps);
                let mut last = (0, 0.0);
                for _ in 0..reps {
                    let t = Instant::now();
                    if workload == "plan" {
                        let p = plan_scheme(&m, scheme, Method::Paper).unwrap();
                        last = (p.iterations, p.asr_bps_hz);
                    } else {
                        let init = initial_design(&m, scheme, InitialPsr::ScaledTight(0.5));
                        let (d, r) = run(&m, scheme, init, &Options::from_mission(&m)).unwrap();
                        last = (r.iterations, d.asr(&uavsim::LinkModel::new(&m), scheme));
                    }
                    times.push(t.elapsed().as_secs_f64());
                }
                let (lo, hi) = (
                    times.iter().cloned().fold(f64::INFINITY, f64::min),
                    times.iter().cloned().fold(0.0, f64::max),
                );
                println!(
                    "{:<8} {:>5} {:<8} {:>10.4} {:>10.4} {:>10.4} {:>6} {:>8.4}",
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
