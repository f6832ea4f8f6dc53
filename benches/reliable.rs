//! Outage-constrained planning against nominal planning: the cost of the targets
//! (docs/outage.md, "Planning with outage targets"; docs/performance.md).
//!
//! ```text
//! cargo bench --no-default-features --bench reliable [-- REPETITIONS]
//! ```
//!
//! Per scheme on the paper mission: `eh-aware` at the mean channel (nominal) and `eh-aware`
//! with the targets connection 5%, secrecy 5%, EH 25%, run alternately in one loop so both
//! see the same machine load; the medians and their ratio. One rayon pool of the machine's
//! threads (the outage tables and exact codes are parallel; the planner's blocks are not).

mod common;
use common::median;

use std::time::Instant;
use uavsim::mission::{Method, Mission, Override};
use uavsim::plan::plan_scheme;
use uavsim::Scheme;

const TARGETS: [&str; 3] = [
    "planner.connection_outage_max=0.05",
    "planner.secrecy_outage_max=0.05",
    "planner.eh_outage_max=0.25",
];

fn seconds(mission: &Mission, scheme: Scheme) -> f64 {
    let t = Instant::now();
    plan_scheme(mission, scheme, Method::EhAware).expect("plan");
    t.elapsed().as_secs_f64()
}

fn main() {
    let reps: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(3);
    let nominal = Mission::load(None, &[]).expect("paper mission");
    let overrides: Vec<Override> = TARGETS
        .iter()
        .map(|s| Override::parse(s).expect("override"))
        .collect();
    let targeted = Mission::load(None, &overrides).expect("mission with targets");
    println!("outage-constrained planning: {reps} repetitions, medians (seconds)");
    println!(
        "{:<8} {:>12} {:>12} {:>8}",
        "scheme", "nominal s", "targets s", "ratio"
    );
    for &scheme in Scheme::all() {
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for _ in 0..reps {
            a.push(seconds(&nominal, scheme));
            b.push(seconds(&targeted, scheme));
        }
        let (a, b) = (median(a), median(b));
        println!(
            "{:<8} {:>12.3} {:>12.3} {:>8.2}",
            scheme.name(),
            a,
            b,
            b / a
        );
    }
}
