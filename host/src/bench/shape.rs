//! `analyse bench shape`: the clustering's speed, a 400 x 400 px non-convex silhouette (ellipse
//! 380 x 270 px with a notch) to a 50-sphere clump.

use std::time::Instant;

use super::BenchError;
use crate::particle::mask::Mask;
use crate::particle::pipeline::{ShapeParams, from_silhouette};

pub const RUNS: usize = 5;
pub const IMAGE_PX: [usize; 2] = [400, 400];

/// The figures of `analyse bench shape`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeBench {
    pub spheres: usize,
    pub voxels: usize,
    pub median_s: f64,
    pub min_s: f64,
}

pub fn run() -> Result<ShapeBench, BenchError> {
    let mask = Mask::from_fn(400, 400, |x, y| {
        let (u, v) = (x - 200.0, y - 200.0);
        let ellipse = (u / 190.0).powi(2) + (v / 135.0).powi(2) < 1.0;
        let notch = v < -40.0 && u.abs() < 0.4 * (v + 40.0).abs();
        ellipse && !notch
    });
    let params = ShapeParams {
        fill: 1.0,
        max_spheres: 50,
        ..ShapeParams::default()
    };
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..RUNS {
        let t0 = Instant::now();
        let model = from_silhouette(&mask, 1.0, &params, "bench")?;
        times.push(t0.elapsed().as_secs_f64());
        last = Some(model);
    }
    times.sort_by(f64::total_cmp);
    let model = last.expect("runs > 0");
    Ok(ShapeBench {
        spheres: model.report.n_spheres,
        voxels: model.report.voxels,
        median_s: times[RUNS / 2],
        min_s: times[0],
    })
}
