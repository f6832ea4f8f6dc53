//! Golden outputs: plans, summaries and sweep CSVs of the paper mission and four variants, for
//! every planning method, compared byte for byte (SHA-256) with stored digests. Two suites:
//!
//! - **Today's outputs** (`tests/data/golden.json`): the default run (fixed-rate codes), so a
//!   change that moves any output byte fails until it regenerates the digests and says why.
//! - **The pre-refactor commit** (`tests/data/golden-569d17e-projected.json`): the restructuring
//!   (issue 13) kept behaviour, so today's outputs with the genie rates of that commit
//!   (`--rates adaptive`, `simulation.rates = "adaptive"` in sweeps), with the fields and
//!   columns added since removed ([`ADDED_PLAN_FIELDS`], [`ADDED_SUMMARY_FIELDS`],
//!   [`ADDED_SWEEP_COLUMNS`]) and re-serialised, must equal the same canonical form of the
//!   files written by the binary of 569d17e, the commit before the restructuring. This suite
//!   covers the methods whose outputs nothing has changed on purpose since: `baseline` and
//!   `paper` ([`PRE_REFACTOR_METHODS`]). Since issue 30 changed the Monte Carlo's generator it
//!   compares their plans only ([`RETIRED_PRE_REFACTOR_FILES`]). `eh-aware` was in it, and identical but for one plan
//!   (below), until the planner-speed issue (14) changed how it climbs (an explore pass and a
//!   refine pass); its plans are now held by their quality instead: tests/planner/yardstick.rs
//!   checks every scheme's true ASR on the five missions against the values before that
//!   change (minus at most 1e-4) and against the yardstick.
//!
//!   The one difference `eh-aware` had with 569d17e: the restructuring put the least power
//!   that meets EH in one function (`LinkModel::least_power_for_eh`). Before it, eh-aware's
//!   power step had its own copy, `[deficit / gain]_+`, while Algorithm 1's counted a deficit
//!   of at most 1e-15 mW as none. In `eve_moved` one GJT slot's deficit lies in that range, so
//!   one grid candidate moved by ~1e-17 mW in a slot whose secrecy rate is clipped at 0; the
//!   design, status and summary were identical, and with the old copy put back the plan was
//!   byte-identical.
//!
//! History. At the restructuring the MCAP recordings were compared too (their digests of that
//! commit: `tests/data/golden-569d17e.json`) and were identical but for the same case; the
//! recorder was rewritten afterwards on purpose (issues 16 and 18) and the recordings are
//! checked by their own tests (tests/record), with the official readers.
//!
//! A change that is meant to change outputs regenerates today's digests, and says why in its
//! commit (the pre-refactor digests are made once, with the old binary):
//!
//! ```text
//! UAVSIM_GOLDEN_WRITE=1 cargo test --release --test lib -- golden::outputs_match
//! UAVSIM_GOLDEN_WRITE=1 UAVSIM_GOLDEN_BIN=/path/to/uavsim-569d17e \
//!     cargo test --release --test lib -- golden::pre_refactor
//! ```
//!
//! `UAVSIM_GOLDEN_BIN=/path/to/uavsim` runs the cases with another binary. Plan files are
//! compared with their wall-clock fields (`plan_seconds`, each history entry's `seconds`) set to
//! 0; nothing else is normalised.

use serde_json::Value;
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

/// Plan fields added since 569d17e (fixed-rate coding): `mission.simulation.rates`, and per
/// scheme the wiretap code.
const ADDED_PLAN_FIELDS: [&str; 2] = ["codeword_rate_bps_hz", "secrecy_rate_bps_hz"];
/// Summary fields added since 569d17e, per scheme.
const ADDED_SUMMARY_FIELDS: [&str; 2] = ["connection_outage_probability", "rates"];

/// The methods of the pre-refactor suite (plans and the sweep): those whose outputs have not
/// changed on purpose since 569d17e.
const PRE_REFACTOR_METHODS: [&str; 2] = ["baseline", "paper"];

/// One golden suite: where its digests live, the extra arguments of its runs and the sweep
/// files' extra lines, and how an output is put in canonical form before it is hashed.
struct Suite {
    data: &'static str,
    /// The planning methods of its plan-and-fly cases and of its sweeps.
    methods: &'static [&'static str],
    sweep_methods: &'static [&'static str],
    plan_args: &'static [&'static str],
    sweep_lines: &'static str,
    canonical_plan: fn(&[u8]) -> Vec<Vec<u8>>,
    canonical_summary: fn(&[u8]) -> Vec<u8>,
    canonical_csv: fn(&[u8]) -> Vec<u8>,
}

impl Suite {
    /// The suite's extra run arguments and sweep lines. 569d17e has one rate model and knows
    /// neither, so its digests are written without them (`UAVSIM_GOLDEN_BIN` and
    /// `UAVSIM_GOLDEN_WRITE` both set, for the pre-refactor suite).
    fn extras(&self) -> (&'static [&'static str], &'static str) {
        let writing_old = std::env::var_os("UAVSIM_GOLDEN_BIN").is_some()
            && std::env::var_os("UAVSIM_GOLDEN_WRITE").is_some()
            && self.data == PRE_REFACTOR.data;
        if writing_old {
            (&[], "")
        } else {
            (self.plan_args, self.sweep_lines)
        }
    }
}

/// Today's outputs, as written.
const TODAY: Suite = Suite {
    data: "tests/data/golden.json",
    methods: &METHODS,
    sweep_methods: &SWEEP_METHODS,
    plan_args: &[],
    sweep_lines: "",
    canonical_plan: |b| vec![serialise(&plan_without_wall_clock(b))],
    canonical_summary: |b| b.to_vec(),
    canonical_csv: |b| b.to_vec(),
};

/// Today's outputs with 569d17e's rate model and without the fields added since.
const PRE_REFACTOR: Suite = Suite {
    data: "tests/data/golden-569d17e-projected.json",
    methods: &PRE_REFACTOR_METHODS,
    sweep_methods: &["paper"],
    plan_args: &["--rates", "adaptive"],
    sweep_lines: "set = [\"simulation.rates=\\\"adaptive\\\"\"]\n",
    canonical_plan: |b| {
        let mut v = plan_without_wall_clock(b);
        if let Some(sim) = v["mission"].get_mut("simulation") {
            remove_field(sim, "rates");
        }
        for s in v["schemes"].as_array_mut().expect("schemes") {
            ADDED_PLAN_FIELDS.iter().for_each(|f| remove_field(s, f));
        }
        let full = serialise(&v);
        for s in v["schemes"].as_array_mut().expect("schemes") {
            for h in s["history"].as_array_mut().expect("history") {
                for number in ["asr_bps_hz", "objective_bps_hz", "note"] {
                    remove_field(h, number);
                }
            }
        }
        vec![full, serialise(&v)]
    },
    canonical_summary: |b| {
        let mut v: Value = serde_json::from_slice(b).expect("summary JSON");
        for s in v["schemes"].as_array_mut().expect("schemes") {
            ADDED_SUMMARY_FIELDS.iter().for_each(|f| remove_field(s, f));
            remove_field(&mut s["distributions"], "connection_outage_probability");
        }
        serialise(&v)
    },
    canonical_csv: csv_with_old_columns,
};

/// results.csv columns added since 569d17e.
const ADDED_SWEEP_COLUMNS: [&str; 4] = [
    "rates",
    "connection_outage_probability",
    "predicted_delivered_asr_bps_hz",
    "backoff_delivered_asr_bps_hz",
];

/// A results.csv without [`ADDED_SWEEP_COLUMNS`] (those it has), re-written.
fn csv_with_old_columns(bytes: &[u8]) -> Vec<u8> {
    let mut reader = csv::Reader::from_reader(bytes);
    let header = reader.headers().expect("CSV header").clone();
    let keep: Vec<usize> = (0..header.len())
        .filter(|&i| !ADDED_SWEEP_COLUMNS.contains(&&header[i]))
        .collect();
    let mut writer = csv::Writer::from_writer(Vec::new());
    writer
        .write_record(keep.iter().map(|&i| &header[i]))
        .unwrap();
    for row in reader.records() {
        let row = row.expect("CSV row");
        writer.write_record(keep.iter().map(|&i| &row[i])).unwrap();
    }
    writer.into_inner().unwrap()
}

fn remove_field(v: &mut Value, field: &str) {
    if let Some(map) = v.as_object_mut() {
        map.remove(field);
    }
}

fn serialise(v: &Value) -> Vec<u8> {
    serde_json::to_vec_pretty(v).expect("serialise")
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

/// A plan file with its wall-clock fields set to 0.
fn plan_without_wall_clock(bytes: &[u8]) -> Value {
    let mut v: Value = serde_json::from_slice(bytes).expect("plan JSON");
    for s in v["schemes"].as_array_mut().expect("schemes") {
        s["plan_seconds"] = 0.0.into();
        for h in s["history"].as_array_mut().expect("history") {
            h["seconds"] = 0.0.into();
        }
    }
    v
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("uavsim-golden-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// plan-and-fly of one mission and method: the digests of its plan (and, where the suite
/// makes two canonical forms, of the plan's design) and summary.
fn plan_and_fly_digests(
    suite: &Suite,
    mission: &str,
    sets: &[&str],
    method: &str,
) -> BTreeMap<String, String> {
    let dir = scratch(&format!("{}-{mission}-{method}", suite.plan_args.len()));
    let mut args: Vec<String> = vec!["plan-and-fly".into()];
    for s in sets
        .iter()
        .copied()
        .chain([format!("planner.method={method}").as_str()])
    {
        args.extend(["--set".into(), s.to_string()]);
    }
    let fixed = ["--runs", RUNS, "--record-runs", "0", "--out"];
    args.extend(fixed.iter().map(|s| s.to_string()));
    args.push(dir.display().to_string());
    args.extend(suite.extras().0.iter().map(|s| s.to_string()));
    run(&args);
    let read = |f: &str| std::fs::read(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
    let mut d = BTreeMap::new();
    let plan = (suite.canonical_plan)(&read("paper.plan.json"));
    d.insert("plan".into(), sha256(&plan[0]));
    if let Some(design) = plan.get(1) {
        d.insert("plan-design".into(), sha256(design));
    }
    let summary = (suite.canonical_summary)(&read("paper.summary.json"));
    d.insert("summary".into(), sha256(&summary));
    let _ = std::fs::remove_dir_all(&dir);
    d
}

/// A three-point sweep of the eavesdropper radius with `method`: the digest of results.csv.
fn sweep_digest(suite: &Suite, method: &str) -> String {
    let dir = scratch(&format!("{}-sweep-{method}", suite.plan_args.len()));
    let file = dir.join("sweep.toml");
    std::fs::write(
        &file,
        format!(
            "name = \"golden\"\n{}method = \"{method}\"\nruns = 100\nseed = 3\n\
             [[parameter]]\nkey = \"geometry.eve_radius\"\nvalues = [0.1, 0.3, 0.5]\n",
            suite.extras().1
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
    let digest = sha256(&(suite.canonical_csv)(
        &std::fs::read(out.join("results.csv")).unwrap(),
    ));
    let _ = std::fs::remove_dir_all(&dir);
    digest
}

type Digests = BTreeMap<String, BTreeMap<String, String>>;

fn all_digests(suite: &Suite) -> Digests {
    let mut all = BTreeMap::new();
    for (mission, sets) in MISSIONS {
        for &method in suite.methods {
            all.insert(
                format!("{mission}/{method}"),
                plan_and_fly_digests(suite, mission, sets, method),
            );
        }
    }
    for &method in suite.sweep_methods {
        let mut d = BTreeMap::new();
        d.insert("results.csv".into(), sweep_digest(suite, method));
        all.insert(format!("sweep/{method}"), d);
    }
    all
}

/// Run `suite`; write its digests under `UAVSIM_GOLDEN_WRITE`, else return the stored ones,
/// today's, and the files that differ.
fn check(suite: &Suite) -> Option<(Digests, Vec<String>)> {
    let got = all_digests(suite);
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(suite.data);
    if std::env::var_os("UAVSIM_GOLDEN_WRITE").is_some() {
        let text = serde_json::to_string_pretty(&got).unwrap() + "\n";
        std::fs::write(&path, text).unwrap();
        eprintln!("wrote {}", path.display());
        return None;
    }
    let want: Digests =
        serde_json::from_slice(&std::fs::read(&path).expect(suite.data)).expect("golden JSON");
    assert_eq!(
        want.keys().collect::<Vec<_>>(),
        got.keys().collect::<Vec<_>>(),
        "the cases changed"
    );
    let mut differ = Vec::new();
    for (case, files) in &want {
        for (file, digest) in files {
            if got.get(case).and_then(|g| g.get(file)) != Some(digest) {
                differ.push(format!("{case} {file}"));
            }
        }
    }
    Some((want, differ))
}

#[test]
fn outputs_match_the_golden_digests() {
    if let Some((_, differ)) = check(&TODAY) {
        assert!(
            differ.is_empty(),
            "outputs differ from tests/data/golden.json: {differ:?}"
        );
    }
}

/// The pre-refactor suite's files that no longer compare: the Monte Carlo's outputs (the
/// summaries, and the sweep's results.csv, which holds them per point). Issue 30 replaced the
/// Monte Carlo's generator (xoshiro256++ for ChaCha8, for speed), so no output drawn from it
/// can equal 569d17e's byte for byte. What they showed, that the simulator kept its laws, is
/// shown instead by the flights against the exact predictions (tests/fly, tests/channel,
/// tests/reliability) and, for today's bytes, by today's suite.
const RETIRED_PRE_REFACTOR_FILES: [&str; 2] = ["summary", "results.csv"];

#[test]
fn pre_refactor_outputs_are_kept() {
    // The plans only: the sweeps hold Monte Carlo outputs alone (results.csv) and are not run.
    let plans_only = Suite {
        sweep_methods: &[],
        ..PRE_REFACTOR
    };
    if std::env::var_os("UAVSIM_GOLDEN_WRITE").is_some() {
        eprintln!("the pre-refactor digests are not rewritten (made once, by 569d17e's binary)");
        return;
    }
    let got = all_digests(&plans_only);
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(PRE_REFACTOR.data);
    let want: Digests =
        serde_json::from_slice(&std::fs::read(&path).expect(PRE_REFACTOR.data)).expect("JSON");
    let mut compared = 0;
    let mut differ = Vec::new();
    for (case, files) in want.iter().filter(|(case, _)| !case.starts_with("sweep/")) {
        assert!(files.contains_key("plan-design"), "{case} has its design");
        for (file, digest) in files {
            if RETIRED_PRE_REFACTOR_FILES.contains(&file.as_str()) {
                continue;
            }
            compared += 1;
            if got.get(case).and_then(|g| g.get(file)) != Some(digest) {
                differ.push(format!("{case} {file}"));
            }
        }
    }
    assert!(
        differ.is_empty(),
        "plans differ from 569d17e's (tests/data/golden-569d17e-projected.json): {differ:?}"
    );
    // Both plan forms of the five missions and the two methods.
    assert_eq!(compared, 2 * MISSIONS.len() * PRE_REFACTOR_METHODS.len());
}
