//! # rebound-host
//!
//! The host side of rebound: everything the `analyse` command does lives here as a library (one
//! module per capability); the binary in `src/bin/analyse/` only parses arguments and prints.
//! Physics is in SI units inside; conversions happen only at I/O.

pub mod analysis;
pub mod camera;
pub mod collisions;
pub mod dem;
pub mod diagnose;
pub mod feeder;
pub mod frames;
pub mod frontend;
pub mod image;
pub mod record_stream;
pub mod records;
pub mod report;
pub mod shape;
pub mod stats;
pub mod synthetic;
pub mod synthetic_frames;
