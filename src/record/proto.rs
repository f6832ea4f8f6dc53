//! uavsim's own protobuf messages for the numeric MCAP topics (package `uavsim`, file
//! `uavsim/record.proto`): `uavsim.PlannedSlot` per planned slot and `uavsim.FlownSlot` per
//! flown slot, one field per quantity, so that Foxglove's Plot panel, `mcap-protobuf-support`
//! and Rerun's MCAP importer read every value by field name. Foxglove has no well-known scalar
//! schema; the 3D topics use Foxglove's own schemas (see [`super::mcap`]).
//!
//! Each message's fields are listed once, in a visitor ([`visit_planned`], [`visit_flown`])
//! that walks the quantity tables of [`super::series`] between a few fixed fields: the same
//! walk gives the descriptor ([`Schema::of`]) and the encoding ([`encode`]), so the two cannot
//! drift apart, and a new row in a table is a new field. Field numbers are 1, 2, ... in visit
//! order; encoding is proto3's (fields equal to their default are omitted).

use super::series;
use super::PlannedSlotRecord;
use crate::geom::Vec2;
use crate::sim::flight::FlownSlot;
use prost::encoding;
use prost::Message as _;
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::{DescriptorProto, FieldDescriptorProto, FileDescriptorProto, FileDescriptorSet};

/// The package of uavsim's messages.
pub(crate) const PACKAGE: &str = "uavsim";
/// The `.proto` file name inside the descriptor.
pub(crate) const FILE_NAME: &str = "uavsim/record.proto";
/// Message names (the MCAP schema names are `uavsim.<name>`).
pub(crate) const PLANNED_SLOT: &str = "PlannedSlot";
pub(crate) const FLOWN_SLOT: &str = "FlownSlot";

/// One field's value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Value {
    U32(u32),
    F64(f64),
    Bool(bool),
}

/// The fields of a planned slot, in order: `slot`, `mission_time_s` (s), every quantity of
/// [`series::PLANNED`], the source and jammer positions and the altitude H.
pub(crate) fn visit_planned(
    r: &PlannedSlotRecord,
    altitude: f64,
    visit: &mut dyn FnMut(&'static str, Value),
) {
    visit("slot", Value::U32(r.slot as u32));
    visit("mission_time_s", Value::F64(r.time_ns as f64 * 1e-9));
    for q in &series::PLANNED {
        visit(q.field, Value::F64((q.value)(r)));
    }
    visit("source_x", Value::F64(r.q_s.x));
    visit("source_y", Value::F64(r.q_s.y));
    visit("jammer_x", Value::F64(r.q_j.x));
    visit("jammer_y", Value::F64(r.q_j.y));
    visit("altitude", Value::F64(altitude));
}

/// The fields of a flown slot of run `run`, in order: `run`, `slot`, `mission_time_s` (s),
/// every quantity of [`series::FLOWN`], `transmitting`, the LoS state of each link and the true
/// eavesdropper's position.
pub(crate) fn visit_flown(
    run: usize,
    f: &FlownSlot,
    time_ns: u64,
    eve: Vec2,
    visit: &mut dyn FnMut(&'static str, Value),
) {
    visit("run", Value::U32(run as u32));
    visit("slot", Value::U32(f.slot as u32));
    visit("mission_time_s", Value::F64(time_ns as f64 * 1e-9));
    for q in &series::FLOWN {
        visit(q.field, Value::F64((q.value)(f)));
    }
    visit("transmitting", Value::Bool(f.transmitting));
    visit(
        "los_source_destination",
        Value::Bool(f.los.source_destination),
    );
    visit(
        "los_jammer_destination",
        Value::Bool(f.los.jammer_destination),
    );
    visit("los_source_eve", Value::Bool(f.los.source_eve));
    visit("los_jammer_eve", Value::Bool(f.los.jammer_eve));
    visit("eve_x", Value::F64(eve.x));
    visit("eve_y", Value::F64(eve.y));
}

/// A message's schema: its name and the serialized `FileDescriptorSet` that defines it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Schema {
    /// Fully qualified name, e.g. `uavsim.PlannedSlot`.
    pub(crate) full_name: String,
    pub(crate) descriptor_set: Vec<u8>,
    pub(crate) fields: Vec<&'static str>,
}

impl Schema {
    /// The schema of message `name` whose fields `walk` visits (with any record's values).
    pub(crate) fn of(name: &str, walk: impl FnOnce(&mut dyn FnMut(&'static str, Value))) -> Schema {
        let mut fields = Vec::new();
        walk(&mut |field, value| fields.push((field, value)));
        let message = DescriptorProto {
            name: Some(name.to_string()),
            field: fields
                .iter()
                .zip(1..)
                .map(|(&(field, value), number)| FieldDescriptorProto {
                    name: Some(field.to_string()),
                    number: Some(number),
                    label: Some(Label::Optional as i32),
                    r#type: Some(match value {
                        Value::U32(_) => Type::Uint32,
                        Value::F64(_) => Type::Double,
                        Value::Bool(_) => Type::Bool,
                    } as i32),
                    json_name: Some(field.to_string()),
                    ..Default::default()
                })
                .collect(),
            ..Default::default()
        };
        let set = FileDescriptorSet {
            file: vec![FileDescriptorProto {
                name: Some(FILE_NAME.to_string()),
                package: Some(PACKAGE.to_string()),
                message_type: vec![message],
                syntax: Some("proto3".to_string()),
                ..Default::default()
            }],
        };
        Schema {
            full_name: format!("{PACKAGE}.{name}"),
            descriptor_set: set.encode_to_vec(),
            fields: fields.into_iter().map(|(f, _)| f).collect(),
        }
    }
}

/// Encode the fields `walk` visits into `buf` (cleared first), numbered 1, 2, ... in order.
pub(crate) fn encode(buf: &mut Vec<u8>, walk: impl FnOnce(&mut dyn FnMut(&'static str, Value))) {
    buf.clear();
    let mut tag = 0u32;
    walk(&mut |_, value| {
        tag += 1;
        match value {
            Value::U32(v) if v != 0 => encoding::uint32::encode(tag, &v, buf),
            // Bit-exact default test: -0.0 is kept.
            Value::F64(v) if v.to_bits() != 0 => encoding::double::encode(tag, &v, buf),
            Value::Bool(true) => encoding::bool::encode(tag, &true, buf),
            _ => {}
        }
    });
}

/// The wire type of a field (for the tests).
#[cfg(test)]
pub(crate) fn wire_type(value: Value) -> encoding::WireType {
    match value {
        Value::U32(_) | Value::Bool(_) => encoding::WireType::Varint,
        Value::F64(_) => encoding::WireType::SixtyFourBit,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::link::{Scheme, SlotRates};
    use prost::encoding::WireType;

    fn planned() -> PlannedSlotRecord {
        PlannedSlotRecord {
            scheme: Scheme::Gjt,
            slot: 3,
            time_ns: 60_000_000,
            q_s: Vec2::new(0.5, -0.25),
            q_j: Vec2::new(0.0, 0.0),
            p_s_mw: 2.5,
            p_j_mw: 0.0,
            zeta: 0.25,
            rates: SlotRates {
                main_bps_hz: 3.0,
                eve_bound_bps_hz: 1.0,
                smooth_secrecy_bps_hz: 2.0,
                secrecy_bps_hz: 2.0,
                harvested_mw: 1.5,
            },
            code: crate::link::WiretapCode {
                codeword_bps_hz: 2.5,
                secrecy_bps_hz: 1.5,
            },
        }
    }

    /// A minimal proto3 decoder: field number -> raw value bits.
    fn decode(mut bytes: &[u8]) -> std::collections::BTreeMap<u32, u64> {
        let mut out = std::collections::BTreeMap::new();
        while !bytes.is_empty() {
            let (tag, wire) = encoding::decode_key(&mut bytes).unwrap();
            let v = match wire {
                WireType::Varint => encoding::decode_varint(&mut bytes).unwrap(),
                WireType::SixtyFourBit => {
                    let (v, rest) = bytes.split_at(8);
                    bytes = rest;
                    u64::from_le_bytes(v.try_into().unwrap())
                }
                other => panic!("unexpected wire type {other:?}"),
            };
            out.insert(tag, v);
        }
        out
    }

    #[test]
    fn descriptor_and_encoding_agree_field_by_field() {
        let r = planned();
        let schema = Schema::of(PLANNED_SLOT, |v| visit_planned(&r, 0.1, v));
        assert_eq!(schema.full_name, "uavsim.PlannedSlot");
        let set = FileDescriptorSet::decode(schema.descriptor_set.as_slice()).unwrap();
        let fields = &set.file[0].message_type[0].field;
        assert_eq!(set.file[0].package(), PACKAGE);
        assert_eq!(fields.len(), 2 + series::PLANNED.len() + 5);
        let mut buf = Vec::new();
        encode(&mut buf, |v| visit_planned(&r, 0.1, v));
        let decoded = decode(&buf);
        // Each visited value sits under its descriptor's number and type; defaults are omitted.
        let mut values = Vec::new();
        visit_planned(&r, 0.1, &mut |name, value| values.push((name, value)));
        for (d, (name, value)) in fields.iter().zip(values) {
            assert_eq!(d.name(), name);
            let want = match value {
                Value::U32(v) => (d.r#type() == Type::Uint32, u64::from(v)),
                Value::F64(v) => (d.r#type() == Type::Double, v.to_bits()),
                Value::Bool(v) => (d.r#type() == Type::Bool, u64::from(v)),
            };
            assert!(want.0, "{name}: descriptor type {:?}", d.r#type());
            assert_eq!(
                decoded.get(&(d.number() as u32)).copied().unwrap_or(0),
                want.1,
                "{name}"
            );
        }
        // P_J = 0 and q_j = (0, 0) are omitted (proto3 defaults); zeta is field 5.
        let p_j = fields.iter().find(|f| f.name() == "p_j_mw").unwrap();
        assert!(!decoded.contains_key(&(p_j.number() as u32)));
        assert_eq!(decoded[&5], 0.25f64.to_bits());
        assert_eq!(wire_type(Value::F64(1.0)), WireType::SixtyFourBit);
    }

    #[test]
    fn the_flown_message_carries_the_flown_table_then_los_and_eve() {
        let f = FlownSlot::example(1, 2.0, 0.5);
        let schema = Schema::of(FLOWN_SLOT, |v| {
            visit_flown(4, &f, 0, Vec2::new(1.0, 2.0), v)
        });
        let mut want = vec!["run", "slot", "mission_time_s"];
        want.extend(series::FLOWN.iter().map(|q| q.field));
        want.extend([
            "transmitting",
            "los_source_destination",
            "los_jammer_destination",
            "los_source_eve",
            "los_jammer_eve",
            "eve_x",
            "eve_y",
        ]);
        assert_eq!(schema.fields, want);
    }
}
