//! The positions one slot allows a UAV once the speed limits are relaxed (docs/bound.md,
//! "Relaxation"), and the extreme distances from a point over such a region, enclosed
//! rigorously.
//!
//! A [`Region`] is an intersection of closed discs `||q - c|| <= r` and closed disc complements
//! `||q - c|| >= r`. The reachable set of slot `i` (0-based) is the zone `||q - w_D|| <= R_tilde`
//! with `||q - start|| <= i d` and `||q - end|| <= (N - i) d`; the bound cuts it further into
//! annuli `rho_lo <= ||q - w_D|| <= rho_hi`.
//!
//! The nearest and the farthest point of a region from `p` are found among a finite list of
//! candidates (docs/bound.md, "Extreme distances"): `p` itself (nearest only), the nearest and
//! the farthest point of every boundary circle from `p`, and every pairwise intersection of
//! boundary circles. The extremum of `||q - p||` over a compact region is attained at one of
//! them. A candidate counts as inside when it breaks no constraint by more than `GEOMETRY_SLACK`
//! times the region's length scale, which dominates the rounding of every candidate (near
//! tangency the intersection points carry an error of order `sqrt(machine epsilon)`), and the
//! returned distance is moved outward by the same amount: an upper bound of the farthest
//! distance, a lower bound of the nearest, and `None` only when the region is empty.

use crate::geom::Vec2;

/// Relative slack of the membership test and of the returned distances (times the region's
/// length scale `1 + max |centre| + max radius + |p|`): four orders of magnitude above the
/// largest candidate error (about `1.5e-8` of the scale at tangency).
pub(crate) const GEOMETRY_SLACK: f64 = 1e-7;
/// Relative threshold (times the squared scale) under which a negative squared half-chord of
/// two circles counts as tangency: the rounding of that quantity is about `1e-15`.
const TANGENCY: f64 = 1e-12;

/// Which side of a circle a constraint keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// `||q - c|| <= r`.
    Inside,
    /// `||q - c|| >= r`.
    Outside,
}

/// One disc constraint of a region.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscConstraint {
    pub centre: Vec2,
    pub radius: f64,
    pub side: Side,
}

impl DiscConstraint {
    pub fn inside(centre: Vec2, radius: f64) -> DiscConstraint {
        DiscConstraint {
            centre,
            radius,
            side: Side::Inside,
        }
    }

    pub fn outside(centre: Vec2, radius: f64) -> DiscConstraint {
        DiscConstraint {
            centre,
            radius,
            side: Side::Outside,
        }
    }

    /// Whether `q` breaks this constraint by at most `slack`.
    fn admits(&self, q: Vec2, slack: f64) -> bool {
        let r = (q - self.centre).norm();
        match self.side {
            Side::Inside => r <= self.radius + slack,
            Side::Outside => r >= self.radius - slack,
        }
    }

    /// The exact key of this constraint (bit patterns), for sharing solves between slots.
    fn key(&self) -> [u64; 4] {
        [
            self.centre.x.to_bits(),
            self.centre.y.to_bits(),
            self.radius.to_bits(),
            u64::from(self.side == Side::Inside),
        ]
    }
}

/// An intersection of disc constraints (at most a handful).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Region {
    constraints: Vec<DiscConstraint>,
}

/// An extreme distance over a region: the enclosed value and a candidate point that attains
/// the unenclosed value (inside the region up to the slack; `None` for a value that covers a
/// degenerate configuration without a point).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extreme {
    pub distance: f64,
    pub point: Option<Vec2>,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Goal {
    Nearest,
    Farthest,
}

impl Region {
    /// The reachable set of a UAV in slot `slot` (0-based) of `slots`: the zone (radius
    /// `zone_radius` about `destination`), within `slot * step` of `start` and within
    /// `(slots - slot) * step` of `end`. A start or end disc that contains the whole zone is left
    /// out (the intersection is the same), so that slots whose sets are equal have equal keys.
    pub fn reachable(
        destination: Vec2,
        zone_radius: f64,
        (start, end): (Vec2, Vec2),
        step: f64,
        (slot, slots): (usize, usize),
    ) -> Region {
        let mut region = Region::default().with(DiscConstraint::inside(destination, zone_radius));
        for (site, moves) in [(start, slot), (end, slots - slot)] {
            let radius = moves as f64 * step;
            if radius < (site - destination).norm() + zone_radius {
                region = region.with(DiscConstraint::inside(site, radius));
            }
        }
        region
    }

    /// This region cut further by `constraint`. A constraint with the same centre and side as
    /// one already present is merged into it (the tighter radius), so that no two constraints
    /// share a circle unless they keep opposite sides of it.
    pub fn with(mut self, constraint: DiscConstraint) -> Region {
        let same = self
            .constraints
            .iter_mut()
            .find(|c| c.centre == constraint.centre && c.side == constraint.side);
        match same {
            Some(c) => {
                c.radius = match c.side {
                    Side::Inside => c.radius.min(constraint.radius),
                    Side::Outside => c.radius.max(constraint.radius),
                }
            }
            None => self.constraints.push(constraint),
        }
        self
    }

    /// This region cut to the annulus `rho_lo <= ||q - centre|| <= rho_hi`.
    pub fn annulus(&self, centre: Vec2, rho_lo: f64, rho_hi: f64) -> Region {
        let mut cut = self.clone().with(DiscConstraint::inside(centre, rho_hi));
        if rho_lo > 0.0 {
            cut = cut.with(DiscConstraint::outside(centre, rho_lo));
        }
        cut
    }

    pub fn constraints(&self) -> &[DiscConstraint] {
        &self.constraints
    }

    /// Exact key: equal keys mean equal regions.
    pub fn key(&self) -> Vec<[u64; 4]> {
        self.constraints.iter().map(DiscConstraint::key).collect()
    }

    /// Whether `q` satisfies every constraint exactly (no slack).
    pub fn contains(&self, q: Vec2) -> bool {
        self.constraints.iter().all(|c| c.admits(q, 0.0))
    }

    /// The length scale of this region seen from `p`, for the slack.
    fn scale(&self, p: Vec2) -> f64 {
        let c = self
            .constraints
            .iter()
            .fold(0.0_f64, |m, c| m.max(c.centre.norm()).max(c.radius));
        1.0 + 2.0 * c + p.norm()
    }

    /// A lower bound of `min ||q - p||` over the region and a point near the minimiser; `None`
    /// only when the region is empty.
    pub fn nearest_to(&self, p: Vec2) -> Option<Extreme> {
        self.extreme(p, Goal::Nearest)
    }

    /// An upper bound of `max ||q - p||` over the region and a point near the maximiser; `None`
    /// only when the region is empty.
    pub fn farthest_from(&self, p: Vec2) -> Option<Extreme> {
        self.extreme(p, Goal::Farthest)
    }

    fn extreme(&self, p: Vec2, goal: Goal) -> Option<Extreme> {
        let slack = GEOMETRY_SLACK * self.scale(p);
        let mut best: Option<Extreme> = None;
        let mut take = |candidate: Candidate| {
            let (distance, point) = match candidate {
                Candidate::Point(q) => {
                    if !self.constraints.iter().all(|c| c.admits(q, slack)) {
                        return;
                    }
                    ((q - p).norm(), Some(q))
                }
                Candidate::Value(v) => (v, None),
            };
            let better = match (best, goal) {
                (None, _) => true,
                (Some(b), Goal::Nearest) => distance < b.distance,
                (Some(b), Goal::Farthest) => distance > b.distance,
            };
            if better {
                best = Some(Extreme { distance, point });
            }
        };
        if goal == Goal::Nearest {
            take(Candidate::Point(p));
        }
        for (k, c) in self.constraints.iter().enumerate() {
            circle_points(c, p, slack, &mut take);
            for d in &self.constraints[k + 1..] {
                intersections(c, d, p, slack, &mut take);
            }
        }
        best.map(|b| Extreme {
            distance: match goal {
                Goal::Nearest => (b.distance - slack).max(0.0),
                Goal::Farthest => b.distance + slack,
            },
            point: b.point,
        })
    }
}

/// A candidate extremum: a point (kept if inside up to the slack) or a bare distance that
/// covers a degenerate configuration (always kept).
enum Candidate {
    Point(Vec2),
    Value(f64),
}

/// The nearest and the farthest point of `c`'s circle from `p` (its centre for a circle of
/// radius 0). When `p` is within `slack` of the centre every point of the circle is at distance
/// `r +- |p - c|`: both values are offered without a point (conservatively, as if inside).
fn circle_points(c: &DiscConstraint, p: Vec2, slack: f64, take: &mut impl FnMut(Candidate)) {
    if c.radius == 0.0 {
        take(Candidate::Point(c.centre));
        return;
    }
    let u = p - c.centre;
    let n = u.norm();
    if n <= slack {
        take(Candidate::Value(c.radius - n));
        take(Candidate::Value(c.radius + n));
    } else {
        take(Candidate::Point(c.centre + u * (c.radius / n)));
        take(Candidate::Point(c.centre - u * (c.radius / n)));
    }
}

/// The intersection points of the circles of `c` and `d`. Concentric circles (same centre)
/// meet in no isolated point; circles whose centres are closer than `slack` and whose radii
/// agree within it may meet in ill-conditioned points, which are covered by offering the
/// extreme distances of `c`'s whole circle from `p` without a point.
fn intersections(
    c: &DiscConstraint,
    d: &DiscConstraint,
    p: Vec2,
    slack: f64,
    take: &mut impl FnMut(Candidate),
) {
    let v = d.centre - c.centre;
    let dist = v.norm();
    if dist == 0.0 {
        return;
    }
    if dist < slack {
        if (c.radius - d.radius).abs() <= dist + slack {
            let m = (c.centre - p).norm();
            take(Candidate::Value((m - c.radius).max(0.0)));
            take(Candidate::Value(m + c.radius));
        }
        return;
    }
    let a = (dist * dist + c.radius * c.radius - d.radius * d.radius) / (2.0 * dist);
    let h2 = c.radius * c.radius - a * a;
    let scale = 1.0 + c.centre.norm().max(d.centre.norm()) + c.radius.max(d.radius);
    if h2 < -TANGENCY * scale * scale {
        return;
    }
    let h = h2.max(0.0).sqrt();
    let base = c.centre + v * (a / dist);
    let across = Vec2::new(-v.y, v.x) * (h / dist);
    take(Candidate::Point(base + across));
    take(Candidate::Point(base - across));
}
