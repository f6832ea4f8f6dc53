//! The paper's Section VI, claim by claim (one row per figure, Figs. 2-10), judged on one
//! method's [`Measurements`]: what the paper says, what uavsim measures (with its uncertainty),
//! whether it holds, and why.
//!
//! A claim is split into parts, each a test on the measurements; the claim **holds** when
//! every part does, **partly** when some do, **does not hold** when none does. A trend
//! ([`Trend`]) counts only when the least-squares slope is more than two standard errors from
//! zero; planned values are exact (the plan is deterministic), realised ones carry the Monte
//! Carlo's 95% interval.

use super::measure::{paper_hpe_percent, status_name, Measurements, SchemeMeasurements};
use super::sweeps::{SweepCurve, SweepMeasurements};
use crate::link::Scheme;
use crate::mission::Method;
use crate::plan_file::PlanStatus;
use crate::sweep::plots::Fit;

/// Standard errors a slope must be from zero to count as a trend.
pub const TREND_SE: f64 = 2.0;
/// "Approximately" in the paper's numbers: within this factor.
pub const APPROX_FACTOR: f64 = 2.0;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    Holds,
    Partly,
    DoesNotHold,
    NotMeasured,
}

impl Verdict {
    pub fn text(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::Partly => "partly",
            Verdict::DoesNotHold => "does not hold",
            Verdict::NotMeasured => "not measured",
        }
    }
}

/// One row of the claims table.
#[derive(Debug, Clone, PartialEq)]
pub struct Claim {
    pub figure: &'static str,
    pub claim: &'static str,
    pub measured: String,
    pub verdict: Verdict,
    pub why: String,
}

/// One tested part of a claim: whether it holds, and what to say when it does not.
struct Part {
    ok: bool,
    name: &'static str,
    why_not: String,
}

fn part(ok: bool, name: &'static str, why_not: impl Into<String>) -> Part {
    Part {
        ok,
        name,
        why_not: why_not.into(),
    }
}

/// The verdict of `parts` and the why: the parts that hold, then each failing one's reason.
fn judge(parts: &[Part], extra: &str) -> (Verdict, String) {
    let held: Vec<&str> = parts.iter().filter(|p| p.ok).map(|p| p.name).collect();
    let verdict = match held.len() {
        n if n == parts.len() => Verdict::Holds,
        0 => Verdict::DoesNotHold,
        _ => Verdict::Partly,
    };
    let mut why: Vec<String> = Vec::new();
    if !held.is_empty() && held.len() < parts.len() {
        why.push(format!("Holds: {}.", held.join("; ")));
    }
    for p in parts.iter().filter(|p| !p.ok) {
        why.push(format!("Not {}: {}", p.name, p.why_not));
    }
    if !extra.is_empty() {
        why.push(extra.to_string());
    }
    (verdict, why.join(" "))
}

/// The row of a claim judged on its parts.
fn judged(
    figure: &'static str,
    claim: &'static str,
    measured: String,
    parts: &[Part],
    extra: &str,
) -> Claim {
    let (verdict, why) = judge(parts, extra);
    Claim {
        figure,
        claim,
        measured,
        verdict,
        why,
    }
}

/// The direction of a least-squares slope, judged with its standard error.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Trend {
    Falls,
    Flat,
    Rises,
}

impl Trend {
    pub fn of(fit: &Fit) -> Trend {
        let margin = fit.slope_se.map_or(0.0, |se| TREND_SE * se);
        if fit.slope < -margin {
            Trend::Falls
        } else if fit.slope > margin {
            Trend::Rises
        } else {
            Trend::Flat
        }
    }
}

fn fit_text(f: &Option<Fit>) -> String {
    f.map(|f| f.text()).unwrap_or_else(|| "n/a".into())
}

fn trend(f: &Option<Fit>) -> Option<Trend> {
    f.as_ref().map(Trend::of)
}

fn get(m: &Measurements, s: Scheme) -> &SchemeMeasurements {
    m.schemes
        .iter()
        .find(|x| x.scheme == s)
        .expect("measurements hold every scheme")
}

/// Whether `scheme`'s `key` is above every other scheme's.
fn beats_others(
    m: &Measurements,
    scheme: Scheme,
    key: impl Fn(&SchemeMeasurements) -> f64,
) -> bool {
    let v = key(get(m, scheme));
    m.schemes
        .iter()
        .filter(|s| s.scheme != scheme)
        .all(|s| v > key(s))
}

/// "FUJ a, GJT b, WoJ c" of a per-scheme value.
fn per_scheme(m: &Measurements, f: impl Fn(&SchemeMeasurements) -> String) -> String {
    m.schemes
        .iter()
        .map(|s| format!("{} {}", s.scheme, f(s)))
        .collect::<Vec<_>>()
        .join(", ")
}

fn slot(s: Option<usize>) -> String {
    s.map_or("none".into(), |n| n.to_string())
}

fn fig2(m: &Measurements) -> Claim {
    let claim = "All three schemes converge (threshold 1e-2), in a few iterations.";
    if m.method == Method::Baseline {
        return Claim {
            figure: "2",
            claim,
            measured: "the baseline does not iterate".into(),
            verdict: Verdict::NotMeasured,
            why: "No planner runs.".into(),
        };
    }
    let measured = per_scheme(m, |s| {
        format!(
            "{} after iterations: {} (history rows: {}, starts: {}), ASR {:.4} -> {:.4}",
            status_name(&s.planner_status),
            s.iterations,
            s.history_steps,
            s.starts,
            s.baseline_planned_asr_bps_hz,
            s.planned_asr_bps_hz
        )
    });
    let converged = m
        .schemes
        .iter()
        .all(|s| s.planner_status == PlanStatus::Converged);
    let still = m
        .schemes
        .iter()
        .all(|s| (s.planned_asr_bps_hz - s.baseline_planned_asr_bps_hz).abs() < 1e-6);
    let parts = [part(
        converged,
        "converged",
        "a scheme stopped at its iteration cap or on a solver failure.",
    )];
    let extra = if still {
        "It converges because it does not move: from the EH-tight initial point every block is pinned by the EH constraint (docs/planner.md)."
    } else if m.method == Method::EhAware {
        "eh-aware's stopping rule is stricter than the paper's (an iteration adding less than 1e-6 bits/s/Hz) and it runs several starts (Fig. 2 shows each)."
    } else {
        ""
    };
    judged("2", claim, measured, &parts, extra)
}

fn fig3(m: &Measurements) -> Claim {
    let claim = "FUJ's S gets closest to D of all; FUJ's J heads straight to its jamming position, a much shorter path than GJT's.";
    let d = |s: Scheme| get(m, s).trajectory.min_distance_s_d_lu;
    let j = |s: Scheme| {
        get(m, s)
            .trajectory
            .j_distance_before_first_hover_lu
            .unwrap_or(f64::NAN)
    };
    let measured = format!(
        "closest S-D approach FUJ {:.3}, GJT {:.3}, WoJ {:.3}; J's path to its first hover FUJ {:.3} (hover from slot {}), GJT {:.3} (from slot {}), in length units",
        d(Scheme::Fuj),
        d(Scheme::Gjt),
        d(Scheme::Woj),
        j(Scheme::Fuj),
        slot(get(m, Scheme::Fuj).trajectory.j_first_hover_slot),
        j(Scheme::Gjt),
        slot(get(m, Scheme::Gjt).trajectory.j_first_hover_slot),
    );
    let others = d(Scheme::Gjt).min(d(Scheme::Woj));
    let closest = d(Scheme::Fuj) < others - 1e-9;
    let shorter = j(Scheme::Fuj) < j(Scheme::Gjt) - 1e-9;
    let tie = |a: f64, b: f64| (a - b).abs() <= 1e-9;
    let parts = [
        part(
            closest,
            "FUJ's S closest to D",
            if tie(d(Scheme::Fuj), others) {
                "a tie: another scheme's source comes as close.".to_string()
            } else {
                "another scheme's source passes nearer D.".to_string()
            },
        ),
        part(
            shorter,
            "FUJ's J path shorter",
            if tie(j(Scheme::Fuj), j(Scheme::Gjt)) {
                "both jammers fly the same path.".to_string()
            } else {
                format!(
                    "GJT's jammer reaches its hover point after {:.3} against FUJ's {:.3}.",
                    j(Scheme::Gjt),
                    j(Scheme::Fuj)
                )
            },
        ),
    ];
    let extra = if shorter {
        format!(
            "FUJ's J path is {:.0}% of GJT's.",
            100.0 * j(Scheme::Fuj) / j(Scheme::Gjt)
        )
    } else {
        String::new()
    };
    judged("3", claim, measured, &parts, &extra)
}

fn fig4(m: &Measurements) -> Claim {
    let claim = "The optimised ISR is well above the baseline's (about +2, +1, +0.5 bits/s/Hz mid-mission for FUJ, GJT, WoJ); FUJ's ISR is always positive; WoJ's is zero at the start and the end.";
    let s = |x: Scheme| get(m, x);
    let measured = format!(
        "ASR gain over the baseline {}; mid-mission (middle half) ISR gain {}; FUJ's smallest ISR {:.3}; WoJ zero ISR in the first {} and the last {} slots",
        per_scheme(m, |x| format!("{:+.4}", x.planned_asr_bps_hz - x.baseline_planned_asr_bps_hz)),
        per_scheme(m, |x| format!("{:+.3}", x.per_slot.isr_gain_middle_bps_hz)),
        s(Scheme::Fuj).per_slot.isr_min_bps_hz,
        s(Scheme::Woj).per_slot.zero_isr_slots_at_start,
        s(Scheme::Woj).per_slot.zero_isr_slots_at_end,
    );
    let above = m
        .schemes
        .iter()
        .all(|x| x.planned_asr_bps_hz > x.baseline_planned_asr_bps_hz + 1e-6);
    let paper_gain = |x: Scheme| match x {
        Scheme::Fuj => 2.0,
        Scheme::Gjt => 1.0,
        Scheme::Woj => 0.5,
    };
    let approx = Scheme::all().iter().all(|&x| {
        let g = s(x).per_slot.isr_gain_middle_bps_hz;
        g >= paper_gain(x) / APPROX_FACTOR && g <= paper_gain(x) * APPROX_FACTOR
    });
    let woj = &s(Scheme::Woj).per_slot;
    let parts = [
        part(
            above,
            "above the baseline",
            if m.method == Method::Baseline {
                "this method is the baseline.".to_string()
            } else {
                "a scheme's plan is not above its baseline (see Fig. 2's row).".to_string()
            },
        ),
        part(
            approx,
            "the mid-mission gains (within a factor 2)",
            "the measured mid-mission gains are not within a factor 2 of +2, +1, +0.5.",
        ),
        part(
            s(Scheme::Fuj).per_slot.isr_min_bps_hz > 0.0,
            "FUJ always positive",
            "FUJ has slots with zero planned ISR.",
        ),
        part(
            woj.zero_isr_slots_at_start > 0 && woj.zero_isr_slots_at_end > 0,
            "WoJ zero at both ends",
            format!(
                "WoJ's ISR is zero in {} leading and {} trailing slots (its first slot has {:.3}).",
                woj.zero_isr_slots_at_start, woj.zero_isr_slots_at_end, woj.isr_first_slot_bps_hz
            ),
        ),
    ];
    judged("4", claim, measured, &parts, "")
}

fn sweep<'a>(m: &'a Measurements, name: &str) -> Option<&'a SweepMeasurements> {
    m.sweeps.iter().find(|s| s.name == name)
}

fn curve(s: &SweepMeasurements, x: Scheme) -> Option<&SweepCurve> {
    s.curves.iter().find(|c| c.scheme == x)
}

fn not_measured(figure: &'static str, claim: &'static str) -> Claim {
    Claim {
        figure,
        claim,
        measured: "no sweeps were run (--no-sweeps)".into(),
        verdict: Verdict::NotMeasured,
        why: String::new(),
    }
}

fn fig5(m: &Measurements) -> Claim {
    let claim = "ASR falls as R_E grows, for every scheme; the average harvested power of WoJ falls, FUJ's stays about the same, GJT's rises.";
    let Some(sw) = sweep(m, "eve-radius") else {
        return not_measured("5", claim);
    };
    let slopes = |f: fn(&SweepCurve) -> &Option<Fit>| {
        sw.curves
            .iter()
            .map(|c| format!("{} {}", c.scheme, fit_text(f(c))))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let measured = format!(
        "ASR slopes per unit of R_E, planned: {}; realised: {}. Realised harvested power slopes (mW per unit): {}; planned: {}",
        slopes(|c| &c.planned_asr_fit),
        slopes(|c| &c.realised_asr_fit),
        slopes(|c| &c.realised_harvested_fit),
        slopes(|c| &c.planned_harvested_fit),
    );
    let all = |f: fn(&SweepCurve) -> &Option<Fit>, t: Trend| {
        sw.curves.iter().all(|c| trend(f(c)) == Some(t))
    };
    let h = |x: Scheme| curve(sw, x).and_then(|c| trend(&c.realised_harvested_fit));
    let parts = [
        part(all(|c| &c.planned_asr_fit, Trend::Falls), "planned ASR falls", "a planned slope is not below zero by two standard errors."),
        part(
            all(|c| &c.realised_asr_fit, Trend::Falls),
            "realised ASR falls",
            "a realised slope is within two standard errors of zero or positive: the flight keeps the plan's mean-channel codes, whose delivered rate is set mostly by the connection outages of fading (about every other codeword misses D) and by where each plan flies, not by the worst case in the disc, so it need not follow the planned bound (docs/outage.md).",
        ),
        part(
            h(Scheme::Woj) == Some(Trend::Falls) && h(Scheme::Fuj) == Some(Trend::Flat) && h(Scheme::Gjt) == Some(Trend::Rises),
            "the harvested-power trends",
            "every plan is EH-tight (P_H = Psi_H under the mean channel at every R_E, planned slope 0), so the harvested power cannot follow the paper's trends; the realised values differ from Psi_H only through fading and NLoS on the S-D and J-D links.",
        ),
    ];
    judged("5", claim, measured, &parts, "")
}

fn fig6(m: &Measurements) -> Claim {
    let claim = "ASR rises with the D-E distance for every scheme, GJT's the steepest; with E near D the jamming schemes keep a positive ASR where WoJ has none; FUJ is the best at every distance.";
    let Some(sw) = sweep(m, "eve-distance") else {
        return not_measured("6", claim);
    };
    let slope = |c: &SweepCurve, realised: bool| {
        if realised {
            c.realised_asr_fit
        } else {
            c.planned_asr_fit
        }
    };
    let text = |realised: bool| {
        sw.curves
            .iter()
            .map(|c| format!("{} {}", c.scheme, fit_text(&slope(c, realised))))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let nearest = |x: Scheme| {
        curve(sw, x).map_or((f64::NAN, f64::NAN), |c| {
            (c.planned_asr_bps_hz[0], c.realised_asr_bps_hz[0])
        })
    };
    let x0 = sw
        .curves
        .first()
        .and_then(|c| c.x.first())
        .copied()
        .unwrap_or(f64::NAN);
    let measured = format!(
        "ASR slopes per unit of distance, planned: {}; realised: {}. At the nearest distance {x0}: planned (realised) FUJ {:.3} ({:.3}), GJT {:.3} ({:.3}), WoJ {:.3} ({:.3})",
        text(false),
        text(true),
        nearest(Scheme::Fuj).0, nearest(Scheme::Fuj).1,
        nearest(Scheme::Gjt).0, nearest(Scheme::Gjt).1,
        nearest(Scheme::Woj).0, nearest(Scheme::Woj).1,
    );
    let rises = sw.curves.iter().all(|c| {
        trend(&c.planned_asr_fit) == Some(Trend::Rises)
            && trend(&c.realised_asr_fit) == Some(Trend::Rises)
    });
    let steepest = |realised: bool| {
        sw.curves
            .iter()
            .max_by(|a, b| {
                let s = |c: &SweepCurve| slope(c, realised).map_or(f64::NEG_INFINITY, |f| f.slope);
                s(a).total_cmp(&s(b))
            })
            .map(|c| c.scheme)
    };
    let gjt_steepest = steepest(false) == Some(Scheme::Gjt) && steepest(true) == Some(Scheme::Gjt);
    let near = nearest(Scheme::Fuj).0 > 0.0
        && nearest(Scheme::Gjt).0 > 0.0
        && nearest(Scheme::Woj).0 <= 0.0;
    let fuj_best = curve(sw, Scheme::Fuj).is_some_and(|f| {
        sw.curves
            .iter()
            .filter(|c| c.scheme != Scheme::Fuj)
            .all(|c| {
                c.planned_asr_bps_hz
                    .iter()
                    .zip(&f.planned_asr_bps_hz)
                    .all(|(o, fu)| fu >= o)
                    && c.realised_asr_bps_hz
                        .iter()
                        .zip(&f.realised_asr_bps_hz)
                        .all(|(o, fu)| fu >= o)
            })
    });
    let parts = [
        part(
            rises,
            "rises for all",
            "a slope is not above zero by two standard errors.",
        ),
        part(
            gjt_steepest,
            "GJT steepest",
            steepest_why(steepest(false), steepest(true)),
        ),
        part(
            near,
            "jamming schemes positive near D, WoJ not",
            if nearest(Scheme::Woj).0 > 0.0 {
                format!(
                    "WoJ too keeps a positive planned ASR ({:.3}) at the nearest distance.",
                    nearest(Scheme::Woj).0
                )
            } else {
                "a jamming scheme has no positive planned ASR at the nearest distance.".to_string()
            },
        ),
        part(
            fuj_best,
            "FUJ best everywhere",
            "at some distance another scheme's ASR is higher than FUJ's.",
        ),
    ];
    judged("6", claim, measured, &parts, "")
}

fn steepest_why(planned: Option<Scheme>, realised: Option<Scheme>) -> String {
    let name = |s: Option<Scheme>| s.map_or("none", |s| s.name());
    let mut why = format!(
        "the steepest is {} planned and {} realised.",
        name(planned),
        name(realised)
    );
    if planned == Some(Scheme::Woj) || realised == Some(Scheme::Woj) {
        why.push_str(" WoJ's eavesdropper rate depends only on E's distance from S, which grows as w_E_hat moves away from D (S serves D), while GJT's rise is capped by its own jamming at D, which does not depend on where E is.");
    }
    why
}

fn corr(v: Option<f64>) -> String {
    v.map_or("n/a".into(), |r| format!("{r:+.2}"))
}

fn fig7(m: &Measurements) -> Claim {
    let claim = "FUJ has by far the best secrecy energy efficiency; for all schemes it is higher when S is nearer D and J nearer E.";
    let measured = format!(
        "mean ISEE (bits/s/Hz per mW) {}; Pearson correlation over the transmitting slots of ISEE with the S-D distance {}, with the J-w_E_hat distance FUJ {}, GJT {}",
        per_scheme(m, |s| format!("{:.3}", s.per_slot.isee_mean_bps_hz_per_mw)),
        per_scheme(m, |s| corr(s.per_slot.isee_corr_distance_s_d)),
        corr(get(m, Scheme::Fuj).per_slot.isee_corr_distance_j_e),
        corr(get(m, Scheme::Gjt).per_slot.isee_corr_distance_j_e),
    );
    let best = beats_others(m, Scheme::Fuj, |s| s.per_slot.isee_mean_bps_hz_per_mw);
    let near_d = m
        .schemes
        .iter()
        .all(|s| s.per_slot.isee_corr_distance_s_d.is_some_and(|r| r < 0.0));
    let near_e = [Scheme::Fuj, Scheme::Gjt].iter().all(|&s| {
        get(m, s)
            .per_slot
            .isee_corr_distance_j_e
            .is_some_and(|r| r < 0.0)
    });
    let parts = [
        part(best, "FUJ best", "another scheme has a higher mean ISEE."),
        part(near_d, "higher nearer D", "for a scheme ISEE does not fall with the S-D distance (correlation not negative)."),
        part(near_e, "higher with J nearer E", "for a jamming scheme ISEE does not fall with the J-w_E_hat distance: the jammer hovers at w_E_hat while the source's distance drives the rate."),
    ];
    judged(
        "7",
        claim,
        measured,
        &parts,
        "Planned values: exact, no uncertainty.",
    )
}

fn fig8(m: &Measurements) -> Claim {
    let claim = "FUJ: at the start S lowers its power and J raises its power (to meet EH); GJT's jamming power stays the lowest; WoJ spends its power where the main channel is best.";
    let (f, g, w) = (
        get(m, Scheme::Fuj),
        get(m, Scheme::Gjt),
        get(m, Scheme::Woj),
    );
    let pj = |s: &SchemeMeasurements| s.per_slot.p_j_mean_mw.unwrap_or(0.0);
    let pj0 = |s: &SchemeMeasurements| s.per_slot.p_j_start_mean_mw.unwrap_or(0.0);
    let measured = format!(
        "FUJ mean P_S {:.3} mW over the first 10% of slots against {:.3} over the mission, P_J {:.3} against {:.3}; GJT mean P_J {:.3} against its P_S {:.3} (FUJ's P_J {:.3}); WoJ correlation of P_S with the S-D channel gain {}",
        f.per_slot.p_s_start_mean_mw, f.per_slot.p_s_mean_mw, pj0(f), pj(f),
        pj(g), g.per_slot.p_s_mean_mw, pj(f),
        corr(w.per_slot.p_s_corr_gain_s_d),
    );
    let parts = [
        part(
            f.per_slot.p_s_start_mean_mw < f.per_slot.p_s_mean_mw && pj0(f) > pj(f),
            "FUJ's start-of-mission shift",
            format!(
                "at the start FUJ's source {} its power ({:.3} against {:.3} mW) and its jammer {} it ({:.3} against {:.3} mW).",
                if f.per_slot.p_s_start_mean_mw < f.per_slot.p_s_mean_mw { "lowers" } else { "does not lower" },
                f.per_slot.p_s_start_mean_mw,
                f.per_slot.p_s_mean_mw,
                if pj0(f) > pj(f) { "raises" } else { "does not raise" },
                pj0(f),
                pj(f)
            ),
        ),
        part(
            pj(g) < g.per_slot.p_s_mean_mw && pj(g) < pj(f),
            "GJT's jamming lowest",
            "GJT's jammer does not transmit less than its source and FUJ's jammer.",
        ),
        part(
            w.per_slot.p_s_corr_gain_s_d.is_some_and(|r| r > 0.0),
            "WoJ powers follow the main channel",
            "WoJ's source power is not higher where its channel to D is better: EH needs power where S is far from D.",
        ),
    ];
    judged("8", claim, measured, &parts, "Planned values: exact.")
}

fn fig9(m: &Measurements) -> Claim {
    let claim = "GJT must give a larger share of the received power to harvesting (a lower zeta) than the others.";
    let measured = format!(
        "mean zeta {}",
        per_scheme(m, |s| format!("{:.4}", s.per_slot.zeta_mean))
    );
    let lowest = beats_others(m, Scheme::Gjt, |s| -s.per_slot.zeta_mean);
    let parts = [part(
        lowest,
        "GJT's zeta lowest",
        "another scheme's mean zeta is lower: zeta = 1 - Psi_H / (eta C) is lowest where the received power C is lowest, which depends on each scheme's routes and powers.",
    )];
    judged("9", claim, measured, &parts, "")
}

fn fig10(m: &Measurements) -> Claim {
    let claim = "Harvested power efficiency (total harvested over total transmitted power) 6.8%, 1.8%, 7.8% for FUJ, GJT, WoJ; EH is satisfied in every slot, the harvested power well above Psi_H, WoJ's most.";
    let measured = format!(
        "ratio of totals, planned {}; realised {}; smallest planned P_H / Psi_H {}; realised EH outage {}",
        per_scheme(m, |s| format!("{:.2}%", s.energy.hpe_total_planned_percent)),
        per_scheme(m, |s| format!(
            "{:.2}% [{:.2}, {:.2}]",
            s.energy.hpe_total_realised_percent,
            s.energy.hpe_total_realised_ci95_percent[0],
            s.energy.hpe_total_realised_ci95_percent[1]
        )),
        per_scheme(m, |s| format!("{:.4}", s.energy.planned_min_harvested_over_threshold)),
        per_scheme(m, |s| format!(
            "{:.3} [{:.3}, {:.3}]",
            s.monte_carlo.eh_outage_probability, s.monte_carlo.eh_outage_ci95[0], s.monte_carlo.eh_outage_ci95[1]
        )),
    );
    let values = m.schemes.iter().all(|s| {
        let p = paper_hpe_percent(s.scheme);
        (s.energy.hpe_total_planned_percent / p - 1.0).abs() < 0.2
    });
    let planned_ok = m
        .schemes
        .iter()
        .all(|s| s.energy.planned_min_harvested_over_threshold >= 1.0 - 1e-6);
    let well_above = m
        .schemes
        .iter()
        .all(|s| s.energy.planned_min_harvested_over_threshold > 1.5);
    let flown_ok = m
        .schemes
        .iter()
        .all(|s| s.monte_carlo.eh_outage_ci95[1] < 0.01);
    let parts = [
        part(values, "the values (within 20%)", "the plans harvest Psi_H exactly (EH tight): any harvest above Psi_H is power taken from the decoder, which costs secrecy rate, so an optimal plan harvests no more; the paper's 6.8% and 7.8% mean harvests several times Psi_H."),
        part(planned_ok, "EH met under the mean channel", "a planned slot harvests less than Psi_H."),
        part(well_above, "well above Psi_H", "the planned harvest equals Psi_H (EH tight), it is not above it."),
        part(flown_ok, "EH met when flown", "under the stochastic channel (LoS/NLoS with a 20 dB NLoS loss, Rician fading) a large share of the slots harvests less than Psi_H: the plan meets EH with no margin under the mean channel only."),
    ];
    judged("10", claim, measured, &parts, "")
}

/// The nine claims of Section VI (Figs. 2-10) on `m`.
pub fn claims(m: &Measurements) -> Vec<Claim> {
    vec![
        fig2(m),
        fig3(m),
        fig4(m),
        fig5(m),
        fig6(m),
        fig7(m),
        fig8(m),
        fig9(m),
        fig10(m),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trends_need_two_standard_errors() {
        let fit = |slope, se| Fit {
            slope,
            slope_se: Some(se),
            intercept: 0.0,
            points: 9,
        };
        assert_eq!(Trend::of(&fit(-0.091, 0.036)), Trend::Falls);
        assert_eq!(Trend::of(&fit(-0.05, 0.036)), Trend::Flat);
        assert_eq!(Trend::of(&fit(0.2, 0.05)), Trend::Rises);
    }

    #[test]
    fn a_claim_holds_partly_or_not() {
        let yes = || part(true, "a", "");
        let no = || part(false, "b", "because.");
        assert_eq!(judge(&[yes(), yes()], "").0, Verdict::Holds);
        let (v, why) = judge(&[yes(), no()], "");
        assert_eq!(v, Verdict::Partly);
        assert_eq!(why, "Holds: a. Not b: because.");
        assert_eq!(judge(&[no()], "").0, Verdict::DoesNotHold);
    }
}
