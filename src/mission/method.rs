//! The planning methods a mission (`planner.method`) or `--method` can ask for.

use crate::named::display_by_name;
use clap::ValueEnum;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, ValueEnum)]
#[serde(rename_all = "kebab-case")]
#[value(rename_all = "kebab-case")]
pub enum Method {
    /// No optimisation: the baseline of docs/model.md, section 6.
    Baseline,
    /// The paper's Algorithm 1: BCD over P_S, P_J, zeta, q_S, q_J with one SCA surrogate per
    /// block per iteration.
    Paper,
    /// Ascent on the true ASR with zeta eliminated (EH-tight): a power step (per-slot grid,
    /// dualised budgets), a joint trust-region step over all powers and both routes (a banded
    /// interior-point method), several starts, then a search over the boundaries between
    /// transmitting and energy-only slots (`plan::eh_aware`).
    EhAware,
}

display_by_name!(Method);

impl Method {
    /// The method used when a mission does not name one.
    pub const DEFAULT: Method = Method::EhAware;
}
