//! Exact distributions of the simulator's channel and the outage probabilities and quantiles
//! of one slot's rates and harvested power (docs/outage.md; channel model: docs/model.md).
//!
//! **Gain law of one link** ([`GainLaw`]): the simulator draws
//! `h = beta0 (1 if LoS else kappa) d2^(-alpha/2) |g|^2` with LoS probability
//! `P = P_LoS(theta(d2))` ([`Channel::draw_link`]), so `h` is the two-component mixture
//!
//! ```text
//! F_h(x) = P F_L(x / c_L) + (1 - P) F_N(x / c_N),   c_L = beta0 d2^(-alpha/2),  c_N = kappa c_L
//! ```
//!
//! with unit laws `F_L` Rician of factor K (`P(|g|^2 <= u) = 1 - Q_1(sqrt(2K), sqrt(2(K+1)u))`,
//! [`super::marcum`]) and `F_N(u) = 1 - e^{-u}` (Rayleigh); with fading `none` both are point
//! masses at 1; in average mode the law is one point mass at `beta_bar d2^(-alpha/2)`. The
//! scales and `P` come from [`Channel::gain`] and [`Channel::los_probability_at`].
//!
//! **Rates and harvested power.** Every outage event is an affine condition on two independent
//! gains, `X < a + b Y` (or `>`), whose coefficients are the inverses of the link model's rate
//! and harvest formulas ([`LinkModel::main_outage_threshold`], `eve_outage_threshold`,
//! `harvest_outage_threshold`). Expanding both mixtures gives at most four component pairs;
//! a pair with a point mass is a CDF value, a pair with an exponential `X` and `b >= 0` is the
//! Laplace transform `P(X > a + b Y) = e^{-a/c} E[e^{-(b/c) Y}]`, and the rest are one-dimensional
//! integrals `int F_X(a + b y) dF_Y(y)` by adaptive Gauss–Kronrod quadrature.
//!
//! **Conventions.** `cdf(x) = P(X <= x)`, `below(x) = P(X < x)`, `ccdf(x) = P(X > x)`;
//! `quantile(p) = inf {x : cdf(x) >= p}` (so `below(quantile(p)) <= p <= cdf(quantile(p))`).
//! Outages are strict like the simulator's: connection `C_M < R_B`, secrecy `C_E > R`, EH
//! `E_H < Psi_H`. So a rate set to `quantile(eps)` has connection outage at most `eps`, and a
//! secrecy threshold set to [`WorstEve::rate_quantile`] has secrecy outage at most `eps`.
//!
//! **Worst eavesdropper of the disc** ([`WorstEve`]): each component law is a scale family
//! whose scale falls with distance, and `P_LoS` falls with distance; so for every E in the disc
//! each component pair's outage is at most its value with S-E at the nearest and J-E at the
//! farthest distance ([`EveDisc::worst_case_distances`]), and the outage is bilinear in
//! the two LoS weights, which lie in the box spanned by their values at the nearest and the
//! farthest distances. The maximum over the four corners of that box is therefore an upper
//! bound at every point of the disc, with no assumption on how LoS and NLoS compare.
//!
//! **Several eavesdroppers** (non-colluding, each uniform in its own disc, drawn
//! independently): a slot leaks when any of them decodes, and their channels are independent,
//! so the probability that none leaks is the product of each one's ([`any_eve_outage`]); the
//! worst-point bound is the same product of the discs' bounds ([`WorstEves`]).

use super::marcum::{PointLaw, RicianPower};
use super::quadrature::{brent_root, integrate, kronrod_nodes};
use super::{Channel, ChannelMode};
use crate::geom::Vec2;
use crate::link::{EveDisc, LinkModel, Scheme, SlotDesign};
use crate::mission::{Mission, SmallScale};

pub mod feedback;

/// Absolute tolerance of every numerical integral (probability units), on the sum of the
/// panels' `|K15 - G7|` estimates (the K15 value returned is far more accurate).
pub(crate) const INTEGRAL_TOLERANCE: f64 = 1e-10;
/// Tolerance of quantiles in the log of a gain (relative 1e-13).
const LOG_GAIN_TOLERANCE: f64 = 1e-13;
/// Tolerance of rate quantiles (bits/s/Hz).
pub(crate) const RATE_TOLERANCE_BPS_HZ: f64 = 1e-9;
/// `e^-41.5 < 1e-18`: the truncation of the unit exponential law.
const EXPONENTIAL_UPPER_LIMIT: f64 = 41.5;
/// Angular nodes of the disc rule (trapezoidal, spectrally accurate for a periodic integrand).
pub(crate) const DISC_ANGLE_NODES: usize = 16;
/// Corner values closer than this count as a tie ([`WorstOutage::at_nearest_farthest_corner`]).
const CORNER_TIE_TOLERANCE: f64 = 1e-12;
/// Bracket expansion factor and most steps when searching a quantile's bracket.
const BRACKET_FACTOR: f64 = 4.0;
const BRACKET_STEPS: usize = 200;

/// The unit law of one mixture component.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// A point mass at 1 (fading `none`, or the average channel).
    Point,
    /// `|g|^2 ~ Exp(1)` (Rayleigh, NLoS).
    Exponential,
    /// Rician power of unit mean (LoS).
    Rician(RicianPower),
}

/// One component of a gain law: the gain is `scale * U` with `U` of unit law `shape`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Component {
    pub weight: f64,
    pub scale: f64,
    pub shape: Shape,
}

/// Which probability of `X` against a threshold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Side {
    /// `P(X < x)`.
    Below,
    /// `P(X <= x)`.
    AtMost,
    /// `P(X > x)`.
    Above,
}

impl Component {
    /// CDF, survival function and density of the unit law at `u`.
    fn unit_at(&self, u: f64) -> PointLaw {
        match self.shape {
            Shape::Point => {
                let at_or_above = u >= 1.0;
                PointLaw {
                    cdf: if at_or_above { 1.0 } else { 0.0 },
                    ccdf: if at_or_above { 0.0 } else { 1.0 },
                    pdf: 0.0,
                }
            }
            Shape::Exponential => {
                if u <= 0.0 {
                    PointLaw {
                        cdf: 0.0,
                        ccdf: 1.0,
                        pdf: if u == 0.0 { 1.0 } else { 0.0 },
                    }
                } else {
                    let e = (-u).exp();
                    PointLaw {
                        cdf: -(-u).exp_m1(),
                        ccdf: e,
                        pdf: e,
                    }
                }
            }
            Shape::Rician(r) => r.at(u),
        }
    }

    /// The density of the unit law at `u` alone: what the integrands need. The Rician's is
    /// the fast form ([`RicianPower::pdf`], relative error below 1e-12, far under the
    /// integrals' tolerances), without the Marcum call of [`Component::unit_at`].
    pub(crate) fn unit_pdf(&self, u: f64) -> f64 {
        match self.shape {
            Shape::Rician(r) => r.pdf(u),
            _ => self.unit_at(u).pdf,
        }
    }

    /// CDF, survival function and density of the gain at `x` (density per unit gain).
    fn at(&self, x: f64) -> PointLaw {
        let l = self.unit_at(x / self.scale);
        PointLaw {
            pdf: l.pdf / self.scale,
            ..l
        }
    }

    /// `P(X < x)`, `P(X <= x)` or `P(X > x)`.
    fn side(&self, x: f64, side: Side) -> f64 {
        if x == f64::INFINITY {
            return if side == Side::Above { 0.0 } else { 1.0 };
        }
        match (self.shape, side) {
            (Shape::Point, Side::Below) => f64::from(self.scale < x),
            (Shape::Point, Side::AtMost) => f64::from(self.scale <= x),
            (Shape::Point, Side::Above) => f64::from(self.scale > x),
            (_, Side::Above) => self.at(x).ccdf,
            _ => self.at(x).cdf,
        }
    }

    fn is_point(&self) -> bool {
        self.shape == Shape::Point
    }

    /// The unit variable above which the probability is below 1e-17.
    fn unit_upper_limit(&self) -> f64 {
        match self.shape {
            Shape::Point => 1.0,
            Shape::Exponential => EXPONENTIAL_UPPER_LIMIT,
            Shape::Rician(r) => r.upper_limit(),
        }
    }

    /// Two points of the unit variable that bracket the law's bulk (initial panel edges of the
    /// quadrature): 1 and 4 for the exponential, the mean 1 -/+ 2.5 standard deviations for
    /// the Rician power.
    fn unit_landmarks(&self) -> [f64; 2] {
        match self.shape {
            Shape::Point => [1.0; 2],
            Shape::Exponential => [1.0, 4.0],
            Shape::Rician(r) => {
                let s = r.std_dev();
                [(1.0 - 2.5 * s).max(0.0), 1.0 + 2.5 * s]
            }
        }
    }

    /// Laplace transform of the unit law, `E[e^{-s U}]`, `s >= 0`.
    fn unit_laplace(&self, s: f64) -> f64 {
        match self.shape {
            Shape::Point => (-s).exp(),
            Shape::Exponential => 1.0 / (1.0 + s),
            Shape::Rician(r) => r.laplace(s),
        }
    }
}

/// The exact law of one link's realised gain (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainLaw {
    /// LoS then NLoS (a weight may be 0).
    pub components: [Component; 2],
}

impl GainLaw {
    /// The law of the gain [`Channel::draw_link`] draws at squared 3-D distance `d2`.
    pub fn new(channel: &Channel, d2: f64) -> GainLaw {
        GainLaw::with_los_weight(channel, d2, channel.los_probability_at(d2))
    }

    /// The same components with LoS weight `p_los` (the worst-point bound's corners).
    pub(crate) fn with_los_weight(channel: &Channel, d2: f64, p_los: f64) -> GainLaw {
        let path = channel.path_gain(d2);
        let (los, nlos) = match channel.small_scale {
            SmallScale::None => (Shape::Point, Shape::Point),
            SmallScale::Rician => (
                Shape::Rician(RicianPower::new(channel.rician_k)),
                Shape::Exponential,
            ),
        };
        GainLaw {
            components: [
                Component {
                    weight: p_los,
                    scale: channel.gain(true, path, 1.0),
                    shape: los,
                },
                Component {
                    weight: 1.0 - p_los,
                    scale: channel.gain(false, path, 1.0),
                    shape: nlos,
                },
            ],
        }
    }

    fn active(&self) -> impl Iterator<Item = &Component> {
        self.components.iter().filter(|c| c.weight > 0.0)
    }

    /// Whether the law is a finite set of point masses (fading `none`, average mode).
    pub fn is_discrete(&self) -> bool {
        self.active().all(Component::is_point)
    }

    fn side(&self, x: f64, side: Side) -> f64 {
        self.active().map(|c| c.weight * c.side(x, side)).sum()
    }

    /// `P(h <= x)`.
    pub fn cdf(&self, x: f64) -> f64 {
        self.side(x, Side::AtMost)
    }

    /// `P(h < x)` (differs from [`GainLaw::cdf`] only at a point mass).
    pub fn below(&self, x: f64) -> f64 {
        self.side(x, Side::Below)
    }

    /// `P(h > x)`, summed from the components' survival functions (accurate in the upper tail).
    pub fn ccdf(&self, x: f64) -> f64 {
        self.side(x, Side::Above)
    }

    /// Density of `h` at `x` (per unit gain); 0 for a discrete law.
    pub fn pdf(&self, x: f64) -> f64 {
        self.active().map(|c| c.weight * c.at(x).pdf).sum()
    }

    /// Point masses `(gain, probability)` of a discrete law, ascending.
    pub fn atoms(&self) -> Vec<(f64, f64)> {
        let mut atoms: Vec<(f64, f64)> = self
            .active()
            .filter(|c| c.is_point())
            .map(|c| (c.scale, c.weight))
            .collect();
        atoms.sort_by(|a, b| a.0.total_cmp(&b.0));
        atoms
    }

    /// `inf {x : P(h <= x) >= p}` (a gain; 0 for `p <= 0`, infinite for `p >= 1` unless
    /// discrete).
    pub fn quantile(&self, p: f64) -> f64 {
        if self.is_discrete() {
            return discrete_quantile(&mut self.atoms(), p);
        }
        if p <= 0.0 {
            return 0.0;
        }
        if p >= 1.0 {
            return f64::INFINITY;
        }
        if p > 0.5 {
            return self.upper_quantile(1.0 - p);
        }
        let g = |log_x: f64| self.cdf(log_x.exp()) - p;
        log_root_increasing(g, self.typical_gain().ln())
    }

    /// `inf {x : P(h > x) <= q}`: the quantile at `1 - q`, solved on the survival function so
    /// that small `q` keep their relative accuracy.
    pub fn upper_quantile(&self, q: f64) -> f64 {
        if self.is_discrete() {
            return discrete_quantile(&mut self.atoms(), 1.0 - q);
        }
        if q >= 1.0 {
            return 0.0;
        }
        if q <= 0.0 {
            return f64::INFINITY;
        }
        let g = |log_x: f64| q - self.ccdf(log_x.exp());
        log_root_increasing(g, self.typical_gain().ln())
    }

    /// The mean gain, a starting point for searches.
    fn typical_gain(&self) -> f64 {
        self.active().map(|c| c.weight * c.scale).sum()
    }

    /// The LoS and NLoS components' CDFs at `x` (for derivatives in the LoS weight).
    fn component_cdfs(&self, x: f64) -> [f64; 2] {
        [self.components[0].at(x).cdf, self.components[1].at(x).cdf]
    }
}

/// The quantile of a gain law at `p` and its derivative in the squared distance `d2`
/// (implicit differentiation of `F(q; d2) = p`): `dq/dd2 = -q alpha / (2 d2)
/// - P_LoS'(d2) (F_L(q) - F_N(q)) / f(q)`. For a discrete law, the derivative of the atom it
/// sits on (the path-loss term alone). Units: gain, gain per unit of `d2`.
pub fn gain_quantile_with_slope(channel: &Channel, d2: f64, p: f64) -> (f64, f64) {
    let law = GainLaw::new(channel, d2);
    let q = law.quantile(p);
    let path_term = -q * 0.5 * channel.path_loss_exponent / d2;
    if law.is_discrete() || !q.is_finite() || q <= 0.0 {
        return (q, path_term);
    }
    let [f_los, f_nlos] = law.component_cdfs(q);
    let density = law.pdf(q);
    let weight_term = channel.los_probability_slope_at(d2) * (f_los - f_nlos) / density;
    (q, path_term - weight_term)
}

/// `inf {x : cdf >= p}` for point masses `(value, probability)` (sorted here).
fn discrete_quantile(atoms: &mut [(f64, f64)], p: f64) -> f64 {
    atoms.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut cumulative = 0.0;
    for &(value, weight) in atoms.iter() {
        cumulative += weight;
        if cumulative >= p {
            return value;
        }
    }
    atoms.last().map_or(0.0, |a| a.0)
}

/// The root of an increasing `g` of `log x` (bracketed by expansion from `log_x0`, then Brent).
fn log_root_increasing(g: impl Fn(f64) -> f64, log_x0: f64) -> f64 {
    let step = BRACKET_FACTOR.ln();
    let (mut lo, mut hi) = (log_x0, log_x0);
    let (mut g_lo, mut g_hi) = (g(lo), g(lo));
    for _ in 0..BRACKET_STEPS {
        if g_lo <= 0.0 {
            break;
        }
        hi = lo;
        g_hi = g_lo;
        lo -= step;
        g_lo = g(lo);
    }
    for _ in 0..BRACKET_STEPS {
        if g_hi >= 0.0 {
            break;
        }
        lo = hi;
        g_lo = g_hi;
        hi += step;
        g_hi = g(hi);
    }
    brent_root(&g, lo, hi, g_lo, g_hi, LOG_GAIN_TOLERANCE).exp()
}

/// `P(X ? a + b Y)` for one pair of components (weights not applied).
fn pair_probability(x: &Component, y: &Component, a: f64, b: f64, side: Side) -> f64 {
    if a == f64::INFINITY {
        return if side == Side::Above { 0.0 } else { 1.0 };
    }
    if b == 0.0 || y.is_point() {
        let y0 = if y.is_point() { y.scale } else { 0.0 };
        return x.side(a + b * y0, side);
    }
    if x.is_point() {
        // Y continuous: P(b Y > x0 - a) for Below/AtMost, its complement for Above.
        let v = (x.scale - a) / b;
        let exceed = if b > 0.0 {
            y.side(v, Side::Above)
        } else {
            y.side(v, Side::Below)
        };
        return if side == Side::Above {
            1.0 - exceed
        } else {
            exceed
        };
    }
    if x.shape == Shape::Exponential && b > 0.0 && a >= 0.0 {
        // P(X > a + bY) = e^{-a/c} E[e^{-(b/c) Y}].
        let above = (-a / x.scale).exp() * y.unit_laplace(b * y.scale / x.scale);
        return if side == Side::Above {
            above
        } else {
            1.0 - above
        };
    }
    pair_integral(x, y, a, b, side)
}

/// `int P(X ? a + b y) dF_Y(y)` for continuous components, over Y's unit variable.
fn pair_integral(x: &Component, y: &Component, a: f64, b: f64, side: Side) -> f64 {
    let u_top = y.unit_upper_limit();
    // Where a + b c_y u <= 0 the X-probability is 0 (Below) or 1 (Above).
    let u_end = if b < 0.0 {
        (a / (-b * y.scale)).clamp(0.0, u_top)
    } else {
        u_top
    };
    // Panels: Y's bulk, and the u where the argument meets X's mean (P_X's transition).
    let mut breaks = [0.0f64; 5];
    breaks[1..3].copy_from_slice(&y.unit_landmarks());
    breaks[3] = (x.scale - a) / (b * y.scale);
    breaks[4] = u_end;
    for v in breaks.iter_mut() {
        *v = v.clamp(0.0, u_end);
    }
    breaks.sort_by(f64::total_cmp);
    let integrand = |u: f64| {
        let arg = a + b * y.scale * u;
        let px = if arg <= 0.0 {
            if side == Side::Above {
                1.0
            } else {
                0.0
            }
        } else {
            let l = x.at(arg);
            if side == Side::Above {
                l.ccdf
            } else {
                l.cdf
            }
        };
        px * y.unit_pdf(u)
    };
    let mut value = integrate(integrand, &breaks, INTEGRAL_TOLERANCE).value;
    if side == Side::Above && u_end < u_top {
        value += y.unit_at(u_end).ccdf;
    }
    value.clamp(0.0, 1.0)
}

/// `P(X ? a + b Y)` for independent gains `X ~ x`, `Y ~ y` (mixtures expanded pairwise).
fn affine_probability(x: &GainLaw, y: &GainLaw, a: f64, b: f64, side: Side) -> f64 {
    let mut total = 0.0;
    for cx in x.active() {
        for cy in y.active() {
            total += cx.weight * cy.weight * pair_probability(cx, cy, a, b, side);
        }
    }
    total.clamp(0.0, 1.0)
}

/// `P(event(X, Y))` for discrete laws, summed over their point masses. Discrete laws are
/// evaluated with the link model's forward formulas (not the inverse thresholds), so that a
/// probability at a rate returned by a quantile is exact, not off by rounding.
fn discrete_probability(x: &GainLaw, y: &GainLaw, event: impl Fn(f64, f64) -> bool) -> f64 {
    atom_pairs(x, y)
        .into_iter()
        .filter(|&(vx, vy, _)| event(vx, vy))
        .map(|(_, _, w)| w)
        .sum::<f64>()
        .clamp(0.0, 1.0)
}

/// Every combination of the two laws' point masses: `(x, y, probability)`.
fn atom_pairs(x: &GainLaw, y: &GainLaw) -> Vec<(f64, f64, f64)> {
    let mut out = Vec::with_capacity(4);
    for &(vx, wx) in &x.atoms() {
        for &(vy, wy) in &y.atoms() {
            out.push((vx, vy, wx * wy));
        }
    }
    out
}

/// The exact outage model of one mission: its link model and the simulator's channel.
#[derive(Debug, Clone, Copy)]
pub struct OutageModel {
    pub link: LinkModel,
    pub channel: Channel,
}

/// The S-D and J-D gain laws of one slot's positions (cache these per position).
#[derive(Debug, Clone, Copy)]
pub struct SlotLaws {
    pub link: LinkModel,
    pub source_destination: GainLaw,
    pub jammer_destination: GainLaw,
}

/// The S-E and J-E gain laws for an eavesdropper at a given point.
#[derive(Debug, Clone, Copy)]
pub struct EveLaws {
    pub link: LinkModel,
    pub source_eve: GainLaw,
    pub jammer_eve: GainLaw,
}

impl OutageModel {
    /// The model of `mission`, whose link model is `link`, with the simulator's channel in
    /// `mode` (calibrates `beta0`).
    pub fn new(mission: &Mission, link: &LinkModel, mode: ChannelMode) -> OutageModel {
        OutageModel {
            link: *link,
            channel: Channel::new(mission, mode),
        }
    }

    /// The law of a link of squared 3-D distance `d2`.
    pub(crate) fn gain_law(&self, d2: f64) -> GainLaw {
        GainLaw::new(&self.channel, d2)
    }

    fn law_between(&self, q: Vec2, w: Vec2) -> GainLaw {
        self.gain_law(self.link.squared_distance_at((q - w).norm()))
    }

    /// The destination links of UAVs at `q_s`, `q_j`.
    pub fn slot_laws(&self, q_s: Vec2, q_j: Vec2) -> SlotLaws {
        SlotLaws {
            link: self.link,
            source_destination: self.law_between(q_s, self.link.destination),
            jammer_destination: self.law_between(q_j, self.link.destination),
        }
    }

    /// The eavesdropper links for a true eavesdropper at `w_e`.
    pub fn eve_laws_at(&self, q_s: Vec2, q_j: Vec2, w_e: Vec2) -> EveLaws {
        EveLaws {
            link: self.link,
            source_eve: self.law_between(q_s, w_e),
            jammer_eve: self.law_between(q_j, w_e),
        }
    }

    /// The worst-eavesdropper bounds of every disc for UAVs at `q_s`, `q_j`.
    pub fn worst_eve(&self, q_s: Vec2, q_j: Vec2) -> WorstEves {
        WorstEves::new(&self.link, &self.channel, q_s, q_j)
    }

    /// `P(C_E > rate)` of any eavesdropper, each uniform in its disc (as the simulator draws
    /// them; independent, so `1 - prod_k (1 - p_k)`), each disc by a product rule: 15-point
    /// Kronrod in the radius (weight `r`), `DISC_ANGLE_NODES` trapezoidal angles.
    pub fn eve_outage_uniform(&self, scheme: Scheme, s: &SlotDesign, rate: f64) -> f64 {
        self.eve_outage_uniform_with(scheme, s, rate, 1, DISC_ANGLE_NODES)
    }

    /// [`OutageModel::eve_outage_uniform`] with `radial_panels` 15-point panels and `angles`
    /// angular nodes (for convergence checks).
    pub fn eve_outage_uniform_with(
        &self,
        scheme: Scheme,
        s: &SlotDesign,
        rate: f64,
        radial_panels: usize,
        angles: usize,
    ) -> f64 {
        any_eve_outage(
            self.link
                .eves
                .iter()
                .map(|disc| self.disc_outage_uniform(disc, scheme, s, rate, radial_panels, angles)),
        )
    }

    /// [`OutageModel::eve_outage_uniform_with`] for the eavesdropper of one disc.
    fn disc_outage_uniform(
        &self,
        disc: &EveDisc,
        scheme: Scheme,
        s: &SlotDesign,
        rate: f64,
        radial_panels: usize,
        angles: usize,
    ) -> f64 {
        let r_e = disc.radius;
        if r_e <= 0.0 {
            return self
                .eve_laws_at(s.q_s, s.q_j, disc.estimate)
                .outage(scheme, s.p_s, s.p_j, rate);
        }
        let mut total = 0.0;
        let panel = r_e / radial_panels as f64;
        for k in 0..radial_panels {
            for (r, w) in kronrod_nodes(k as f64 * panel, (k + 1) as f64 * panel) {
                for m in 0..angles {
                    let phi = 2.0 * std::f64::consts::PI * m as f64 / angles as f64;
                    let w_e = disc.estimate + Vec2::new(phi.cos(), phi.sin()) * r;
                    let p = self
                        .eve_laws_at(s.q_s, s.q_j, w_e)
                        .outage(scheme, s.p_s, s.p_j, rate);
                    total += w * r * p;
                }
            }
        }
        // Weights: (2 pi / angles) per angle over the disc area pi R_E^2.
        (total * 2.0 / (angles as f64 * r_e * r_e)).clamp(0.0, 1.0)
    }
}

impl SlotLaws {
    /// Connection outage `P(C_M < rate)` (rate in bits/s/Hz).
    pub fn connection_outage(
        &self,
        scheme: Scheme,
        p_s: f64,
        p_j: f64,
        zeta: f64,
        rate: f64,
    ) -> f64 {
        let (sd, jd) = (&self.source_destination, &self.jammer_destination);
        if sd.is_discrete() && jd.is_discrete() {
            return discrete_probability(sd, jd, |x, y| {
                self.link.main_rate_from_gains(scheme, p_s, p_j, zeta, x, y) < rate
            });
        }
        let t = self
            .link
            .main_outage_threshold(scheme, p_s, p_j, zeta, rate);
        affine_probability(
            &self.source_destination,
            &self.jammer_destination,
            t.base,
            t.slope,
            Side::Below,
        )
    }

    /// The rate quantile `inf {R : P(C_M <= R) >= eps}` (bits/s/Hz): a codeword rate with
    /// connection outage at most `eps`. FUJ and WoJ: the link-model rate at the S-D gain
    /// quantile (so cache [`GainLaw::quantile`] per position); GJT: Brent's method on the
    /// ratio's CDF between 0 and that interference-free rate.
    pub fn connection_rate_quantile(
        &self,
        scheme: Scheme,
        p_s: f64,
        p_j: f64,
        zeta: f64,
        eps: f64,
    ) -> f64 {
        let sd = &self.source_destination;
        let jd = &self.jammer_destination;
        let rate = |h_sd: f64, h_jd: f64| {
            self.link
                .main_rate_from_gains(scheme, p_s, p_j, zeta, h_sd, h_jd)
        };
        if zeta * p_s <= 0.0 {
            return 0.0;
        }
        if !scheme.jamming_hits_destination() || zeta * p_j <= 0.0 {
            return rate(sd.quantile(eps), 0.0);
        }
        if sd.is_discrete() && jd.is_discrete() {
            let mut atoms: Vec<(f64, f64)> = atom_pairs(sd, jd)
                .into_iter()
                .map(|(x, y, w)| (rate(x, y), w))
                .collect();
            return discrete_quantile(&mut atoms, eps);
        }
        // C_M < R iff h_SD < base (1 + rho h_JD): rho = slope / base, the same at every R.
        let t = self.link.main_outage_threshold(scheme, p_s, p_j, zeta, 1.0);
        rate(self.interfered_gain_quantile(t.slope / t.base, eps), 0.0)
    }

    /// `inf {w : P(h_SD / (1 + rho h_JD) <= w) >= eps}` (a gain), continuous laws. GJT's
    /// connection quantile is the interference-free link-model rate at this gain with
    /// `rho = zeta P_J / N0`: it depends on the powers only through `rho`, so a planner can
    /// tabulate it per position against `log rho` and interpolate.
    pub(crate) fn interfered_gain_quantile(&self, rho: f64, eps: f64) -> f64 {
        let (sd, jd) = (&self.source_destination, &self.jammer_destination);
        if eps <= 0.0 {
            return 0.0;
        }
        // W <= h_SD: the S-D quantile is an upper starting point.
        let g = |log_w: f64| {
            let w = log_w.exp();
            affine_probability(sd, jd, w, w * rho, Side::Below) - eps
        };
        log_root_increasing(g, sd.quantile(eps).ln())
    }

    /// EH outage `P(E_H < Psi_H)` at the link model's threshold `Psi_H`.
    pub fn eh_outage(&self, scheme: Scheme, p_s: f64, p_j: f64, zeta: f64) -> f64 {
        self.harvest_below(scheme, p_s, p_j, zeta, self.link.eh_threshold_mw)
    }

    /// `P(E_H < harvested_mw)`.
    pub fn harvest_below(
        &self,
        scheme: Scheme,
        p_s: f64,
        p_j: f64,
        zeta: f64,
        harvested_mw: f64,
    ) -> f64 {
        let (sd, jd) = (&self.source_destination, &self.jammer_destination);
        if sd.is_discrete() && jd.is_discrete() {
            return discrete_probability(sd, jd, |x, y| {
                self.link.harvested_from_gains(scheme, p_s, p_j, zeta, x, y) < harvested_mw
            });
        }
        let t = self
            .link
            .harvest_outage_threshold(scheme, p_s, p_j, zeta, harvested_mw);
        self.received_below(t.source_mw, t.jammer_mw, t.needed_mw)
    }

    /// `P(u h_SD + v h_JD < s)` for weights `u, v >= 0` (mW).
    fn received_below(&self, u: f64, v: f64, s: f64) -> f64 {
        let (sd, jd) = (&self.source_destination, &self.jammer_destination);
        if s == f64::INFINITY {
            1.0
        } else if u <= 0.0 && v <= 0.0 {
            f64::from(0.0 < s)
        } else if u <= 0.0 {
            jd.below(s / v)
        } else {
            affine_probability(sd, jd, s / u, -v / u, Side::Below)
        }
    }

    /// `inf {s : P(P_S h_SD + P_J h_JD <= s) >= eps}` (mW; the jammer's term where it
    /// transmits): with it, `zeta <= 1 - Psi_H / (eta (s + N0))` gives an EH outage of at most
    /// `eps`.
    pub fn received_power_quantile_mw(&self, scheme: Scheme, p_s: f64, p_j: f64, eps: f64) -> f64 {
        let t = self
            .link
            .harvest_outage_threshold(scheme, p_s, p_j, 0.0, 0.0);
        let (u, v) = (t.source_mw, t.jammer_mw);
        let (sd, jd) = (&self.source_destination, &self.jammer_destination);
        if v <= 0.0 || u <= 0.0 {
            let (w, law) = if v <= 0.0 { (u, sd) } else { (v, jd) };
            return w * law.quantile(eps);
        }
        if sd.is_discrete() && jd.is_discrete() {
            let mut atoms: Vec<(f64, f64)> = atom_pairs(sd, jd)
                .into_iter()
                .map(|(x, y, w)| (u * x + v * y, w))
                .collect();
            return discrete_quantile(&mut atoms, eps);
        }
        if eps <= 0.0 {
            return 0.0;
        }
        if eps >= 1.0 {
            return f64::INFINITY;
        }
        // The sum is at least its source term: start the bracket at that term's quantile.
        let start = (u * sd.quantile(eps)).max(f64::MIN_POSITIVE);
        let g = |log_s: f64| self.received_below(u, v, log_s.exp()) - eps;
        log_root_increasing(g, start.ln())
    }
}

impl EveLaws {
    /// Secrecy outage `P(C_E > rate)` for this eavesdropper.
    pub fn outage(&self, scheme: Scheme, p_s: f64, p_j: f64, rate: f64) -> f64 {
        let (se, je) = (&self.source_eve, &self.jammer_eve);
        if se.is_discrete() && je.is_discrete() {
            return discrete_probability(se, je, |x, y| {
                self.link.eve_rate_from_gains(scheme, p_s, p_j, x, y) > rate
            });
        }
        let t = self.link.eve_outage_threshold(scheme, p_s, p_j, rate);
        affine_probability(
            &self.source_eve,
            &self.jammer_eve,
            t.base,
            t.slope,
            Side::Above,
        )
    }

    /// `inf {R >= 0 : P(C_E > R) <= eps}` (bits/s/Hz), the quantile of `C_E` at `1 - eps`.
    pub fn rate_quantile(&self, scheme: Scheme, p_s: f64, p_j: f64, eps: f64) -> f64 {
        secrecy_threshold(
            &self.link,
            scheme,
            (p_s, p_j),
            (std::slice::from_ref(&self.source_eve), &self.jammer_eve),
            |r| self.outage(scheme, p_s, p_j, r),
            eps,
        )
    }
}

/// The probability that at least one of independent eavesdroppers leaks, from each one's
/// probability: `1 - prod_k (1 - p_k)`; one eavesdropper's own probability, unchanged.
pub fn any_eve_outage(probabilities: impl IntoIterator<Item = f64>) -> f64 {
    let mut it = probabilities.into_iter();
    let first = it.next().expect("at least one eavesdropper");
    let mut none = 1.0 - first;
    let mut several = false;
    for p in it {
        none *= 1.0 - p;
        several = true;
    }
    if several {
        (1.0 - none).clamp(0.0, 1.0)
    } else {
        first
    }
}

/// The worst-point bounds of every eavesdropper's disc ([`WorstEve`], one per disc): the
/// secrecy outage of a slot is at most [`WorstEves::outage`] wherever each eavesdropper is in
/// its disc (independent channels, non-colluding).
#[derive(Debug, Clone)]
pub struct WorstEves {
    /// The first disc's bound, then the others' (no allocation with one eavesdropper).
    first: WorstEve,
    more: Vec<WorstEve>,
}

impl WorstEves {
    pub fn new(link: &LinkModel, channel: &Channel, q_s: Vec2, q_j: Vec2) -> WorstEves {
        let of = |disc: &EveDisc| WorstEve::of_disc(link, disc, channel, q_s, q_j);
        WorstEves {
            first: of(&link.eves[0]),
            more: link.eves[1..].iter().map(of).collect(),
        }
    }

    /// Every disc's bound, in the mission's order.
    pub fn discs(&self) -> impl Iterator<Item = &WorstEve> {
        std::iter::once(&self.first).chain(&self.more)
    }

    /// The bound on `P(max_k C_E_k > rate)`: `1 - prod_k (1 - bound_k)`.
    pub fn outage(&self, scheme: Scheme, p_s: f64, p_j: f64, rate: f64) -> WorstOutage {
        let first = self.first.outage(scheme, p_s, p_j, rate);
        if self.more.is_empty() {
            return first;
        }
        let each: Vec<WorstOutage> = self
            .discs()
            .map(|w| w.outage(scheme, p_s, p_j, rate))
            .collect();
        WorstOutage {
            probability: any_eve_outage(each.iter().map(|o| o.probability)),
            at_nearest_farthest_corner: each.iter().all(|o| o.at_nearest_farthest_corner),
        }
    }

    /// `inf {R >= 0 : bound(R) <= eps}` (bits/s/Hz): a threshold with secrecy outage at most
    /// `eps` wherever the eavesdroppers are in their discs. With several discs, the root of
    /// `eps - outage(R)` below the largest single-disc threshold at `eps / K` (where the union
    /// bound already gives `eps`).
    pub fn rate_quantile(&self, scheme: Scheme, p_s: f64, p_j: f64, eps: f64) -> f64 {
        if self.more.is_empty() {
            return self.first.rate_quantile(scheme, p_s, p_j, eps);
        }
        let outage = |r: f64| self.outage(scheme, p_s, p_j, r).probability;
        if outage(0.0) <= eps {
            return 0.0;
        }
        let share = eps / (1 + self.more.len()) as f64;
        let hi = self
            .discs()
            .map(|w| w.rate_quantile(scheme, p_s, p_j, share))
            .fold(0.0, f64::max);
        if !hi.is_finite() {
            return hi;
        }
        increasing_root(|r| eps - outage(r), hi)
    }
}

/// The worst eavesdropper of one disc: S-E components at the nearest, J-E components at the
/// farthest distance, and the LoS weights' ranges over the disc (see the module docs).
#[derive(Debug, Clone, Copy)]
pub struct WorstEve {
    pub link: LinkModel,
    /// S-E law at the nearest distance with the largest LoS weight of the disc, `P_LoS(nearest)`.
    pub source_eve: GainLaw,
    /// J-E law at the farthest distance with the smallest LoS weight, `P_LoS(farthest)`.
    pub jammer_eve: GainLaw,
    /// `P_LoS` of S-E over the disc: (farthest point, nearest point).
    pub source_los_range: (f64, f64),
    /// `P_LoS` of J-E over the disc: (farthest point, nearest point).
    pub(crate) jammer_los_range: (f64, f64),
}

/// The worst-point bound at one rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorstOutage {
    /// An upper bound on `P(C_E > rate)` at every point of the disc.
    pub probability: f64,
    /// Whether the maximum is at the corner (nearest LoS weight for S-E, farthest for J-E),
    /// i.e. the bound is the outage of the virtual eavesdropper nearest S and farthest from J.
    pub at_nearest_farthest_corner: bool,
}

impl WorstEve {
    /// The bound of the (first) eavesdropper's disc.
    pub fn new(link: &LinkModel, channel: &Channel, q_s: Vec2, q_j: Vec2) -> WorstEve {
        WorstEve::of_disc(link, &link.eves[0], channel, q_s, q_j)
    }

    /// The bound of the eavesdropper of `disc`.
    pub fn of_disc(
        link: &LinkModel,
        disc: &EveDisc,
        channel: &Channel,
        q_s: Vec2,
        q_j: Vec2,
    ) -> WorstEve {
        let (near_s, far_j) = disc.worst_case_distances(q_s, q_j);
        let far_s = disc.farthest_from(q_s);
        let near_j = ((q_j - disc.estimate).norm() - disc.radius).max(0.0);
        let d2 = |r: f64| link.squared_distance_at(r);
        let p = |r: f64| channel.los_probability_at(d2(r));
        WorstEve {
            link: *link,
            source_eve: GainLaw::new(channel, d2(near_s)),
            jammer_eve: GainLaw::new(channel, d2(far_j)),
            source_los_range: (p(far_s), p(near_s)),
            jammer_los_range: (p(far_j), p(near_j)),
        }
    }

    /// The bound on `P(C_E > rate)` over the disc: the maximum over the four corners of the
    /// LoS-weight box of the bilinear form in the component pairs' outages.
    pub fn outage(&self, scheme: Scheme, p_s: f64, p_j: f64, rate: f64) -> WorstOutage {
        let t = self.link.eve_outage_threshold(scheme, p_s, p_j, rate);
        let [sl, sn] = self.source_eve.components;
        let [jl, jn] = self.jammer_eve.components;
        let pair = |x: &Component, y: &Component| {
            if x.is_point() && y.is_point() {
                // Point masses: the forward formula, so that the steps sit exactly at the
                // rates `rate_quantile` returns.
                let r = self
                    .link
                    .eve_rate_from_gains(scheme, p_s, p_j, x.scale, y.scale);
                return f64::from(r > rate);
            }
            let x1 = Component { weight: 1.0, ..*x };
            let y1 = Component { weight: 1.0, ..*y };
            pair_probability(&x1, &y1, t.base, t.slope, Side::Above)
        };
        let jam = t.slope > 0.0;
        let (o_ll, o_ln) = (pair(&sl, &jl), if jam { pair(&sl, &jn) } else { 0.0 });
        let (o_nl, o_nn) = (pair(&sn, &jl), if jam { pair(&sn, &jn) } else { 0.0 });
        let value = |ps: f64, pj: f64| {
            if jam {
                ps * (pj * o_ll + (1.0 - pj) * o_ln) + (1.0 - ps) * (pj * o_nl + (1.0 - pj) * o_nn)
            } else {
                ps * o_ll + (1.0 - ps) * o_nl
            }
        };
        let (s_far, s_near) = self.source_los_range;
        let (j_far, j_near) = self.jammer_los_range;
        let natural = value(s_near, j_far);
        let others = [
            value(s_near, j_near),
            value(s_far, j_far),
            value(s_far, j_near),
        ];
        let worst_other = others.into_iter().fold(f64::NEG_INFINITY, f64::max);
        WorstOutage {
            probability: natural.max(worst_other).clamp(0.0, 1.0),
            at_nearest_farthest_corner: natural >= worst_other - CORNER_TIE_TOLERANCE,
        }
    }

    /// `inf {R >= 0 : bound(R) <= eps}` (bits/s/Hz): a threshold `R_B - R_S` with secrecy
    /// outage at most `eps` at every point of the disc.
    pub fn rate_quantile(&self, scheme: Scheme, p_s: f64, p_j: f64, eps: f64) -> f64 {
        let corners = [self.source_los_range.0, self.source_los_range.1];
        let laws = corners.map(|p| GainLaw {
            components: [
                Component {
                    weight: p,
                    ..self.source_eve.components[0]
                },
                Component {
                    weight: 1.0 - p,
                    ..self.source_eve.components[1]
                },
            ],
        });
        secrecy_threshold(
            &self.link,
            scheme,
            (p_s, p_j),
            (&laws, &self.jammer_eve),
            |r| self.outage(scheme, p_s, p_j, r).probability,
            eps,
        )
    }
}

/// `inf {R >= 0 : outage(R) <= eps}` for a nonincreasing, right-continuous eavesdropper
/// outage. Discrete laws: the smallest rate of a pair of point masses that meets `eps` (the
/// outage steps there). Continuous: Brent's method on `[0, hi]`, where `hi` is the largest
/// no-jamming rate at the `1 - eps` quantile of the candidate S-E laws (jamming only lowers
/// `C_E`, so the outage at `hi` is at most `eps`).
fn secrecy_threshold(
    link: &LinkModel,
    scheme: Scheme,
    (p_s, p_j): (f64, f64),
    (source_laws, jammer_law): (&[GainLaw], &GainLaw),
    outage: impl Fn(f64) -> f64,
    eps: f64,
) -> f64 {
    if outage(0.0) <= eps {
        return 0.0;
    }
    let rate = |h_se: f64, h_je: f64| link.eve_rate_from_gains(scheme, p_s, p_j, h_se, h_je);
    if source_laws[0].is_discrete() && jammer_law.is_discrete() {
        let mut steps: Vec<f64> = source_laws[0]
            .components
            .iter()
            .flat_map(|x| {
                jammer_law
                    .components
                    .iter()
                    .map(move |y| rate(x.scale, y.scale))
            })
            .collect();
        steps.sort_by(f64::total_cmp);
        return steps
            .into_iter()
            .find(|&r| outage(r) <= eps)
            .unwrap_or(f64::INFINITY);
    }
    let hi = source_laws
        .iter()
        .map(|law| rate(law.upper_quantile(eps), 0.0))
        .fold(0.0, f64::max);
    let g = |r: f64| eps - outage(r);
    increasing_root(g, hi)
}

/// The root in `[0, hi]` of an increasing `g` with `g(0) < 0` (the bracket's top doubled while
/// `g(hi) < 0`, which only rounding can cause).
fn increasing_root(g: impl Fn(f64) -> f64, hi: f64) -> f64 {
    let mut hi = hi.max(RATE_TOLERANCE_BPS_HZ);
    let mut g_hi = g(hi);
    for _ in 0..BRACKET_STEPS {
        if g_hi >= 0.0 {
            break;
        }
        hi *= 2.0;
        g_hi = g(hi);
    }
    brent_root(&g, 0.0, hi, g(0.0), g_hi, RATE_TOLERANCE_BPS_HZ)
}
