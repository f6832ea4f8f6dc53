//! uavsim's integration tests: one binary, one folder per domain.

mod foundation;
mod hardening;
mod record;
