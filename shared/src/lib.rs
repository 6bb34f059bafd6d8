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
//!
//! Floats. The few float operations (the equivalent ellipse once per blob, the impact angle once
//! per impact) use `libm`, not an approximate maths crate. micromath 2.1.0 was a dependency and was
//! dropped unused after a measurement against libm 0.2.16 on what this crate computes (a scratch
//! program outside the repository, 2026-12-18, micromath's `F32Ext` trait methods called
//! explicitly): on 61,200 rasterised ellipses with semi-axes 3-7 px (minor 1.5 px up to the major,
//! 0-177 deg in 3 deg steps, 4 sub-pixel centres) its `sqrt` is off by up to 6.1 % relative (2.0 %
//! mean over all positive f32), its `hypot` by up to 6.1 %, its `atan2` by up to 0.16 deg. Put into
//! [`Blob::features`] they change the output of 99.6 % of those blobs, by up to 0.45 px in an
//! axis (115 steps of 1/256 px), 0.082 deg in the orientation (82 millidegrees) and 0.29 in the
//! aspect; in the impact angle (`|vt|`, `|vn|` up to 20 px/frame) 99.3 % of values change, by up
//! to 0.16 deg. Every float result here is a reported number, so no use of it keeps the outputs
//! bit-identical, and libm's cost at blob rate is small even on a Cortex-M4F.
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
