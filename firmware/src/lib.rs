//! # rebound-firmware
//!
//! The deployment of the `rebound-shared` analyser beside the camera, written against
//! `embedded-hal` 1.x traits and a small line-stream trait of its own.
//!
//! - [`line`]: the camera's line stream ([`line::LineSource`]) and the checks for dropped and
//!   repeated lines;
//! - [`link`]: the bounded, prioritised queue of encoded records drained into a non-blocking serial
//!   writer;
//! - [`feeder`]: the vibratory feeder's drive frequency;
//! - [`panel`]: trigger input and status LED;
//! - [`pattern`]: a synthetic camera for bring-up, tests and the budget; [`placeholder`]:
//!   stand-ins for the board-specific drivers;
//! - [`deploy`]: the deployment the board image runs (types, configuration, static RAM);
//! - [`producer`]: the seam to the analyser, [`records`]: the shared record format on it,
//!   [`analyser_producer`]: the shared analyser behind the seam; [`station`]: the main-loop step tying it together.
#![no_std]
#![forbid(unsafe_code)]

pub mod analyser_producer;
pub mod deploy;
pub mod feeder;
pub mod line;
pub mod link;
mod log;
pub mod panel;
pub mod pattern;
pub mod placeholder;
pub mod producer;
pub mod records;
pub mod station;
