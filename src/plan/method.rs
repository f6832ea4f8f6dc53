//! The planning methods a mission or `--method` can ask for.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// No optimisation: the baseline scheme of docs/model.md section 6.
    Baseline,
    /// The paper's Algorithm 1: BCD over P_S, P_J, zeta, q_S, q_J with one SCA surrogate per
    /// block per iteration.
    Paper,
    /// Ascent on the true ASR with zeta eliminated (EH-tight): a power step (per-slot grid,
    /// dualised budgets), a joint trust-region step over all powers and both routes
    /// (Clarabel), several starts, then a search over the boundaries between transmitting and
    /// energy-only slots (`eh_aware`, `joint`, `mode_search`).
    EhAware,
}

impl Method {
    /// The method used when a mission does not name one.
    pub const DEFAULT: Method = Method::EhAware;
    pub const ALL: [Method; 3] = [Method::Baseline, Method::Paper, Method::EhAware];

    pub fn name(self) -> &'static str {
        match self {
            Method::Baseline => "baseline",
            Method::Paper => "paper",
            Method::EhAware => "eh-aware",
        }
    }

    pub fn parse(s: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == s)
    }

    pub fn names() -> Vec<&'static str> {
        Method::ALL.iter().map(|m| m.name()).collect()
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
