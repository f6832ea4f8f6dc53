//! The scenarios of the follow-up literature (docs/model.md, "The harvester" and "Several
//! eavesdroppers"): a non-linear (logistic) harvester at D and several eavesdroppers, checked
//! through plan, fly, the bound and the mission format.

mod eavesdroppers;
mod harvester;
