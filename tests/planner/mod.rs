//! The planner: Algorithm 1 and its blocks (src/plan/). Property tests over random feasible
//! designs of several missions, an independent solver for the conic blocks, the loop and the
//! `uavsim plan` command.

mod algorithm;
mod cli;
pub(crate) mod common;
mod eh_aware;
mod independent;
mod joint;
mod power;
mod surrogates;
mod yardstick;
