//! uavsim's integration tests: one binary, one folder per domain.

mod bound;
mod channel;
mod cluster;
mod figures;
mod fly;
mod foundation;
mod hardening;
mod planner;
mod record;
mod reliability;
mod scenarios;
mod support;
mod sweep;
