//! How Algorithm 1 depends on its initial zeta (docs/planner.md):
//!
//! ```text
//! cargo run --release --no-default-features --example algorithm1_start [-- --set key=value ...]
//! ```
//!
//! For each scheme of the mission (the paper's unless overridden), runs Algorithm 1 from the
//! baseline route and average powers with zeta = the EH-tight value (the paper's initial
//! point), 0, and 1/4, 1/2, 3/4 of the tight value: once with the paper's stopping rule and
//! once with tolerance 0 for 10 iterations (does it move after the first?). Prints markdown:
//! a summary table, the per-iteration objective of the tolerance-0 runs, and the block-by-block
//! history of the paper-rule runs from the EH-tight and the half-tight zeta.

use uavsim::mission::{Mission, Override};
use uavsim::plan::paper::{initial_design, run, Algorithm1Options, InitialPsr};
use uavsim::plan::Planning;
use uavsim::plan_file::{HistoryEntry, PlannerRun};
use uavsim::Scheme;

/// The kept iterate's (objective, ASR) at the end of iteration `k`.
fn end_of(history: &[HistoryEntry], k: usize) -> (f64, f64) {
    history
        .iter()
        .rev()
        .find(|h| h.iteration <= k)
        .map(|h| (h.objective_bps_hz, h.asr_bps_hz))
        .unwrap()
}

fn print_history(planner: &PlannerRun) {
    println!("```text");
    println!("it block  ASR        smooth obj   status        accepted  note");
    for h in &planner.history {
        println!(
            "{:>2} {:<5} {:>10.6} {:>12.8} {:<13} {:<9} {}",
            h.iteration,
            h.block,
            h.asr_bps_hz,
            h.objective_bps_hz,
            h.solver_status,
            h.accepted,
            h.note
        );
    }
    println!("```\n");
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut overrides = Vec::new();
    let mut i = 0;
    while i < args.len() {
        if args[i] == "--set" && i + 1 < args.len() {
            overrides.push(Override::parse(&args[i + 1])?);
            i += 2;
        } else {
            anyhow::bail!("usage: algorithm1_start [--set section.key=VALUE ...]");
        }
    }
    let mission = Mission::load(None, &overrides)?;
    let link = mission.link_model();
    let starts = [
        ("EH-tight", InitialPsr::EhTight),
        ("0", InitialPsr::ScaledTight(0.0)),
        ("tight/4", InitialPsr::ScaledTight(0.25)),
        ("tight/2", InitialPsr::ScaledTight(0.5)),
        ("3 tight/4", InitialPsr::ScaledTight(0.75)),
    ];
    let paper = Algorithm1Options::from_mission(&Planning::nominal(&mission));
    let long = Algorithm1Options {
        tolerance: 0.0,
        max_iterations: 10,
        ..paper
    };
    for &scheme in Scheme::all() {
        println!("### {scheme}\n");
        println!("Paper rule (tolerance {}): start, after iteration 1, final; then tolerance 0 for 10 iterations.\n", paper.tolerance);
        println!(
            "| initial zeta | ASR / obj at start | after it. 1 | final (paper rule) | status, iterations | seconds | after 10 it. (tol 0) |"
        );
        println!("|---|---|---|---|---|---|---|");
        let mut runs = Vec::new();
        for (name, psr) in starts {
            let initial = initial_design(&Planning::nominal(&mission), scheme, psr);
            let (a0, o0) = (
                initial.asr(&link, scheme),
                initial.smooth_objective(&link, scheme),
            );
            let (_, r) = run(
                &Planning::nominal(&mission),
                scheme,
                initial.clone(),
                &paper,
            )?;
            let (_, r10) = run(&Planning::nominal(&mission), scheme, initial, &long)?;
            let (o1, a1) = end_of(&r.history, 1);
            let (of, af) = end_of(&r.history, r.iterations);
            let (o10, a10) = end_of(&r10.history, r10.iterations);
            println!(
                "| {name} | {a0:.4} / {o0:.4} | {a1:.4} / {o1:.4} | {af:.4} / {of:.4} | {:?}, {} | {:.3} | {a10:.4} / {o10:.4} |",
                r.status, r.iterations, r.plan_seconds
            );
            runs.push((name, r, r10));
        }
        println!("\nSmooth objective at the end of each iteration, tolerance 0:\n");
        println!("```text");
        for (name, _, r10) in &runs {
            let line: Vec<String> = (0..=r10.iterations)
                .map(|k| format!("{:.6}", end_of(&r10.history, k).0))
                .collect();
            println!("{name:>9}: {}", line.join(" "));
        }
        println!("```\n");
        for (name, r, _) in &runs {
            if *name == "EH-tight" || *name == "tight/2" {
                println!("Block history from zeta = {name} (paper rule):\n");
                print_history(r);
            }
        }
    }
    Ok(())
}
