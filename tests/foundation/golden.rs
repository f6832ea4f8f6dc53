//! Golden outputs: plans, summaries and sweep CSVs of the paper mission and four variants, for
//! every planning method, compared byte for byte (SHA-256) with the digests in
//! `tests/data/golden.json`.
//!
//! History. The restructuring (issue 13) was checked with this test, then also over the MCAP
//! recordings, against the digests written by the binary of the commit before it (569d17e):
//! every plan, summary, MCAP and sweep CSV was identical but the plan and MCAP of
//! `eve_moved/eh-aware` (those digests, with the MCAPs': `tests/data/golden-569d17e.json`),
//! where one history entry's objective (GJT, iteration 2) differs in its
//! last two digits (0.422358975636455 against 0.42235897563643443: a sum taken in another
//! order); its design and summary are identical. Fixed-rate coding then changed the outputs
//! on purpose (the codes in the plan, fixed rates in the summary, new sweep columns) and the
//! digests were rewritten by the binary of that commit. The recordings are checked by their
//! own tests (tests/record), with the official readers.
//!
//! A change that is meant to change outputs regenerates them, and says why in its commit:
//!
//! ```text
//! UAVSIM_GOLDEN_WRITE=1 cargo test --release --test lib -- golden
//! ```
//!
//! `UAVSIM_GOLDEN_BIN=/path/to/uavsim` runs the cases with another binary (how the digests of an
//! older commit are made). Plan files are compared with their wall-clock fields (`plan_seconds`,
//! each history entry's `seconds`) set to 0; nothing else is normalised.

use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The missions: the paper mission and four variants (`--set` overrides).
const MISSIONS: [(&str, &[&str]); 5] = [
    ("paper", &[]),
    ("eve_moved", &["geometry.eve_estimate=[0.8, 0.0]"]),
    ("radius05", &["geometry.eve_radius=0.5"]),
    ("alpha3", &["link.path_loss_exponent=3.0"]),
    ("longer", &["time.duration_s=2.5", "time.slots=125"]),
];
const METHODS: [&str; 3] = ["baseline", "paper", "eh-aware"];
const RUNS: &str = "200";
const SWEEP_METHODS: [&str; 2] = ["paper", "eh-aware"];

fn golden_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/golden.json")
}

fn binary() -> PathBuf {
    std::env::var_os("UAVSIM_GOLDEN_BIN")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_BIN_EXE_uavsim")))
}

fn sha256(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

fn run(args: &[String]) {
    let out = Command::new(binary())
        .args(args)
        .output()
        .expect("run uavsim");
    assert!(
        out.status.success(),
        "uavsim {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A plan file with its wall-clock fields set to 0, re-serialised.
fn plan_without_wall_clock(bytes: &[u8]) -> Vec<u8> {
    let mut v: serde_json::Value = serde_json::from_slice(bytes).expect("plan JSON");
    for s in v["schemes"].as_array_mut().expect("schemes") {
        s["plan_seconds"] = 0.0.into();
        for h in s["history"].as_array_mut().expect("history") {
            h["seconds"] = 0.0.into();
        }
    }
    serde_json::to_vec_pretty(&v).expect("serialise")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("uavsim-golden-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// plan-and-fly of one mission and method: the digests of its plan and summary.
fn plan_and_fly_digests(mission: &str, sets: &[&str], method: &str) -> BTreeMap<String, String> {
    let dir = scratch(&format!("{mission}-{method}"));
    let mut args: Vec<String> = vec!["plan-and-fly".into()];
    for s in sets
        .iter()
        .copied()
        .chain([format!("planner.method={method}").as_str()])
    {
        args.extend(["--set".into(), s.to_string()]);
    }
    args.extend(
        ["--runs", RUNS, "--record-runs", "0", "--out"]
            .iter()
            .map(|s| s.to_string()),
    );
    args.push(dir.display().to_string());
    run(&args);
    let read = |f: &str| std::fs::read(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
    let mut d = BTreeMap::new();
    d.insert(
        "plan".into(),
        sha256(&plan_without_wall_clock(&read("paper.plan.json"))),
    );
    d.insert("summary".into(), sha256(&read("paper.summary.json")));
    let _ = std::fs::remove_dir_all(&dir);
    d
}

/// A three-point sweep of the eavesdropper radius with `method`: the digest of results.csv.
fn sweep_digest(method: &str) -> String {
    let dir = scratch(&format!("sweep-{method}"));
    let file = dir.join("sweep.toml");
    std::fs::write(
        &file,
        format!(
            "name = \"golden\"\nmethod = \"{method}\"\nruns = 100\nseed = 3\n\
             [[parameter]]\nkey = \"geometry.eve_radius\"\nvalues = [0.1, 0.3, 0.5]\n"
        ),
    )
    .unwrap();
    let out = dir.join("out");
    run(&[
        "sweep".into(),
        file.display().to_string(),
        "--out".into(),
        out.display().to_string(),
    ]);
    let digest = sha256(&std::fs::read(out.join("results.csv")).unwrap());
    let _ = std::fs::remove_dir_all(&dir);
    digest
}

fn all_digests() -> BTreeMap<String, BTreeMap<String, String>> {
    let mut all = BTreeMap::new();
    for (mission, sets) in MISSIONS {
        for method in METHODS {
            all.insert(
                format!("{mission}/{method}"),
                plan_and_fly_digests(mission, sets, method),
            );
        }
    }
    for method in SWEEP_METHODS {
        let mut d = BTreeMap::new();
        d.insert("results.csv".into(), sweep_digest(method));
        all.insert(format!("sweep/{method}"), d);
    }
    all
}

#[test]
fn outputs_match_the_golden_digests() {
    let got = all_digests();
    if std::env::var_os("UAVSIM_GOLDEN_WRITE").is_some() {
        let text = serde_json::to_string_pretty(&got).unwrap() + "\n";
        std::fs::create_dir_all(golden_path().parent().unwrap()).unwrap();
        std::fs::write(golden_path(), text).unwrap();
        eprintln!("wrote {}", golden_path().display());
        return;
    }
    let want: BTreeMap<String, BTreeMap<String, String>> =
        serde_json::from_slice(&std::fs::read(golden_path()).expect("tests/data/golden.json"))
            .expect("golden JSON");
    let mut differ = Vec::new();
    for (case, files) in &want {
        for (file, digest) in files {
            if got.get(case).and_then(|g| g.get(file)) != Some(digest) {
                differ.push(format!("{case} {file}"));
            }
        }
    }
    assert_eq!(
        want.keys().collect::<Vec<_>>(),
        got.keys().collect::<Vec<_>>(),
        "the cases changed"
    );
    assert!(
        differ.is_empty(),
        "outputs differ from tests/data/golden.json: {differ:?}"
    );
}
