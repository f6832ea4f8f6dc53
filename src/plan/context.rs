//! What the planners plan with: the mission, its link model, and the gains each slot is
//! planned at ([`Planning`]).
//!
//! A nominal plan (no outage targets) is made for the mean channel: every gain is the link
//! model's mean gain ([`Gains::Mean`]). The `eh-aware` method takes any [`Planning`], so the
//! same planner makes the outage-constrained plans of docs/outage.md, whose gains are each
//! link's quantile at the level its target allows. Everything the planner decides from gains
//! goes through here: the slot gains, the EH-tight zeta and the audit's EH constraint.

use crate::audit::{audit_with_harvest, Audit};
use crate::design::Design;
use crate::geom::Vec2;
use crate::link::{LinkModel, Scheme, SlotDesign, SlotGains};
use crate::mission::Mission;
use std::sync::Arc;

/// A per-slot gain model the planner can plan at: the gains of a slot's positions.
pub trait GainModel: Send + Sync {
    /// The gains of slot `n` (0-based) with its UAVs at `q_s`, `q_j`.
    fn slot_gains(&self, link: &LinkModel, n: usize, q_s: Vec2, q_j: Vec2) -> SlotGains;

    /// The harvester's gain in slot `n` of a UAV at squared distance `d2` from D (the term the
    /// joint step's EH bound expands).
    fn harvest_gain(&self, link: &LinkModel, n: usize, d2: f64) -> f64;
}

/// The gains a plan is made at.
#[derive(Clone)]
pub enum Gains {
    /// The mean channel (nominal planning).
    Mean,
    /// Another model (outage-constrained planning).
    Model(Arc<dyn GainModel>),
}

/// The mission, its link model and the gains the planners plan at.
#[derive(Clone)]
pub struct Planning<'m> {
    pub mission: &'m Mission,
    pub link: LinkModel,
    pub gains: Gains,
}

impl<'m> Planning<'m> {
    /// Nominal planning of `mission`: the mean channel. The one place the planners build the
    /// mission's link model: its planning equivalent ([`LinkModel::planning_equivalent`]),
    /// whose harvester is linear and meets `Psi_H` exactly where the mission's does, so every
    /// EH constraint a planner writes (affine in the powers) is the mission's. The mission's
    /// own link model where its harvester is linear.
    pub fn nominal(mission: &'m Mission) -> Planning<'m> {
        Planning {
            mission,
            link: mission.link_model().planning_equivalent(),
            gains: Gains::Mean,
        }
    }

    /// The same mission and link model, planned at the gains of `model`.
    pub(crate) fn with_model(&self, model: Arc<dyn GainModel>) -> Planning<'m> {
        Planning {
            gains: Gains::Model(model),
            ..self.clone()
        }
    }

    /// The same mission and link model, planned at the mean channel.
    pub(crate) fn as_nominal(&self) -> Planning<'m> {
        Planning {
            gains: Gains::Mean,
            ..self.clone()
        }
    }

    /// The gains of slot `n` (0-based) with its UAVs at `q_s`, `q_j`.
    pub fn slot_gains(&self, n: usize, q_s: Vec2, q_j: Vec2) -> SlotGains {
        match &self.gains {
            Gains::Mean => self.link.slot_gains(q_s, q_j),
            Gains::Model(m) => m.slot_gains(&self.link, n, q_s, q_j),
        }
    }

    /// The discs that contend for slot `n`'s worst-case eavesdropper rate at `s`, at the
    /// planning gains ([`LinkModel::contending_discs`]).
    pub(crate) fn contending_discs(&self, scheme: Scheme, n: usize, s: &SlotDesign) -> Vec<usize> {
        let g = self.slot_gains(n, s.q_s, s.q_j);
        self.link.contending_discs(scheme, s.p_s, s.p_j, &g)
    }

    /// The harvester's gain in slot `n` of a UAV at squared distance `d2` from D.
    pub(crate) fn harvest_gain(&self, n: usize, d2: f64) -> f64 {
        match &self.gains {
            Gains::Mean => self.link.mean_gain_for_squared_distance(d2),
            Gains::Model(m) => m.harvest_gain(&self.link, n, d2),
        }
    }

    /// The harvested power of slot `n` at the planning gains (mW).
    pub fn harvested_power(&self, scheme: Scheme, n: usize, s: &SlotDesign) -> f64 {
        match &self.gains {
            Gains::Mean => self.link.harvested_power(scheme, s),
            Gains::Model(_) => {
                let g = self.slot_gains(n, s.q_s, s.q_j);
                let l = &self.link;
                l.harvested_from_gains(scheme, s.p_s, s.p_j, s.zeta, g.harvest_sd, g.harvest_jd)
            }
        }
    }

    /// Set every zeta of `design` to the largest that meets EH at the planning gains.
    pub fn set_eh_tight_psr(&self, scheme: Scheme, design: &mut Design) {
        match &self.gains {
            Gains::Mean => design.set_eh_tight_psr(&self.link, scheme),
            Gains::Model(_) => {
                for n in 0..design.slots() {
                    let s = design.slot(n);
                    let g = self.slot_gains(n, s.q_s, s.q_j);
                    let l = &self.link;
                    let c = l.received_power_from_gains(
                        scheme,
                        s.p_s,
                        s.p_j,
                        g.harvest_sd,
                        g.harvest_jd,
                    );
                    design.zeta_mut()[n] = l.eh_tight_psr_for_received(c);
                }
            }
        }
    }

    /// The smooth secrecy rate `I_M - I_E_max` of slot `n` at the planning gains (bits/s/Hz).
    pub(crate) fn smooth_secrecy(&self, scheme: Scheme, n: usize, s: &SlotDesign) -> f64 {
        match &self.gains {
            Gains::Mean => self.link.smooth_secrecy_rate(scheme, s),
            Gains::Model(_) => {
                let g = self.slot_gains(n, s.q_s, s.q_j);
                let l = &self.link;
                l.main_rate_from_gains(scheme, s.p_s, s.p_j, s.zeta, g.h_sd, g.h_jd)
                    - l.worst_eve_rate_from_gains(scheme, s.p_s, s.p_j, &g)
            }
        }
    }

    /// The ASR `(1/N) sum [I_M - I_E_max]_+` of `design` at the planning gains: the true ASR
    /// for nominal planning (bits/s/Hz).
    pub fn asr(&self, scheme: Scheme, design: &Design) -> f64 {
        match &self.gains {
            Gains::Mean => design.asr(&self.link, scheme),
            Gains::Model(_) => crate::link::average(
                (0..design.slots())
                    .map(|n| self.smooth_secrecy(scheme, n, &design.slot(n)).max(0.0)),
            ),
        }
    }

    /// The smooth objective `(1/N) sum (I_M - I_E_max)` of `design` at the planning gains.
    pub fn smooth_objective(&self, scheme: Scheme, design: &Design) -> f64 {
        match &self.gains {
            Gains::Mean => design.smooth_objective(&self.link, scheme),
            Gains::Model(_) => crate::link::average(
                (0..design.slots()).map(|n| self.smooth_secrecy(scheme, n, &design.slot(n))),
            ),
        }
    }

    /// C1-C15 of `design`, with C15 (EH) at the planning gains.
    pub fn audit(&self, scheme: Scheme, design: &Design) -> Audit {
        audit_with_harvest(self.mission, &self.link, scheme, design, |n, s| {
            self.harvested_power(scheme, n, s)
        })
    }
}
