//! `analyse bench lens`: the measurement lens over 1000 DEM drop starts (P1, both models), on all
//! cores: particles observed per second (flight, window rendering and the shared analyser).

use std::time::Instant;

use super::BenchError;
use crate::camera::lens::Lens;
use crate::camera::lens_batch::observe_batch;
use crate::dem::drop::{Impactor, VN_DEFAULT, VT_DEFAULT};
use crate::dem::material::ContactMaterial;
use crate::dem::shape::{ClumpMass, Model};
use crate::particle::resolve::resolve_shape;

pub const PARTICLES: u64 = 1000;

/// The figures of one model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LensRun {
    pub wall_s: f64,
    pub particles_per_s: f64,
    pub measured: usize,
    pub qualified: usize,
    /// Mean pixels of the window that follows a particle, and its frames.
    pub mean_window_px: f64,
    pub frames: u32,
}

/// `PARTICLES` drops of P1 with `model` through `lens`.
pub fn run(lens: &Lens, model: Model) -> Result<LensRun, BenchError> {
    let (shape, _) = resolve_shape("P1", model, ClumpMass::SumOfSpheres)?;
    let imp = Impactor::new(shape, ContactMaterial::default())?;
    let start = Instant::now();
    let r = observe_batch(lens, &imp, 1, 0..PARTICLES, VN_DEFAULT, VT_DEFAULT, &|| {});
    let wall = start.elapsed().as_secs_f64();
    Ok(LensRun {
        wall_s: wall,
        particles_per_s: PARTICLES as f64 / wall,
        measured: r.iter().filter(|x| x.measured.is_some()).count(),
        qualified: r
            .iter()
            .filter(|x| x.measured.as_ref().is_some_and(|m| m.qualified))
            .count(),
        mean_window_px: r
            .iter()
            .map(|x| f64::from(x.window.w * x.window.h))
            .sum::<f64>()
            / r.len() as f64,
        frames: r.first().map_or(0, |x| x.frames),
    })
}
