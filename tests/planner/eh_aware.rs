//! The `eh-aware` method (src/plan/eh_aware/mod.rs): its plans pass the audit and beat both the
//! baseline and Algorithm 1 on paper.toml and two variants; its history never lowers the true
//! ASR within a start; zeta is eliminated consistently with the link model; the power step's
//! dual allocation meets both budgets, and its hull reduction keeps every price's maximiser.
//! The joint step and the mode search are tested in `joint.rs`.

use super::common::{mission, missions, random_design, rng};
use rand::RngExt;
use uavsim::mission::Method;
use uavsim::plan::context::Planning;
use uavsim::plan::eh_aware::power_step::{
    dual_allocate, eh_tight_slot_value, power_step, upper_hull, PowerCandidate,
};
use uavsim::plan::eh_aware::MIN_GAIN_BPS_HZ;
use uavsim::plan::plan_scheme;
use uavsim::plan_file::Block;
use uavsim::{audit::audit, Scheme};

/// The audit tolerance the issue asks of every plan.
const AUDIT: f64 = 1e-6;

#[test]
fn eh_aware_beats_baseline_and_paper_on_three_missions() {
    let cases = [
        ("paper", mission(&[])),
        ("eve closer", mission(&["geometry.eve_estimate=[0.8, 0.0]"])),
        ("wider disc", mission(&["geometry.eve_radius=0.5"])),
    ];
    for (name, m) in cases {
        let link = m.link_model();
        for &scheme in Scheme::all() {
            let base = plan_scheme(&m, scheme, Method::Baseline).unwrap();
            let paper = plan_scheme(&m, scheme, Method::Paper).unwrap();
            let eh = plan_scheme(&m, scheme, Method::EhAware).unwrap();
            assert_eq!(eh.method, Method::EhAware);
            assert!(
                eh.audit.max_violation <= AUDIT,
                "{name} {scheme}: {:?}",
                eh.audit.worst()
            );
            assert!(
                eh.asr_bps_hz >= paper.asr_bps_hz,
                "{name} {scheme}: below paper"
            );
            assert!(
                eh.asr_bps_hz >= base.asr_bps_hz,
                "{name} {scheme}: below baseline"
            );
            // The recorded ASR is the design's.
            assert!((eh.asr_bps_hz - eh.design.asr(&link, scheme)).abs() < 1e-12);
            // zeta is EH-tight in every slot (eliminated).
            for n in 0..eh.design.slots() {
                let z = link.eh_tight_psr(scheme, &eh.design.slot(n));
                assert!(
                    (eh.design.zeta()[n] - z).abs() < 1e-9,
                    "{name} {scheme} slot {n}"
                );
            }
            // History: starts begin with "init"; within a start accepted steps raise the ASR,
            // rejected ones keep it; the plan's ASR is the best accepted one.
            let h = &eh.history;
            assert_eq!(h[0].block, Block::Init);
            let mut last = h[0].asr_bps_hz;
            let mut best = last;
            for e in &h[1..] {
                if e.block == Block::Init {
                    last = e.asr_bps_hz;
                } else if e.accepted {
                    assert!(
                        e.asr_bps_hz > last + 0.5 * MIN_GAIN_BPS_HZ,
                        "{name} {scheme}: accepted step without gain"
                    );
                    last = e.asr_bps_hz;
                } else {
                    assert_eq!(e.asr_bps_hz, last, "{name} {scheme}: rejected step moved");
                    assert!(!e.note.is_empty());
                }
                best = best.max(last);
            }
            assert!((best - eh.asr_bps_hz).abs() < 1e-12, "{name} {scheme}");
        }
    }
}

#[test]
fn eliminated_zeta_matches_the_link_model() {
    for (name, m) in missions() {
        let link = m.link_model();
        for &scheme in Scheme::all() {
            let mut r = rng(41, scheme as u64);
            let d = random_design(&m, scheme, &mut r);
            for n in 0..d.slots() {
                let mut s = d.slot(n);
                let g = link.slot_gains(s.q_s, s.q_j);
                let (v, z) = link
                    .eh_tight_secrecy_from_gains(scheme, s.p_s, s.p_j, &g)
                    .expect("a feasible design meets EH");
                s.zeta = link.eh_tight_psr(scheme, &s);
                assert!((z - s.zeta).abs() < 1e-15, "{name} {scheme} slot {n}");
                assert!((v - link.smooth_secrecy_rate(scheme, &s)).abs() < 1e-12);
                assert!(link.harvested_power(scheme, &s) >= link.eh_threshold_mw * (1.0 - 1e-12));
                let sv = eh_tight_slot_value(&link, scheme, s.p_s, s.p_j, &g).unwrap();
                assert_eq!(sv, v.max(0.0));
            }
            // Below the EH bound there is no value.
            let g = link.slot_gains(d.q_s()[0], d.q_j()[0]);
            assert!(link
                .eh_tight_secrecy_from_gains(scheme, 0.0, 0.0, &g)
                .is_none());
        }
    }
}

#[test]
fn dual_allocation_meets_the_budgets_and_picks_the_better_slot() {
    // Two slots, two candidates each: the budget allows one "expensive" pick; the slot where
    // it is worth more must get it.
    let c = |p_s, p_j, v| PowerCandidate {
        p_s_mw: p_s,
        p_j_mw: p_j,
        value_bps_hz: v,
    };
    let cands = vec![
        vec![c(0.1, 0.5, 0.0), c(1.0, 0.1, 2.0)],
        vec![c(0.1, 0.5, 0.0), c(1.0, 0.1, 3.0)],
    ];
    let pick = dual_allocate(&cands, 1.2, 1.0).unwrap();
    assert_eq!(pick, vec![0, 1]);
    // Budgets that no choice meets.
    assert!(dual_allocate(&cands, 0.1, 1.0).is_none());
    // On random designs the power step keeps both budgets, the peaks and EH.
    for (name, m) in missions() {
        for &scheme in Scheme::all() {
            let mut r = rng(42, scheme as u64);
            let d = random_design(&m, scheme, &mut r);
            if let Some(p) = power_step(&Planning::nominal(&m), scheme, &d) {
                let a = audit(&m, scheme, &p);
                assert!(a.max_violation <= AUDIT, "{name} {scheme}: {:?}", a.worst());
            }
        }
    }
}

#[test]
fn upper_hull_keeps_every_price_maximiser() {
    // For any price lambda >= 0, max over the hull of y - lambda x equals max over all points.
    let mut r = rng(44, 0);
    for _ in 0..500 {
        let k = r.random_range(1..40usize);
        let pts: Vec<(f64, f64)> = (0..k)
            .map(|_| {
                // Some repeated x values, as on a grid.
                let x = (r.random_range(0..12u32) as f64) * 0.25;
                (x, r.random_range(-2.0..3.0))
            })
            .collect();
        let hull = upper_hull(&pts);
        assert!(!hull.is_empty());
        assert!(hull.windows(2).all(|w| pts[w[0]].0 < pts[w[1]].0));
        for lambda in [0.0, 0.01, 0.3, 1.0, 4.0, 100.0] {
            let all = pts
                .iter()
                .map(|p| p.1 - lambda * p.0)
                .fold(f64::NEG_INFINITY, f64::max);
            let on_hull = hull
                .iter()
                .map(|&i| pts[i].1 - lambda * pts[i].0)
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(
                (all - on_hull).abs() < 1e-12,
                "{lambda}: {all} vs {on_hull}"
            );
        }
    }
}

#[test]
fn eh_aware_is_the_default_method() {
    assert_eq!(Method::DEFAULT, Method::EhAware);
    assert_eq!(uavsim::Mission::paper().planner.method, Method::EhAware);
    let dir = std::env::temp_dir().join(format!("uavsim-eh-default-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("plan.json");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_uavsim"))
        .args(["plan", "--set", "time.slots=20", "--scheme", "woj", "-o"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("eh-aware"));
    let file = uavsim::plan_file::PlanFile::read(&path).unwrap();
    assert_eq!(file.schemes[0].method, Method::EhAware);
    assert!(file.schemes[0]
        .history
        .iter()
        .any(|h| h.block == Block::PowerStep));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A plan with its wall-clock fields set to 0, as JSON.
fn plan_without_seconds(plan: &uavsim::plan_file::SchemePlan) -> serde_json::Value {
    let mut v = serde_json::to_value(plan).unwrap();
    v["plan_seconds"] = 0.0.into();
    for h in v["history"].as_array_mut().unwrap() {
        h["seconds"] = 0.0.into();
    }
    v
}

#[test]
fn plans_and_histories_do_not_depend_on_the_thread_count() {
    // The starts climb side by side and the mode search runs its trials in groups of the
    // pool's size: GJT has both (four starts, boundaries between transmitting and
    // energy-only runs).
    let m = mission(&["time.slots=50"]);
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| plan_scheme(&m, Scheme::Gjt, Method::EhAware).unwrap())
    };
    let (one, three) = (on(1), on(3));
    assert!(
        one.history.iter().any(|e| e.block == Block::Mode),
        "the case must exercise the mode search"
    );
    assert!(
        one.history
            .iter()
            .filter(|e| e.block == Block::Init)
            .count()
            >= 3
    );
    assert_eq!(plan_without_seconds(&one), plan_without_seconds(&three));
}
