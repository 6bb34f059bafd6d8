//! The library side of `analyse bench`: what the benchmarks time and count.

pub mod frontend;
