//! docs/results.md (in progress).
