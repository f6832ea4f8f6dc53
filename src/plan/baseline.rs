//! The baseline scheme (docs/model.md section 6), the planner's initial point: the source flies at
//! full step toward D and the jammer toward w_E_hat, each hovers there and leaves just in time
//! for its N-th move to land exactly on its landing site; when time is too short to reach the
//! hover point, the UAV turns midway, at the point from which the rest of the time takes it
//! straight to the landing site. Powers are the averages (WoJ: P_J = 0) and zeta makes EH tight.

use super::context::Planning;
use crate::design::Design;
use crate::geom::Vec2;
use crate::link::Scheme;

/// Positions q[1..N] of a UAV from `start` that aims at `hover`, with the N-th move landing on
/// `end`, moving at most `step` per slot.
pub fn baseline_route(start: Vec2, hover: Vec2, end: Vec2, slots: usize, step: f64) -> Vec<Vec2> {
    let total = slots as f64 * step;
    let a = (hover - start).norm();
    let b = (end - hover).norm();
    // The corner of the polyline start -> corner -> end, and the hover time at it.
    let corner = if a + b <= total {
        hover
    } else {
        // Turn at distance s along start -> hover with s + |end - p(s)| = total. The left side
        // is non-decreasing in s, equal to |end - start| <= total at s = 0 and to a + b > total
        // at s = a, so bisection finds it.
        let u = (hover - start) / a;
        let (mut lo, mut hi) = (0.0, a);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid + (end - (start + u * mid)).norm() > total {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        start + u * lo
    };
    let a = (corner - start).norm();
    let b = (end - corner).norm();
    (0..slots)
        .map(|i| {
            // Position after i moves (q[i+1] in the paper's 1-based index).
            let flown = i as f64 * step;
            let left = (slots - i) as f64 * step; // moves still to make, times the step
            if flown < a {
                start + (corner - start) * (flown / a)
            } else if left < b {
                end + (corner - end) * (left / b)
            } else {
                corner
            }
        })
        .collect()
}

/// The baseline design of `scheme` on the planning's mission.
pub fn baseline(planning: &Planning, scheme: Scheme) -> Design {
    let mission = planning.mission;
    let n = mission.time.slots;
    let d = mission.step();
    let g = &mission.geometry;
    let q_s = baseline_route(
        mission.source.start,
        g.destination,
        mission.source.end,
        n,
        d,
    );
    let q_j = baseline_route(
        mission.jammer.start,
        planning.link.eves[0].estimate,
        mission.jammer.end,
        n,
        d,
    );
    let p_j = if scheme.has_jammer() {
        mission.jammer.average_power_mw
    } else {
        0.0
    };
    let mut design = Design::new(
        vec![mission.source.average_power_mw; n],
        vec![p_j; n],
        vec![0.0; n],
        q_s,
        q_j,
    );
    design.set_eh_tight_psr(&planning.link, scheme);
    design
}
