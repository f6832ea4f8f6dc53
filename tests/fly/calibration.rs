//! The `beta0` calibration: the mean large-scale gain at unit distance over the area of
//! interest (UAV uniform in the zone, ground node at D) equals beta_bar.

use super::{mission_in, mission_with, reference_los_probability};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use uavsim::channel::{calibrate, Channel, ChannelMode, CALIBRATION_SAMPLES};
use uavsim::mission::Mission;

/// `E[P_LoS + kappa (1 - P_LoS)]` over a UAV uniform in the zone disc, by composite Simpson
/// quadrature of the radial integral `int_0^R f(r) 2 r / R^2 dr` (independent of the
/// Monte Carlo and of `uavsim::channel`).
fn quadrature_mean_factor(m: &Mission) -> f64 {
    let (a, b) = (m.channel.los_a, m.channel.los_b);
    let kappa = 10f64.powf(-m.channel.nlos_excess_db / 10.0);
    let h = m.geometry.altitude;
    let big_r = m.geometry.zone_radius;
    let f = |r: f64| {
        let p = reference_los_probability(a, b, h, (r * r + h * h).sqrt());
        (p + kappa * (1.0 - p)) * 2.0 * r / (big_r * big_r)
    };
    let n = 20_000;
    let dr = big_r / n as f64;
    let mut s = f(0.0) + f(big_r);
    for i in 1..n {
        s += f(i as f64 * dr) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * dr / 3.0
}

fn environments() -> Vec<Mission> {
    vec![
        mission_with(&[]),
        mission_in("suburban", &[]),
        mission_in("dense-urban", &["channel.nlos_excess_db=10.0"]),
        mission_in("high-rise", &["channel.nlos_excess_db=30.0"]),
        mission_with(&["geometry.altitude=2.0", "geometry.zone_radius=4.0"]),
    ]
}

#[test]
fn calibrated_beta0_matches_the_quadrature_within_its_monte_carlo_error() {
    for m in environments() {
        let ch = Channel::new(&m, ChannelMode::Stochastic);
        let cal = ch.calibration.expect("stochastic mode calibrates");
        assert_eq!(cal.samples, CALIBRATION_SAMPLES);
        assert_eq!(cal.seed, m.simulation.seed);
        assert_eq!(ch.beta0, cal.beta0);
        let exact = quadrature_mean_factor(&m);
        let err = cal.mean_excess_factor_std_error;
        assert!(err > 0.0 && err < 0.01 * exact, "std error {err}");
        assert!(
            (cal.mean_excess_factor - exact).abs() <= 5.0 * err,
            "{:?}: MC mean factor {} vs quadrature {exact} (std error {err})",
            m.channel.environment,
            cal.mean_excess_factor
        );
        // beta0 * E[...] = beta_bar.
        assert!((ch.beta0 * cal.mean_excess_factor - m.beta_bar()).abs() < 1e-12);
        // NLoS loses power, so beta0 must make up for it.
        assert!(ch.beta0 > m.beta_bar());
    }
}

#[test]
fn empirical_mean_gain_over_the_area_is_beta_bar_with_an_independent_sample() {
    let samples = 1_000_000;
    for m in environments() {
        let ch = Channel::new(&m, ChannelMode::Stochastic);
        let cal = ch.calibration.unwrap();
        let kappa = m.nlos_kappa();
        let h = m.geometry.altitude;
        let big_r = m.geometry.zone_radius;
        // A different seed from the calibration's, and the test's own position sampler.
        let mut rng = ChaCha8Rng::seed_from_u64(m.simulation.seed + 977);
        let (mut sum, mut sum_sq) = (0.0, 0.0);
        for _ in 0..samples {
            let r = big_r * rng.random::<f64>().sqrt();
            let d2 = r * r + h * h;
            let los = ch.draw_los(ch.los_probability_at(d2), &mut rng);
            let g = ch.beta0 * if los { 1.0 } else { kappa };
            sum += g;
            sum_sq += g * g;
        }
        let n = samples as f64;
        let mean = sum / n;
        let se = ((sum_sq / n - mean * mean) / (n - 1.0)).sqrt();
        // The calibration's own error: beta0 carries the relative error of its mean factor,
        // and beta0 * E = beta_bar.
        let se_cal = m.beta_bar() * cal.mean_excess_factor_std_error / cal.mean_excess_factor;
        let tol = 5.0 * (se * se + se_cal * se_cal).sqrt();
        assert!(
            (mean - m.beta_bar()).abs() <= tol,
            "{:?}: empirical mean gain {mean} vs beta_bar {} (tolerance {tol})",
            m.channel.environment,
            m.beta_bar()
        );
        // Tight enough to see a wrong area weighting or a missing kappa (errors of 10% and
        // more); the calibration's own 1e5 samples dominate it in the high-rise case, where
        // P_LoS averages 0.09 over this zone.
        assert!(
            tol < 0.03 * m.beta_bar(),
            "{:?}: tolerance {tol} too loose to catch a bug",
            m.channel.environment
        );
    }
}

#[test]
fn calibration_is_seeded_and_average_mode_uses_beta_bar() {
    let m = mission_with(&[]);
    let a = calibrate(&m, 20_000, 5);
    let b = calibrate(&m, 20_000, 5);
    let c = calibrate(&m, 20_000, 6);
    assert_eq!(a, b);
    assert_ne!(a.beta0, c.beta0);
    assert!((a.beta0 - c.beta0).abs() < 10.0 * a.beta0 * a.mean_excess_factor_std_error);
    let avg = Channel::new(&m, ChannelMode::Average);
    assert_eq!(avg.beta0, m.beta_bar());
    assert_eq!(avg.kappa, 1.0);
    assert!(avg.calibration.is_none());
    // Without NLoS loss the calibration is exact whatever the positions.
    let flat = mission_with(&["channel.nlos_excess_db=0.0"]);
    let ch = Channel::new(&flat, ChannelMode::Stochastic);
    assert!((ch.beta0 - flat.beta_bar()).abs() < 1e-12);
}
