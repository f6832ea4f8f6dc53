//! Flying with channel feedback from D (`--rates feedback`, docs/feedback.md): the exact
//! predictions against closed forms and an independent quadrature, the Monte Carlo against
//! the predictions, the average channel's guarantee, and the same bytes on any thread count.

use super::mission_with;
use std::path::PathBuf;
use std::process::Command;
use uavsim::channel::outage::feedback::FeedbackSlot;
use uavsim::channel::outage::{Component, EveLaws, GainLaw, OutageModel, Shape, SlotLaws};
use uavsim::channel::{Channel, ChannelMode};
use uavsim::link::{EhOutagePolicy, LinkModel, RateModel, Scheme};
use uavsim::mission::{Method, Mission};
use uavsim::plan::feedback::quantile_margins;
use uavsim::plan::plan_scheme;
use uavsim::plan_file::FeedbackPrediction;
use uavsim::plan_file::SchemePlan;
use uavsim::sim::feedback::predict;
use uavsim::sim::flight::Flight;
use uavsim::sim::montecarlo::{simulate_flights, MonteCarloOptions, SchemeSummary};

/// Runs of the Monte Carlo comparisons (the 4000).
const RUNS: usize = 4000;
/// Outage agreement: within max(this, 3 standard errors).
const OUTAGE_FLOOR: f64 = 0.01;
/// Delivered ASR agreement: within max(this times the prediction, 3 standard errors).
const ASR_RELATIVE_FLOOR: f64 = 0.01;

/// `E_1(x)`, the exponential integral, x > 0: the power series below 1, the continued
/// fraction (modified Lentz) above (Numerical Recipes, `expint`).
fn e1(x: f64) -> f64 {
    const EULER: f64 = 0.577_215_664_901_532_9;
    if x <= 1.0 {
        let (mut sum, mut term) = (0.0, 1.0);
        for k in 1..200 {
            term *= -x / k as f64;
            sum += term / k as f64;
            if term.abs() < 1e-18 {
                break;
            }
        }
        -EULER - x.ln() - sum
    } else {
        let tiny = 1e-300;
        let mut b = x + 1.0;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..500 {
            let a = -((i * i) as f64);
            b += 2.0;
            d = 1.0 / (a * d + b);
            c = b + a / c;
            let del = c * d;
            h *= del;
            if (del - 1.0).abs() < 1e-16 {
                break;
            }
        }
        h * (-x).exp()
    }
}

/// A Rayleigh (NLoS, `P_LoS = 0`) law of mean `scale`.
fn rayleigh(scale: f64) -> GainLaw {
    let c = |weight| Component {
        weight,
        scale,
        shape: Shape::Exponential,
    };
    GainLaw {
        components: [c(0.0), c(1.0)],
    }
}

/// The paper mission's link model with the EH threshold `psi` (mW).
fn link_with_threshold(psi: f64) -> LinkModel {
    LinkModel {
        eh_threshold_mw: psi,
        ..Mission::paper().link_model()
    }
}

fn slot(scheme: Scheme, p_s: f64, p_j: f64, margin: f64) -> FeedbackSlot {
    FeedbackSlot {
        scheme,
        p_s,
        p_j,
        margin_bps_hz: margin,
        policy: EhOutagePolicy::HarvestFirst,
    }
}

/// MODEL section 10's closed form: WoJ, all links NLoS Rayleigh, a vanishing EH threshold.
#[test]
fn woj_rayleigh_matches_the_closed_form() {
    let link = link_with_threshold(1e-30);
    let n0 = link.noise_mw;
    let p_s = 1.0;
    for (g_m, g_e, eps) in [
        (1.0, 0.3, 0.05),
        (10.0, 1.0, 0.05),
        (300.0, 5.0, 0.01),
        (3e4, 40.0, 0.2),
    ] {
        let eve = EveLaws {
            link,
            source_eve: rayleigh(g_e * n0 / p_s),
            jammer_eve: rayleigh(1.0),
        };
        let r_e = eve.rate_quantile(Scheme::Woj, p_s, 0.0, eps);
        let r_closed = (1.0 - g_e * eps.ln()).log2();
        assert!((r_e - r_closed).abs() < 1e-8, "r_E {r_e} vs {r_closed}");
        let laws = SlotLaws {
            link,
            source_destination: rayleigh(g_m * n0 / p_s),
            jammer_destination: rayleigh(1.0),
        };
        let f = laws.feedback(&slot(Scheme::Woj, p_s, 0.0, r_closed));
        let t = r_closed.exp2();
        let rate = (1.0 / g_m).exp() * e1(t / g_m) / std::f64::consts::LN_2;
        let tx = (-(t - 1.0) / g_m).exp();
        println!(
            "g_M {g_m}, g_E {g_e}, eps {eps}: r_E {r_e:.6}, rate {:.10} vs {rate:.10}, tx {:.10} vs {tx:.10}",
            f.expected_rate_bps_hz, f.transmit_probability
        );
        assert!(
            (f.expected_rate_bps_hz - rate).abs() < 1e-8 * rate.max(1.0),
            "g_M {g_m}: expected rate {} vs closed form {rate}",
            f.expected_rate_bps_hz
        );
        assert!((f.transmit_probability - tx).abs() < 1e-9, "tx {tx}");
        assert!(f.eh_outage < 1e-12);
    }
}

/// Composite Simpson of `g` on `[a, b]` with `n` (even) intervals.
fn simpson(g: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    let inner: f64 = (1..n)
        .map(|i| g(a + h * i as f64) * if i % 2 == 1 { 4.0 } else { 2.0 })
        .sum();
    (g(a) + g(b) + inner) * h / 3.0
}

/// The 2-D expectation (jammer's fading at D) against the closed form integrated over the
/// J-D gain by Simpson's rule: GJT's interference, FUJ's cancelled jamming.
#[test]
fn jammed_schemes_match_the_closed_form_over_the_jammer_gain() {
    let link = link_with_threshold(1e-30);
    let n0 = link.noise_mw;
    let (p_s, p_j, r): (f64, f64, f64) = (1.5, 0.7, 1.3);
    let (c_x, c_y) = (50.0 * n0 / p_s, 20.0 * n0 / p_j);
    let laws = SlotLaws {
        link,
        source_destination: rayleigh(c_x),
        jammer_destination: rayleigh(c_y),
    };
    let t = r.exp2();
    // Given Y = c_y v: the WoJ closed form at the SINR scale g(v) = P_S c_x / (P_J c_y v + N0).
    let closed = |g: f64| (1.0 / g).exp() * e1(t / g) / std::f64::consts::LN_2;
    let over_v = |g_of_v: &dyn Fn(f64) -> f64| {
        simpson(|v| closed(g_of_v(v)) * (-v).exp(), 0.0, 60.0, 60_000)
    };
    let gjt = over_v(&|v| p_s * c_x / (p_j * c_y * v + n0));
    let fuj = closed(p_s * c_x / n0);
    for (scheme, want) in [(Scheme::Gjt, gjt), (Scheme::Fuj, fuj)] {
        let got = laws
            .feedback(&slot(scheme, p_s, p_j, r))
            .expected_rate_bps_hz;
        println!("{scheme}: {got:.10} vs {want:.10}");
        assert!((got - want).abs() < 1e-7, "{scheme}: {got} vs {want}");
    }
}

/// With a binding EH threshold (WoJ, Rayleigh): the rate written out here independently and
/// integrated by Simpson's rule, under both EH-outage policies.
#[test]
fn binding_eh_threshold_matches_an_independent_quadrature() {
    let link = link_with_threshold(0.01);
    let eta = link
        .harvester
        .linear_efficiency()
        .expect("the paper's harvester is linear");
    let (n0, psi) = (link.noise_mw, link.eh_threshold_mw);
    let (p_s, c, r): (f64, f64, f64) = (2.0, 0.008, 0.8);
    let laws = SlotLaws {
        link,
        source_destination: rayleigh(c),
        jammer_destination: rayleigh(1.0),
    };
    let rate_at = |x: f64, decode: bool| {
        let received = p_s * x + n0;
        let zeta = if eta * received >= psi {
            1.0 - psi / (eta * received)
        } else if decode {
            1.0
        } else {
            0.0
        };
        ((1.0 + zeta * p_s * x / n0).log2() - r).max(0.0)
    };
    let x_eh = (psi / eta - n0) / p_s;
    for (policy, decode) in [
        (EhOutagePolicy::HarvestFirst, false),
        (EhOutagePolicy::Decode, true),
    ] {
        // Simpson on each smooth piece: below and above the EH boundary, from the rate's kink.
        let kink = |lo: f64, hi: f64| {
            let (mut a, mut b) = (lo, hi);
            if rate_at(a * (1.0 + 1e-15), decode) > 0.0 {
                return a;
            }
            for _ in 0..200 {
                let m = 0.5 * (a + b);
                if rate_at(m, decode) > 0.0 {
                    b = m;
                } else {
                    a = m;
                }
            }
            b
        };
        let piece = |lo: f64, hi: f64| {
            let start = kink(lo, hi);
            let g = |x: f64| rate_at(x, decode) * (-x / c).exp() / c;
            let tx = (-start / c).exp() - (-hi / c).exp();
            (simpson(g, start, hi, 200_000), tx)
        };
        let above = piece(x_eh, 60.0 * c);
        let below = if decode {
            piece(0.0, x_eh * (1.0 - 1e-15))
        } else {
            (0.0, 0.0)
        };
        let f = laws.feedback(&FeedbackSlot {
            policy,
            ..slot(Scheme::Woj, p_s, 0.0, r)
        });
        let (want_rate, want_tx) = (above.0 + below.0, above.1 + below.1);
        println!(
            "{policy:?}: rate {:.10} vs {want_rate:.10}, tx {:.10} vs {want_tx:.10}, EH outage {:.6}",
            f.expected_rate_bps_hz, f.transmit_probability, f.eh_outage
        );
        assert!((f.expected_rate_bps_hz - want_rate).abs() < 1e-7);
        assert!((f.transmit_probability - want_tx).abs() < 1e-9);
        assert!((f.eh_outage - (1.0 - (-x_eh / c).exp())).abs() < 1e-12);
    }
}

/// The standard error of a measured mean (its 95% interval's half width / 1.96).
fn standard_error(ci95: [f64; 2]) -> f64 {
    (ci95[1] - ci95[0]) / (2.0 * 1.96)
}

/// One scheme's measured values against its predictions; returns a report line.
fn compare(label: &str, s: &SchemeSummary, p: &FeedbackPrediction) -> String {
    let d = &s.distributions;
    let asr_se = standard_error(d.asr_bps_hz.ci95);
    let eh_se = standard_error(d.eh_outage_probability.ci95);
    let sec_se = d
        .secrecy_outage_probability
        .as_ref()
        .map_or(0.0, |x| standard_error(x.ci95));
    let measured_sec = s.secrecy_outage_probability.unwrap_or(0.0);
    let line = format!(
        "{label} {}: delivered {:.4} (predicted {:.4}, se {:.4}), EH outage {:.4} ({:.4}), secrecy outage {:.4} ({:.4}; worst point {:.4}), conn. outage {:?}",
        s.scheme,
        s.realised_asr_mean_bps_hz,
        p.delivered_asr_bps_hz,
        asr_se,
        s.eh_outage_probability,
        p.eh_outage,
        measured_sec,
        p.secrecy_outage,
        p.secrecy_outage_worst,
        s.connection_outage_probability,
    );
    let asr_tol = (ASR_RELATIVE_FLOOR * p.delivered_asr_bps_hz).max(3.0 * asr_se);
    assert!(
        (s.realised_asr_mean_bps_hz - p.delivered_asr_bps_hz).abs() <= asr_tol,
        "{line}"
    );
    assert!(
        (s.eh_outage_probability - p.eh_outage).abs() <= OUTAGE_FLOOR.max(3.0 * eh_se),
        "{line}"
    );
    assert!(
        (measured_sec - p.secrecy_outage).abs() <= OUTAGE_FLOOR.max(3.0 * sec_se),
        "{line}"
    );
    assert!(p.secrecy_outage <= p.secrecy_outage_worst + 1e-12, "{line}");
    assert!(matches!(s.connection_outage_probability, Some(0.0) | None));
    line
}

/// The paper mission's nominal eh-aware plans.
fn nominal_plans(m: &Mission) -> Vec<SchemePlan> {
    Scheme::all()
        .iter()
        .map(|&s| plan_scheme(m, s, Method::EhAware).unwrap())
        .collect()
}

/// A rule that re-margins a plan (one margin per slot).
type MarginRule<'a> = &'a dyn Fn(&SchemePlan) -> Vec<f64>;

/// Fly `plans` with feedback (`rates`), their margins replaced by `margins` when given.
fn fly(
    m: &Mission,
    plans: &[SchemePlan],
    rates: RateModel,
    margins: Option<MarginRule>,
) -> Vec<(SchemeSummary, FeedbackPrediction)> {
    let channel = Channel::new(m, ChannelMode::Stochastic);
    let model = OutageModel {
        link: m.link_model(),
        channel,
    };
    let flights: Vec<_> = plans
        .iter()
        .map(|p| {
            let f = Flight::of_plan(m, p, rates, channel);
            let f = match margins {
                Some(rule) => f.with_eve_margins(&rule(p)),
                None => f,
            };
            (Some(p.method), f)
        })
        .collect();
    let options = MonteCarloOptions {
        runs: RUNS,
        seed: 2027,
        mode: ChannelMode::Stochastic,
        rates,
    };
    let mc = simulate_flights(m, &flights, options, false);
    mc.summary
        .schemes
        .into_iter()
        .zip(&flights)
        .map(|(s, (_, f))| (s, predict(&model, f).expect("a feedback flight")))
        .collect()
}

/// The first "Must show": today's nominal plans flown with feedback, at their nominal
/// margins (`I_E_max`) and re-margined at the worst-point 95 % quantile (baseline (b)): the
/// measured delivered ASR, EH and secrecy outages agree with the exact predictions.
#[test]
fn nominal_plans_flown_with_feedback_match_the_exact_predictions() {
    let m = Mission::paper();
    let plans = nominal_plans(&m);
    let model = OutageModel::new(&m, &m.link_model(), ChannelMode::Stochastic);
    let at_quantile = |p: &SchemePlan| quantile_margins(&model, p.scheme, &p.design, 0.05);
    let mut report = Vec::new();
    for (s, p) in fly(&m, &plans, RateModel::Feedback, None) {
        report.push(compare("nominal margin", &s, &p));
    }
    for (s, p) in fly(&m, &plans, RateModel::Feedback, Some(&at_quantile)) {
        report.push(compare("95% worst-point margin", &s, &p));
        // The worst-point margin bounds the outage at every point of the disc.
        assert!(
            p.secrecy_outage_worst <= 0.05 + 1e-9,
            "{}",
            report.last().unwrap()
        );
    }
    println!("{}", report.join("\n"));
}

/// The other EH-outage policy (D decodes with zeta = 1) against its predictions, and it sends
/// more often than harvest-first.
#[test]
fn decode_policy_matches_its_predictions() {
    let m = mission_with(&[]);
    let plans: Vec<SchemePlan> = [Scheme::Gjt, Scheme::Woj]
        .iter()
        .map(|&s| plan_scheme(&m, s, Method::EhAware).unwrap())
        .collect();
    let first = fly(&m, &plans, RateModel::Feedback, None);
    let decode = fly(&m, &plans, RateModel::FeedbackDecode, None);
    for ((_, harvest), (s, p)) in first.iter().zip(&decode) {
        println!("{}", compare("decode", s, p));
        assert_eq!(p.policy, EhOutagePolicy::Decode);
        assert!(p.transmitting_slots >= harvest.transmitting_slots);
        assert!((p.eh_outage - harvest.eh_outage).abs() < 1e-12);
    }
}

/// Under the average channel D's received power is the planned one: an EH-tight plan keeps
/// its zeta, every slot sends its planned `[I_M - I_E_max]_+` and no eavesdropper in the disc
/// learns anything (the robustness guarantee), as predicted.
#[test]
fn average_channel_delivers_the_plan_exactly() {
    let m = Mission::paper();
    let plans = nominal_plans(&m);
    let channel = Channel::new(&m, ChannelMode::Average);
    let model = OutageModel {
        link: m.link_model(),
        channel,
    };
    let link = m.link_model();
    for p in &plans {
        let flight = Flight::of_plan(&m, p, RateModel::Feedback, channel);
        let prediction = predict(&model, &flight).unwrap();
        // The plan's zeta is EH-tight where the plan transmits, so the planned ISR is sent.
        let tight: f64 = p
            .design
            .slot_iter()
            .map(|s| {
                let zeta = link.eh_tight_psr(p.scheme, &s);
                let main = link.main_rate(p.scheme, &uavsim::link::SlotDesign { zeta, ..s });
                (main - link.worst_case_eve_rate(p.scheme, &s)).max(0.0)
            })
            .sum::<f64>()
            / p.design.slots() as f64;
        assert!((prediction.delivered_asr_bps_hz - tight).abs() < 1e-9);
        assert!(
            tight >= p.asr_bps_hz - 1e-9,
            "{}: {tight} < {}",
            p.scheme,
            p.asr_bps_hz
        );
        for run in 0..20 {
            let f = flight.flown_run(3, run);
            let asr = f.slots.iter().map(|s| s.secrecy_bps_hz).sum::<f64>() / f.slots.len() as f64;
            assert!(
                (asr - tight).abs() < 1e-9,
                "{}: run {run}: {asr} vs {tight}",
                p.scheme
            );
            assert!(f
                .slots
                .iter()
                .all(|s| !s.secrecy_outage && !s.connection_outage));
        }
        assert_eq!(prediction.secrecy_outage_worst, 0.0);
    }
}

fn uavsim(args: &[&str], threads: &str) -> std::process::Output {
    let out = Command::new(env!("CARGO_BIN_EXE_uavsim"))
        .args(args)
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .expect("run uavsim");
    assert!(
        out.status.success(),
        "uavsim {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Feedback summaries are the same bytes on 1 and 2 threads (plan-and-fly, and `fly` with a
/// re-margined plan), and carry the predictions.
#[test]
fn feedback_summaries_do_not_depend_on_the_thread_count() {
    let dir: PathBuf =
        std::env::temp_dir().join(format!("uavsim-fly-feedback-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let run = |name: &str, threads: &str| {
        let out = dir.join(name);
        uavsim(
            &[
                "plan-and-fly",
                "--set",
                "simulation.rates=\"feedback\"",
                "--runs",
                "300",
                "--out",
                out.to_str().unwrap(),
            ],
            threads,
        );
        out
    };
    let (one, two) = (run("one", "1"), run("two", "2"));
    let read = |d: &PathBuf, f: &str| std::fs::read(d.join(f)).unwrap();
    assert!(read(&one, "paper.summary.json") == read(&two, "paper.summary.json"));
    let summary: serde_json::Value =
        serde_json::from_slice(&read(&one, "paper.summary.json")).unwrap();
    for s in summary["schemes"].as_array().unwrap() {
        assert_eq!(s["rates"], "feedback");
        assert_eq!(s["connection_outage_probability"], 0.0);
        assert!(s["predicted_feedback"]["delivered_asr_bps_hz"].is_f64());
    }
    let plan: serde_json::Value = serde_json::from_slice(&read(&one, "paper.plan.json")).unwrap();
    for s in plan["schemes"].as_array().unwrap() {
        assert_eq!(s["feedback"]["slots"].as_array().unwrap().len(), 100);
    }
    let fly = |threads: &str| {
        let json = dir.join(format!("fly-{threads}.json"));
        let out = uavsim(
            &[
                "fly",
                one.join("paper.plan.json").to_str().unwrap(),
                "--runs",
                "300",
                "--eve-margin-quantile",
                "0.05",
                "--json",
                json.to_str().unwrap(),
            ],
            threads,
        );
        assert!(String::from_utf8_lossy(&out.stdout).contains("predicted (feedback)"));
        std::fs::read(json).unwrap()
    };
    assert!(fly("1") == fly("2"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--eve-margin-quantile` outside (0, 1), or without feedback rates, is bad input (exit 2).
#[test]
fn bad_margin_quantiles_are_refused() {
    let dir = std::env::temp_dir().join(format!("uavsim-fly-margin-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let plan = dir.join("p.json");
    let made = Command::new(env!("CARGO_BIN_EXE_uavsim"))
        .args(["plan", "--method", "baseline", "-o", plan.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(made.status.success());
    for (rates, eps) in [("feedback", "0"), ("feedback", "1.5"), ("fixed", "0.05")] {
        let out = Command::new(env!("CARGO_BIN_EXE_uavsim"))
            .args([
                "fly",
                plan.to_str().unwrap(),
                "--runs",
                "10",
                "--rates",
                rates,
            ])
            .args(["--eve-margin-quantile", eps])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{rates} {eps}");
        assert!(String::from_utf8_lossy(&out.stderr).contains("--eve-margin-quantile"));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The margins a plan flies with are the redundancy its own code carries where it transmits,
/// and that redundancy is what the design gives: `I_E_max` for a nominal plan, at least the
/// worst-point quantile of the planned level for a plan made with a secrecy target (the target
/// is a ceiling); a stored `eve_margin_bps_hz` wins.
#[test]
fn plans_fly_with_the_margins_their_codes_were_made_with() {
    use uavsim::plan::feedback::{nominal_margins, plan_margins};
    for sets in [&[][..], &["planner.secrecy_outage_max=0.05"][..]] {
        let m = mission_with(sets);
        let model = OutageModel::new(&m, &m.link_model(), ChannelMode::Stochastic);
        let mut plan = plan_scheme(&m, Scheme::Fuj, Method::EhAware).unwrap();
        let margins = plan_margins(&model, &plan);
        let design_margins = if sets.is_empty() {
            nominal_margins(&model.link, plan.scheme, &plan.design)
        } else {
            quantile_margins(&model, plan.scheme, &plan.design, 0.05 * 0.95)
        };
        let mut compared = 0;
        for (n, c) in plan.codes().iter().enumerate() {
            if c.transmits() {
                let r = c.redundancy_bps_hz();
                assert!((margins[n] - r).abs() < 1e-9, "{sets:?} slot {n}");
                let ok = if sets.is_empty() {
                    (design_margins[n] - r).abs() < 1e-9
                } else {
                    r >= design_margins[n] - 1e-9
                };
                assert!(ok, "{sets:?} slot {n}: {r} vs {}", design_margins[n]);
                compared += 1;
            } else {
                assert_eq!(margins[n], design_margins[n], "{sets:?} slot {n}");
            }
        }
        assert!(
            compared > 20,
            "{sets:?}: only {compared} transmitting slots"
        );
        plan.eve_margin_bps_hz = vec![0.5; plan.design.slots()];
        assert_eq!(plan_margins(&model, &plan), vec![0.5; plan.design.slots()]);
    }
}

/// A stored margin array of the wrong length or with a negative or non-finite entry is bad
/// input naming the key.
#[test]
fn bad_stored_margins_are_refused() {
    let m = mission_with(&["planner.method=\"baseline\""]);
    let plan = plan_scheme(&m, Scheme::Woj, Method::Baseline).unwrap();
    let file = uavsim::plan_file::PlanFile::new(m, vec![plan]);
    let dir = std::env::temp_dir().join(format!("uavsim-fly-margins-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut json: serde_json::Value = serde_json::to_value(&file).unwrap();
    for (bad, key) in [
        (serde_json::json!([0.1, 0.2]), "eve_margin_bps_hz"),
        (serde_json::json!(vec![-0.1; 100]), "eve_margin_bps_hz[0]"),
    ] {
        json["schemes"][0]["eve_margin_bps_hz"] = bad;
        let path = dir.join("bad.json");
        std::fs::write(&path, serde_json::to_vec(&json).unwrap()).unwrap();
        let err = uavsim::plan_file::PlanFile::read(&path)
            .unwrap_err()
            .to_string();
        assert!(err.contains(key), "{err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `simulate` takes a plan's stored feedback predictions only when they are the flight's:
/// equal to a fresh computation where the policy and every margin match, and computed afresh
/// (so different) where a margin was changed or the policy differs.
#[test]
fn stored_predictions_are_used_only_for_their_own_flight() {
    let m = mission_with(&["time.slots=12", "simulation.rates=\"feedback\""]);
    let mut plans = nominal_plans(&m);
    uavsim::sim::feedback::attach_predictions(&m, &mut plans);
    let channel = Channel::new(&m, ChannelMode::Stochastic);
    let model = OutageModel {
        link: m.link_model(),
        channel,
    };
    let options = |rates| MonteCarloOptions {
        runs: 20,
        seed: 5,
        mode: ChannelMode::Stochastic,
        rates,
    };
    let fresh =
        |plan: &SchemePlan, rates| predict(&model, &Flight::of_plan(&m, plan, rates, channel));
    let mc = uavsim::sim::montecarlo::simulate(&m, &plans, options(RateModel::Feedback), false);
    for (s, p) in mc.summary.schemes.iter().zip(&plans) {
        assert!(p.feedback.is_some(), "{} carries its predictions", p.scheme);
        assert_eq!(
            s.predicted_feedback,
            fresh(p, RateModel::Feedback),
            "{}",
            p.scheme
        );
        assert_eq!(s.predicted_feedback, p.feedback, "{}", p.scheme);
    }
    // Another policy: computed for it.
    let mc =
        uavsim::sim::montecarlo::simulate(&m, &plans, options(RateModel::FeedbackDecode), false);
    for (s, p) in mc.summary.schemes.iter().zip(&plans) {
        let got = s.predicted_feedback.as_ref().expect("predictions");
        assert_eq!(got.policy, EhOutagePolicy::Decode);
        assert_eq!(Some(got.clone()), fresh(p, RateModel::FeedbackDecode));
    }
    // A changed margin: the stored predictions are not the flight's.
    let mut moved = plans.clone();
    for p in &mut moved {
        let stored = p.feedback.as_ref().expect("predictions");
        p.eve_margin_bps_hz = stored.slots.iter().map(|s| s.eve_margin_bps_hz).collect();
        p.eve_margin_bps_hz[3] += 0.25;
    }
    let mc = uavsim::sim::montecarlo::simulate(&m, &moved, options(RateModel::Feedback), false);
    for (s, p) in mc.summary.schemes.iter().zip(&moved) {
        assert_ne!(s.predicted_feedback, p.feedback, "{}", p.scheme);
        assert_eq!(
            s.predicted_feedback,
            fresh(p, RateModel::Feedback),
            "{}",
            p.scheme
        );
    }
}
