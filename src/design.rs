//! A design: the decision variables of (P1) for every slot — powers P_S[n], P_J[n], the PSR
//! zeta[n] and both trajectories q_S[n], q_J[n], n = 1..N — and the objectives evaluated on it
//! through [`crate::link`].
//!
//! Slot positions are q[1..N] with q[1] the start; the N-th move (from q[N]) must land within
//! one step of the landing site. In WoJ the jammer is silent (`P_J = 0`); its route is carried
//! so that every design has the same shape, and no constraint or rate looks at it.

use crate::geom::{vec2_list_serde, Vec2};
use crate::link::{average, LinkModel, Scheme, SlotDesign, SlotRates};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Design {
    pub p_s_mw: Vec<f64>,
    pub p_j_mw: Vec<f64>,
    pub zeta: Vec<f64>,
    #[serde(with = "vec2_list_serde")]
    pub q_s: Vec<Vec2>,
    #[serde(with = "vec2_list_serde")]
    pub q_j: Vec<Vec2>,
}

impl Design {
    /// Number of slots N.
    pub fn slots(&self) -> usize {
        self.p_s_mw.len()
    }

    /// Whether every per-slot array has the same length.
    pub(crate) fn is_consistent(&self) -> bool {
        let n = self.p_s_mw.len();
        self.p_j_mw.len() == n && self.zeta.len() == n && self.q_s.len() == n && self.q_j.len() == n
    }

    /// Slot `n` (0-based).
    pub fn slot(&self, n: usize) -> SlotDesign {
        SlotDesign {
            p_s: self.p_s_mw[n],
            p_j: self.p_j_mw[n],
            zeta: self.zeta[n],
            q_s: self.q_s[n],
            q_j: self.q_j[n],
        }
    }

    pub fn slot_iter(&self) -> impl Iterator<Item = SlotDesign> + '_ {
        (0..self.slots()).map(|n| self.slot(n))
    }

    /// Per-slot rates and harvested power under the mean channel.
    pub(crate) fn slot_rates(&self, link: &LinkModel, scheme: Scheme) -> Vec<SlotRates> {
        self.slot_iter()
            .map(|s| link.slot_rates(scheme, &s))
            .collect()
    }

    /// The true average secrecy rate `(1/N) sum [I_M - I_E_max]_+` (bits/s/Hz).
    pub fn asr(&self, link: &LinkModel, scheme: Scheme) -> f64 {
        average(self.slot_iter().map(|s| link.secrecy_rate(scheme, &s)))
    }

    /// The paper's smooth objective `(1/N) sum (I_M - I_E_max)` (bits/s/Hz).
    pub fn smooth_objective(&self, link: &LinkModel, scheme: Scheme) -> f64 {
        average(
            self.slot_iter()
                .map(|s| link.smooth_secrecy_rate(scheme, &s)),
        )
    }

    /// Set every zeta to the EH-tight closed form of (P6).
    pub fn set_eh_tight_psr(&mut self, link: &LinkModel, scheme: Scheme) {
        for n in 0..self.slots() {
            self.zeta[n] = link.eh_tight_psr(scheme, &self.slot(n));
        }
    }
}
