//! The floor under every plan's EH outage (`uavsim::plan::eh_floor`, docs/outage.md, "The EH
//! floor"): never above the exact EH outage of any feasible design, and what the refusal of an
//! EH target says with it.

use crate::planner::common::{mission, random_design, rng};
use uavsim::channel::outage::OutageModel;
use uavsim::channel::ChannelMode;
use uavsim::mission::{Method, Mission};
use uavsim::plan::eh_floor::eh_outage_floor;
use uavsim::plan::{plan_schemes, Planning};
use uavsim::{Design, Scheme};

/// The exact EH outage share of `design`: the mean over its slots of `P(E_H < Psi_H)` at its
/// own powers, zeta and positions.
fn exact_eh_outage(model: &OutageModel, scheme: Scheme, design: &Design) -> f64 {
    let total: f64 = design
        .slot_iter()
        .map(|s| {
            model
                .slot_laws(s.q_s, s.q_j)
                .eh_outage(scheme, s.p_s, s.p_j, s.zeta)
        })
        .sum();
    total / design.slots() as f64
}

/// On the paper mission and two variants, per scheme, the floor is at or under the exact EH
/// outage of every planner's plan, of 20 random feasible designs and of those designs with
/// zeta = 0 (all power harvested, the floor's own case), and above 0.
#[test]
fn the_floor_is_under_every_designs_eh_outage() {
    let missions: [(&str, Mission); 3] = [
        ("paper", mission(&[])),
        ("alpha3", mission(&["link.path_loss_exponent=3.0"])),
        ("eve_moved", mission(&["geometry.eve_estimate=[0.8, 0.0]"])),
    ];
    for (k, (name, m)) in missions.iter().enumerate() {
        let planning = Planning::nominal(m);
        let model = OutageModel::new(m, &planning.link, ChannelMode::Stochastic);
        for &scheme in Scheme::all() {
            let floor = eh_outage_floor(&planning, &model, scheme);
            assert!(floor > 0.0, "{name} {scheme}: floor {floor}");
            let mut designs: Vec<(String, Design)> = [Method::Baseline, Method::EhAware]
                .iter()
                .map(|&method| {
                    let plan = plan_schemes(m, &[scheme], method).unwrap().remove(0);
                    (method.to_string(), plan.design)
                })
                .collect();
            let mut r = rng(23, k as u64 * 3 + scheme as u64);
            for i in 0..20 {
                let d = random_design(m, scheme, &mut r);
                let mut harvest_all = d.clone();
                harvest_all.zeta_mut().iter_mut().for_each(|z| *z = 0.0);
                designs.push((format!("random {i}"), d));
                designs.push((format!("random {i}, zeta = 0"), harvest_all));
            }
            let mut least = f64::INFINITY;
            for (what, d) in &designs {
                let outage = exact_eh_outage(&model, scheme, d);
                least = least.min(outage);
                assert!(
                    floor <= outage + 1e-12,
                    "{name} {scheme} {what}: EH outage {outage} under the floor {floor}"
                );
            }
            println!(
                "{name} {scheme}: floor {floor:.4}, least EH outage of the designs {least:.4}"
            );
        }
    }
}

/// The paper mission flown with feedback at EH 10 %: WoJ's refusal says no plan can reach it
/// (its floor is above 10 %, and under the smallest target the planner reaches); GJT meets it
/// (with the baseline candidate), at an EH outage at or above its floor.
#[test]
fn an_eh_refusal_says_whether_any_plan_could_meet_the_target() {
    let m = mission(&[
        "simulation.rates=\"feedback\"",
        "planner.secrecy_outage_max=0.05",
        "planner.eh_outage_max=0.10",
    ]);
    let planning = Planning::nominal(&m);
    let model = OutageModel::new(&m, &planning.link, ChannelMode::Stochastic);
    let woj_floor = eh_outage_floor(&planning, &model, Scheme::Woj);
    let e = uavsim::plan::plan_scheme(&m, Scheme::Woj, Method::EhAware).expect_err("refused");
    let reached = match &e {
        uavsim::error::Error::Infeasible(i) => i.reachable.expect("the smallest target"),
        other => panic!("WoJ: {other}"),
    };
    let text = e.to_string();
    println!("WoJ: floor {woj_floor:.4}, reached {reached}: {text}");
    assert!(
        woj_floor > 0.10 && woj_floor <= reached,
        "WoJ: floor {woj_floor}, reached {reached}"
    );
    let says = format!("no plan can: even at peak power in every slot, each UAV at its reachable point nearest D, the EH outage is at least {woj_floor:.4}");
    assert!(text.contains(&says), "WoJ: {text}");

    let gjt_floor = eh_outage_floor(&planning, &model, Scheme::Gjt);
    let plan =
        uavsim::plan::plan_scheme(&m, Scheme::Gjt, Method::EhAware).expect("GJT meets EH 10 %");
    let r = plan.reliability.expect("a plan with targets");
    println!(
        "GJT: floor {gjt_floor:.4}, planned EH outage {:.4} ({})",
        r.eh_outage, r.candidate
    );
    assert!(
        gjt_floor <= r.eh_outage && r.eh_outage <= 0.10,
        "GJT: floor {gjt_floor}, plan {}",
        r.eh_outage
    );
}
