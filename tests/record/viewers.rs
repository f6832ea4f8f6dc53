//! The paper recordings opened in the real viewers, at the mission's start and middle, with
//! the project's tools (tools/viewers/): the Rerun viewer 0.36.3 (native, software Vulkan
//! under Xvfb) must draw a frame that is not black, blank or an error frame, with every
//! scheme's colour in it, and log no error, and its middle shot must show another scene than
//! its start shot; Foxglove Studio 1.48 (headless Chromium) with
//! tools/foxglove-layout.json must raise no page error and list no problem.
//!
//! They install Debian packages (xvfb, mesa-vulkan-drivers, chromium) and npm packages on
//! first use and take a minute each, so they are `#[ignore]`d: `cargo test` lists them as
//! ignored (not as passed), and `.ci/run` runs them with `--ignored`:
//!   cargo test --release --all-features --test lib -- record::viewers --ignored
//! Run so where a viewer cannot start, they fail and say why.

use super::{fixture, recording, scratch, REPO};
use crate::support::pixels::rgb_pixels;
use std::path::Path;
use std::process::Command;
use uavsim::record::{write_recordings, Format};

/// The paper mission's recordings (baseline plans, 3 runs per scheme) in a fresh directory.
fn paper_recordings(name: &str, formats: &[Format]) -> std::path::PathBuf {
    let dir = scratch(name);
    let mission = fixture::paper_mission(&[]);
    let plan = fixture::baseline_plan(&mission);
    let runs = fixture::mean_channel_runs(&plan, 3);
    write_recordings(&dir, "paper", &plan, &runs, formats).unwrap();
    dir
}

/// Run a viewer tool; panics with its output when it fails.
fn tool(script: &str, args: &[&std::ffi::OsStr]) -> String {
    let path = Path::new(REPO).join("tools/viewers").join(script);
    let out = Command::new("bash")
        .arg(&path)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", path.display()));
    let text =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "{script} {args:?} failed ({}):\n{text}",
        out.status
    );
    text
}

/// Half the paper mission's duration (T = 2 s), as the tools take it.
const MIDDLE_S: &str = "1.0";

#[cfg(feature = "rerun")]
#[test]
#[ignore = "opens the real Rerun viewer (installs xvfb, mesa-vulkan-drivers, rerun-sdk on \
            first use): .ci/run runs it with --ignored"]
fn the_paper_rrd_opens_in_the_rerun_viewer_at_the_start_and_middle() {
    let dir = paper_recordings("viewer-rerun", &[Format::Rerun]);
    let rrd = recording(&dir, "rrd");
    for (time, tab, png) in [
        ("0", None, "start.png"),
        (MIDDLE_S, None, "middle.png"),
        (MIDDLE_S, Some("GJT"), "middle-gjt.png"),
    ] {
        let shot = dir.join(png);
        let mut args = vec![rrd.as_os_str(), shot.as_os_str(), time.as_ref()];
        if let Some(t) = tab {
            args.push(t.as_ref());
        }
        let out = tool("rerun-screenshot.sh", &args);
        assert!(shot.is_file(), "{out}");
    }
    // The middle is not the start: the UAVs have moved and their trails are drawn (a viewer
    // that ignored the time would give the same frame twice).
    let changed = scene_change(&dir.join("start.png"), &dir.join("middle.png"));
    assert!(
        changed >= MIN_SCENE_CHANGE,
        "the 3D scene of the middle shot differs from the start's in {:.3}% of its pixels \
         (at least {:.1}% expected)",
        100.0 * changed,
        100.0 * MIN_SCENE_CHANGE
    );
}

/// The least share of the 3D view's pixels that must differ between the start and middle
/// shots (measured: 0.80% on this test's recording, baseline plans with 3 runs per scheme;
/// 1.35% on the paper mission's eh-aware recording; the same frame twice gives 0).
const MIN_SCENE_CHANGE: f64 = 0.005;
/// Where the recording's blueprint puts the 3D view in the shot (fractions of width and
/// height: left, top, right, bottom), clear of the viewer's notifications at the top right.
const SCENE_BOX: [f64; 4] = [0.13, 0.08, 0.60, 0.84];
/// A pixel differs when one of its channels differs by more than this (of 255).
const PIXEL_TOLERANCE: u8 = 24;

/// The share of [`SCENE_BOX`]'s pixels that differ between two shots of one size.
fn scene_change(a: &Path, b: &Path) -> f64 {
    let ((pa, width, height), (pb, width_b, height_b)) = (rgb_pixels(a), rgb_pixels(b));
    assert_eq!(
        (width, height),
        (width_b, height_b),
        "shots of different sizes"
    );
    let (width, height) = (width as usize, height as usize);
    let [x0, y0, x1, y1] = SCENE_BOX;
    let (xs, ys) = (
        (x0 * width as f64) as usize..(x1 * width as f64) as usize,
        (y0 * height as f64) as usize..(y1 * height as f64) as usize,
    );
    let mut differ = 0usize;
    for y in ys.clone() {
        for x in xs.clone() {
            let (p, q) = (pa[y * width + x], pb[y * width + x]);
            differ += usize::from((0..3).any(|c| p[c].abs_diff(q[c]) > PIXEL_TOLERANCE));
        }
    }
    differ as f64 / (xs.len() * ys.len()) as f64
}

#[test]
#[ignore = "opens Foxglove Studio in headless Chromium (installs chromium and npm packages on \
            first use): .ci/run runs it with --ignored"]
fn the_paper_mcap_opens_in_foxglove_with_the_layout_at_the_start_and_middle() {
    let dir = paper_recordings("viewer-foxglove", &[Format::Mcap]);
    let mcap = recording(&dir, "mcap");
    let layout = Path::new(REPO).join("tools/foxglove-layout.json");
    for (time, png) in [("0", "start.png"), (MIDDLE_S, "middle.png")] {
        let shot = dir.join(png);
        let out = tool(
            "foxglove-screenshot.sh",
            &[
                mcap.as_os_str(),
                layout.as_os_str(),
                shot.as_os_str(),
                time.as_ref(),
                "GJT scene".as_ref(),
            ],
        );
        assert!(out.contains("problems: none"), "{out}");
        assert!(!out.contains("page error"), "{out}");
    }
}
