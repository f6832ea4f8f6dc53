//! Convergence figures (paper Fig. 2), one panel per scheme, from each plan's history:
//!
//! - `asr-vs-iteration` (`paper` method): Algorithm 1's true ASR and its smooth objective at
//!   the end of each iteration (the kept iterate's; iteration 0 is the initial point).
//! - `asr-vs-step` (`eh-aware`): the best-so-far true ASR of each start against the steps
//!   taken from that start (a step is one row of the history: a power step, a joint
//!   trust-region step, a mode-search trial; step 0 is the start's design). A start begins at
//!   each `init` row; its name is the row's note. The same start has the same style in every
//!   panel.

use super::set::Context;
use crate::chart::style::{GREY, INK, ORANGE, PURPLE, SKY_BLUE};
use crate::chart::{scheme_colour, Columns, Curve, Dash, LineChart, Marker, Panel, Stroke};
use crate::plan_file::{Block, HistoryEntry, SchemePlan};

/// The last history row of every iteration: (iteration, true ASR, smooth objective).
pub fn per_iteration(history: &[HistoryEntry]) -> Vec<(usize, f64, f64)> {
    let mut out: Vec<(usize, f64, f64)> = Vec::new();
    for h in history {
        match out.last_mut() {
            Some(last) if last.0 == h.iteration => {
                *last = (h.iteration, h.asr_bps_hz, h.objective_bps_hz)
            }
            _ => out.push((h.iteration, h.asr_bps_hz, h.objective_bps_hz)),
        }
    }
    out
}

/// Paper Fig. 2 for Algorithm 1.
pub fn asr_vs_iteration(cx: &Context) -> LineChart {
    let panels = cx
        .plans
        .iter()
        .map(|p| {
            let rows = per_iteration(&p.history);
            let colour = scheme_colour(p.scheme);
            let asr = rows.iter().map(|r| (r.0 as f64, r.1)).collect();
            let obj = rows.iter().map(|r| (r.0 as f64, r.2)).collect();
            let mut panel = Panel::new(
                p.scheme.name(),
                "bits/s/Hz",
                vec![
                    Curve::new(
                        "true ASR (1/N) sum [I_M - I_E_max]+",
                        Stroke::line(colour, 2).marked(Marker::Circle, 1),
                        asr,
                    ),
                    Curve::new(
                        "smooth objective (maximised)",
                        Stroke::line(INK, 2)
                            .dashed(Dash::Dashed)
                            .marked(Marker::Triangle, 1),
                        obj,
                    ),
                ],
            );
            if let (Some(first), Some(last)) = (rows.first(), rows.last()) {
                panel.notes.push(format!(
                    "{} after {} iteration(s); true ASR {:.4} -> {:.4}.",
                    super::measure::status_name(&p.status),
                    p.iterations,
                    first.1,
                    last.1
                ));
            }
            panel
        })
        .collect();
    LineChart {
        title: format!("ASR against iteration of Algorithm 1 {}", cx.tag()),
        x_label: "iteration k of Algorithm 1 (0 = initial point)".into(),
        panels,
        columns: Columns::new("iteration", "bps_hz"),
        integer_x: true,
        shared_x: true,
    }
}

/// One start of a multi-start history: its name and the rows from its `init` row on.
pub fn starts(history: &[HistoryEntry]) -> Vec<(String, &[HistoryEntry])> {
    let mut bounds: Vec<usize> = history
        .iter()
        .enumerate()
        .filter(|(_, h)| h.block == Block::Init)
        .map(|(i, _)| i)
        .collect();
    if bounds.first() != Some(&0) {
        bounds.insert(0, 0);
    }
    bounds
        .iter()
        .enumerate()
        .filter(|(_, &b)| b < history.len())
        .map(|(k, &b)| {
            let end = bounds.get(k + 1).copied().unwrap_or(history.len());
            let note = &history[b].note;
            let name = if note.contains("mode search") {
                "mode search (best end point)".to_string()
            } else {
                note.strip_prefix("start: ").unwrap_or(note).to_string()
            };
            (name, &history[b..end])
        })
        .collect()
}

/// Best-so-far true ASR against the step within a start (step 0: the start's design).
pub fn best_so_far(rows: &[HistoryEntry]) -> Vec<(f64, f64)> {
    let mut best = f64::NEG_INFINITY;
    rows.iter()
        .enumerate()
        .map(|(k, h)| {
            best = best.max(h.asr_bps_hz);
            (k as f64, best)
        })
        .collect()
}

fn start_stroke(k: usize, steps: usize) -> Stroke {
    const COLOURS: [plotters::style::RGBColor; 5] = [INK, ORANGE, SKY_BLUE, PURPLE, GREY];
    const DASHES: [Dash; 3] = [Dash::Solid, Dash::Dashed, Dash::Dotted];
    const MARKERS: [Marker; 5] = [
        Marker::Circle,
        Marker::Square,
        Marker::Triangle,
        Marker::Diamond,
        Marker::Cross,
    ];
    Stroke::line(COLOURS[k % COLOURS.len()], 2)
        .dashed(DASHES[k % DASHES.len()])
        .marked(MARKERS[k % MARKERS.len()], (steps / 8).max(1))
}

/// Paper Fig. 2 for a multi-start planner (`eh-aware`).
pub fn asr_vs_step(cx: &Context) -> LineChart {
    let mut names: Vec<String> = Vec::new();
    for p in &cx.plans {
        for (name, _) in starts(&p.history) {
            if !names.contains(&name) {
                names.push(name);
            }
        }
    }
    let panels = cx.plans.iter().map(|p| start_panel(p, &names)).collect();
    LineChart {
        title: format!(
            "Best-so-far true ASR per start against planner steps {}",
            cx.tag()
        ),
        x_label: "steps from the start (history rows: power steps, joint steps, mode trials)"
            .into(),
        panels,
        columns: Columns::new("step", "best_asr_bps_hz"),
        integer_x: true,
        shared_x: false,
    }
}

fn start_panel(p: &SchemePlan, names: &[String]) -> Panel {
    let curves: Vec<Curve> = starts(&p.history)
        .into_iter()
        .map(|(name, rows)| {
            let k = names.iter().position(|n| *n == name).unwrap_or(0);
            Curve::new(name, start_stroke(k, rows.len()), best_so_far(rows))
        })
        .collect();
    let mut panel = Panel::new(p.scheme.name(), "best ASR (bits/s/Hz)", curves);
    panel.title = format!(
        "{}: {} starts, {} steps in all, final ASR {:.4}",
        p.scheme.name(),
        panel.curves.len(),
        p.history.len(),
        p.asr_bps_hz
    );
    panel
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(iteration: usize, block: Block, asr: f64, note: &str) -> HistoryEntry {
        HistoryEntry {
            iteration,
            block,
            asr_bps_hz: asr,
            objective_bps_hz: asr,
            solver_status: crate::plan_file::StepStatus::ClosedForm,
            seconds: 0.0,
            accepted: true,
            note: note.into(),
        }
    }

    #[test]
    fn starts_split_at_init_rows_and_best_so_far_never_falls() {
        let h = vec![
            row(0, Block::Init, 1.0, "start: baseline"),
            row(1, Block::PowerStep, 1.5, "start: baseline"),
            row(1, Block::Joint, 1.4, "start: baseline"),
            row(0, Block::Init, 0.5, "start: hover"),
            row(1, Block::PowerStep, 2.0, "start: hover"),
            row(
                3,
                Block::Init,
                2.0,
                "start: the best end point, for the mode search",
            ),
        ];
        let s = starts(&h);
        let names: Vec<&str> = s.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["baseline", "hover", "mode search (best end point)"]);
        assert_eq!(s[0].1.len(), 3);
        assert_eq!(
            best_so_far(s[0].1),
            vec![(0.0, 1.0), (1.0, 1.5), (2.0, 1.5)]
        );
        assert_eq!(
            per_iteration(&h[..3]),
            vec![(0, 1.0, 1.0), (1, 1.4, 1.4)],
            "the last row of an iteration"
        );
    }
}
