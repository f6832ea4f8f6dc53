//! uavsim's integration tests: one binary, one folder per domain.

mod record;
