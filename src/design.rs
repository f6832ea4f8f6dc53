//! A design: the decision variables of (P1) for every slot — powers `P_S[n]`, `P_J[n]`, the
//! PSR `zeta[n]` and both trajectories `q_S[n]`, `q_J[n]`, n = 1..N — and the objectives
//! evaluated on it through [`crate::link`].
//!
//! Slot positions are `q[1..N]` with `q[1]` the start; the N-th move (from `q[N]`) must land
//! within one step of the landing site. In WoJ the jammer is silent (`P_J = 0`); its route is
//! carried so that every design has the same shape, and no constraint or rate looks at it.

use crate::geom::{vec2_list_serde, Vec2};
use crate::link::{average, LinkModel, Scheme, SlotDesign, SlotRates};
use serde::{Deserialize, Serialize};

/// The decision variables of all N slots. Every per-slot array has N entries: [`Design::new`]
/// refuses arrays of unequal lengths, and so does reading a plan file (a bad-input error);
/// the `_mut` accessors give slices, which cannot change the length.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "DesignFields")]
pub struct Design(DesignFields);

/// The five per-slot arrays as a plan file holds them (a newtype serializes as what it
/// wraps); a [`Design`] once their lengths are checked.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct DesignFields {
    p_s_mw: Vec<f64>,
    p_j_mw: Vec<f64>,
    zeta: Vec<f64>,
    #[serde(with = "vec2_list_serde")]
    q_s: Vec<Vec2>,
    #[serde(with = "vec2_list_serde")]
    q_j: Vec<Vec2>,
}

impl TryFrom<DesignFields> for Design {
    type Error = UnequalSlotCounts;

    fn try_from(f: DesignFields) -> Result<Design, UnequalSlotCounts> {
        Design::try_new(f.p_s_mw, f.p_j_mw, f.zeta, f.q_s, f.q_j)
    }
}

/// Per-slot arrays of a design that do not all have the same length N.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "a design's per-slot arrays must all have N entries, one per slot; these have \
     p_s_mw {p_s_mw}, p_j_mw {p_j_mw}, zeta {zeta}, q_s {q_s}, q_j {q_j}"
)]
pub struct UnequalSlotCounts {
    pub p_s_mw: usize,
    pub p_j_mw: usize,
    pub zeta: usize,
    pub q_s: usize,
    pub q_j: usize,
}

impl Design {
    /// The design of N slots with these powers `P_S[n]`, `P_J[n]` (mW), PSRs `zeta[n]` and
    /// routes `q_S[n]`, `q_J[n]`. Panics if the five arrays do not have the same length (a
    /// planner's bug; [`Design::try_new`] returns the error instead).
    pub fn new(
        p_s_mw: Vec<f64>,
        p_j_mw: Vec<f64>,
        zeta: Vec<f64>,
        q_s: Vec<Vec2>,
        q_j: Vec<Vec2>,
    ) -> Design {
        Design::try_new(p_s_mw, p_j_mw, zeta, q_s, q_j).unwrap_or_else(|e| panic!("{e}"))
    }

    /// [`Design::new`], or the lengths of the five arrays if they are not all the same.
    pub fn try_new(
        p_s_mw: Vec<f64>,
        p_j_mw: Vec<f64>,
        zeta: Vec<f64>,
        q_s: Vec<Vec2>,
        q_j: Vec<Vec2>,
    ) -> Result<Design, UnequalSlotCounts> {
        let n = p_s_mw.len();
        if [p_j_mw.len(), zeta.len(), q_s.len(), q_j.len()] != [n; 4] {
            return Err(UnequalSlotCounts {
                p_s_mw: n,
                p_j_mw: p_j_mw.len(),
                zeta: zeta.len(),
                q_s: q_s.len(),
                q_j: q_j.len(),
            });
        }
        Ok(Design(DesignFields {
            p_s_mw,
            p_j_mw,
            zeta,
            q_s,
            q_j,
        }))
    }

    /// Number of slots N.
    pub fn slots(&self) -> usize {
        self.0.p_s_mw.len()
    }

    /// Source power `P_S[n]` (mW).
    pub fn p_s_mw(&self) -> &[f64] {
        &self.0.p_s_mw
    }

    /// Jammer power `P_J[n]` (mW); 0 in WoJ.
    pub fn p_j_mw(&self) -> &[f64] {
        &self.0.p_j_mw
    }

    /// Power-splitting ratio `zeta[n]` at D (the fraction to the decoder).
    pub fn zeta(&self) -> &[f64] {
        &self.0.zeta
    }

    /// Source route `q_S[n]`.
    pub fn q_s(&self) -> &[Vec2] {
        &self.0.q_s
    }

    /// Jammer route `q_J[n]`.
    pub fn q_j(&self) -> &[Vec2] {
        &self.0.q_j
    }

    /// Source power `P_S[n]` (mW), to change in place.
    pub fn p_s_mw_mut(&mut self) -> &mut [f64] {
        &mut self.0.p_s_mw
    }

    /// Jammer power `P_J[n]` (mW), to change in place.
    pub fn p_j_mw_mut(&mut self) -> &mut [f64] {
        &mut self.0.p_j_mw
    }

    /// Power-splitting ratio `zeta[n]`, to change in place.
    pub fn zeta_mut(&mut self) -> &mut [f64] {
        &mut self.0.zeta
    }

    /// Source route `q_S[n]`, to change in place.
    pub fn q_s_mut(&mut self) -> &mut [Vec2] {
        &mut self.0.q_s
    }

    /// Jammer route `q_J[n]`, to change in place.
    pub fn q_j_mut(&mut self) -> &mut [Vec2] {
        &mut self.0.q_j
    }

    /// Slot `n` (0-based).
    pub fn slot(&self, n: usize) -> SlotDesign {
        SlotDesign {
            p_s: self.0.p_s_mw[n],
            p_j: self.0.p_j_mw[n],
            zeta: self.0.zeta[n],
            q_s: self.0.q_s[n],
            q_j: self.0.q_j[n],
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
            self.0.zeta[n] = link.eh_tight_psr(scheme, &self.slot(n));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one_slot() -> Design {
        let q = vec![Vec2::new(1.0, 2.0)];
        Design::new(vec![0.5], vec![0.0], vec![0.25], q.clone(), q)
    }

    #[test]
    fn unequal_arrays_are_refused() {
        let q = vec![Vec2::zeros(); 2];
        let e = Design::try_new(vec![1.0; 2], vec![1.0; 2], vec![0.5], q.clone(), q).unwrap_err();
        assert_eq!(
            e.to_string(),
            "a design's per-slot arrays must all have N entries, one per slot; these have \
             p_s_mw 2, p_j_mw 2, zeta 1, q_s 2, q_j 2"
        );
    }

    #[test]
    fn the_json_form_is_the_five_arrays_and_a_short_one_is_refused() {
        let json =
            r#"{"p_s_mw":[0.5],"p_j_mw":[0.0],"zeta":[0.25],"q_s":[[1.0,2.0]],"q_j":[[1.0,2.0]]}"#;
        assert_eq!(serde_json::to_string(&one_slot()).unwrap(), json);
        assert_eq!(serde_json::from_str::<Design>(json).unwrap(), one_slot());
        let short = json.replace("[0.25]", "[]");
        let e = serde_json::from_str::<Design>(&short).unwrap_err();
        assert!(e.to_string().contains("zeta 0, q_s 1"), "{e}");
    }
}
