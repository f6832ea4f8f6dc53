//! The Rerun sink (`rerun` cargo feature): a `.rrd` recording made with the `rerun` crate
//! (0.36.3), opened by the viewer of the same version on a 3D view beside the plots.
//!
//! - World: `world`, right-handed Z-up; UAVs at z = H, ground nodes at z = 0. Static:
//!   `world/destination`, `world/eve_estimate` (centre and the disc of radius R_E),
//!   `world/zone`; per scheme `<S>` and node: `world/<S>/source` (point), `.../trail` (line
//!   strip of the positions so far), `.../route` (static, the whole planned route), the same
//!   for `world/<S>/jammer` in FUJ and GJT, and `world/<S>/links` (planned links to D); per
//!   run `<k>`: `world/<S>/run/<k>/eve` (static, the true eavesdropper) and
//!   `world/<S>/run/<k>/links` coloured by LoS state (green LoS, red NLoS).
//! - Scalars: `plots/<quantity>/plan/<S>` for p_s_mw, p_j_mw, zeta, main_bps_hz (I_M),
//!   eve_bound_bps_hz (I_E_max), secrecy_bps_hz and harvested_mw; and
//!   `plots/<quantity>/run/<S>/<k>` for main_bps_hz, eve_bps_hz (realised I_E at the true E),
//!   secrecy_bps_hz and harvested_mw of each recorded run.
//! - Timelines: `mission_time` (a duration, `n T / N`, the same nanoseconds as the MCAP) and
//!   `slot` (a sequence, n). The wall-clock `log_time` timeline is switched off and the
//!   recording id is fixed ([`super::recording_id`]), so the same inputs give the same
//!   contents; Rerun's row and chunk ids stay time-based, so the bytes differ.
//! - A blueprint, activated on open: the 3D view on the left, the plots on the right.
//!
//! The recording is built in memory and written with one `write` at [`Sink::finish`], so its
//! errors are returned rather than lost on a writer thread.

use super::colors;
use super::{FlownSlotRecord, MissionRecord, PlannedSlotRecord, Sink};
use crate::geom::Vec2;
use crate::link::Scheme;
use ::rerun::blueprint::{
    Blueprint, BlueprintActivation, ContainerLike, Horizontal, Spatial3DView, TimePanel,
    TimeSeriesView, Vertical,
};
use anyhow::{Context, Result};
use std::collections::BTreeMap;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// The application id of every uavsim recording.
pub const APPLICATION_ID: &str = "uavsim";
/// Timeline names.
pub const MISSION_TIME: &str = "mission_time";
pub const SLOT: &str = "slot";

/// The planned quantities plotted, with their axis titles: (entity name, title).
pub const PLAN_SERIES: [(&str, &str); 7] = [
    ("p_s_mw", "P_S (mW)"),
    ("p_j_mw", "P_J (mW)"),
    ("zeta", "zeta"),
    ("main_bps_hz", "I_M (bits/s/Hz)"),
    ("eve_bound_bps_hz", "I_E_max (bits/s/Hz)"),
    ("secrecy_bps_hz", "secrecy rate (bits/s/Hz)"),
    ("harvested_mw", "harvested power (mW)"),
];
/// The flown quantities plotted per run.
pub const RUN_SERIES: [&str; 4] = [
    "main_bps_hz",
    "eve_bps_hz",
    "secrecy_bps_hz",
    "harvested_mw",
];

const UAV_RADIUS: f32 = 0.075;
const NODE_RADIUS: f32 = 0.06;
const LINE_RADIUS: f32 = 0.01;

/// The Rerun sink; see the module docs for its entities.
pub struct RerunSink {
    path: PathBuf,
    stream: Option<(::rerun::RecordingStream, ::rerun::sink::MemorySinkStorage)>,
    altitude: f64,
    destination: Vec2,
    trails: BTreeMap<Scheme, Trails>,
}

/// The positions flown so far by the source and the jammer of one scheme.
#[derive(Default)]
struct Trails {
    source: Vec<[f32; 3]>,
    jammer: Vec<[f32; 3]>,
}

fn color(c: [f64; 4]) -> ::rerun::Color {
    let [r, g, b, a] = colors::rgba8(c);
    ::rerun::Color::from_unmultiplied_rgba(r, g, b, a)
}

fn p3(q: Vec2, z: f64) -> [f32; 3] {
    [q.x as f32, q.y as f32, z as f32]
}

fn f3(p: [f64; 3]) -> [f32; 3] {
    p.map(|v| v as f32)
}

/// The blueprint: a 3D view of `world` beside one plot per quantity.
pub fn blueprint() -> Blueprint {
    let plot = |title: &str, quantities: &[&str]| -> ContainerLike {
        TimeSeriesView::new(title)
            .with_origin("/plots")
            .with_contents(
                quantities
                    .iter()
                    .map(|q| format!("+ /plots/{q}/**"))
                    .collect::<Vec<_>>(),
            )
            .into()
    };
    let plots = Vertical::new([
        plot("secrecy rate (bits/s/Hz)", &["secrecy_bps_hz"]),
        plot(
            "I_M, I_E_max, realised I_E (bits/s/Hz)",
            &["main_bps_hz", "eve_bound_bps_hz", "eve_bps_hz"],
        ),
        plot("P_S, P_J (mW)", &["p_s_mw", "p_j_mw"]),
        plot("zeta", &["zeta"]),
        plot("harvested power (mW)", &["harvested_mw"]),
    ]);
    let scene: ContainerLike = Spatial3DView::new("scene").with_origin("/world").into();
    Blueprint::new(Horizontal::new([scene, plots.into()]).with_column_shares([0.55, 0.45]))
        .with_time_panel(TimePanel::new().with_timeline(MISSION_TIME))
}

impl RerunSink {
    /// A sink that writes `path` at [`Sink::finish`].
    pub fn create(path: &Path) -> RerunSink {
        RerunSink {
            path: path.to_path_buf(),
            stream: None,
            altitude: 0.0,
            destination: Vec2::zeros(),
            trails: BTreeMap::new(),
        }
    }

    fn rec(&self) -> Result<&::rerun::RecordingStream> {
        self.stream
            .as_ref()
            .map(|(rec, _)| rec)
            .context("begin() comes first")
    }
}

fn set_slot_time(rec: &::rerun::RecordingStream, slot: usize, time_ns: u64) {
    rec.set_time_sequence(SLOT, slot as i64);
    rec.set_time(MISSION_TIME, std::time::Duration::from_nanos(time_ns));
}

impl Sink for RerunSink {
    fn begin(&mut self, m: &MissionRecord) -> Result<()> {
        let (rec, storage) = ::rerun::RecordingStreamBuilder::new(APPLICATION_ID)
            .recording_id(m.recording_id.clone())
            .recording_name(m.mission.name.clone())
            // Ignore the RERUN environment variable: recording is what was asked for.
            .enabled(true)
            .memory()
            .context("starting the Rerun recording")?;
        rec.set_log_time_enabled(false);
        rec.set_log_tick_enabled(false);
        blueprint()
            .send(
                &rec,
                BlueprintActivation {
                    make_active: true,
                    make_default: true,
                },
            )
            .context("sending the Rerun blueprint")?;

        let link = &m.link;
        let h = link.altitude;
        self.altitude = h;
        self.destination = link.destination;
        rec.log_static("world", &::rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
        rec.log_static(
            "world/destination",
            &::rerun::Points3D::new([p3(link.destination, 0.0)])
                .with_radii([NODE_RADIUS])
                .with_colors([color(colors::DESTINATION)])
                .with_labels(["D"]),
        )?;
        rec.log_static(
            "world/eve_estimate",
            &::rerun::Points3D::new([p3(link.eve_estimate, 0.0)])
                .with_radii([0.5 * NODE_RADIUS])
                .with_colors([color(colors::EVE_ESTIMATE)])
                .with_labels(["E (estimate)"]),
        )?;
        let disc = super::circle_points(
            link.eve_estimate,
            link.eve_radius,
            0.0,
            super::CIRCLE_SEGMENTS,
        );
        rec.log_static(
            "world/eve_estimate/disc",
            &::rerun::LineStrips3D::new([disc.into_iter().map(f3).collect::<Vec<_>>()])
                .with_radii([LINE_RADIUS])
                .with_colors([color(colors::EVE_ESTIMATE)]),
        )?;
        let zone = super::circle_points(
            link.destination,
            m.mission.geometry.zone_radius,
            0.0,
            super::CIRCLE_SEGMENTS,
        );
        rec.log_static(
            "world/zone",
            &::rerun::LineStrips3D::new([zone.into_iter().map(f3).collect::<Vec<_>>()])
                .with_radii([0.5 * LINE_RADIUS])
                .with_colors([color(colors::ZONE)]),
        )?;

        for s in &m.schemes {
            let name = s.scheme().name();
            let design = &s.plan.design;
            let route = |r: &[Vec2]| r.iter().map(|q| p3(*q, h)).collect::<Vec<_>>();
            let fade = |c: [f64; 4]| color([c[0], c[1], c[2], 0.35]);
            rec.log_static(
                format!("world/{name}/source/route"),
                &::rerun::LineStrips3D::new([route(&design.q_s)])
                    .with_radii([0.5 * LINE_RADIUS])
                    .with_colors([fade(colors::SOURCE)]),
            )?;
            if s.scheme().has_jammer() {
                rec.log_static(
                    format!("world/{name}/jammer/route"),
                    &::rerun::LineStrips3D::new([route(&design.q_j)])
                        .with_radii([0.5 * LINE_RADIUS])
                        .with_colors([fade(colors::JAMMER)]),
                )?;
            }
            for (q, _) in PLAN_SERIES {
                rec.log_static(
                    format!("plots/{q}/plan/{name}"),
                    &::rerun::SeriesLines::new().with_names([format!("{name} plan")]),
                )?;
            }
            for r in &s.runs {
                rec.log_static(
                    format!("world/{name}/run/{}/eve", r.run),
                    &::rerun::Points3D::new([p3(r.eve_position, 0.0)])
                        .with_radii([NODE_RADIUS])
                        .with_colors([color(colors::EVE_TRUE)])
                        .with_labels([format!("E (run {})", r.run)]),
                )?;
                for q in RUN_SERIES {
                    rec.log_static(
                        format!("plots/{q}/run/{name}/{}", r.run),
                        &::rerun::SeriesLines::new().with_names([format!("{name} run {}", r.run)]),
                    )?;
                }
            }
            self.trails.insert(s.scheme(), Trails::default());
        }
        self.stream = Some((rec, storage));
        Ok(())
    }

    fn planned_slot(&mut self, r: &PlannedSlotRecord) -> Result<()> {
        let h = self.altitude;
        let destination = self.destination;
        let name = r.scheme.name();
        let trails = self
            .trails
            .get_mut(&r.scheme)
            .with_context(|| format!("{name} was not announced in begin()"))?;
        trails.source.push(p3(r.q_s, h));
        trails.jammer.push(p3(r.q_j, h));
        let (source_trail, jammer_trail) = (trails.source.clone(), trails.jammer.clone());
        let rec = self.rec()?;
        set_slot_time(rec, r.slot, r.time_ns);
        rec.log(
            format!("world/{name}/source"),
            &::rerun::Points3D::new([p3(r.q_s, h)])
                .with_radii([UAV_RADIUS])
                .with_colors([color(colors::SOURCE)])
                .with_labels([format!("S ({name})")]),
        )?;
        rec.log(
            format!("world/{name}/source/trail"),
            &::rerun::LineStrips3D::new([source_trail])
                .with_radii([LINE_RADIUS])
                .with_colors([color(colors::SOURCE)]),
        )?;
        if r.scheme.has_jammer() {
            rec.log(
                format!("world/{name}/jammer"),
                &::rerun::Points3D::new([p3(r.q_j, h)])
                    .with_radii([UAV_RADIUS])
                    .with_colors([color(colors::JAMMER)])
                    .with_labels([format!("J ({name})")]),
            )?;
            rec.log(
                format!("world/{name}/jammer/trail"),
                &::rerun::LineStrips3D::new([jammer_trail])
                    .with_radii([LINE_RADIUS])
                    .with_colors([color(colors::JAMMER)]),
            )?;
        }
        let links = super::links(r.scheme, h, r.q_s, r.q_j, destination, None);
        rec.log(
            format!("world/{name}/links"),
            &::rerun::LineStrips3D::new(links.iter().map(|l| [f3(l.from), f3(l.to)]))
                .with_radii([0.5 * LINE_RADIUS])
                .with_colors([color(colors::LINK_PLANNED)]),
        )?;
        let values = [
            r.p_s_mw,
            r.p_j_mw,
            r.zeta,
            r.rates.main_bps_hz,
            r.rates.eve_bound_bps_hz,
            r.rates.secrecy_bps_hz,
            r.rates.harvested_mw,
        ];
        for ((q, _), v) in PLAN_SERIES.iter().zip(values) {
            rec.log(
                format!("plots/{q}/plan/{name}"),
                &::rerun::Scalars::single(v),
            )?;
        }
        Ok(())
    }

    fn flown_slot(&mut self, r: &FlownSlotRecord) -> Result<()> {
        let h = self.altitude;
        let name = r.scheme.name();
        let f = &r.flown;
        let rec = self.rec()?;
        set_slot_time(rec, f.slot, r.time_ns);
        let links = super::links(
            r.scheme,
            h,
            r.q_s,
            r.q_j,
            self.destination,
            Some((r.eve_position, f.los)),
        );
        rec.log(
            format!("world/{name}/run/{}/links", r.run),
            &::rerun::LineStrips3D::new(links.iter().map(|l| [f3(l.from), f3(l.to)]))
                .with_radii([0.5 * LINE_RADIUS])
                .with_colors(
                    links
                        .iter()
                        .map(|l| color(colors::link(l.los.unwrap_or(false)))),
                )
                .with_labels(links.iter().map(|l| l.name)),
        )?;
        let values = [
            f.main_bps_hz,
            f.eve_bps_hz,
            f.secrecy_bps_hz,
            f.harvested_mw,
        ];
        for (q, v) in RUN_SERIES.iter().zip(values) {
            rec.log(
                format!("plots/{q}/run/{name}/{}", r.run),
                &::rerun::Scalars::single(v),
            )?;
        }
        Ok(())
    }

    fn finish(self: Box<Self>) -> Result<()> {
        let (rec, storage) = self.stream.context("begin() comes first")?;
        rec.flush_blocking()
            .map_err(|e| anyhow::anyhow!("flushing the Rerun recording: {e}"))?;
        let bytes = storage
            .drain_as_bytes()
            .context("encoding the Rerun recording")?;
        drop(rec);
        let mut file = std::fs::File::create(&self.path)
            .with_context(|| format!("creating {}", self.path.display()))?;
        file.write_all(&bytes)
            .and_then(|_| file.sync_all())
            .with_context(|| format!("writing {}", self.path.display()))?;
        Ok(())
    }
}
