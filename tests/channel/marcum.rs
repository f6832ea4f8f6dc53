//! Marcum Q_1 against 50-digit values computed independently (Poisson mixture of gamma laws
//! in mpmath, checked against quadrature of the definition; tools/marcum_reference/).

use uavsim::channel::marcum::{marcum_q1, RicianPower};

const REFERENCE: &str = include_str!("marcum_reference.csv");
/// Relative accuracy reached over the whole table (both tails).
const RELATIVE_TOLERANCE: f64 = 1e-12;
/// Values below this are subnormal or nearly so: compared absolutely.
const SMALLEST_NORMAL_COMPARED: f64 = 1e-290;

fn rows() -> Vec<[f64; 4]> {
    REFERENCE
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect()
}

fn rel_err(got: f64, want: f64) -> f64 {
    if want.abs() < SMALLEST_NORMAL_COMPARED {
        (got - want).abs() / SMALLEST_NORMAL_COMPARED
    } else {
        (got - want).abs() / want.abs()
    }
}

#[test]
fn marcum_q_matches_the_high_precision_table_in_both_tails() {
    let rows = rows();
    assert!(rows.len() >= 70, "table has {} rows", rows.len());
    let mut worst = (0.0f64, [0.0; 4]);
    let mut far_tails = 0;
    for r in &rows {
        let [a, b, q, p] = *r;
        let m = marcum_q1(a, b);
        let e = rel_err(m.q, q).max(rel_err(m.p, p));
        if e > worst.0 {
            worst = (e, *r);
        }
        far_tails += usize::from(q.min(p) < 1e-30);
    }
    eprintln!(
        "Marcum Q_1: worst relative error {:.2e} over {} rows at {:?}",
        worst.0,
        rows.len(),
        worst.1
    );
    assert!(
        worst.0 <= RELATIVE_TOLERANCE,
        "worst relative error {:.3e} at (a, b, Q, P) = {:?}",
        worst.0,
        worst.1
    );
    assert!(far_tails >= 10, "only {far_tails} far-tail rows");
}

#[test]
fn rician_density_integrates_to_the_cdf() {
    // F(u2) - F(u1) = int f: trapezoid on a fine grid, K = 10 and 0 dB.
    for k in [10.0, 1.0] {
        let r = RicianPower::new(k);
        let (u1, u2, n) = (0.2, 2.5, 20_000);
        let h = (u2 - u1) / n as f64;
        let integral: f64 = (0..=n)
            .map(|i| {
                let w = if i == 0 || i == n { 0.5 } else { 1.0 };
                w * r.at(u1 + i as f64 * h).pdf
            })
            .sum::<f64>()
            * h;
        let diff = r.at(u2).cdf - r.at(u1).cdf;
        assert!(
            (integral - diff).abs() < 1e-8,
            "K = {k}: {integral} vs {diff}"
        );
    }
}

#[test]
fn upper_limit_bounds_the_tail() {
    for k in [0.0, 1.0, 10.0, 1e3] {
        let r = RicianPower::new(k);
        let tail = r.at(r.upper_limit()).ccdf;
        assert!(tail < 4.3e-18 && tail > 0.0, "K = {k}: {tail}");
    }
}
