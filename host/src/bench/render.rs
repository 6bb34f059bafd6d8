//! `analyse bench render`: full 384x384 frames of the default scenario with the release rate
//! raised to about 40 particles in view, rendered into memory on all cores.

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use super::BenchError;
use crate::camera::recording::render_all;
use crate::camera::sensor::Sensor;
use crate::camera::{Scenario, populate};

/// The benchmark's scenario: the paper's, 2000 frames, 640 releases per second.
pub fn scenario() -> Scenario {
    let mut sc = Scenario::jiang2019();
    sc.frames = 2000;
    sc.feeder.release_rate_hz = 640.0;
    sc
}

/// The figures of `analyse bench render`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderBench {
    pub particles: usize,
    pub mean_particles_in_view: f64,
    /// Flying the particles (not rendering).
    pub flight_s: f64,
    pub render_s: f64,
    pub frames_per_s: f64,
    /// Pixels below 400 per frame (that the frames are drawn at all).
    pub dark_pixels_per_frame: f64,
}

pub fn run(sc: &Scenario) -> Result<RenderBench, BenchError> {
    let t0 = Instant::now();
    let pop = populate(sc)?;
    let fly_s = t0.elapsed().as_secs_f64();
    let sensor = Sensor::new(&sc.camera, sc.seed);
    let in_view: usize = pop.particles.iter().map(|p| p.frames.len()).sum();
    let t1 = Instant::now();
    let dark = AtomicU64::new(0);
    render_all::<()>(&pop, &sensor, sc.camera.bit_depth, &|_, img| {
        let n = img.pixels.iter().filter(|&&v| v < 400).count() as u64;
        dark.fetch_add(n, Ordering::Relaxed);
        Ok(())
    })
    .ok();
    let wall = t1.elapsed().as_secs_f64();
    Ok(RenderBench {
        particles: pop.particles.len(),
        mean_particles_in_view: in_view as f64 / f64::from(sc.frames),
        flight_s: fly_s,
        render_s: wall,
        frames_per_s: f64::from(sc.frames) / wall,
        dark_pixels_per_frame: dark.into_inner() as f64 / f64::from(sc.frames),
    })
}
