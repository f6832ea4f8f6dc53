//! One slot's inner problem: the global maximum of the slot's Lagrangian term
//!
//! ```text
//! phi(lambda) = sup  [I_M(zeta*) - I_E_max]_+ - lambda_S P_S - lambda_J P_J
//! ```
//!
//! over the source (and jammer) position in its reachable set, `P_S` in `[0, P_hat_S]`,
//! `P_J` in `[0, P_hat_J]` and the EH constraint (zeta at its EH-tight value), enclosed from
//! above by branch and bound (docs/bound.md, "The inner maximum").
//!
//! The variables of a cell are the source's distance to D, `rho_S = ||q_S - w_D||`, its power,
//! and (FUJ, GJT) the jammer's distance to D and its power. A cell `[rho_lo, rho_hi]` of a
//! UAV's distance stands for every position of its reachable set in that annulus; over them the
//! source's distance to `w_E_hat` is at most [`Region::farthest_from`], the jammer's at least
//! [`Region::nearest_to`]. With those enclosures the cell's bound is the link model's own point
//! functions at one optimistic corner: `[I_M - I_E_max]_+` is non-decreasing in `P_S`, in the
//! source's gain to D and in the jammer's gain to E, non-increasing in the source's gain to E;
//! in GJT the jammer's power and gain to D are taken at their upper end where they feed the
//! harvester (zeta) and at their lower end where they jam D. The bound is valid for the whole
//! cell, so no sampling is involved. In GJT a second bound keeps one jammer power for both
//! links (docs/bound.md, "The jammer's power (GJT)"): with the gains and zeta at their
//! optimistic ends, `I_M - I_E_max = A(P_S, P_J) + B(P_J)` with
//! `A = log2((P_S h_SD + P_J h_JD + N0/zeta) / (P_S h_SE + P_J h_JE + N0))` monotone in `P_J`
//! (so at one end of it) and concave-bounded in `P_S`, and
//! `B = log2((P_J h_JE + N0) / (P_J h_JD + N0/zeta))` concave-bounded in `P_J`; the cell keeps
//! the smaller of the two bounds. Margins `GAIN_MARGIN`, `ZETA_MARGIN`,
//! `RATE_MARGIN` and `EH_MARGIN` dominate the rounding of the point functions.
//!
//! Best-first search: the cell with the largest bound is split in the coordinate whose halves
//! have the smallest larger bound, until that bound is within the tolerance of the best value
//! found at a point (positions that attain the distance enclosures, powers of the cell). The
//! answer is `max(largest open bound, best value)`: every cell left out had a bound at most
//! the best value at the time.

use super::geometry::Region;
use crate::geom::Vec2;
use crate::link::{exp2_m1, log2_1p, LinkModel, Scheme, MAX_EAVESDROPPERS};
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

/// Relative outward margin on every gain (upper ends up, lower ends down): `powf` and the few
/// operations around it are accurate to a few units in the last place (about `1e-15`).
pub(crate) const GAIN_MARGIN: f64 = 1e-12;
/// Absolute upward margin on the EH-tight zeta, whose rounding is below `4e-16`.
pub(crate) const ZETA_MARGIN: f64 = 1e-15;
/// Absolute upward margin on every cell's rate bound (bits/s/Hz): the rates are below 60
/// bits/s/Hz and computed to a relative `1e-15`.
pub(crate) const RATE_MARGIN: f64 = 1e-9;
/// Relative margin of the EH test: a cell is cut only when its best harvest falls short of
/// `Psi_H (1 - EH_MARGIN)`.
pub(crate) const EH_MARGIN: f64 = 1e-12;

/// The coordinates of a cell.
const RHO_S: usize = 0;
const P_S: usize = 1;
const RHO_J: usize = 2;
const P_J: usize = 3;

/// The budget prices `(lambda_S, lambda_J)` in bits/s/Hz per mW.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prices {
    pub source: f64,
    pub jammer: f64,
}

/// One slot's feasible set after the relaxation: the reachable sets of both UAVs.
#[derive(Debug, Clone, PartialEq)]
pub struct SlotSets {
    pub source: Region,
    /// `None` in WoJ (the jammer's route does not matter).
    pub jammer: Option<Region>,
}

/// What one slot's inner problem needs besides its sets.
#[derive(Debug, Clone, Copy)]
pub struct SlotModel<'a> {
    pub link: &'a LinkModel,
    pub scheme: Scheme,
    pub(crate) peak_s_mw: f64,
    pub(crate) peak_j_mw: f64,
    pub zone_radius: f64,
}

/// When the branch and bound stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InnerOptions {
    /// Stop when the largest open bound is within `absolute + relative * |best|` of the best
    /// value found (bits/s/Hz).
    pub absolute_tolerance: f64,
    pub relative_tolerance: f64,
    /// Stop after this many cell evaluations (the bound is then looser, still valid).
    pub max_cells: usize,
}

/// A point of one slot with its Lagrangian value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlotPoint {
    /// `[I_M - I_E_max]_+` at the point (bits/s/Hz).
    pub secrecy_bps_hz: f64,
    pub p_s_mw: f64,
    pub p_j_mw: f64,
    pub q_s: Vec2,
    pub q_j: Vec2,
}

impl SlotPoint {
    /// Its Lagrangian term `[I_M - I_E_max]_+ - lambda . P`.
    pub fn value(&self, prices: Prices) -> f64 {
        self.secrecy_bps_hz - prices.source * self.p_s_mw - prices.jammer * self.p_j_mw
    }
}

/// The enclosure of one slot's inner maximum.
#[derive(Debug, Clone, PartialEq)]
pub struct InnerSolution {
    /// A rigorous upper bound of `phi(lambda)` (bits/s/Hz).
    pub upper_bps_hz: f64,
    /// The best point found (its value is a lower bound of `phi` up to the geometry's slack).
    pub best: Option<SlotPoint>,
    pub cells: usize,
    /// Whether the tolerance was reached (else `max_cells` stopped it).
    pub converged: bool,
    /// Points met on the way, the best per power bucket, sorted by power: each gives a lower
    /// bound `secrecy - lambda . P` of this slot's term at any other price.
    pub(crate) archive: Vec<SlotPoint>,
}

/// Power buckets per axis of the archive.
const ARCHIVE_BUCKETS: f64 = 128.0;

fn archive_points(archive: &HashMap<(u32, u32), SlotPoint>) -> Vec<SlotPoint> {
    let mut v: Vec<(&(u32, u32), &SlotPoint)> = archive.iter().collect();
    v.sort_by_key(|(k, _)| **k);
    v.into_iter().map(|(_, p)| *p).collect()
}

/// A cell of one slot as [`SlotModel::cell_upper`] takes it: intervals `(lower, upper)` of the
/// source's distance to D, its power, the jammer's distance to D and its power (the jammer's
/// `(0, 0)` in WoJ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellBox {
    pub rho_s: (f64, f64),
    pub p_s: (f64, f64),
    pub rho_j: (f64, f64),
    pub p_j: (f64, f64),
}

/// A cell: lower and upper ends of `(rho_S, P_S, rho_J, P_J)`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Cell {
    lo: [f64; 4],
    hi: [f64; 4],
}

/// An evaluated cell in the queue, ordered by its bound.
#[derive(Debug, Clone, Copy)]
struct Node {
    upper: f64,
    cell: Cell,
}

impl PartialEq for Node {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Node {}
impl PartialOrd for Node {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Node {
    fn cmp(&self, other: &Self) -> Ordering {
        self.upper.total_cmp(&other.upper)
    }
}

/// One UAV's enclosures over an annulus cell `rho_lo <= ||q - w_D|| <= rho_hi` of its
/// reachable set.
#[derive(Debug, Clone, Copy)]
struct UavCell {
    /// The cell's distances to D contracted to the region.
    rho: (f64, f64),
    /// The gain to D: `(lower, upper)`.
    h_d: (f64, f64),
    /// Per disc, the gain to its worst-case eavesdropper: its lower end for the source, its
    /// upper end for the jammer (the optimistic ends); `link.eves.len()` of them.
    h_e: [f64; MAX_EAVESDROPPERS],
    /// A point of the cell (up to the geometry's slack) attaining the distance enclosure.
    point: Option<Vec2>,
}

/// Which UAV a cell of distances belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Uav {
    Source,
    Jammer,
}

/// `[lo, hi]` cut to the distances from `w` that `region` (already cut to that annulus) holds:
/// `[max(lo, nearest), min(hi, farthest)]`; `None` when the region is empty.
fn contract(region: &Region, w: Vec2, (lo, hi): (f64, f64)) -> Option<(f64, f64)> {
    let near = region.nearest_to(w)?.distance;
    let far = region.farthest_from(w)?.distance;
    let (lo, hi) = (lo.max(near), hi.min(far));
    (lo <= hi).then_some((lo, hi))
}

/// A UAV's enclosures over the annulus `rho` of `region`: the contracted distances to D, the
/// gains to D at their ends, and the optimistic gain to the worst-case eavesdropper (the
/// source's farthest, the jammer's nearest distance to `w_E_hat`), margins outward.
fn enclose_uav(link: &LinkModel, region: &Region, uav: Uav, rho: (f64, f64)) -> Option<UavCell> {
    let up = |h: f64| h * (1.0 + GAIN_MARGIN);
    let down = |h: f64| h * (1.0 - GAIN_MARGIN);
    let cut = region.annulus(link.destination, rho.0, rho.1);
    let rho = contract(&cut, link.destination, rho)?;
    let h_d = (down(link.mean_gain_at(rho.1)), up(link.mean_gain_at(rho.0)));
    let mut h_e = [0.0; MAX_EAVESDROPPERS];
    let mut point = None;
    for (k, disc) in link.eves.iter().enumerate() {
        let (h, at) = match uav {
            Uav::Source => {
                let far = cut.farthest_from(disc.estimate)?;
                let r_s = disc.worst_case_distances_from(far.distance, 0.0).0;
                (down(link.mean_gain_at(r_s)), far.point)
            }
            Uav::Jammer => {
                let near = cut.nearest_to(disc.estimate)?;
                let r_j = disc.worst_case_distances_from(0.0, near.distance).1;
                (up(link.mean_gain_at(r_j)), near.point)
            }
        };
        h_e[k] = h;
        // The first disc's extreme point stands for the cell in the search's best values.
        if k == 0 {
            point = at;
        }
    }
    Some(UavCell {
        rho,
        h_d,
        h_e,
        point,
    })
}

impl<'a> SlotModel<'a> {
    /// The root cell: the whole zone and the powers up to the peaks (the jammer's coordinates
    /// 0 in WoJ).
    fn root(&self) -> Cell {
        let jammer = self.scheme.has_jammer();
        Cell {
            lo: [0.0; 4],
            hi: [
                self.zone_radius,
                self.peak_s_mw,
                if jammer { self.zone_radius } else { 0.0 },
                if jammer { self.peak_j_mw } else { 0.0 },
            ],
        }
    }

    /// A fresh branch and bound over `sets` at `prices`.
    fn search<'s>(&'s self, sets: &'s SlotSets, prices: Prices) -> Search<'s, 'a> {
        Search {
            model: self,
            sets,
            prices,
            root: self.root(),
            best: None,
            cells: 0,
            source_cells: HashMap::new(),
            jammer_cells: HashMap::new(),
            archive: HashMap::new(),
        }
    }

    /// The bound of one cell (the enclosure the branch and bound uses): at or above
    /// `[I_M - I_E_max]_+ - lambda . P` at every feasible point of `sets` whose distances to D
    /// and powers lie in `cell`; `None` when the cell holds no feasible point.
    pub fn cell_upper(&self, sets: &SlotSets, prices: Prices, cell: &CellBox) -> Option<f64> {
        let mut search = self.search(sets, prices);
        let cell = Cell {
            lo: [cell.rho_s.0, cell.p_s.0, cell.rho_j.0, cell.p_j.0],
            hi: [cell.rho_s.1, cell.p_s.1, cell.rho_j.1, cell.p_j.1],
        };
        search.evaluate(cell).map(|node| node.upper)
    }

    /// The enclosed maximum of the slot's Lagrangian term at `prices`, starting from the best of
    /// `starts` (points of this slot, e.g. a neighbour's solution checked against these sets).
    pub fn solve(
        &self,
        sets: &SlotSets,
        prices: Prices,
        options: &InnerOptions,
        starts: &[SlotPoint],
    ) -> InnerSolution {
        let root = self.root();
        let mut search = self.search(sets, prices);
        for s in starts {
            search.offer(*s);
        }
        let mut queue = BinaryHeap::new();
        if let Some(node) = search.evaluate(root) {
            search.witness(&node);
            queue.push(node);
        }
        let dims: &[usize] = if self.scheme.has_jammer() {
            &[RHO_S, P_S, RHO_J, P_J]
        } else {
            &[RHO_S, P_S]
        };
        let best_value = |s: &Search| s.best.map_or(f64::NEG_INFINITY, |b| b.value(prices));
        let finish = |s: &Search, top: Option<f64>, converged: bool| InnerSolution {
            upper_bps_hz: top.unwrap_or(f64::NEG_INFINITY).max(best_value(s)),
            best: s.best,
            cells: s.cells,
            converged,
            archive: archive_points(&s.archive),
        };
        while let Some(node) = queue.pop() {
            let best = best_value(&search);
            let tolerance = options.absolute_tolerance + options.relative_tolerance * best.abs();
            if node.upper <= best + tolerance {
                return finish(&search, Some(node.upper), true);
            }
            if search.cells >= options.max_cells {
                return finish(&search, Some(node.upper), false);
            }
            for child in search.split(node, dims).into_iter().flatten() {
                search.witness(&child);
                if child.upper > best_value(&search) {
                    queue.push(child);
                }
            }
        }
        finish(&search, None, true)
    }
}

/// Where a cell's coordinate `d` is split: distances at the midpoint; powers, on which the
/// rates depend through their logarithm, at the geometric mean (a cell reaching down to 0 at a
/// sixteenth of its upper end, down to [`POWER_FLOOR`] times the root's width).
fn split_point(d: usize, lo: f64, hi: f64, root_hi: f64) -> f64 {
    let power = d == P_S || d == P_J;
    if !power || hi <= POWER_FLOOR * root_hi {
        0.5 * (lo + hi)
    } else if lo <= 0.0 {
        hi / ZERO_SPLIT
    } else {
        (lo * hi).sqrt()
    }
}

/// Relative power below which power cells are split at their midpoint.
const POWER_FLOOR: f64 = 1e-9;
/// A power cell `[0, hi]` is split at `hi / ZERO_SPLIT`.
const ZERO_SPLIT: f64 = 16.0;

/// The state of one branch and bound.
struct Search<'s, 'a> {
    model: &'s SlotModel<'a>,
    sets: &'s SlotSets,
    prices: Prices,
    root: Cell,
    best: Option<SlotPoint>,
    cells: usize,
    /// The enclosures of every distance interval met so far, per UAV (a distance interval
    /// recurs with many power cells).
    source_cells: HashMap<(u64, u64), Option<UavCell>>,
    jammer_cells: HashMap<(u64, u64), Option<UavCell>>,
    /// The best point found per power bucket (for other prices' lower models).
    archive: HashMap<(u32, u32), SlotPoint>,
}

impl Search<'_, '_> {
    /// Keep `point` if it is the best so far.
    fn offer(&mut self, point: SlotPoint) {
        let bucket = |p: f64, peak: f64| (p / peak * ARCHIVE_BUCKETS).floor() as u32;
        let key = (
            bucket(point.p_s_mw, self.model.peak_s_mw),
            bucket(point.p_j_mw, self.model.peak_j_mw.max(f64::MIN_POSITIVE)),
        );
        let kept = self.archive.entry(key).or_insert(point);
        if point.secrecy_bps_hz > kept.secrecy_bps_hz {
            *kept = point;
        }
        let v = point.value(self.prices);
        if self.best.is_none_or(|b| v > b.value(self.prices)) {
            self.best = Some(point);
        }
    }

    /// Split `node`'s cell in half along the coordinate (of `dims`) whose two halves leave the
    /// least total excess of their bounds over the best value (an empty half leaves none); when
    /// no coordinate removes a hundredth of the cell's own excess, along the coordinate widest
    /// relative to the root instead. The halves (`None` where empty or infeasible).
    fn split(&mut self, node: Node, dims: &[usize]) -> [Option<Node>; 2] {
        let cell = node.cell;
        let best = self.best_value();
        let excess = |upper: f64| (upper - best).max(0.0);
        let mut splits: Vec<(usize, f64, [Option<Node>; 2])> = Vec::with_capacity(dims.len());
        for &d in dims {
            if cell.hi[d] <= cell.lo[d] {
                continue;
            }
            let mid = split_point(d, cell.lo[d], cell.hi[d], self.root.hi[d]);
            let mut low = cell;
            low.hi[d] = mid;
            let mut high = cell;
            high.lo[d] = mid;
            let halves = [self.evaluate(low), self.evaluate(high)];
            let left: f64 = halves.iter().flatten().map(|n| excess(n.upper)).sum();
            splits.push((d, left, halves));
        }
        let Some(least) = splits.iter().map(|s| s.1).reduce(f64::min) else {
            return [None, None];
        };
        let width = |d: usize| (cell.hi[d] - cell.lo[d]) / self.root.hi[d];
        let pick = if least <= 1.98 * excess(node.upper) {
            splits.iter().position(|s| s.1 == least)
        } else {
            (0..splits.len()).reduce(|a, b| {
                if width(splits[b].0) > width(splits[a].0) {
                    b
                } else {
                    a
                }
            })
        };
        pick.map_or([None, None], |k| splits.swap_remove(k).2)
    }

    fn best_value(&self) -> f64 {
        self.best
            .map_or(f64::NEG_INFINITY, |b| b.value(self.prices))
    }

    /// The cell's bound, or `None` when it holds no feasible point; offers the cell's witness
    /// points to the incumbent.
    fn evaluate(&mut self, cell: Cell) -> Option<Node> {
        self.cells += 1;
        let source = self.uav_cell(Uav::Source, (cell.lo[RHO_S], cell.hi[RHO_S]))?;
        let jammer = match self.sets.jammer {
            Some(_) => Some(self.uav_cell(Uav::Jammer, (cell.lo[RHO_J], cell.hi[RHO_J]))?),
            None => None,
        };
        let mut cell = cell;
        (cell.lo[RHO_S], cell.hi[RHO_S]) = source.rho;
        if let Some(j) = jammer {
            (cell.lo[RHO_J], cell.hi[RHO_J]) = j.rho;
        }
        let upper = self.corner_bound(&cell, &source, jammer.as_ref())?;
        Some(Node { upper, cell })
    }

    /// Offer the exact value at `node`'s witness positions (the points attaining its distance
    /// enclosures) with the cell's middle and upper source power and its middle, upper and lower
    /// jammer power.
    fn witness(&mut self, node: &Node) {
        let cell = node.cell;
        let Some(source) = self.uav_cell(Uav::Source, (cell.lo[RHO_S], cell.hi[RHO_S])) else {
            return;
        };
        let jammer = match self.sets.jammer {
            Some(_) => self.uav_cell(Uav::Jammer, (cell.lo[RHO_J], cell.hi[RHO_J])),
            None => None,
        };
        let Some(q_s) = source.point else { return };
        let q_j = match (self.sets.jammer.is_some(), jammer.and_then(|j| j.point)) {
            (false, _) => q_s,
            (true, Some(q)) => q,
            (true, None) => return,
        };
        let mid = |d: usize| 0.5 * (cell.lo[d] + cell.hi[d]);
        let (lo, hi) = (cell.lo, cell.hi);
        for (p_s, p_j) in [
            (mid(P_S), mid(P_J)),
            (hi[P_S], hi[P_J]),
            (hi[P_S], lo[P_J]),
            (mid(P_S), lo[P_J]),
        ] {
            if let Some(point) = self.model.point(p_s, p_j, q_s, q_j) {
                self.offer(point);
            }
        }
    }

    /// The enclosures of `uav`'s distance interval `rho`, from the cache or computed; `None`
    /// when the annulus misses the UAV's reachable set.
    fn uav_cell(&mut self, uav: Uav, rho: (f64, f64)) -> Option<UavCell> {
        let key = (rho.0.to_bits(), rho.1.to_bits());
        let cached = match uav {
            Uav::Source => self.source_cells.get(&key),
            Uav::Jammer => self.jammer_cells.get(&key),
        };
        if let Some(c) = cached {
            return *c;
        }
        let region = match uav {
            Uav::Source => &self.sets.source,
            Uav::Jammer => self.sets.jammer.as_ref()?,
        };
        let computed = enclose_uav(self.model.link, region, uav, rho);
        match uav {
            Uav::Source => self.source_cells.insert(key, computed),
            Uav::Jammer => self.jammer_cells.insert(key, computed),
        };
        computed
    }

    /// The cell's bound from its optimistic corner; `None` when even that corner cannot
    /// harvest `Psi_H`. In GJT the smaller of two valid bounds: the corner's (the jammer's
    /// power at its lower end where it jams D, at its upper end where it jams E) and
    /// [`Search::coupled_upper`]'s (one jammer power for both).
    fn corner_bound(&self, cell: &Cell, source: &UavCell, jammer: Option<&UavCell>) -> Option<f64> {
        let link = self.model.link;
        let scheme = self.model.scheme;
        let (p_s_lo, p_s_hi) = (cell.lo[P_S], cell.hi[P_S]);
        let (p_j_lo, p_j_hi) = (cell.lo[P_J], cell.hi[P_J]);
        let h_sd_hi = source.h_d.1;
        let h_jd = jammer.map_or((0.0, 0.0), |j| j.h_d);
        let je_hi = |k: usize| jammer.map_or(0.0, |j| j.h_e[k]);
        // Each eavesdropper's rate is `log2(1 + b_k P_S)` at the optimistic corner, so the
        // largest of them is the disc with the largest `b_k` for every `P_S`.
        let eves = link.eves.len();
        let strongest =
            link.strongest_eve(scheme, p_j_hi, (0..eves).map(|k| (source.h_e[k], je_hi(k))));
        let h_je_hi = je_hi(strongest);
        let h_se_lo = source.h_e[strongest];
        let received = link.received_power_from_gains(scheme, p_s_hi, p_j_hi, h_sd_hi, h_jd.1);
        if link.harvester.output_mw(received) < link.eh_threshold_mw * (1.0 - EH_MARGIN) {
            return None;
        }
        let zeta = (link.eh_tight_psr_for_received(received) + ZETA_MARGIN).min(1.0);
        // With zeta, the gains and P_J at their optimistic ends the secrecy rate depends on P_S
        // alone: log2(1 + a P_S) - log2(1 + b P_S), whose [.]_+ minus lambda_S P_S is concave
        // (docs/bound.md, "The source power"). a and b are the SNRs per mW, from the link model.
        let main = |p: f64| link.main_rate_from_gains(scheme, p, p_j_lo, zeta, h_sd_hi, h_jd.0);
        let eve = |p: f64| link.eve_rate_from_gains(scheme, p, p_j_hi, h_se_lo, h_je_hi);
        let snr = SnrPerMw {
            main: exp2_m1(main(1.0)),
            eve: exp2_m1(eve(1.0)),
        };
        let price = self.prices.source;
        let value = |p: f64| (main(p) - eve(p)).max(0.0) - price * p;
        let corner =
            snr.concave_upper(price, (p_s_lo, p_s_hi), value) - self.prices.jammer * p_j_lo;
        let (p_s, p_j) = ((p_s_lo, p_s_hi), (p_j_lo, p_j_hi));
        let mut upper = corner;
        if scheme.jamming_hits_destination() && zeta > 0.0 {
            // [s]_+ - price = max(s - price, -price), the second largest at the lower powers.
            // Every single eavesdropper bounds the secrecy rate from above: the least bound.
            let silent = -price * p_s_lo - self.prices.jammer * p_j_lo;
            for k in 0..eves {
                let gains = OptimisticGains {
                    sd: h_sd_hi,
                    se: source.h_e[k],
                    jd: h_jd.0,
                    je: je_hi(k),
                };
                upper = upper.min(self.coupled_upper(p_s, p_j, zeta, gains).max(silent));
            }
        }
        Some(upper + RATE_MARGIN)
    }

    /// GJT's bound of `sup (I_M - I_E_max - lambda_S P_S - lambda_J P_J)` over the power box with
    /// the gains and zeta at their optimistic ends and one jammer power `P_J` for both links
    /// (docs/bound.md, "The jammer power"). The rate splits as `I_M - I_E_max = A(P_S, P_J) +
    /// B(P_J)` with
    ///
    /// ```text
    /// B(P_J) = log2(zeta) + log2(1 + P_J h_JE / N0) - log2(1 + zeta P_J h_JD / N0)
    /// A      = I_M - I_E_max - B = log2((P_S h_SD + P_J h_JD + N0/zeta) / (P_S h_SE + P_J h_JE + N0))
    /// ```
    ///
    /// `A` is monotone in `P_J` for fixed `P_S` (a ratio of affine functions), so its part is the
    /// larger of the two ends' concave bounds in `P_S`; `B - lambda_J P_J` has the form of the
    /// source power's secrecy rate (concave where increasing).
    fn coupled_upper(
        &self,
        p_s: (f64, f64),
        p_j: (f64, f64),
        zeta: f64,
        h: OptimisticGains,
    ) -> f64 {
        let link = self.model.link;
        let scheme = self.model.scheme;
        let noise = link.noise_mw;
        let at_e = |j: f64| link.eve_jamming_mw(scheme, j, h.je) / noise;
        let at_d = |j: f64| link.destination_jamming_mw(scheme, j, zeta, h.jd) / noise;
        let b = |j: f64| zeta.log2() + log2_1p(at_e(j)) - log2_1p(at_d(j));
        let main = |s: f64, j: f64| link.main_rate_from_gains(scheme, s, j, zeta, h.sd, h.jd);
        let eve = |s: f64, j: f64| link.eve_rate_from_gains(scheme, s, j, h.se, h.je);
        let (price_s, price_j) = (self.prices.source, self.prices.jammer);
        let jamming = SnrPerMw {
            main: at_e(1.0),
            eve: at_d(1.0),
        };
        let b_part = jamming.concave_upper(price_j, p_j, |j| b(j) - price_j * j);
        let a_part = |j: f64| {
            let snr = SnrPerMw {
                main: exp2_m1(main(1.0, j)),
                eve: exp2_m1(eve(1.0, j)),
            };
            snr.concave_upper(price_s, p_s, |s| {
                main(s, j) - eve(s, j) - b(j) - price_s * s
            })
        };
        a_part(p_j.0).max(a_part(p_j.1)) + b_part
    }
}

/// A cell's gains at their optimistic ends: the source's to D (upper) and to the worst-case
/// eavesdropper (lower), the jammer's to D (lower) and to the worst-case eavesdropper (upper).
#[derive(Debug, Clone, Copy)]
struct OptimisticGains {
    sd: f64,
    se: f64,
    jd: f64,
    je: f64,
}

/// The SNRs per mW of source power of the main link and of the worst-case eavesdropper, with
/// everything but `P_S` fixed: the secrecy rate is `log2(1 + a P) - log2(1 + b P)`.
#[derive(Debug, Clone, Copy)]
struct SnrPerMw {
    main: f64,
    eve: f64,
}

impl SnrPerMw {
    /// `d/dP [log2(1 + a P) - log2(1 + b P)]`.
    fn secrecy_slope(&self, p: f64) -> f64 {
        let (a, b) = (self.main, self.eve);
        (a / (1.0 + a * p) - b / (1.0 + b * p)) / std::f64::consts::LN_2
    }

    /// The maximiser over `P >= 0` of `log2(1 + a P) - log2(1 + b P) - price P` (a > b): the
    /// positive root of `a b P^2 + (a + b) P + 1 - (a - b) / (price ln 2) = 0`; infinite at
    /// price 0, 0 when the slope at 0 is below the price.
    fn stationary_point(&self, price: f64) -> f64 {
        let (a, b) = (self.main, self.eve);
        if price <= 0.0 {
            return f64::INFINITY;
        }
        let k = (a - b) / (price * std::f64::consts::LN_2);
        if k <= 1.0 {
            return 0.0;
        }
        let root = ((a - b) * (a - b) + 4.0 * a * b * k).sqrt();
        // (root^2 - (a + b)^2) / (2 a b (root + a + b)), without cancellation.
        2.0 * (k - 1.0) / (root + a + b)
    }

    /// An upper bound over `[lo, hi]` of `value(P) = k + s(P) - price P`, with `k` a constant
    /// and `s(P)` either `log2(1 + a P) - log2(1 + b P)` or its positive part: for `a <= b`,
    /// `s` is non-increasing and the maximum is `value(lo)`; for `a > b` `value` is concave (and
    /// `s > 0` for `P > 0`), so its tangent at the (rounded) stationary point `c`, clamped to the
    /// interval, bounds it: `value(c) + max(t (lo - c), t (hi - c))` with `t` the slope at `c`.
    fn concave_upper(&self, price: f64, (lo, hi): (f64, f64), value: impl Fn(f64) -> f64) -> f64 {
        if self.main <= self.eve {
            return value(lo);
        }
        let c = self.stationary_point(price).clamp(lo, hi);
        let slope = self.secrecy_slope(c) - price;
        value(c) + (slope * (lo - c)).max(slope * (hi - c))
    }
}

impl SlotModel<'_> {
    /// The slot's value at a point, with zeta EH-tight; `None` when EH fails there.
    pub fn point(&self, p_s_mw: f64, p_j_mw: f64, q_s: Vec2, q_j: Vec2) -> Option<SlotPoint> {
        let p_j_mw = if self.scheme.has_jammer() {
            p_j_mw
        } else {
            0.0
        };
        let gains = self.link.slot_gains(q_s, q_j);
        let (secrecy, _zeta) =
            self.link
                .eh_tight_secrecy_from_gains(self.scheme, p_s_mw, p_j_mw, &gains)?;
        Some(SlotPoint {
            secrecy_bps_hz: secrecy.max(0.0),
            p_s_mw,
            p_j_mw,
            q_s,
            q_j,
        })
    }
}
