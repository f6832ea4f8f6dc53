//! The CSV beside a figure holds exactly the plotted data: for four figures it is compared,
//! value for value (bit for bit: numbers are written in shortest round-trip form), with the
//! plan file `uavsim plan` writes for the same mission, and the sweep plot's CSV with the
//! sweep's results.csv.

use super::{read_csv, run_figures, scratch, BIN, SHORT};
use std::collections::HashMap;
use std::path::Path;
use std::process::Command;
use uavsim::plan_file::{PlanFile, SchemePlan};

fn num(s: &str) -> f64 {
    s.parse().unwrap_or_else(|_| panic!("not a number: {s:?}"))
}

/// The y values of (panel, series) in a per-slot CSV, by slot.
fn series(path: &Path, panel: &str, name: &str) -> Vec<f64> {
    let (header, rows) = read_csv(path);
    let col = |c: &str| header.iter().position(|h| h == c).unwrap();
    let (p, s, slot) = (col("panel"), col("series"), col("slot"));
    let y = header.len() - 1;
    let mut out: Vec<(usize, f64)> = rows
        .iter()
        .filter(|r| r[p] == panel && r[s] == name)
        .map(|r| (r[slot].parse().unwrap(), num(&r[y])))
        .collect();
    out.sort_by_key(|v| v.0);
    assert!(
        out.iter().enumerate().all(|(i, v)| v.0 == i),
        "{}: slots of {panel} {name}",
        path.display()
    );
    out.into_iter().map(|v| v.1).collect()
}

/// The route `item` of a map CSV, by slot.
fn route(path: &Path, item: &str) -> Vec<[f64; 2]> {
    let (header, rows) = read_csv(path);
    assert_eq!(
        header,
        ["item", "kind", "slot", "x_lu", "y_lu", "radius_lu"]
    );
    rows.iter()
        .filter(|r| r[0] == item && r[1] == "route")
        .enumerate()
        .map(|(i, r)| {
            assert_eq!(r[2], i.to_string());
            [num(&r[3]), num(&r[4])]
        })
        .collect()
}

fn xy(v: &[uavsim::geom::Vec2]) -> Vec<[f64; 2]> {
    v.iter().map(|q| [q.x, q.y]).collect()
}

fn check_plan_figures(dir: &Path, p: &SchemePlan, method: &str) {
    let s = p.scheme.name();
    assert_eq!(
        series(&dir.join("isr-vs-time.csv"), s, method),
        p.isr_bps_hz,
        "{s} ISR"
    );
    let power = dir.join("power-vs-time.csv");
    assert_eq!(
        series(&power, s, "P_S, source"),
        p.design.p_s_mw(),
        "{s} P_S"
    );
    if p.scheme.has_jammer() {
        assert_eq!(
            series(&power, s, "P_J, jammer"),
            p.design.p_j_mw(),
            "{s} P_J"
        );
    }
    assert_eq!(
        series(&dir.join("zeta-vs-time.csv"), s, "zeta"),
        p.design.zeta(),
        "{s} zeta"
    );
    let map = dir.join(format!("trajectories-{}.csv", s.to_ascii_lowercase()));
    assert_eq!(route(&map, "S (source)"), xy(p.design.q_s()), "{s} q_S");
    if p.scheme.has_jammer() {
        assert_eq!(route(&map, "J (jammer)"), xy(p.design.q_j()), "{s} q_J");
    }
    let all = dir.join("trajectories.csv");
    assert_eq!(
        route(&all, &format!("{s} S")),
        xy(p.design.q_s()),
        "{s} q_S, all schemes"
    );
}

/// Per (panel, series) of asr-vs-step.csv: the best-so-far never falls, and the best over a
/// panel's starts is the plan's ASR.
fn check_convergence(dir: &Path, plans: &[SchemePlan]) {
    let (header, rows) = read_csv(&dir.join("asr-vs-step.csv"));
    assert_eq!(header, ["panel", "series", "step", "best_asr_bps_hz"]);
    let mut lines: HashMap<(String, String), Vec<f64>> = HashMap::new();
    for r in &rows {
        lines
            .entry((r[0].clone(), r[1].clone()))
            .or_default()
            .push(num(&r[3]));
    }
    for ((panel, name), ys) in &lines {
        assert!(
            ys.windows(2).all(|w| w[1] >= w[0]),
            "{panel} {name} falls: {ys:?}"
        );
    }
    for p in plans {
        let best = lines
            .iter()
            .filter(|((panel, _), _)| panel == p.scheme.name())
            .flat_map(|(_, ys)| ys.iter().copied())
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(
            (best - p.asr_bps_hz).abs() <= 1e-12 * p.asr_bps_hz.abs().max(1.0),
            "{}",
            p.scheme
        );
    }
}

/// The sweep plot's realised ASR and its interval are results.csv's.
fn check_sweep_plot(dir: &Path) {
    let (rh, rows) = read_csv(&dir.join("sweeps/eve-radius/results.csv"));
    let col = |c: &str| rh.iter().position(|h| h == c).unwrap();
    let (x, s, mean, lo, hi) = (
        col("geometry.eve_radius"),
        col("scheme"),
        col("realised_asr_mean_bps_hz"),
        col("realised_asr_ci95_low_bps_hz"),
        col("realised_asr_ci95_high_bps_hz"),
    );
    let (ph, plotted) = read_csv(&dir.join("sweeps/eve-radius/asr-vs-eve-radius.csv"));
    assert_eq!(
        ph,
        [
            "panel",
            "series",
            "geometry.eve_radius_lu",
            "asr_bps_hz",
            "asr_ci95_low_bps_hz",
            "asr_ci95_high_bps_hz"
        ]
    );
    let realised: Vec<&Vec<String>> = plotted
        .iter()
        .filter(|r| r[1].starts_with("realised"))
        .collect();
    assert_eq!(realised.len(), rows.len());
    for r in &rows {
        let p = realised
            .iter()
            .find(|q| q[0] == r[s] && num(&q[2]) == num(&r[x]))
            .unwrap_or_else(|| panic!("no plotted point for {r:?}"));
        assert_eq!(
            [num(&p[3]), num(&p[4]), num(&p[5])],
            [num(&r[mean]), num(&r[lo]), num(&r[hi])]
        );
    }
}

#[test]
fn figure_csvs_hold_the_plan_files_values() {
    let dir = scratch("data");
    let plan_path = dir.join("plan.json");
    let o = Command::new(BIN)
        .arg("plan")
        .args(SHORT)
        .arg("-o")
        .arg(&plan_path)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let plan = PlanFile::read(&plan_path).unwrap();
    let method = plan.schemes[0].method.name();
    let figs = dir.join("figures");
    run_figures(&figs, &["--sweep-points", "2"]);
    for p in &plan.schemes {
        check_plan_figures(&figs, p, method);
    }
    check_convergence(&figs, &plan.schemes);
    check_sweep_plot(&figs);
}
