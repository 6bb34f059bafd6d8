//! `analyse bench shape`: the clustering's speed target; the last line of output is JSON.

use anyhow::Result;
use rebound_host::particle::mask::Mask;
use rebound_host::particle::pipeline::{ShapeParams, from_silhouette};
use std::time::Instant;

/// A 400 x 400 px non-convex silhouette (ellipse 380 x 270 px with a notch) to a 50-sphere clump.
pub fn run() -> Result<()> {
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
    let runs = 5;
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..runs {
        let t0 = Instant::now();
        let model = from_silhouette(&mask, 1.0, &params, "bench")?;
        times.push(t0.elapsed().as_secs_f64());
        last = Some(model);
    }
    times.sort_by(f64::total_cmp);
    let model = last.expect("runs > 0");
    let median = times[runs / 2];
    println!(
        "shape: 400x400 px silhouette -> {} spheres, {} voxels: median {:.3} s over {runs} runs (min {:.3} s)",
        model.report.n_spheres, model.report.voxels, median, times[0]
    );
    println!(
        "{}",
        serde_json::json!({
            "bench": "shape",
            "image_px": [400, 400],
            "spheres": model.report.n_spheres,
            "voxels": model.report.voxels,
            "median_s": median,
            "min_s": times[0],
            "runs": runs,
        })
    );
    Ok(())
}
