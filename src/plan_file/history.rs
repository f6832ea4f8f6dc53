//! A planner's history: one [`HistoryEntry`] per step (a block of Algorithm 1, a power step,
//! a joint trust-region step, a mode-search trial), and how the run ended ([`PlanStatus`]).
//!
//! [`Block`] and [`StepStatus`] are typed; they serialise to the names plan files have always
//! used (`"p_s"`, `"joint"`, `"closed-form"`, Clarabel's `"Solved"`, ...), so old plan files
//! stay readable (docs/plan-format.md).

use clarabel::solver::SolverStatus;
use serde::{Deserialize, Serialize};

/// Which step produced a history entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Block {
    /// A start (the initial point, or the point a search starts from).
    #[serde(rename = "init")]
    Init,
    /// Algorithm 1's source power block (P2).
    #[serde(rename = "p_s")]
    SourcePower,
    /// Algorithm 1's jammer power block (P3 through P4).
    #[serde(rename = "p_j")]
    JammerPower,
    /// Algorithm 1's power-splitting block (P6).
    #[serde(rename = "zeta")]
    Psr,
    /// Algorithm 1's source trajectory block (P9/P11).
    #[serde(rename = "q_s")]
    SourceTrajectory,
    /// Algorithm 1's jammer trajectory block (P14).
    #[serde(rename = "q_j")]
    JammerTrajectory,
    /// eh-aware's power step (per-slot grid, dualised budgets).
    #[serde(rename = "p_eh")]
    PowerStep,
    /// eh-aware's joint trust-region step.
    #[serde(rename = "joint")]
    Joint,
    /// A mode-search trial of eh-aware.
    #[serde(rename = "mode")]
    Mode,
}

/// A Clarabel status, named as Clarabel names it (`"Solved"`, `"AlmostSolved"`, ...).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ConicStatus {
    Unsolved,
    Solved,
    PrimalInfeasible,
    DualInfeasible,
    AlmostSolved,
    AlmostPrimalInfeasible,
    AlmostDualInfeasible,
    MaxIterations,
    MaxTime,
    NumericalError,
    InsufficientProgress,
    CallbackTerminated,
}

impl From<SolverStatus> for ConicStatus {
    fn from(s: SolverStatus) -> ConicStatus {
        match s {
            SolverStatus::Unsolved => ConicStatus::Unsolved,
            SolverStatus::Solved => ConicStatus::Solved,
            SolverStatus::PrimalInfeasible => ConicStatus::PrimalInfeasible,
            SolverStatus::DualInfeasible => ConicStatus::DualInfeasible,
            SolverStatus::AlmostSolved => ConicStatus::AlmostSolved,
            SolverStatus::AlmostPrimalInfeasible => ConicStatus::AlmostPrimalInfeasible,
            SolverStatus::AlmostDualInfeasible => ConicStatus::AlmostDualInfeasible,
            SolverStatus::MaxIterations => ConicStatus::MaxIterations,
            SolverStatus::MaxTime => ConicStatus::MaxTime,
            SolverStatus::NumericalError => ConicStatus::NumericalError,
            SolverStatus::InsufficientProgress => ConicStatus::InsufficientProgress,
            SolverStatus::CallbackTerminated => ConicStatus::CallbackTerminated,
        }
    }
}

impl ConicStatus {
    /// Whether the solve gave a usable point: `Solved`, or `AlmostSolved` (reduced accuracy).
    pub fn is_usable(self) -> bool {
        matches!(self, ConicStatus::Solved | ConicStatus::AlmostSolved)
    }
}

/// What solved a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum StepStatus {
    /// A closed form (P_S, P_J, zeta) or no solve at all (a start).
    #[serde(rename = "closed-form")]
    ClosedForm,
    /// eh-aware's power step: a grid with dual budgets.
    #[serde(rename = "grid+dual")]
    GridDual,
    /// A trajectory block whose every slot is pinned: its feasible set is the current route,
    /// so no solver runs.
    #[serde(rename = "pinned")]
    Pinned,
    /// A mode-search trial, solved by the joint trust-region loop.
    #[serde(rename = "joint")]
    JointLoop,
    /// The banded interior-point method solved the joint program (`solve::banded`).
    #[serde(rename = "banded")]
    Banded,
    /// The banded method ended at reduced accuracy (`solve::banded`): its best point is the
    /// candidate, which the audit judges as every other.
    #[serde(rename = "banded-almost-solved")]
    BandedAlmostSolved,
    /// A Clarabel solve and its status.
    #[serde(untagged)]
    Conic(ConicStatus),
}

impl From<SolverStatus> for StepStatus {
    fn from(s: SolverStatus) -> StepStatus {
        StepStatus::Conic(s.into())
    }
}

/// One step of a planner's history: a block (or a whole iteration) and what it did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HistoryEntry {
    /// 1-based iteration (0 for the initial point).
    pub iteration: usize,
    /// Which step ran: "init", "p_s", "p_j", "zeta", "q_s", "q_j" (paper); "init", "p_eh",
    /// "joint" (eh-aware, one "init" per start), then "init" and "mode" (the mode search from
    /// the best end point).
    pub block: Block,
    /// True ASR after the step (of the kept iterate), bits/s/Hz.
    pub asr_bps_hz: f64,
    /// The smooth objective after the step (of the kept iterate), bits/s/Hz.
    pub objective_bps_hz: f64,
    /// "closed-form", "grid+dual", "pinned", "joint" (a mode trial) or the Clarabel status
    /// ("Solved", "AlmostSolved", "MaxIterations", ...).
    pub solver_status: StepStatus,
    pub seconds: f64,
    /// Whether the step's result was kept (a result that does not improve the objective or
    /// breaks the audit is rejected and the previous iterate kept).
    pub accepted: bool,
    /// Why a result was rejected, or other remarks; empty when there is nothing to say.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub note: String,
}

/// How a planner ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlanStatus {
    /// The stopping rule was met (increase below the tolerance).
    Converged,
    /// `max_iterations` reached first.
    MaxIterations,
    /// No optimisation was asked for (`baseline`).
    NotOptimised,
    /// A solver failed; the plan holds the last good iterate and `history` says where.
    SolverFailure,
}

impl PlanStatus {
    /// The status of a plan made of several runs (starts): a solver failure anywhere wins,
    /// then a run that hit its cap, else converged.
    pub fn combine(self, other: PlanStatus) -> PlanStatus {
        use PlanStatus::*;
        match (self, other) {
            (SolverFailure, _) | (_, SolverFailure) => SolverFailure,
            (MaxIterations, _) | (_, MaxIterations) => MaxIterations,
            _ => Converged,
        }
    }
}

/// The name a plan file stores for a serde unit-like value.
fn stored_name(v: &impl Serialize) -> String {
    match serde_json::to_value(v) {
        Ok(serde_json::Value::String(s)) => s,
        other => format!("{other:?}"),
    }
}

impl std::fmt::Display for Block {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(&stored_name(self))
    }
}

impl std::fmt::Display for StepStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(&stored_name(self))
    }
}

impl std::fmt::Display for PlanStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(&stored_name(self))
    }
}
