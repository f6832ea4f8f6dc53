//! How Algorithm 1 depends on its initial zeta (docs/planner.md):
//!
//! ```text
//! cargo run --release --no-default-features --example algorithm1_start [-- --set key=value ...]
//! ```
//!
//! For each scheme of the mission (the paper's unless overridden), runs Algorithm 1 from the
//! baseline route and average powers with zeta = the EH-tight value, 0, and half the tight
//! value, with the paper's stopping rule and also with tolerance 0 for 10 iterations (to see
//! whether it moves after the first), and prints the iteration history as markdown.

use uavsim::mission::{Mission, Override};
use uavsim::plan::algorithm1::{initial_design, run, InitialPsr, Options};
use uavsim::{LinkModel, Scheme};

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
    let link = LinkModel::new(&mission);
    let starts = [
        ("EH-tight", InitialPsr::EhTight),
        ("0", InitialPsr::ScaledTight(0.0)),
        ("tight/2", InitialPsr::ScaledTight(0.5)),
    ];
    for scheme in Scheme::ALL {
        println!("### {scheme}\n");
        println!(
            "| initial zeta | stop rule | status | iterations | initial ASR | final ASR | initial obj | final obj | seconds |"
        );
        println!("|---|---|---|---|---|---|---|---|---|");
        let mut histories = Vec::new();
        for (name, psr) in starts {
            let initial = initial_design(&mission, scheme, psr);
            let asr0 = initial.asr(&link, scheme);
            let obj0 = initial.smooth_objective(&link, scheme);
            for (rule, options) in [
                ("paper (tol 1e-2)", Options::from_mission(&mission)),
                (
                    "tol 0, 10 it.",
                    Options {
                        tolerance: 0.0,
                        max_iterations: 10,
                        ..Options::from_mission(&mission)
                    },
                ),
            ] {
                let (design, planner) = run(&mission, scheme, initial.clone(), &options)?;
                println!(
                    "| {name} | {rule} | {:?} | {} | {asr0:.4} | {:.4} | {obj0:.4} | {:.4} | {:.3} |",
                    planner.status,
                    planner.iterations,
                    design.asr(&link, scheme),
                    design.smooth_objective(&link, scheme),
                    planner.plan_seconds
                );
                if rule.starts_with("tol 0") {
                    histories.push((name, planner));
                }
            }
        }
        println!();
        for (name, planner) in histories {
            println!("History from zeta = {name} (tolerance 0): iteration, block, ASR, smooth objective, status, accepted, note\n");
            println!("```text");
            for h in &planner.history {
                println!(
                    "{:>2} {:<5} {:>10.6} {:>12.8} {:<12} {:<5} {}",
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
    }
    Ok(())
}
