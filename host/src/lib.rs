//! # rebound-host
//!
//! The host side of rebound: everything the `analyse` command does lives here as a library; the
//! binary in `src/bin/analyse/` only parses arguments, calls it and prints. Physics is in SI units
//! inside; conversions happen only at I/O.
//!
//! Layers, bottom first; a module imports only from the layers below it:
//! 1. [`dem`]: particle-wall impacts (bodies, shapes, contact laws, drops, flights). It imports no
//!    other module of this crate.
//! 2. [`experiment`] (the paper's set-up), [`collisions`] (the `collisions.csv` format),
//!    [`file_error`] (a file that could not be read or written) and [`report`] (statistics,
//!    Table 4, trends, plots): the vocabulary of every layer above.
//! 3. [`particle`] (real particles as DEM bodies), [`effects`] (the unmodelled effects) and
//!    [`analysis`] (measured data through the shared analyser).
//! 4. [`camera`]: how a simulated impact is observed (ideal, statistical stand-in, rendered).
//! 5. [`simulation`]: drop batches with effects and an observation, to collisions.csv.
//! 6. [`diagnose`] (the sim-to-real gap) and [`feeder`] (feeder-rate tuning).
//!
//! Beside them: [`limits`] (the size limit of every input, checked before allocating; a leaf),
//! [`image`] (frame files), [`synthetic`] (frames with known truth for demos, benches
//! and tests) and [`bench`] (what `analyse bench` times and counts).

pub mod analysis;
pub mod bench;
pub mod camera;
pub mod collisions;
pub mod columns;
pub mod dem;
pub mod diagnose;
pub mod effects;
pub mod experiment;
pub mod feeder;
pub mod file_error;
pub mod image;
pub mod limits;
pub mod particle;
pub mod report;
pub mod simulation;
pub mod synthetic;
