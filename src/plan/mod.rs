//! The planner: from a mission to a design per scheme.
//!
//! - [`baseline`]: the initial point of MODEL.md section 6.
//! - [`Method`]: which planner runs.

pub mod baseline;
mod method;

pub use baseline::baseline;
pub use method::Method;
