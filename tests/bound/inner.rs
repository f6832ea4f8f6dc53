//! The inner branch and bound and the extreme distances against dense sampling: the enclosed
//! maximum is never below the best sampled point of the slot's feasible set, and the nearest
//! and farthest distances of a region are never beaten by a sampled point (and are close to
//! the sampled extremes, so they are not trivially loose).

use super::common::{mission, rng};
use rand::RngExt;
use uavsim::bound::dual::SchemeProblem;
use uavsim::bound::geometry::Region;
use uavsim::bound::inner::{InnerOptions, Prices, SlotSets};
use uavsim::geom::Vec2;
use uavsim::Scheme;

const SAMPLES: usize = 40_000;

fn random_point(r: &mut rand::rngs::ChaCha8Rng, centre: Vec2, radius: f64) -> Vec2 {
    loop {
        let p = Vec2::new(r.random_range(-1.0..1.0), r.random_range(-1.0..1.0));
        if p.norm() <= 1.0 {
            return centre + p * radius;
        }
    }
}

/// A random point of `region` (inside the zone of `radius` about `centre`); `None` after many
/// misses.
fn sample_in(
    r: &mut rand::rngs::ChaCha8Rng,
    region: &Region,
    centre: Vec2,
    radius: f64,
) -> Option<Vec2> {
    (0..10_000)
        .map(|_| random_point(r, centre, radius))
        .find(|&q| region.contains(q))
}

#[test]
fn inner_maximum_is_never_below_the_best_dense_sample() {
    let options = InnerOptions {
        absolute_tolerance: 1e-3,
        relative_tolerance: 1e-3,
        max_cells: 20_000,
    };
    let m = mission(&["time.slots=40"]);
    let prices = [
        Prices {
            source: 0.0,
            jammer: 0.0,
        },
        Prices {
            source: 0.4,
            jammer: 0.1,
        },
        Prices {
            source: 1.8,
            jammer: 1.5,
        },
    ];
    for &scheme in Scheme::all() {
        let problem = SchemeProblem::new(&m, scheme);
        let model = problem.slot_model();
        let groups = &problem.groups;
        for (k, (sets, members)) in [
            &groups[0],
            &groups[groups.len() / 2],
            &groups[groups.len() - 2],
        ]
        .into_iter()
        .enumerate()
        {
            for (l, &price) in prices.iter().enumerate() {
                let solution = model.solve(sets, price, &options, &[]);
                let mut r = rng(190 + k as u64, 10 * scheme as u64 + l as u64);
                let mut best = f64::NEG_INFINITY;
                for _ in 0..SAMPLES {
                    let Some(point) = sample_slot(&mut r, &m, scheme, sets, members[0]) else {
                        continue;
                    };
                    if let Some(p) = model.point(point.0, point.1, point.2, point.3) {
                        best = best.max(p.value(price));
                    }
                }
                assert!(
                    best.is_finite(),
                    "{scheme} slot {}: no feasible sample",
                    members[0]
                );
                assert!(
                    solution.upper_bps_hz >= best,
                    "{scheme} slot {} at {price:?}: enclosed {} below the sample {best}",
                    members[0],
                    solution.upper_bps_hz
                );
                let found = solution.best.expect("a point").value(price);
                assert!(found <= solution.upper_bps_hz);
                eprintln!(
                    "{scheme} slot {:3} {price:?}: upper {:.5} best found {found:.5} best sample {best:.5}",
                    members[0], solution.upper_bps_hz
                );
            }
        }
    }
}

/// A random point of slot `slot`: positions in the slot's sets (drawn in the disc the UAV
/// reaches from its launch site), powers uniform in `[0, peak]` with a tenth of them at an end.
fn sample_slot(
    r: &mut rand::rngs::ChaCha8Rng,
    m: &uavsim::Mission,
    scheme: Scheme,
    sets: &SlotSets,
    slot: usize,
) -> Option<(f64, f64, Vec2, Vec2)> {
    let reach = (slot as f64 * m.step()).min(2.0 * m.geometry.zone_radius);
    let q_s = sample_in(r, &sets.source, m.source.start, reach)?;
    let q_j = match &sets.jammer {
        Some(region) => sample_in(r, region, m.jammer.start, reach)?,
        None => q_s,
    };
    let mut power = |peak: f64| match r.random_range(0..20) {
        0 => 0.0,
        1 => peak,
        _ => r.random_range(0.0..peak),
    };
    let p_s = power(m.source.peak_power_mw);
    let p_j = if scheme.has_jammer() {
        power(m.jammer.peak_power_mw)
    } else {
        0.0
    };
    Some((p_s, p_j, q_s, q_j))
}

#[test]
fn extreme_distances_enclose_dense_samples_tightly() {
    let m = mission(&[]);
    let g = &m.geometry;
    let n = m.time.slots;
    let mut r = rng(19, 7);
    for trial in 0..60 {
        let slot = r.random_range(0..n);
        let mut region = Region::reachable(
            g.destination,
            g.zone_radius,
            (m.source.start, m.source.end),
            m.step(),
            (slot, n),
        );
        if trial % 2 == 1 {
            let lo = r.random_range(0.0..g.zone_radius);
            let hi = r.random_range(lo..g.zone_radius);
            region = region.annulus(g.destination, lo, hi);
        }
        let p = random_point(&mut r, g.destination, 1.5 * g.zone_radius);
        let (near, far) = (region.nearest_to(p), region.farthest_from(p));
        let samples: Vec<Vec2> = (0..20_000)
            .map(|_| random_point(&mut r, g.destination, g.zone_radius))
            .filter(|&q| region.contains(q))
            .collect();
        if samples.is_empty() {
            continue;
        }
        let (near, far) = (
            near.expect("non-empty").distance,
            far.expect("non-empty").distance,
        );
        let d: Vec<f64> = samples.iter().map(|&q| (q - p).norm()).collect();
        let (lo, hi) = (
            d.iter().copied().fold(f64::INFINITY, f64::min),
            d.iter().copied().fold(0.0, f64::max),
        );
        assert!(
            near <= lo && far >= hi,
            "trial {trial}: [{near}, {far}] vs [{lo}, {hi}]"
        );
        // Thin regions hold few samples: only compare the tightness where the samples are many.
        if samples.len() > 2_000 {
            assert!(
                lo - near < 0.1 && far - hi < 0.1,
                "trial {trial}: loose [{near}, {far}] vs [{lo}, {hi}]"
            );
        }
    }
}
