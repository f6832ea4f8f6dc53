//! The constraint audit: the violation of each of C1-C15 (docs/model.md section 5) for any design,
//! in natural units (mW for powers, length units for positions, 1 for zeta), with the slot
//! where it is worst. A feasible design has `max_violation == 0` (up to solver tolerance).
//!
//! In WoJ the jammer is absent: C3 and C4 require `P_J = 0`, and C8-C11 and C13 do not apply.

use crate::design::Design;
use crate::geom::Vec2;
use crate::link::{LinkModel, Scheme, SlotDesign};
use crate::mission::Mission;
use serde::{Deserialize, Serialize};

/// The violation of one constraint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConstraintCheck {
    /// "C1" ... "C15".
    pub id: String,
    pub(crate) description: String,
    /// How far the constraint is broken (0 when it holds), in natural units.
    pub violation: f64,
    /// 0-based slot where the violation is largest (none for whole-mission constraints).
    pub worst_slot: Option<usize>,
}

impl ConstraintCheck {
    /// Where the constraint is broken, in words: ` at slot 66` (1-based, as the paper counts
    /// slots), or ` over the whole mission` for the budgets.
    pub(crate) fn where_broken(&self) -> String {
        match self.worst_slot {
            Some(n) => format!(" at slot {}", n + 1),
            None => " over the whole mission".into(),
        }
    }

    /// The constraint, what it says and how far it is broken where:
    /// `C11 (safety distance ...) broken by 1.2e-3 at slot 66`.
    pub(crate) fn describe(&self) -> String {
        format!(
            "{} ({}) broken by {:.3e}{}",
            self.id,
            self.description,
            self.violation,
            self.where_broken()
        )
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Audit {
    pub constraints: Vec<ConstraintCheck>,
    pub max_violation: f64,
}

impl Audit {
    /// The check of constraint `id` ("C1" ... "C15").
    pub fn get(&self, id: &str) -> Option<&ConstraintCheck> {
        self.constraints.iter().find(|c| c.id == id)
    }

    /// The constraint with the largest violation.
    pub fn worst(&self) -> Option<&ConstraintCheck> {
        self.constraints
            .iter()
            .max_by(|a, b| a.violation.total_cmp(&b.violation))
    }

    pub fn passes(&self, tolerance: f64) -> bool {
        self.max_violation <= tolerance
    }
}

/// Largest value of `f(n)` over slots with its slot, clamped at 0.
fn worst_over(n: usize, f: impl Fn(usize) -> f64) -> (f64, Option<usize>) {
    let mut best = (0.0, None);
    for i in 0..n {
        let v = f(i);
        // NaN counts as an infinite violation.
        let v = if v.is_nan() { f64::INFINITY } else { v };
        if v > best.0 {
            best = (v, Some(i));
        }
    }
    best
}

/// Audit `design` against C1-C15 of `mission` for `scheme`.
pub fn audit(mission: &Mission, scheme: Scheme, design: &Design) -> Audit {
    audit_with_link(mission, &mission.link_model(), scheme, design)
}

/// [`audit`] with the mission's link model `link` already built.
pub(crate) fn audit_with_link(
    mission: &Mission,
    link: &LinkModel,
    scheme: Scheme,
    design: &Design,
) -> Audit {
    audit_with_harvest(mission, link, scheme, design, |_, s| {
        link.harvested_power(scheme, s)
    })
}

/// [`audit`] with C15 checking the harvested power `harvested(n, slot)` (mW) of slot `n`: the planners' own
/// planning gains (`plan::context`).
pub(crate) fn audit_with_harvest(
    mission: &Mission,
    link: &LinkModel,
    scheme: Scheme,
    design: &Design,
    harvested: impl Fn(usize, &SlotDesign) -> f64,
) -> Audit {
    let n = design.slots();
    let d = mission.step();
    let mut out = Vec::with_capacity(15);
    let mut push = |id: &str, description: &str, (violation, worst_slot): (f64, Option<usize>)| {
        out.push(ConstraintCheck {
            id: id.to_string(),
            description: description.to_string(),
            violation,
            worst_slot,
        })
    };
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let budget = |v: &[f64], avg: f64| {
        let excess = mean(v) - avg;
        (
            if excess.is_nan() {
                f64::INFINITY
            } else {
                excess.max(0.0)
            },
            None,
        )
    };
    fn peak(v: &[f64], hi: f64) -> impl Fn(usize) -> f64 + '_ {
        move |i| (-v[i]).max(v[i] - hi)
    }
    let motion = |q: &[Vec2], start: Vec2, end: Vec2| {
        let c_start = ((q[0] - start).norm(), Some(0));
        let c_step = worst_over(n.saturating_sub(1), |i| (q[i + 1] - q[i]).norm() - d);
        let c_land = (((end - q[n - 1]).norm() - d).max(0.0), Some(n - 1));
        (c_start, c_step, c_land)
    };
    let zone = |q: &[Vec2]| {
        let w = mission.geometry.destination;
        let r = mission.geometry.zone_radius;
        worst_over(n, |i| (q[i] - w).norm() - r)
    };

    // (average, peak) of one UAV's powers.
    let powers = |p: &[f64], uav: &crate::mission::Uav| {
        let average = budget(p, uav.average_power_mw);
        (average, worst_over(n, peak(p, uav.peak_power_mw)))
    };
    let (c1, c2) = powers(design.p_s_mw(), &mission.source);
    push("C1", "source average power <= P_bar_S (mW)", c1);
    push("C2", "0 <= P_S[n] <= P_hat_S (mW)", c2);
    if scheme.has_jammer() {
        let (c3, c4) = powers(design.p_j_mw(), &mission.jammer);
        push("C3", "jammer average power <= P_bar_J (mW)", c3);
        push("C4", "0 <= P_J[n] <= P_hat_J (mW)", c4);
    } else {
        push("C3", "WoJ: no jammer power (mW)", (0.0, None));
        push(
            "C4",
            "WoJ: P_J[n] = 0 (mW)",
            worst_over(n, |i| design.p_j_mw()[i].abs()),
        );
    }
    let (c5, c6, c7) = motion(design.q_s(), mission.source.start, mission.source.end);
    push("C5", "q_S[1] = source start", c5);
    push("C6", "||q_S[n+1] - q_S[n]|| <= d_tilde", c6);
    push("C7", "||q_S,end - q_S[N]|| <= d_tilde", c7);
    if scheme.has_jammer() {
        let (c8, c9, c10) = motion(design.q_j(), mission.jammer.start, mission.jammer.end);
        push("C8", "q_J[1] = jammer start", c8);
        push("C9", "||q_J[n+1] - q_J[n]|| <= d_tilde", c9);
        push("C10", "||q_J,end - q_J[N]|| <= d_tilde", c10);
        let safety = mission.geometry.safety_distance;
        push(
            "C11",
            "||q_S[n] - q_J[n]|| >= D_tilde",
            worst_over(n, |i| safety - (design.q_s()[i] - design.q_j()[i]).norm()),
        );
    } else {
        for (id, what) in [
            ("C8", "jammer start"),
            ("C9", "jammer speed"),
            ("C10", "jammer landing"),
            ("C11", "safety distance"),
        ] {
            push(
                id,
                &format!("WoJ: no jammer ({what} does not apply)"),
                (0.0, None),
            );
        }
    }
    push("C12", "||q_S[n] - w_D|| <= R_tilde", zone(design.q_s()));
    if scheme.has_jammer() {
        push("C13", "||q_J[n] - w_D|| <= R_tilde", zone(design.q_j()));
    } else {
        push("C13", "WoJ: no jammer (zone does not apply)", (0.0, None));
    }
    push(
        "C14",
        "0 <= zeta[n] < 1",
        worst_over(n, |i| (-design.zeta()[i]).max(design.zeta()[i] - 1.0)),
    );
    push(
        "C15",
        "E_H[n] >= Psi_H (mW)",
        worst_over(n, |i| link.eh_threshold_mw - harvested(i, &design.slot(i))),
    );
    let max_violation = out.iter().map(|c| c.violation).fold(0.0, f64::max);
    Audit {
        constraints: out,
        max_violation,
    }
}
