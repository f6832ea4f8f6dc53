//! Recordings: one stream of records per scheme, fed to any number of sinks (MCAP for
//! Foxglove, Rerun `.rrd`). The planner and the simulator know none of the sinks: the planner
//! makes a [`PlanFile`], the simulator flies [`FlownRun`]s, and a [`Recorder`] turns those into
//! records as they come, one scheme at a time, so that no more than one scheme's runs are held
//! in memory (`uavsim plan-and-fly` hands it each scheme's first K Monte Carlo runs as soon as
//! that scheme is flown: the recorded runs are the summary's runs, flown once).
//!
//! The stream (docs/viewing.md shows what each sink makes of it):
//! 1. [`Sink::begin`] with a [`MissionRecord`]: the mission, the link model, every scheme's
//!    plan and the indices of its recorded runs, where the runs come from ([`RunSource`]) and
//!    the fixed recording id.
//! 2. For each scheme in plan order, [`Sink::scheme`] with a [`SchemeRecord`]: the N planned
//!    slots ([`PlannedSlotRecord`]: design, and I_M, I_E_max, secrecy rate and harvested power
//!    from `LinkModel::slot_rates`) and the recorded runs in run order, each with its N
//!    flown slots (the simulator's [`crate::sim::flight::FlownSlot`]s). Slot n is at mission time
//!    `t_n = n T / N` (`slot_time_ns`).
//! 3. [`Sink::finish`] with the [`RecordEnd`]: every recorded run's true eavesdropper, once
//!    (schemes that share a run's eavesdropper, as the simulator's do, share one entry).
//!
//! Which quantities a record carries and how they are plotted is one table per record kind
//! (`series`); sinks compute no model quantity.
//!
//! Files are atomic as a set: every sink writes (streams) to a temporary file beside its final
//! name, and only when all have finished are they renamed; on any error the temporary files
//! are removed and no file appears under a final name.

pub(crate) mod mcap;
pub(crate) mod proto;
#[cfg(feature = "rerun")]
pub(crate) mod rerun;
#[cfg(feature = "rerun")]
pub(crate) mod rerun_blueprint;
pub(crate) mod series;

use crate::channel::ChannelMode;
use crate::error::{Context, Result};
use crate::geom::Vec2;
use crate::link::{LinkModel, Scheme, SlotRates, WiretapCode};
use crate::mission::Mission;
use crate::plan_file::{PlanFile, SchemePlan};
use crate::sim::flight::FlownRun;
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A recording format, i.e. which sink [`Recorder`] builds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// MCAP with Foxglove's protobuf schemas (`.mcap`).
    Mcap,
    /// Rerun recording (`.rrd`); needs the `rerun` cargo feature.
    #[cfg(feature = "rerun")]
    Rerun,
}

impl Format {
    /// Every format this build can write.
    pub fn all() -> Vec<Format> {
        vec![
            Format::Mcap,
            #[cfg(feature = "rerun")]
            Format::Rerun,
        ]
    }

    /// The file extension (without the dot).
    pub fn extension(self) -> &'static str {
        match self {
            Format::Mcap => "mcap",
            #[cfg(feature = "rerun")]
            Format::Rerun => "rrd",
        }
    }
}

/// Where the recorded runs come from.
#[derive(Debug, Clone, PartialEq)]
pub enum RunSource {
    /// Runs of the Monte Carlo of `uavsim fly` / `plan-and-fly` with these options.
    MonteCarlo {
        seed: u64,
        runs: usize,
        mode: ChannelMode,
        rates: crate::link::RateModel,
    },
    /// Runs given as a list (`uavsim record --runs FILE`), or none.
    Given { origin: String },
}

impl RunSource {
    /// The seed of the recording's id and properties: the Monte Carlo's, else the mission's.
    pub fn seed(&self, mission: &Mission) -> u64 {
        match self {
            RunSource::MonteCarlo { seed, .. } => *seed,
            RunSource::Given { .. } => mission.simulation.seed,
        }
    }

    /// In words, for the recordings' properties.
    pub(crate) fn describe(&self) -> String {
        match self {
            RunSource::MonteCarlo {
                seed,
                runs,
                mode,
                rates,
            } => {
                let rates = serde_json::to_string(rates).unwrap_or_default();
                format!(
                    "Monte Carlo runs 0.. of {runs} (seed {seed}, {mode} channel, {} rates)",
                    rates.trim_matches('"')
                )
            }
            RunSource::Given { origin } => format!("runs given in {origin}"),
        }
    }
}

/// One scheme of the recording: its plan and the indices of its recorded runs (ascending).
#[derive(Debug, Clone)]
pub struct SchemeHeader<'a> {
    pub plan: &'a SchemePlan,
    pub runs: Vec<usize>,
}

impl SchemeHeader<'_> {
    pub fn scheme(&self) -> Scheme {
        self.plan.scheme
    }

    /// The run the viewers feature (drawn and plotted by default): the first recorded one.
    pub(crate) fn featured_run(&self) -> Option<usize> {
        self.runs.first().copied()
    }
}

/// What a sink learns before the first scheme.
#[derive(Debug, Clone)]
pub struct MissionRecord<'a> {
    pub mission: &'a Mission,
    pub link: LinkModel,
    pub schemes: Vec<SchemeHeader<'a>>,
    pub source: RunSource,
    /// A fixed identifier of this recording: [`recording_id`].
    pub(crate) recording_id: String,
}

impl MissionRecord<'_> {
    /// The recording's properties as (key, value) pairs: mission, seed, N, T, where the runs
    /// come from, and per scheme its method, planned ASR, number of recorded runs and colour.
    pub(crate) fn properties(&self) -> Vec<(String, String)> {
        let m = self.mission;
        let mut out = vec![
            ("mission".to_string(), m.name.clone()),
            ("seed".to_string(), self.source.seed(m).to_string()),
            ("slots".to_string(), m.time.slots.to_string()),
            ("duration_s".to_string(), m.time.duration_s.to_string()),
            ("runs".to_string(), self.source.describe()),
            ("recording_id".to_string(), self.recording_id.clone()),
        ];
        for s in &self.schemes {
            let name = s.scheme().name();
            out.push((format!("{name}.method"), s.plan.method.name().to_string()));
            out.push((format!("{name}.asr_bps_hz"), s.plan.asr_bps_hz.to_string()));
            out.push((format!("{name}.recorded_runs"), s.runs.len().to_string()));
            out.push((
                format!("{name}.colour"),
                series::scheme_hex(s.scheme(), series::Shade::Full),
            ));
        }
        out
    }
}

/// One planned slot of one scheme, with every number a viewer shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannedSlotRecord {
    pub scheme: Scheme,
    /// 0-based slot index n.
    pub slot: usize,
    /// Mission time `t_n` in nanoseconds ([`slot_time_ns`]).
    pub(crate) time_ns: u64,
    pub q_s: Vec2,
    pub q_j: Vec2,
    pub p_s_mw: f64,
    pub p_j_mw: f64,
    pub zeta: f64,
    /// I_M, I_E_max, secrecy rate and E_H under the mean channel, from [`LinkModel`].
    pub rates: SlotRates,
    /// The plan's fixed-rate wiretap code of the slot (R_B, R_S).
    pub code: WiretapCode,
}

/// One scheme's records: the plan slot by slot and its recorded runs.
#[derive(Debug, Clone)]
pub struct SchemeRecord<'a> {
    pub header: &'a SchemeHeader<'a>,
    /// Slots 0..N.
    pub planned: Vec<PlannedSlotRecord>,
    /// The runs of `header.runs`, in that order, each with slots 0..N.
    pub runs: &'a [FlownRun],
}

impl SchemeRecord<'_> {
    pub fn scheme(&self) -> Scheme {
        self.header.scheme()
    }
}

/// A recorded run's true eavesdropper, once for all the schemes that share it.
#[derive(Debug, Clone, PartialEq)]
pub struct TrueEve {
    pub run: usize,
    /// With several eavesdroppers, which one (mission order, 0-based); `None` with one.
    pub eavesdropper: Option<usize>,
    pub position: Vec2,
    /// The schemes whose run `run` has its eavesdropper here (plan order).
    pub schemes: Vec<Scheme>,
    /// Whether `run` is the featured run of these schemes ([`SchemeHeader::featured_run`]).
    pub(crate) featured: bool,
}

impl TrueEve {
    /// `E · run 3`; with the schemes when not every recorded scheme shares it
    /// (`E · run 3 · GJT`).
    pub fn label(&self, recorded_schemes: usize) -> String {
        let e = match self.eavesdropper {
            None => "E".to_string(),
            Some(k) => format!("E{}", k + 1),
        };
        if self.schemes.len() == recorded_schemes {
            format!("{e} · run {}", self.run)
        } else {
            let names: Vec<&str> = self.schemes.iter().map(|s| s.name()).collect();
            format!("{e} · run {} · {}", self.run, names.join(", "))
        }
    }
}

/// What a sink learns at the end.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordEnd {
    /// By run, then position.
    pub eavesdroppers: Vec<TrueEve>,
    /// How many schemes recorded runs ([`TrueEve::label`]).
    pub(crate) recorded_schemes: usize,
}

/// A consumer of the record stream. Implementations must not compute model quantities: every
/// number they write comes from the records. The sinks of one recording are given each scheme
/// at the same time, on their own threads (`Send`), so a sink's output must not depend on the
/// others'.
pub trait Sink: Send {
    fn begin(&mut self, mission: &MissionRecord) -> Result<()>;
    fn scheme(&mut self, scheme: &SchemeRecord) -> Result<()>;
    /// Complete the output (for a file sink: everything written and synced).
    fn finish(self: Box<Self>, end: &RecordEnd) -> Result<()>;
}

/// Mission time of slot `n`'s start, `n T / N`, in whole nanoseconds (MCAP log and publish
/// time, Foxglove message timestamps and Rerun's `mission_time` timeline all use it).
pub(crate) fn slot_time_ns(mission: &Mission, n: usize) -> u64 {
    (n as f64 * mission.slot_s() * 1e9).round() as u64
}

/// The fixed recording identifier: `uavsim-<mission name>-seed<seed>-<hash>`, the hash (FNV-1a,
/// 64 bit) taken over the plan file's JSON less its wall-clock planning times
/// ([`PlanFile::without_wall_clock`]) and `runs_key` (what determines the recorded runs: the
/// digest of given runs' numbers, or the Monte Carlo options and the run selection), so that
/// different plans of one
/// mission name get different ids while the same inputs (two runs of the same command, say)
/// always get the same one.
pub(crate) fn recording_id(plan: &PlanFile, seed: u64, runs_key: &[u8]) -> String {
    let mut hash = Fnv1a::new();
    hash.write(
        serde_json::to_string(&plan.without_wall_clock())
            .unwrap_or_default()
            .as_bytes(),
    );
    hash.write(runs_key);
    format!(
        "uavsim-{}-seed{seed}-{:016x}",
        plan.mission.name,
        hash.finish()
    )
}

/// FNV-1a (64 bit) of `bytes`: fixed ids from names and inputs.
#[cfg(feature = "rerun")]
pub(crate) fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h = Fnv1a::new();
    h.write(bytes);
    h.finish()
}

/// The recording-id key of given runs: the FNV-1a digest of their numbers (scheme, run, the
/// eavesdropper, and every slot's index, values and flags, as bits), in the recorded order.
/// Binary, not their JSON: at K = 1000 runs per scheme the JSON was 75 MB and a tenth of the
/// recording's time.
fn given_runs_key(by_scheme: &[Vec<FlownRun>]) -> Vec<u8> {
    let mut h = Fnv1a::new();
    let word = |h: &mut Fnv1a, w: u64| h.write(&w.to_le_bytes());
    for r in by_scheme.iter().flatten() {
        h.write(r.scheme.name().as_bytes());
        word(&mut h, r.run as u64);
        for e in r.eve_positions() {
            word(&mut h, e.x.to_bits());
            word(&mut h, e.y.to_bits());
        }
        for s in &r.slots {
            word(&mut h, s.slot as u64);
            for v in [
                s.main_bps_hz,
                s.eve_bps_hz,
                s.secrecy_bps_hz,
                s.harvested_mw,
            ] {
                word(&mut h, v.to_bits());
            }
            let l = s.los;
            let flags = [
                l.source_destination,
                l.jammer_destination,
                l.source_eve,
                l.jammer_eve,
                s.transmitting,
                s.connection_outage,
                s.secrecy_outage,
            ];
            word(
                &mut h,
                flags.iter().rev().fold(0, |a, &f| (a << 1) | u64::from(f)),
            );
        }
    }
    h.finish().to_le_bytes().to_vec()
}

struct Fnv1a(u64);

impl Fnv1a {
    fn new() -> Self {
        Fnv1a(0xcbf2_9ce4_8422_2325)
    }
    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= u64::from(*b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn finish(&self) -> u64 {
        self.0
    }
}

/// Check the plan (each scheme once, with N slots) and that the runs fit it: each run's scheme
/// is planned, its slots are 0..N in order, and no (scheme, run) pair repeats.
pub fn check_runs(plan: &PlanFile, runs: &[FlownRun]) -> Result<(), crate::InputError> {
    check_plan(plan)?;
    let n = plan.mission.time.slots;
    let bad = |i: usize, value: String, rule: String| {
        crate::InputError::new("flown runs", format!("runs[{i}]"), value, rule)
    };
    let mut seen = std::collections::BTreeSet::new();
    for (i, r) in runs.iter().enumerate() {
        let what = format!("{} run {}", r.scheme, r.run);
        if !plan.schemes.iter().any(|s| s.scheme == r.scheme) {
            return Err(bad(
                i,
                what,
                "its scheme has no plan in the plan file".into(),
            ));
        }
        if !seen.insert((r.scheme, r.run)) {
            return Err(bad(i, what, "each (scheme, run) may be given once".into()));
        }
        if r.slots.len() != n || r.slots.iter().enumerate().any(|(k, s)| s.slot != k) {
            return Err(bad(
                i,
                what,
                format!(
                    "a run holds slots 0..{n} in order ({} given)",
                    r.slots.len()
                ),
            ));
        }
    }
    Ok(())
}

/// The plan holds each scheme once, with a design of N slots and a code for each.
fn check_plan(plan: &PlanFile) -> Result<(), crate::InputError> {
    let n = plan.mission.time.slots;
    let mut schemes = std::collections::BTreeSet::new();
    for (i, s) in plan.schemes.iter().enumerate() {
        let codes_fit = s.codeword_rate_bps_hz.len() == n && s.secrecy_rate_bps_hz.len() == n;
        if !schemes.insert(s.scheme) || s.design.slots() != n || !codes_fit {
            return Err(crate::InputError::new(
                "plan",
                format!("schemes[{i}]"),
                s.scheme.name(),
                format!("each scheme once, with N = {n} slots and a code for each"),
            ));
        }
    }
    Ok(())
}

/// The planned slots of one scheme, every number from the link model and the plan's code.
fn planned_slots(mission: &Mission, link: &LinkModel, plan: &SchemePlan) -> Vec<PlannedSlotRecord> {
    plan.codes()
        .into_iter()
        .enumerate()
        .map(|(n, code)| {
            let slot = plan.design.slot(n);
            PlannedSlotRecord {
                scheme: plan.scheme,
                slot: n,
                time_ns: slot_time_ns(mission, n),
                q_s: slot.q_s,
                q_j: slot.q_j,
                p_s_mw: slot.p_s,
                p_j_mw: slot.p_j,
                zeta: slot.zeta,
                rates: link.slot_rates(plan.scheme, &slot),
                code,
            }
        })
        .collect()
}

/// Which runs a recording holds and where they come from.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Selection {
    /// The recorded runs of each scheme of the plan, in plan order (sorted when recorded).
    pub runs: Vec<Vec<usize>>,
    pub source: RunSource,
    /// What determines the recorded runs, for the recording id ([`recording_id`]).
    pub key: Vec<u8>,
}

impl Selection {
    /// Runs `0..runs_per_scheme` of every scheme of the Monte Carlo with `options`.
    pub(crate) fn monte_carlo(
        plan: &PlanFile,
        options: &crate::sim::montecarlo::MonteCarloOptions,
        runs_per_scheme: usize,
    ) -> Selection {
        let source = RunSource::MonteCarlo {
            seed: options.seed,
            runs: options.runs,
            mode: options.mode,
            rates: options.rates,
        };
        Selection {
            runs: vec![(0..runs_per_scheme).collect(); plan.schemes.len()],
            key: format!("{source:?}, runs 0..{runs_per_scheme} of each scheme").into_bytes(),
            source,
        }
    }
}

/// Writes `DIR/<name>.<ext>` for every format, fed one scheme at a time ([`Recorder::scheme`],
/// in plan order), then [`Recorder::finish`]. Atomic as a set: the sinks stream to temporary
/// files, renamed only when every sink has finished; dropping the recorder (on an error, say)
/// removes them.
pub struct Recorder<'a> {
    plan: &'a PlanFile,
    link: LinkModel,
    headers: Vec<SchemeHeader<'a>>,
    targets: Vec<(PathBuf, crate::output::Staged)>,
    sinks: Vec<Box<dyn Sink>>,
    /// Schemes recorded so far.
    done: usize,
    /// (run, position bits) -> schemes with that eavesdropper.
    eves: BTreeMap<(usize, Option<usize>, [u64; 2]), Vec<Scheme>>,
}

impl<'a> Recorder<'a> {
    /// Check the inputs, create the temporary files, open the sinks of `formats` (then the
    /// `extra` ones, fed the same stream) and begin the stream.
    pub(crate) fn create(
        dir: &Path,
        name: &str,
        formats: &[Format],
        plan: &'a PlanFile,
        selection: Selection,
        extra: Vec<Box<dyn Sink>>,
    ) -> Result<Recorder<'a>> {
        check_name(name)?;
        check_plan(plan)?;
        crate::ensure!(
            selection.runs.len() == plan.schemes.len(),
            "a run selection for each of the {} schemes",
            plan.schemes.len()
        );
        let headers: Vec<SchemeHeader> = plan
            .schemes
            .iter()
            .zip(&selection.runs)
            .map(|(p, runs)| {
                let mut runs = runs.clone();
                runs.sort_unstable();
                runs.dedup();
                SchemeHeader { plan: p, runs }
            })
            .collect();
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        // The temporary files exist (empty) and are registered before any sink opens them, so
        // an interruption removes them; dropping them (on an error) removes them too. Each is
        // put in place by crate::output's policy: renamed over a file (a symlink's target), or
        // copied whole into a FIFO or device once every recording is finished.
        let mut targets = Vec::new();
        let mut sinks = Vec::new();
        for &f in formats {
            let path = dir.join(format!("{name}.{}", f.extension()));
            let staged = crate::output::Staged::create(&path)?;
            sinks.push(open_sink(f, staged.path())?);
            targets.push((path, staged));
        }
        sinks.extend(extra);
        let mission = &plan.mission;
        let header = MissionRecord {
            mission,
            link: mission.link_model(),
            schemes: headers.clone(),
            recording_id: recording_id(plan, selection.source.seed(mission), &selection.key),
            source: selection.source,
        };
        for sink in sinks.iter_mut() {
            sink.begin(&header)?;
        }
        Ok(Recorder {
            plan,
            link: header.link,
            headers,
            targets,
            sinks,
            done: 0,
            eves: BTreeMap::new(),
        })
    }

    /// The schemes to record, in the order [`Recorder::scheme`] takes them, with their runs.
    pub fn headers(&self) -> &[SchemeHeader<'a>] {
        &self.headers
    }

    /// Record the next scheme of the plan (`scheme` must be it) with its runs: exactly the
    /// runs of its selection, in run order, each with slots 0..N.
    pub fn scheme(&mut self, scheme: Scheme, runs: &[FlownRun]) -> Result<()> {
        let header = self
            .headers
            .get(self.done)
            .with_context(|| format!("{scheme}: every scheme was recorded already"))?;
        crate::ensure!(
            header.scheme() == scheme,
            "{scheme} given where the plan's next scheme is {}",
            header.scheme()
        );
        let given: Vec<usize> = runs.iter().map(|r| r.run).collect();
        crate::ensure!(
            given == header.runs && runs.iter().all(|r| r.scheme == scheme),
            "{scheme}: runs {given:?} given, {:?} selected",
            header.runs
        );
        let n = self.plan.mission.time.slots;
        if let Some(r) = runs
            .iter()
            .find(|r| r.slots.len() != n || r.slots.iter().enumerate().any(|(k, s)| s.slot != k))
        {
            crate::bail!("{scheme} run {}: not slots 0..{n} in order", r.run);
        }
        let several = self.link.eves.len() > 1;
        for r in runs {
            for (k, e) in r.eve_positions().enumerate() {
                let key = (r.run, several.then_some(k), [e.x.to_bits(), e.y.to_bits()]);
                self.eves.entry(key).or_default().push(scheme);
            }
        }
        let record = SchemeRecord {
            header,
            planned: planned_slots(&self.plan.mission, &self.link, header.plan),
            runs,
        };
        // Each sink writes its own file: the sinks run side by side (one per core), and the
        // first error in sink order is reported.
        let results: Vec<Result<()>> = self
            .sinks
            .par_iter_mut()
            .map(|sink| sink.scheme(&record))
            .collect();
        results.into_iter().collect::<Result<Vec<()>>>()?;
        self.done += 1;
        Ok(())
    }

    /// Finish every sink, then rename every file into place; returns the final paths.
    pub fn finish(self) -> Result<Vec<PathBuf>> {
        crate::ensure!(
            self.done == self.headers.len(),
            "{} of {} schemes recorded",
            self.done,
            self.headers.len()
        );
        let featured: BTreeMap<Scheme, Option<usize>> = self
            .headers
            .iter()
            .map(|h| (h.scheme(), h.featured_run()))
            .collect();
        let eavesdroppers = self
            .eves
            .into_iter()
            .map(|((run, eavesdropper, bits), schemes)| TrueEve {
                run,
                eavesdropper,
                position: Vec2::new(f64::from_bits(bits[0]), f64::from_bits(bits[1])),
                featured: schemes.iter().all(|s| featured[s] == Some(run)),
                schemes,
            })
            .collect();
        let end = RecordEnd {
            eavesdroppers,
            recorded_schemes: self.headers.iter().filter(|h| !h.runs.is_empty()).count(),
        };
        for sink in self.sinks {
            sink.finish(&end)?;
        }
        let (mut done, mut renamed) = (Vec::new(), Vec::new());
        for (path, staged) in self.targets {
            let replaces = staged.replaces().map(Path::to_path_buf);
            if let Err(e) = staged.commit() {
                // Keep the set whole: take back the files already renamed in this call (the
                // remaining temporaries are removed as they drop).
                for p in &renamed {
                    let _ = std::fs::remove_file(p);
                }
                return Err(e);
            }
            renamed.extend(replaces);
            done.push(path);
        }
        Ok(done)
    }
}

fn check_name(name: &str) -> Result<(), crate::InputError> {
    if name.is_empty() || name.starts_with('.') || name.contains(['/', '\\']) {
        return Err(crate::InputError::new(
            "recording",
            "name",
            name,
            "a plain file name (no '/', not starting with '.')",
        ));
    }
    Ok(())
}

/// The first `runs_per_scheme` Monte Carlo runs of every scheme of `plan`, flown again slot by
/// slot with the simulator ([`crate::sim::flight::Flight::flown_run`]): the same draws as runs
/// `0..runs_per_scheme` of [`crate::sim::montecarlo::simulate`] with `options` (tests compare the
/// recorded runs with these; `plan-and-fly` records the Monte Carlo's own runs).
pub fn sampled_runs(
    plan: &PlanFile,
    options: &crate::sim::montecarlo::MonteCarloOptions,
    runs_per_scheme: usize,
) -> Vec<FlownRun> {
    let channel = crate::channel::Channel::new(&plan.mission, options.mode);
    plan.schemes
        .iter()
        .flat_map(|s| {
            let flight =
                crate::sim::flight::Flight::of_plan(&plan.mission, s, options.rates, channel);
            (0..runs_per_scheme)
                .map(|r| flight.flown_run(options.seed, r))
                .collect::<Vec<_>>()
        })
        .collect()
}

/// Read a JSON list of flown runs (as `uavsim plan-and-fly` records them).
pub fn read_runs(path: &Path) -> Result<Vec<FlownRun>, crate::InputError> {
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| {
        crate::InputError::new(
            &origin,
            "(file)",
            "(unreadable)",
            format!("cannot read the runs file: {e}"),
        )
    })?;
    serde_json::from_str(&text).map_err(|e| {
        crate::InputError::new(
            &origin,
            "(runs)",
            "(JSON)",
            format!("not a JSON list of flown runs: {e}"),
        )
    })
}

/// Build the sink of `format` writing to `path`.
pub(crate) fn open_sink(format: Format, path: &Path) -> Result<Box<dyn Sink>> {
    Ok(match format {
        Format::Mcap => Box::new(mcap::McapSink::create(path)?),
        #[cfg(feature = "rerun")]
        Format::Rerun => Box::new(rerun::RerunSink::create(path)?),
    })
}

/// Write `DIR/<name>.<ext>` for every format, holding the plan of every scheme in `plan` and
/// the given runs (of any schemes of the plan, in any order). Atomic as a set (see
/// [`Recorder`]). Returns the final paths.
pub fn write_recordings(
    dir: &Path,
    name: &str,
    plan: &PlanFile,
    runs: &[FlownRun],
    formats: &[Format],
) -> Result<Vec<PathBuf>> {
    write_recordings_with(dir, name, plan, runs, formats, Vec::new())
}

/// [`write_recordings`] with `extra` sinks (a progress observer, say) fed the same stream
/// after the file sinks; an error in any sink aborts every file.
pub fn write_recordings_with(
    dir: &Path,
    name: &str,
    plan: &PlanFile,
    runs: &[FlownRun],
    formats: &[Format],
    extra: Vec<Box<dyn Sink>>,
) -> Result<Vec<PathBuf>> {
    check_name(name)?;
    check_runs(plan, runs)?;
    let mut by_scheme: Vec<Vec<FlownRun>> = plan
        .schemes
        .iter()
        .map(|s| {
            runs.iter()
                .filter(|r| r.scheme == s.scheme)
                .cloned()
                .collect()
        })
        .collect();
    for runs in &mut by_scheme {
        runs.sort_by_key(|r| r.run);
    }
    let selection: Vec<Vec<usize>> = by_scheme
        .iter()
        .map(|runs| runs.iter().map(|r| r.run).collect())
        .collect();
    let selection = Selection {
        runs: selection,
        source: RunSource::Given {
            origin: "a list of flown runs".into(),
        },
        key: given_runs_key(&by_scheme),
    };
    let written = (|| {
        let mut recorder = Recorder::create(dir, name, formats, plan, selection, extra)?;
        for (s, runs) in plan.schemes.iter().zip(&by_scheme) {
            recorder.scheme(s.scheme, runs)?;
        }
        recorder.finish()
    })();
    written.map_err(|e| e.context(format!("writing recordings of {name} in {}", dir.display())))
}

/// Colours shared by the sinks (RGBA in 0..1); scheme colours are in [`series`].
pub(crate) mod colors {
    /// D: near-white, apart from every scheme colour.
    pub(crate) const DESTINATION: [f64; 4] = [0.95, 0.95, 0.95, 1.0];
    /// The estimated eavesdropper and its disc's outline.
    pub(crate) const EVE_ESTIMATE: [f64; 4] = [0.84, 0.15, 0.16, 1.0];
    /// The disc's fill (translucent, so the ground and links show through).
    pub(crate) const EVE_DISC_FILL: [f64; 4] = [0.84, 0.15, 0.16, 0.3];
    /// A true eavesdropper.
    pub(crate) const EVE_TRUE: [f64; 4] = [0.89, 0.47, 0.76, 1.0];
    pub(crate) const ZONE: [f64; 4] = [0.6, 0.6, 0.6, 0.8];
    pub(crate) const LINK_LOS: [f64; 4] = [0.0, 0.75, 0.2, 0.9];
    pub(crate) const LINK_NLOS: [f64; 4] = [0.85, 0.1, 0.1, 0.9];
    /// Alpha of a planned link (drawn in its scheme's colour).
    pub(crate) const LINK_PLANNED_ALPHA: f64 = 0.6;

    /// The colour of a flown link by its LoS state.
    pub fn link(los: bool) -> [f64; 4] {
        if los {
            LINK_LOS
        } else {
            LINK_NLOS
        }
    }

    /// As 8-bit RGBA (Rerun).
    pub(crate) fn rgba8(c: [f64; 4]) -> [u8; 4] {
        c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
    }
}

/// Points of a closed circle of `radius` about `center` at height `z` (first point repeated
/// at the end), for the uncertainty disc and the flying zone.
pub(crate) fn circle_points(center: Vec2, radius: f64, z: f64, segments: usize) -> Vec<[f64; 3]> {
    (0..=segments)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / segments as f64;
            [center.x + radius * a.cos(), center.y + radius * a.sin(), z]
        })
        .collect()
}

/// Segments used for circles.
pub(crate) const CIRCLE_SEGMENTS: usize = 64;

/// A link drawn in a scene: its name, end points (3-D: UAVs at the altitude H, ground nodes
/// at 0) and LoS state (`None` for planned links: the plan assumes the mean channel).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrawnLink {
    pub name: &'static str,
    pub from: [f64; 3],
    pub to: [f64; 3],
    pub los: Option<bool>,
}

/// The links of one slot (at most four; no allocation).
#[derive(Debug, Clone, Copy)]
pub struct Links {
    items: [DrawnLink; 4],
    len: usize,
}

impl Links {
    pub fn as_slice(&self) -> &[DrawnLink] {
        &self.items[..self.len]
    }

    fn push(&mut self, link: DrawnLink) {
        self.items[self.len] = link;
        self.len += 1;
    }
}

/// The links drawn for a slot: S-D (and J-D when the scheme has a jammer) for the plan; with a
/// true eavesdropper S-D, S-E (and J-D, J-E), with their LoS states.
pub fn links(
    scheme: Scheme,
    altitude: f64,
    q_s: Vec2,
    q_j: Vec2,
    destination: Vec2,
    eve: Option<(Vec2, crate::sim::flight::LinkLos)>,
) -> Links {
    let up = |q: Vec2| [q.x, q.y, altitude];
    let ground = |w: Vec2| [w.x, w.y, 0.0];
    let empty = DrawnLink {
        name: "",
        from: [0.0; 3],
        to: [0.0; 3],
        los: None,
    };
    let mut out = Links {
        items: [empty; 4],
        len: 0,
    };
    let mut push = |name, from, to, los| {
        out.push(DrawnLink {
            name,
            from,
            to,
            los,
        })
    };
    match eve {
        None => {
            push("source_destination", up(q_s), ground(destination), None);
            if scheme.has_jammer() {
                push("jammer_destination", up(q_j), ground(destination), None);
            }
        }
        Some((w_e, los)) => {
            push(
                "source_destination",
                up(q_s),
                ground(destination),
                Some(los.source_destination),
            );
            push("source_eve", up(q_s), ground(w_e), Some(los.source_eve));
            if scheme.has_jammer() {
                push(
                    "jammer_destination",
                    up(q_j),
                    ground(destination),
                    Some(los.jammer_destination),
                );
                push("jammer_eve", up(q_j), ground(w_e), Some(los.jammer_eve));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mission::Method;
    use crate::plan::plan_scheme;
    use crate::sim::flight::FlownSlot;

    /// Records what the stream delivers.
    #[derive(Default)]
    struct Log {
        events: std::sync::Arc<std::sync::Mutex<Vec<String>>>,
    }

    impl Sink for Log {
        fn begin(&mut self, m: &MissionRecord) -> Result<()> {
            let runs: Vec<&Vec<usize>> = m.schemes.iter().map(|s| &s.runs).collect();
            self.events.lock().unwrap().push(format!("begin {runs:?}"));
            Ok(())
        }
        fn scheme(&mut self, r: &SchemeRecord) -> Result<()> {
            let times: Vec<u64> = r.planned.iter().map(|p| p.time_ns).collect();
            let runs: Vec<usize> = r.runs.iter().map(|f| f.run).collect();
            self.events
                .lock()
                .unwrap()
                .push(format!("{} {times:?} runs {runs:?}", r.scheme()));
            Ok(())
        }
        fn finish(self: Box<Self>, end: &RecordEnd) -> Result<()> {
            let eves: Vec<String> = end
                .eavesdroppers
                .iter()
                .map(|e| format!("{} {}", e.label(end.recorded_schemes), e.featured))
                .collect();
            self.events.lock().unwrap().push(format!("finish {eves:?}"));
            Ok(())
        }
    }

    fn short_plan() -> PlanFile {
        let m = Mission::from_toml_str(
            crate::mission::PAPER_MISSION_TOML,
            "test",
            &[
                crate::mission::Override::parse("time.slots=4").unwrap(),
                crate::mission::Override::parse("geometry.max_speed=20.0").unwrap(),
            ],
        )
        .unwrap();
        let schemes = [Scheme::Gjt, Scheme::Woj]
            .iter()
            .map(|&s| plan_scheme(&m, s, Method::Baseline).unwrap())
            .collect();
        PlanFile::new(m, schemes)
    }

    fn run_of(plan: &PlanFile, scheme: Scheme, run: usize, eve_x: f64) -> FlownRun {
        let n = plan.mission.time.slots;
        FlownRun {
            scheme,
            run,
            eve_position: Vec2::new(eve_x, 0.5),
            other_eve_positions: Vec::new(),
            slots: (0..n)
                .map(|slot| FlownSlot::example(slot, 1.0, 0.01))
                .collect(),
        }
    }

    #[test]
    fn records_come_scheme_by_scheme_with_runs_in_order_and_each_eavesdropper_once() {
        let plan = short_plan();
        let runs = vec![
            run_of(&plan, Scheme::Woj, 7, 1.0),
            run_of(&plan, Scheme::Gjt, 7, 1.0),
            run_of(&plan, Scheme::Gjt, 2, 2.0),
            run_of(&plan, Scheme::Woj, 2, 3.0),
        ];
        let log = Log::default();
        let events = log.events.clone();
        let dir = std::env::temp_dir().join(format!("uavsim-record-log-{}", std::process::id()));
        let written = write_recordings_with(&dir, "t", &plan, &runs, &[], vec![Box::new(log)]);
        assert_eq!(written.unwrap(), Vec::<PathBuf>::new());
        // T = 2 s, N = 4: slots start at 0, 0.5, 1, 1.5 s.
        let t = "[0, 500000000, 1000000000, 1500000000]";
        assert_eq!(
            *events.lock().unwrap(),
            vec![
                "begin [[2, 7], [2, 7]]".to_string(),
                format!("GJT {t} runs [2, 7]"),
                format!("WoJ {t} runs [2, 7]"),
                // Run 2 differs between the schemes, run 7 is shared: drawn once.
                "finish [\"E · run 2 · GJT true\", \"E · run 2 · WoJ true\", \"E · run 7 false\"]"
                    .to_string(),
            ]
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn planned_numbers_come_from_the_link_model() {
        let plan = short_plan();
        let link = plan.mission.link_model();
        for s in &plan.schemes {
            let planned = planned_slots(&plan.mission, &link, s);
            assert_eq!(planned.len(), 4);
            for (n, r) in planned.iter().enumerate() {
                let d = s.design.slot(n);
                assert_eq!(r.rates, link.slot_rates(s.scheme, &d));
                assert_eq!(
                    (r.q_s, r.q_j, r.p_s_mw, r.zeta),
                    (d.q_s, d.q_j, d.p_s, d.zeta)
                );
                // And the plan's own per-slot series agree with the link model's.
                assert_eq!(r.rates.secrecy_bps_hz, s.isr_bps_hz[n]);
                // The code is the plan's, slot by slot.
                assert_eq!(r.code.codeword_bps_hz, s.codeword_rate_bps_hz[n]);
                assert_eq!(r.code.secrecy_bps_hz, s.secrecy_rate_bps_hz[n]);
            }
        }
    }

    #[test]
    fn runs_that_do_not_fit_the_plan_are_refused() {
        let plan = short_plan();
        let mut short = run_of(&plan, Scheme::Gjt, 0, 1.0);
        short.slots.pop();
        let unplanned = run_of(&plan, Scheme::Fuj, 0, 1.0);
        let twice = vec![
            run_of(&plan, Scheme::Gjt, 1, 1.0),
            run_of(&plan, Scheme::Gjt, 1, 1.0),
        ];
        for runs in [vec![short], vec![unplanned], twice] {
            let err = check_runs(&plan, &runs).unwrap_err();
            assert_eq!(err.origin, "flown runs");
        }
        assert!(check_runs(&plan, &[run_of(&plan, Scheme::Woj, 3, 1.0)]).is_ok());
    }

    #[test]
    fn a_recorder_takes_the_selected_runs_of_each_scheme_in_plan_order() {
        let plan = short_plan();
        let options = crate::sim::montecarlo::MonteCarloOptions {
            runs: 10,
            seed: 3,
            mode: ChannelMode::Stochastic,
            rates: crate::link::RateModel::Fixed,
        };
        let dir = std::env::temp_dir().join(format!("uavsim-record-order-{}", std::process::id()));
        let selection = Selection::monte_carlo(&plan, &options, 1);
        let mut rec = Recorder::create(&dir, "t", &[], &plan, selection, Vec::new()).unwrap();
        let gjt = run_of(&plan, Scheme::Gjt, 0, 1.0);
        let woj = run_of(&plan, Scheme::Woj, 0, 1.0);
        assert!(rec.scheme(Scheme::Woj, std::slice::from_ref(&woj)).is_err());
        assert!(rec.scheme(Scheme::Gjt, &[]).is_err());
        rec.scheme(Scheme::Gjt, std::slice::from_ref(&gjt)).unwrap();
        assert!(rec
            .scheme(Scheme::Woj, &[run_of(&plan, Scheme::Woj, 1, 1.0)])
            .is_err());
        rec.scheme(Scheme::Woj, &[woj]).unwrap();
        rec.finish().unwrap();
        let mut unfinished = Recorder::create(
            &dir,
            "t",
            &[],
            &plan,
            Selection::monte_carlo(&plan, &options, 1),
            Vec::new(),
        )
        .unwrap();
        unfinished.scheme(Scheme::Gjt, &[gjt]).unwrap();
        assert!(unfinished.finish().is_err(), "WoJ was not recorded");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn recording_id_is_fixed_by_the_inputs() {
        let plan = short_plan();
        let id = recording_id(&plan, 1, b"runs");
        assert_eq!(id, recording_id(&plan.clone(), 1, b"runs"));
        assert!(id.starts_with("uavsim-paper-seed1-"), "{id}");
        assert_ne!(id, recording_id(&plan, 1, b""));
        // Wall-clock planning times are not inputs: two runs of one command share the id.
        let mut timed = plan.clone();
        timed.schemes[0].plan_seconds += 1.5;
        timed.schemes[0].history[0].seconds += 0.25;
        assert_eq!(id, recording_id(&timed, 1, b"runs"));
        let mut other = plan.clone();
        other.schemes[0].design.p_s_mw_mut()[0] *= 1.0 + 1e-12;
        assert_ne!(id, recording_id(&other, 1, b"runs"));
        // The Monte Carlo's seed and the number of recorded runs are inputs.
        let options = |seed| crate::sim::montecarlo::MonteCarloOptions {
            runs: 10,
            seed,
            mode: ChannelMode::Stochastic,
            rates: crate::link::RateModel::Fixed,
        };
        let a = Selection::monte_carlo(&plan, &options(1), 2);
        assert_ne!(a.key, Selection::monte_carlo(&plan, &options(2), 2).key);
        assert_ne!(a.key, Selection::monte_carlo(&plan, &options(1), 3).key);
    }
}
