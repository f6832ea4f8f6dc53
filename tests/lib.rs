//! The integration tests: one binary, one folder per domain.

mod fly;
