//! Shared fixtures: the test missions and a seeded sampler of random feasible designs.

use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use uavsim::audit::audit;
use uavsim::geom::Vec2;
use uavsim::mission::{Mission, Override};
use uavsim::plan::baseline::baseline_route;
use uavsim::{Design, Scheme};

/// The paper's mission with `--set`-style overrides.
pub fn mission(sets: &[&str]) -> Mission {
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    Mission::load(None, &overrides).unwrap()
}

/// The missions the property tests run on: paper.toml and variants.
pub fn missions() -> Vec<(&'static str, Mission)> {
    vec![
        ("paper", mission(&[])),
        (
            "eve closer to D",
            mission(&["geometry.eve_estimate=[1.0, 0.0]"]),
        ),
        ("alpha = 3", mission(&["link.path_loss_exponent=3.0"])),
        ("wider disc", mission(&["geometry.eve_radius=0.6"])),
        ("N = 50", mission(&["time.slots=50"])),
    ]
}

/// A generator seeded by (seed, stream): the same draws whatever the test order or threads.
pub fn rng(seed: u64, stream: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ stream)
}

fn random_in_disc(rng: &mut ChaCha8Rng, center: Vec2, radius: f64) -> Vec2 {
    loop {
        let p = Vec2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        if p.norm() <= 1.0 {
            return center + p * radius;
        }
    }
}

/// Random powers: per slot uniform in (0.1, 1) times the peak, scaled to a random fraction
/// (0.6 to 1) of the budget.
fn random_powers(rng: &mut ChaCha8Rng, n: usize, average: f64, peak: f64) -> Vec<f64> {
    let mut p: Vec<f64> = (0..n).map(|_| rng.random_range(0.1..1.0) * peak).collect();
    let mean = p.iter().sum::<f64>() / n as f64;
    let target = average * rng.random_range(0.6..1.0);
    if mean > target {
        for v in &mut p {
            *v *= target / mean;
        }
    }
    p
}

/// A random design of `scheme` that passes the audit: routes that fly toward random hover
/// points (at a random speed up to V_max) and land, random powers within budget and peak, and
/// zeta a random fraction of its EH-tight value (exactly tight in some slots).
pub fn random_design(mission: &Mission, scheme: Scheme, rng: &mut ChaCha8Rng) -> Design {
    // The planning equivalent: harvest linear in the powers (the mission's own where it is).
    let link = mission.link_model().planning_equivalent();
    let n = mission.time.slots;
    let g = &mission.geometry;
    for _attempt in 0..1000 {
        let route = |rng: &mut ChaCha8Rng, start: Vec2, end: Vec2| {
            let hover = random_in_disc(rng, g.destination, 0.9 * g.zone_radius);
            let need = (end - start).norm() / n as f64;
            let step = (mission.step() * rng.random_range(0.7..1.0)).max(need * 1.0001);
            let step = step.min(mission.step());
            baseline_route(start, hover, end, n, step)
        };
        let q_s = route(rng, mission.source.start, mission.source.end);
        let q_j = route(rng, mission.jammer.start, mission.jammer.end);
        let p_j_mw = if scheme.has_jammer() {
            random_powers(
                rng,
                n,
                mission.jammer.average_power_mw,
                mission.jammer.peak_power_mw,
            )
        } else {
            vec![0.0; n]
        };
        // The source power EH needs at zeta = 0 given the jammer's, then a random share of
        // what the budget leaves.
        let lower: Vec<f64> = (0..n)
            .map(|i| {
                let h_sd = link.gain_to_destination(q_s[i]);
                let h_jd = link.gain_to_destination(q_j[i]);
                let rest = link.harvested_from_gains(scheme, 0.0, p_j_mw[i], 0.0, h_sd, h_jd);
                let per = link.harvested_from_gains(scheme, 1.0, p_j_mw[i], 0.0, h_sd, h_jd) - rest;
                ((link.eh_threshold_mw - rest) / per).max(0.0) * 1.0001
            })
            .collect();
        let peak = mission.source.peak_power_mw;
        let budget = n as f64 * mission.source.average_power_mw * rng.random_range(0.7..1.0);
        let left = budget - lower.iter().sum::<f64>();
        if lower.iter().any(|&l| l > peak) || left < 0.0 {
            continue;
        }
        let extra = random_powers(rng, n, 1.0, 1.0);
        let scale = left / extra.iter().sum::<f64>();
        let p_s_mw: Vec<f64> = lower
            .iter()
            .zip(&extra)
            .map(|(l, e)| (l + e * scale).min(peak))
            .collect();
        let mut design = Design::new(p_s_mw, p_j_mw, vec![0.0; n], q_s, q_j);
        design.set_eh_tight_psr(&link, scheme);
        for z in design.zeta_mut() {
            if !rng.random_bool(0.3) {
                *z *= rng.random_range(0.0..1.0);
            }
        }
        if audit(mission, scheme, &design).max_violation <= 1e-12 {
            return design;
        }
    }
    panic!(
        "no feasible random design found for {scheme} on {}",
        mission.name
    );
}

/// `design` with its source route replaced.
pub fn with_q_s(design: &Design, q_s: Vec<Vec2>) -> Design {
    let mut d = design.clone();
    d.q_s_mut().copy_from_slice(&q_s);
    d
}

/// `design` with its jammer route replaced.
pub fn with_q_j(design: &Design, q_j: Vec<Vec2>) -> Design {
    let mut d = design.clone();
    d.q_j_mut().copy_from_slice(&q_j);
    d
}

/// A random perturbation of `route` (slot 0 kept), each slot moved by up to `size`.
pub fn perturb(route: &[Vec2], size: f64, rng: &mut ChaCha8Rng) -> Vec<Vec2> {
    route
        .iter()
        .enumerate()
        .map(|(n, &q)| {
            if n == 0 {
                q
            } else {
                q + Vec2::new(rng.random_range(-size..size), rng.random_range(-size..size))
            }
        })
        .collect()
}
