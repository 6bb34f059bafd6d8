//! # rebound-shared
//!
//! The exact integer reference model of the rebound on-line analyser: the same code runs beside the
//! camera (the `firmware` crate) and inside the host tool (`analyse frames`), so a number measured on
//! the bench and a number measured in CI come from the same lines.
//!
//! Rules this crate keeps: `#![no_std]`, no `alloc`, capacities in the types (const generics), full
//! tables return errors or are counted, time is passed in, no floats per pixel.
//!
//! Unit tests that need `std` (collections, printing) live in `shared/unit_tests/` and are linked
//! in as child modules with `#[path]` under `cfg(test)`, so `src/` holds only the `no_std` library.
#![no_std]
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
