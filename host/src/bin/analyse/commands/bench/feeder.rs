//! `analyse bench feeder`: what the on-line signals and the feeder controller add to the
//! firmware's per-frame work. The analyser runs on the tracker benchmark's frames (50 particles,
//! 384 x 384); its records are then fed, frame by frame, through `Signals::on_record` and
//! `Controller::update`, and both are timed on this machine, one thread.

use std::hint::black_box;
use std::time::Instant;

use rebound_shared::analyser::{Analyser, AnalyserConfig};
use rebound_shared::feeder::{Controller, FeederConfig};
use rebound_shared::record::Record;
use rebound_shared::signals::Signals;
use serde_json::json;

use super::tracker::{PERIOD, SIDE, render};

const LOOPS: u32 = 10;
const CONTROL_FRAMES: u32 = 2_000_000;

pub fn run() -> anyhow::Result<()> {
    let frames: Vec<Vec<u16>> = (0..PERIOD).map(render).collect();
    let cfg = AnalyserConfig {
        track_points: false,
        ..AnalyserConfig::jiang2019()
    };
    let n = PERIOD * LOOPS;
    let mut an = Analyser::<SIDE, 64, 64>::new(cfg).map_err(|e| anyhow::anyhow!("{e:?}"))?;
    let mut per_frame: Vec<Vec<Record>> = Vec::with_capacity(n as usize);
    let start = Instant::now();
    for k in 0..n {
        let mut recs = Vec::new();
        an.begin_frame(k);
        for row in frames[(k % PERIOD) as usize].chunks_exact(SIDE) {
            an.push_row(row, &mut |r: &Record| recs.push(*r))
                .map_err(|e| anyhow::anyhow!("{e:?}"))?;
        }
        an.end_frame(&mut |r| recs.push(*r));
        per_frame.push(recs);
    }
    let an_us = start.elapsed().as_secs_f64() / f64::from(n) * 1e6;

    let mut signals = Signals::<100>::jiang2019();
    let mut ctrl =
        Controller::new(FeederConfig::jiang2019()).map_err(|e| anyhow::anyhow!("{e:?}"))?;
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
    let records = per_frame.iter().map(Vec::len).sum::<usize>() as f64 / f64::from(n);
    let share = ctrl_us / an_us * 100.0;
    let ram = std::mem::size_of::<Signals<100>>() + std::mem::size_of::<Controller>();
    println!(
        "analyser {an_us:.1} us/frame ({records:.1} records/frame); signals + controller \
         {:.1} ns/frame = {share:.3} % of the analyser; state {ram} bytes (signals with a 1 s \
         window of 100 blocks + controller)",
        ctrl_us * 1e3
    );
    println!(
        "{}",
        json!({
            "bench": "feeder",
            "analyser_us_per_frame": an_us,
            "controller_ns_per_frame": ctrl_us * 1e3,
            "controller_share_percent": share,
            "records_per_frame": records,
            "state_bytes": ram,
        })
    );
    Ok(())
}
