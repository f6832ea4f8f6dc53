//! `uavsim check`: the derived quantities of a mission, its feasibility margins and the
//! baseline's ASR and audit per scheme, as a serializable report and a text table.

use crate::audit::{audit, Audit};
use crate::link::Scheme;
use crate::mission::Mission;
use crate::plan::baseline;
use crate::plan::Planning;
use serde::Serialize;
use std::fmt::Write as _;

#[derive(Debug, Clone, Serialize)]
pub struct Derived {
    pub(crate) slot_s: f64,
    /// Largest move per slot d_tilde.
    pub step: f64,
    pub beta_bar: f64,
    pub noise_mw: f64,
    pub eh_threshold_mw: f64,
    pub(crate) source_budget_mw: f64,
    pub(crate) jammer_budget_mw: f64,
}

/// Margins of the necessary conditions checked at load time (positive: holds by that much).
#[derive(Debug, Clone, Serialize)]
pub struct Margins {
    /// Corrected zone-edge EH bound with both UAVs at peak power (FUJ, GJT).
    pub eh_zone_radius_bound: f64,
    /// The same with the source alone (WoJ).
    pub(crate) eh_zone_radius_bound_woj: f64,
    pub zone_radius: f64,
    /// `bound - zone_radius`, with jammer and for WoJ.
    pub(crate) eh_zone_margin: f64,
    pub(crate) eh_zone_margin_woj: f64,
    /// Flying reach `N d_tilde` minus the start-to-landing distance, per UAV.
    pub(crate) source_reach_margin: f64,
    pub(crate) jammer_reach_margin: f64,
    /// Distance between the launch sites minus the safety distance.
    pub(crate) start_separation_margin: f64,
    /// Harvested power at the launch sites at peak power and zeta = 0, minus Psi_H (mW).
    pub(crate) slot1_eh_margin_mw: f64,
    pub(crate) slot1_eh_margin_woj_mw: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct BaselineRow {
    pub scheme: Scheme,
    pub asr_bps_hz: f64,
    pub smooth_objective_bps_hz: f64,
    pub audit: Audit,
}

#[derive(Debug, Clone, Serialize)]
pub struct CheckReport {
    pub mission: Mission,
    pub derived: Derived,
    pub margins: Margins,
    pub baseline: Vec<BaselineRow>,
}

pub fn check_report(m: &Mission) -> CheckReport {
    let link = m.link_model();
    let n = m.time.slots as f64;
    let both = m.source.peak_power_mw + m.jammer.peak_power_mw;
    let bound = |p| link.eh_zone_radius_bound(p).unwrap_or(f64::NEG_INFINITY);
    let reach = n * m.step();
    // Slot 1 (the launch sites) with zeta = 0 and the source at peak: the jammer's power
    // `p_j` counts as in every scheme with a jammer (0 for WoJ).
    let slot1 = |p_j: f64| {
        link.harvested_from_gains(
            Scheme::Fuj,
            m.source.peak_power_mw,
            p_j,
            0.0,
            link.gain_to_destination(m.source.start),
            link.gain_to_destination(m.jammer.start),
        ) - link.eh_threshold_mw
    };
    let margins = Margins {
        eh_zone_radius_bound: bound(both),
        eh_zone_radius_bound_woj: bound(m.source.peak_power_mw),
        zone_radius: m.geometry.zone_radius,
        eh_zone_margin: bound(both) - m.geometry.zone_radius,
        eh_zone_margin_woj: bound(m.source.peak_power_mw) - m.geometry.zone_radius,
        source_reach_margin: reach - (m.source.end - m.source.start).norm(),
        jammer_reach_margin: reach - (m.jammer.end - m.jammer.start).norm(),
        start_separation_margin: (m.source.start - m.jammer.start).norm()
            - m.geometry.safety_distance,
        slot1_eh_margin_mw: slot1(m.jammer.peak_power_mw),
        slot1_eh_margin_woj_mw: slot1(0.0),
    };
    let baseline = Scheme::all()
        .iter()
        .map(|&scheme| {
            let design = baseline(&Planning::nominal(m), scheme);
            BaselineRow {
                scheme,
                asr_bps_hz: design.asr(&link, scheme),
                smooth_objective_bps_hz: design.smooth_objective(&link, scheme),
                audit: audit(m, scheme, &design),
            }
        })
        .collect();
    CheckReport {
        mission: m.clone(),
        derived: Derived {
            slot_s: m.slot_s(),
            step: m.step(),
            beta_bar: m.beta_bar(),
            noise_mw: m.noise_mw(),
            eh_threshold_mw: m.eh_threshold_mw(),
            source_budget_mw: n * m.source.average_power_mw,
            jammer_budget_mw: n * m.jammer.average_power_mw,
        },
        margins,
        baseline,
    }
}

impl CheckReport {
    /// The human-readable form printed by `uavsim check`.
    pub fn to_text(&self) -> String {
        let d = &self.derived;
        let g = &self.margins;
        let mut s = String::new();
        let _ = writeln!(s, "mission {:?}: valid", self.mission.name);
        let _ = writeln!(
            s,
            "  slots {} of {:.4} s, step d_tilde {:.4}, beta_bar {:.4e}, N0 {:.4e} mW, Psi_H {:.4e} mW",
            self.mission.time.slots, d.slot_s, d.step, d.beta_bar, d.noise_mw, d.eh_threshold_mw
        );
        let (m, t) = (&self.mission, self.mission.time.duration_s);
        let _ = writeln!(
            s,
            "  power budgets (C1-C2): the slots' powers may sum to {:.3} mW for the source and {:.3} mW for the jammer (averages {:.3} and {:.3} mW; energies {:.4} and {:.4} mJ over T = {t} s)",
            d.source_budget_mw,
            d.jammer_budget_mw,
            m.source.average_power_mw,
            m.jammer.average_power_mw,
            m.source.average_power_mw * t,
            m.jammer.average_power_mw * t,
        );
        let _ = writeln!(
            s,
            "  EH zone-edge bound {:.4} (WoJ {:.4}) vs zone radius {:.4}: margin {:.4} (WoJ {:.4})",
            g.eh_zone_radius_bound,
            g.eh_zone_radius_bound_woj,
            g.zone_radius,
            g.eh_zone_margin,
            g.eh_zone_margin_woj
        );
        let _ = writeln!(
            s,
            "  reach margin: source {:.4}, jammer {:.4}; start separation margin {:.4}; slot-1 EH margin {:.4e} mW (WoJ {:.4e})",
            g.source_reach_margin, g.jammer_reach_margin, g.start_separation_margin, g.slot1_eh_margin_mw, g.slot1_eh_margin_woj_mw
        );
        let _ = writeln!(s, "baseline (average powers, EH-tight zeta):");
        let _ = writeln!(
            s,
            "  scheme   ASR bits/s/Hz   smooth obj   max violation  worst"
        );
        for row in &self.baseline {
            let worst = row
                .audit
                .worst()
                .filter(|c| c.violation > 1e-9)
                .map(|c| format!("{} ({}){}", c.id, c.description, c.where_broken()))
                .unwrap_or_else(|| "-".into());
            let _ = writeln!(
                s,
                "  {:<6} {:>15.4} {:>12.4} {:>15.3e}  {}",
                row.scheme.name(),
                row.asr_bps_hz,
                row.smooth_objective_bps_hz,
                row.audit.max_violation,
                worst
            );
        }
        s
    }
}
