//! `analyse bench frontend`: the shared front end on synthetic frames, one thread.

use anyhow::bail;
use rebound_host::bench::frontend::{BenchResult, bench_scene};
use rebound_host::experiment::JIANG2019;
use rebound_host::limits;
use rebound_host::synthetic::blobs::SyntheticScene;
use rebound_shared::FrontEnd;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Frame width in pixels (default: run both 384x384 and 1024x1024).
    #[arg(long)]
    width: Option<u16>,
    /// Frame height in pixels (default: the width).
    #[arg(long)]
    height: Option<u16>,
    /// Distinct synthetic frames streamed per pass.
    #[arg(long, default_value_t = 8)]
    frames: u32,
    /// Blobs per frame.
    #[arg(long, default_value_t = 50)]
    blobs: usize,
    /// Timed repeats (the median is reported).
    #[arg(long, default_value_t = 9)]
    repeats: usize,
    /// Seed of the synthetic frames.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let sensor = (JIANG2019.width_px, JIANG2019.height_px);
    let sizes = match (a.width, a.height) {
        (None, None) => vec![sensor, (1024, 1024)],
        (Some(w), h) => vec![(w, h.unwrap_or(w))],
        (None, Some(h)) => vec![(h, h)],
    };
    // The frames are held in memory: every size is checked before any is drawn.
    if a.frames == 0 || a.repeats == 0 {
        bail!("--frames and --repeats must be at least 1");
    }
    limits::check("--frames", u64::from(a.frames), limits::MAX_BENCH_FRAMES)?;
    limits::check("--blobs", a.blobs as u64, limits::MAX_BENCH_BLOBS)?;
    limits::check("--repeats", a.repeats as u64, limits::MAX_BENCH_REPEATS)?;
    for &(w, h) in &sizes {
        limits::check_image(u64::from(w), u64::from(h))?;
        limits::check(
            &format!("pixels held ({} frames of {w}x{h})", a.frames),
            u64::from(a.frames) * u64::from(w) * u64::from(h),
            limits::MAX_BENCH_PIXELS,
        )?;
    }
    let sensor_state = core::mem::size_of::<FrontEnd<{ JIANG2019.width_px as usize }, 64>>();
    println!(
        "front end state, FrontEnd<384, 64> (384-px sensor, 64 open blobs): {sensor_state} bytes (budget 16384)"
    );
    let mut results = Vec::new();
    for (w, h) in sizes {
        let scene = SyntheticScene {
            width: w,
            height: h,
            blobs: a.blobs,
            seed: a.seed,
            ..SyntheticScene::default()
        };
        let r = bench_scene(&scene, a.frames, a.repeats)?;
        print_result(&r);
        results.push(r);
    }
    let json = serde_json::json!({
        "bench": "frontend",
        "threads": 1,
        "state_bytes_384x64": sensor_state,
        "results": results,
    });
    println!("{json}");
    Ok(())
}

fn print_result(r: &BenchResult) {
    println!(
        "{}x{}: {:.0} frames/s, {:.2} Gpixel/s (median of {}; best {:.2}; per on-CPU second {}), {:.1} blobs/frame, one thread, state {} bytes",
        r.width,
        r.height,
        r.frames_per_s,
        r.gpixel_per_s,
        r.repeats,
        r.gpixel_per_s_best,
        r.gpixel_per_cpu_s
            .map_or("n/a".to_string(), |g| format!("{g:.2}")),
        r.blobs_per_frame,
        r.state_bytes
    );
}
