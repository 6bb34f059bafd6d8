//! `analyse bench frames`: `analyse frames` on a recorded sequence of 16-bit PGM files (rendered
//! first, not timed), reading included; target 1000 frames of 384 x 384 in under 2 s.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use clap::Args;
use rebound_host::analysis::frames::{FramesOptions, analyse_frames};
use rebound_host::analysis::output::{ReportOptions, write_outputs};
use rebound_host::analysis::records::RecordRows;
use rebound_host::image::{FrameSequence, GrayImage, write_pgm};
use rebound_host::synthetic::bounces::Scene;

#[derive(Debug, Args)]
pub struct FramesBenchArgs {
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
}

const TARGET_S: f64 = 2.0;

pub fn run(a: FramesBenchArgs) -> Result<()> {
    let n = a.frames.max(1);
    let tmp = a.dir.is_none();
    let dir = a.dir.clone().unwrap_or_else(|| {
        std::env::temp_dir().join(format!("rebound-bench-frames-{}", std::process::id()))
    });
    std::fs::create_dir_all(&dir)?;
    let scene = Scene::jiang2019().with_falling_particles(
        (n / a.every.max(1)) as usize,
        a.every.max(1),
        a.seed,
    );
    let t = Instant::now();
    let mut img = GrayImage::new(0, 0, 0);
    for k in 0..n {
        let path = dir.join(format!("frame_{k:06}.pgm"));
        if tmp || !path.exists() {
            scene.render(k, &mut img);
            write_pgm(&img, &path)?;
        }
    }
    let render_s = t.elapsed().as_secs_f64();
    println!(
        "{n} frames of {}x{} 10-bit (16-bit PGM samples) in {} (written in {render_s:.2} s, not timed)",
        scene.width,
        scene.height,
        dir.display()
    );
    let paths = vec![dir.clone()];

    // Reading alone.
    let t = Instant::now();
    let mut seq = FrameSequence::open(&paths)?;
    while seq.next_into(&mut img)?.is_some() {}
    let read_s = t.elapsed().as_secs_f64();

    // Reading and the analyser, then the outputs; wall and on-CPU time of this thread (the
    // machine may be shared, and then wall time includes waiting for a CPU).
    let opts = FramesOptions::default();
    let report = ReportOptions::default();
    let out = dir.join("analysis");
    let mut runs = Vec::new();
    let mut last = None;
    for _ in 0..a.repeats.max(1) {
        let mut rows = RecordRows::default();
        let (t, cpu0) = (Instant::now(), thread_cpu_s());
        let run = analyse_frames(&paths, &opts, &mut |r| rows.push(r), &mut |_, _| {})?;
        let (analyse_s, cpu1) = (t.elapsed().as_secs_f64(), thread_cpu_s());
        let written = write_outputs(&rows, &opts.units, &Default::default(), &out, &report)?;
        let (outputs_s, cpu2) = (t.elapsed().as_secs_f64() - analyse_s, thread_cpu_s());
        let cpu = match (cpu0, cpu1, cpu2) {
            (Some(a), Some(b), Some(c)) => Some((b - a, c - b)),
            _ => None,
        };
        runs.push((analyse_s + outputs_s, analyse_s, outputs_s, cpu));
        last = Some((run, written));
    }
    runs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (_, analyse_s, outputs_s, cpu) = runs[runs.len() / 2];
    let Some((run, written)) = last else {
        anyhow::bail!("no run");
    };
    let total_s = analyse_s + outputs_s;
    let c = &written.summary.counts;
    let blobs_per_frame = c.detected as f64 / run.frames.max(1) as f64;
    println!(
        "read {read_s:.3} s; read + analyse {analyse_s:.3} s ({:.0} frames/s); outputs and plots {outputs_s:.3} s; total {total_s:.3} s wall (target {TARGET_S} s), median of {}",
        run.frames as f64 / analyse_s,
        runs.len()
    );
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
    if tmp {
        let _ = std::fs::remove_dir_all(&dir);
    }
    let json = serde_json::json!({
        "bench": "frames",
        "frames": run.frames,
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
        "repeats": runs.len(),
        "target_s": TARGET_S,
        "within_target": total_s < TARGET_S,
    });
    println!("{json}");
    Ok(())
}

/// Seconds this thread has run on a CPU (Linux: first field of /proc/thread-self/schedstat).
fn thread_cpu_s() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = s.split_whitespace().next()?.parse().ok()?;
    Some(ns as f64 * 1e-9)
}
