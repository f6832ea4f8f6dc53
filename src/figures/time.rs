//! The per-slot figures, one panel per scheme (each with its own y range: FUJ's rates are
//! about ten times the others'), time `t = n dt` on the x axis:
//!
//! - `isr-vs-time` (paper Fig. 4): planned ISR `[I_M - I_E_max]_+` of the method and of the
//!   baseline;
//! - `see-vs-time` (Fig. 7): ISEE `ISR / (P_S + P_J)`;
//! - `power-vs-time` (Fig. 8): `P_S` and `P_J` with the peak and average powers;
//! - `zeta-vs-time` (Fig. 9): the PSR;
//! - `hpe-vs-time` (Fig. 10, per slot): `E_H / (P_S + P_J)` in %, the ratio of totals (the
//!   paper's number) in each panel's title;
//! - `secrecy-outage-vs-time`: the Monte Carlo share of runs whose secret leaked, per
//!   transmitting slot (the plan's fixed codes: `I_E > R_B - R_S`; adaptive rates:
//!   `I_E >= I_M`; docs/model.md, section 9).

use super::measure::hpe_of_totals_percent;
use super::set::Context;
use crate::chart::style::{GREY, INK};
use crate::chart::{scheme_colour, Columns, Curve, Dash, LineChart, Marker, Panel, Stroke, YRange};
use crate::link::{RateModel, SlotDesign};
use crate::plan_file::SchemePlan;

/// A marker every this many slots on per-slot curves.
pub(crate) const MARKER_EVERY_SLOTS: usize = 10;
const TIME_LABEL: &str = "time t = n dt (s)";

/// The method's curve of a scheme: solid, the scheme's colour, dots.
fn method_stroke(p: &SchemePlan) -> Stroke {
    Stroke::line(scheme_colour(p.scheme), 2).marked(Marker::Circle, MARKER_EVERY_SLOTS)
}

/// `f` of every slot of `p` against time.
fn per_slot(cx: &Context, p: &SchemePlan, f: impl Fn(&SlotDesign) -> f64) -> Vec<(f64, f64)> {
    cx.times
        .iter()
        .copied()
        .zip(p.design.slot_iter().map(|s| f(&s)))
        .collect()
}

/// A chart of one panel per scheme over time.
fn time_chart(cx: &Context, title: &str, panels: Vec<Panel>, y_column: &str) -> LineChart {
    LineChart {
        title: format!("{title} {}", cx.tag()),
        x_label: TIME_LABEL.into(),
        panels,
        columns: Columns::new("t_s", y_column).indexed("slot"),
        integer_x: false,
        shared_x: true,
    }
}

/// Paper Fig. 4: the planned ISR, method and baseline.
pub(crate) fn isr(cx: &Context) -> LineChart {
    let panels = cx
        .plans
        .iter()
        .map(|p| {
            let rate = |s: &SlotDesign| cx.link.secrecy_rate(p.scheme, s);
            let mut curves = vec![Curve::new(
                cx.method.name(),
                method_stroke(p),
                per_slot(cx, p, rate),
            )];
            if cx.method != crate::mission::Method::Baseline {
                let b = cx.baseline_of(p.scheme);
                let rate = |s: &SlotDesign| cx.link.secrecy_rate(b.scheme, s);
                curves.push(Curve::new(
                    "baseline (paper's initial point)",
                    Stroke::line(INK, 2)
                        .dashed(Dash::Dashed)
                        .marked(Marker::Triangle, MARKER_EVERY_SLOTS),
                    per_slot(cx, b, rate),
                ));
            }
            let mut panel = Panel::new(p.scheme.name(), "ISR (bits/s/Hz)", curves);
            panel.y_range = YRange::FromZero;
            panel
        })
        .collect();
    time_chart(
        cx,
        "Planned instantaneous secrecy rate [I_M - I_E_max]+",
        panels,
        "isr_bps_hz",
    )
}

/// Paper Fig. 7: the ISEE.
pub(crate) fn secrecy_energy_efficiency(cx: &Context) -> LineChart {
    let panels = cx
        .plans
        .iter()
        .map(|p| {
            let see = |s: &SlotDesign| cx.link.secrecy_energy_efficiency(p.scheme, s);
            let curve = Curve::new("ISR / (P_S + P_J)", method_stroke(p), per_slot(cx, p, see));
            let mut panel = Panel::new(p.scheme.name(), "ISEE (bits/s/Hz per mW)", vec![curve]);
            panel.y_range = YRange::FromZero;
            panel
        })
        .collect();
    time_chart(
        cx,
        "Instantaneous secrecy energy efficiency",
        panels,
        "isee_bps_hz_per_mw",
    )
}

/// A horizontal reference line over the mission.
fn reference(cx: &Context, label: String, y: f64, dash: Dash) -> Curve {
    let (t0, t1) = (cx.times[0], *cx.times.last().expect("at least one slot"));
    Curve::new(
        label,
        Stroke::line(GREY, 1).dashed(dash),
        vec![(t0, y), (t1, y)],
    )
}

/// Paper Fig. 8: the transmit powers, with each UAV's peak and average.
pub(crate) fn power(cx: &Context) -> LineChart {
    let m = cx.mission;
    let panels = cx
        .plans
        .iter()
        .map(|p| {
            let mut curves = vec![Curve::new(
                "P_S, source",
                method_stroke(p),
                per_slot(cx, p, |s| s.p_s),
            )];
            if p.scheme.has_jammer() {
                curves.push(Curve::new(
                    "P_J, jammer",
                    Stroke::line(INK, 2)
                        .dashed(Dash::Dashed)
                        .marked(Marker::Square, MARKER_EVERY_SLOTS),
                    per_slot(cx, p, |s| s.p_j),
                ));
            }
            curves.push(reference(
                cx,
                format!("peak {} mW (S and J)", m.source.peak_power_mw),
                m.source.peak_power_mw.max(m.jammer.peak_power_mw),
                Dash::Dotted,
            ));
            curves.push(reference(
                cx,
                format!("average budget {} mW", m.source.average_power_mw),
                m.source.average_power_mw,
                Dash::Dashed,
            ));
            let mut panel = Panel::new(p.scheme.name(), "transmit power (mW)", curves);
            panel.y_range = YRange::FromZero;
            panel
        })
        .collect();
    time_chart(cx, "Transmit powers", panels, "power_mw")
}

/// Paper Fig. 9: the PSR.
pub(crate) fn zeta(cx: &Context) -> LineChart {
    let panels = cx
        .plans
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let curve = Curve::new("zeta", method_stroke(p), per_slot(cx, p, |s| s.zeta));
            let mut panel = Panel::new(p.scheme.name(), "zeta (to decoder)", vec![curve]);
            if i == 0 {
                panel.notes.push(
                    "zeta: the share of D's received power sent to the decoder; 1 - zeta is harvested."
                        .into(),
                );
            }
            panel
        })
        .collect();
    time_chart(cx, "Power-splitting ratio zeta", panels, "zeta")
}

/// Paper Fig. 10 per slot: `E_H / (P_S + P_J)` in %, the ratio of totals in the title.
pub(crate) fn hpe(cx: &Context) -> LineChart {
    let panels = cx
        .plans
        .iter()
        .map(|p| {
            let pct = |s: &SlotDesign| 100.0 * cx.link.harvested_power_efficiency(p.scheme, s);
            let curve = Curve::new(
                "P_H[n] / (P_S[n] + P_J[n])",
                method_stroke(p),
                per_slot(cx, p, pct),
            );
            let mut panel = Panel::new(p.scheme.name(), "efficiency (%)", vec![curve]);
            panel.title = format!(
                "{}: ratio of totals sum P_H / sum (P_S + P_J) = {:.2}%",
                p.scheme.name(),
                hpe_of_totals_percent(&cx.link, p)
            );
            panel.y_range = YRange::FromZero;
            panel
        })
        .collect();
    time_chart(
        cx,
        "Harvested power efficiency per slot, planned",
        panels,
        "hpe_percent",
    )
}

/// The event a secrecy outage is under `rates`, as a curve label.
fn leak_label(rates: RateModel) -> &'static str {
    match rates {
        RateModel::Fixed => "P(I_E > R_B - R_S) over runs (fixed codes)",
        RateModel::Adaptive => "P(I_E >= I_M) over runs (adaptive rates)",
        RateModel::Feedback | RateModel::FeedbackDecode => "P(I_E > r_E) over runs (feedback)",
    }
}

/// The Monte Carlo share of runs in secrecy outage, per transmitting slot (markers only: the
/// energy-only slots have no value).
pub(crate) fn secrecy_outage(cx: &Context) -> LineChart {
    let panels = cx
        .plans
        .iter()
        .zip(&cx.slot_outage)
        .map(|(p, outage)| {
            let pts = cx
                .times
                .iter()
                .zip(outage)
                .filter_map(|(&t, o)| o.map(|o| (t, o)))
                .collect();
            let stroke = Stroke::line(scheme_colour(p.scheme), 0).marked(Marker::Circle, 1);
            let curve = Curve::new(leak_label(cx.mission.simulation.rates), stroke, pts);
            let mut panel = Panel::new(p.scheme.name(), "secrecy outage", vec![curve]);
            panel.y_range = YRange::FromZero;
            panel.notes.push(format!(
                "Transmitting slots only ({} of {}); true E uniform in the disc, stochastic channel.",
                outage.iter().flatten().count(),
                outage.len()
            ));
            panel
        })
        .collect();
    let mut chart = time_chart(
        cx,
        &format!("Secrecy outage per slot, {} runs", cx.mc.summary.runs),
        panels,
        "secrecy_outage_probability",
    );
    for panel in &mut chart.panels {
        if panel.curves.iter().all(|c| c.points.is_empty()) {
            panel.notes.push("No transmitting slot.".into());
        }
    }
    chart
}
