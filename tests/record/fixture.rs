//! Test and benchmark fixtures for the recorders: the paper mission planned with the baseline
//! method, and flown runs built from the link model under the MEAN channel at a uniformly drawn
//! true eavesdropper. These are not the simulator (no fading, LoS states are fair coin flips):
//! they only give the recorders realistic, seeded per-slot records to write.

use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use uavsim::geom::Vec2;
use uavsim::link::{RateModel, Scheme};
use uavsim::mission::Method;
use uavsim::mission::{Mission, Override};
use uavsim::plan::plan_scheme;
use uavsim::plan_file::PlanFile;
use uavsim::sim::flight::{evaluate_slot, FlownRun, LinkLos, RealisedGains};

/// The embedded paper mission with `planner.method = "baseline"` and `overrides` on top.
pub fn paper_mission(overrides: &[&str]) -> Mission {
    let mut all = vec![Override::parse("planner.method=\"baseline\"").unwrap()];
    all.extend(overrides.iter().map(|s| Override::parse(s).unwrap()));
    Mission::load(None, &all).expect("the paper mission with overrides is valid")
}

/// All three schemes of `mission`, planned with the baseline method.
pub fn baseline_plan(mission: &Mission) -> PlanFile {
    let schemes = Scheme::all()
        .iter()
        .map(|&s| plan_scheme(mission, s, Method::Baseline).unwrap())
        .collect();
    let mut plan = PlanFile::new(mission.clone(), schemes);
    // Wall-clock planning times differ run to run; zero them so the fixture is deterministic.
    for s in &mut plan.schemes {
        s.plan_seconds = 0.0;
        for h in &mut s.history {
            h.seconds = 0.0;
        }
    }
    plan
}

/// `runs_per_scheme` runs of every planned scheme (seeded by the mission seed and the run).
pub fn mean_channel_runs(plan: &PlanFile, runs_per_scheme: usize) -> Vec<FlownRun> {
    let m = &plan.mission;
    let link = m.link_model();
    let mut out = Vec::new();
    for s in &plan.schemes {
        for run in 0..runs_per_scheme {
            let mut rng = ChaCha8Rng::seed_from_u64(
                m.simulation
                    .seed
                    .wrapping_add((run as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15)),
            );
            // Uniform in the disc: radius R_E sqrt(u), angle 2 pi v.
            let r = m.geometry.eve_radius.unwrap() * rng.random::<f64>().sqrt();
            let a = std::f64::consts::TAU * rng.random::<f64>();
            let w_e = m.geometry.eve_estimate.unwrap() + Vec2::new(r * a.cos(), r * a.sin());
            let codes = s.codes();
            let slots = (0..m.time.slots)
                .map(|n| {
                    let d = s.design.slot(n);
                    let (h_sd, h_jd) = link.gains_to_destination(&d);
                    let gains = RealisedGains {
                        source_destination: h_sd,
                        jammer_destination: h_jd,
                        source_eve: link.mean_gain(d.q_s, w_e),
                        jammer_eve: link.mean_gain(d.q_j, w_e),
                        los: LinkLos {
                            source_destination: rng.random_bool(0.5),
                            jammer_destination: rng.random_bool(0.5),
                            source_eve: rng.random_bool(0.5),
                            jammer_eve: rng.random_bool(0.5),
                        },
                        ..Default::default()
                    };
                    let fixed = RateModel::Fixed;
                    evaluate_slot(&link, s.scheme, n, &d, &gains, &codes[n], fixed)
                })
                .collect();
            out.push(FlownRun {
                scheme: s.scheme,
                run,
                eve_position: w_e,
                other_eve_positions: Vec::new(),
                slots,
            });
        }
    }
    out
}
