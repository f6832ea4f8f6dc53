//! The MCAP sink: a chunked, zstd-compressed, indexed MCAP file with its summary section,
//! written with the `mcap` crate, in Foxglove's well-known protobuf schemas (descriptors and
//! message types from the `foxglove` crate) so that Foxglove's 3D panel and plots and Rerun's
//! MCAP importer read it with no set-up.
//!
//! Topics (`<S>` is FUJ, GJT or WoJ; `<k>` a run index):
//! - `/world/scene` (`foxglove.SceneUpdate`): D, the estimated-eavesdropper disc (centre
//!   w_E_hat, radius R_E) and the flying zone, on the ground;
//! - `/tf` (`foxglove.FrameTransforms`): `world` -> `<S>/source`, `<S>/jammer` per slot;
//! - `/<S>/plan/scene` (`foxglove.SceneUpdate`): both UAVs, their planned routes and the
//!   planned links to D; `/<S>/plan/source_trail`, `/<S>/plan/jammer_trail`
//!   (`foxglove.PosesInFrame`): the positions flown so far;
//! - `/<S>/plan/slot` (`uavsim.PlannedSlot`): P_S, P_J, zeta, I_M, I_E_max, secrecy rate, E_H;
//! - `/<S>/run/<k>/scene` (`foxglove.SceneUpdate`): the run's true eavesdropper and the links
//!   coloured by LoS state (green LoS, red NLoS); `/<S>/run/<k>/slot` (`uavsim.FlownSlot`).
//!
//! The frame `world` is Z-up with UAVs at z = H and ground nodes at z = 0. Every message's
//! log time = publish time = its timestamp = the slot's mission time ([`super::slot_time_ns`]),
//! compression runs single-threaded, so the same inputs give byte-identical files. A metadata
//! record `uavsim` holds the mission name, seed, N, T and each scheme's method and ASR.

use super::colors;
use super::proto::{self, ProtoMessage};
use super::{FlownSlotRecord, MissionRecord, PlannedSlotRecord, Sink};
use crate::geom::Vec2;
use crate::link::Scheme;
use anyhow::{Context, Result};
use foxglove::messages::{
    line_primitive, Color, CubePrimitive, CylinderPrimitive, Duration, FrameTransform,
    FrameTransforms, LinePrimitive, Point3, Pose, PosesInFrame, Quaternion, SceneEntity,
    SceneUpdate, SpherePrimitive, TextPrimitive, Timestamp, Vector3,
};
use foxglove::Encode;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// The root frame of every scene.
pub const WORLD_FRAME: &str = "world";

/// Sphere diameter of a UAV and a ground node in the 3D scene.
const UAV_DIAMETER: f64 = 0.15;
const NODE_DIAMETER: f64 = 0.12;

/// The MCAP sink; see the module docs for its topics.
pub struct McapSink {
    path: PathBuf,
    writer: mcap::Writer<BufWriter<File>>,
    channels: BTreeMap<String, Channel>,
    schemas: BTreeMap<String, u16>,
    /// Per scheme: altitude, destination, routes, positions flown so far.
    scenes: BTreeMap<Scheme, SchemeScene>,
    world: Option<WorldScene>,
}

struct Channel {
    id: u16,
    sequence: u32,
}

struct SchemeScene {
    source_route: Vec<Vec2>,
    jammer_route: Vec<Vec2>,
}

struct WorldScene {
    altitude: f64,
    destination: Vec2,
    eve_estimate: Vec2,
    eve_radius: f64,
    zone_radius: f64,
    /// The last slot for which the world scene was written.
    last_slot: Option<usize>,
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

fn line(
    points: &[[f64; 3]],
    kind: line_primitive::Type,
    thickness: f64,
    c: [f64; 4],
) -> LinePrimitive {
    LinePrimitive {
        r#type: kind as i32,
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

fn route_points(route: &[Vec2], altitude: f64) -> Vec<[f64; 3]> {
    route.iter().map(|q| [q.x, q.y, altitude]).collect()
}

impl McapSink {
    /// Create the file at `path` (the caller renames it into place once finished).
    pub fn create(path: &Path) -> Result<McapSink> {
        let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
        let writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            // Single-threaded zstd: the bytes must not depend on the machine's core count.
            .compression_threads(0)
            .profile("")
            .library(concat!("uavsim ", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))
            .with_context(|| format!("starting the MCAP file {}", path.display()))?;
        Ok(McapSink {
            path: path.to_path_buf(),
            writer,
            channels: BTreeMap::new(),
            schemas: BTreeMap::new(),
            scenes: BTreeMap::new(),
            world: None,
        })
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

    fn add_proto_channel<T: ProtoMessage>(&mut self, topic: &str) -> Result<()> {
        let schema_id = self.schema_id(T::FULL_NAME, "protobuf", &T::file_descriptor_set())?;
        self.add_channel(schema_id, topic, "protobuf")
    }

    fn add_channel(&mut self, schema_id: u16, topic: &str, encoding: &str) -> Result<()> {
        let id = self
            .writer
            .add_channel(schema_id, topic, encoding, &BTreeMap::new())?;
        self.channels
            .insert(topic.to_string(), Channel { id, sequence: 0 });
        Ok(())
    }

    fn write_encoded(&mut self, topic: &str, time_ns: u64, data: &[u8]) -> Result<()> {
        let channel = self
            .channels
            .get_mut(topic)
            .with_context(|| format!("no MCAP channel {topic}"))?;
        channel.sequence += 1;
        let header = mcap::records::MessageHeader {
            channel_id: channel.id,
            sequence: channel.sequence,
            log_time: time_ns,
            publish_time: time_ns,
        };
        self.writer
            .write_to_known_channel(&header, data)
            .with_context(|| format!("writing {topic} to {}", self.path.display()))
    }

    fn write_foxglove<T: Encode>(&mut self, topic: &str, time_ns: u64, msg: &T) -> Result<()>
    where
        T::Error: Send + Sync + 'static,
    {
        let mut buf = Vec::with_capacity(msg.encoded_len().unwrap_or(256));
        msg.encode(&mut buf)?;
        self.write_encoded(topic, time_ns, &buf)
    }

    fn write_proto<T: ProtoMessage>(&mut self, topic: &str, time_ns: u64, msg: &T) -> Result<()> {
        let buf = msg.encode_to_vec();
        self.write_encoded(topic, time_ns, &buf)
    }

    fn write_world_scene(&mut self, slot: usize, time_ns: u64) -> Result<()> {
        let Some(w) = self.world.as_mut() else {
            return Ok(());
        };
        if w.last_slot == Some(slot) {
            return Ok(());
        }
        w.last_slot = Some(slot);
        let (d, e) = (w.destination, w.eve_estimate);
        let mut destination = entity("destination", time_ns);
        destination
            .spheres
            .push(sphere(d.x, d.y, 0.0, NODE_DIAMETER, colors::DESTINATION));
        destination.texts.push(label(d.x, d.y, 0.15, "D".into()));
        let mut disc = entity("eve_estimate_disc", time_ns);
        disc.cylinders.push(CylinderPrimitive {
            pose: pose_at(e.x, e.y, 0.0),
            size: vector(2.0 * w.eve_radius, 2.0 * w.eve_radius, 0.01),
            bottom_scale: 1.0,
            top_scale: 1.0,
            color: color(colors::EVE_ESTIMATE),
        });
        disc.lines.push(line(
            &super::circle_points(e, w.eve_radius, 0.0, super::CIRCLE_SEGMENTS),
            line_primitive::Type::LineStrip,
            2.0,
            [
                colors::EVE_ESTIMATE[0],
                colors::EVE_ESTIMATE[1],
                colors::EVE_ESTIMATE[2],
                1.0,
            ],
        ));
        disc.texts
            .push(label(e.x, e.y, 0.15, "E (estimate)".into()));
        let mut zone = entity("zone", time_ns);
        zone.lines.push(line(
            &super::circle_points(d, w.zone_radius, 0.0, super::CIRCLE_SEGMENTS),
            line_primitive::Type::LineStrip,
            1.0,
            colors::ZONE,
        ));
        // A ground reference so the altitude reads at a glance.
        zone.cubes.push(CubePrimitive {
            pose: pose_at(d.x, d.y, -0.005),
            size: vector(2.0 * w.zone_radius, 2.0 * w.zone_radius, 0.01),
            color: color([0.3, 0.3, 0.3, 0.15]),
        });
        let msg = SceneUpdate {
            deletions: Vec::new(),
            entities: vec![destination, disc, zone],
        };
        self.write_foxglove("/world/scene", time_ns, &msg)
    }
}

impl Sink for McapSink {
    fn begin(&mut self, m: &MissionRecord) -> Result<()> {
        let mission = m.mission;
        let mut meta = BTreeMap::new();
        meta.insert("mission".to_string(), mission.name.clone());
        meta.insert("seed".to_string(), mission.simulation.seed.to_string());
        meta.insert("slots".to_string(), mission.time.slots.to_string());
        meta.insert(
            "duration_s".to_string(),
            mission.time.duration_s.to_string(),
        );
        meta.insert("recording_id".to_string(), m.recording_id.clone());
        for s in &m.schemes {
            let name = s.scheme().name();
            meta.insert(format!("{name}.method"), s.plan.method.name().to_string());
            meta.insert(format!("{name}.asr_bps_hz"), s.plan.asr_bps_hz.to_string());
            meta.insert(format!("{name}.recorded_runs"), s.runs.len().to_string());
        }
        self.writer.write_metadata(&mcap::records::Metadata {
            name: "uavsim".into(),
            metadata: meta,
        })?;

        self.world = Some(WorldScene {
            altitude: m.link.altitude,
            destination: m.link.destination,
            eve_estimate: m.link.eve_estimate,
            eve_radius: m.link.eve_radius,
            zone_radius: mission.geometry.zone_radius,
            last_slot: None,
        });
        self.add_foxglove_channel::<SceneUpdate>("/world/scene")?;
        self.add_foxglove_channel::<FrameTransforms>("/tf")?;
        for s in &m.schemes {
            let name = s.scheme().name();
            self.add_foxglove_channel::<SceneUpdate>(&format!("/{name}/plan/scene"))?;
            self.add_foxglove_channel::<PosesInFrame>(&format!("/{name}/plan/source_trail"))?;
            if s.scheme().has_jammer() {
                self.add_foxglove_channel::<PosesInFrame>(&format!("/{name}/plan/jammer_trail"))?;
            }
            self.add_proto_channel::<proto::PlannedSlot>(&format!("/{name}/plan/slot"))?;
            for r in &s.runs {
                self.add_foxglove_channel::<SceneUpdate>(&format!("/{name}/run/{}/scene", r.run))?;
                self.add_proto_channel::<proto::FlownSlot>(&format!("/{name}/run/{}/slot", r.run))?;
            }
            self.scenes.insert(
                s.scheme(),
                SchemeScene {
                    source_route: s.plan.design.q_s.clone(),
                    jammer_route: s.plan.design.q_j.clone(),
                },
            );
        }
        Ok(())
    }

    fn planned_slot(&mut self, r: &PlannedSlotRecord) -> Result<()> {
        self.write_world_scene(r.slot, r.time_ns)?;
        let (altitude, destination) = {
            let w = self.world.as_ref().context("begin() comes first")?;
            (w.altitude, w.destination)
        };
        let name = r.scheme.name();
        let jammer = r.scheme.has_jammer();
        let scene = self
            .scenes
            .get(&r.scheme)
            .with_context(|| format!("{name} was not announced in begin()"))?;

        // Frames of both UAVs.
        let mut transforms = vec![FrameTransform {
            timestamp: Some(timestamp(r.time_ns)),
            parent_frame_id: WORLD_FRAME.into(),
            child_frame_id: format!("{name}/source"),
            translation: vector(r.q_s.x, r.q_s.y, altitude),
            rotation: identity(),
        }];
        if jammer {
            transforms.push(FrameTransform {
                timestamp: Some(timestamp(r.time_ns)),
                parent_frame_id: WORLD_FRAME.into(),
                child_frame_id: format!("{name}/jammer"),
                translation: vector(r.q_j.x, r.q_j.y, altitude),
                rotation: identity(),
            });
        }

        // UAVs, routes, planned links.
        let mut source = entity("source", r.time_ns);
        source.spheres.push(sphere(
            r.q_s.x,
            r.q_s.y,
            altitude,
            UAV_DIAMETER,
            colors::SOURCE,
        ));
        source.texts.push(label(
            r.q_s.x,
            r.q_s.y,
            altitude + 0.2,
            format!("S ({name})"),
        ));
        let mut route_s = entity("source_route", r.time_ns);
        route_s.lines.push(line(
            &route_points(&scene.source_route, altitude),
            line_primitive::Type::LineStrip,
            1.0,
            [
                colors::SOURCE[0],
                colors::SOURCE[1],
                colors::SOURCE[2],
                0.35,
            ],
        ));
        let mut entities = vec![source, route_s];
        if jammer {
            let mut j = entity("jammer", r.time_ns);
            j.spheres.push(sphere(
                r.q_j.x,
                r.q_j.y,
                altitude,
                UAV_DIAMETER,
                colors::JAMMER,
            ));
            j.texts.push(label(
                r.q_j.x,
                r.q_j.y,
                altitude + 0.2,
                format!("J ({name})"),
            ));
            let mut route_j = entity("jammer_route", r.time_ns);
            route_j.lines.push(line(
                &route_points(&scene.jammer_route, altitude),
                line_primitive::Type::LineStrip,
                1.0,
                [
                    colors::JAMMER[0],
                    colors::JAMMER[1],
                    colors::JAMMER[2],
                    0.35,
                ],
            ));
            entities.push(j);
            entities.push(route_j);
        }
        for link in super::links(r.scheme, altitude, r.q_s, r.q_j, destination, None) {
            let mut e = entity(&format!("link_{}", link.name), r.time_ns);
            e.lines.push(line(
                &[link.from, link.to],
                line_primitive::Type::LineStrip,
                2.0,
                colors::LINK_PLANNED,
            ));
            entities.push(e);
        }

        // Trails: the positions of slots 0..=n.
        let trail = |route: &[Vec2]| PosesInFrame {
            timestamp: Some(timestamp(r.time_ns)),
            frame_id: WORLD_FRAME.into(),
            poses: route[..=r.slot]
                .iter()
                .map(|q| Pose {
                    position: vector(q.x, q.y, altitude),
                    orientation: identity(),
                })
                .collect(),
        };
        let source_trail = trail(&scene.source_route);
        let jammer_trail = jammer.then(|| trail(&scene.jammer_route));

        let numbers = proto::PlannedSlot {
            slot: r.slot as u32,
            mission_time_s: r.time_ns as f64 * 1e-9,
            p_s_mw: r.p_s_mw,
            p_j_mw: r.p_j_mw,
            zeta: r.zeta,
            main_bps_hz: r.rates.main_bps_hz,
            eve_bound_bps_hz: r.rates.eve_bound_bps_hz,
            secrecy_bps_hz: r.rates.secrecy_bps_hz,
            smooth_secrecy_bps_hz: r.rates.smooth_secrecy_bps_hz,
            harvested_mw: r.rates.harvested_mw,
            source_x: r.q_s.x,
            source_y: r.q_s.y,
            jammer_x: r.q_j.x,
            jammer_y: r.q_j.y,
            altitude,
        };

        self.write_foxglove("/tf", r.time_ns, &FrameTransforms { transforms })?;
        self.write_foxglove(
            &format!("/{name}/plan/scene"),
            r.time_ns,
            &SceneUpdate {
                deletions: Vec::new(),
                entities,
            },
        )?;
        self.write_foxglove(
            &format!("/{name}/plan/source_trail"),
            r.time_ns,
            &source_trail,
        )?;
        if let Some(t) = jammer_trail {
            self.write_foxglove(&format!("/{name}/plan/jammer_trail"), r.time_ns, &t)?;
        }
        self.write_proto(&format!("/{name}/plan/slot"), r.time_ns, &numbers)
    }

    fn flown_slot(&mut self, r: &FlownSlotRecord) -> Result<()> {
        let (altitude, destination) = {
            let w = self.world.as_ref().context("begin() comes first")?;
            (w.altitude, w.destination)
        };
        let name = r.scheme.name();
        let f = &r.flown;
        let mut eve = entity("eve", r.time_ns);
        let w = r.eve_position;
        eve.spheres
            .push(sphere(w.x, w.y, 0.0, NODE_DIAMETER, colors::EVE_TRUE));
        eve.texts
            .push(label(w.x, w.y, 0.15, format!("E (run {})", r.run)));
        let mut entities = vec![eve];
        for link in super::links(
            r.scheme,
            altitude,
            r.q_s,
            r.q_j,
            destination,
            Some((w, f.los)),
        ) {
            let mut e = entity(&format!("link_{}", link.name), r.time_ns);
            e.lines.push(line(
                &[link.from, link.to],
                line_primitive::Type::LineStrip,
                2.0,
                colors::link(link.los.unwrap_or(false)),
            ));
            entities.push(e);
        }
        let numbers = proto::FlownSlot {
            run: r.run as u32,
            slot: f.slot as u32,
            mission_time_s: r.time_ns as f64 * 1e-9,
            main_bps_hz: f.main_bps_hz,
            eve_bps_hz: f.eve_bps_hz,
            secrecy_bps_hz: f.secrecy_bps_hz,
            harvested_mw: f.harvested_mw,
            transmitting: f.transmitting,
            los_source_destination: f.los.source_destination,
            los_jammer_destination: f.los.jammer_destination,
            los_source_eve: f.los.source_eve,
            los_jammer_eve: f.los.jammer_eve,
            eve_x: w.x,
            eve_y: w.y,
        };
        self.write_foxglove(
            &format!("/{name}/run/{}/scene", r.run),
            r.time_ns,
            &SceneUpdate {
                deletions: Vec::new(),
                entities,
            },
        )?;
        self.write_proto(&format!("/{name}/run/{}/slot", r.run), r.time_ns, &numbers)
    }

    fn finish(self: Box<Self>) -> Result<()> {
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
