//! Monte Carlo throughput: slot evaluations per second (one slot of one run of one scheme:
//! four link draws and the slot's outcome) on the paper mission with its own plans, with fixed
//! rates, feedback and the adaptive genie, with 1 and 2 rayon threads, median of several
//! repetitions. The table's rows run side by side in one process.
//!
//! `cargo bench --no-default-features --bench montecarlo` (UAVSIM_BENCH_RUNS sets the runs per
//! scheme, default 20000; UAVSIM_BENCH_REPS the repetitions, default 5).

mod common;
use common::median;

use rand::{Rng, RngExt, SeedableRng};
use rand_distr::{Exp1, StandardNormal};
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

    draw_costs(&m, reps);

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

/// Draws per timing of [`draw_costs`].
const DRAWS: usize = 20_000_000;

/// The parts of a slot evaluation, alone (docs/performance.md, "A model of the limit"): the
/// median cost in ns of one 64-bit draw of the runs' generator (and of ChaCha8, the one before),
/// one standard normal and one exponential on it, and one path gain in closed form and with
/// `powf` at the paper's exponent.
fn draw_costs(m: &Mission, reps: usize) {
    fn per_draw(reps: usize, mut f: impl FnMut() -> f64) -> f64 {
        let times: Vec<f64> = (0..reps.max(1))
            .map(|_| {
                let t = Instant::now();
                let mut sum = 0.0;
                for _ in 0..DRAWS {
                    sum += f();
                }
                std::hint::black_box(sum);
                t.elapsed().as_secs_f64() * 1e9 / DRAWS as f64
            })
            .collect();
        median(times)
    }
    let mut xo = uavsim::sim::flight::run_rng(1, 0);
    let mut chacha = rand::rngs::ChaCha8Rng::seed_from_u64(1);
    let channel = Channel::new(m, ChannelMode::Stochastic);
    let alpha = m.link.path_loss_exponent;
    let costs = [
        ("xoshiro256++ u64", per_draw(reps, || xo.next_u64() as f64)),
        ("ChaCha8 u64", per_draw(reps, || chacha.next_u64() as f64)),
        (
            "standard normal",
            per_draw(reps, || xo.sample(StandardNormal)),
        ),
        ("exponential", per_draw(reps, || xo.sample(Exp1))),
        ("uniform f64", per_draw(reps, || xo.random::<f64>())),
        ("path gain, closed form", {
            let mut d2 = 1.0f64;
            per_draw(reps, || {
                d2 += 1e-7;
                channel.path_gain(std::hint::black_box(d2))
            })
        }),
        ("path gain, powf", {
            let mut d2 = 1.0f64;
            per_draw(reps, || {
                d2 += 1e-7;
                std::hint::black_box(d2).powf(-0.5 * alpha)
            })
        }),
    ];
    println!("| part (alone, one thread) | ns per call |");
    println!("|---|---|");
    for (part, ns) in costs {
        println!("| {part} | {ns:.2} |");
    }
}
