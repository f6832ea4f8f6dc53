//! The `uavsim` command line: parse, dispatch, map errors to exit codes (see the README).

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};
use std::path::{Path, PathBuf};
use uavsim::error::{exit_code, exit_code_for};
use uavsim::mission::{Mission, Override};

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
}

fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<()> {
    let text = serde_json::to_string_pretty(value)? + "\n";
    uavsim::io::write_atomic(path, text.as_bytes())
        .with_context(|| format!("writing {}", path.display()))
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Check { mission, json } => {
            let m = mission.load()?;
            let report = uavsim::report::check_report(&m);
            print!("{}", report.to_text());
            if let Some(path) = json {
                write_json(&path, &report)?;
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
    }
    Ok(())
}

fn main() {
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
