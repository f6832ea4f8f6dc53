//! The inner branch and bound and the extreme distances against dense sampling: the enclosed
//! maximum is never below the best sampled point of the slot's feasible set, and the nearest
//! and farthest distances of a region are never beaten by a sampled point (and are close to
//! the sampled extremes, so they are not trivially loose).

use super::common::{mission, rng};
use rand::RngExt;
use uavsim::bound::dual::SchemeProblem;
use uavsim::bound::geometry::Region;
use uavsim::bound::inner::{CellBox, InnerOptions, Prices, SlotSets};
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
        let problem = SchemeProblem::new(&uavsim::plan::Planning::nominal(&m), scheme);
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

/// A random point of the annulus `rho` about `centre` that lies in `region`; `None` after many
/// misses (a cell that misses the region).
fn sample_annulus(
    r: &mut rand::rngs::ChaCha8Rng,
    region: &Region,
    centre: Vec2,
    (lo, hi): (f64, f64),
) -> Option<Vec2> {
    (0..4_000)
        .map(|_| {
            // Uniform in area: the radius's square uniform between the ends' squares.
            let rho = r.random_range(lo * lo..=hi * hi).sqrt();
            let angle = r.random_range(0.0..std::f64::consts::TAU);
            centre + Vec2::new(rho * angle.cos(), rho * angle.sin())
        })
        .find(|&q| region.contains(q))
}

/// A random sub-interval of `[0, top]`: its width a random power of ten (from `1e-4` to the
/// whole) times `top`, a fifth of them reaching down to 0.
fn random_interval(r: &mut rand::rngs::ChaCha8Rng, top: f64) -> (f64, f64) {
    let width = top * 10f64.powf(r.random_range(-4.0..0.0));
    let lo = if r.random_range(0..5) == 0 {
        0.0
    } else {
        r.random_range(0.0..top - width)
    };
    (lo, lo + width)
}

/// The enclosure of every cell against dense sampling of the cell: the bound the branch and
/// bound gives a cell (distances to D and powers in intervals, positions in the slot's sets) is
/// at or above the value of every sampled point of it; cells whose bound says "no feasible
/// point" hold no feasible sample; and small cells' bounds are within a few hundredths of a
/// bit of their best sample (the enclosures are not trivially loose).
#[test]
fn cell_bounds_are_never_below_dense_samples_of_their_cells() {
    let m = mission(&["time.slots=40"]);
    let g = &m.geometry;
    let prices = [
        Prices {
            source: 0.0,
            jammer: 0.0,
        },
        Prices {
            source: 0.7,
            jammer: 0.05,
        },
        Prices {
            source: 2.0,
            jammer: 1.0,
        },
    ];
    for &scheme in Scheme::all() {
        let problem = SchemeProblem::new(&uavsim::plan::Planning::nominal(&m), scheme);
        let model = problem.slot_model();
        let groups = &problem.groups;
        let mut r = rng(28, scheme as u64);
        let mut tight = 0;
        for trial in 0..150 {
            let (sets, _) = &groups[r.random_range(0..groups.len())];
            let price = prices[trial % prices.len()];
            let cell = if trial % 3 == 0 {
                small_cell(&mut r, &m, scheme, sets)
            } else {
                let jammer = |r: &mut rand::rngs::ChaCha8Rng, top: f64| {
                    if scheme.has_jammer() {
                        random_interval(r, top)
                    } else {
                        (0.0, 0.0)
                    }
                };
                CellBox {
                    rho_s: random_interval(&mut r, g.zone_radius),
                    p_s: random_interval(&mut r, m.source.peak_power_mw),
                    rho_j: jammer(&mut r, g.zone_radius),
                    p_j: jammer(&mut r, m.jammer.peak_power_mw),
                }
            };
            let upper = model.cell_upper(sets, price, &cell);
            let mut best = f64::NEG_INFINITY;
            for _ in 0..400 {
                let Some(q_s) = sample_annulus(&mut r, &sets.source, g.destination, cell.rho_s)
                else {
                    break;
                };
                let q_j = match &sets.jammer {
                    Some(region) => {
                        match sample_annulus(&mut r, region, g.destination, cell.rho_j) {
                            Some(q) => q,
                            None => break,
                        }
                    }
                    None => q_s,
                };
                let p_s = r.random_range(cell.p_s.0..=cell.p_s.1);
                let p_j = r.random_range(cell.p_j.0..=cell.p_j.1);
                if let Some(p) = model.point(p_s, p_j, q_s, q_j) {
                    best = best.max(p.value(price));
                }
            }
            match upper {
                None => assert!(
                    best == f64::NEG_INFINITY,
                    "{scheme} trial {trial}: cell {cell:?} said empty, sample {best}"
                ),
                Some(u) => {
                    assert!(
                        u >= best,
                        "{scheme} trial {trial} at {price:?}: cell {cell:?} bound {u} below the sample {best}"
                    );
                    if trial % 3 == 0 && best.is_finite() {
                        // Random samples of a thin annulus rarely meet the best angle of both
                        // UAVs at once: add the annuli's extreme points (the source's farthest
                        // from w_E_hat, the jammer's nearest) for this comparison.
                        let near = extreme_value(&model, &m, sets, &cell, price, &mut r);
                        let best = best.max(near);
                        tight += 1;
                        assert!(
                            u - best < 0.05,
                            "{scheme} trial {trial}: cell {cell:?} bound {u} far above its best point {best}"
                        );
                    }
                }
            }
        }
        eprintln!("{scheme}: {tight} small cells checked for tightness");
    }
}

/// A small cell (distances within `1e-3`, powers within `1e-3` of the peak) about a random
/// point of the slot's sets.
fn small_cell(
    r: &mut rand::rngs::ChaCha8Rng,
    m: &uavsim::Mission,
    scheme: Scheme,
    sets: &SlotSets,
) -> CellBox {
    let g = &m.geometry;
    let about = |r: &mut rand::rngs::ChaCha8Rng, region: &Region, top: f64| {
        let x = sample_in(r, region, g.destination, g.zone_radius)
            .map_or(0.0, |q| (q - g.destination).norm());
        ((x - 5e-4).max(0.0), (x + 5e-4).min(top))
    };
    let jammer = scheme.has_jammer();
    // Powers away from 0, where a cell of width 1e-3 of the peak spans a small ratio.
    let power = |r: &mut rand::rngs::ChaCha8Rng, peak: f64| {
        let x = r.random_range(0.1..1.0) * peak;
        (x - 5e-4 * peak, x + 5e-4 * peak)
    };
    CellBox {
        rho_s: about(r, &sets.source, g.zone_radius),
        p_s: power(r, m.source.peak_power_mw),
        rho_j: match &sets.jammer {
            Some(region) => about(r, region, g.zone_radius),
            None => (0.0, 0.0),
        },
        p_j: if jammer {
            power(r, m.jammer.peak_power_mw)
        } else {
            (0.0, 0.0)
        },
    }
}

/// The best value over 50 sampled power pairs of the cell at the annuli's extreme points: the
/// source's point farthest from `w_E_hat`, the jammer's nearest (inside the sets up to the
/// geometry's slack; `-inf` when the cell misses a set).
fn extreme_value(
    model: &uavsim::bound::inner::SlotModel,
    m: &uavsim::Mission,
    sets: &SlotSets,
    cell: &CellBox,
    price: Prices,
    r: &mut rand::rngs::ChaCha8Rng,
) -> f64 {
    let g = &m.geometry;
    let point = |region: &Region, (lo, hi): (f64, f64), far: bool| {
        let cut = region.annulus(g.destination, lo, hi);
        let e = if far {
            cut.farthest_from(g.eve_estimate.unwrap())
        } else {
            cut.nearest_to(g.eve_estimate.unwrap())
        };
        e.and_then(|e| e.point)
    };
    let Some(q_s) = point(&sets.source, cell.rho_s, true) else {
        return f64::NEG_INFINITY;
    };
    let q_j = match &sets.jammer {
        Some(region) => match point(region, cell.rho_j, false) {
            Some(q) => q,
            None => return f64::NEG_INFINITY,
        },
        None => q_s,
    };
    (0..50)
        .filter_map(|_| {
            let p_s = r.random_range(cell.p_s.0..=cell.p_s.1);
            let p_j = r.random_range(cell.p_j.0..=cell.p_j.1);
            model.point(p_s, p_j, q_s, q_j).map(|p| p.value(price))
        })
        .fold(f64::NEG_INFINITY, f64::max)
}
