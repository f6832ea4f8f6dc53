//! The planning methods a mission or `--method` can ask for.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// No optimisation: the baseline scheme of MODEL.md section 6.
    Baseline,
    /// The paper's Algorithm 1: BCD over P_S, P_J, zeta, q_S, q_J with one SCA surrogate per
    /// block per iteration.
    Paper,
    /// Block ascent on the true ASR with zeta eliminated (EH-tight): joint power grid with
    /// dualised budgets, Algorithm 1's trajectory blocks expanded with EH slack, several
    /// starts (`eh_aware`).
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
