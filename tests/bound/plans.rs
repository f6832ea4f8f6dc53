//! The bound against every feasible design the project makes: all three planners on three
//! missions, random feasible designs and the yardstick's stored plans (docs/planner.md's table).

use super::common::{mission, random_design, rng};
use super::{light_options, PLAN_SLACK_BPS_HZ};
use uavsim::audit::audit;
use uavsim::bound::{gap, scheme_bound};
use uavsim::mission::{Method, Mission, Override};
use uavsim::plan::plan_schemes;
use uavsim::plan::Planning;
use uavsim::{Design, Scheme};

const RESULTS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tools/yardstick/results");
const YARDSTICK: [&str; 5] = ["paper", "eve_close", "radius05", "alpha3", "n300"];

fn bounds(m: &Mission) -> Vec<(Scheme, f64)> {
    Scheme::all()
        .iter()
        .map(|&s| {
            (
                s,
                scheme_bound(&uavsim::plan::Planning::nominal(m), s, &light_options())
                    .upper_bound_bps_hz,
            )
        })
        .collect()
}

fn assert_below(what: &str, scheme: Scheme, upper: f64, asr: f64) {
    eprintln!(
        "{what} {scheme}: ASR {asr:.5} bound {upper:.5} (gap {:.3} %)",
        100.0 * gap(upper, asr)
    );
    assert!(
        asr <= upper + PLAN_SLACK_BPS_HZ,
        "{what} {scheme}: ASR {asr} above the certified bound {upper}"
    );
}

#[test]
fn bound_is_at_or_above_every_planner_and_random_designs() {
    let missions = [
        ("paper", mission(&[])),
        (
            "eve closer to D",
            mission(&["geometry.eve_estimate=[1.0, 0.0]"]),
        ),
        ("nonlinear-eh", nonlinear_eh()),
        ("two-eves", two_eves()),
    ];
    for (k, (name, m)) in missions.iter().enumerate() {
        let upper = bounds(m);
        for method in [Method::Baseline, Method::Paper, Method::EhAware] {
            for plan in plan_schemes(m, Scheme::all(), method).unwrap() {
                // The baseline is not optimised: on nonlinear-eh WoJ's source alone, at its
                // average power, falls short of EH in some slots. An infeasible design is
                // no design the bound must lie above; every optimised plan must be feasible.
                if method == Method::Baseline && !plan.audit.passes(1e-6) {
                    eprintln!(
                        "{name} baseline {}: infeasible (violation {:.3e}), not compared",
                        plan.scheme, plan.audit.max_violation
                    );
                    continue;
                }
                assert!(plan.audit.passes(1e-6), "{name} {method} {}", plan.scheme);
                let u = upper.iter().find(|(s, _)| *s == plan.scheme).unwrap().1;
                assert_below(&format!("{name} {method}"), plan.scheme, u, plan.asr_bps_hz);
            }
        }
        let link = m.link_model();
        for &(scheme, u) in &upper {
            let mut r = rng(19, k as u64 * 3 + scheme as u64);
            for _ in 0..20 {
                let d = random_design(m, scheme, &mut r);
                assert!(audit(m, scheme, &d).passes(1e-9));
                let asr = d.asr(&link, scheme);
                assert!(
                    asr <= u + 1e-12,
                    "{name} {scheme}: random design {asr} > {u}"
                );
            }
        }
    }
}

/// missions/two-eves.toml: two eavesdroppers.
fn two_eves() -> Mission {
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("missions/two-eves.toml");
    Mission::load(Some(&file), &[]).expect("missions/two-eves.toml loads")
}

/// missions/nonlinear-eh.toml: the logistic harvester.
fn nonlinear_eh() -> Mission {
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("missions/nonlinear-eh.toml");
    Mission::load(Some(&file), &[]).expect("missions/nonlinear-eh.toml loads")
}

/// A stored plan as a design; WoJ's stored plan has no jammer route (the jammer stays silent),
/// so it flies the baseline's.
fn yardstick_design(m: &Mission, scheme: Scheme, s: &serde_json::Value) -> Design {
    let list = |k: &str| -> Vec<f64> {
        s[k].as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect()
    };
    let route = |k: &str| -> Vec<uavsim::geom::Vec2> {
        s[k].as_array()
            .unwrap()
            .iter()
            .map(|p| uavsim::geom::Vec2::new(p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
            .collect()
    };
    let q_j = if s["q_j"].is_null() {
        uavsim::plan::baseline(&Planning::nominal(m), scheme)
            .q_j()
            .to_vec()
    } else {
        route("q_j")
    };
    Design::new(
        list("p_s_mw"),
        list("p_j_mw"),
        list("zeta"),
        route("q_s"),
        q_j,
    )
}

#[test]
fn bound_is_at_or_above_the_yardstick_stored_plans() {
    for name in YARDSTICK {
        let path = format!("{RESULTS}/{name}.json");
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
        let ys: serde_json::Value = serde_json::from_str(&text).unwrap();
        let overrides: Vec<Override> = ys["overrides"]
            .as_array()
            .unwrap()
            .iter()
            .map(|o| Override::parse(o.as_str().unwrap()).unwrap())
            .collect();
        let m = Mission::load(None, &overrides).unwrap();
        let link = m.link_model();
        for (scheme, upper) in bounds(&m) {
            let y = ys["schemes"]
                .as_array()
                .unwrap()
                .iter()
                .find(|s| s["scheme"] == scheme.name())
                .unwrap_or_else(|| panic!("{path}: no {scheme}"));
            let design = yardstick_design(&m, scheme, y);
            let a = audit(&m, scheme, &design);
            assert!(a.passes(1e-6), "{name} {scheme}: {}", a.max_violation);
            let asr = design.asr(&link, scheme);
            assert!((asr - y["best_asr_bps_hz"].as_f64().unwrap()).abs() < 1e-6);
            assert_below(&format!("yardstick {name}"), scheme, upper, asr);
        }
    }
}

#[test]
fn bound_is_the_same_on_one_and_two_threads() {
    let m = mission(&["time.slots=30"]);
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            Scheme::all()
                .iter()
                .map(|&s| {
                    let b = scheme_bound(&uavsim::plan::Planning::nominal(&m), s, &light_options());
                    (
                        b.upper_bound_bps_hz.to_bits(),
                        b.lambda_s.to_bits(),
                        b.lambda_j.to_bits(),
                    )
                })
                .collect::<Vec<_>>()
        })
    };
    assert_eq!(on(1), on(2));
}

/// The second pass (capped inner problems solved again with more cells): with a first pass
/// small enough to cap nearly every slot and a pass forced on, the bound falls, stays at or
/// above GJT's eh-aware plan, and the second pass reports what it re-solved.
#[test]
fn second_pass_tightens_the_bound_and_stays_above_the_plan() {
    let m = mission(&["time.slots=30", "geometry.eve_estimate=[0.8, 0.0]"]);
    let planning = uavsim::plan::Planning::nominal(&m);
    let mut first_only = light_options();
    first_only.fine.max_cells = 2_000;
    let with_second = uavsim::bound::prices::SearchOptions {
        refine: Some(uavsim::bound::prices::Refinement {
            cost_share_above: 0.0,
            max_cells: 20_000,
        }),
        ..first_only
    };
    let plan = plan_schemes(&m, &[Scheme::Gjt], Method::EhAware)
        .unwrap()
        .remove(0);
    let one = scheme_bound(&planning, Scheme::Gjt, &first_only);
    let two = scheme_bound(&planning, Scheme::Gjt, &with_second);
    eprintln!(
        "GJT, N = 30, E at [0.8, 0]: plan {:.5}, first pass {:.5}, with the second {:.5}",
        plan.asr_bps_hz, one.upper_bound_bps_hz, two.upper_bound_bps_hz
    );
    assert!(
        two.upper_bound_bps_hz < one.upper_bound_bps_hz,
        "the second pass did not tighten: {} vs {}",
        two.upper_bound_bps_hz,
        one.upper_bound_bps_hz
    );
    assert_below(
        "second pass",
        Scheme::Gjt,
        two.upper_bound_bps_hz,
        plan.asr_bps_hz,
    );
    let row = uavsim::bound::report::BoundRow::new(&two, &plan);
    assert!(
        row.cap_note().contains("a second pass gave"),
        "{}",
        row.cap_note()
    );
}
