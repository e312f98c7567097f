//! Criterion benchmarks of the workspace's hot paths; see `benches/`.
