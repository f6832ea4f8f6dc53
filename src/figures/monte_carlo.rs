//! Monte Carlo figures:
//!
//! - `asr-histogram`: the distribution of the realised ASR over runs, one panel per scheme on
//!   its own x range ([`HISTOGRAM_BINS`] bins each, drawn as a frequency polygon at the bin
//!   centres), with the planned worst-case ASR and the realised mean as vertical lines;
//! - `hpe-total`: the harvested power efficiency as the paper defines it, total harvested over
//!   total transmitted power in %, planned (mean channel) and realised (Monte Carlo mean with
//!   its 95% interval), beside the paper's 6.8%, 1.8% and 7.8%.

use super::measure::{hpe_of_totals_percent, paper_hpe_percent, realised_hpe_of_totals_percent};
use super::set::Context;
use crate::chart::style::INK;
use crate::chart::{
    scheme_colour, BarChart, BarFill, BarSeries, Columns, Curve, Dash, LineChart, Marker, Panel,
    Stroke, YRange,
};

/// Bins of each scheme's realised-ASR distribution.
pub(crate) const HISTOGRAM_BINS: usize = 30;

/// (bin centres, share of runs per bin, bin width) of `values` on `[lo, hi]`.
pub(crate) fn histogram(values: &[f64], lo: f64, hi: f64, bins: usize) -> (Vec<(f64, f64)>, f64) {
    let width = if hi > lo {
        (hi - lo) / bins as f64
    } else {
        1e-3
    };
    let mut counts = vec![0usize; bins];
    for v in values {
        let k = (((v - lo) / width).max(0.0) as usize).min(bins - 1);
        counts[k] += 1;
    }
    let n = values.len().max(1) as f64;
    let pts = counts
        .iter()
        .enumerate()
        .map(|(k, &c)| (lo + (k as f64 + 0.5) * width, c as f64 / n))
        .collect();
    (pts, width)
}

/// The realised-ASR distribution per scheme.
pub(crate) fn asr_histogram(cx: &Context) -> LineChart {
    let panels = cx
        .plans
        .iter()
        .map(|p| {
            let values: Vec<f64> = cx
                .mc
                .runs
                .iter()
                .find(|(s, _)| *s == p.scheme)
                .map(|(_, o)| o.iter().map(|o| o.asr_bps_hz).collect())
                .unwrap_or_default();
            let s = cx
                .mc
                .summary
                .schemes
                .iter()
                .find(|s| s.scheme == p.scheme)
                .expect("a summary per plan");
            let all = values.iter().copied().chain([p.asr_bps_hz]);
            let (lo, hi) = crate::chart::line::finite_range(all).unwrap_or((0.0, 1.0));
            let (pts, width) = histogram(&values, lo, hi, HISTOGRAM_BINS);
            let top = pts.iter().fold(0.0_f64, |m, q| m.max(q.1));
            let vline = |x: f64| vec![(x, 0.0), (x, top)];
            let curves = vec![
                Curve::new(
                    format!("share of runs per bin ({width:.3} wide)"),
                    Stroke::line(scheme_colour(p.scheme), 2).marked(Marker::Circle, 1),
                    pts,
                ),
                Curve::new(
                    format!("planned, worst-case bound {:.3}", p.asr_bps_hz),
                    Stroke::line(INK, 2).dashed(Dash::Dashed),
                    vline(p.asr_bps_hz),
                ),
                Curve::new(
                    format!("realised mean {:.3}", s.realised_asr_mean_bps_hz),
                    Stroke::line(INK, 2).dashed(Dash::Dotted),
                    vline(s.realised_asr_mean_bps_hz),
                ),
            ];
            let mut panel = Panel::new(p.scheme.name(), "share of runs", curves);
            panel.y_range = YRange::FromZero;
            panel
        })
        .collect();
    LineChart {
        title: format!(
            "Realised ASR over {} Monte Carlo runs {}",
            cx.mc.summary.runs,
            cx.tag()
        ),
        x_label: "realised ASR of a run (bits/s/Hz); each panel on its own range".into(),
        panels,
        columns: Columns::new("asr_bps_hz", "share_of_runs"),
        integer_x: false,
        shared_x: false,
    }
}

/// A note when every plan harvests exactly Psi_H in every slot (EH tight, within 1e-6).
fn tight_note(cx: &Context) -> Option<String> {
    let psi = cx.link.eh_threshold_mw;
    let tight = cx
        .plans
        .iter()
        .flat_map(|p| p.harvested_mw.iter())
        .all(|h| (h / psi - 1.0).abs() < 1e-6);
    tight.then(|| {
        format!("Every plan harvests P_H = Psi_H = {psi} mW in every slot (EH tight), so its planned ratio is Psi_H over its mean transmitted power.")
    })
}

/// The harvested power efficiency of totals per scheme, planned, realised and the paper's.
pub(crate) fn hpe_total(cx: &Context) -> BarChart {
    let planned = cx
        .plans
        .iter()
        .map(|p| Some(hpe_of_totals_percent(&cx.link, p)))
        .collect();
    let (realised, intervals): (Vec<_>, Vec<_>) = cx
        .plans
        .iter()
        .map(|p| {
            let (mean, ci) = realised_hpe_of_totals_percent(cx, p);
            (Some(mean), Some((ci[0], ci[1])))
        })
        .unzip();
    BarChart {
        title: format!(
            "Harvested power efficiency: total harvested / total transmitted power {}",
            cx.tag()
        ),
        y_label: "sum P_H / sum (P_S + P_J) (%)".into(),
        groups: cx
            .plans
            .iter()
            .map(|p| (p.scheme.name().to_string(), scheme_colour(p.scheme)))
            .collect(),
        series: vec![
            BarSeries {
                label: "planned (mean channel)".into(),
                fill: BarFill::Solid,
                values: planned,
                intervals: Vec::new(),
            },
            BarSeries {
                label: format!("realised ({} runs, 95% CI)", cx.mc.summary.runs),
                fill: BarFill::Light,
                values: realised,
                intervals,
            },
            BarSeries {
                label: "paper, Section VI text".into(),
                fill: BarFill::Outline,
                values: cx
                    .plans
                    .iter()
                    .map(|p| Some(paper_hpe_percent(p.scheme)))
                    .collect(),
                intervals: Vec::new(),
            },
        ],
        value_decimals: 2,
        columns: [
            "scheme".into(),
            "hpe_percent".into(),
            "hpe_ci95_low_percent".into(),
            "hpe_ci95_high_percent".into(),
        ],
        notes: tight_note(cx).into_iter().collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::histogram;

    #[test]
    fn histogram_shares_sum_to_one_and_centres_are_mid_bin() {
        let (pts, w) = histogram(&[0.0, 0.1, 0.9, 1.0], 0.0, 1.0, 2);
        assert_eq!(w, 0.5);
        assert_eq!(pts, vec![(0.25, 0.5), (0.75, 0.5)]);
    }
}
