//! `analyse bench render`: full 384x384 frames of the default scenario with the release rate
//! raised to about 40 particles in view, rendered into memory on all cores
//! (`rebound_host::bench::render`).

use rebound_host::bench::render;
use serde_json::json;

pub fn run() -> anyhow::Result<()> {
    let sc = render::scenario();
    let r = render::run(&sc)?;
    let threads = rayon::current_num_threads();
    println!(
        "{} frames {}x{}, {:.1} particles in view on average ({} particles flown in {:.2} s): \
         {:.3} s on {threads} thread(s) = {:.0} frames/s (target >= 500)",
        sc.frames,
        sc.camera.width,
        sc.camera.height,
        r.mean_particles_in_view,
        r.particles,
        r.flight_s,
        r.render_s,
        r.frames_per_s
    );
    println!(
        "{}",
        json!({
            "bench": "render",
            "frames": sc.frames,
            "width": sc.camera.width,
            "height": sc.camera.height,
            "mean_particles_in_view": r.mean_particles_in_view,
            "particles": r.particles,
            "flight_s": r.flight_s,
            "render_s": r.render_s,
            "frames_per_s": r.frames_per_s,
            "dark_pixels_per_frame": r.dark_pixels_per_frame,
            "threads": threads,
        })
    );
    Ok(())
}
