//! `analyse bench frames`: `analyse frames` on a recorded sequence of 16-bit PGM files (rendered
//! first, not timed, from a [`Scene`] of falling particles), reading included; target 1000 frames
//! of 384 x 384 in under 2 s.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::BenchError;
use crate::analysis::detections::Detections;
use crate::analysis::frames::{
    ANALYSER_STACK, CrowdAnalyser, FramesOptions, FramesRun, analyse_frames, analyse_frames_with,
};
use crate::analysis::output::{ReportOptions, Written, write_outputs};
use crate::analysis::rows::RecordRows;
use crate::file_error::FileError;
use crate::image::FrameFormat;
use crate::image::{FrameSequence, GrayImage, write_pgm};
use crate::synthetic::blobs::{SyntheticFrame, SyntheticScene, render_frame};
use crate::synthetic::bounces::Scene;

pub const TARGET_S: f64 = 2.0;

/// The recorded sequence: `frames` frames, a new particle every `every` frames (4: about 40 in
/// view), particles drawn from `seed`.
pub fn scene(frames: u64, every: u64, seed: u64) -> Scene {
    let every = every.max(1);
    Scene::jiang2019().with_falling_particles((frames / every) as usize, every, seed)
}

/// Writes frames `0..n` of `scene` into `dir` as `frame_NNNNNN.pgm` (with `reuse`, a frame file
/// already there is kept); returns the seconds it took.
pub fn write_frames(scene: &Scene, n: u64, dir: &Path, reuse: bool) -> Result<f64, BenchError> {
    std::fs::create_dir_all(dir).map_err(FileError::io(dir))?;
    let t = Instant::now();
    let mut img = GrayImage::new(0, 0, 0);
    for k in 0..n {
        let path = dir.join(format!("frame_{k:06}.pgm"));
        if !reuse || !path.exists() {
            scene.render(k, &mut img);
            write_pgm(&img, &path)?;
        }
    }
    Ok(t.elapsed().as_secs_f64())
}

/// One timed pass: wall seconds of reading + analysing and of the outputs, and the on-CPU seconds
/// of this thread for both when the system reports them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pass {
    pub analyse_s: f64,
    pub outputs_s: f64,
    pub cpu: Option<(f64, f64)>,
}

/// The figures of `analyse bench frames`.
#[derive(Debug)]
pub struct FramesBench {
    /// Reading the frames alone.
    pub read_s: f64,
    /// The median pass (by total wall time) and how many were run.
    pub median: Pass,
    pub repeats: usize,
    /// What the last pass found and wrote.
    pub run: FramesRun,
    pub written: Written,
}

/// Reads the frames in `dir`, then analyses them `repeats` times with the default options, each
/// time writing the outputs into `dir/analysis`. Wall and on-CPU time of this thread are both
/// measured: the machine may be shared, and then wall time includes waiting for a CPU.
pub fn run(dir: &Path, repeats: usize) -> Result<FramesBench, BenchError> {
    let paths: Vec<PathBuf> = vec![dir.to_path_buf()];
    let t = Instant::now();
    let mut img = GrayImage::new(0, 0, 0);
    let mut seq = FrameSequence::open(&paths)?;
    while seq.next_into(&mut img)?.is_some() {}
    let read_s = t.elapsed().as_secs_f64();

    let opts = FramesOptions::default();
    let report = ReportOptions::default();
    let out = dir.join("analysis");
    let mut passes = Vec::new();
    let mut last = None;
    for _ in 0..repeats.max(1) {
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
        passes.push(Pass {
            analyse_s,
            outputs_s,
            cpu,
        });
        last = Some((run, written));
    }
    passes.sort_by(|a, b| (a.analyse_s + a.outputs_s).total_cmp(&(b.analyse_s + b.outputs_s)));
    let (run, written) = last.expect("at least one pass");
    Ok(FramesBench {
        read_s,
        median: passes[passes.len() / 2],
        repeats: passes.len(),
        run,
        written,
    })
}

/// Seconds this thread has run on a CPU (Linux: first field of /proc/thread-self/schedstat).
fn thread_cpu_s() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = s.split_whitespace().next()?.parse().ok()?;
    Some(ns as f64 * 1e-9)
}
/// The dense recording of `analyse bench frames --dense`: PTV-like frames of 1280 x 1024 px with
/// about 1200 particles of 3-7 px each (10 bit, the synthetic front-end scene).
pub fn dense_scene(seed: u64) -> SyntheticScene {
    SyntheticScene {
        width: 1280,
        height: 1024,
        blobs: 1200,
        seed,
        ..SyntheticScene::default()
    }
}

/// Writes frames `0..n` of `scene` into `dir` as 16-bit PGM files; returns the seconds it took
/// and the frames.
pub fn write_dense_frames(
    scene: &SyntheticScene,
    n: u32,
    dir: &Path,
) -> Result<(f64, Vec<SyntheticFrame>), BenchError> {
    std::fs::create_dir_all(dir).map_err(FileError::io(dir))?;
    let t = Instant::now();
    let mut img = GrayImage::new(0, 0, 0);
    let mut frames = Vec::new();
    for k in 0..n {
        let f = render_frame(scene, k).map_err(|e| BenchError::Dense(e.to_string()))?;
        img.reset(u32::from(f.width), u32::from(f.height), scene.bit_depth, 0);
        img.pixels.copy_from_slice(&f.pixels);
        write_pgm(&img, &dir.join(format!("frame_{k:06}.pgm")))?;
        frames.push(f);
    }
    Ok((t.elapsed().as_secs_f64(), frames))
}

/// The analyser alone on frames in memory (no reading): the crowd capacities `analyse frames`
/// picks for them, with `analyse frames`' configuration and every frame's blobs copied out as
/// `--detections` does. Median over `repeats` of (wall, on-CPU) Gpixel/s, and the blobs
/// unprocessed in the last pass.
pub fn dense_analyser_only(
    frames: &[SyntheticFrame],
    repeats: usize,
) -> Result<(f64, Option<f64>, u64), BenchError> {
    let Some(first) = frames.first() else {
        return Err(BenchError::Dense("no frames".into()));
    };
    let format = FrameFormat {
        width: u32::from(first.width),
        height: u32::from(first.height),
        bit_depth: 10,
    };
    let cfg = FramesOptions::default().analyser_config(format)?;
    // The crowd analyser is built on the stack first: on a thread with room for it, as
    // `analyse frames` does (the main thread's stack overflows in unoptimised builds).
    std::thread::scope(|scope| {
        std::thread::Builder::new()
            .name("bench analyser".into())
            .stack_size(ANALYSER_STACK)
            .spawn_scoped(scope, || analyser_passes(frames, cfg, repeats))
            .map_err(|e| BenchError::Dense(format!("cannot start the analysis thread: {e}")))?
            .join()
            .unwrap_or_else(|p| std::panic::resume_unwind(p))
    })
}

fn analyser_passes(
    frames: &[SyntheticFrame],
    cfg: rebound_shared::analyser::AnalyserConfig,
    repeats: usize,
) -> Result<(f64, Option<f64>, u64), BenchError> {
    let mut passes = Vec::new();
    let mut unprocessed = 0;
    for _ in 0..repeats.max(1) {
        let mut a =
            Box::new(CrowdAnalyser::new(cfg).map_err(|e| BenchError::Dense(e.to_string()))?);
        let mut det = Detections::default();
        unprocessed = 0;
        let (t, cpu) = (Instant::now(), thread_cpu_s());
        for (k, f) in frames.iter().enumerate() {
            a.begin_frame(k as u32);
            for row in f.rows() {
                let _ = a.push_row(row, &mut |_| {});
            }
            let rec = a.end_frame(&mut |r| {
                std::hint::black_box(r);
            });
            unprocessed += u64::from(rec.blobs_unprocessed);
            det.push_frame(k as u32, a.observations());
        }
        let wall = t.elapsed().as_secs_f64();
        let cpu = cpu.zip(thread_cpu_s()).map(|(a, b)| b - a);
        std::hint::black_box(&det);
        passes.push((wall, cpu));
    }
    passes.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (wall, cpu) = passes[passes.len() / 2];
    let px = frames.iter().map(|f| f.pixels.len()).sum::<usize>() as f64;
    Ok((
        px / wall / 1e9,
        cpu.filter(|&c| c > 0.0).map(|c| px / c / 1e9),
        unprocessed,
    ))
}

/// The figures of `analyse bench frames --dense`.
#[derive(Debug)]
pub struct DenseBench {
    pub frames: u64,
    pub pixels_per_frame: u64,
    /// Median over the repeats (by whole-pass wall time): reading, analysing and listing every
    /// detection (no outputs).
    pub analyse_s: f64,
    /// The same pass on-CPU (this thread and the analysis thread), if the system reports it.
    pub cpu_s: Option<f64>,
    /// The whole of `analyse frames --detections --no-plots` in the same pass: the above and every
    /// output file written (detections.csv, tracks.csv, frames.csv, collisions.csv, summary),
    /// wall and on-CPU.
    pub whole_s: f64,
    pub whole_cpu_s: Option<f64>,
    pub repeats: usize,
    pub detections: usize,
    pub blobs: u64,
    pub blobs_unprocessed: u64,
    pub run: FramesRun,
}

/// Analyses the frames in `dir` with every detection listed and writes the analysis folder
/// (`dir/analysis`, no plots) as `analyse frames --detections --no-plots` does, `repeats` times.
pub fn run_dense(dir: &Path, repeats: usize) -> Result<DenseBench, BenchError> {
    let paths = [dir.to_path_buf()];
    let opts = FramesOptions::default();
    let report = ReportOptions {
        no_plots: true,
        ..ReportOptions::default()
    };
    let out = dir.join("analysis");
    let mut passes = Vec::new();
    let mut last = None;
    for _ in 0..repeats.max(1) {
        let mut rows = RecordRows::default();
        let mut det = Detections::default();
        let (t, cpu) = (Instant::now(), process_cpu_s());
        let run = analyse_frames_with(
            &paths,
            &opts,
            &mut |r| rows.push(r),
            &mut |f, b| det.push_frame(f, b),
            &mut |_, _| {},
        )?;
        let (wall, cpu_a) = (t.elapsed().as_secs_f64(), process_cpu_s());
        let listed = det.len();
        rows.detections = Some(det);
        write_outputs(&rows, &opts.units, &Default::default(), &out, &report)?;
        let (whole, cpu_w) = (t.elapsed().as_secs_f64(), process_cpu_s());
        let d = |a: Option<f64>, b: Option<f64>| a.zip(b).map(|(a, b)| b - a);
        passes.push((whole, wall, d(cpu, cpu_a), d(cpu, cpu_w)));
        last = Some((run, rows, listed));
    }
    passes.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (whole_s, analyse_s, cpu_s, whole_cpu_s) = passes[passes.len() / 2];
    let Some((run, rows, detections)) = last else {
        return Err(BenchError::Dense("no pass ran".into()));
    };
    let px = run
        .format
        .map_or(0, |f| u64::from(f.width) * u64::from(f.height));
    Ok(DenseBench {
        frames: run.frames,
        pixels_per_frame: px,
        analyse_s,
        cpu_s,
        whole_s,
        whole_cpu_s,
        repeats: passes.len(),
        detections,
        blobs: rows.totals.blobs,
        blobs_unprocessed: rows.totals.blobs_unprocessed,
        run,
    })
}

/// On-CPU seconds of this process (user + system, all threads), from /proc/self/stat.
fn process_cpu_s() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = s.rsplit_once(')')?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    // Fields 14 and 15 (utime, stime) are 12 and 13 after the command; clock ticks of 1/100 s
    // (so a pass should last a good part of a second for this figure to mean much).
    let (u, k): (f64, f64) = (f.get(11)?.parse().ok()?, f.get(12)?.parse().ok()?);
    Some((u + k) / 100.0)
}
