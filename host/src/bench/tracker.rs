//! What tracking and impact analysis add to the front end (`analyse bench tracker`), at 50
//! particles in view on 384 x 384 frames (the paper's worst case: [`Periodic::jiang2019`]), with
//! the shared analyser as the firmware runs it. Times are wall clock on a possibly shared machine:
//! the overhead ratio is the figure to read.

use std::hint::black_box;
use std::time::Instant;

use rebound_shared::analyser::{Analyser, AnalyserConfig, AnalyserError};
use rebound_shared::feeder::FeederConfigError;
use rebound_shared::frontend::FrontEnd;
use rebound_shared::impact::{ImpactAnalyser, ImpactConfigError};
use rebound_shared::record::{Record, Reject};
use rebound_shared::track::{Observation, Tracker};
use rebound_shared::{ConfigError, RowError};

use crate::experiment::JIANG2019;
use crate::synthetic::bounces::Periodic;

/// Frame width of the benchmarks' analyser (the scene's).
pub const SIDE: usize = JIANG2019.width_px as usize;
/// Times the scene's loop is played.
pub const LOOPS: u32 = 10;

/// A configuration the shared code refused (the benchmarks' are fixed, so this is a bug).
#[derive(Debug, thiserror::Error)]
pub enum AnalyserBenchError {
    #[error("front end: {0}")]
    FrontEnd(#[from] ConfigError),
    #[error("row: {0}")]
    Row(#[from] RowError),
    #[error("impact analyser: {0}")]
    Impact(#[from] ImpactConfigError),
    #[error("analyser: {0}")]
    Analyser(#[from] AnalyserError),
    #[error("feeder controller: {0}")]
    Feeder(#[from] FeederConfigError),
}

/// The benchmarks' scene and analyser configuration (no track points), the loop's frames.
pub fn scene() -> (Periodic, AnalyserConfig, Vec<Vec<u16>>) {
    let scene = Periodic::jiang2019();
    let cfg = AnalyserConfig {
        track_points: false,
        ..AnalyserConfig::jiang2019()
    };
    let frames = scene.loop_frames();
    (scene, cfg, frames)
}

/// The figures of `analyse bench tracker`.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackerBench {
    pub frames: u32,
    pub particles: usize,
    pub frontend_us_per_frame: f64,
    pub tracker_impact_us_per_frame: f64,
    pub analyser_us_per_frame: f64,
    /// Tracker + impact analysis over the front end, %.
    pub tracker_overhead_percent: f64,
    pub mean_live_tracks: f64,
    pub impacts: u64,
    pub qualified: u64,
    /// Impacts rejected for each reason that occurred (`Reject::NAMES` order).
    pub rejected: Vec<(&'static str, u64)>,
    pub records: u64,
    pub analyser_state_bytes: usize,
}

/// The front end alone, then the tracker and impact analysis alone on its blobs, then the whole
/// analyser, each over `LOOPS` loops of the scene.
pub fn run() -> Result<TrackerBench, AnalyserBenchError> {
    let (scene, cfg, frames) = scene();
    let period = scene.period;
    let n = period * LOOPS;

    // Front end alone, keeping the observations for the tracker-only pass.
    let mut fe = FrontEnd::<SIDE, 64>::new(cfg.frontend)?;
    let mut obs: Vec<Vec<Observation>> = Vec::with_capacity(n as usize);
    let start = Instant::now();
    for k in 0..n {
        let img = &frames[(k % period) as usize];
        let mut blobs = Vec::with_capacity(64);
        fe.begin_frame(k);
        for row in img.chunks_exact(SIDE) {
            fe.push_row(row, &mut |b| blobs.push(b))?;
        }
        fe.end_frame(&mut |b| blobs.push(b));
        obs.push(
            blobs
                .iter()
                .map(|b| Observation {
                    features: b.features(),
                    flags: b.flags,
                })
                .collect(),
        );
    }
    let fe_s = start.elapsed().as_secs_f64();

    // Tracker + impact analysis alone on those blobs.
    let mut tr = Tracker::<64>::new(cfg.tracker);
    let mut ia = ImpactAnalyser::<64>::new(cfg.impact)?;
    let (mut impacts, mut qualified, mut live) = (0u64, 0u64, 0u64);
    let mut reasons = [0u64; Reject::NAMES.len()];
    let start = Instant::now();
    for (k, blobs) in obs.iter().enumerate() {
        let s = tr.step(k as u32, blobs, &mut |e| {
            ia.on_event(&e, &mut |r| {
                impacts += 1;
                qualified += u64::from(r.reject.is_qualified());
                for (i, n) in reasons.iter_mut().enumerate() {
                    *n += u64::from(r.reject.contains(1 << i));
                }
            });
        });
        live += u64::from(s.live);
    }
    let track_s = start.elapsed().as_secs_f64();

    // The whole analyser, as the firmware runs it.
    let mut an = Analyser::<SIDE, 64, 64>::new(cfg)?;
    let mut records = 0u64;
    let start = Instant::now();
    for k in 0..n {
        an.begin_frame(k);
        for row in frames[(k % period) as usize].chunks_exact(SIDE) {
            an.push_row(row, &mut |r: &Record| {
                black_box(r);
            })?;
        }
        an.end_frame(&mut |r| {
            records += 1;
            black_box(r);
        });
    }
    let an_s = start.elapsed().as_secs_f64();

    let per = |s: f64| s / f64::from(n) * 1e6;
    Ok(TrackerBench {
        frames: n,
        particles: scene.paths.len(),
        frontend_us_per_frame: per(fe_s),
        tracker_impact_us_per_frame: per(track_s),
        analyser_us_per_frame: per(an_s),
        tracker_overhead_percent: track_s / fe_s * 100.0,
        mean_live_tracks: live as f64 / f64::from(n),
        impacts,
        qualified,
        rejected: Reject::NAMES
            .iter()
            .zip(reasons)
            .filter(|(_, n)| *n > 0)
            .map(|(name, n)| (*name, n))
            .collect(),
        records,
        analyser_state_bytes: std::mem::size_of::<Analyser<SIDE, 64, 64>>(),
    })
}
