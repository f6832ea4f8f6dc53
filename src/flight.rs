//! The records of a flown mission, shared by the simulator (which fills them) and the
//! recorders and figures (which read them).

use crate::link::Scheme;
use crate::mission::{vec2_serde, Vec2};
use serde::{Deserialize, Serialize};

/// LoS (true) or NLoS (false) of each link in one slot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct LinkLos {
    pub source_destination: bool,
    pub jammer_destination: bool,
    pub source_eve: bool,
    pub jammer_eve: bool,
}

/// What happened in one slot of one flown run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FlownSlot {
    /// 0-based slot index.
    pub slot: usize,
    /// Realised main-link rate I_M (bits/s/Hz).
    pub main_bps_hz: f64,
    /// Realised eavesdropper rate I_E at the true position (bits/s/Hz).
    pub eve_bps_hz: f64,
    /// Realised secrecy rate `[I_M - I_E]_+` when the source transmits, else 0.
    pub secrecy_bps_hz: f64,
    /// Realised harvested power (mW).
    pub harvested_mw: f64,
    pub los: LinkLos,
    /// Whether the source sent confidential data in this slot (planned secrecy rate > 0).
    pub transmitting: bool,
}

impl FlownSlot {
    /// A secrecy outage: the source sent confidential data and the eavesdropper's realised
    /// rate reached the main link's (`I_E >= I_M`).
    pub fn secrecy_outage(&self) -> bool {
        self.transmitting && self.eve_bps_hz >= self.main_bps_hz
    }
}

/// One Monte Carlo run of one scheme: a true eavesdropper and every slot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlownRun {
    pub scheme: Scheme,
    /// 0-based run index (its random stream depends only on the seed and this index).
    pub run: usize,
    #[serde(with = "vec2_serde")]
    pub eve_position: Vec2,
    pub slots: Vec<FlownSlot>,
}
