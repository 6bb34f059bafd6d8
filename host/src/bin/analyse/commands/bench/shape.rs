//! `analyse bench shape`: the clustering's speed target (`rebound_host::bench::shape`); the last
//! line of output is JSON.

use rebound_host::bench::shape::{self, IMAGE_PX, RUNS};

pub fn run() -> anyhow::Result<()> {
    let r = shape::run()?;
    println!(
        "shape: {}x{} px silhouette -> {} spheres, {} voxels: median {:.3} s over {RUNS} runs (min {:.3} s)",
        IMAGE_PX[0], IMAGE_PX[1], r.spheres, r.voxels, r.median_s, r.min_s
    );
    println!(
        "{}",
        serde_json::json!({
            "bench": "shape",
            "image_px": IMAGE_PX,
            "spheres": r.spheres,
            "voxels": r.voxels,
            "median_s": r.median_s,
            "min_s": r.min_s,
            "runs": RUNS,
        })
    );
    Ok(())
}
