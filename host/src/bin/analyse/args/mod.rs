//! Flags shared by several commands, declared once.

pub mod model;
pub mod out;
pub mod progress;
pub mod provenance;
pub mod report;
pub mod shard;
