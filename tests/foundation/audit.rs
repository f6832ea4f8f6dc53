//! The constraint audit: zero on the baseline, and the right constraint and amount for plans
//! broken on purpose, one per constraint.

use uavsim::audit::audit;
use uavsim::geom::Vec2;
use uavsim::mission::Mission;
use uavsim::plan::baseline;
use uavsim::plan::Planning;
use uavsim::{Design, Scheme};

fn assert_violation(
    m: &Mission,
    scheme: Scheme,
    d: &Design,
    id: &str,
    amount: f64,
    slot: Option<usize>,
) {
    let a = audit(m, scheme, d);
    let c = a.get(id).unwrap();
    assert!(
        (c.violation - amount).abs() < 1e-9,
        "{id}: violation {} expected {amount}",
        c.violation
    );
    assert_eq!(c.worst_slot, slot, "{id}: worst slot");
    assert!(a.max_violation >= amount - 1e-12);
}

#[test]
fn baseline_passes_the_audit_for_every_scheme() {
    for m in [
        Mission::paper(),
        super::paper_with(&["time.slots=40", "geometry.max_speed=10.0"]),
    ] {
        for &scheme in Scheme::all() {
            let a = audit(&m, scheme, &baseline(&Planning::nominal(&m), scheme));
            assert_eq!(a.constraints.len(), 15);
            assert!(a.max_violation < 1e-12, "{scheme}: {:?}", a.worst());
        }
    }
}

#[test]
fn baseline_with_short_time_turns_midway_and_stays_feasible() {
    // 60 moves of 0.1 (6.0 in all) cannot reach D and come back (7.21): the source turns midway.
    let m = super::paper_with(&["time.slots=60", "time.duration_s=1.2"]);
    let d = baseline(&Planning::nominal(&m), Scheme::Fuj);
    assert!(audit(&m, Scheme::Fuj, &d).max_violation < 1e-9);
    let closest = d
        .q_s()
        .iter()
        .map(|q| q.norm())
        .fold(f64::INFINITY, f64::min);
    assert!(closest > 0.1, "the source should not reach D: {closest}");
    // Every move is a full step: the time is all used.
    for n in 0..59 {
        assert!(((d.q_s()[n + 1] - d.q_s()[n]).norm() - 0.1).abs() < 0.02);
    }
}

#[test]
fn power_constraints_c1_to_c4() {
    let m = Mission::paper();
    let base = baseline(&Planning::nominal(&m), Scheme::Gjt);
    let mut d = base.clone();
    d.p_s_mw_mut().iter_mut().for_each(|p| *p += 0.1);
    assert_violation(&m, Scheme::Gjt, &d, "C1", 0.1, None);
    let mut d = base.clone();
    d.p_s_mw_mut()[10] = 2.5;
    assert_violation(&m, Scheme::Gjt, &d, "C2", 0.5, Some(10));
    let mut d = base.clone();
    d.p_s_mw_mut()[11] = -0.2;
    assert_violation(&m, Scheme::Gjt, &d, "C2", 0.2, Some(11));
    let mut d = base.clone();
    d.p_j_mw_mut().iter_mut().for_each(|p| *p *= 1.5);
    assert_violation(&m, Scheme::Gjt, &d, "C3", 0.25, None);
    let mut d = base.clone();
    d.p_j_mw_mut()[7] = 2.25;
    assert_violation(&m, Scheme::Gjt, &d, "C4", 0.25, Some(7));
    // WoJ: any jammer power is a violation of C4.
    let mut d = baseline(&Planning::nominal(&m), Scheme::Woj);
    d.p_j_mw_mut()[3] = 0.2;
    assert_violation(&m, Scheme::Woj, &d, "C4", 0.2, Some(3));
}

#[test]
fn motion_constraints_c5_to_c10() {
    let m = Mission::paper();
    let base = baseline(&Planning::nominal(&m), Scheme::Fuj);
    let mut d = base.clone();
    d.q_s_mut()[0].x += 0.01;
    assert_violation(&m, Scheme::Fuj, &d, "C5", 0.01, Some(0));
    // Slot 50 (0-based) hovers at D; lifting it 0.5 makes two moves of 0.5 > 0.1.
    assert!(base.q_s()[49].norm() < 1e-12 && base.q_s()[50].norm() < 1e-12);
    let mut d = base.clone();
    d.q_s_mut()[50] = Vec2::new(0.0, 0.5);
    assert_violation(&m, Scheme::Fuj, &d, "C6", 0.4, Some(49));
    // Hovering in the last slot leaves two steps to the landing site.
    let mut d = base.clone();
    d.q_s_mut()[99] = d.q_s()[98];
    assert_violation(&m, Scheme::Fuj, &d, "C7", 0.1, Some(99));
    let mut d = base.clone();
    d.q_j_mut()[0].y -= 0.02;
    assert_violation(&m, Scheme::Fuj, &d, "C8", 0.02, Some(0));
    let mut d = base.clone();
    let hover = d.q_j()[60];
    d.q_j_mut()[60] = hover + Vec2::new(0.0, 0.3);
    assert_violation(&m, Scheme::Fuj, &d, "C9", 0.2, Some(59));
    let mut d = base.clone();
    d.q_j_mut()[99] = d.q_j()[98];
    assert_violation(&m, Scheme::Fuj, &d, "C10", 0.1, Some(99));
}

#[test]
fn safety_and_zone_constraints_c11_to_c13() {
    let m = Mission::paper();
    let base = baseline(&Planning::nominal(&m), Scheme::Gjt);
    let mut d = base.clone();
    d.q_j_mut()[50] = d.q_s()[50] + Vec2::new(0.05, 0.0);
    assert_violation(&m, Scheme::Gjt, &d, "C11", 0.1, Some(50));
    // Push slot 1 radially out to radius 3.8 (zone radius 3.75).
    let mut d = base.clone();
    d.q_s_mut()[1] = d.q_s()[1] * (3.8 / d.q_s()[1].norm());
    assert_violation(&m, Scheme::Gjt, &d, "C12", 0.05, Some(1));
    let mut d = base.clone();
    d.q_j_mut()[2] = d.q_j()[2] * (3.9 / d.q_j()[2].norm());
    assert_violation(&m, Scheme::Gjt, &d, "C13", 0.15, Some(2));
    // WoJ ignores the silent jammer's route.
    let mut d = baseline(&Planning::nominal(&m), Scheme::Woj);
    d.q_j_mut()[50] = d.q_s()[50];
    assert_eq!(
        audit(&m, Scheme::Woj, &d).get("C11").unwrap().violation,
        0.0
    );
}

#[test]
fn psr_and_harvesting_constraints_c14_c15() {
    let m = Mission::paper();
    let base = baseline(&Planning::nominal(&m), Scheme::Gjt);
    let mut d = base.clone();
    d.zeta_mut()[5] = -0.1;
    assert_violation(&m, Scheme::Gjt, &d, "C14", 0.1, Some(5));
    // With nothing transmitted the harvester gets eta (1 - zeta) N0 = 0.7 * 0.5 * 1e-4.
    let mut d = base.clone();
    d.p_s_mw_mut()[20] = 0.0;
    d.p_j_mw_mut()[20] = 0.0;
    d.zeta_mut()[20] = 0.5;
    assert_violation(&m, Scheme::Gjt, &d, "C15", 0.01 - 0.35e-4, Some(20));
    // The EH-tight zeta of the baseline is exactly on the boundary: raising it breaks C15.
    let mut d = base.clone();
    d.zeta_mut()[30] += 0.001;
    let a = audit(&m, Scheme::Gjt, &d);
    assert!(a.get("C15").unwrap().violation > 0.0);
    assert_eq!(a.get("C15").unwrap().worst_slot, Some(30));
}
