//! Running the `shared` front end on whole frames in memory: per-frame results, comparison with a
//! synthetic frame's truth, and the single-thread throughput benchmark behind
//! `analyse bench frontend`.

use std::hint::black_box;
use std::time::Instant;

use rebound_shared::{Blob, ConfigError, FrameSummary, FrontEnd, FrontEndConfig};

use crate::synthetic::blobs::{SyntheticError, SyntheticFrame, SyntheticScene, render_frame};

/// Each timed repeat streams at least this many pixels (about 20-40 ms at the target speed).
pub const MIN_PIXELS_PER_REPEAT: u64 = 40_000_000;
/// The widest front end the benchmark instantiates.
pub const MAX_WIDTH: u16 = 4096;

/// Why the front-end benchmark could not run at a frame size.
#[derive(Debug, thiserror::Error)]
pub enum FrontendBenchError {
    #[error("width {0} above the benchmark's largest front end ({MAX_WIDTH})")]
    TooWide(u16),
    #[error("synthetic frames: {0}")]
    Synthetic(#[from] SyntheticError),
    #[error("front end configuration: {0}")]
    Config(#[from] ConfigError),
}

/// One frame's output.
#[derive(Clone, Debug)]
pub struct FrameResult {
    pub summary: FrameSummary,
    pub blobs: Vec<Blob>,
}

/// Streams `frames` row by row through `fe`, numbering them from `first`.
pub fn run_frames<const W: usize, const B: usize>(
    fe: &mut FrontEnd<W, B>,
    frames: &[SyntheticFrame],
    first: u32,
) -> Vec<FrameResult> {
    frames
        .iter()
        .zip(first..)
        .map(|(f, n)| {
            let mut blobs = Vec::new();
            fe.begin_frame(n);
            for row in f.rows() {
                // A wrong width is counted in the summary; nothing else to do with it here.
                let _ = fe.push_row(row, &mut |b| blobs.push(b));
            }
            let summary = fe.end_frame(&mut |b| blobs.push(b));
            FrameResult { summary, blobs }
        })
        .collect()
}

/// How the blobs found in a frame compare with the drawn ones.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TruthMatch {
    /// Drawn blobs found with exactly their pixels (same moments).
    pub exact: usize,
    /// Drawn blobs with no found blob of the same bounding box.
    pub missed: usize,
    /// Found blobs matching no drawn blob.
    pub spurious: usize,
    /// Largest centroid difference (px) over blobs matched by bounding box.
    pub max_centroid_err_px: f64,
}

/// Matches found blobs to the truth by bounding box.
pub fn compare_with_truth(found: &[Blob], truth: &[Blob]) -> TruthMatch {
    let mut m = TruthMatch::default();
    for t in truth {
        match found.iter().find(|f| f.bbox == t.bbox) {
            Some(f) => {
                m.exact += usize::from(f.moments == t.moments);
                let (a, b) = (f.features(), t.features());
                let d = f64::from(a.cx_q8 - b.cx_q8).hypot(f64::from(a.cy_q8 - b.cy_q8)) / 256.0;
                m.max_centroid_err_px = m.max_centroid_err_px.max(d);
            }
            None => m.missed += 1,
        }
    }
    m.spurious = found
        .iter()
        .filter(|f| !truth.iter().any(|t| t.bbox == f.bbox))
        .count();
    m
}

/// Throughput of the front end on one thread.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct BenchResult {
    pub width: u16,
    pub height: u16,
    pub frames_per_s: f64,
    pub gpixel_per_s: f64,
    /// The fastest repeat (least disturbed by other processes on the machine).
    pub gpixel_per_s_best: f64,
    /// Median over the repeats of pixels per second of time this thread actually ran on a core
    /// (Linux schedstat; excludes time the scheduler gave to other processes), if available.
    pub gpixel_per_cpu_s: Option<f64>,
    pub blobs_per_frame: f64,
    pub repeats: usize,
    /// `size_of` the front end used.
    pub state_bytes: usize,
}

/// Median over `repeats` of the time to stream all `frames` (repeated until each repeat covers at
/// least `min_pixels`), after one warm-up pass that also bootstraps the threshold.
pub fn bench<const W: usize, const B: usize>(
    cfg: FrontEndConfig,
    frames: &[SyntheticFrame],
    repeats: usize,
    min_pixels: u64,
) -> Result<BenchResult, ConfigError> {
    let mut fe = FrontEnd::<W, B>::new(cfg)?;
    let px_per_frame = u64::from(cfg.width) * u64::from(cfg.height);
    let per_pass = (px_per_frame * frames.len() as u64).max(1);
    let passes = min_pixels.div_ceil(per_pass).max(1);
    let mut frame_no = 0u32;
    let mut blobs = 0u64;
    let mut pass = |fe: &mut FrontEnd<W, B>, blobs: &mut u64| {
        for f in frames {
            fe.begin_frame(frame_no);
            frame_no = frame_no.wrapping_add(1);
            let mut sink = |b: Blob| {
                black_box(&b);
                *blobs += 1;
            };
            for row in f.rows() {
                let _ = fe.push_row(black_box(row), &mut sink);
            }
            black_box(fe.end_frame(&mut sink));
        }
    };
    pass(&mut fe, &mut blobs);
    let mut times = Vec::with_capacity(repeats);
    let mut cpu_times = Vec::with_capacity(repeats);
    blobs = 0;
    for _ in 0..repeats.max(1) {
        let (t, cpu) = (Instant::now(), thread_cpu_ns());
        for _ in 0..passes {
            pass(&mut fe, &mut blobs);
        }
        times.push(t.elapsed().as_secs_f64());
        if let (Some(a), Some(b)) = (cpu, thread_cpu_ns()) {
            cpu_times.push(b.saturating_sub(a) as f64 * 1e-9);
        }
    }
    times.sort_by(f64::total_cmp);
    cpu_times.sort_by(f64::total_cmp);
    let px_per_repeat = (passes * frames.len() as u64 * px_per_frame) as f64;
    let median = times[times.len() / 2];
    let frames_per_repeat = (passes as usize * frames.len()) as f64;
    let fps = frames_per_repeat / median;
    Ok(BenchResult {
        width: cfg.width,
        height: cfg.height,
        frames_per_s: fps,
        gpixel_per_s: fps * px_per_frame as f64 / 1e9,
        gpixel_per_s_best: frames_per_repeat / times[0] * px_per_frame as f64 / 1e9,
        blobs_per_frame: blobs as f64 / (frames_per_repeat * times.len() as f64),
        gpixel_per_cpu_s: (cpu_times.len() == times.len() && cpu_times[0] > 0.0)
            .then(|| px_per_repeat / cpu_times[cpu_times.len() / 2] / 1e9),
        repeats: times.len(),
        state_bytes: core::mem::size_of::<FrontEnd<W, B>>(),
    })
}

/// [`bench`] on `frames` synthetic frames of `scene` with the paper's front-end configuration at
/// the scene's size, on the smallest of the front ends for 384, 1024 and 4096 px that fits it.
pub fn bench_scene(
    scene: &SyntheticScene,
    frames: u32,
    repeats: usize,
) -> Result<BenchResult, FrontendBenchError> {
    let w = scene.width;
    if w > MAX_WIDTH {
        return Err(FrontendBenchError::TooWide(w));
    }
    let frames = (0..frames.max(1))
        .map(|i| render_frame(scene, i))
        .collect::<Result<Vec<_>, _>>()?;
    let cfg = FrontEndConfig {
        width: w,
        height: scene.height,
        ..FrontEndConfig::jiang2019()
    };
    let min = MIN_PIXELS_PER_REPEAT;
    Ok(match w {
        0..=384 => bench::<384, 64>(cfg, &frames, repeats, min),
        385..=1024 => bench::<1024, 256>(cfg, &frames, repeats, min),
        _ => bench::<4096, 1024>(cfg, &frames, repeats, min),
    }?)
}

/// Nanoseconds this thread has run on a CPU (first field of /proc/thread-self/schedstat).
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn synthetic_frames_are_recovered_exactly() {
        let scene = SyntheticScene {
            width: 200,
            height: 150,
            blobs: 30,
            ..SyntheticScene::default()
        };
        let frames: Vec<_> = (0..3).map(|i| render_frame(&scene, i).unwrap()).collect();
        let cfg = FrontEndConfig {
            width: 200,
            height: 150,
            min_area: 1,
            ..FrontEndConfig::jiang2019()
        };
        let mut fe = FrontEnd::<256, 64>::new(cfg).unwrap();
        let res = run_frames(&mut fe, &frames, 0);
        assert_eq!(res[0].summary.flags, FrameSummary::BOOTSTRAP);
        assert!(res[0].blobs.is_empty());
        for (r, f) in res.iter().zip(&frames).skip(1) {
            let m = compare_with_truth(&r.blobs, &f.truth);
            assert_eq!(
                (m.exact, m.missed, m.spurious),
                (f.truth.len(), 0, 0),
                "{:?}",
                r.summary
            );
            assert_eq!(r.summary.blobs as usize, f.truth.len());
        }
    }

    #[test]
    fn bench_counts_what_it_streams() {
        let scene = SyntheticScene {
            width: 96,
            height: 64,
            blobs: 12,
            ..SyntheticScene::default()
        };
        let frames: Vec<_> = (0..2).map(|i| render_frame(&scene, i).unwrap()).collect();
        let cfg = FrontEndConfig {
            width: 96,
            height: 64,
            min_area: 1,
            ..FrontEndConfig::jiang2019()
        };
        let r = bench::<128, 32>(cfg, &frames, 3, 1).unwrap();
        let drawn = frames.iter().map(|f| f.truth.len()).sum::<usize>() as f64 / 2.0;
        assert_eq!((r.repeats, r.width, r.height), (3, 96, 64));
        assert!(
            (r.blobs_per_frame - drawn).abs() < 1e-9,
            "{} vs {drawn}",
            r.blobs_per_frame
        );
        assert!(r.frames_per_s > 0.0 && r.gpixel_per_s > 0.0);
        assert_eq!(r.state_bytes, core::mem::size_of::<FrontEnd<128, 32>>());
        let bad = FrontEndConfig { width: 200, ..cfg };
        assert!(bench::<128, 32>(bad, &frames, 1, 1).is_err());
        let wide = SyntheticScene {
            width: 5000,
            ..scene
        };
        assert!(matches!(
            bench_scene(&wide, 1, 1),
            Err(FrontendBenchError::TooWide(5000))
        ));
    }
}
