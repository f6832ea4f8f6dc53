//! Integration tests: one binary, a folder per domain.

mod sweep;
