//! The certified gaps of the eh-aware plans with the default search (what `uavsim bound`
//! prints): GJT within 5 % and FUJ, WoJ within 0.5 % on the paper mission and four variants,
//! the eavesdropper near D among them (docs/bound.md, section 7).

use super::common::mission;
use uavsim::bound::{default_options, gap, scheme_bound};
use uavsim::mission::Method;
use uavsim::plan::{plan_schemes, Planning};
use uavsim::Scheme;

/// The largest certified gap allowed per scheme.
fn allowed_gap(scheme: Scheme) -> f64 {
    match scheme {
        Scheme::Gjt => 0.05,
        Scheme::Fuj | Scheme::Woj => 0.005,
    }
}

#[test]
fn certified_gaps_are_within_their_targets_on_five_missions() {
    let missions: [(&str, &[&str]); 5] = [
        ("paper", &[]),
        ("eve at [0.8, 0]", &["geometry.eve_estimate=[0.8, 0.0]"]),
        ("R_E = 0.5", &["geometry.eve_radius=0.5"]),
        ("alpha = 3", &["link.path_loss_exponent=3.0"]),
        ("long", &["time.duration_s=2.5", "time.slots=125"]),
    ];
    let mut report = Vec::new();
    for (name, sets) in missions {
        let m = mission(sets);
        let planning = Planning::nominal(&m);
        for plan in plan_schemes(&m, Scheme::all(), Method::EhAware).unwrap() {
            let b = scheme_bound(&planning, plan.scheme, &default_options());
            let g = gap(b.upper_bound_bps_hz, plan.asr_bps_hz);
            let line = format!(
                "{name} {}: bound {:.4}, plan {:.4}, gap {:.2} % ({:.1} s)",
                plan.scheme,
                b.upper_bound_bps_hz,
                plan.asr_bps_hz,
                100.0 * g,
                b.seconds
            );
            assert!(g >= -1e-9, "the bound is below the plan: {line}");
            assert!(g <= allowed_gap(plan.scheme), "{line}");
            report.push(line);
        }
    }
    println!("{}", report.join("\n"));
}
