//! `analyse bench render`: full 384x384 frames of the default scenario with the release rate
//! raised to about 40 particles in view, rendered into memory on all cores.

use std::time::Instant;

use rebound_host::camera::recording::render_all;
use rebound_host::camera::sensor::Sensor;
use rebound_host::camera::{Scenario, populate};
use serde_json::json;

pub fn run() -> anyhow::Result<()> {
    let mut sc = Scenario::jiang2019();
    sc.frames = 2000;
    sc.feeder.release_rate_hz = 640.0;
    let t0 = Instant::now();
    let pop = populate(&sc).map_err(anyhow::Error::msg)?;
    let fly_s = t0.elapsed().as_secs_f64();
    let sensor = Sensor::new(&sc.camera, sc.seed);
    let in_view: usize = pop.particles.iter().map(|p| p.frames.len()).sum();
    let mean_in_view = in_view as f64 / f64::from(sc.frames);
    let t1 = Instant::now();
    let dark = std::sync::atomic::AtomicU64::new(0);
    render_all::<()>(&pop, &sensor, sc.camera.bit_depth, &|_, img| {
        let n = img.pixels.iter().filter(|&&v| v < 400).count() as u64;
        dark.fetch_add(n, std::sync::atomic::Ordering::Relaxed);
        Ok(())
    })
    .ok();
    let wall = t1.elapsed().as_secs_f64();
    let fps = f64::from(sc.frames) / wall;
    let threads = rayon::current_num_threads();
    println!(
        "{} frames {}x{}, {:.1} particles in view on average ({} particles flown in {fly_s:.2} s): \
         {wall:.3} s on {threads} thread(s) = {fps:.0} frames/s (target >= 500)",
        sc.frames,
        sc.camera.width,
        sc.camera.height,
        mean_in_view,
        pop.particles.len()
    );
    println!(
        "{}",
        json!({
            "bench": "render",
            "frames": sc.frames,
            "width": sc.camera.width,
            "height": sc.camera.height,
            "mean_particles_in_view": mean_in_view,
            "particles": pop.particles.len(),
            "flight_s": fly_s,
            "render_s": wall,
            "frames_per_s": fps,
            "dark_pixels_per_frame": dark.into_inner() as f64 / f64::from(sc.frames),
            "threads": threads,
        })
    );
    Ok(())
}
