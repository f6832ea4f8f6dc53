//! The Rerun sink (`rerun` cargo feature): a `.rrd` recording made with the `rerun` crate
//! (0.36.3), opened by the viewer of the same version on its blueprint
//! ([`super::rerun_blueprint`]).
//!
//! Entities (`<S>` a scheme, `<F>` a quantity family of [`super::series`], `run_<k>` the
//! scheme's featured run, its first recorded one):
//! - static, logged once: `world` (right-handed Z-up; UAVs at z = H, ground nodes at z = 0),
//!   `world/destination` (D), `world/eve_estimate` (w_E_hat) with `.../disc` (the disc of
//!   radius R_E, a translucent flat ellipsoid) and `.../outline`, `world/zone`,
//!   `world/<S>/source/route` and `world/<S>/jammer/route` (the planned routes),
//!   `world/true_eve/featured` and `world/true_eve/other_runs` (every recorded run's true
//!   eavesdropper, once for the schemes that share it), the styling (colours, radii, legend
//!   names) of every temporal entity, and `key` (a note on what the colours mean);
//! - per slot, sent as columns ([`::rerun::RecordingStream::send_columns`]) one scheme at a
//!   time: `world/<S>/source` and `world/<S>/jammer` (positions), `world/<S>/labels` (the same
//!   positions labelled `S · <S>`, `J · <S>`), `.../source/trail` and `.../jammer/trail` (the
//!   positions so far), `world/<S>/plan_links` (S-D, J-D), `world/<S>/run_<k>/links` and
//!   `world/<S>/other_runs/links` (S-D, S-E, J-D, J-E of each run, green LoS, red NLoS; runs
//!   in order); `plots/<F>/<S>/plan`, `plots/<F>/<S>/run_<k>` and `plots/<F>/<S>/other_runs`:
//!   one scalar per quantity of the family (and per run), each series named by quantity,
//!   scheme and source (`P_J · FUJ · plan`, `I_E · GJT · run 0`) in the scheme's colour.
//! - Timelines: `mission_time` (a duration, `n T / N`, the same nanoseconds as the MCAP) and
//!   `slot` (a sequence, n). The wall-clock `log_time` timeline is off.
//! - The recording's name is the mission's; its properties (`mission` and one per scheme) are
//!   [`super::MissionRecord::properties`].
//!
//! The stream is encoded as it comes, on the SDK's sending thread, into the temporary file by
//! a small sink of this module ([`RrdFileSink`], Rerun's own encoder) that keeps the first
//! write error for [`Sink::finish`] to return (Rerun's file sink only logs it). The recording
//! id and blueprint are fixed, so the same inputs give the same contents; Rerun's row and
//! chunk ids are time-based, so the bytes differ.

use super::series::{self, scheme_color, series_name, Family, Quantity, Shade};
use super::{colors, MissionRecord, PlannedSlotRecord, RecordEnd, SchemeRecord, Sink};
use crate::error::{Context, Result};
use crate::geom::Vec2;
use crate::link::Scheme;
use crate::sim::flight::{FlownRun, FlownSlot};
use ::rerun::external::re_build_info::CrateVersion;
use ::rerun::external::re_log_encoding::{Encoder, EncodingOptions};
use ::rerun::external::re_log_types::LogMsg;
use ::rerun::sink::{LogSink, SinkFlushError};
use ::rerun::{
    AnyValues, Color, Ellipsoids3D, LineStrips3D, Points3D, Radius, RecordingStream, Scalars,
    SeriesLines, TextDocument, TimeColumn,
};
use std::fs::File;
use std::io::{BufWriter, Write as _};
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// The application id of every uavsim recording.
pub(crate) const APPLICATION_ID: &str = "uavsim";
/// Timeline names.
pub(crate) const MISSION_TIME: &str = "mission_time";
pub(crate) const SLOT: &str = "slot";
/// The entity of the colour key shown beside the plots.
pub(crate) const KEY_ENTITY: &str = "/key";

/// Point radii in scene units (the paper's normalised length).
const SOURCE_RADIUS: f32 = 0.08;
const JAMMER_RADIUS: f32 = 0.06;
const NODE_RADIUS: f32 = 0.06;
const OTHER_EVE_RADIUS: f32 = 0.025;
/// Line radii in UI points (constant on screen).
const ROUTE_WIDTH_UI: f32 = 1.5;
const TRAIL_WIDTH_UI: f32 = 2.5;
const LINK_WIDTH_UI: f32 = 1.0;
const OUTLINE_WIDTH_UI: f32 = 2.0;
const ZONE_WIDTH_UI: f32 = 0.75;
/// Half thickness of the flat disc ellipsoid.
const DISC_HALF_THICKNESS: f32 = 0.002;
/// Alpha of a planned route in 3D.
const ROUTE_ALPHA: f64 = 0.5;
/// Plot line widths (UI points) and alphas: plans thick, the featured run thin and
/// translucent, other runs thinner and fainter.
const PLAN_WIDTH: f32 = 2.5;
const RUN_WIDTH: f32 = 1.25;
const RUN_ALPHA: f64 = 0.7;
const OTHER_RUN_WIDTH: f32 = 0.75;
const OTHER_RUN_ALPHA: f64 = 0.25;

/// Entity paths shared with the blueprint.
pub(crate) mod entity {
    use super::Family;
    use crate::link::Scheme;

    /// The true eavesdroppers of the runs that are not featured.
    pub(crate) const OTHER_EVES: &str = "/world/true_eve/other_runs";
    pub(crate) const FEATURED_EVES: &str = "/world/true_eve/featured";

    /// A run's source name, `run_<k>`.
    pub fn run(k: usize) -> String {
        format!("run_{k}")
    }

    /// The plot entity of family `f`, scheme `s` and `source` (`plan`, `run_<k>`,
    /// `other_runs`).
    pub fn plot(f: Family, s: Scheme, source: &str) -> String {
        format!("/plots/{}/{}/{source}", f.name(), s.name())
    }
}

/// The encoding state shared by [`RrdFileSink`] and the Rerun sink.
struct RrdFile {
    encoder: Option<Encoder<BufWriter<File>>>,
    error: Option<String>,
}

/// A Rerun log sink that encodes every message into a file as it arrives (Rerun's encoder,
/// the viewer's version and default compression), keeping the first error.
pub(crate) struct RrdFileSink {
    state: Arc<Mutex<RrdFile>>,
}

impl RrdFileSink {
    fn with_state<T>(&self, f: impl FnOnce(&mut RrdFile) -> T) -> T {
        let mut s = self.state.lock().unwrap_or_else(|p| p.into_inner());
        f(&mut s)
    }
}

impl LogSink for RrdFileSink {
    fn send(&self, msg: LogMsg) {
        self.with_state(|s| {
            if s.error.is_some() {
                return;
            }
            if let Some(enc) = s.encoder.as_mut() {
                if let Err(e) = enc.append(&msg) {
                    s.error = Some(format!("encoding: {e}"));
                }
            }
        });
    }

    fn flush_blocking(&self, _timeout: std::time::Duration) -> Result<(), SinkFlushError> {
        self.with_state(|s| {
            if let Some(e) = &s.error {
                return Err(SinkFlushError::Failed { message: e.clone() });
            }
            match s.encoder.as_mut().map(|e| e.flush_blocking()) {
                Some(Err(e)) => Err(SinkFlushError::Failed {
                    message: e.to_string(),
                }),
                _ => Ok(()),
            }
        })
    }
}

/// What the sink keeps between the stream's calls.
struct Scene {
    altitude: f64,
    destination: Vec2,
    /// Slot times (ns) and indices, the timelines of every column.
    times_ns: Vec<i64>,
}

/// The Rerun sink; see the module docs for its entities.
pub(crate) struct RerunSink {
    path: PathBuf,
    state: Arc<Mutex<RrdFile>>,
    rec: RecordingStream,
    scene: Option<Scene>,
}

fn color(c: [f64; 4]) -> Color {
    let [r, g, b, a] = colors::rgba8(c);
    Color::from_unmultiplied_rgba(r, g, b, a)
}

fn p3(q: Vec2, z: f64) -> [f32; 3] {
    [q.x as f32, q.y as f32, z as f32]
}

fn f3(p: [f64; 3]) -> [f32; 3] {
    p.map(|v| v as f32)
}

impl RerunSink {
    /// A sink streaming to `path` (created now; the recording starts at [`Sink::begin`]).
    pub(crate) fn create(path: &Path) -> Result<RerunSink> {
        let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
        let encoder = Encoder::new_eager(
            CrateVersion::LOCAL,
            EncodingOptions::PROTOBUF_COMPRESSED,
            BufWriter::new(file),
        )
        .with_context(|| format!("starting the Rerun file {}", path.display()))?;
        let state = Arc::new(Mutex::new(RrdFile {
            encoder: Some(encoder),
            error: None,
        }));
        Ok(RerunSink {
            path: path.to_path_buf(),
            state,
            rec: RecordingStream::disabled(),
            scene: None,
        })
    }

    fn scene(&self) -> Result<&Scene> {
        self.scene.as_ref().context("begin() comes first")
    }

    /// The two timelines of the per-slot columns of slots `slots`.
    fn timelines(&self, slots: Range<usize>) -> Result<[TimeColumn; 2]> {
        let t = &self.scene()?.times_ns[slots.clone()];
        Ok([
            TimeColumn::new_sequence(SLOT, slots.start as i64..slots.end as i64),
            TimeColumn::new_duration_nanos(MISSION_TIME, t.iter().copied()),
        ])
    }

    /// Send the columns of every slot.
    fn send(
        &self,
        entity: &str,
        columns: impl IntoIterator<Item = ::rerun::SerializedComponentColumn>,
    ) -> Result<()> {
        self.send_slots(entity, 0..self.scene()?.times_ns.len(), columns)
    }

    /// Send the columns of slots `slots` (one row per slot).
    fn send_slots(
        &self,
        entity: &str,
        slots: Range<usize>,
        columns: impl IntoIterator<Item = ::rerun::SerializedComponentColumn>,
    ) -> Result<()> {
        self.rec
            .send_columns(entity, self.timelines(slots)?, columns)
            .with_context(|| format!("sending {entity}"))
    }

    fn log_static_world(&self, m: &MissionRecord) -> Result<()> {
        let rec = &self.rec;
        let link = &m.link;
        rec.log_static("world", &::rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
        let node = |q: Vec2, c, label: &str| {
            Points3D::new([p3(q, 0.0)])
                .with_radii([NODE_RADIUS])
                .with_colors([color(c)])
                .with_labels([label])
        };
        rec.log_static(
            "world/destination",
            &node(link.destination, colors::DESTINATION, "D"),
        )?;
        let circle = |c: Vec2, radius: f64| -> Vec<[f32; 3]> {
            super::circle_points(c, radius, 0.0, super::CIRCLE_SEGMENTS)
                .into_iter()
                .map(f3)
                .collect()
        };
        let several = link.eves.len() > 1;
        for (k, disc) in link.eves.iter().enumerate() {
            // The first disc at `world/eve_estimate`, the others below it, so the blueprint's
            // one filter shows them all.
            let (path, label) = match (several, k) {
                (false, _) => ("world/eve_estimate".to_string(), "Ê (estimate)".to_string()),
                (true, 0) => (
                    "world/eve_estimate".to_string(),
                    "Ê1 (estimate)".to_string(),
                ),
                (true, k) => (
                    format!("world/eve_estimate/e{}", k + 1),
                    format!("Ê{} (estimate)", k + 1),
                ),
            };
            rec.log_static(
                path.as_str(),
                &node(disc.estimate, colors::EVE_ESTIMATE, &label),
            )?;
            let r = disc.radius as f32;
            rec.log_static(
                format!("{path}/disc"),
                &Ellipsoids3D::from_centers_and_half_sizes(
                    [p3(disc.estimate, 0.0)],
                    [[r, r, DISC_HALF_THICKNESS]],
                )
                .with_colors([color(colors::EVE_DISC_FILL)])
                .with_fill_mode(::rerun::FillMode::Solid),
            )?;
            rec.log_static(
                format!("{path}/outline"),
                &LineStrips3D::new([circle(disc.estimate, disc.radius)])
                    .with_radii([Radius::new_ui_points(OUTLINE_WIDTH_UI)])
                    .with_colors([color(colors::EVE_ESTIMATE)]),
            )?;
        }
        rec.log_static(
            "world/zone",
            &LineStrips3D::new([circle(link.destination, m.mission.geometry.zone_radius)])
                .with_radii([Radius::new_ui_points(ZONE_WIDTH_UI)])
                .with_colors([color(colors::ZONE)]),
        )?;
        rec.log_static(KEY_ENTITY, &TextDocument::from_markdown(key_text(m)))?;
        Ok(())
    }

    /// Static styling and routes of one scheme.
    fn log_static_scheme(&self, m: &MissionRecord, h: &super::SchemeHeader) -> Result<()> {
        let rec = &self.rec;
        let s = h.scheme();
        let name = s.name();
        let full = color(scheme_color(s, Shade::Full, 1.0));
        let alt = m.link.altitude;
        let design = &h.plan.design;
        let route = |q: &[Vec2]| {
            LineStrips3D::new([q.iter().map(|q| p3(*q, alt)).collect::<Vec<_>>()])
                .with_radii([Radius::new_ui_points(ROUTE_WIDTH_UI)])
                .with_colors([color(scheme_color(s, Shade::Full, ROUTE_ALPHA))])
        };
        let trail = LineStrips3D::update_fields()
            .with_radii([Radius::new_ui_points(TRAIL_WIDTH_UI)])
            .with_colors([full]);
        rec.log_static(format!("world/{name}/source/route"), &route(design.q_s()))?;
        rec.log_static(format!("world/{name}/source/trail"), &trail)?;
        rec.log_static(
            format!("world/{name}/source"),
            &Points3D::update_fields()
                .with_radii([SOURCE_RADIUS])
                .with_colors([full]),
        )?;
        let mut labels = vec![format!("S · {name}")];
        if s.has_jammer() {
            rec.log_static(format!("world/{name}/jammer/route"), &route(design.q_j()))?;
            rec.log_static(format!("world/{name}/jammer/trail"), &trail)?;
            rec.log_static(
                format!("world/{name}/jammer"),
                &Points3D::update_fields()
                    .with_radii([JAMMER_RADIUS])
                    .with_colors([full]),
            )?;
            labels.push(format!("J · {name}"));
        }
        rec.log_static(
            format!("world/{name}/labels"),
            &Points3D::update_fields()
                .with_radii([0.5 * JAMMER_RADIUS])
                .with_colors([full])
                .with_labels(labels),
        )?;
        rec.log_static(
            format!("world/{name}/plan_links"),
            &LineStrips3D::update_fields()
                .with_radii([Radius::new_ui_points(LINK_WIDTH_UI)])
                .with_colors([color(scheme_color(
                    s,
                    Shade::Full,
                    colors::LINK_PLANNED_ALPHA,
                ))]),
        )?;
        for source in h
            .featured_run()
            .map(entity::run)
            .into_iter()
            .chain((h.runs.len() > 1).then(|| "other_runs".to_string()))
        {
            rec.log_static(
                format!("world/{name}/{source}/links"),
                &LineStrips3D::update_fields().with_radii([Radius::new_ui_points(LINK_WIDTH_UI)]),
            )?;
        }
        self.log_series_styles(h)
    }

    /// Legend names, colours and widths of every plotted series of one scheme.
    fn log_series_styles(&self, h: &super::SchemeHeader) -> Result<()> {
        let s = h.scheme();
        let others: Vec<usize> = h.runs.iter().skip(1).copied().collect();
        for f in Family::ALL {
            let planned = family_quantities(&series::PLANNED, f, s);
            let flown = family_quantities(&series::FLOWN, f, s);
            let style = |qs: &[(&'static str, Shade)], runs: &[Option<usize>], width, alpha| {
                let mut lines = (Vec::new(), Vec::new(), Vec::new());
                for run in runs {
                    for (symbol, shade) in qs {
                        let source = run.map_or("plan".to_string(), |k| format!("run {k}"));
                        lines.0.push(series_name(symbol, s, &source));
                        lines.1.push(color(scheme_color(s, *shade, alpha)));
                        lines.2.push(width);
                    }
                }
                SeriesLines::new()
                    .with_names(lines.0)
                    .with_colors(lines.1)
                    .with_widths(lines.2)
            };
            if !planned.is_empty() {
                self.rec.log_static(
                    entity::plot(f, s, "plan"),
                    &style(&planned, &[None], PLAN_WIDTH, 1.0),
                )?;
            }
            if flown.is_empty() {
                continue;
            }
            if let Some(k) = h.featured_run() {
                self.rec.log_static(
                    entity::plot(f, s, &entity::run(k)),
                    &style(&flown, &[Some(k)], RUN_WIDTH, RUN_ALPHA),
                )?;
            }
            if !others.is_empty() {
                let runs: Vec<Option<usize>> = others.iter().map(|&k| Some(k)).collect();
                self.rec.log_static(
                    entity::plot(f, s, "other_runs"),
                    &style(&flown, &runs, OTHER_RUN_WIDTH, OTHER_RUN_ALPHA),
                )?;
            }
        }
        Ok(())
    }

    fn send_positions(&self, s: &SchemeRecord) -> Result<()> {
        let scheme = s.scheme();
        let name = scheme.name();
        let h = self.scene()?.altitude;
        let source: Vec<[f32; 3]> = s.planned.iter().map(|r| p3(r.q_s, h)).collect();
        let jammer: Vec<[f32; 3]> = s.planned.iter().map(|r| p3(r.q_j, h)).collect();
        let n = source.len();
        let mut nodes = vec![("source", &source)];
        if scheme.has_jammer() {
            nodes.push(("jammer", &jammer));
        }
        for (node, pos) in &nodes {
            self.send(
                &format!("world/{name}/{node}"),
                Points3D::update_fields()
                    .with_positions(pos.iter().copied())
                    .columns_of_unit_batches()?,
            )?;
            // The trail of slot n: the positions of slots 0..=n.
            let strips = (0..n).map(|k| pos[..=k].to_vec());
            self.send(
                &format!("world/{name}/{node}/trail"),
                LineStrips3D::update_fields()
                    .with_strips(strips)
                    .columns_of_unit_batches()?,
            )?;
        }
        let per_slot = nodes.len();
        let labelled = (0..n).flat_map(|k| nodes.iter().map(move |(_, p)| p[k]));
        self.send(
            &format!("world/{name}/labels"),
            Points3D::update_fields()
                .with_positions(labelled)
                .columns(std::iter::repeat_n(per_slot, n))?,
        )?;
        let dest = self.scene()?.destination;
        let mut strips = Vec::new();
        let mut lengths = Vec::new();
        for r in &s.planned {
            let links = super::links(scheme, h, r.q_s, r.q_j, dest, None);
            lengths.push(links.as_slice().len());
            strips.extend(links.as_slice().iter().map(|l| [f3(l.from), f3(l.to)]));
        }
        self.send(
            &format!("world/{name}/plan_links"),
            LineStrips3D::update_fields()
                .with_strips(strips)
                .columns(lengths)?,
        )
    }

    /// The links of `runs` (run by run within each slot), coloured by LoS state; sent in
    /// blocks of slots ([`slot_blocks`]).
    fn send_run_links(&self, s: &SchemeRecord, runs: &[FlownRun], source: &str) -> Result<()> {
        for block in slot_blocks(s.planned.len(), runs.len()) {
            self.send_run_links_of(s, runs, source, block)?;
        }
        Ok(())
    }

    fn send_run_links_of(
        &self,
        s: &SchemeRecord,
        runs: &[FlownRun],
        source: &str,
        slots: Range<usize>,
    ) -> Result<()> {
        let scene = self.scene()?;
        let (h, dest) = (scene.altitude, scene.destination);
        let mut strips = Vec::new();
        let mut colours = Vec::new();
        let mut lengths = Vec::new();
        for (n, r) in s
            .planned
            .iter()
            .enumerate()
            .take(slots.end)
            .skip(slots.start)
        {
            let mut len = 0;
            for run in runs {
                let f = &run.slots[n];
                let links = super::links(
                    s.scheme(),
                    h,
                    r.q_s,
                    r.q_j,
                    dest,
                    Some((run.eve_of(f), f.los)),
                );
                for l in links.as_slice() {
                    strips.push([f3(l.from), f3(l.to)]);
                    colours.push(color(colors::link(l.los.unwrap_or(false))));
                    len += 1;
                }
            }
            lengths.push(len);
        }
        self.send_slots(
            &format!("world/{}/{source}/links", s.scheme().name()),
            slots,
            LineStrips3D::update_fields()
                .with_strips(strips)
                .with_colors(colours)
                .columns(lengths)?,
        )
    }

    fn send_plots(&self, s: &SchemeRecord) -> Result<()> {
        let scheme = s.scheme();
        let (featured, others) = s.runs.split_at(s.runs.len().min(1));
        for f in Family::ALL {
            let planned: Vec<&Quantity<PlannedSlotRecord>> =
                family(&series::PLANNED, f, scheme).collect();
            if !planned.is_empty() {
                let values = s
                    .planned
                    .iter()
                    .flat_map(|r| planned.iter().map(move |q| (q.value)(r)));
                self.send(
                    &entity::plot(f, scheme, "plan"),
                    Scalars::update_fields()
                        .with_scalars(values)
                        .columns(std::iter::repeat_n(planned.len(), s.planned.len()))?,
                )?;
            }
            let flown: Vec<&Quantity<FlownSlot>> = family(&series::FLOWN, f, scheme).collect();
            if flown.is_empty() {
                continue;
            }
            for (runs, source) in [
                (featured, featured.first().map(|r| entity::run(r.run))),
                (others, Some("other_runs".to_string())),
            ] {
                let (Some(source), false) = (source, runs.is_empty()) else {
                    continue;
                };
                for block in slot_blocks(s.planned.len(), runs.len()) {
                    let mut values = Vec::with_capacity(block.len() * runs.len() * flown.len());
                    for k in block.clone() {
                        for run in runs {
                            values.extend(flown.iter().map(|q| (q.value)(&run.slots[k])));
                        }
                    }
                    let rows = std::iter::repeat_n(runs.len() * flown.len(), block.len());
                    self.send_slots(
                        &entity::plot(f, scheme, &source),
                        block,
                        Scalars::update_fields()
                            .with_scalars(values)
                            .columns(rows)?,
                    )?;
                }
            }
        }
        Ok(())
    }

    fn log_properties(&self, m: &MissionRecord) -> Result<()> {
        let rec = &self.rec;
        rec.send_recording_name(m.mission.name.clone())?;
        let mut groups: std::collections::BTreeMap<String, AnyValues> = Default::default();
        for (key, value) in m.properties() {
            let (group, field) = match key.split_once('.') {
                Some((g, f)) => (g.to_string(), f.to_string()),
                None => ("mission".to_string(), key.clone()),
            };
            let values = groups.remove(&group).unwrap_or_default();
            let field = ::rerun::ComponentIdentifier::try_new(&field)
                .map_err(|e| crate::error::Error::other(format!("property {key}: {e}")))?;
            let values =
                values.with_component::<::rerun::components::Text>(field, [value.as_str()]);
            groups.insert(group, values);
        }
        for (group, values) in groups {
            rec.send_property(group, &values)?;
        }
        Ok(())
    }
}

/// Per-run values (links, scalars) sent in one `send_columns` call, at most: a bound on the
/// memory of one call, whatever the number of runs.
const VALUES_PER_SEND: usize = 10_000;

/// Slots `0..slots` in blocks whose `runs` runs' values stay under [`VALUES_PER_SEND`] (at
/// least one slot per block); none when there are no runs.
fn slot_blocks(slots: usize, runs: usize) -> impl Iterator<Item = Range<usize>> {
    let per_block = (VALUES_PER_SEND / runs.max(1)).clamp(1, slots.max(1));
    let count = if runs == 0 { 0 } else { slots };
    (0..count)
        .step_by(per_block)
        .map(move |start| start..(start + per_block).min(count))
}

/// The quantities of `table` that family `f` plots for scheme `s`.
fn family<T>(
    table: &'static [Quantity<T>],
    f: Family,
    s: Scheme,
) -> impl Iterator<Item = &'static Quantity<T>> {
    table
        .iter()
        .filter(move |q| q.family == Some(f) && q.plotted_for(s))
}

fn family_quantities<T>(
    table: &'static [Quantity<T>],
    f: Family,
    s: Scheme,
) -> Vec<(&'static str, Shade)> {
    family(table, f, s).map(|q| (q.symbol, q.shade)).collect()
}

/// The colour key shown beside the plots.
fn key_text(m: &MissionRecord) -> String {
    let mut text = String::from("**Colours**: one per scheme in every view — ");
    let names: Vec<String> = m
        .schemes
        .iter()
        .map(|s| {
            let c = series::scheme_hex(s.scheme(), Shade::Full);
            format!("{} {c}", s.scheme().name())
        })
        .collect();
    text += &names.join(", ");
    text += ". Large sphere S, small sphere J; thick routes are the plans. Light shade: the \
             second quantity of a plot (I_E, P_J). Plots: plans thick, the featured run thin. \
             Ground: D (white), Ê and its disc (red), E of the featured run (pink); per-scheme \
             tabs: links green LoS, red NLoS, and the other runs.";
    text
}

impl Sink for RerunSink {
    fn begin(&mut self, m: &MissionRecord) -> Result<()> {
        let sink = RrdFileSink {
            state: self.state.clone(),
        };
        let rec = ::rerun::RecordingStreamBuilder::new(APPLICATION_ID)
            .recording_id(m.recording_id.clone())
            // Ignore the RERUN environment variable: recording is what was asked for.
            .enabled(true)
            .set_sinks(vec![Box::new(sink) as Box<dyn LogSink>])
            .context("starting the Rerun recording")?;
        rec.set_log_time_enabled(false);
        rec.set_log_tick_enabled(false);
        self.rec = rec;
        self.scene = Some(Scene {
            altitude: m.link.altitude,
            destination: m.link.destination,
            times_ns: (0..m.mission.time.slots)
                .map(|n| super::slot_time_ns(m.mission, n) as i64)
                .collect(),
        });
        self.log_properties(m)?;
        super::rerun_blueprint::send(&self.rec, m)?;
        self.log_static_world(m)?;
        for h in &m.schemes {
            self.log_static_scheme(m, h)?;
        }
        Ok(())
    }

    fn scheme(&mut self, s: &SchemeRecord) -> Result<()> {
        self.send_positions(s)?;
        let (featured, others) = s.runs.split_at(s.runs.len().min(1));
        if let Some(r) = featured.first() {
            self.send_run_links(s, featured, &entity::run(r.run))?;
        }
        self.send_run_links(s, others, "other_runs")?;
        self.send_plots(s)?;
        // At most one scheme's data in flight: wait until the file sink has encoded it.
        self.rec.flush_blocking().map_err(|e| {
            crate::error::Error::other(format!("writing {}: {e}", self.path.display()))
        })
    }

    fn finish(self: Box<Self>, end: &RecordEnd) -> Result<()> {
        let RerunSink {
            path, state, rec, ..
        } = *self;
        for (featured, entity) in [(true, entity::FEATURED_EVES), (false, entity::OTHER_EVES)] {
            let eves: Vec<&super::TrueEve> = end
                .eavesdroppers
                .iter()
                .filter(|e| e.featured == featured)
                .collect();
            if eves.is_empty() {
                continue;
            }
            let radius = if featured {
                NODE_RADIUS
            } else {
                OTHER_EVE_RADIUS
            };
            rec.log_static(
                entity,
                &Points3D::new(eves.iter().map(|e| p3(e.position, 0.0)))
                    .with_radii([radius])
                    .with_colors([color(colors::EVE_TRUE)])
                    .with_labels(eves.iter().map(|e| e.label(end.recorded_schemes)))
                    .with_show_labels(featured),
            )?;
        }
        rec.flush_blocking()
            .map_err(|e| crate::error::Error::other(format!("writing {}: {e}", path.display())))?;
        drop(rec);
        let mut s = state.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(e) = s.error.take() {
            crate::bail!("writing {}: {e}", path.display());
        }
        let mut encoder = s
            .encoder
            .take()
            .context("the Rerun file was finished already")?;
        encoder
            .finish()
            .with_context(|| format!("finishing {}", path.display()))?;
        let mut writer = encoder
            .into_inner()
            .with_context(|| format!("finishing {}", path.display()))?;
        writer
            .flush()
            .with_context(|| format!("flushing {}", path.display()))?;
        let file = writer
            .into_inner()
            .map_err(|e| e.into_error())
            .with_context(|| format!("flushing {}", path.display()))?;
        file.sync_all()
            .with_context(|| format!("syncing {}", path.display()))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slot_blocks_cover_every_slot_once_within_the_bound() {
        for (slots, runs) in [(100, 0), (100, 1), (100, 999), (7, 20_000), (100, 10_000)] {
            let blocks: Vec<Range<usize>> = slot_blocks(slots, runs).collect();
            if runs == 0 {
                assert!(blocks.is_empty());
                continue;
            }
            let covered: Vec<usize> = blocks.iter().flat_map(|b| b.clone()).collect();
            assert_eq!(
                covered,
                (0..slots).collect::<Vec<_>>(),
                "{slots} slots, {runs} runs"
            );
            for b in &blocks {
                assert!(!b.is_empty());
                assert!(b.len() == 1 || b.len() * runs <= VALUES_PER_SEND, "{b:?}");
            }
        }
        // 999 runs: 10 slots a block.
        assert_eq!(slot_blocks(100, 999).count(), 10);
    }
}
