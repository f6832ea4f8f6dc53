//! The worst-eavesdropper bound of the disc: at or above the exact outage at every sampled
//! point of the disc, also where LoS does not dominate NLoS (kappa = 1), and its quantile.

use super::{environments, stochastic};
use uavsim::channel::outage::{OutageModel, WorstEve};
use uavsim::geom::Vec2;
use uavsim::link::{LinkModel, Scheme};

/// (q_S, q_J): S above the disc centre; S between D and the disc; J next to the disc.
const GEOMETRIES: [([f64; 2], [f64; 2]); 3] = [
    ([1.875, 0.0], [-1.0, -2.0]),
    ([0.5, 1.0], [1.5, -1.0]),
    ([3.0, 0.5], [2.0, 0.3]),
];
const RATES_BPS_HZ: [f64; 4] = [0.3, 1.5, 4.0, 8.0];

/// Points of the disc: the centre, 12 on half the radius and 36 on the rim.
fn disc_points(link: &LinkModel) -> Vec<Vec2> {
    let mut out = vec![link.eves[0].estimate];
    for (n, f) in [(12, 0.5), (36, 1.0)] {
        for i in 0..n {
            let phi = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
            out.push(
                link.eves[0].estimate + Vec2::new(phi.cos(), phi.sin()) * (f * link.eves[0].radius),
            );
        }
    }
    out
}

#[test]
fn bound_is_at_least_the_outage_at_every_sampled_point() {
    let mut off_corner = 0;
    for k_db in [0.0, 10.0] {
        for (name, m) in environments(k_db) {
            let om = OutageModel {
                link: m.link_model(),
                channel: stochastic(&m),
            };
            let points = disc_points(&om.link);
            for (qs, qj) in GEOMETRIES {
                let (q_s, q_j) = (Vec2::new(qs[0], qs[1]), Vec2::new(qj[0], qj[1]));
                let worst = WorstEve::new(&om.link, &om.channel, q_s, q_j);
                for &scheme in Scheme::all() {
                    for r in RATES_BPS_HZ {
                        let b = worst.outage(scheme, 1.0, 0.8, r);
                        let max_point = points
                            .iter()
                            .map(|&w| om.eve_laws_at(q_s, q_j, w).outage(scheme, 1.0, 0.8, r))
                            .fold(0.0, f64::max);
                        assert!(
                            max_point <= b.probability + 1e-10,
                            "{name} K={k_db} {scheme} {qs:?} R={r}: point {max_point} > bound {b:?}"
                        );
                        // The presets' NLoS links carry 1 % of the power: LoS dominates and the
                        // bound is the outage nearest S and farthest from J.
                        if name != "urban-kappa-1" {
                            assert!(b.at_nearest_farthest_corner, "{name} {scheme} R={r}: {b:?}");
                        } else {
                            off_corner += usize::from(!b.at_nearest_farthest_corner);
                        }
                    }
                }
            }
        }
    }
    // kappa = 1: the Rician LoS law has the lighter upper tail, so a far LoS-weight corner
    // wins somewhere; the test would not exercise the box otherwise.
    assert!(
        off_corner > 0,
        "kappa = 1 never left the nearest/farthest corner"
    );
}

#[test]
fn worst_rate_quantile_inverts_the_bound() {
    for k_db in [0.0, 10.0] {
        for (name, m) in environments(k_db) {
            let link = m.link_model();
            let ch = stochastic(&m);
            let worst = WorstEve::new(&link, &ch, Vec2::new(0.5, 1.0), Vec2::new(1.5, -1.0));
            for &scheme in Scheme::all() {
                for eps in [0.01, 0.05, 0.3] {
                    let r = worst.rate_quantile(scheme, 1.0, 0.8, eps);
                    let at = worst.outage(scheme, 1.0, 0.8, r).probability;
                    let before = worst.outage(scheme, 1.0, 0.8, r - 1e-7).probability;
                    assert!(
                        (at - eps).abs() < 1e-8 && before > eps,
                        "{name} K={k_db} {scheme} eps={eps}: R={r} bound {at}, just below {before}"
                    );
                }
            }
        }
    }
}
