//! The MCAP sink: a chunked, zstd-compressed, indexed MCAP file with its summary section,
//! streamed to disk with the `mcap` crate (chunk by chunk: memory does not grow with the
//! recording), in Foxglove's well-known protobuf schemas (descriptors and message types from
//! the `foxglove` crate) so that Foxglove's 3D panel and plots and Rerun's MCAP importer read
//! it with no set-up.
//!
//! Topics (`<S>` is FUJ, GJT or WoJ; `<k>` a run index). Things that do not change are written
//! once, at mission time 0 (Foxglove keeps a scene entity of lifetime 0 until it is replaced,
//! and on a seek replays each topic's latest message, so they show at every time):
//! - `/world/scene` (`foxglove.SceneUpdate`, once): D, the estimated eavesdropper and its disc
//!   (centre w_E_hat, radius R_E; a translucent fill and an outline), the flying zone;
//! - `/world/true_eve` (`foxglove.SceneUpdate`, once): the true eavesdropper of each scheme's
//!   featured (first recorded) run; `/world/true_eve/all_runs`: those of every recorded run,
//!   each drawn once for all the schemes that share it;
//! - `/world/points` (`foxglove.PointCloud`, once) and `/<S>/plan/points` (per slot): D, the
//!   estimate and the disc's outline; the scheme's UAVs. The same things as the scenes, in the
//!   one 3D schema Rerun's MCAP importer draws (it has no decoder for `SceneUpdate`);
//! - `/tf` (`foxglove.FrameTransforms`): one message per slot with the frames
//!   `world` -> `<S>/source`, `<S>/jammer` of every scheme;
//! - `/<S>/plan/route` (`foxglove.SceneUpdate`, once): the whole planned routes;
//!   `/<S>/plan/scene` (per slot): both UAVs (in the scheme's colour, labelled `S · <S>`,
//!   `J · <S>`) and the planned links to D; `/<S>/plan/source_trail`,
//!   `/<S>/plan/jammer_trail` (`foxglove.PosesInFrame`): the positions flown so far;
//! - `/<S>/plan/slot` (`uavsim.PlannedSlot`, [`super::proto`]): every planned quantity;
//! - `/<S>/run/<k>/scene` (`foxglove.SceneUpdate`): the run's links coloured by LoS state
//!   (green LoS, red NLoS); `/<S>/run/<k>/slot` (`uavsim.FlownSlot`): every flown quantity.
//!
//! Schemes are written one after the other (the stream's order), so chunks of different
//! schemes overlap in time; readers merge them through the chunk and message indexes. The
//! frame `world` is Z-up with UAVs at z = H and ground nodes at z = 0. Every message's log
//! time = publish time = its timestamp = the slot's mission time ([`super::slot_time_ns`]),
//! compression runs single-threaded, so the same inputs give byte-identical files. A metadata
//! record `uavsim` holds the recording's properties ([`super::MissionRecord::properties`]).

use super::colors;
use super::proto::{self, Schema};
use super::series::{scheme_color, Shade};
use super::{MissionRecord, PlannedSlotRecord, RecordEnd, SchemeRecord, Sink};
use crate::error::{Context, Error, Result};
use crate::geom::Vec2;
use crate::link::EveDiscs;
use crate::sim::flight::FlownRun;
use foxglove::messages::{
    line_primitive, packed_element_field::NumericType, Color, CubePrimitive, CylinderPrimitive,
    Duration, FrameTransform, FrameTransforms, LinePrimitive, PackedElementField, Point3,
    PointCloud, Pose, PosesInFrame, Quaternion, SceneEntity, SceneUpdate, SpherePrimitive,
    TextPrimitive, Timestamp, Vector3,
};
use foxglove::Encode;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// The root frame of every scene.
pub(crate) const WORLD_FRAME: &str = "world";

/// Sphere diameters of the source, the jammer and a ground node in the 3D scene.
const SOURCE_DIAMETER: f64 = 0.24;
const JAMMER_DIAMETER: f64 = 0.18;
const NODE_DIAMETER: f64 = 0.16;
/// Height of a label above its object.
const LABEL_LIFT: f64 = 0.15;
/// The estimated and the true eavesdroppers' labels sit this far beyond and before them (in
/// y, away from and towards the default camera), clear of each other.
const EVE_LABEL_SHIFT: f64 = 0.45;
/// Line widths (pixels, scale-invariant).
const ROUTE_WIDTH: f64 = 3.0;
const LINK_WIDTH: f64 = 2.0;
const OUTLINE_WIDTH: f64 = 3.0;
/// zstd level of the chunks: 1, the fastest, keeps writing at several hundred thousand slot
/// records a second (the default, 3, costs half again as much time for 10% smaller files).
const ZSTD_LEVEL: u32 = 1;
/// Alpha of a planned route.
const ROUTE_ALPHA: f64 = 0.8;

/// The MCAP sink; see the module docs for its topics.
pub(crate) struct McapSink {
    path: PathBuf,
    writer: mcap::Writer<BufWriter<File>>,
    /// Channels in the order added; `topics` maps a topic to its index here.
    channels: Vec<Channel>,
    topics: BTreeMap<String, usize>,
    schemas: BTreeMap<String, u16>,
    world: Option<World>,
    /// Reused encoding buffer.
    buf: Vec<u8>,
}

struct Channel {
    topic: String,
    id: u16,
    sequence: u32,
}

#[derive(Clone, Copy)]
struct World {
    altitude: f64,
    destination: Vec2,
    eves: EveDiscs,
    zone_radius: f64,
}

fn timestamp(time_ns: u64) -> Timestamp {
    Timestamp::new(
        (time_ns / 1_000_000_000) as u32,
        (time_ns % 1_000_000_000) as u32,
    )
}

fn color(c: [f64; 4]) -> Option<Color> {
    Some(Color {
        r: c[0],
        g: c[1],
        b: c[2],
        a: c[3],
    })
}

fn vector(x: f64, y: f64, z: f64) -> Option<Vector3> {
    Some(Vector3 { x, y, z })
}

fn identity() -> Option<Quaternion> {
    Some(Quaternion {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 1.0,
    })
}

fn pose_at(x: f64, y: f64, z: f64) -> Option<Pose> {
    Some(Pose {
        position: vector(x, y, z),
        orientation: identity(),
    })
}

fn entity(id: &str, time_ns: u64) -> SceneEntity {
    SceneEntity {
        timestamp: Some(timestamp(time_ns)),
        frame_id: WORLD_FRAME.into(),
        id: id.into(),
        // Zero: visible until replaced by the next slot's entity of the same id.
        lifetime: Some(Duration::new(0, 0)),
        frame_locked: false,
        ..Default::default()
    }
}

fn sphere(x: f64, y: f64, z: f64, diameter: f64, c: [f64; 4]) -> SpherePrimitive {
    SpherePrimitive {
        pose: pose_at(x, y, z),
        size: vector(diameter, diameter, diameter),
        color: color(c),
    }
}

fn label(x: f64, y: f64, z: f64, text: String) -> TextPrimitive {
    TextPrimitive {
        pose: pose_at(x, y, z),
        billboard: true,
        font_size: 14.0,
        scale_invariant: true,
        color: color([1.0, 1.0, 1.0, 1.0]),
        text,
    }
}

fn line(points: &[[f64; 3]], thickness: f64, c: [f64; 4]) -> LinePrimitive {
    LinePrimitive {
        r#type: line_primitive::Type::LineStrip as i32,
        pose: pose_at(0.0, 0.0, 0.0),
        thickness,
        scale_invariant: true,
        points: points
            .iter()
            .map(|p| Point3 {
                x: p[0],
                y: p[1],
                z: p[2],
            })
            .collect(),
        color: color(c),
        colors: Vec::new(),
        indices: Vec::new(),
    }
}

/// A labelled sphere entity.
fn node(
    id: &str,
    time_ns: u64,
    at: [f64; 3],
    diameter: f64,
    c: [f64; 4],
    text: String,
) -> SceneEntity {
    let mut e = entity(id, time_ns);
    e.spheres.push(sphere(at[0], at[1], at[2], diameter, c));
    e.texts.push(label(at[0], at[1], at[2] + LABEL_LIFT, text));
    e
}

/// A `foxglove.PointCloud` in `world` of points with colours (x, y, z as float32, then RGBA
/// bytes): the 3D schema Rerun's MCAP importer draws.
fn point_cloud(time_ns: u64, points: impl IntoIterator<Item = ([f64; 3], [f64; 4])>) -> PointCloud {
    const STRIDE: u32 = 16;
    let mut data = Vec::new();
    for (p, c) in points {
        for v in p {
            data.extend_from_slice(&(v as f32).to_le_bytes());
        }
        data.extend(colors::rgba8(c));
    }
    let field = |name: &str, offset, kind: NumericType| PackedElementField {
        name: name.into(),
        offset,
        r#type: kind as i32,
    };
    PointCloud {
        timestamp: Some(timestamp(time_ns)),
        frame_id: WORLD_FRAME.into(),
        pose: pose_at(0.0, 0.0, 0.0),
        point_stride: STRIDE,
        fields: vec![
            field("x", 0, NumericType::Float32),
            field("y", 4, NumericType::Float32),
            field("z", 8, NumericType::Float32),
            field("red", 12, NumericType::Uint8),
            field("green", 13, NumericType::Uint8),
            field("blue", 14, NumericType::Uint8),
            field("alpha", 15, NumericType::Uint8),
        ],
        data: prost::bytes::Bytes::from(data),
    }
}

fn at(q: Vec2, z: f64) -> [f64; 3] {
    [q.x, q.y, z]
}

impl McapSink {
    /// Create the file at `path` (the caller renames it into place once finished).
    pub(crate) fn create(path: &Path) -> Result<McapSink> {
        let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
        let writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            // Single-threaded zstd: the bytes must not depend on the machine's core count.
            .compression_threads(0)
            .compression_level(ZSTD_LEVEL)
            .profile("")
            .library(concat!("uavsim ", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))
            .with_context(|| format!("starting the MCAP file {}", path.display()))?;
        Ok(McapSink {
            path: path.to_path_buf(),
            writer,
            channels: Vec::new(),
            topics: BTreeMap::new(),
            schemas: BTreeMap::new(),
            world: None,
            buf: Vec::new(),
        })
    }

    fn world(&self) -> Result<World> {
        self.world.context("begin() comes first")
    }

    fn schema_id(&mut self, name: &str, encoding: &str, data: &[u8]) -> Result<u16> {
        if let Some(id) = self.schemas.get(name) {
            return Ok(*id);
        }
        let id = self.writer.add_schema(name, encoding, data)?;
        self.schemas.insert(name.to_string(), id);
        Ok(id)
    }

    fn add_foxglove_channel<T: Encode>(&mut self, topic: &str) -> Result<()> {
        let schema = T::get_schema().context("a Foxglove message type has a schema")?;
        let schema_id = self.schema_id(&schema.name, &schema.encoding, &schema.data)?;
        self.add_channel(schema_id, topic, &T::get_message_encoding())
    }

    fn add_proto_channel(&mut self, topic: &str, schema: &Schema) -> Result<()> {
        let schema_id = self.schema_id(&schema.full_name, "protobuf", &schema.descriptor_set)?;
        self.add_channel(schema_id, topic, "protobuf")
    }

    fn add_channel(&mut self, schema_id: u16, topic: &str, encoding: &str) -> Result<()> {
        let id = self
            .writer
            .add_channel(schema_id, topic, encoding, &BTreeMap::new())?;
        self.topics.insert(topic.to_string(), self.channels.len());
        self.channels.push(Channel {
            topic: topic.to_string(),
            id,
            sequence: 0,
        });
        Ok(())
    }

    /// The index of `topic`'s channel (looked up once per run or scheme, not per message).
    fn channel(&self, topic: &str) -> Result<usize> {
        self.topics
            .get(topic)
            .copied()
            .with_context(|| format!("no MCAP channel {topic}"))
    }

    /// Write the encoded message in `self.buf` to the channel of `topic`.
    fn write_buf(&mut self, topic: &str, time_ns: u64) -> Result<()> {
        let ch = self.channel(topic)?;
        self.write_buf_to(ch, time_ns)
    }

    /// Write the encoded message in `self.buf` to channel `ch` ([`McapSink::channel`]).
    fn write_buf_to(&mut self, ch: usize, time_ns: u64) -> Result<()> {
        let channel = &mut self.channels[ch];
        channel.sequence += 1;
        let header = mcap::records::MessageHeader {
            channel_id: channel.id,
            sequence: channel.sequence,
            log_time: time_ns,
            publish_time: time_ns,
        };
        self.writer
            .write_to_known_channel(&header, &self.buf)
            .with_context(|| format!("writing {} to {}", channel.topic, self.path.display()))
    }

    fn write_foxglove<T: Encode>(&mut self, topic: &str, time_ns: u64, msg: &T) -> Result<()>
    where
        T::Error: Send + Sync + 'static,
    {
        let ch = self.channel(topic)?;
        self.write_foxglove_to(ch, time_ns, msg)
    }

    fn write_foxglove_to<T: Encode>(&mut self, ch: usize, time_ns: u64, msg: &T) -> Result<()>
    where
        T::Error: std::fmt::Display,
    {
        self.buf.clear();
        msg.encode(&mut self.buf).map_err(Error::other)?;
        self.write_buf_to(ch, time_ns)
    }

    fn write_scene(&mut self, topic: &str, time_ns: u64, entities: Vec<SceneEntity>) -> Result<()> {
        let msg = SceneUpdate {
            deletions: Vec::new(),
            entities,
        };
        self.write_foxglove(topic, time_ns, &msg)
    }

    /// `/world/scene` and `/world/points`, once.
    fn write_world(&mut self) -> Result<()> {
        let w = self.world()?;
        let d = w.destination;
        let destination = node(
            "destination",
            0,
            at(d, 0.0),
            NODE_DIAMETER,
            colors::DESTINATION,
            "D".into(),
        );
        let several = w.eves.len() > 1;
        let mut discs = Vec::new();
        let mut disc_points = Vec::new();
        for (k, eve) in w.eves.iter().enumerate() {
            let e = eve.estimate;
            let outline = super::circle_points(e, eve.radius, 0.0, super::CIRCLE_SEGMENTS);
            let (id, label) = if several {
                (
                    format!("eve_estimate_disc_{}", k + 1),
                    format!("Ê{} (estimate)", k + 1),
                )
            } else {
                ("eve_estimate_disc".to_string(), "Ê (estimate)".to_string())
            };
            let mut disc = node(
                &id,
                0,
                at(e, 0.0),
                0.5 * NODE_DIAMETER,
                colors::EVE_ESTIMATE,
                label,
            );
            disc.texts[0].pose = pose_at(e.x, e.y + EVE_LABEL_SHIFT, LABEL_LIFT);
            disc.cylinders.push(CylinderPrimitive {
                pose: pose_at(e.x, e.y, 0.0),
                size: vector(2.0 * eve.radius, 2.0 * eve.radius, 0.01),
                bottom_scale: 1.0,
                top_scale: 1.0,
                color: color(colors::EVE_DISC_FILL),
            });
            disc.lines
                .push(line(&outline, OUTLINE_WIDTH, colors::EVE_ESTIMATE));
            discs.push(disc);
            disc_points.push((at(e, 0.0), colors::EVE_ESTIMATE));
            disc_points.extend(outline.into_iter().map(|p| (p, colors::EVE_ESTIMATE)));
        }
        let mut zone = entity("zone", 0);
        zone.lines.push(line(
            &super::circle_points(d, w.zone_radius, 0.0, super::CIRCLE_SEGMENTS),
            1.0,
            colors::ZONE,
        ));
        // A ground reference so the altitude reads at a glance.
        zone.cubes.push(CubePrimitive {
            pose: pose_at(d.x, d.y, -0.005),
            size: vector(2.0 * w.zone_radius, 2.0 * w.zone_radius, 0.01),
            color: color([0.3, 0.3, 0.3, 0.15]),
        });
        let scene: Vec<_> = std::iter::once(destination)
            .chain(discs)
            .chain(std::iter::once(zone))
            .collect();
        self.write_scene("/world/scene", 0, scene)?;
        let points = std::iter::once((at(d, 0.0), colors::DESTINATION)).chain(disc_points);
        self.write_foxglove("/world/points", 0, &point_cloud(0, points))
    }

    /// `/tf`: one message per slot with every scheme's frames.
    fn write_frames(&mut self, m: &MissionRecord) -> Result<()> {
        let h = m.link.altitude;
        for n in 0..m.mission.time.slots {
            let t = super::slot_time_ns(m.mission, n);
            let mut transforms = Vec::new();
            for s in &m.schemes {
                let name = s.scheme().name();
                let slot = s.plan.design.slot(n);
                let frame = |node: &str, q: Vec2| FrameTransform {
                    timestamp: Some(timestamp(t)),
                    parent_frame_id: WORLD_FRAME.into(),
                    child_frame_id: format!("{name}/{node}"),
                    translation: vector(q.x, q.y, h),
                    rotation: identity(),
                };
                transforms.push(frame("source", slot.q_s));
                if s.scheme().has_jammer() {
                    transforms.push(frame("jammer", slot.q_j));
                }
            }
            self.write_foxglove("/tf", t, &FrameTransforms { transforms })?;
        }
        Ok(())
    }

    fn write_routes(&mut self, s: &SchemeRecord) -> Result<()> {
        let h = self.world()?.altitude;
        let scheme = s.scheme();
        let c = scheme_color(scheme, Shade::Full, ROUTE_ALPHA);
        let route = |id: &str, q: &[Vec2]| {
            let mut e = entity(id, 0);
            let points: Vec<[f64; 3]> = q.iter().map(|q| at(*q, h)).collect();
            e.lines.push(line(&points, ROUTE_WIDTH, c));
            e
        };
        let design = &s.header.plan.design;
        let mut entities = vec![route("source_route", design.q_s())];
        if scheme.has_jammer() {
            entities.push(route("jammer_route", design.q_j()));
        }
        self.write_scene(&format!("/{}/plan/route", scheme.name()), 0, entities)
    }

    fn write_planned_slot(&mut self, r: &PlannedSlotRecord) -> Result<()> {
        let w = self.world()?;
        let h = w.altitude;
        let name = r.scheme.name();
        let jammer = r.scheme.has_jammer();
        let full = scheme_color(r.scheme, Shade::Full, 1.0);
        let t = r.time_ns;
        let mut entities = vec![node(
            "source",
            t,
            at(r.q_s, h),
            SOURCE_DIAMETER,
            full,
            format!("S · {name}"),
        )];
        let mut points = vec![(at(r.q_s, h), full)];
        if jammer {
            entities.push(node(
                "jammer",
                t,
                at(r.q_j, h),
                JAMMER_DIAMETER,
                full,
                format!("J · {name}"),
            ));
            points.push((at(r.q_j, h), full));
        }
        let planned = scheme_color(r.scheme, Shade::Full, colors::LINK_PLANNED_ALPHA);
        for link in super::links(r.scheme, h, r.q_s, r.q_j, w.destination, None).as_slice() {
            let mut e = entity(&format!("link_{}", link.name), t);
            e.lines
                .push(line(&[link.from, link.to], LINK_WIDTH, planned));
            entities.push(e);
        }
        self.write_scene(&format!("/{name}/plan/scene"), t, entities)?;
        self.write_foxglove(&format!("/{name}/plan/points"), t, &point_cloud(t, points))?;
        proto::encode(&mut self.buf, |v| proto::visit_planned(r, h, v));
        self.write_buf(&format!("/{name}/plan/slot"), t)
    }

    fn write_trails(&mut self, s: &SchemeRecord, n: usize) -> Result<()> {
        let h = self.world()?.altitude;
        let scheme = s.scheme();
        let design = &s.header.plan.design;
        let t = s.planned[n].time_ns;
        let trail = |route: &[Vec2]| PosesInFrame {
            timestamp: Some(timestamp(t)),
            frame_id: WORLD_FRAME.into(),
            poses: route[..=n]
                .iter()
                .map(|q| Pose {
                    position: vector(q.x, q.y, h),
                    orientation: identity(),
                })
                .collect(),
        };
        let name = scheme.name();
        self.write_foxglove(
            &format!("/{name}/plan/source_trail"),
            t,
            &trail(design.q_s()),
        )?;
        if scheme.has_jammer() {
            self.write_foxglove(
                &format!("/{name}/plan/jammer_trail"),
                t,
                &trail(design.q_j()),
            )?;
        }
        Ok(())
    }

    fn write_run(&mut self, s: &SchemeRecord, run: &FlownRun) -> Result<()> {
        let w = self.world()?;
        let h = w.altitude;
        let name = s.scheme().name();
        let scene_ch = self.channel(&format!("/{name}/run/{}/scene", run.run))?;
        let slot_ch = self.channel(&format!("/{name}/run/{}/slot", run.run))?;
        // One scene message, its entities updated in place slot by slot.
        let mut scene = SceneUpdate::default();
        for (f, p) in run.slots.iter().zip(&s.planned) {
            let links = super::links(
                s.scheme(),
                h,
                p.q_s,
                p.q_j,
                w.destination,
                Some((run.eve_of(f), f.los)),
            );
            let links = links.as_slice();
            if scene.entities.len() != links.len() {
                scene.entities = links
                    .iter()
                    .map(|l| {
                        let mut e = entity(&format!("link_{}", l.name), 0);
                        e.lines
                            .push(line(&[l.from, l.to], LINK_WIDTH, colors::link(true)));
                        e
                    })
                    .collect();
            }
            for (e, l) in scene.entities.iter_mut().zip(links) {
                e.timestamp = Some(timestamp(p.time_ns));
                let segment = &mut e.lines[0];
                for (point, at) in segment.points.iter_mut().zip([l.from, l.to]) {
                    (point.x, point.y, point.z) = (at[0], at[1], at[2]);
                }
                segment.color = color(colors::link(l.los.unwrap_or(false)));
            }
            self.write_foxglove_to(scene_ch, p.time_ns, &scene)?;
            proto::encode(&mut self.buf, |v| {
                proto::visit_flown(run.run, f, p.time_ns, run.eve_of(f), v)
            });
            self.write_buf_to(slot_ch, p.time_ns)?;
        }
        Ok(())
    }

    /// `/world/true_eve` (featured runs) and `/world/true_eve/all_runs`, once.
    fn write_eavesdroppers(&mut self, end: &RecordEnd) -> Result<()> {
        let mut featured = Vec::new();
        let mut all = Vec::new();
        for (i, e) in end.eavesdroppers.iter().enumerate() {
            let make = |id: String| {
                let mut n = node(
                    &id,
                    0,
                    at(e.position, 0.0),
                    NODE_DIAMETER,
                    colors::EVE_TRUE,
                    e.label(end.recorded_schemes),
                );
                n.texts[0].pose = pose_at(e.position.x, e.position.y - EVE_LABEL_SHIFT, LABEL_LIFT);
                n
            };
            if e.featured {
                featured.push(make(format!("eve_{i}")));
            }
            all.push(make(format!("eve_{i}")));
        }
        self.write_scene("/world/true_eve", 0, featured)?;
        self.write_scene("/world/true_eve/all_runs", 0, all)
    }
}

impl Sink for McapSink {
    fn begin(&mut self, m: &MissionRecord) -> Result<()> {
        let metadata: BTreeMap<String, String> = m.properties().into_iter().collect();
        self.writer.write_metadata(&mcap::records::Metadata {
            name: "uavsim".into(),
            metadata,
        })?;
        self.world = Some(World {
            altitude: m.link.altitude,
            destination: m.link.destination,
            eves: m.link.eves,
            zone_radius: m.mission.geometry.zone_radius,
        });
        for topic in [
            "/world/scene",
            "/world/true_eve",
            "/world/true_eve/all_runs",
        ] {
            self.add_foxglove_channel::<SceneUpdate>(topic)?;
        }
        self.add_foxglove_channel::<PointCloud>("/world/points")?;
        self.add_foxglove_channel::<FrameTransforms>("/tf")?;
        for s in &m.schemes {
            let name = s.scheme().name();
            for what in ["route", "scene"] {
                self.add_foxglove_channel::<SceneUpdate>(&format!("/{name}/plan/{what}"))?;
            }
            self.add_foxglove_channel::<PointCloud>(&format!("/{name}/plan/points"))?;
            self.add_foxglove_channel::<PosesInFrame>(&format!("/{name}/plan/source_trail"))?;
            if s.scheme().has_jammer() {
                self.add_foxglove_channel::<PosesInFrame>(&format!("/{name}/plan/jammer_trail"))?;
            }
            for k in &s.runs {
                self.add_foxglove_channel::<SceneUpdate>(&format!("/{name}/run/{k}/scene"))?;
            }
        }
        self.write_world()?;
        self.write_frames(m)
    }

    fn scheme(&mut self, s: &SchemeRecord) -> Result<()> {
        let h = self.world()?.altitude;
        let name = s.scheme().name();
        // The numeric messages' schemas, from the records themselves (the field walk that
        // encodes them).
        if let Some(first) = s.planned.first() {
            let schema = Schema::of(proto::PLANNED_SLOT, |v| proto::visit_planned(first, h, v));
            self.add_proto_channel(&format!("/{name}/plan/slot"), &schema)?;
        }
        for run in s.runs {
            if let Some(f) = run.slots.first() {
                let schema = Schema::of(proto::FLOWN_SLOT, |v| {
                    proto::visit_flown(run.run, f, 0, run.eve_of(f), v)
                });
                self.add_proto_channel(&format!("/{name}/run/{}/slot", run.run), &schema)?;
            }
        }
        self.write_routes(s)?;
        for (n, r) in s.planned.iter().enumerate() {
            self.write_planned_slot(r)?;
            self.write_trails(s, n)?;
        }
        for run in s.runs {
            self.write_run(s, run)?;
        }
        Ok(())
    }

    fn finish(mut self: Box<Self>, end: &RecordEnd) -> Result<()> {
        self.write_eavesdroppers(end)?;
        let McapSink {
            path, mut writer, ..
        } = *self;
        // `finish` writes the summary section; the writer's Drop would swallow its error.
        writer
            .finish()
            .with_context(|| format!("finishing the MCAP file {}", path.display()))?;
        let file = writer
            .into_inner()
            .into_inner()
            .map_err(|e| e.into_error())
            .with_context(|| format!("flushing {}", path.display()))?;
        file.sync_all()
            .with_context(|| format!("syncing {}", path.display()))?;
        Ok(())
    }
}
