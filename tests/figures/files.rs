//! Run `figures` on a short mission and check every file.

use super::{scratch, BIN};
use std::collections::HashSet;
use std::path::Path;
use std::process::Command;

/// The scheme colours of src/figures/plot.rs (FUJ, GJT, WoJ).
const SCHEME_RGB: [[u8; 3]; 3] = [[0, 114, 178], [213, 94, 0], [0, 158, 115]];

/// Figures that show all three schemes.
const ALL_SCHEMES: [&str; 9] = [
    "asr-vs-iteration",
    "isr-vs-time",
    "see-vs-time",
    "power-vs-time",
    "zeta-vs-time",
    "hpe-vs-time",
    "asr-histogram",
    "sweeps/eve-radius/asr-vs-eve-radius",
    "sweeps/eve-distance/asr-vs-eve-distance",
];
/// Figures that show at least one scheme.
const SOME_SCHEMES: [&str; 5] = [
    "secrecy-outage-vs-time",
    "trajectories-fuj",
    "trajectories-gjt",
    "trajectories-woj",
    "sweeps/eve-radius/harvested-vs-eve-radius",
];

fn run_figures(out: &Path, extra: &[&str]) {
    let o = Command::new(BIN)
        .args(["figures", "--set", "time.slots=20", "--runs", "40"])
        .args(["--sweep-points", "2", "--sweep-runs", "10", "--out"])
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "figures failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Decode a PNG; return (width, height, the set of scheme colours found with their pixel
/// counts, the number of distinct colours).
fn png_colours(path: &Path) -> (u32, u32, [usize; 3], usize) {
    let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = match info.color_type {
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        t => panic!("{}: unexpected colour type {t:?}", path.display()),
    };
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    let mut counts = [0usize; 3];
    let mut distinct = HashSet::new();
    for px in buf[..info.buffer_size()].chunks(channels) {
        let rgb = [px[0], px[1], px[2]];
        distinct.insert(rgb);
        for (k, c) in SCHEME_RGB.iter().enumerate() {
            if rgb.iter().zip(c).all(|(a, b)| a.abs_diff(*b) <= 8) {
                counts[k] += 1;
            }
        }
    }
    (info.width, info.height, counts, distinct.len())
}

fn svg_hex(rgb: [u8; 3]) -> String {
    format!("#{:02X}{:02X}{:02X}", rgb[0], rgb[1], rgb[2])
}

fn check_figure(dir: &Path, stem: &str, all_schemes: bool) {
    let png = dir.join(format!("{stem}.png"));
    let svg = dir.join(format!("{stem}.svg"));
    assert!(png.is_file(), "missing {}", png.display());
    assert!(svg.is_file(), "missing {}", svg.display());

    let (w, h, counts, distinct) = png_colours(&png);
    assert_eq!((w, h), (900, 600), "{stem}.png size");
    assert!(distinct > 3, "{stem}.png has only {distinct} colours");
    // A legend entry alone is under 60 pixels: 200 needs drawn data.
    let present: Vec<bool> = counts.iter().map(|&c| c >= 200).collect();
    if all_schemes {
        assert!(
            present.iter().all(|&p| p),
            "{stem}.png: scheme colour pixels {counts:?}"
        );
    } else {
        assert!(
            present.iter().any(|&p| p),
            "{stem}.png: no scheme colour ({counts:?})"
        );
    }

    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.starts_with("<svg"),
        "{stem}.svg does not start with <svg"
    );
    assert!(
        text.trim_end().ends_with("</svg>"),
        "{stem}.svg is not closed"
    );
    assert!(
        text.contains("<polyline") || text.contains("<path"),
        "{stem}.svg has no line elements"
    );
    assert!(text.contains("(s)") || text.contains("units") || text.contains("bits/s/Hz"));
    let upper = text.to_ascii_uppercase();
    let found: Vec<bool> = SCHEME_RGB
        .iter()
        .map(|&c| upper.contains(&svg_hex(c)))
        .collect();
    if all_schemes {
        assert!(found.iter().all(|&f| f), "{stem}.svg colours {found:?}");
    } else {
        assert!(found.iter().any(|&f| f), "{stem}.svg has no scheme colour");
    }
}

#[test]
fn figures_writes_every_file_decodable_and_not_blank() {
    let dir = scratch("files");
    run_figures(&dir, &[]);
    for stem in ALL_SCHEMES {
        check_figure(&dir, stem, true);
    }
    for stem in SOME_SCHEMES {
        check_figure(&dir, stem, false);
    }
    // The trajectory of a scheme is drawn in its own colour only.
    let (_, _, counts, _) = png_colours(&dir.join("trajectories-gjt.png"));
    assert!(
        counts[1] > 100 && counts[0] == 0 && counts[2] == 0,
        "{counts:?}"
    );

    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("measurements.json")).unwrap())
            .unwrap();
    assert_eq!(m["slots"], 20);
    assert_eq!(m["runs"], 40);
    assert_eq!(m["method"], uavsim::mission::Method::DEFAULT.name());
    assert_eq!(m["schemes"].as_array().unwrap().len(), 3);
    let sweeps = m["sweeps"].as_array().unwrap();
    assert_eq!(sweeps.len(), 2);
    for s in sweeps {
        for c in s["curves"].as_array().unwrap() {
            // --sweep-points 2 keeps the first and the last value.
            assert_eq!(c["x"].as_array().unwrap().len(), 2, "{}", s["name"]);
        }
    }
    let radius = &sweeps[0]["curves"][0]["x"];
    assert_eq!(radius[0].as_f64(), Some(0.1));
    assert_eq!(radius[1].as_f64(), Some(0.5));
}

#[test]
fn figures_follow_the_method_and_rerun_in_place() {
    let dir = scratch("method");
    // The mission's planner.method is used...
    run_figures(
        &dir,
        &["--set", "planner.method=\"baseline\"", "--no-sweeps"],
    );
    let read = || -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(dir.join("measurements.json")).unwrap())
            .unwrap()
    };
    let m = read();
    assert_eq!(m["method"], "baseline");
    assert!(m["sweeps"].as_array().unwrap().is_empty());
    for s in m["schemes"].as_array().unwrap() {
        assert_eq!(s["planned_asr_bps_hz"], s["baseline_planned_asr_bps_hz"]);
        assert_eq!(s["planner_status"], "not-optimised");
    }
    let svg = std::fs::read_to_string(dir.join("isr-vs-time.svg")).unwrap();
    assert!(svg.contains("baseline method"));
    // ... and --method overrides it; a second run into the same directory (sweeps included)
    // replaces the first.
    run_figures(&dir, &["--method", "paper"]);
    run_figures(&dir, &["--method", "paper"]);
    let m = read();
    assert_eq!(m["method"], "paper");
    assert_eq!(m["sweeps"].as_array().unwrap().len(), 2);
    for s in m["schemes"].as_array().unwrap() {
        // Algorithm 1 ran (its history has at least one iteration), not the baseline.
        assert_ne!(s["planner_status"], "not-optimised");
        assert!(s["iterations"].as_u64().unwrap() >= 1);
    }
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
