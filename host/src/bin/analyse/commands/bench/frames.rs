//! `analyse bench frames`: `analyse frames` on a recorded sequence of 16-bit PGM files (rendered
//! first, not timed), reading included (`rebound_host::bench::frames`).

use std::path::PathBuf;

use anyhow::{Result, bail};
use rebound_host::bench::frames::{self, TARGET_S};
use rebound_host::limits;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Frames in the sequence.
    #[arg(long, default_value_t = 1000)]
    frames: u64,
    /// A new particle enters every this many frames (4: about 40 in view).
    #[arg(long, default_value_t = 4)]
    every: u64,
    /// Seed of the particles.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Timed repeats of the analysis (the median is reported).
    #[arg(long, default_value_t = 3)]
    repeats: usize,
    /// Keep the frames here instead of a temporary folder (reused if it already holds them).
    #[arg(long)]
    dir: Option<PathBuf>,
    /// Instead: this many dense PTV-like frames (1280 x 1024, about 1200 particles each), read,
    /// analysed and every detection listed (`analyse frames --detections`), in Gpixel/s.
    #[arg(long, value_name = "FRAMES")]
    dense: Option<u32>,
}

/// `--dense N`: the crowd capacities on large frames.
fn run_dense(a: &Args, n: u32) -> Result<()> {
    let dir = a.dir.clone().unwrap_or_else(|| {
        std::env::temp_dir().join(format!("rebound-bench-dense-{}", std::process::id()))
    });
    let scene = frames::dense_scene(a.seed);
    // The dense frames are also held in memory for the analyser-alone pass.
    limits::check(
        &format!(
            "pixels held (--dense {n} frames of {}x{})",
            scene.width, scene.height
        ),
        u64::from(n) * u64::from(scene.width) * u64::from(scene.height),
        limits::MAX_BENCH_PIXELS,
    )?;
    let (render_s, in_memory) = frames::write_dense_frames(&scene, n, &dir)?;
    println!(
        "{} dense frames of {}x{} ({} particles drawn each) in {} (written in {render_s:.2} s, not timed)",
        n,
        scene.width,
        scene.height,
        scene.blobs,
        dir.display()
    );
    let result = frames::run_dense(&dir, a.repeats);
    if a.dir.is_none() {
        let _ = std::fs::remove_dir_all(&dir);
    }
    let r = result?;
    let (only, only_cpu, only_unprocessed) = frames::dense_analyser_only(&in_memory, a.repeats)?;
    drop(in_memory);
    println!(
        "the analyser alone (frames in memory, one thread): {only:.2} Gpixel/s wall{} (target 0.5), {only_unprocessed} blobs unprocessed",
        only_cpu.map_or_else(String::new, |g| format!(", {g:.2} per on-CPU second"))
    );
    let px = (r.frames * r.pixels_per_frame) as f64;
    let gpx = px / r.analyse_s / 1e9;
    let gpx_cpu = r.cpu_s.filter(|&c| c > 0.0).map(|c| px / c / 1e9);
    let capacity = r
        .run
        .capacity
        .map_or_else(|| "none".to_string(), |c| c.to_string());
    println!(
        "read + analyse + detections: {:.3} s, {gpx:.2} Gpixel/s wall{}, median of {}",
        r.analyse_s,
        gpx_cpu.map_or_else(String::new, |g| format!(", {g:.2} per on-CPU second")),
        r.repeats
    );
    let whole = px / r.whole_s / 1e9;
    let whole_cpu = r.whole_cpu_s.filter(|&c| c > 0.0).map(|c| px / c / 1e9);
    println!(
        "whole command (read + analyse + every output, as `analyse frames --detections --no-plots`): {:.3} s, {whole:.2} Gpixel/s wall{} (target 0.5)",
        r.whole_s,
        whole_cpu.map_or_else(String::new, |g| format!(", {g:.2} per on-CPU second")),
    );
    println!(
        "{:.1} blobs/frame, {} detections listed, {} blobs unprocessed; analyser capacities: {capacity}",
        r.blobs as f64 / r.frames.max(1) as f64,
        r.detections,
        r.blobs_unprocessed
    );
    println!(
        "{}",
        serde_json::json!({
            "bench": "frames_dense",
            "frames": r.frames,
            "width": scene.width,
            "height": scene.height,
            "blobs": r.blobs,
            "detections": r.detections,
            "blobs_unprocessed": r.blobs_unprocessed,
            "analyse_s": r.analyse_s,
            "gpixel_per_s": gpx,
            "gpixel_per_cpu_s": gpx_cpu,
            "whole_s": r.whole_s,
            "whole_gpixel_per_s": whole,
            "whole_gpixel_per_cpu_s": whole_cpu,
            "analyser_gpixel_per_s": only,
            "analyser_gpixel_per_cpu_s": only_cpu,
            "capacity": r.run.capacity,
        })
    );
    Ok(())
}

pub fn run(a: Args) -> Result<()> {
    if a.repeats == 0 || a.every == 0 {
        bail!("--repeats and --every must be at least 1");
    }
    limits::check("--repeats", a.repeats as u64, limits::MAX_BENCH_REPEATS)?;
    if let Some(n) = a.dense {
        if n == 0 {
            bail!("--dense must be at least 1 frame");
        }
        return run_dense(&a, n);
    }
    if a.frames == 0 {
        bail!("--frames must be at least 1");
    }
    limits::check("--frames", a.frames, limits::MAX_BENCH_FRAMES)?;
    let n = a.frames;
    let tmp = a.dir.is_none();
    let dir = a.dir.clone().unwrap_or_else(|| {
        std::env::temp_dir().join(format!("rebound-bench-frames-{}", std::process::id()))
    });
    let scene = frames::scene(n, a.every, a.seed);
    let render_s = frames::write_frames(&scene, n, &dir, !tmp)?;
    println!(
        "{n} frames of {}x{} 10-bit (16-bit PGM samples) in {} (written in {render_s:.2} s, not timed)",
        scene.width,
        scene.height,
        dir.display()
    );
    let result = frames::run(&dir, a.repeats);
    if tmp {
        let _ = std::fs::remove_dir_all(&dir);
    }
    let r = result?;
    let (read_s, analyse_s, outputs_s) = (r.read_s, r.median.analyse_s, r.median.outputs_s);
    let total_s = analyse_s + outputs_s;
    let c = &r.written.summary.counts;
    let blobs_per_frame = c.detected as f64 / r.run.frames.max(1) as f64;
    println!(
        "read {read_s:.3} s; read + analyse {analyse_s:.3} s ({:.0} frames/s); outputs and plots {outputs_s:.3} s; total {total_s:.3} s wall (target {TARGET_S} s), median of {}",
        r.run.frames as f64 / analyse_s,
        r.repeats
    );
    let cpu = r.median.cpu;
    if let Some((a, o)) = cpu {
        println!(
            "on-CPU: read + analyse {a:.3} s, outputs {o:.3} s, total {:.3} s",
            a + o
        );
    }
    println!(
        "{blobs_per_frame:.1} blobs/frame, {} tracks, {} impacts ({} qualified), one thread",
        c.tracked, c.impacts, c.qualified
    );
    let json = serde_json::json!({
        "bench": "frames",
        "frames": r.run.frames,
        "width": scene.width,
        "height": scene.height,
        "blobs_per_frame": blobs_per_frame,
        "tracks": c.tracked,
        "impacts": c.impacts,
        "read_s": read_s,
        "analyse_s": analyse_s,
        "outputs_s": outputs_s,
        "total_s": total_s,
        "cpu_analyse_s": cpu.map(|c| c.0),
        "cpu_total_s": cpu.map(|c| c.0 + c.1),
        "repeats": r.repeats,
        "target_s": TARGET_S,
        "within_target": total_s < TARGET_S,
    });
    println!("{json}");
    Ok(())
}
