//! Monte Carlo robustness sweeps: plan and fly a mission over a grid of parameter values, on
//! one machine or as shards on a cluster's job arrays, with nothing lost on interruption.
//!
//! - [`spec`]: the sweep file (docs/sweep-format.md) and its validation.
//! - `grid`: the points (cartesian product, row-major), their seeds and missions.
//! - [`shard`]: `--shard K/N`, the points with `index mod N == K`.
//! - `evaluate`: one point: plan and fly every scheme, as rows of results.csv.
//! - `journal`: the append-only, fsynced record of finished points behind `--resume`.
//! - [`run`](mod@run): the parallel runner; [`merge`](mod@merge): combining shards; [`output`]: the files written;
//!   `manifest`: manifest.json and the sweep hash; `plots`: the figures.
//!
//! Determinism: a point's rows depend only on the sweep and the point index (seed
//! `splitmix64(seed ^ splitmix64(i)) >> 1`), results.csv holds no wall-clock value and is
//! sorted by point then scheme, so any thread count, any sharding followed by `merge`, and any
//! interruption followed by `--resume` give the same bytes.

pub(crate) mod evaluate;
pub(crate) mod grid;
pub(crate) mod journal;
pub(crate) mod manifest;
pub mod merge;
pub mod output;
pub(crate) mod plots;
pub mod run;
pub mod shard;
pub mod spec;

pub use merge::{merge, MergeReport};
pub use run::{run, RunOptions, RunReport};
pub use shard::Shard;
pub use spec::{Sweep, SweepSpec};
