//! Cost per call of the exact outage functions (`uavsim::channel::outage`) on the paper
//! mission's channel (urban, kappa = -20 dB, Rician K = 10 dB), one slot's geometry; medians of
//! UAVSIM_BENCH_REPS repetitions (default 7) of a timed loop each.
//!
//! `cargo bench --no-default-features --bench outage`

mod common;
use common::median;

use std::hint::black_box;
use std::time::Instant;
use uavsim::channel::marcum::marcum_q1;
use uavsim::channel::outage::{GainLaw, OutageModel};
use uavsim::channel::ChannelMode;
use uavsim::geom::Vec2;
use uavsim::link::{Scheme, SlotDesign};
use uavsim::mission::Mission;

/// A benchmark row: name, calls per timed loop, the call.
type Row<'a> = (&'static str, usize, Box<dyn FnMut(usize) -> f64 + 'a>);

/// Median seconds per call of `f(i)` over `reps` loops of `calls` calls.
fn per_call(reps: usize, calls: usize, mut f: impl FnMut(usize) -> f64) -> f64 {
    let times = (0..reps)
        .map(|_| {
            let t = Instant::now();
            for i in 0..calls {
                black_box(f(i));
            }
            t.elapsed().as_secs_f64() / calls as f64
        })
        .collect();
    median(times)
}

fn main() {
    let reps = std::env::var("UAVSIM_BENCH_REPS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(7);
    let m = Mission::paper();
    let om = OutageModel::new(&m, &m.link_model(), ChannelMode::Stochastic);
    let s = SlotDesign {
        p_s: 1.0,
        p_j: 0.8,
        zeta: 0.5,
        q_s: Vec2::new(0.5, 1.0),
        q_j: Vec2::new(1.5, -1.0),
    };
    let laws = om.slot_laws(s.q_s, s.q_j);
    let worst = om.worst_eve(s.q_s, s.q_j);
    let eps = 0.05;
    // A small spread of the argument so no call is a repeat of the last.
    let jitter = |i: usize| 1.0 + 1e-3 * (i % 17) as f64;
    let k = 10f64;
    let a = (2.0 * k).sqrt();
    let rows: Vec<Row> = vec![
        (
            "marcum_q1 (K = 10 dB, u = 1)",
            200_000,
            Box::new(|i| marcum_q1(a, (22.0 * jitter(i)).sqrt()).q),
        ),
        (
            "GainLaw::new + cdf",
            200_000,
            Box::new(|i| GainLaw::new(&om.channel, 3.0 * jitter(i)).cdf(0.1)),
        ),
        (
            "GainLaw::quantile(0.05)",
            20_000,
            Box::new(|i| GainLaw::new(&om.channel, 3.0 * jitter(i)).quantile(eps)),
        ),
        (
            "slot_laws (per position)",
            200_000,
            Box::new(|i| {
                om.slot_laws(s.q_s * jitter(i), s.q_j)
                    .source_destination
                    .components[0]
                    .scale
            }),
        ),
        (
            "connection_outage FUJ",
            100_000,
            Box::new(|i| {
                laws.connection_outage(Scheme::Fuj, s.p_s * jitter(i), s.p_j, s.zeta, 8.0)
            }),
        ),
        (
            "connection_outage GJT",
            5_000,
            Box::new(|i| {
                laws.connection_outage(Scheme::Gjt, s.p_s * jitter(i), s.p_j, s.zeta, 1.0)
            }),
        ),
        (
            "connection_rate_quantile FUJ",
            20_000,
            Box::new(|i| {
                laws.connection_rate_quantile(Scheme::Fuj, s.p_s * jitter(i), s.p_j, s.zeta, eps)
            }),
        ),
        (
            "connection_rate_quantile GJT",
            500,
            Box::new(|i| {
                laws.connection_rate_quantile(Scheme::Gjt, s.p_s * jitter(i), s.p_j, s.zeta, eps)
            }),
        ),
        (
            "worst_eve (per position)",
            200_000,
            Box::new(|i| {
                om.worst_eve(s.q_s * jitter(i), s.q_j)
                    .discs()
                    .next()
                    .unwrap()
                    .source_los_range
                    .0
            }),
        ),
        (
            "WorstEve::outage FUJ",
            5_000,
            Box::new(|i| {
                worst
                    .outage(Scheme::Fuj, s.p_s * jitter(i), s.p_j, 1.0)
                    .probability
            }),
        ),
        (
            "WorstEve::outage WoJ",
            100_000,
            Box::new(|i| {
                worst
                    .outage(Scheme::Woj, s.p_s * jitter(i), s.p_j, 1.0)
                    .probability
            }),
        ),
        (
            "WorstEve::rate_quantile FUJ",
            500,
            Box::new(|i| worst.rate_quantile(Scheme::Fuj, s.p_s * jitter(i), s.p_j, eps)),
        ),
        (
            "WorstEve::rate_quantile GJT",
            500,
            Box::new(|i| worst.rate_quantile(Scheme::Gjt, s.p_s * jitter(i), s.p_j, eps)),
        ),
        (
            "WorstEve::rate_quantile WoJ",
            20_000,
            Box::new(|i| worst.rate_quantile(Scheme::Woj, s.p_s * jitter(i), s.p_j, eps)),
        ),
        (
            "eh_outage FUJ",
            5_000,
            Box::new(|i| laws.eh_outage(Scheme::Fuj, s.p_s * jitter(i), s.p_j, s.zeta)),
        ),
        (
            "eh_outage WoJ",
            100_000,
            Box::new(|i| laws.eh_outage(Scheme::Woj, s.p_s * jitter(i), s.p_j, s.zeta)),
        ),
        (
            "received_power_quantile_mw FUJ",
            500,
            Box::new(|i| {
                laws.received_power_quantile_mw(Scheme::Fuj, s.p_s * jitter(i), s.p_j, eps)
            }),
        ),
        (
            "received_power_quantile_mw WoJ",
            20_000,
            Box::new(|i| {
                laws.received_power_quantile_mw(Scheme::Woj, s.p_s * jitter(i), s.p_j, eps)
            }),
        ),
        (
            "eve_outage_uniform FUJ",
            20,
            Box::new(|i| {
                om.eve_outage_uniform(
                    Scheme::Fuj,
                    &SlotDesign {
                        p_s: s.p_s * jitter(i),
                        ..s
                    },
                    1.0,
                )
            }),
        ),
    ];
    println!("| function | calls per loop | median per call (us) |");
    println!("|---|---|---|");
    for (name, calls, f) in rows {
        let t = per_call(reps, calls, f);
        println!("| {name} | {calls} | {:.3} |", t * 1e6);
    }
}
