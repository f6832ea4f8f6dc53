//! Recorders: MCAP and Rerun files of the paper mission, checked by the readers users rely on
//! (tools/check_recordings), deterministic and atomic.

pub mod fixture;

use std::path::PathBuf;
use uavsim::record::{write_recordings, Format};

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("record").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn explore() {
    let dir = scratch("explore");
    let m = fixture::paper_mission(&[]);
    let plan = fixture::baseline_plan(&m);
    let runs = fixture::mean_channel_runs(&plan, 3);
    std::fs::write(dir.join("plan.json"), serde_json::to_string_pretty(&plan).unwrap()).unwrap();
    std::fs::write(dir.join("runs.json"), serde_json::to_string(&runs).unwrap()).unwrap();
    let out = write_recordings(&dir, "paper", &plan, &runs, &Format::all()).unwrap();
    eprintln!("{out:?}");
}
