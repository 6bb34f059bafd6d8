//! What the on-line signals and the feeder controller add to the firmware's per-frame work
//! (`analyse bench feeder`). The analyser runs on the tracker benchmark's frames (50 particles,
//! 384 x 384); its records are then fed, frame by frame, through `Signals::on_record` and
//! `Controller::update`, and both are timed on this machine, one thread.

use std::hint::black_box;
use std::time::Instant;

use rebound_shared::analyser::Analyser;
use rebound_shared::feeder::{Controller, FeederConfig};
use rebound_shared::record::Record;
use rebound_shared::signals::Signals;

use super::tracker::{AnalyserBenchError, LOOPS, SIDE, scene};

/// Frames the signals and the controller are timed over.
pub const CONTROL_FRAMES: u32 = 2_000_000;

/// The figures of `analyse bench feeder`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FeederBench {
    pub analyser_us_per_frame: f64,
    pub controller_ns_per_frame: f64,
    /// The signals and controller over the analyser, %.
    pub controller_share_percent: f64,
    pub records_per_frame: f64,
    /// The signals (a 1 s window of 100 blocks) and the controller, bytes.
    pub state_bytes: usize,
}

pub fn run() -> Result<FeederBench, AnalyserBenchError> {
    let (scene, cfg, frames) = scene();
    let period = scene.period;
    let n = period * LOOPS;
    let mut an = Analyser::<SIDE, 64, 64>::new(cfg)?;
    let mut per_frame: Vec<Vec<Record>> = Vec::with_capacity(n as usize);
    let start = Instant::now();
    for k in 0..n {
        let mut recs = Vec::new();
        an.begin_frame(k);
        for row in frames[(k % period) as usize].chunks_exact(SIDE) {
            an.push_row(row, &mut |r: &Record| recs.push(*r))?;
        }
        an.end_frame(&mut |r| recs.push(*r));
        per_frame.push(recs);
    }
    let an_us = start.elapsed().as_secs_f64() / f64::from(n) * 1e6;

    let mut signals = Signals::<100>::jiang2019();
    let mut ctrl = Controller::new(FeederConfig::jiang2019())?;
    let mut sum = 0u64;
    let start = Instant::now();
    for k in 0..CONTROL_FRAMES {
        // Frame numbers keep increasing so the controller never sees a gap.
        for r in &per_frame[(k % n) as usize] {
            let r = match *r {
                Record::Frame(mut f) => {
                    f.frame = k;
                    Record::Frame(f)
                }
                other => other,
            };
            signals.on_record(black_box(&r));
        }
        sum += u64::from(ctrl.update(black_box(&signals), k));
    }
    let ctrl_us = start.elapsed().as_secs_f64() / f64::from(CONTROL_FRAMES) * 1e6;
    black_box(sum);
    Ok(FeederBench {
        analyser_us_per_frame: an_us,
        controller_ns_per_frame: ctrl_us * 1e3,
        controller_share_percent: ctrl_us / an_us * 100.0,
        records_per_frame: per_frame.iter().map(Vec::len).sum::<usize>() as f64 / f64::from(n),
        state_bytes: std::mem::size_of::<Signals<100>>() + std::mem::size_of::<Controller>(),
    })
}
