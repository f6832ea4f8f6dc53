//! Planner-speed benchmark of `eh-aware` (docs/performance.md, "Planner speed"):
//!
//! ```text
//! cargo bench --bench speed [-- [--reps R] [--slots 100,200,400,1000] [--yardstick]
//!                              [--sweep-points K]]
//! ```
//!
//! 1. **`plan --scheme all`** on paper.toml: the three schemes planned as `uavsim plan --scheme
//!    all` plans them (side by side on the machine's rayon pool), `R` repetitions (default 3),
//!    median. With `--yardstick`, the yardstick multi-start (`tools/yardstick/run.sh
//!    missions/paper.toml --scheme all --refine 0`: 6 IPOPT starts per scheme, no mode search)
//!    runs between the repetitions, so both medians come from one run on one machine state,
//!    and the bench prints their ratio.
//! 2. **Cost growth**: each scheme alone on a one-thread pool at N = each of `--slots` (T = 2
//!    s), the median of at least `R` runs per N, more while one N's runs add up to less than
//!    3 s (at most 25: the short runs at N = 100 are the noisiest, and the exponents hinge on
//!    them), the N taken in turn round by round so that a slow spell of the machine falls on
//!    all N alike; the exponent of the least-squares fit of `ln seconds` on `ln N`, and the
//!    end-to-end exponent `ln(t_last / t_first) / ln(N_last / N_first)`.
//! 3. **Sweep rate**: with `--sweep-points K` (default 0: skipped), the first `K` points of
//!    missions/sweeps/eve-radius.toml with `method = "eh-aware"`, run by the `uavsim sweep`
//!    binary on the machine's cores; points per minute.

mod common;
use common::median;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;
use uavsim::mission::{Method, Mission, Override};
use uavsim::plan::{plan_scheme, plan_schemes};
use uavsim::Scheme;

/// The bench's options.
struct Options {
    reps: usize,
    slots: Vec<usize>,
    yardstick: bool,
    sweep_points: usize,
}

fn options() -> Options {
    let mut o = Options {
        reps: 3,
        slots: vec![100, 200, 400, 1000],
        yardstick: false,
        sweep_points: 0,
    };
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut i = 0;
    while i < args.len() {
        let value = || args.get(i + 1).expect("a value after the flag");
        match args[i].as_str() {
            "--reps" => o.reps = value().parse().expect("--reps R"),
            "--slots" => {
                o.slots = value()
                    .split(',')
                    .map(|s| s.parse().expect("--slots N,N,..."))
                    .collect()
            }
            "--sweep-points" => o.sweep_points = value().parse().expect("--sweep-points K"),
            "--yardstick" => {
                o.yardstick = true;
                i += 1;
                continue;
            }
            _ => {
                // cargo bench passes `--bench`; anything else unknown is ignored likewise.
                i += 1;
                continue;
            }
        }
        i += 2;
    }
    o
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// One yardstick multi-start on paper.toml (wall seconds); panics when it fails.
fn yardstick_seconds(out: &Path) -> f64 {
    let t = Instant::now();
    let status = Command::new(root().join("tools/yardstick/run.sh"))
        .current_dir(root())
        .args(["missions/paper.toml", "--scheme", "all", "--refine", "0"])
        .arg("--json")
        .arg(out)
        .stdout(std::process::Stdio::null())
        .status()
        .expect("run tools/yardstick/run.sh");
    assert!(status.success(), "the yardstick failed: {status}");
    t.elapsed().as_secs_f64()
}

fn plan_all(reps: usize, yardstick: bool) {
    let m = Mission::load(None, &[]).unwrap();
    let ys_json = std::env::temp_dir().join(format!("uavsim-speed-{}.json", std::process::id()));
    let (mut ours, mut theirs) = (Vec::new(), Vec::new());
    let mut asr = Vec::new();
    for _ in 0..reps {
        let t = Instant::now();
        let plans = plan_schemes(&m, Scheme::all(), Method::EhAware).unwrap();
        ours.push(t.elapsed().as_secs_f64());
        asr = plans
            .iter()
            .map(|p| format!("{} {:.7}", p.scheme, p.asr_bps_hz))
            .collect();
        if yardstick {
            theirs.push(yardstick_seconds(&ys_json));
        }
    }
    let _ = std::fs::remove_file(&ys_json);
    let ours_median = median(ours.clone());
    println!(
        "plan --scheme all, paper.toml, {} threads: median {ours_median:.3} s of {ours:.3?} ({})",
        rayon::current_num_threads(),
        asr.join(", ")
    );
    if yardstick {
        let theirs_median = median(theirs.clone());
        println!(
            "yardstick multi-start (6 starts per scheme, --refine 0): median {theirs_median:.3} s \
             of {theirs:.3?}; eh-aware / yardstick = {:.3}",
            ours_median / theirs_median
        );
    }
}

/// The least-squares slope of `ln y` on `ln x`.
fn fitted_exponent(points: &[(f64, f64)]) -> f64 {
    let ln: Vec<(f64, f64)> = points.iter().map(|&(x, y)| (x.ln(), y.ln())).collect();
    let n = ln.len() as f64;
    let mx = ln.iter().map(|p| p.0).sum::<f64>() / n;
    let my = ln.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = ln.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = ln.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}

/// Runs of one N in the cost-growth part: at least `reps`, and more while they add up to less
/// than this (the small N, whose seconds are the noisiest and weigh most in the fit).
const MIN_SECONDS_PER_N: f64 = 3.0;
/// The most runs of one N.
const MAX_RUNS_PER_N: usize = 25;

fn cost_growth(slots: &[usize], reps: usize) {
    let one_thread = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    println!(
        "one scheme, one thread, T = 2 s (median seconds of at least {reps} runs per N, more \
         until {MIN_SECONDS_PER_N} s, at most {MAX_RUNS_PER_N}; the N taken in turn; ASR):"
    );
    let missions: Vec<Mission> = slots
        .iter()
        .map(|n| {
            Mission::load(
                None,
                &[Override::parse(&format!("time.slots={n}")).unwrap()],
            )
            .unwrap()
        })
        .collect();
    for &scheme in Scheme::all() {
        // Round by round, one run of every N that still needs one, so that a slow spell of
        // the machine falls on all N alike.
        let mut runs: Vec<Vec<f64>> = vec![Vec::new(); slots.len()];
        let mut asr = vec![0.0; slots.len()];
        let needs_more = |r: &Vec<f64>| {
            r.len() < reps.max(1)
                || (r.iter().sum::<f64>() < MIN_SECONDS_PER_N && r.len() < MAX_RUNS_PER_N)
        };
        while runs.iter().any(needs_more) {
            for (i, m) in missions.iter().enumerate() {
                if needs_more(&runs[i]) {
                    let t = Instant::now();
                    let p = one_thread.install(|| plan_scheme(m, scheme, Method::EhAware).unwrap());
                    runs[i].push(t.elapsed().as_secs_f64());
                    asr[i] = p.asr_bps_hz;
                }
            }
        }
        let mut points = Vec::new();
        let mut row = Vec::new();
        for (i, &n) in slots.iter().enumerate() {
            let count = runs[i].len();
            let s = median(runs[i].clone());
            points.push((n as f64, s));
            row.push(format!("N={n} {s:.3} s ({count} runs, {:.6})", asr[i]));
        }
        let (first, last) = (points[0], points[points.len() - 1]);
        println!(
            "  {scheme}: {}; fitted exponent {:.2}, N={}..{} exponent {:.2}",
            row.join(", "),
            fitted_exponent(&points),
            first.0,
            last.0,
            (last.1 / first.1).ln() / (last.0 / first.0).ln()
        );
    }
}

fn sweep_rate(points: usize) {
    let dir = std::env::temp_dir().join(format!("uavsim-speed-sweep-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // missions/sweeps/eve-radius.toml itself: `eh-aware`, its mission by absolute path, the
    // first `points` values of its parameter (the sweep's plots dropped).
    let source = root().join("missions/sweeps/eve-radius.toml");
    let text = std::fs::read_to_string(&source).expect("missions/sweeps/eve-radius.toml");
    let mut sweep: toml::Table = text.parse().expect("eve-radius.toml is TOML");
    sweep.insert("method".into(), "eh-aware".into());
    let mission = root().join("missions/paper.toml").display().to_string();
    sweep.insert("mission".into(), mission.into());
    sweep.remove("plot");
    let values = sweep["parameter"][0]["values"]
        .as_array()
        .expect("the sweep's values")
        .len()
        .min(points);
    if let Some(toml::Value::Array(params)) = sweep.get_mut("parameter") {
        if let Some(toml::Value::Array(v)) = params[0].get_mut("values") {
            v.truncate(values);
        }
    }
    let file = dir.join("sweep.toml");
    std::fs::write(&file, toml::to_string(&sweep).unwrap()).unwrap();
    let bin = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/release/uavsim");
    assert!(
        bin.exists(),
        "{}: build it first (cargo build --release)",
        bin.display()
    );
    let t = Instant::now();
    let status = Command::new(&bin)
        .arg("sweep")
        .arg(&file)
        .arg("--out")
        .arg(dir.join("out"))
        .stdout(std::process::Stdio::null())
        .status()
        .expect("run uavsim sweep");
    assert!(status.success(), "uavsim sweep failed: {status}");
    let s = t.elapsed().as_secs_f64();
    println!(
        "sweep eve-radius, method eh-aware, {} points (N = 100, 1000 runs each): {s:.1} s, {:.1} points/min",
        values,
        values as f64 * 60.0 / s
    );
    let _ = std::fs::remove_dir_all(&dir);
}

fn main() {
    let o = options();
    plan_all(o.reps, o.yardstick);
    cost_growth(&o.slots, o.reps);
    if o.sweep_points > 0 {
        sweep_rate(o.sweep_points);
    }
}
