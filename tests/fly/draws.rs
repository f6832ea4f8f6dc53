//! Statistical tests of the channel draws and of the eavesdropper positions, with bounds of 5
//! standard errors: a seeded test that a correct implementation passes, and a wrong
//! distribution (radians for degrees, a missing factor 1/2 in the Rician scatter, K in dB taken
//! as linear, uniform radius instead of uniform area) fails by many times the bound.

use super::{mission_in, mission_with, reference_los_probability};
use rand::rngs::ChaCha8Rng;
use rand::SeedableRng;
use uavsim::channel::{Channel, ChannelMode};
use uavsim::sim::flight::{draw_eve_position, run_rng};

#[test]
fn los_frequency_matches_p_los_at_fixed_elevations() {
    for env in ["suburban", "urban", "dense-urban", "high-rise"] {
        let m = mission_in(env, &[]);
        let ch = Channel::new(&m, ChannelMode::Stochastic);
        let h = m.geometry.altitude;
        let mut rng = ChaCha8Rng::seed_from_u64(31);
        for theta_deg in [5.0f64, 15.0, 25.0, 40.0, 60.0, 80.0, 89.0] {
            let d = h / theta_deg.to_radians().sin();
            let p_ref = reference_los_probability(m.channel.los_a, m.channel.los_b, h, d);
            let p = ch.los_probability_at(d * d);
            assert!(
                (p - p_ref).abs() < 1e-12,
                "{env} at {theta_deg} deg: {p} vs {p_ref}"
            );
            let n = 100_000;
            let hits = (0..n).filter(|_| ch.draw_los(p, &mut rng)).count();
            let freq = hits as f64 / n as f64;
            let sigma = (p_ref * (1.0 - p_ref) / n as f64).sqrt();
            // 5 sigma, plus 5 counts for the Poisson tail of a rare outcome (P_LoS near 0 or 1).
            assert!(
                (freq - p_ref).abs() <= 5.0 * sigma + 5.0 / n as f64,
                "{env} at {theta_deg} deg: LoS frequency {freq} vs P_LoS {p_ref} (sigma {sigma})"
            );
        }
    }
}

/// Draw `n` small-scale powers of a LoS (Rician) or NLoS (Rayleigh) link.
fn fading_sample(k_db: f64, los: bool, n: usize, seed: u64) -> Vec<f64> {
    let m = mission_with(&[&format!("channel.rician_k_db={k_db}")]);
    let ch = Channel::new(&m, ChannelMode::Stochastic);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| ch.draw_fading_power(los, &mut rng))
        .collect()
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// Rician K from the first two moments of the power, `K = s / (m1 - s)`,
/// `s = sqrt(2 m1^2 - m2)`.
fn k_from_moments(x: &[f64]) -> f64 {
    let m1 = mean(x);
    let m2 = x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64;
    let s = (2.0 * m1 * m1 - m2).max(0.0).sqrt();
    s / (m1 - s)
}

#[test]
fn rician_power_has_unit_mean_and_its_k_is_recovered_from_moments() {
    let n = 1_000_000;
    for k_db in [10.0, 6.0, 0.0] {
        let k = 10f64.powf(k_db / 10.0);
        let x = fading_sample(k_db, true, n, 7);
        // Var |g|^2 = (1 + 2K) / (1 + K)^2 for unit mean power.
        let se = ((1.0 + 2.0 * k) / ((1.0 + k) * (1.0 + k)) / n as f64).sqrt();
        let m1 = mean(&x);
        assert!(
            (m1 - 1.0).abs() <= 5.0 * se,
            "K = {k_db} dB: mean {m1} (se {se})"
        );
        // K from moments, with its spread from 25 batches.
        let batches: Vec<f64> = x.chunks(n / 25).map(k_from_moments).collect();
        let bm = mean(&batches);
        let bsd = (batches.iter().map(|v| (v - bm) * (v - bm)).sum::<f64>() / 24.0).sqrt();
        let k_hat = k_from_moments(&x);
        let tol = 5.0 * bsd / 25f64.sqrt();
        assert!(
            (k_hat - k).abs() <= tol,
            "K = {k_db} dB = {k}: recovered {k_hat} (tolerance {tol})"
        );
        assert!(
            tol < 0.2 * k.max(1.0),
            "tolerance {tol} too loose for K = {k}"
        );
    }
}

#[test]
fn rayleigh_power_is_unit_exponential() {
    let n = 1_000_000;
    let x = fading_sample(10.0, false, n, 8);
    let m1 = mean(&x);
    let m2 = x.iter().map(|v| v * v).sum::<f64>() / n as f64;
    // Exp(1): mean 1 (variance 1), second moment 2 (variance of X^2 is 24 - 4 = 20).
    assert!((m1 - 1.0).abs() <= 5.0 / (n as f64).sqrt(), "mean {m1}");
    assert!(
        (m2 - 2.0).abs() <= 5.0 * (20.0 / n as f64).sqrt(),
        "second moment {m2}"
    );
    // P(X > 1) = 1/e.
    let p = (-1.0f64).exp();
    let tail = x.iter().filter(|&&v| v > 1.0).count() as f64 / n as f64;
    assert!(
        (tail - p).abs() <= 5.0 * (p * (1.0 - p) / n as f64).sqrt(),
        "tail {tail}"
    );
}

#[test]
fn no_small_scale_fading_and_average_mode_give_unit_power() {
    let m = mission_with(&["channel.small_scale=\"none\""]);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let ch = Channel::new(&m, ChannelMode::Stochastic);
    assert!((0..100).all(|i| ch.draw_fading_power(i % 2 == 0, &mut rng) == 1.0));
    let avg = Channel::new(&mission_with(&[]), ChannelMode::Average);
    assert!((0..100).all(|i| avg.draw_fading_power(i % 2 == 0, &mut rng) == 1.0));
    assert!((0..100).all(|_| avg.draw_los(0.0, &mut rng)));
}

#[test]
fn eavesdroppers_are_uniform_in_the_disc() {
    let m = mission_with(&[]);
    let link = m.link_model();
    let n = 200_000;
    let (mut inner, mut right, mut upper) = (0, 0, 0);
    for run in 0..n {
        let e = draw_eve_position(&link, &mut run_rng(3, run));
        let off = e - link.eves[0].estimate;
        assert!(off.norm() <= link.eves[0].radius * (1.0 + 1e-12));
        inner += (off.norm() <= 0.5 * link.eves[0].radius) as usize;
        right += (off.x > 0.0) as usize;
        upper += (off.y > 0.0) as usize;
    }
    let bound = |p: f64| 5.0 * (p * (1.0 - p) / n as f64).sqrt();
    let f = |c: usize| c as f64 / n as f64;
    // Uniform over the area: a quarter within half the radius (uniform radius would give 1/2).
    assert!((f(inner) - 0.25).abs() <= bound(0.25), "inner {}", f(inner));
    assert!((f(right) - 0.5).abs() <= bound(0.5), "right {}", f(right));
    assert!((f(upper) - 0.5).abs() <= bound(0.5), "upper {}", f(upper));
}
