//! # rebound-firmware
//!
//! The deployment of the `rebound-shared` analyser beside the camera, written against
//! `embedded-hal` 1.x traits and a small line-stream trait of its own.
#![no_std]
#![forbid(unsafe_code)]
