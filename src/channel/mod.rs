//! The simulator's channel (docs/model.md section 7): probabilistic LoS/NLoS from the elevation
//! angle, NLoS excess loss, small-scale fading and the calibration of `beta0`.
//!
//! For a UAV at squared 3-D distance `d2 = r^2 + H^2` from a ground node:
//! - elevation `theta = asin(H / d)` in degrees, `P_LoS = 1 / (1 + a exp(-b (theta - a)))`
//!   (Al-Hourani et al.; `a`, `b` from the mission's `[channel]`, presets resolved there);
//! - the link is LoS with probability `P_LoS`, else NLoS with excess loss `kappa <= 1`;
//! - small-scale power `|g|^2` of unit mean: Rician with factor `K` on LoS links
//!   (`g = sqrt(K/(K+1)) + sqrt(1/(K+1)) CN(0, 1)`), Rayleigh on NLoS links
//!   (`|g|^2 ~ Exp(1)`), or none (`|g|^2 = 1`);
//! - realised power gain `beta0 * (1 if LoS else kappa) * d2^(-alpha/2) * |g|^2`.
//!
//! `beta0` is calibrated once per mission so that the mean large-scale gain at unit distance
//! over the area of interest equals the planner's `beta_bar`:
//! `beta0 * E[P_LoS + kappa (1 - P_LoS)] = beta_bar`, the expectation over a UAV uniform in the
//! permitted zone (radius R_tilde around D) at altitude H above a ground node at D. The
//! expectation is a seeded Monte Carlo mean over [`CALIBRATION_SAMPLES`] positions (the paper's
//! "averaged over 1e5 channel realisations"), drawn from the mission's seed on the reserved
//! stream `CALIBRATION_STREAM`, so `beta0` is a property of the mission.
//!
//! [`ChannelMode::Average`] is the deterministic mean channel: `kappa = 1`, no fading,
//! `beta0 = beta_bar`, every link reported LoS; its gains are exactly the link model's mean
//! gains, which is what the robustness guarantee is checked against.
//!
//! The exact distributions of these draws (CDFs, quantiles, outage probabilities of rates and
//! harvested power) are in [`outage`], built on [`marcum`] (docs/outage.md).

pub mod marcum;
pub mod outage;
mod quadrature;

use crate::mission::{db_to_linear, Mission, SmallScale};
use crate::named::display_by_name;
use clap::ValueEnum;
use rand::rngs::ChaCha8Rng;
use rand::{Rng, RngExt, SeedableRng};
use rand_distr::{Exp1, StandardNormal, UnitDisc};
use serde::{Deserialize, Serialize};

/// Number of positions in the Monte Carlo mean that calibrates `beta0` (the paper's 1e5).
pub const CALIBRATION_SAMPLES: usize = 100_000;

/// The ChaCha8 stream of the mission seed reserved for the `beta0` calibration; Monte Carlo
/// runs use the streams `0..runs`, which never reach it.
pub(crate) const CALIBRATION_STREAM: u64 = u64::MAX;

/// How the simulator draws channels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, ValueEnum)]
#[serde(rename_all = "kebab-case")]
#[value(rename_all = "kebab-case")]
pub enum ChannelMode {
    /// Probabilistic LoS/NLoS with excess loss and small-scale fading (the default).
    Stochastic,
    /// The mean channel: `kappa = 1`, no fading, `beta0 = beta_bar`.
    Average,
}

display_by_name!(ChannelMode);

/// Elevation angle `asin(H / d)` in degrees of a UAV at altitude `altitude` and 3-D distance
/// `distance` from a ground node.
pub(crate) fn elevation_deg(altitude: f64, distance: f64) -> f64 {
    (altitude / distance).min(1.0).asin().to_degrees()
}

/// Al-Hourani's LoS probability `1 / (1 + a exp(-b (theta - a)))`, theta in degrees.
pub(crate) fn los_probability(los_a: f64, los_b: f64, theta_deg: f64) -> f64 {
    1.0 / (1.0 + los_a * (-los_b * (theta_deg - los_a)).exp())
}

/// The result of the `beta0` calibration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// Calibrated gain at unit distance `beta0 = beta_bar / mean_excess_factor`.
    pub beta0: f64,
    /// Monte Carlo mean of `P_LoS + kappa (1 - P_LoS)` over the area of interest.
    pub mean_excess_factor: f64,
    /// Standard error of that mean.
    pub mean_excess_factor_std_error: f64,
    pub samples: usize,
    /// The seed the positions were drawn from (stream `CALIBRATION_STREAM`).
    pub seed: u64,
}

/// Calibrate `beta0` for `mission` with `samples` positions drawn from `seed`.
pub fn calibrate(mission: &Mission, samples: usize, seed: u64) -> Calibration {
    let c = &mission.channel;
    let kappa = mission.nlos_kappa();
    let h = mission.geometry.altitude;
    let radius = mission.geometry.zone_radius;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(CALIBRATION_STREAM);
    let (mut sum, mut sum_sq) = (0.0, 0.0);
    for _ in 0..samples {
        let [x, y]: [f64; 2] = rng.sample(UnitDisc);
        let r = radius * x.hypot(y);
        let theta = elevation_deg(h, r.hypot(h));
        let p = los_probability(c.los_a, c.los_b, theta);
        let f = p + kappa * (1.0 - p);
        sum += f;
        sum_sq += f * f;
    }
    let n = samples as f64;
    let mean = sum / n;
    let var = ((sum_sq - n * mean * mean) / (n - 1.0)).max(0.0);
    Calibration {
        beta0: mission.beta_bar() / mean,
        mean_excess_factor: mean,
        mean_excess_factor_std_error: (var / n).sqrt(),
        samples,
        seed,
    }
}

/// One realised link: its power gain and whether it was LoS.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkDraw {
    pub gain: f64,
    pub los: bool,
}

/// The channel of one mission in one mode: everything needed to draw realised gains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Channel {
    pub mode: ChannelMode,
    pub altitude: f64,
    pub path_loss_exponent: f64,
    pub los_a: f64,
    pub los_b: f64,
    /// NLoS excess loss (linear); 1 in average mode.
    pub kappa: f64,
    /// Rician factor K (linear).
    pub(crate) rician_k: f64,
    /// Small-scale fading; `None` in average mode.
    pub small_scale: SmallScale,
    /// Gain at unit distance: calibrated in stochastic mode, `beta_bar` in average mode.
    pub beta0: f64,
    /// The calibration (stochastic mode only).
    pub calibration: Option<Calibration>,
    /// Rician LoS amplitude `sqrt(K/(K+1))` and per-component scatter deviation
    /// `sqrt(1/(2(K+1)))`.
    rician_los_amplitude: f64,
    rician_scatter_std: f64,
    /// `k = 2 alpha` where `alpha` is a multiple of 1/2 in `(0, MAX_CLOSED_FORM_EXPONENT]`.
    quarter_power: Option<u32>,
}

/// The largest path-loss exponent whose path gain [`Channel::path_gain`] computes in closed
/// form.
pub const MAX_CLOSED_FORM_EXPONENT: f64 = 8.0;

/// `k = 2 alpha` when `alpha` is a positive multiple of 1/2 up to
/// [`MAX_CLOSED_FORM_EXPONENT`].
fn quarter_power_of(alpha: f64) -> Option<u32> {
    let k = 2.0 * alpha;
    (k == k.round() && k >= 1.0 && alpha <= MAX_CLOSED_FORM_EXPONENT).then_some(k as u32)
}

/// `d2^(k/4)` from `d2^(k div 4)`, `sqrt(d2)` and `sqrt(sqrt(d2))`.
#[inline]
fn d2_to_quarter_power(d2: f64, k: u32) -> f64 {
    let whole = match k / 4 {
        0 => 1.0,
        1 => d2,
        n => d2.powi(n as i32),
    };
    match k % 4 {
        0 => whole,
        1 => whole * d2.sqrt().sqrt(),
        2 => whole * d2.sqrt(),
        _ => {
            let root = d2.sqrt();
            whole * root * root.sqrt()
        }
    }
}

impl Channel {
    /// The channel of `mission` in `mode`; stochastic mode calibrates `beta0` with
    /// [`CALIBRATION_SAMPLES`] positions from the mission's seed.
    pub fn new(mission: &Mission, mode: ChannelMode) -> Channel {
        let c = &mission.channel;
        let rician_k = db_to_linear(c.rician_k_db);
        let (kappa, small_scale, beta0, calibration) = match mode {
            ChannelMode::Stochastic => {
                let cal = calibrate(mission, CALIBRATION_SAMPLES, mission.simulation.seed);
                (mission.nlos_kappa(), c.small_scale, cal.beta0, Some(cal))
            }
            ChannelMode::Average => (1.0, SmallScale::None, mission.beta_bar(), None),
        };
        Channel {
            mode,
            altitude: mission.geometry.altitude,
            path_loss_exponent: mission.link.path_loss_exponent,
            los_a: c.los_a,
            los_b: c.los_b,
            kappa,
            rician_k,
            small_scale,
            beta0,
            calibration,
            rician_los_amplitude: (rician_k / (rician_k + 1.0)).sqrt(),
            rician_scatter_std: (0.5 / (rician_k + 1.0)).sqrt(),
            // The average channel's gains are the link model's mean gains to the bit.
            quarter_power: match mode {
                ChannelMode::Stochastic => quarter_power_of(mission.link.path_loss_exponent),
                ChannelMode::Average => None,
            },
        }
    }

    /// Distance-dependent part of the gain, `d2^(-alpha/2)` (as in the link model). Where
    /// `alpha` is a multiple of 1/2 up to [`MAX_CLOSED_FORM_EXPONENT`] (the paper's 2.5, and
    /// 2, 3, 4) it is `d2^(-k/4)`, `k = 2 alpha`, in closed form from `d2`, `sqrt(d2)` and
    /// `sqrt(sqrt(d2))`: within a few ulps of `powf` and several times cheaper (the simulator
    /// evaluates it twice per slot and run). Other exponents, and the average channel (whose
    /// gains are the link model's mean gains exactly), use `powf`.
    #[inline]
    pub fn path_gain(&self, d2: f64) -> f64 {
        match self.quarter_power {
            Some(k) => 1.0 / d2_to_quarter_power(d2, k),
            None => d2.powf(-0.5 * self.path_loss_exponent),
        }
    }

    /// [`Channel::path_gain`] of every squared distance in `d2`, into `out` (of the same
    /// length): one loop per exponent form, which the compiler vectorises.
    #[inline]
    pub fn path_gains(&self, d2: &[f64], out: &mut [f64]) {
        let pairs = out.iter_mut().zip(d2);
        match self.quarter_power {
            Some(k) => pairs.for_each(|(o, &d2)| *o = 1.0 / d2_to_quarter_power(d2, k)),
            None => pairs.for_each(|(o, &d2)| *o = self.path_gain(d2)),
        }
    }

    /// `P_LoS` of a link of squared 3-D distance `d2`; 1 in average mode.
    pub fn los_probability_at(&self, d2: f64) -> f64 {
        match self.mode {
            ChannelMode::Average => 1.0,
            ChannelMode::Stochastic => los_probability(
                self.los_a,
                self.los_b,
                elevation_deg(self.altitude, d2.sqrt()),
            ),
        }
    }

    /// Derivative of [`Channel::los_probability_at`] with respect to `d2`: with
    /// `theta = asin(H / sqrt(d2))` in degrees, `dP/dtheta = b P (1 - P)` and
    /// `dtheta/dd2 = -(180/pi) H / (2 d2 sqrt(d2 - H^2))`; 0 in average mode, infinite
    /// directly overhead (`d2 = H^2`).
    pub fn los_probability_slope_at(&self, d2: f64) -> f64 {
        match self.mode {
            ChannelMode::Average => 0.0,
            ChannelMode::Stochastic => {
                let p = self.los_probability_at(d2);
                let h = self.altitude;
                let dtheta_dd2 =
                    -(180.0 / std::f64::consts::PI) * h / (2.0 * d2 * (d2 - h * h).sqrt());
                self.los_b * p * (1.0 - p) * dtheta_dd2
            }
        }
    }

    /// Draw LoS (true) with probability `p_los` (one uniform draw); no draw in average mode.
    pub fn draw_los<R: Rng + ?Sized>(&self, p_los: f64, rng: &mut R) -> bool {
        match self.mode {
            ChannelMode::Average => true,
            ChannelMode::Stochastic => rng.random::<f64>() < p_los,
        }
    }

    /// Draw the small-scale power `|g|^2` (unit mean) of a LoS or NLoS link.
    pub fn draw_fading_power<R: Rng + ?Sized>(&self, los: bool, rng: &mut R) -> f64 {
        match self.small_scale {
            SmallScale::None => 1.0,
            SmallScale::Rician if los => {
                let x: f64 = rng.sample(StandardNormal);
                let y: f64 = rng.sample(StandardNormal);
                let re = self.rician_los_amplitude + self.rician_scatter_std * x;
                let im = self.rician_scatter_std * y;
                re * re + im * im
            }
            SmallScale::Rician => rng.sample(Exp1),
        }
    }

    /// The realised gain `beta0 * (1 if LoS else kappa) * path_gain * |g|^2`.
    pub fn gain(&self, los: bool, path_gain: f64, fading_power: f64) -> f64 {
        let excess = if los { 1.0 } else { self.kappa };
        self.beta0 * excess * path_gain * fading_power
    }

    /// Draw one link with LoS probability `p_los` and distance part `path_gain`.
    pub fn draw_link<R: Rng + ?Sized>(&self, p_los: f64, path_gain: f64, rng: &mut R) -> LinkDraw {
        let los = self.draw_los(p_los, rng);
        self.draw_link_given_los(los, path_gain, rng)
    }

    /// [`Channel::draw_link`] at squared 3-D distance `d2` (path gain `path_gain`, as
    /// [`Channel::path_gain`] gives it), the LoS decision read off `table` ([`LosTable`]): the
    /// same draws and the same decision as `draw_link(los_probability_at(d2), path_gain, rng)`,
    /// at the cost of a lookup.
    #[inline]
    pub fn draw_link_at<R: Rng + ?Sized>(
        &self,
        table: &LosTable,
        d2: f64,
        path_gain: f64,
        rng: &mut R,
    ) -> LinkDraw {
        let los = match self.mode {
            ChannelMode::Average => true,
            ChannelMode::Stochastic => {
                table.is_los(rng.random::<f64>(), d2, |d2| self.los_probability_at(d2))
            }
        };
        self.draw_link_given_los(los, path_gain, rng)
    }

    /// The fading draw and the gain of a link whose LoS state is drawn.
    fn draw_link_given_los<R: Rng + ?Sized>(
        &self,
        los: bool,
        path_gain: f64,
        rng: &mut R,
    ) -> LinkDraw {
        let fading = self.draw_fading_power(los, rng);
        LinkDraw {
            gain: self.gain(los, path_gain, fading),
            los,
        }
    }

    /// The [`LosTable`] of this channel for squared distances up to `d2_max`.
    pub fn los_table(&self, d2_max: f64) -> LosTable {
        LosTable::new(self.altitude * self.altitude, d2_max, |d2| {
            self.los_probability_at(d2)
        })
    }
}

/// Cells of a [`LosTable`].
const LOS_TABLE_CELLS: usize = 2048;

/// How far (in probability) a uniform must clear a cell's bracket before the table decides
/// alone: many orders above libm's rounding of `P_LoS`, so a decision read off the table is
/// the one the exact comparison makes.
const LOS_TABLE_CLEARANCE: f64 = 1e-12;

/// Exact LoS decisions `u < P_LoS(d2)` without evaluating `P_LoS` (an `asin` and an `exp`) in
/// most draws. `P_LoS` is non-increasing in `d2` (the elevation falls with distance), so on a
/// grid `d2_0 < d2_1 < ...` a `d2` in cell `[d2_k, d2_k+1]` has
/// `P_LoS(d2_k+1) <= P_LoS(d2) <= P_LoS(d2_k)`: a uniform below the lower end (by
/// `LOS_TABLE_CLEARANCE`) is LoS, one above the upper end is NLoS, and only a uniform
/// inside the bracket (about one draw in `LOS_TABLE_CELLS`) or a `d2` off the grid computes
/// `P_LoS` itself. The decision is therefore the exact comparison's, draw for draw.
#[derive(Debug, Clone, PartialEq)]
pub struct LosTable {
    d2_first: f64,
    cells_per_d2: f64,
    /// `P_LoS` at the grid's nodes (one more than the cells).
    p_los: Vec<f64>,
}

impl LosTable {
    /// The table of `p_los` on `[d2_first, d2_last]`.
    fn new(d2_first: f64, d2_last: f64, p_los: impl Fn(f64) -> f64) -> LosTable {
        let d2_last = d2_last.max(d2_first * (1.0 + f64::EPSILON) + f64::MIN_POSITIVE);
        let step = (d2_last - d2_first) / LOS_TABLE_CELLS as f64;
        LosTable {
            d2_first,
            cells_per_d2: 1.0 / step,
            p_los: (0..=LOS_TABLE_CELLS)
                .map(|k| p_los(d2_first + k as f64 * step))
                .collect(),
        }
    }

    /// Whether the uniform `u` is below `P_LoS(d2)`; `p_los` computes it where the table
    /// cannot tell.
    #[inline]
    pub fn is_los(&self, u: f64, d2: f64, p_los: impl Fn(f64) -> f64) -> bool {
        let x = (d2 - self.d2_first) * self.cells_per_d2;
        // `x >= 0` is false for NaN too; the cell's upper node must exist.
        if x >= 0.0 && x < LOS_TABLE_CELLS as f64 {
            let k = x as usize;
            let (upper, lower) = (self.p_los[k], self.p_los[k + 1]);
            if u < lower - LOS_TABLE_CLEARANCE {
                return true;
            }
            if u >= upper + LOS_TABLE_CLEARANCE {
                return false;
            }
        }
        u < p_los(d2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn los_probability_at_theta_equal_a_is_one_over_one_plus_a() {
        let (a, b) = (9.61, 0.16);
        assert!((los_probability(a, b, a) - 1.0 / (1.0 + a)).abs() < 1e-15);
        assert!(los_probability(a, b, 90.0) > los_probability(a, b, 30.0));
    }

    #[test]
    fn los_table_decides_as_the_exact_comparison() {
        let p = |d2: f64| los_probability(9.61, 0.16, elevation_deg(1.0, d2.sqrt()));
        let table = LosTable::new(1.0, 40.0, p);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (fallbacks, mut on_grid) = (std::cell::Cell::new(0usize), 0usize);
        let counted = |d2: f64| {
            fallbacks.set(fallbacks.get() + 1);
            p(d2)
        };
        for i in 0..200_000 {
            // On the nodes, inside the grid, and off it (d2 up to 50).
            let d2 = if i % 97 == 0 {
                1.0 + (i % 2049) as f64 * 39.0 / 2048.0
            } else {
                1.0 + 49.0 * rng.random::<f64>()
            };
            let u: f64 = rng.random();
            let before = fallbacks.get();
            assert_eq!(table.is_los(u, d2, counted), u < p(d2), "d2 {d2} u {u}");
            if d2 < 40.0 {
                on_grid += 1;
            } else {
                assert_eq!(
                    fallbacks.get(),
                    before + 1,
                    "off the grid, P_LoS is computed"
                );
            }
        }
        let off_grid = 200_000 - on_grid;
        // On the grid the exact P_LoS is rare: about one draw per cell count.
        assert!(
            fallbacks.get() - off_grid < on_grid / 200,
            "{} fallbacks on {on_grid} draws on the grid",
            fallbacks.get() - off_grid
        );
    }

    #[test]
    fn closed_form_path_gain_is_powf_within_a_few_ulps() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        for k in 1..=16u32 {
            let alpha = 0.5 * k as f64;
            assert_eq!(quarter_power_of(alpha), Some(k));
            for _ in 0..10_000 {
                let d2 = 1e-2 + 1e3 * rng.random::<f64>();
                let (exact, closed) = (d2.powf(-0.5 * alpha), 1.0 / d2_to_quarter_power(d2, k));
                assert!(
                    ((closed - exact) / exact).abs() < 8.0 * f64::EPSILON,
                    "alpha {alpha} d2 {d2}: {closed} against {exact}"
                );
            }
        }
        assert_eq!(quarter_power_of(2.7), None);
        assert_eq!(quarter_power_of(8.5), None);
        assert_eq!(quarter_power_of(0.0), None);
    }

    #[test]
    fn elevation_is_ninety_degrees_overhead() {
        assert!((elevation_deg(1.5, 1.5) - 90.0).abs() < 1e-12);
        assert!((elevation_deg(1.0, 2.0) - 30.0).abs() < 1e-12);
    }
}
