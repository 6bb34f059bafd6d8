//! One module per command: its flags (`Args`) and its `run`.

pub mod bench;
pub mod demo;
pub mod diagnose;
pub mod feeder;
pub mod frames;
pub mod merge;
pub mod records;
pub mod render;
pub mod shape;
pub mod simulate;
