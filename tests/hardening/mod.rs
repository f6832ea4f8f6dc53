//! Hardening: malformed input never panics and always gets a clear error; interrupted runs
//! leave no partial file and resume to the same files; every kind of output path is written
//! safely, and a closed stdout ends the program quietly.

mod corrupt_parts;
mod corrupt_plans;
mod interrupt;
mod mission_fuzz;
mod outputs;
mod resume_plan;
mod solver_failure;
