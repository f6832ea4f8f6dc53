//! The simulator: channel draws, `beta0` calibration, the fly-through, Monte Carlo.

mod calibration;
mod determinism;
mod draws;
mod feedback;
mod hand;
mod robustness;
mod stochastic;

use uavsim::mission::{Mission, Override};

/// The paper mission with `--set`-style overrides.
pub fn mission_with(sets: &[&str]) -> Mission {
    let overrides: Vec<Override> = sets
        .iter()
        .map(|s| Override::parse(s).expect("valid override"))
        .collect();
    Mission::load(None, &overrides).unwrap_or_else(|e| panic!("mission {sets:?}: {e}"))
}

/// Al-Hourani's LoS probability written out independently of `uavsim::channel`.
pub fn reference_los_probability(a: f64, b: f64, h: f64, d: f64) -> f64 {
    let theta_deg = (h / d).asin() * 180.0 / std::f64::consts::PI;
    1.0 / (1.0 + a * (-b * (theta_deg - a)).exp())
}

/// [`mission_with`] on an Al-Hourani preset environment plus more overrides.
pub fn mission_in(env: &str, more: &[&str]) -> Mission {
    let mut sets = vec![format!("channel.environment=\"{env}\"")];
    sets.extend(more.iter().map(|s| s.to_string()));
    mission_with(&sets.iter().map(String::as_str).collect::<Vec<_>>())
}
