//! The library side of `analyse bench`: what each benchmark times and counts, returned as figures
//! for the command line to print.

pub mod callgrind;
pub mod dem;
pub mod diagnose;
pub mod feeder;
pub mod firmware;
pub mod frames;
pub mod frontend;
pub mod lens;
pub mod render;
pub mod shape;
pub mod tracker;

use crate::analysis::frames::FramesError;
use crate::camera::scenario::ScenarioError;
use crate::dem::material::MaterialError;
use crate::diagnose::DiagnoseError;
use crate::file_error::FileError;
use crate::image::ImageError;
use crate::particle::ParticleError;
use crate::simulation::SimulationError;

/// A benchmark that could not run.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error(transparent)]
    Particle(#[from] ParticleError),
    #[error(transparent)]
    Material(#[from] MaterialError),
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error(transparent)]
    Simulation(#[from] SimulationError),
    #[error(transparent)]
    Diagnose(#[from] DiagnoseError),
    #[error(transparent)]
    Image(#[from] ImageError),
    #[error(transparent)]
    Frames(#[from] FramesError),
    #[error(transparent)]
    Output(#[from] crate::analysis::output::OutputError),
    #[error("thread pool: {0}")]
    ThreadPool(#[from] rayon::ThreadPoolBuildError),
    #[error(transparent)]
    File(#[from] FileError),
    #[error("dense frames: {0}")]
    Dense(String),
}
