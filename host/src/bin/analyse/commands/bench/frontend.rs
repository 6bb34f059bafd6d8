//! `analyse bench frontend`: the shared front end on synthetic frames, one thread.

use anyhow::{Context, bail};
use rebound_host::bench::frontend::{BenchResult, bench};
use rebound_host::synthetic::blobs::{SyntheticScene, render_frame};
use rebound_shared::{FrontEnd, FrontEndConfig};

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

/// Each timed repeat streams at least this many pixels (about 20-40 ms at the target speed).
const MIN_PIXELS_PER_REPEAT: u64 = 40_000_000;

pub fn run(a: Args) -> anyhow::Result<()> {
    let sizes = match (a.width, a.height) {
        (None, None) => vec![(384, 384), (1024, 1024)],
        (Some(w), h) => vec![(w, h.unwrap_or(w))],
        (None, Some(h)) => vec![(h, h)],
    };
    let seed_state = core::mem::size_of::<FrontEnd<384, 64>>();
    println!(
        "front end state, FrontEnd<384, 64> (384-px sensor, 64 open blobs): {seed_state} bytes (budget 16384)"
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
        let frames = (0..a.frames.max(1))
            .map(|i| render_frame(&scene, i))
            .collect::<Result<Vec<_>, _>>()
            .context("synthetic frames")?;
        let cfg = FrontEndConfig {
            width: w,
            height: h,
            ..FrontEndConfig::jiang2019()
        };
        let r = match w {
            0..=384 => bench::<384, 64>(cfg, &frames, a.repeats, MIN_PIXELS_PER_REPEAT),
            385..=1024 => bench::<1024, 256>(cfg, &frames, a.repeats, MIN_PIXELS_PER_REPEAT),
            1025..=4096 => bench::<4096, 1024>(cfg, &frames, a.repeats, MIN_PIXELS_PER_REPEAT),
            _ => bail!("width {w} above the benchmark's largest front end (4096)"),
        }
        .map_err(|e| anyhow::anyhow!("front end configuration: {e:?}"))?;
        print_result(&r);
        results.push(r);
    }
    let json = serde_json::json!({
        "bench": "frontend",
        "threads": 1,
        "state_bytes_384x64": seed_state,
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
