//! Several eavesdroppers (docs/model.md section 12): the mission format, the properties a
//! worst case over discs must have in every planner and in the bound, and the simulator's
//! outages against an independent count.

use crate::bound::light_options;
use uavsim::bound::scheme_bound;
use uavsim::channel::outage::OutageModel;
use uavsim::channel::{Channel, ChannelMode};
use uavsim::geom::Vec2;
use uavsim::link::{RateModel, Scheme};
use uavsim::mission::{Method, Mission, PAPER_MISSION_TOML};
use uavsim::plan::{plan_scheme, Planning};
use uavsim::sim::flight::{draw_eve_positions, run_rng, Flight};
use uavsim::sim::montecarlo::slot_secrecy_outage;

/// The paper's one disc.
const PAPER_DISC: ([f64; 2], f64) = ([1.875, 0.0], 0.3);
/// A disc far from every route: its eavesdropper's rate is below 1e-10 bits/s/Hz everywhere.
const FAR_DISC: ([f64; 2], f64) = ([1.0e5, 1.0e5], 0.3);

/// The paper mission with its eavesdroppers given as `[[eavesdropper]]` entries.
fn paper_with_discs(discs: &[([f64; 2], f64)]) -> String {
    let single = "eve_estimate = [1.875, 0.0]\neve_radius = 0.3\n";
    assert!(PAPER_MISSION_TOML.contains(single));
    let mut text = PAPER_MISSION_TOML.replace(single, "");
    for ([x, y], r) in discs {
        text.push_str(&format!(
            "\n[[eavesdropper]]\nestimate = [{x:?}, {y:?}]\nradius = {r:?}\n"
        ));
    }
    text
}

fn load(text: &str) -> Mission {
    Mission::from_toml_str(text, "test.toml", &[]).unwrap_or_else(|e| panic!("{e}"))
}

fn two_eves() -> Mission {
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("missions/two-eves.toml");
    Mission::load(Some(&file), &[]).expect("missions/two-eves.toml loads")
}

/// The planned ASR of every scheme (bits/s/Hz).
fn planned(m: &Mission, method: Method) -> Vec<f64> {
    Scheme::all()
        .iter()
        .map(|&s| plan_scheme(m, s, method).unwrap().asr_bps_hz)
        .collect()
}

/// The light bound of every scheme (bits/s/Hz).
fn bounds(m: &Mission) -> Vec<f64> {
    Scheme::all()
        .iter()
        .map(|&s| scheme_bound(&Planning::nominal(m), s, &light_options()).upper_bound_bps_hz)
        .collect()
}

/// Each inconsistent eavesdropper list is refused naming the key, the value and the rule.
#[test]
fn inconsistent_eavesdroppers_are_refused() {
    let one = "eve_estimate = [1.875, 0.0]\neve_radius = 0.3\n";
    let both =
        format!("{PAPER_MISSION_TOML}\n[[eavesdropper]]\nestimate = [0.0, 1.0]\nradius = 0.2\n");
    let nine = paper_with_discs(&[PAPER_DISC; 9]);
    let cases = [
        (both, "geometry.eve_estimate", "not also in geometry"),
        (
            PAPER_MISSION_TOML.replace(one, ""),
            "geometry.eve_estimate = (missing)",
            "this key is required",
        ),
        (
            paper_with_discs(&[PAPER_DISC, ([0.0, 1.0], -0.1)]),
            "eavesdropper[1].radius",
            ">= 0",
        ),
        (
            paper_with_discs(&[PAPER_DISC, ([0.0, 1.0], 3.75)]),
            "eavesdropper[1].radius",
            "smaller than the flying zone",
        ),
        (nine, "eavesdropper", "1 to 8"),
        (
            paper_with_discs(&[PAPER_DISC]).replace("radius = 0.3", "radiu = 0.3"),
            "eavesdropper[0].radius",
            "the table has eavesdropper[0].radiu, is it misspelt?",
        ),
    ];
    for (text, key, rule) in cases {
        let e = Mission::from_toml_str(&text, "test.toml", &[])
            .expect_err(key)
            .to_string();
        assert!(e.contains("test.toml"), "{e}");
        assert!(e.contains(key), "{key}: {e}");
        assert!(e.contains(rule), "{key}: {e}");
    }
}

/// Two eavesdroppers with the same disc have the one eavesdropper's worst case in every slot,
/// so every planner plans exactly the one-eavesdropper plans and the bound is the same.
#[test]
fn two_identical_discs_plan_and_bound_as_one() {
    let one = Mission::paper();
    let twice = load(&paper_with_discs(&[PAPER_DISC, PAPER_DISC]));
    for method in [Method::EhAware, Method::Paper, Method::Baseline] {
        for &scheme in Scheme::all() {
            let a = plan_scheme(&one, scheme, method).unwrap();
            let b = plan_scheme(&twice, scheme, method).unwrap();
            assert_eq!(a.asr_bps_hz, b.asr_bps_hz, "{method} {scheme}");
            assert_eq!(a.design, b.design, "{method} {scheme}");
        }
    }
    assert_eq!(bounds(&one), bounds(&twice));
}

/// A second disc far from every route changes no plan (ASR within 1e-9) and no bound; with a
/// second disc that matters (missions/two-eves.toml), no planned ASR and no bound rises.
#[test]
fn a_far_disc_changes_nothing_and_a_near_one_never_helps() {
    let one = Mission::paper();
    let far = load(&paper_with_discs(&[PAPER_DISC, FAR_DISC]));
    let near = two_eves();
    for method in [Method::EhAware, Method::Paper, Method::Baseline] {
        let (p1, pf, pn) = (
            planned(&one, method),
            planned(&far, method),
            planned(&near, method),
        );
        for (k, &scheme) in Scheme::all().iter().enumerate() {
            println!(
                "{method} {scheme}: one {:.6}, far {:.6}, two-eves {:.6}",
                p1[k], pf[k], pn[k]
            );
            assert!((pf[k] - p1[k]).abs() <= 1e-9, "{method} {scheme}");
            assert!(pn[k] <= p1[k] + 1e-12, "{method} {scheme}");
        }
    }
    let (b1, bf, bn) = (bounds(&one), bounds(&far), bounds(&near));
    for (k, &scheme) in Scheme::all().iter().enumerate() {
        println!(
            "bound {scheme}: one {:.6}, far {:.6}, two-eves {:.6}",
            b1[k], bf[k], bn[k]
        );
        assert!((bf[k] - b1[k]).abs() <= 1e-9, "bound {scheme}");
        assert!(bn[k] <= b1[k] + 1e-9, "bound {scheme}");
    }
}

/// On missions/two-eves.toml the eh-aware planner beats Algorithm 1 generalised the same way
/// (the largest eavesdropper rate in every surrogate) in every scheme.
#[test]
fn eh_aware_beats_algorithm_1_with_two_eavesdroppers() {
    let m = two_eves();
    let ours = planned(&m, Method::EhAware);
    let paper = planned(&m, Method::Paper);
    for (k, &scheme) in Scheme::all().iter().enumerate() {
        println!(
            "{scheme}: eh-aware {:.4}, Algorithm 1 {:.4}",
            ours[k], paper[k]
        );
        assert!(ours[k] > paper[k], "{scheme}: {} vs {}", ours[k], paper[k]);
    }
}

/// The simulator's true eavesdroppers: one per disc, uniform in its own disc (mean at the
/// centre, mean squared distance R^2 / 2), and independent of each other.
#[test]
fn every_run_draws_one_eavesdropper_uniform_in_each_disc() {
    let m = two_eves();
    let link = m.link_model();
    let runs = 20_000;
    let mut sums = [[0.0; 3]; 2];
    let mut cross = 0.0;
    for r in 0..runs {
        let eves = draw_eve_positions(&link, &mut run_rng(3, r));
        assert_eq!(eves.len(), 2);
        let mut offsets = [Vec2::zeros(); 2];
        for (k, (e, disc)) in eves.iter().zip(link.eves.iter()).enumerate() {
            let off = e - disc.estimate;
            assert!(off.norm() <= disc.radius * (1.0 + 1e-12));
            sums[k][0] += off.x;
            sums[k][1] += off.y;
            sums[k][2] += off.norm_squared();
            offsets[k] = off;
        }
        cross += offsets[0].x * offsets[1].x;
    }
    let n = runs as f64;
    for (k, disc) in link.eves.iter().enumerate() {
        let r2 = disc.radius * disc.radius;
        // Var(x) = R^2 / 4: 5 standard errors of the mean.
        let se = (r2 / 4.0 / n).sqrt();
        assert!(
            (sums[k][0] / n).abs() < 5.0 * se,
            "disc {k}: x mean {}",
            sums[k][0] / n
        );
        assert!((sums[k][1] / n).abs() < 5.0 * se, "disc {k}: y mean");
        let mean_r2 = sums[k][2] / n;
        assert!(
            (mean_r2 - r2 / 2.0).abs() < 0.02 * r2,
            "disc {k}: {mean_r2} vs {}",
            r2 / 2.0
        );
    }
    let scale = link.eves[0].radius * link.eves[1].radius / 4.0;
    assert!(
        (cross / n).abs() < 5.0 * scale / n.sqrt(),
        "correlated: {}",
        cross / n
    );
}

/// The Monte Carlo's per-slot secrecy outage with two eavesdroppers (a slot leaks when either
/// decodes) against an independent computation: each eavesdropper's exact outage from a
/// mission with its disc alone, combined as independent events, `1 - (1 - p1)(1 - p2)`;
/// 4000 runs, every transmitting slot within 4 standard errors (plus 0.002).
#[test]
fn slot_secrecy_outages_are_those_of_independent_eavesdroppers() {
    let m = two_eves();
    let runs = 4000;
    let plan = plan_scheme(&m, Scheme::Fuj, Method::EhAware).unwrap();
    let channel = Channel::new(&m, ChannelMode::Stochastic);
    let flight = Flight::of_plan(&m, &plan, RateModel::Fixed, channel);
    let measured = slot_secrecy_outage(&flight, runs, 11);
    let alone = |disc: ([f64; 2], f64)| {
        let one = load(&paper_with_discs(&[disc]));
        OutageModel::new(&one, &one.link_model(), ChannelMode::Stochastic)
    };
    let discs: Vec<([f64; 2], f64)> = m
        .eve_discs()
        .iter()
        .map(|d| ([d.estimate.x, d.estimate.y], d.radius))
        .collect();
    let (first, second) = (alone(discs[0]), alone(discs[1]));
    let codes = plan.codes();
    let (mut checked, mut second_share) = (0, 0.0);
    for (n, got) in measured.iter().enumerate() {
        let Some(got) = *got else { continue };
        let s = plan.design.slot(n);
        let threshold = codes[n].redundancy_bps_hz();
        let p1 = first.eve_outage_uniform(Scheme::Fuj, &s, threshold);
        let p2 = second.eve_outage_uniform(Scheme::Fuj, &s, threshold);
        let want = 1.0 - (1.0 - p1) * (1.0 - p2);
        let se = (want * (1.0 - want) / runs as f64).sqrt();
        assert!(
            (got - want).abs() <= 4.0 * se + 0.002,
            "slot {n}: measured {got}, independent {want} (p1 {p1}, p2 {p2})"
        );
        checked += 1;
        second_share += p2;
    }
    println!(
        "{checked} transmitting slots; mean second-eavesdropper outage {:.4}",
        second_share / checked as f64
    );
    assert!(checked >= 10, "{checked} transmitting slots");
    assert!(
        second_share / checked as f64 > 0.01,
        "the second eavesdropper should matter"
    );
}
