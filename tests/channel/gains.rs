//! One link's gain law against the simulator's own draws (`Channel::draw_link`), five
//! environments, K = 0 and 10 dB; its quantiles, density and derivatives against its CDF.

use super::{environments, rng, stochastic, within_4_se, DRAWS};
use uavsim::channel::outage::{gain_quantile_with_slope, GainLaw};
use uavsim::channel::Channel;

/// Probability levels of the quantile checks.
const LEVELS: [f64; 7] = [0.005, 0.05, 0.2, 0.5, 0.8, 0.95, 0.995];
/// CDF points as fractions of the LoS scale `beta0 d2^(-alpha/2)` (the NLoS bulk is near
/// kappa = 0.01 of it).
const FRACTIONS: [f64; 7] = [0.002, 0.01, 0.03, 0.3, 0.8, 1.0, 1.6];
/// Horizontal distances of the links tested (the paper mission's H = 1.5: 75 and 27 degrees).
const RADII: [f64; 2] = [0.4, 3.0];

fn fraction(sample: &[f64], pred: impl Fn(f64) -> bool) -> f64 {
    sample.iter().filter(|&&g| pred(g)).count() as f64 / sample.len() as f64
}

fn draw_gains(ch: &Channel, d2: f64, tag: u64) -> Vec<f64> {
    let mut rng = rng(tag);
    let (p_los, path) = (ch.los_probability_at(d2), ch.path_gain(d2));
    (0..DRAWS)
        .map(|_| ch.draw_link(p_los, path, &mut rng).gain)
        .collect()
}

#[test]
fn gain_cdf_and_quantiles_match_the_simulators_draws() {
    let mut checks = 0;
    for k_db in [0.0, 10.0] {
        for (e, (name, m)) in environments(k_db).into_iter().enumerate() {
            let ch = stochastic(&m);
            let h = m.geometry.altitude;
            for (i, r) in RADII.into_iter().enumerate() {
                let d2 = r * r + h * h;
                let law = GainLaw::new(&ch, d2);
                let sample = draw_gains(&ch, d2, 1000 + 10 * e as u64 + i as u64);
                let c_los = ch.gain(true, ch.path_gain(d2), 1.0);
                for f in FRACTIONS {
                    let x = f * c_los;
                    let (emp, exact) = (fraction(&sample, |g| g <= x), law.cdf(x));
                    assert!(
                        within_4_se(emp, exact, DRAWS),
                        "{name} K={k_db} dB r={r}: P(h <= {f} c_L) = {exact}, drawn {emp}"
                    );
                    checks += 1;
                }
                for p in LEVELS {
                    let q = law.quantile(p);
                    assert!(
                        (law.cdf(q) - p).abs() < 1e-12,
                        "{name}: cdf(quantile({p})) = {}",
                        law.cdf(q)
                    );
                    let emp = fraction(&sample, |g| g <= q);
                    assert!(
                        within_4_se(emp, p, DRAWS),
                        "{name} K={k_db} dB r={r}: quantile({p}) = {q}, drawn share below {emp}"
                    );
                    checks += 1;
                }
            }
        }
    }
    assert_eq!(checks, 2 * 5 * 2 * (FRACTIONS.len() + LEVELS.len()));
}

#[test]
fn tail_quantiles_keep_their_relative_accuracy() {
    for k_db in [0.0, 10.0] {
        let (_, m) = &environments(k_db)[1];
        let ch = stochastic(m);
        let law = GainLaw::new(&ch, 2.0);
        for q in [1e-12, 1e-6, 1e-3] {
            let x = law.upper_quantile(q);
            assert!(
                (law.ccdf(x) / q - 1.0).abs() < 1e-9,
                "upper {q}: {}",
                law.ccdf(x)
            );
            let y = law.quantile(q);
            assert!(
                (law.cdf(y) / q - 1.0).abs() < 1e-9,
                "lower {q}: {}",
                law.cdf(y)
            );
        }
    }
}

#[test]
fn density_is_the_derivative_of_the_cdf() {
    for k_db in [0.0, 10.0] {
        for (name, m) in environments(k_db) {
            let ch = stochastic(&m);
            let law = GainLaw::new(&ch, 3.0);
            for p in [0.01, 0.3, 0.7, 0.99] {
                let x = law.quantile(p);
                let dx = 1e-6 * x;
                let slope = (law.cdf(x + dx) - law.cdf(x - dx)) / (2.0 * dx);
                let rel = (law.pdf(x) - slope).abs() / law.pdf(x);
                assert!(rel < 1e-6, "{name} K={k_db}: pdf {} vs {slope}", law.pdf(x));
            }
        }
    }
}

#[test]
fn quantile_slope_in_distance_matches_finite_differences() {
    for k_db in [0.0, 10.0] {
        for (name, m) in environments(k_db) {
            let ch = stochastic(&m);
            for d2 in [2.5, 6.0, 14.0] {
                let dd = 1e-5 * d2;
                let slope_los =
                    (ch.los_probability_at(d2 + dd) - ch.los_probability_at(d2 - dd)) / (2.0 * dd);
                // P_LoS near 1 (suburban overhead) leaves the difference quotient at rounding
                // level: an absolute term.
                let err_los = (ch.los_probability_slope_at(d2) - slope_los).abs();
                assert!(
                    err_los < 1e-6 * slope_los.abs() + 1e-9,
                    "{name} d2={d2}: P_LoS slope {} vs {slope_los}",
                    ch.los_probability_slope_at(d2)
                );
                for p in [0.02, 0.5, 0.9] {
                    let (q, slope) = gain_quantile_with_slope(&ch, d2, p);
                    let up = GainLaw::new(&ch, d2 + dd).quantile(p);
                    let down = GainLaw::new(&ch, d2 - dd).quantile(p);
                    let fd = (up - down) / (2.0 * dd);
                    assert!(
                        (slope - fd).abs() <= 1e-5 * fd.abs() + 1e-9 * q,
                        "{name} K={k_db} d2={d2} p={p}: slope {slope} vs {fd}"
                    );
                }
            }
        }
    }
}
