//! Hardening: malformed input never panics and always gets a clear error.

mod mission_fuzz;
