//! The scenarios of the follow-up literature (docs/model.md, "The harvester"): a non-linear
//! (logistic) harvester at D, checked through plan, fly and the mission format.

mod harvester;
