//! Synthetic camera frames with known truth, for the demo, the benchmarks and the tests.

pub mod blobs;
pub mod bounces;
