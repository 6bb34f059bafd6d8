//! Drop batches of the paper's experiment with effects and an observation, to `collisions.csv` and
//! `summary.json`.

pub mod batch;
pub mod effects;
pub mod output;
pub mod shape_set;
