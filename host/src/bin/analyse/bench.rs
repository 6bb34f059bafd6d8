//! `analyse bench NAME`: benchmarks, each printing its figures with the last line as JSON.

use anyhow::{Context, bail};
use clap::{Args, Subcommand};
use rebound_host::bench::frontend::{BenchResult, bench};
use rebound_host::synthetic::blobs::{SyntheticScene, render_frame};
use rebound_shared::{FrontEnd, FrontEndConfig};

#[derive(Debug, Subcommand)]
pub enum Which {
    /// The shared front end (threshold, labelling, moments) on synthetic 10-bit frames, one thread.
    Frontend(FrontendArgs),
    /// 1000 impacts of the built-in P1 clump and of its superquadric (the DEM, all cores).
    Dem,
    /// The firmware's budget: static RAM, instructions per row and frame, Cortex-M7 projection.
    Firmware(super::bench_firmware::Args),
    /// Tracker + impact analysis against the front end, 50 particles on 384 x 384 frames.
    Tracker,
    /// `analyse frames` on 1000 recorded frames of 384x384 (16-bit PGM), reading included.
    Frames(super::bench_frames::FramesBenchArgs),
    /// Signals + feeder controller per frame against the whole analyser (50 particles, 384x384).
    Feeder,
    /// A 400 x 400 px silhouette to a 50-sphere clump.
    Shape,
    /// Full-frame rendering of the simulated camera (about 40 particles in view).
    Render,
    /// The measurement lens over 1000 DEM impacts.
    Lens,
    /// `analyse diagnose` on 1000 measured impacts with all candidates (target < 60 s).
    Diagnose(super::bench_diagnose::Args),
}

#[derive(Debug, Args)]
pub struct FrontendArgs {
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

pub fn run(which: Which) -> anyhow::Result<()> {
    match which {
        Which::Frontend(a) => frontend(a),
        Which::Dem => super::bench_dem::run(),
        Which::Diagnose(a) => super::bench_diagnose::run(a),
        Which::Firmware(a) => super::bench_firmware::run(a),
        Which::Tracker => super::bench_tracker::run(),
        Which::Frames(a) => super::bench_frames::run(a),
        Which::Feeder => super::bench_feeder::run(),
        Which::Shape => super::bench_shape::run(),
        Which::Render => super::bench_render::run(),
        Which::Lens => super::bench_lens::run(),
    }
}

/// Each timed repeat streams at least this many pixels (about 20-40 ms at the target speed).
const MIN_PIXELS_PER_REPEAT: u64 = 40_000_000;

fn frontend(a: FrontendArgs) -> anyhow::Result<()> {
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
