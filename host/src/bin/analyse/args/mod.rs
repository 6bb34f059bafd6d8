//! Flags shared by several commands, declared once.

pub mod model;
pub mod out;
pub mod report;
