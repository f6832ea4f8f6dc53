//! Shards: `--shard K/N` (0-based, `0 <= K < N`) takes the points whose index `i` has
//! `i mod N == K`. The N shards partition the grid, each is deterministic, and the points of a
//! shard are spread over the grid (so shards take about equally long when cost varies along a
//! parameter). `$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT` (with `--array=0-(N-1)`) and a
//! Kubernetes Indexed Job's `$JOB_COMPLETION_INDEX/<completions>` pass straight in.

use crate::error::InputError;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Largest shard count accepted.
pub(crate) const MAX_SHARDS: usize = 1_000_000;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// The whole sweep.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Parse `K/N`.
    pub fn parse(text: &str) -> Result<Shard, InputError> {
        let err = |rule: &str| InputError::new("--shard", "K/N", text, rule);
        let (k, n) = text
            .split_once('/')
            .ok_or_else(|| err("must be K/N, e.g. 0/4 (0-based K, K < N)"))?;
        let k: usize = k
            .trim()
            .parse()
            .map_err(|_| err("K must be a whole number >= 0"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| err("N must be a whole number >= 1"))?;
        if n == 0 || n > MAX_SHARDS {
            return Err(err(&format!("N must be from 1 to {MAX_SHARDS}")));
        }
        if k >= n {
            return Err(err("K is 0-based, so it must be < N"));
        }
        Ok(Shard { index: k, count: n })
    }

    /// Whether point `index` belongs to this shard.
    pub fn contains(self, index: usize) -> bool {
        index % self.count == self.index
    }

    /// The point indices of this shard among `total` points.
    pub fn points(self, total: usize) -> impl Iterator<Item = usize> {
        (self.index..total).step_by(self.count)
    }

    pub fn is_whole(self) -> bool {
        self.count == 1
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_points() {
        let total = 23;
        let mut seen = vec![0; total];
        for k in 0..5 {
            let s = Shard::parse(&format!("{k}/5")).unwrap();
            for i in s.points(total) {
                assert!(s.contains(i));
                seen[i] += 1;
            }
        }
        assert!(seen.iter().all(|&c| c == 1));
    }

    #[test]
    fn bad_shards_are_refused() {
        for bad in ["3", "4/4", "-1/4", "a/4", "0/0", "1/x"] {
            let e = Shard::parse(bad).unwrap_err();
            assert_eq!(e.value, bad);
        }
        assert_eq!(
            Shard::parse(" 2 / 3 ").unwrap(),
            Shard { index: 2, count: 3 }
        );
    }
}
