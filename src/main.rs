//! The `uavsim` command line: parse, dispatch, map errors to exit codes (see the README).

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};
use std::path::{Path, PathBuf};
use uavsim::channel::ChannelMode;
use uavsim::error::InputError;
use uavsim::error::{exit_code, exit_code_for};
use uavsim::mission::{Mission, Override, MAX_RUNS};
use uavsim::montecarlo::{self, Options};
use uavsim::plan::{Method, PlanFile};
use uavsim::plan_and_fly;
use uavsim::Scheme;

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
    #[arg(long, value_name = "MODE", default_value = "stochastic",
          value_parser = ["stochastic", "average"])]
    channel: String,
}

/// A `--runs`-like option: a whole number from 1 to MAX_RUNS.
fn check_runs(flag: &str, runs: Option<u64>) -> Result<Option<usize>> {
    match runs {
        Some(r) if r == 0 || r > MAX_RUNS as u64 => Err(InputError::new(
            "command line",
            flag,
            r.to_string(),
            format!("must be a whole number from 1 to {MAX_RUNS}"),
        )
        .into()),
        r => Ok(r.map(|r| r as usize)),
    }
}

impl FlyArgs {
    fn options(&self, m: &Mission) -> Result<Options> {
        let mut o = Options::from_mission(m);
        if let Some(runs) = check_runs("--runs", self.runs)? {
            o.runs = runs;
        }
        if let Some(seed) = self.seed {
            o.seed = seed;
        }
        o.mode = ChannelMode::parse(&self.channel).expect("clap checked the channel mode");
        Ok(o)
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
        #[arg(long, default_value = "all", ignore_case = true,
              value_parser = ["fuj", "gjt", "woj", "all"])]
        scheme: String,
        /// The planner; default: the mission's `planner.method`.
        #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(Method::names()))]
        method: Option<String>,
        /// Write the plan file here.
        #[arg(short = 'o', long = "output", value_name = "PLAN.json")]
        output: Option<PathBuf>,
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
    },
    /// Draw every figure of the paper for a mission (SVG and PNG) and write measurements.json
    /// with the numbers behind docs/results.md.
    Figures {
        #[command(flatten)]
        mission: MissionArgs,
        /// The planner; default: the mission's `planner.method`.
        #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(Method::names()))]
        method: Option<String>,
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

fn write_bytes(path: &Path, bytes: &[u8]) -> Result<()> {
    uavsim::io::write_atomic(path, bytes).with_context(|| format!("writing {}", path.display()))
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
        Command::Check { mission, json } => {
            let m = mission.load()?;
            let report = uavsim::report::check_report(&m);
            print!("{}", report.to_text());
            if let Some(path) = json {
                uavsim::io::write_json(&path, &report)?;
            }
        }
        Command::Plan {
            mission,
            scheme,
            method,
            output,
        } => {
            let m = mission.load()?;
            let method = match method {
                Some(name) => {
                    Method::parse(&name).with_context(|| format!("unknown --method {name}"))?
                }
                None => m.planner.method,
            };
            let schemes = match Scheme::parse(&scheme) {
                Some(s) => vec![s],
                None => Scheme::ALL.to_vec(),
            };
            let plans = uavsim::plan::plan_schemes(&m, &schemes, method)?;
            let file = PlanFile::new(m, plans);
            print!("{}", uavsim::plan::summary_table(&file.schemes));
            if let Some(path) = output {
                uavsim::io::write_json(&path, &file)?;
                println!("wrote {}", path.display());
            }
        }
        Command::Fly {
            plan,
            fly,
            json,
            csv,
        } => {
            let file = PlanFile::read(&plan)?;
            file.check_feasible(
                &plan.display().to_string(),
                uavsim::plan::FLY_AUDIT_TOLERANCE,
            )?;
            uavsim::plan::warn_solver_failures(&file.schemes);
            let options = fly.options(&file.mission)?;
            let mc = montecarlo::simulate(&file.mission, &file.schemes, options, true);
            print!("{}", mc.summary.to_text());
            if let Some(path) = json {
                write_bytes(&path, mc.summary.to_json().as_bytes())?;
            }
            if let Some(path) = csv {
                write_bytes(&path, &mc.per_run_csv()?)?;
            }
        }
        Command::PlanAndFly {
            mission,
            fly,
            out,
            record_runs,
            resume,
        } => {
            let m = mission.load()?;
            let options = fly.options(&m)?;
            let k = record_runs_per_scheme(record_runs, options.runs)?;
            let outputs = plan_and_fly::Outputs::new(&out, &m.name);
            for p in outputs.remove_stale_temporaries() {
                eprintln!(
                    "removed {}, the temporary file of an interrupted run",
                    p.display()
                );
            }
            let file = plan_and_fly::plan(m, &outputs, resume)?;
            let (mc, recordings) = plan_and_fly::fly_and_record(&file, &outputs, options, k)?;
            print!("{}", mc.summary.to_text());
            println!(
                "wrote {} and {}",
                outputs.plan.display(),
                outputs.summary.display()
            );
            for path in recordings {
                println!("wrote {} ({k} runs per scheme)", path.display());
            }
        }
        Command::Record {
            plan,
            runs,
            out,
            name,
        } => {
            let plan = uavsim::plan::PlanFile::read(&plan)?;
            let runs = match runs {
                Some(path) => uavsim::record::read_runs(&path)?,
                None => Vec::new(),
            };
            let name = name.unwrap_or_else(|| plan.mission.name.clone());
            let formats = uavsim::record::Format::all();
            for path in uavsim::record::write_recordings(&out, &name, &plan, &runs, &formats)? {
                println!("wrote {}", path.display());
            }
        }
        Command::Sweep {
            sweep,
            shard,
            out,
            resume,
        } => {
            let spec = uavsim::sweep::Sweep::load(&sweep)?;
            let shard = match shard {
                Some(s) => uavsim::sweep::Shard::parse(&s)?,
                None => uavsim::sweep::Shard::WHOLE,
            };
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
            println!(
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
                println!("wrote {}", path.display());
            }
        }
        Command::Figures {
            mission,
            method,
            out,
            runs,
            seed,
            sweep_runs,
            sweep_points,
            no_sweeps,
        } => {
            let m = mission.load()?;
            let method = match method {
                Some(name) => {
                    Method::parse(&name).with_context(|| format!("unknown --method {name}"))?
                }
                None => m.planner.method,
            };
            let runs = check_runs("--runs", runs)?.unwrap_or(m.simulation.runs);
            let sweep_runs = check_runs("--sweep-runs", sweep_runs)?.unwrap_or(runs);
            let opts = uavsim::figures::set::Options {
                out,
                runs,
                seed: seed.unwrap_or(m.simulation.seed),
                sweeps: (!no_sweeps).then_some(uavsim::figures::set::SweepOptions {
                    runs: sweep_runs,
                    points: sweep_points.map(|k| k as usize),
                }),
            };
            let r = uavsim::figures::set::make(&m, method, &opts)?;
            print!("{}", r.measurements.to_text());
            println!(
                "wrote {} files into {}",
                r.written.len(),
                opts.out.display()
            );
        }
        Command::Merge { parts, out } => {
            let r = uavsim::sweep::merge(&parts, &out)?;
            println!(
                "merged {} parts: {} points, {} rows",
                r.parts, r.points_total, r.rows
            );
            for path in &r.written {
                println!("wrote {}", path.display());
            }
        }
    }
    Ok(())
}

fn main() {
    // Ctrl-C (and SIGTERM, SIGHUP): remove this process's temporary files, exit 130.
    if let Err(e) = uavsim::io::remove_temporaries_on_interrupt() {
        eprintln!("warning: cannot install the interrupt handler: {e}");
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
        eprintln!("error: {err:#}");
        std::process::exit(exit_code_for(&err));
    }
}
