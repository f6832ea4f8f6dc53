//! Foundation: link model, audit, mission validation, the `check` command.

mod audit;
mod cli;
mod golden;
mod layout;
mod link;
mod messages;
mod names;
mod validation;

use uavsim::mission::{Mission, Override};

/// The paper mission with `--set`-style overrides.
pub fn paper_with(sets: &[&str]) -> Mission {
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    Mission::load(None, &overrides).unwrap()
}
