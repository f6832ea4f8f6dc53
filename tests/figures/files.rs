//! Run `figures` on a short mission and check every file: each figure listed in
//! measurements.json has a PNG, an SVG and a CSV; the PNG decodes and shows data in the
//! expected colours; the CSV has a header with units and one row per plotted point.

use super::{read_csv, run_figures, scratch, BIN};
use std::collections::HashSet;
use std::path::Path;
use std::process::Command;

/// The scheme colours of src/chart/style.rs (FUJ, GJT, WoJ).
const SCHEME_RGB: [[u8; 3]; 3] = [[0, 114, 178], [213, 94, 0], [0, 158, 115]];
/// The map role colours: S (black) and J (orange).
const ROLE_RGB: [[u8; 3]; 2] = [[0, 0, 0], [230, 159, 0]];

/// Figures with one panel (or group) per scheme, each drawn in the scheme's colour.
const PER_SCHEME: [&str; 10] = [
    "trajectories",
    "isr-vs-time",
    "see-vs-time",
    "power-vs-time",
    "zeta-vs-time",
    "hpe-total",
    "hpe-vs-time",
    "asr-histogram",
    "sweeps/eve-radius/asr-vs-eve-radius",
    "sweeps/eve-distance/asr-vs-eve-distance",
];

/// Decode a PNG; return (width, height, pixel counts of `colours`, the number of distinct
/// colours).
fn png_colours<const K: usize>(
    path: &Path,
    colours: &[[u8; 3]; K],
) -> (u32, u32, [usize; K], usize) {
    let (pixels, width, height) = crate::support::pixels::rgb_pixels(path);
    let mut counts = [0usize; K];
    let mut distinct = HashSet::new();
    for rgb in pixels {
        distinct.insert(rgb);
        for (k, c) in colours.iter().enumerate() {
            if rgb.iter().zip(c).all(|(a, b)| a.abs_diff(*b) <= 8) {
                counts[k] += 1;
            }
        }
    }
    (width, height, counts, distinct.len())
}

fn check_files(dir: &Path, stem: &str) {
    let png = dir.join(format!("{stem}.png"));
    let (w, h, _, distinct) = png_colours(&png, &SCHEME_RGB);
    assert!(w >= 600 && h >= 400, "{stem}.png is {w} x {h}");
    assert!(distinct > 3, "{stem}.png has only {distinct} colours");

    let text = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
    assert!(
        text.starts_with("<svg"),
        "{stem}.svg does not start with <svg"
    );
    assert!(
        text.trim_end().ends_with("</svg>"),
        "{stem}.svg is not closed"
    );
    assert!(text.contains("<polyline") || text.contains("<path") || text.contains("<rect"));

    let (header, rows) = read_csv(&dir.join(format!("{stem}.csv")));
    assert!(rows.len() >= 2, "{stem}.csv has {} rows", rows.len());
    // Units ride in the column names: at least one numeric column names its unit.
    let units = [
        "_s",
        "_bps_hz",
        "_mw",
        "_lu",
        "_percent",
        "_per_mw",
        "zeta",
        "iteration",
        "step",
        "share_of_runs",
        "probability",
    ];
    assert!(
        header.iter().any(|h| units.iter().any(|u| h.ends_with(u))),
        "{stem}.csv header {header:?}"
    );
    for r in &rows {
        assert_eq!(r.len(), header.len(), "{stem}.csv row {r:?}");
    }
}

#[test]
fn figures_writes_png_svg_and_csv_for_every_figure() {
    let dir = scratch("files");
    run_figures(&dir, &["--sweep-points", "3"]);
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("measurements.json")).unwrap())
            .unwrap();
    let stems: Vec<String> = m["figures"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap().to_string())
        .collect();
    for stem in PER_SCHEME.iter().chain(&[
        "asr-vs-step",
        "trajectories-fuj",
        "trajectories-gjt",
        "trajectories-woj",
        "secrecy-outage-vs-time",
        "sweeps/eve-radius/harvested-vs-eve-radius",
    ]) {
        assert!(stems.iter().any(|s| s == stem), "{stem} not in {stems:?}");
    }
    for stem in &stems {
        check_files(&dir, stem);
    }
    // The per-scheme figures show every scheme's colour in data, not only in a legend.
    for stem in PER_SCHEME {
        let (_, _, counts, _) = png_colours(&dir.join(format!("{stem}.png")), &SCHEME_RGB);
        assert!(
            counts.iter().all(|&c| c >= 150),
            "{stem}.png: scheme colour pixels {counts:?}"
        );
    }
    // A scheme's map is drawn in role colours (S black, J orange), not in scheme colours.
    let (_, _, roles, _) = png_colours(&dir.join("trajectories-gjt.png"), &ROLE_RGB);
    assert!(
        roles.iter().all(|&c| c >= 300),
        "role colour pixels {roles:?}"
    );
    let (_, _, schemes, _) = png_colours(&dir.join("trajectories-gjt.png"), &SCHEME_RGB);
    assert!(
        schemes.iter().all(|&c| c < 50),
        "scheme colours on a role map {schemes:?}"
    );

    assert_eq!(m["format"], "uavsim-measurements");
    assert_eq!(m["slots"], 20);
    assert_eq!(m["runs"], 40);
    assert_eq!(m["seed"], 1);
    assert_eq!(m["mission"], "paper");
    assert_eq!(m["method"], uavsim::mission::Method::DEFAULT.name());
    assert_eq!(m["plan_digest"].as_str().unwrap().len(), 64);
    assert_eq!(m["mission_table"]["time"]["slots"], 20);
    assert_eq!(m["schemes"].as_array().unwrap().len(), 3);
    let sweeps = m["sweeps"].as_array().unwrap();
    assert_eq!(sweeps.len(), 2);
    for s in sweeps {
        for c in s["curves"].as_array().unwrap() {
            // --sweep-points 3 keeps the first, the middle and the last value.
            assert_eq!(c["x"].as_array().unwrap().len(), 3, "{}", s["name"]);
            assert!(
                c["realised_asr_fit"]["slope_se"].is_number(),
                "{}",
                s["name"]
            );
        }
    }
    let radius = &sweeps[0]["curves"][0]["x"];
    assert_eq!(radius[0].as_f64(), Some(0.1));
    assert_eq!(radius[2].as_f64(), Some(0.5));
}

#[test]
fn figures_follow_the_method_and_rerun_in_place() {
    let dir = scratch("method");
    // The mission's planner.method is used...
    run_figures(
        &dir,
        &[
            "--set",
            "planner.method=\"baseline\"",
            "--no-sweeps",
            "--commit",
            "abc123",
        ],
    );
    let read = || -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(dir.join("measurements.json")).unwrap())
            .unwrap()
    };
    let m = read();
    assert_eq!(m["method"], "baseline");
    assert_eq!(m["commit"], "abc123");
    assert!(m["sweeps"].as_array().unwrap().is_empty());
    for s in m["schemes"].as_array().unwrap() {
        assert_eq!(s["planned_asr_bps_hz"], s["baseline_planned_asr_bps_hz"]);
        assert_eq!(s["planner_status"], "not-optimised");
    }
    // The baseline does not iterate: no convergence figure.
    assert!(!dir.join("asr-vs-iteration.png").exists() && !dir.join("asr-vs-step.png").exists());
    let svg = std::fs::read_to_string(dir.join("isr-vs-time.svg")).unwrap();
    assert!(svg.contains("baseline method"));
    // ... and --method overrides it; a second run into the same directory (sweeps included)
    // replaces the first.
    run_figures(&dir, &["--method", "paper", "--sweep-points", "2"]);
    run_figures(&dir, &["--method", "paper", "--sweep-points", "2"]);
    let m = read();
    assert_eq!(m["method"], "paper");
    assert_eq!(m["sweeps"].as_array().unwrap().len(), 2);
    for s in m["schemes"].as_array().unwrap() {
        // Algorithm 1 ran (its history has at least one iteration), not the baseline.
        assert_ne!(s["planner_status"], "not-optimised");
        assert!(s["iterations"].as_u64().unwrap() >= 1);
    }
    // Algorithm 1 keeps its own iteration plot, with whole iterations on the x axis.
    let (header, rows) = read_csv(&dir.join("asr-vs-iteration.csv"));
    assert_eq!(header, ["panel", "series", "iteration", "bps_hz"]);
    assert!(rows
        .iter()
        .all(|r| r[2].parse::<f64>().unwrap().fract() == 0.0));
    let manifest = std::fs::read_to_string(dir.join("sweeps/eve-radius/manifest.json")).unwrap();
    assert!(
        manifest.contains("\"method\": \"paper\""),
        "the sweep ran with --method"
    );
    let svg = std::fs::read_to_string(dir.join("isr-vs-time.svg")).unwrap();
    assert!(svg.contains("paper method"));
}

#[test]
fn figures_refuse_bad_options() {
    let dir = scratch("bad");
    for args in [
        vec!["--runs", "0"],
        vec!["--sweep-points", "1"],
        vec!["--method", "nope"],
    ] {
        let o = Command::new(BIN)
            .args(["figures", "--out"])
            .arg(&dir)
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
    }
}
