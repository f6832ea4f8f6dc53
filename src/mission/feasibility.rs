//! Step 3 of loading a mission: reject missions that cannot be feasible whatever the planner
//! does, with the key and the margin by which they fail (docs/model.md sections 2 and 5).
//!
//! Checked, in this order: start and landing sites inside the zone (C12-C13), landing reachable
//! at max speed in the mission time (C5-C10), the eavesdropper's disc smaller than the zone, the UAVs apart by the safety distance at the
//! start and able to be at the landing (C11), and the corrected zone-edge EH bound with both UAVs
//! at peak power (C15, docs/model.md section 2; with the launch sites inside the zone it also covers
//! slot 1, which is fixed there). WoJ's own bound (source power only) is reported by `uavsim check` and enforced when
//! WoJ is planned.

use super::Mission;
use crate::error::InputError;

pub(crate) fn check(m: &Mission, origin: &str) -> Result<(), InputError> {
    let err = |key: &str, value: String, rule: String| InputError::new(origin, key, value, rule);
    let fmt_pt = |p: &super::Vec2| format!("[{}, {}]", p.x, p.y);
    let w_d = m.geometry.destination;
    let zone = m.geometry.zone_radius;
    let reach = m.time.slots as f64 * m.step();

    for (name, uav) in [("source", &m.source), ("jammer", &m.jammer)] {
        for (what, p) in [("start", uav.start), ("end", uav.end)] {
            let r = (p - w_d).norm();
            if r > zone + 1e-12 {
                return Err(err(
                    &format!("{name}.{what}"),
                    fmt_pt(&p),
                    format!(
                        "lies {r:.4} from the destination, outside the flying zone (geometry.zone_radius = {zone}) by {:.4}",
                        r - zone
                    ),
                ));
            }
        }
        let dist = (uav.end - uav.start).norm();
        if dist > reach + 1e-12 {
            return Err(err(
                &format!("{name}.end"),
                fmt_pt(&uav.end),
                format!(
                    "is {dist:.4} from the start, but at geometry.max_speed = {} for time.duration_s = {} the UAV covers at most {reach:.4} ({} moves of {:.4}); short by {:.4}",
                    m.geometry.max_speed,
                    m.time.duration_s,
                    m.time.slots,
                    m.step(),
                    dist - reach
                ),
            ));
        }
    }

    // The uncertainty disc is a region the planner guards against: a disc wider than the
    // whole flying zone says the eavesdropper's position is not known at all.
    for (k, disc) in m.eve_discs().iter().enumerate() {
        if disc.radius >= zone {
            return Err(err(
                &m.eve_radius_key(k),
                disc.radius.to_string(),
                format!(
                    "the eavesdropper's uncertainty disc must be smaller than the flying zone (geometry.zone_radius = {zone}): a disc this wide says nothing of where the eavesdropper is"
                ),
            ));
        }
    }

    let safety = m.geometry.safety_distance;
    let start_gap = (m.source.start - m.jammer.start).norm();
    if start_gap < safety {
        return Err(err(
            "jammer.start",
            fmt_pt(&m.jammer.start),
            format!(
                "is {start_gap:.4} from source.start, closer than geometry.safety_distance = {safety} by {:.4}",
                safety - start_gap
            ),
        ));
    }
    let end_gap = (m.source.end - m.jammer.end).norm() + 2.0 * m.step();
    if end_gap < safety {
        return Err(err(
            "jammer.end",
            fmt_pt(&m.jammer.end),
            format!(
                "the last positions lie within one step of the landing sites, so at most {end_gap:.4} apart, closer than geometry.safety_distance = {safety}"
            ),
        ));
    }

    let link = m.link_model();
    let peak_total = m.source.peak_power_mw + m.jammer.peak_power_mw;
    match link.eh_zone_radius_bound(peak_total) {
        None => {
            return Err(err(
                "link.eh_threshold_dbm",
                m.link.eh_threshold_dbm.to_string(),
                format!(
                    "energy harvesting is unreachable even right above the destination with both UAVs at peak power ({peak_total} mW in all)"
                ),
            ))
        }
        Some(r_max) if zone > r_max => {
            return Err(err(
                "geometry.zone_radius",
                zone.to_string(),
                format!(
                    "energy harvesting is unreachable at the zone edge: with both UAVs at peak power ({peak_total} mW) and zeta = 0 it needs zone_radius <= {r_max:.4} (docs/model.md section 2)"
                ),
            ))
        }
        Some(_) => {}
    }

    Ok(())
}
