//! # rebound-shared
//!
//! The exact integer reference model of the rebound on-line analyser: the same code runs beside the
//! camera (the `firmware` crate) and inside the host tool (`analyse frames`), so a number measured on
//! the bench and a number measured in CI come from the same lines.
//!
//! Rules this crate keeps: `no_std`, no `alloc`, capacities in the types (const generics), full
//! tables return errors or are counted, time is passed in, no floats per pixel.
//!
//! Tests. Unit tests sit at the bottom of the module they test, as an inline
//! `#[cfg(test)] mod tests { .. }`. Only the test build links `std`
//! (`#![cfg_attr(not(test), no_std)]`), so the tests may use `Vec`, `format!` and printing while
//! the library itself stays `no_std`; `cargo build --target thumbv7em-none-eabihf` is what checks
//! that claim (a host build links `std` anyway). Tests of the public API only live in
//! `shared/tests/integration/`. Failing proptest cases are kept in one place,
//! `shared/proptest-regressions/`: `<module>.txt` for the unit tests (proptest's default) and
//! `integration/<file>.txt` for the integration tests (set in `tests/integration/main.rs`).
#![cfg_attr(not(test), no_std)]
#![forbid(unsafe_code)]

pub mod blob;
pub mod features;
pub mod feeder;
pub mod frontend;
pub mod impact;
mod labeller;
pub mod record;
mod runs;
pub mod signals;
pub mod threshold;
pub mod track;

pub use blob::{BBox, Blob, BlobFeatures, BlobFlags, RawMoments};
pub use features::CentralMoments;
pub use frontend::{ConfigError, FrameSummary, FrontEnd, FrontEndConfig, RowError};
pub use threshold::{InitialThreshold, Polarity, PolarityMode, iterative_threshold};
pub mod analyser;
