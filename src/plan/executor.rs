//! The planner's step executor: the one place where a proposed design is audited, accepted
//! or rejected, and recorded in the history (in the manner of argmin's executor and
//! observers).
//!
//! A method (a block of Algorithm 1, eh-aware's power step, a joint trust-region step, a
//! mode-search trial) only *proposes* a candidate design. [`Iterate::judge`] then
//! 1. rejects a missing candidate ([`Verdict::NoCandidate`]);
//! 2. audits it against C1-C15 ([`crate::audit`], EH at the planning gains) and rejects it when it breaks a constraint
//!    by more than the tolerance ([`Verdict::BreaksAudit`]);
//! 3. evaluates the method's objective on it and accepts it by the method's [`AcceptRule`]
//!    ([`Verdict::NotBetter`] otherwise);
//! 4. on acceptance replaces the current iterate and its value.
//!
//! [`Iterate::entry`] makes the history entry of a step: the true ASR and the smooth
//! objective of the *kept* iterate, so a history's ASR never decreases under an accepting
//! rule. [`TrustRegion`] is the radius bookkeeping of the trust-region loops.

use super::context::Planning;
use crate::audit::Audit;
use crate::design::Design;
use crate::link::{LinkModel, Scheme};
use crate::plan_file::history::{Block, HistoryEntry, StepStatus};
use std::time::Instant;

/// When a candidate that passes the audit replaces the current iterate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AcceptRule {
    /// Its objective is higher by more than `min_gain` (an ascent step).
    Improves { min_gain: f64 },
    /// Its objective is lower by at most `rounding` (a block that may recompute the current
    /// point in closed form).
    NotWorse { rounding: f64 },
}

impl AcceptRule {
    /// [`AcceptRule::Improves`] with this least gain.
    pub const fn improves(min_gain: f64) -> AcceptRule {
        AcceptRule::Improves { min_gain }
    }

    fn accepts(self, candidate: f64, current: f64) -> bool {
        match self {
            AcceptRule::Improves { min_gain } => candidate > current + min_gain,
            AcceptRule::NotWorse { rounding } => candidate >= current - rounding,
        }
    }
}

/// What [`Iterate::judge`] decided.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    Accepted,
    /// The method produced no candidate.
    NoCandidate,
    /// The candidate breaks C1-C15 by more than the tolerance; its audit.
    BreaksAudit(Audit),
    /// The candidate passes the audit but its objective does not satisfy the rule.
    NotBetter,
}

impl Verdict {
    pub fn accepted(&self) -> bool {
        *self == Verdict::Accepted
    }
}

/// The outcome of judging one candidate.
#[derive(Debug, Clone, PartialEq)]
pub struct Judgement {
    pub verdict: Verdict,
    /// The candidate's objective value (NaN without a candidate).
    pub value: f64,
    /// The current value before the step.
    pub previous: f64,
}

/// The current iterate of a planner loop: the design, its objective value, and what judging
/// needs (the planning model, scheme, tolerance, rule).
pub struct Iterate<'m> {
    pub planning: &'m Planning<'m>,
    pub scheme: Scheme,
    pub link: LinkModel,
    pub audit_tolerance: f64,
    pub rule: AcceptRule,
    pub design: Design,
    /// The objective the loop maximises, at `design`.
    pub value: f64,
}

impl<'m> Iterate<'m> {
    /// The iterate `design` of a loop that maximises `objective`.
    pub fn new(
        planning: &'m Planning<'m>,
        scheme: Scheme,
        design: Design,
        audit_tolerance: f64,
        rule: AcceptRule,
        objective: impl Fn(&LinkModel, &Design) -> f64,
    ) -> Iterate<'m> {
        let link = planning.link;
        let value = objective(&link, &design);
        Iterate {
            planning,
            scheme,
            link,
            audit_tolerance,
            rule,
            design,
            value,
        }
    }

    /// Judge `candidate` (see the module docs); on acceptance it becomes the iterate.
    pub fn judge(
        &mut self,
        candidate: Option<Design>,
        objective: impl Fn(&LinkModel, &Design) -> f64,
    ) -> Judgement {
        let previous = self.value;
        let Some(candidate) = candidate else {
            return Judgement {
                verdict: Verdict::NoCandidate,
                value: f64::NAN,
                previous,
            };
        };
        let a = self.planning.audit(self.scheme, &candidate);
        let value = objective(&self.link, &candidate);
        let verdict = if !a.passes(self.audit_tolerance) {
            Verdict::BreaksAudit(a)
        } else if self.rule.accepts(value, previous) {
            self.design = candidate;
            self.value = value;
            Verdict::Accepted
        } else {
            Verdict::NotBetter
        };
        Judgement {
            verdict,
            value,
            previous,
        }
    }

    /// The ASR of the iterate at the planning gains (the true ASR for nominal planning).
    pub fn asr(&self) -> f64 {
        self.planning.asr(self.scheme, &self.design)
    }

    /// The history entry of a step that started at `started`: the kept iterate's true ASR and
    /// smooth objective.
    pub fn entry(
        &self,
        iteration: usize,
        block: Block,
        status: StepStatus,
        started: Instant,
        accepted: bool,
        note: String,
    ) -> HistoryEntry {
        HistoryEntry {
            iteration,
            block,
            asr_bps_hz: self.asr(),
            objective_bps_hz: self.planning.smooth_objective(self.scheme, &self.design),
            solver_status: status,
            seconds: started.elapsed().as_secs_f64(),
            accepted,
            note,
        }
    }
}

/// The radius of a trust-region loop (scaled units) and its classical update: grow after a
/// step that gained at least [`TrustRegion::GOOD_RATIO`] of the model's prediction, shrink after
/// one that gained less than [`TrustRegion::POOR_RATIO`], cut after a rejected or failed one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrustRegion {
    pub rho: f64,
    pub rho_max: f64,
}

impl TrustRegion {
    /// A step that gained at least this share of the predicted gain grows the radius.
    pub const GOOD_RATIO: f64 = 0.75;
    /// A step that gained less than this share of the predicted gain shrinks it.
    pub const POOR_RATIO: f64 = 0.25;
    /// The radius grows by this factor (up to `rho_max`).
    pub const GROW: f64 = 2.0;
    /// A poor accepted step shrinks it by this factor.
    pub const SHRINK: f64 = 0.5;
    /// A rejected or failed step cuts it by this factor.
    pub const CUT: f64 = 0.25;

    pub fn new(rho: f64, rho_max: f64) -> TrustRegion {
        TrustRegion { rho, rho_max }
    }

    /// After an accepted step that gained `gain` where the model predicted `predicted`.
    pub fn accepted(&mut self, gain: f64, predicted: f64) {
        if gain >= Self::GOOD_RATIO * predicted {
            self.rho = (Self::GROW * self.rho).min(self.rho_max);
        } else if gain < Self::POOR_RATIO * predicted {
            self.rho *= Self::SHRINK;
        }
    }

    /// After a rejected step or a failed solve.
    pub fn rejected(&mut self) {
        self.rho *= Self::CUT;
    }
}
