//! Monte Carlo throughput: slot evaluations per second (one slot of one run of one scheme:
//! four link draws and the slot's outcome) on the paper mission with its own plans, with fixed
//! rates, feedback and the adaptive genie, with 1 and 2 rayon threads, median of several
//! repetitions. The table's rows run side by side in one process.
//!
//! `cargo bench --no-default-features --bench montecarlo` (UAVSIM_BENCH_RUNS sets the runs per
//! scheme, default 20000; UAVSIM_BENCH_REPS the repetitions, default 5).

mod common;
use common::median;

use std::time::Instant;
use uavsim::channel::{Channel, ChannelMode};
use uavsim::link::RateModel;
use uavsim::link::Scheme;
use uavsim::mission::Mission;
use uavsim::plan::plan_scheme;
use uavsim::sim::flight::Flight;
use uavsim::sim::montecarlo::simulate_flights;
use uavsim::sim::montecarlo::MonteCarloOptions;

fn env_or(name: &str, default: usize) -> usize {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// CPU time of all threads of this process so far (s), from /proc/self/task/*/schedstat
/// (Linux); `None` elsewhere. Load-independent where wall time is not: the machine is shared.
fn cpu_seconds() -> Option<f64> {
    let mut ns = 0u64;
    for task in std::fs::read_dir("/proc/self/task").ok()? {
        let text = std::fs::read_to_string(task.ok()?.path().join("schedstat")).ok()?;
        ns += text.split_whitespace().next()?.parse::<u64>().ok()?;
    }
    Some(ns as f64 * 1e-9)
}

fn main() {
    let runs = env_or("UAVSIM_BENCH_RUNS", 20_000);
    let reps = env_or("UAVSIM_BENCH_REPS", 5);
    // The paper mission's own plans (eh-aware, nominal codes).
    let m = Mission::load(None, &[]).unwrap();
    let plans: Vec<_> = Scheme::all()
        .iter()
        .map(|&s| plan_scheme(&m, s, m.planner.method).unwrap())
        .collect();

    let mut cal = Vec::new();
    for _ in 0..reps {
        let t = Instant::now();
        std::hint::black_box(Channel::new(&m, ChannelMode::Stochastic));
        cal.push(t.elapsed().as_secs_f64());
    }
    println!(
        "beta0 calibration ({} samples): median {:.2} ms",
        uavsim::channel::CALIBRATION_SAMPLES,
        1e3 * median(cal)
    );

    println!(
        "| channel | rates | threads | runs x schemes x slots | median wall time (s) \
         | slot evaluations/s (wall) | slot evaluations per CPU-second |"
    );
    println!("|---|---|---|---|---|---|---|");
    let cases = [
        (ChannelMode::Stochastic, RateModel::Fixed),
        (ChannelMode::Stochastic, RateModel::Feedback),
        (ChannelMode::Stochastic, RateModel::Adaptive),
        (ChannelMode::Average, RateModel::Fixed),
    ];
    // Every (case, threads) configuration once per round, the rounds in turn: a slow spell of
    // the (shared) machine falls on all configurations alike.
    let pools: Vec<_> = [1, 2]
        .iter()
        .map(|&t| {
            (
                t,
                rayon::ThreadPoolBuilder::new()
                    .num_threads(t)
                    .build()
                    .unwrap(),
            )
        })
        .collect();
    let configs: Vec<_> = cases
        .iter()
        .map(|&(mode, rates)| {
            let channel = Channel::new(&m, mode);
            let flights: Vec<_> = plans
                .iter()
                .map(|p| (Some(p.method), Flight::of_plan(&m, p, rates, channel)))
                .collect();
            let options = MonteCarloOptions {
                runs,
                seed: 1,
                mode,
                rates,
            };
            (options, flights)
        })
        .collect();
    let evaluations = (runs * plans.len() * m.time.slots) as f64;
    let mut samples = vec![(Vec::new(), Vec::new()); configs.len() * pools.len()];
    for round in 0..=reps {
        for (c, (options, flights)) in configs.iter().enumerate() {
            for (p, (_, pool)) in pools.iter().enumerate() {
                let cpu0 = cpu_seconds();
                let t = Instant::now();
                std::hint::black_box(
                    pool.install(|| simulate_flights(&m, flights, *options, false)),
                );
                let wall = t.elapsed().as_secs_f64();
                let cpu = match (cpu0, cpu_seconds()) {
                    (Some(a), Some(b)) => b - a,
                    _ => f64::NAN,
                };
                // Round 0 warms up.
                if round > 0 {
                    let (w, c) = &mut samples[c * pools.len() + p];
                    w.push(wall);
                    c.push(cpu);
                }
            }
        }
    }
    for (c, (options, _)) in configs.iter().enumerate() {
        for (p, (threads, _)) in pools.iter().enumerate() {
            let (wall, cpu) = samples[c * pools.len() + p].clone();
            let (t, cpu) = (median(wall), median(cpu));
            println!(
                "| {} | {} | {threads} | {runs} x {} x {} | {t:.3} | {:.3e} | {:.3e} |",
                options.mode,
                options.rates,
                plans.len(),
                m.time.slots,
                evaluations / t,
                evaluations / cpu
            );
        }
    }
}
