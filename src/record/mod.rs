//! Recordings: one stream of per-slot records, fed to any number of sinks (MCAP for Foxglove,
//! Rerun `.rrd`). The planner and the simulator know none of the sinks: they produce a
//! [`PlanFile`] and [`FlownRun`]s, and [`write_recordings`] turns those into records.
//!
//! The stream, in mission-time order (docs/viewing.md shows what each sink makes of it):
//! 1. [`Sink::begin`] with a [`MissionRecord`]: the mission, the link model, every scheme's
//!    plan with its full routes, and the recorded runs with their true eavesdroppers.
//! 2. For each slot n = 0..N, at mission time `t_n = n T / N` ([`slot_time_ns`]): for each
//!    scheme, [`Sink::planned_slot`] with a [`PlannedSlotRecord`] (design, I_M, I_E_max,
//!    secrecy rate and harvested power from [`LinkModel::slot_rates`]), then
//!    [`Sink::flown_slot`] with a [`FlownSlotRecord`] for each of its recorded runs.
//! 3. [`Sink::finish`].
//!
//! Files are atomic as a set: every sink writes to a temporary file beside its final name,
//! and only when all have finished are they renamed; on any error the temporary files are
//! removed and no file appears under a final name.

pub mod mcap;
pub mod proto;
#[cfg(feature = "rerun")]
pub mod rerun;

use crate::geom::Vec2;
use crate::link::{LinkModel, Scheme, SlotRates};
use crate::mission::Mission;
use crate::plan::{PlanFile, SchemePlan};
use crate::sim::flight::{FlownRun, FlownSlot};
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

/// A recording format, i.e. which sink [`write_recordings`] builds.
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

/// A recorded run of one scheme, as announced in [`MissionRecord`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunHeader {
    pub run: usize,
    pub eve_position: Vec2,
}

/// One scheme of the recording: its plan and its recorded runs.
#[derive(Debug, Clone)]
pub struct SchemeRecord<'a> {
    pub plan: &'a SchemePlan,
    pub runs: Vec<RunHeader>,
}

impl SchemeRecord<'_> {
    pub fn scheme(&self) -> Scheme {
        self.plan.scheme
    }
}

/// What a sink learns before the first slot.
#[derive(Debug, Clone)]
pub struct MissionRecord<'a> {
    pub mission: &'a Mission,
    pub link: LinkModel,
    pub schemes: Vec<SchemeRecord<'a>>,
    /// A fixed identifier of this recording: [`recording_id`].
    pub recording_id: String,
}

/// One planned slot of one scheme, with every number a viewer shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannedSlotRecord {
    pub scheme: Scheme,
    /// 0-based slot index n.
    pub slot: usize,
    /// Mission time `t_n` in nanoseconds ([`slot_time_ns`]).
    pub time_ns: u64,
    pub q_s: Vec2,
    pub q_j: Vec2,
    pub p_s_mw: f64,
    pub p_j_mw: f64,
    pub zeta: f64,
    /// I_M, I_E_max, secrecy rate and E_H under the mean channel, from [`LinkModel`].
    pub rates: SlotRates,
}

/// One flown slot of one run, with the positions flown (those of the plan).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlownSlotRecord {
    pub scheme: Scheme,
    pub run: usize,
    pub time_ns: u64,
    pub q_s: Vec2,
    pub q_j: Vec2,
    pub eve_position: Vec2,
    pub flown: FlownSlot,
}

/// A consumer of the record stream. Implementations must not compute model quantities: every
/// number they write comes from the records.
pub trait Sink {
    fn begin(&mut self, mission: &MissionRecord) -> Result<()>;
    fn planned_slot(&mut self, record: &PlannedSlotRecord) -> Result<()>;
    fn flown_slot(&mut self, record: &FlownSlotRecord) -> Result<()>;
    /// Complete the output (for a file sink: everything written and synced).
    fn finish(self: Box<Self>) -> Result<()>;
}

/// Mission time of slot `n`'s start, `n T / N`, in whole nanoseconds (MCAP log and publish
/// time, Foxglove message timestamps and Rerun's `mission_time` timeline all use it).
pub fn slot_time_ns(mission: &Mission, n: usize) -> u64 {
    (n as f64 * mission.slot_s() * 1e9).round() as u64
}

/// The fixed recording identifier: `uavsim-<mission name>-seed<seed>-<hash>`, the hash (FNV-1a,
/// 64 bit) taken over the plan file's JSON less its wall-clock planning times
/// ([`PlanFile::without_wall_clock`]) and the recorded runs, so that different plans of one
/// mission name get different ids while the same inputs (two runs of the same command, say)
/// always get the same one.
pub fn recording_id(plan: &PlanFile, runs: &[FlownRun]) -> String {
    let mut hash = Fnv1a::new();
    hash.write(
        serde_json::to_string(&plan.without_wall_clock())
            .unwrap_or_default()
            .as_bytes(),
    );
    hash.write(serde_json::to_string(runs).unwrap_or_default().as_bytes());
    format!(
        "uavsim-{}-seed{}-{:016x}",
        plan.mission.name,
        plan.mission.simulation.seed,
        hash.finish()
    )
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

/// Check that the runs fit the plan: each run's scheme is planned, its slots are 0..N in
/// order, and no (scheme, run) pair repeats; and that the plan holds each scheme once.
pub fn check_runs(plan: &PlanFile, runs: &[FlownRun]) -> Result<(), crate::InputError> {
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
    let mut schemes = std::collections::BTreeSet::new();
    for (i, s) in plan.schemes.iter().enumerate() {
        if !schemes.insert(s.scheme) || s.design.slots() != n || !s.design.is_consistent() {
            return Err(crate::InputError::new(
                "plan",
                format!("schemes[{i}]"),
                s.scheme.name(),
                format!("each scheme once, with N = {n} slots"),
            ));
        }
    }
    Ok(())
}

/// Feed the plan and the runs to the sinks, slot by slot in mission-time order, then finish
/// them all. Runs are recorded in the order given within each scheme.
pub fn record(plan: &PlanFile, runs: &[FlownRun], sinks: Vec<Box<dyn Sink>>) -> Result<()> {
    check_runs(plan, runs)?;
    let mission = &plan.mission;
    let link = mission.link_model();
    let per_scheme: Vec<(&SchemePlan, Vec<&FlownRun>)> = plan
        .schemes
        .iter()
        .map(|s| (s, runs.iter().filter(|r| r.scheme == s.scheme).collect()))
        .collect();
    let header = MissionRecord {
        mission,
        link,
        schemes: per_scheme
            .iter()
            .map(|(plan, runs)| SchemeRecord {
                plan,
                runs: runs
                    .iter()
                    .map(|r| RunHeader {
                        run: r.run,
                        eve_position: r.eve_position,
                    })
                    .collect(),
            })
            .collect(),
        recording_id: recording_id(plan, runs),
    };
    let mut sinks = sinks;
    for sink in sinks.iter_mut() {
        sink.begin(&header)?;
    }
    for n in 0..mission.time.slots {
        let time_ns = slot_time_ns(mission, n);
        for (scheme_plan, runs) in &per_scheme {
            let design = &scheme_plan.design;
            let slot = design.slot(n);
            let planned = PlannedSlotRecord {
                scheme: scheme_plan.scheme,
                slot: n,
                time_ns,
                q_s: slot.q_s,
                q_j: slot.q_j,
                p_s_mw: slot.p_s,
                p_j_mw: slot.p_j,
                zeta: slot.zeta,
                rates: link.slot_rates(scheme_plan.scheme, &slot),
            };
            for sink in sinks.iter_mut() {
                sink.planned_slot(&planned)?;
            }
            for run in runs {
                let flown = FlownSlotRecord {
                    scheme: run.scheme,
                    run: run.run,
                    time_ns,
                    q_s: slot.q_s,
                    q_j: slot.q_j,
                    eve_position: run.eve_position,
                    flown: run.slots[n],
                };
                for sink in sinks.iter_mut() {
                    sink.flown_slot(&flown)?;
                }
            }
        }
    }
    for sink in sinks {
        sink.finish()?;
    }
    Ok(())
}

/// The first `runs_per_scheme` Monte Carlo runs of every scheme of `plan`, flown slot by slot
/// with the simulator ([`crate::sim::flight::Flight::flown_run`]): the same draws as runs
/// `0..runs_per_scheme` of [`crate::sim::montecarlo::simulate`] with `options`, so a recording
/// shows runs that the summary counts.
pub fn sampled_runs(
    plan: &PlanFile,
    options: &crate::sim::montecarlo::MonteCarloOptions,
    runs_per_scheme: usize,
) -> Vec<FlownRun> {
    let channel = crate::channel::Channel::new(&plan.mission, options.mode);
    plan.schemes
        .iter()
        .flat_map(|s| {
            let flight = crate::sim::flight::Flight::new(
                &plan.mission,
                s.scheme,
                &s.design,
                &s.codes(),
                options.rates,
                channel,
            );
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
pub fn open_sink(format: Format, path: &Path) -> Result<Box<dyn Sink>> {
    Ok(match format {
        Format::Mcap => Box::new(mcap::McapSink::create(path)?),
        #[cfg(feature = "rerun")]
        Format::Rerun => Box::new(rerun::RerunSink::create(path)),
    })
}

/// Write `DIR/<name>.<ext>` for every format, holding the plan of every scheme in `plan` and
/// the given runs. Atomic as a set: temporary files first, renamed only when every sink has
/// finished; on error no file is left under a final name. Returns the final paths.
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
    if name.is_empty() || name.starts_with('.') || name.contains(['/', '\\']) {
        return Err(crate::InputError::new(
            "recording",
            "name",
            name,
            "a plain file name (no '/', not starting with '.')",
        )
        .into());
    }
    check_runs(plan, runs)?;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    // The temporary files exist (empty) and are registered before any sink opens them, so an
    // interruption removes them; dropping them (on an error) removes them too. Each is put in
    // place by crate::output's policy: renamed over a file (a symlink's target), or copied
    // whole into a FIFO or device once every recording is finished.
    let mut targets: Vec<(Format, PathBuf, crate::output::Staged)> = Vec::new();
    for &f in formats {
        let path = dir.join(format!("{name}.{}", f.extension()));
        let staged = crate::output::Staged::create(&path)?;
        targets.push((f, path, staged));
    }
    let written = (|| {
        let mut sinks = targets
            .iter()
            .map(|(f, _, tmp)| open_sink(*f, tmp.path()))
            .collect::<Result<Vec<_>>>()?;
        sinks.extend(extra);
        record(plan, runs, sinks)
    })();
    if let Err(e) = written {
        return Err(e.context(format!("writing recordings of {name} in {}", dir.display())));
    }
    let (mut done, mut renamed) = (Vec::new(), Vec::new());
    for (_, path, staged) in targets {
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

/// Colours shared by the sinks (RGBA in 0..1).
pub mod colors {
    pub const SOURCE: [f64; 4] = [0.12, 0.47, 0.71, 1.0];
    pub const JAMMER: [f64; 4] = [1.0, 0.5, 0.05, 1.0];
    pub const DESTINATION: [f64; 4] = [0.17, 0.63, 0.17, 1.0];
    pub const EVE_ESTIMATE: [f64; 4] = [0.84, 0.15, 0.16, 0.35];
    pub const EVE_TRUE: [f64; 4] = [0.58, 0.0, 0.0, 1.0];
    pub const ZONE: [f64; 4] = [0.5, 0.5, 0.5, 0.6];
    /// A planned link (the plan assumes the mean channel: no LoS state).
    pub const LINK_PLANNED: [f64; 4] = [0.6, 0.6, 0.6, 0.8];
    pub const LINK_LOS: [f64; 4] = [0.0, 0.75, 0.2, 0.9];
    pub const LINK_NLOS: [f64; 4] = [0.85, 0.1, 0.1, 0.9];

    /// The colour of a flown link by its LoS state.
    pub fn link(los: bool) -> [f64; 4] {
        if los {
            LINK_LOS
        } else {
            LINK_NLOS
        }
    }

    /// As 8-bit RGBA (Rerun).
    pub fn rgba8(c: [f64; 4]) -> [u8; 4] {
        c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
    }
}

/// Points of a closed circle of `radius` about `center` at height `z` (first point repeated
/// at the end), for the uncertainty disc and the flying zone.
pub fn circle_points(center: Vec2, radius: f64, z: f64, segments: usize) -> Vec<[f64; 3]> {
    (0..=segments)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / segments as f64;
            [center.x + radius * a.cos(), center.y + radius * a.sin(), z]
        })
        .collect()
}

/// Segments used for circles.
pub const CIRCLE_SEGMENTS: usize = 64;

/// A link drawn in a scene: its name, end points (3-D: UAVs at the altitude H, ground nodes
/// at 0) and LoS state (`None` for planned links: the plan assumes the mean channel).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrawnLink {
    pub name: &'static str,
    pub from: [f64; 3],
    pub to: [f64; 3],
    pub los: Option<bool>,
}

/// The links drawn for a slot: S-D (and J-D when the jammer transmits) for the plan; with a
/// true eavesdropper also S-E (and J-E), with their LoS states.
pub fn links(
    scheme: Scheme,
    altitude: f64,
    q_s: Vec2,
    q_j: Vec2,
    destination: Vec2,
    eve: Option<(Vec2, crate::sim::flight::LinkLos)>,
) -> Vec<DrawnLink> {
    let up = |q: Vec2| [q.x, q.y, altitude];
    let ground = |w: Vec2| [w.x, w.y, 0.0];
    let mut out = Vec::new();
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
    use crate::sim::flight::LinkLos;

    /// Records what the stream delivers.
    #[derive(Default)]
    struct Log {
        events: std::rc::Rc<std::cell::RefCell<Vec<String>>>,
    }

    impl Sink for Log {
        fn begin(&mut self, m: &MissionRecord) -> Result<()> {
            let runs: Vec<usize> = m.schemes.iter().map(|s| s.runs.len()).collect();
            self.events.borrow_mut().push(format!("begin {runs:?}"));
            Ok(())
        }
        fn planned_slot(&mut self, r: &PlannedSlotRecord) -> Result<()> {
            self.events
                .borrow_mut()
                .push(format!("plan {} {} {}", r.scheme, r.slot, r.time_ns));
            Ok(())
        }
        fn flown_slot(&mut self, r: &FlownSlotRecord) -> Result<()> {
            self.events.borrow_mut().push(format!(
                "run {} {} {} {}",
                r.scheme, r.run, r.flown.slot, r.time_ns
            ));
            Ok(())
        }
        fn finish(self: Box<Self>) -> Result<()> {
            self.events.borrow_mut().push("finish".into());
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

    fn run_of(plan: &PlanFile, scheme: Scheme, run: usize) -> FlownRun {
        let n = plan.mission.time.slots;
        FlownRun {
            scheme,
            run,
            eve_position: plan.mission.geometry.eve_estimate,
            slots: (0..n)
                .map(|slot| FlownSlot {
                    slot,
                    main_bps_hz: 1.0,
                    eve_bps_hz: 0.5,
                    secrecy_bps_hz: 0.5,
                    harvested_mw: 0.01,
                    los: LinkLos {
                        source_destination: true,
                        jammer_destination: false,
                        source_eve: true,
                        jammer_eve: false,
                    },
                    transmitting: true,
                    connection_outage: false,
                    secrecy_outage: false,
                })
                .collect(),
        }
    }

    #[test]
    fn records_come_slot_by_slot_in_mission_time_order() {
        let plan = short_plan();
        let runs = vec![run_of(&plan, Scheme::Woj, 7), run_of(&plan, Scheme::Gjt, 2)];
        let log = Log::default();
        let events = log.events.clone();
        record(&plan, &runs, vec![Box::new(log)]).unwrap();
        let events = events.borrow();
        // T = 2 s, N = 4: slots start at 0, 0.5, 1, 1.5 s.
        let mut want = vec!["begin [1, 1]".to_string()];
        for (n, t) in [0u64, 500_000_000, 1_000_000_000, 1_500_000_000]
            .iter()
            .enumerate()
        {
            want.push(format!("plan GJT {n} {t}"));
            want.push(format!("run GJT 2 {n} {t}"));
            want.push(format!("plan WoJ {n} {t}"));
            want.push(format!("run WoJ 7 {n} {t}"));
        }
        want.push("finish".into());
        assert_eq!(*events, want);
    }

    #[test]
    fn planned_numbers_come_from_the_link_model() {
        struct Check(LinkModel, Vec<PlannedSlotRecord>);
        impl Sink for Check {
            fn begin(&mut self, _: &MissionRecord) -> Result<()> {
                Ok(())
            }
            fn planned_slot(&mut self, r: &PlannedSlotRecord) -> Result<()> {
                self.1.push(*r);
                Ok(())
            }
            fn flown_slot(&mut self, _: &FlownSlotRecord) -> Result<()> {
                Ok(())
            }
            fn finish(self: Box<Self>) -> Result<()> {
                for r in &self.1 {
                    let s = crate::link::SlotDesign {
                        p_s: r.p_s_mw,
                        p_j: r.p_j_mw,
                        zeta: r.zeta,
                        q_s: r.q_s,
                        q_j: r.q_j,
                    };
                    assert_eq!(r.rates, self.0.slot_rates(r.scheme, &s));
                }
                assert_eq!(self.1.len(), 8);
                Ok(())
            }
        }
        let plan = short_plan();
        let link = plan.mission.link_model();
        record(&plan, &[], vec![Box::new(Check(link, Vec::new()))]).unwrap();
        // And the plan's own per-slot series agree with the link model's.
        for s in &plan.schemes {
            for n in 0..4 {
                let r = link.slot_rates(s.scheme, &s.design.slot(n));
                assert_eq!(r.secrecy_bps_hz, s.isr_bps_hz[n]);
            }
        }
    }

    #[test]
    fn runs_that_do_not_fit_the_plan_are_refused() {
        let plan = short_plan();
        let mut short = run_of(&plan, Scheme::Gjt, 0);
        short.slots.pop();
        let unplanned = run_of(&plan, Scheme::Fuj, 0);
        let twice = vec![run_of(&plan, Scheme::Gjt, 1), run_of(&plan, Scheme::Gjt, 1)];
        for runs in [vec![short], vec![unplanned], twice] {
            let err = check_runs(&plan, &runs).unwrap_err();
            assert_eq!(err.origin, "flown runs");
        }
        assert!(check_runs(&plan, &[run_of(&plan, Scheme::Woj, 3)]).is_ok());
    }

    #[test]
    fn recording_id_is_fixed_by_the_inputs() {
        let plan = short_plan();
        let runs = vec![run_of(&plan, Scheme::Gjt, 0)];
        let id = recording_id(&plan, &runs);
        assert_eq!(id, recording_id(&plan.clone(), &runs.clone()));
        assert!(id.starts_with("uavsim-paper-seed1-"), "{id}");
        assert_ne!(id, recording_id(&plan, &[]));
        // Wall-clock planning times are not inputs: two runs of one command share the id.
        let mut timed = plan.clone();
        timed.schemes[0].plan_seconds += 1.5;
        timed.schemes[0].history[0].seconds += 0.25;
        assert_eq!(id, recording_id(&timed, &runs));
        let mut other = plan.clone();
        other.schemes[0].design.p_s_mw[0] *= 1.0 + 1e-12;
        assert_ne!(id, recording_id(&other, &runs));
    }
}
