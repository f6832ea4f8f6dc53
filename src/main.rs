//! The `uavsim` command line: parse, dispatch, map errors to exit codes (see the README).

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::{Path, PathBuf};
use uavsim::channel::ChannelMode;
use uavsim::error::InputError;
use uavsim::error::{exit_code, Result};
use uavsim::input::check_runs;
use uavsim::link::RateModel;
use uavsim::mission::Method;
use uavsim::mission::{Mission, Override};
use uavsim::plan_and_fly;
use uavsim::plan_file::PlanFile;
use uavsim::sim::montecarlo::MonteCarloOptions;
use uavsim::sim::montecarlo::{self};
use uavsim::Scheme;
use uavsim::{errln, out, outln};

#[derive(Parser)]
#[command(
    name = "uavsim",
    version,
    about = "Plan and fly physical-layer-secure UAV missions with wireless energy harvesting"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// A mission and its overrides, shared by every command that takes a mission.
#[derive(Args)]
struct MissionArgs {
    /// Mission file (TOML); the embedded paper mission when left out.
    mission: Option<PathBuf>,
    /// Override a mission key: `--set section.key=VALUE` (VALUE in TOML syntax), repeatable.
    #[arg(long = "set", value_name = "section.key=VALUE")]
    set: Vec<String>,
}

impl MissionArgs {
    fn load(&self) -> Result<Mission> {
        let overrides = self
            .set
            .iter()
            .map(|s| Override::parse(s))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Mission::load(self.mission.as_deref(), &overrides)?)
    }
}

/// Monte Carlo options shared by `fly` and `plan-and-fly`.
#[derive(Args)]
struct FlyArgs {
    /// Monte Carlo runs (true eavesdropper positions); default: the mission's simulation.runs.
    #[arg(long, value_name = "N")]
    runs: Option<u64>,
    /// Seed of every random draw; default: the mission's simulation.seed.
    #[arg(long, value_name = "S")]
    seed: Option<u64>,
    /// Channel: `stochastic` (LoS/NLoS, excess loss, fading) or `average` (the mean channel).
    #[arg(long, value_name = "MODE", value_enum, default_value_t = ChannelMode::Stochastic)]
    channel: ChannelMode,
    /// Rates: `fixed` (the plan's wiretap codes: connection and secrecy outages), `adaptive`
    /// (the genie reference, rates adapted to the realised channel), `feedback` (D feeds its
    /// channel back: zeta and R_B set per slot, R_S = [R_B - r_E]_+; in an EH outage D
    /// harvests all) or `feedback-decode` (the same, but in an EH outage D decodes with
    /// zeta = 1); default: the mission's `simulation.rates`.
    #[arg(long, value_name = "MODEL", value_enum)]
    rates: Option<RateModel>,
}

/// A `--runs`-like option: a whole number from 1 to `input::MAX_RUNS`.
fn runs_option(flag: &str, runs: Option<u64>) -> Result<Option<usize>> {
    Ok(runs
        .map(|r| check_runs("command line", flag, r))
        .transpose()?)
}

impl FlyArgs {
    fn options(&self, m: &Mission) -> Result<MonteCarloOptions> {
        let mut o = MonteCarloOptions::from_mission(m);
        if let Some(runs) = runs_option("--runs", self.runs)? {
            o.runs = runs;
        }
        if let Some(seed) = self.seed {
            o.seed = seed;
        }
        o.mode = self.channel;
        if let Some(rates) = self.rates {
            o.rates = rates;
        }
        Ok(o)
    }
}

/// `--scheme`: one scheme or all three.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum SchemeChoice {
    Fuj,
    Gjt,
    Woj,
    All,
}

impl SchemeChoice {
    fn schemes(self) -> Vec<Scheme> {
        match self {
            SchemeChoice::Fuj => vec![Scheme::Fuj],
            SchemeChoice::Gjt => vec![Scheme::Gjt],
            SchemeChoice::Woj => vec![Scheme::Woj],
            SchemeChoice::All => Scheme::all().to_vec(),
        }
    }
}

#[derive(Subcommand)]
enum Command {
    /// Validate a mission; print derived quantities, feasibility margins and the baseline.
    Check {
        #[command(flatten)]
        mission: MissionArgs,
        /// Also write the report as JSON.
        #[arg(long, value_name = "FILE")]
        json: Option<PathBuf>,
    },
    /// Plan a mission: one plan per scheme, printed as a table and written as a plan file
    /// (JSON, docs/plan-format.md).
    Plan {
        #[command(flatten)]
        mission: MissionArgs,
        /// Which scheme to plan.
        #[arg(long, value_enum, default_value_t = SchemeChoice::All, ignore_case = true)]
        scheme: SchemeChoice,
        /// The planner; default: the mission's `planner.method`.
        #[arg(long, value_enum)]
        method: Option<Method>,
        /// Write the plan file here.
        #[arg(short = 'o', long = "output", value_name = "PLAN.json")]
        output: Option<PathBuf>,
        /// Also compute each scheme's certified upper bound on the optimum and print the
        /// plan's gap to it (docs/bound.md).
        #[arg(long)]
        bound: bool,
    },
    /// Certified upper bound on the best achievable ASR per scheme, against the plan of the
    /// mission's method: prints the bound, the plan's ASR, the gap and the dual prices
    /// (docs/bound.md).
    Bound {
        #[command(flatten)]
        mission: MissionArgs,
        /// Which scheme to bound.
        #[arg(long, value_enum, default_value_t = SchemeChoice::All, ignore_case = true)]
        scheme: SchemeChoice,
        /// Also write the rows as JSON (`{"schemes": [...]}`).
        #[arg(long, value_name = "FILE")]
        json: Option<PathBuf>,
    },
    /// Fly a plan file's schemes under the simulated channel (Monte Carlo) and print a table.
    Fly {
        /// Plan file (JSON, docs/plan-format.md).
        plan: PathBuf,
        #[command(flatten)]
        fly: FlyArgs,
        /// Write the summary (docs/summary-format.md).
        #[arg(long, value_name = "SUMMARY.json")]
        json: Option<PathBuf>,
        /// Write one row per scheme and run.
        #[arg(long, value_name = "PER_RUN.csv")]
        csv: Option<PathBuf>,
        /// With feedback rates: fly every scheme with its eavesdropper margin r_E re-set, per
        /// slot, to the worst-point quantile of secrecy outage EPS (in (0, 1)), routes and
        /// powers unchanged.
        #[arg(long, value_name = "EPS")]
        eve_margin_quantile: Option<f64>,
    },
    /// Plan all three schemes with the mission's method, fly them, print a table and write
    /// DIR/<mission>.plan.json and DIR/<mission>.summary.json.
    PlanAndFly {
        #[command(flatten)]
        mission: MissionArgs,
        #[command(flatten)]
        fly: FlyArgs,
        /// Output directory.
        #[arg(long, value_name = "DIR", default_value = "recordings")]
        out: PathBuf,
        /// Monte Carlo runs per scheme to record in DIR/<mission>.mcap and .rrd (runs
        /// 0..K of the Monte Carlo; at most --runs); default: 3, or --runs if smaller.
        #[arg(long, value_name = "K")]
        record_runs: Option<usize>,
        /// Continue an interrupted run: reuse DIR/<mission>.plan.json when it was planned for
        /// this mission and method and passes the checks of `fly` (else plan, saying why),
        /// then fly and record as usual.
        #[arg(long)]
        resume: bool,
    },
    /// Record a plan file (and flown runs) as DIR/<name>.mcap (Foxglove) and DIR/<name>.rrd
    /// (Rerun, when built with the `rerun` feature); see docs/viewing.md.
    Record {
        /// The plan file (JSON).
        plan: PathBuf,
        /// Flown runs to record with the plan (a JSON list of flown runs).
        #[arg(long, value_name = "FILE")]
        runs: Option<PathBuf>,
        /// Output directory.
        #[arg(long, value_name = "DIR", default_value = "recordings")]
        out: PathBuf,
        /// File base name; the mission name when left out.
        #[arg(long)]
        name: Option<String>,
    },
    /// Run a parameter sweep (docs/sweep-format.md): plan and fly every point, write
    /// results.csv, manifest.json, timings.csv and the plots into the output directory.
    Sweep {
        /// The sweep file (TOML).
        sweep: PathBuf,
        /// Run only shard K of N (0-based): the points whose index mod N is K.
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
        /// Output directory [default: recordings/sweeps/<name>, or .../parts/<K> with --shard].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Continue an interrupted run from the journal in the output directory.
        #[arg(long)]
        resume: bool,
        /// Only check the sweep file (and --shard) and print its number of points; run nothing
        /// and write nothing (exit 2 on a bad file, as a run would).
        #[arg(long)]
        check: bool,
    },
    /// Draw every figure of the paper for a mission (SVG, PNG and the CSV of the plotted
    /// data) and write measurements.json with the numbers behind docs/results.md.
    Figures {
        #[command(flatten)]
        mission: MissionArgs,
        /// The planner; default: the mission's `planner.method`.
        #[arg(long, value_enum)]
        method: Option<Method>,
        /// Output directory.
        #[arg(long, value_name = "DIR", default_value = "recordings/figures")]
        out: PathBuf,
        /// Monte Carlo runs per scheme; default: the mission's simulation.runs.
        #[arg(long, value_name = "N")]
        runs: Option<u64>,
        /// Seed of every random draw; default: the mission's simulation.seed.
        #[arg(long, value_name = "S")]
        seed: Option<u64>,
        /// Monte Carlo runs per sweep point; default: --runs.
        #[arg(long, value_name = "N")]
        sweep_runs: Option<u64>,
        /// Keep only this many evenly spaced values of each swept parameter (at least 2).
        #[arg(long, value_name = "K", value_parser = clap::value_parser!(u64).range(2..))]
        sweep_points: Option<u64>,
        /// Leave out the sweep figures.
        #[arg(long)]
        no_sweeps: bool,
        /// The source revision to record in measurements.json; default: `git rev-parse HEAD`
        /// in the working directory (with `+uncommitted` for changed sources), if any.
        #[arg(long, value_name = "REV")]
        commit: Option<String>,
    },
    /// Merge the output directories of a sweep's shards into the output of the whole sweep.
    Merge {
        /// The shards' output directories.
        #[arg(required = true, value_name = "PART_DIR")]
        parts: Vec<PathBuf>,
        /// Where to write the merged output.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
}

/// Runs per scheme that plan-and-fly records: `--record-runs K` (at most the Monte Carlo's
/// runs), by default [`plan_and_fly::DEFAULT_RECORD_RUNS`] or fewer when fewer runs are flown.
fn record_runs_per_scheme(asked: Option<usize>, runs: usize) -> Result<usize> {
    match asked {
        None => Ok(plan_and_fly::DEFAULT_RECORD_RUNS.min(runs)),
        Some(k) if k <= runs => Ok(k),
        Some(k) => Err(InputError::new(
            "command line",
            "--record-runs",
            k.to_string(),
            format!("at most the Monte Carlo's runs ({runs})"),
        )
        .into()),
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Check { mission, json } => check(&mission, json.as_deref()),
        Command::Plan {
            mission,
            scheme,
            method,
            output,
            bound,
        } => plan(&mission, scheme, method, output.as_deref(), bound),
        Command::Bound {
            mission,
            scheme,
            json,
        } => bound(&mission, scheme, json.as_deref()),
        Command::Fly {
            plan,
            fly,
            json,
            csv,
            eve_margin_quantile,
        } => fly_plan(
            &plan,
            &fly,
            (json.as_deref(), csv.as_deref()),
            eve_margin_quantile,
        ),
        Command::PlanAndFly {
            mission,
            fly,
            out,
            record_runs,
            resume,
        } => plan_and_fly_cmd(&mission, &fly, &out, record_runs, resume),
        Command::Record {
            plan,
            runs,
            out,
            name,
        } => record(&plan, runs.as_deref(), &out, name),
        Command::Sweep {
            sweep,
            shard,
            out,
            resume,
            check,
        } => run_sweep(&sweep, shard.as_deref(), out, resume, check),
        Command::Figures {
            mission,
            method,
            out,
            runs,
            seed,
            sweep_runs,
            sweep_points,
            no_sweeps,
            commit,
        } => {
            let m = mission.load()?;
            let runs = runs_option("--runs", runs)?.unwrap_or(m.simulation.runs);
            let opts = uavsim::figures::Options {
                out,
                commit,
                runs,
                seed: seed.unwrap_or(m.simulation.seed),
                sweeps: (!no_sweeps).then_some(uavsim::figures::SweepOptions {
                    runs: runs_option("--sweep-runs", sweep_runs)?.unwrap_or(runs),
                    points: sweep_points.map(|k| k as usize),
                }),
            };
            figures(&m, method.unwrap_or(m.planner.method), &opts)
        }
        Command::Merge { parts, out } => merge(&parts, &out),
    }
}

fn check(mission: &MissionArgs, json: Option<&Path>) -> Result<()> {
    let m = mission.load()?;
    uavsim::output::claim_stdout(&[("--json", json)])?;
    let report = uavsim::report::check_report(&m);
    out!("{}", report.to_text());
    if let Some(path) = json {
        uavsim::output::write_json(path, &report)?;
    }
    Ok(())
}

fn plan(
    mission: &MissionArgs,
    scheme: SchemeChoice,
    method: Option<Method>,
    output: Option<&Path>,
    bound: bool,
) -> Result<()> {
    let m = mission.load()?;
    let method = method.unwrap_or(m.planner.method);
    uavsim::output::claim_stdout(&[("--output", output)])?;
    let plans = plan_and_fly::plan_schemes(&m, &scheme.schemes(), method)?;
    let file = PlanFile::new(m, plans);
    out!("{}", uavsim::plan::summary_table(&file.schemes));
    if bound {
        let options = uavsim::bound::default_options();
        let report = uavsim::bound::report::bound_plans(&file.mission, &file.schemes, &options);
        out!("{}", report.to_text());
    }
    match output {
        Some(path) => {
            uavsim::output::write_json(path, &file)?;
            outln!("wrote {}", uavsim::output::shown(path));
        }
        None => errln!("note: no plan file written (give -o PLAN.json to write one)"),
    }
    Ok(())
}

fn bound(mission: &MissionArgs, scheme: SchemeChoice, json: Option<&Path>) -> Result<()> {
    let m = mission.load()?;
    uavsim::output::claim_stdout(&[("--json", json)])?;
    let plans = plan_and_fly::plan_schemes(&m, &scheme.schemes(), m.planner.method)?;
    let options = uavsim::bound::default_options();
    let report = uavsim::bound::report::bound_plans(&m, &plans, &options);
    out!("{}", report.to_text());
    if let Some(path) = json {
        uavsim::output::write_json(path, &report)?;
        outln!("wrote {}", uavsim::output::shown(path));
    }
    Ok(())
}

fn fly_plan(
    plan: &Path,
    fly: &FlyArgs,
    (json, csv): (Option<&Path>, Option<&Path>),
    eve_margin_quantile: Option<f64>,
) -> Result<()> {
    uavsim::output::claim_stdout(&[("--json", json), ("--csv", csv)])?;
    let mut file = PlanFile::read(plan)?;
    file.check_feasible(
        &plan.display().to_string(),
        uavsim::plan_file::FLY_AUDIT_TOLERANCE,
    )?;
    uavsim::plan::warn_solver_failures(&file.schemes);
    let options = fly.options(&file.mission)?;
    if let Some(eps) = eve_margin_quantile {
        uavsim::sim::feedback::remargin_at_quantile(
            &file.mission,
            &mut file.schemes,
            options,
            eps,
        )?;
    }
    let mc = montecarlo::simulate(&file.mission, &file.schemes, options, true);
    out!("{}", mc.summary.to_text());
    if let Some(path) = json {
        uavsim::output::write(path, mc.summary.to_json().as_bytes())?;
    }
    if let Some(path) = csv {
        uavsim::output::write(path, &mc.per_run_csv()?)?;
    }
    Ok(())
}

fn plan_and_fly_cmd(
    mission: &MissionArgs,
    fly: &FlyArgs,
    out: &Path,
    record_runs: Option<usize>,
    resume: bool,
) -> Result<()> {
    let m = mission.load()?;
    let options = fly.options(&m)?;
    let k = record_runs_per_scheme(record_runs, options.runs)?;
    let outputs = plan_and_fly::Outputs::new(out, &m.name);
    for p in outputs.remove_stale_temporaries() {
        errln!(
            "removed {}, the temporary file of an interrupted run",
            p.display()
        );
    }
    let file = plan_and_fly::plan(m, &outputs, resume)?;
    let (mc, recordings) = plan_and_fly::fly_and_record(&file, &outputs, options, k)?;
    out!("{}", mc.summary.to_text());
    outln!(
        "wrote {} and {}",
        outputs.plan.display(),
        outputs.summary.display()
    );
    for path in recordings {
        outln!("wrote {} ({k} runs per scheme)", path.display());
    }
    Ok(())
}

fn record(plan: &Path, runs: Option<&Path>, out: &Path, name: Option<String>) -> Result<()> {
    let plan = PlanFile::read(plan)?;
    let runs = match runs {
        Some(path) => uavsim::record::read_runs(path)?,
        None => Vec::new(),
    };
    let name = name.unwrap_or_else(|| plan.mission.name.clone());
    let formats = uavsim::record::Format::all();
    for path in uavsim::record::write_recordings(out, &name, &plan, &runs, &formats)? {
        outln!("wrote {}", path.display());
    }
    Ok(())
}

fn run_sweep(
    sweep: &Path,
    shard: Option<&str>,
    out: Option<PathBuf>,
    resume: bool,
    check: bool,
) -> Result<()> {
    let spec = uavsim::sweep::Sweep::load(sweep)?;
    let shard = match shard {
        Some(s) => uavsim::sweep::Shard::parse(s)?,
        None => uavsim::sweep::Shard::WHOLE,
    };
    if check {
        outln!(
            "{}: sweep {}, {} points: valid",
            sweep.display(),
            spec.spec.name,
            spec.point_count()
        );
        return Ok(());
    }
    let out = out.unwrap_or_else(|| {
        let base = Path::new("recordings/sweeps").join(&spec.spec.name);
        if shard.is_whole() {
            base
        } else {
            base.join("parts").join(shard.index.to_string())
        }
    });
    let opts = uavsim::sweep::RunOptions {
        shard,
        out,
        resume,
        progress: true,
    };
    let r = uavsim::sweep::run(&spec, &opts)?;
    outln!(
        "sweep {} shard {}: {} of {} points ({} evaluated, {} from the journal), {} rows, {} failed",
        spec.spec.name,
        shard,
        r.points_in_shard,
        r.points_total,
        r.evaluated,
        r.resumed,
        r.rows,
        r.failed_rows
    );
    for path in &r.written {
        outln!("wrote {}", path.display());
    }
    Ok(())
}

fn figures(m: &Mission, method: Method, opts: &uavsim::figures::Options) -> Result<()> {
    let r = uavsim::figures::make(m, method, opts)?;
    out!("{}", r.measurements.to_text());
    outln!(
        "wrote {} files into {}",
        r.written.len(),
        opts.out.display()
    );
    Ok(())
}

fn merge(parts: &[PathBuf], out: &Path) -> Result<()> {
    let r = uavsim::sweep::merge(parts, out)?;
    outln!(
        "merged {} parts: {} points, {} rows",
        r.parts,
        r.points_total,
        r.rows
    );
    for path in &r.written {
        outln!("wrote {}", path.display());
    }
    Ok(())
}

fn main() {
    // Ctrl-C (and SIGTERM, SIGHUP): remove this process's temporary files, exit 130.
    if let Err(e) = uavsim::io::remove_temporaries_on_interrupt() {
        errln!("warning: cannot install the interrupt handler: {e}");
    }
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() {
                exit_code::BAD_INPUT
            } else {
                exit_code::OK
            };
            let _ = e.print();
            std::process::exit(code);
        }
    };
    if let Err(err) = run(cli) {
        errln!("error: {err}");
        std::process::exit(err.exit_code());
    }
}
