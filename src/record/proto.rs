//! uavsim's own protobuf messages for the numeric MCAP topics (package `uavsim`, file
//! `uavsim/record.proto`): one message per planned slot and one per flown slot, so that
//! Foxglove's Plot panel, `mcap-protobuf-support` and Rerun's MCAP importer read every value
//! by field name. Foxglove has no well-known scalar schema; the 3D topics use Foxglove's own
//! schemas (see [`super::mcap`]).
//!
//! Each message is declared once, in [`proto_message!`], which derives both the prost struct
//! and its descriptor, so the two cannot drift apart.

use prost::Message as _;
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::{DescriptorProto, FieldDescriptorProto, FileDescriptorProto, FileDescriptorSet};

/// The package of uavsim's messages.
pub const PACKAGE: &str = "uavsim";
/// The `.proto` file name inside the descriptor.
pub const FILE_NAME: &str = "uavsim/record.proto";

/// A protobuf message whose schema can be written to an MCAP file.
pub trait ProtoMessage: prost::Message + Sized {
    /// Fully qualified name, e.g. `uavsim.PlannedSlot` (the MCAP schema name).
    const FULL_NAME: &'static str;
    /// The serialized `FileDescriptorSet` that defines the message (the MCAP schema data).
    fn file_descriptor_set() -> Vec<u8>;
}

macro_rules! proto_rust_type {
    (double) => {
        f64
    };
    (uint32) => {
        u32
    };
    (bool) => {
        bool
    };
}

macro_rules! proto_field_type {
    (double) => {
        Type::Double
    };
    (uint32) => {
        Type::Uint32
    };
    (bool) => {
        Type::Bool
    };
}

/// Declare a proto3 message of scalar fields: the prost struct and its descriptor.
macro_rules! proto_message {
    (
        $(#[$meta:meta])*
        $name:ident {
            $( $(#[$fmeta:meta])* $field:ident : $ty:ident = $tag:literal ),* $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, PartialEq, prost::Message)]
        pub struct $name {
            $(
                $(#[$fmeta])*
                #[prost($ty, tag = $tag)]
                pub $field: proto_rust_type!($ty),
            )*
        }

        impl $name {
            /// The message's descriptor (proto3 scalar fields).
            pub fn descriptor() -> DescriptorProto {
                DescriptorProto {
                    name: Some(stringify!($name).to_string()),
                    field: vec![$(
                        FieldDescriptorProto {
                            name: Some(stringify!($field).to_string()),
                            number: Some($tag.parse().expect("tag is a number")),
                            label: Some(Label::Optional as i32),
                            r#type: Some(proto_field_type!($ty) as i32),
                            json_name: Some(stringify!($field).to_string()),
                            ..Default::default()
                        },
                    )*],
                    ..Default::default()
                }
            }
        }

        impl ProtoMessage for $name {
            const FULL_NAME: &'static str = concat!("uavsim.", stringify!($name));
            fn file_descriptor_set() -> Vec<u8> {
                file_descriptor_set(vec![$name::descriptor()])
            }
        }
    };
}

fn file_descriptor_set(messages: Vec<DescriptorProto>) -> Vec<u8> {
    FileDescriptorSet {
        file: vec![FileDescriptorProto {
            name: Some(FILE_NAME.to_string()),
            package: Some(PACKAGE.to_string()),
            message_type: messages,
            syntax: Some("proto3".to_string()),
            ..Default::default()
        }],
    }
    .encode_to_vec()
}

proto_message! {
    /// One planned slot of one scheme, under the mean channel (topic `/<scheme>/plan/slot`).
    PlannedSlot {
        /// 0-based slot index n.
        slot: uint32 = "1",
        /// Mission time of the slot's start, n T / N (s).
        mission_time_s: double = "2",
        /// Source power P_S (mW).
        p_s_mw: double = "3",
        /// Jammer power P_J (mW).
        p_j_mw: double = "4",
        /// Power-splitting ratio zeta.
        zeta: double = "5",
        /// Main-link rate I_M (bits/s/Hz).
        main_bps_hz: double = "6",
        /// Worst-case bound I_E_max on the eavesdropper's rate (bits/s/Hz).
        eve_bound_bps_hz: double = "7",
        /// Instantaneous secrecy rate [I_M - I_E_max]_+ (bits/s/Hz).
        secrecy_bps_hz: double = "8",
        /// Smooth secrecy rate I_M - I_E_max (bits/s/Hz, may be negative).
        smooth_secrecy_bps_hz: double = "9",
        /// Harvested power E_H (mW).
        harvested_mw: double = "10",
        /// Source position x, y and the altitude H.
        source_x: double = "11",
        source_y: double = "12",
        /// Jammer position x, y.
        jammer_x: double = "13",
        jammer_y: double = "14",
        altitude: double = "15",
    }
}

proto_message! {
    /// One flown slot of one Monte Carlo run (topic `/<scheme>/run/<k>/slot`).
    FlownSlot {
        /// 0-based run index k.
        run: uint32 = "1",
        /// 0-based slot index n.
        slot: uint32 = "2",
        /// Mission time of the slot's start (s).
        mission_time_s: double = "3",
        /// Realised main-link rate I_M (bits/s/Hz).
        main_bps_hz: double = "4",
        /// Realised eavesdropper rate I_E at the true position (bits/s/Hz).
        eve_bps_hz: double = "5",
        /// Realised secrecy rate (bits/s/Hz).
        secrecy_bps_hz: double = "6",
        /// Realised harvested power (mW).
        harvested_mw: double = "7",
        /// Whether the source sent confidential data.
        transmitting: bool = "8",
        /// LoS (true) or NLoS (false) per link.
        los_source_destination: bool = "9",
        los_jammer_destination: bool = "10",
        los_source_eve: bool = "11",
        los_jammer_eve: bool = "12",
        /// The true eavesdropper's position.
        eve_x: double = "13",
        eve_y: double = "14",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn descriptor_matches_the_encoding() {
        // Every field declared in the descriptor round-trips through the prost encoding under
        // the tag the descriptor names: encode a message with one field set and check the key.
        let d = PlannedSlot::descriptor();
        assert_eq!(d.field.len(), 15);
        let msg = PlannedSlot {
            harvested_mw: 1.5,
            ..Default::default()
        };
        let bytes = msg.encode_to_vec();
        let tag = d
            .field
            .iter()
            .find(|f| f.name() == "harvested_mw")
            .unwrap()
            .number();
        // Key = (tag << 3) | wire type 1 (64-bit).
        assert_eq!(bytes[0] as i32, (tag << 3) | 1);
        assert_eq!(&bytes[1..], &1.5f64.to_le_bytes());

        let set = FileDescriptorSet::decode(FlownSlot::file_descriptor_set().as_slice()).unwrap();
        assert_eq!(set.file[0].package(), PACKAGE);
        assert_eq!(set.file[0].message_type[0].name(), "FlownSlot");
        assert_eq!(FlownSlot::FULL_NAME, "uavsim.FlownSlot");
        let bool_field = &set.file[0].message_type[0].field[7];
        assert_eq!(bool_field.name(), "transmitting");
        assert_eq!(bool_field.r#type(), Type::Bool);
    }
}
