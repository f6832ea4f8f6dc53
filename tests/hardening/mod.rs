//! Hardening: malformed input never panics and always gets a clear error.

mod corrupt_plans;
mod mission_fuzz;
