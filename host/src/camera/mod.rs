//! The simulated camera: scenario, particle flights through the view, the renderer (frames and
//! ground truth) and the measurement lens.

pub mod frames;
pub mod ideal;
pub mod lens;
pub mod lens_batch;
pub mod optics;
pub mod population;
pub mod render;
pub mod scenario;
pub mod stand_in;
pub mod truth;

pub use population::{Population, populate};
pub use scenario::Scenario;
