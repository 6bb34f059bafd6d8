//! Drop batches of the paper's experiment with effects and an observation, to `collisions.csv` and
//! `summary.json`.

pub mod batch;
pub mod effects;
pub mod observed;
pub mod output;
pub mod rendered;
pub mod shape_set;

use crate::dem::material::MaterialError;
use crate::dem::shape::ShapeError;

/// A batch that cannot be simulated, with what was wrong.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimulationError {
    #[error(transparent)]
    Shape(#[from] ShapeError),
    #[error(transparent)]
    Material(#[from] MaterialError),
    #[error("the shape set is empty")]
    EmptySet,
}
