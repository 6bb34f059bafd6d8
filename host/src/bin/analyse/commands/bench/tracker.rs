//! `analyse bench tracker`: what tracking and impact analysis add to the front end, at 50
//! particles in view on 384 x 384 frames (the paper's worst case), with the shared analyser as the
//! firmware runs it. Each particle falls at 3.6 px/frame, rebounds at 1.5 px/frame (one impact per
//! 120 frames) and re-enters at the top, so tracks are born, impact and die all the time. Times
//! are wall clock on a possibly shared machine: the overhead ratio is the figure to read.

use std::hint::black_box;
use std::time::Instant;

use rebound_shared::analyser::{Analyser, AnalyserConfig};
use rebound_shared::frontend::FrontEnd;
use rebound_shared::impact::ImpactAnalyser;
use rebound_shared::record::{Record, Reject};
use rebound_shared::track::{Observation, Tracker};
use serde_json::json;

pub(crate) const SIDE: usize = 384;
pub(crate) const PERIOD: u32 = 120;
const PARTICLES: u32 = 50;
const LOOPS: u32 = 10;

/// Centre of particle `i` in frame `k` (10 columns, 5 particles per column ~86 px apart).
fn centre(i: u32, k: u32) -> (f64, f64) {
    let (c, r) = (i % 10, i / 10);
    let tau = f64::from((k + r * 24 + c * 5) % PERIOD);
    // Rebound to the right so that it clears the next particle of its column falling behind it.
    let (dx, y) = if tau < 90.0 {
        (0.0, 20.0 + 3.6 * tau)
    } else {
        (0.8 * (tau - 90.0), 344.0 - 1.5 * (tau - 90.0))
    };
    (15.0 + 38.0 * f64::from(c) + dx, y)
}

pub(crate) fn render(k: u32) -> Vec<u16> {
    let mut img = vec![900u16; SIDE * SIDE];
    for i in 0..PARTICLES {
        let (cx, cy) = centre(i, k);
        let (x0, y0) = ((cx - 4.0) as usize, (cy - 4.0).max(0.0) as usize);
        for y in y0..(y0 + 9).min(SIDE) {
            for x in x0..(x0 + 9).min(SIDE) {
                let (dx, dy) = (x as f64 - cx, y as f64 - cy);
                if dx * dx / 12.0 + dy * dy / 7.0 <= 1.0 {
                    img[y * SIDE + x] = 120;
                }
            }
        }
    }
    img
}

pub fn run() -> anyhow::Result<()> {
    let frames: Vec<Vec<u16>> = (0..PERIOD).map(render).collect();
    let cfg = AnalyserConfig {
        track_points: false,
        ..AnalyserConfig::jiang2019()
    };
    let n = PERIOD * LOOPS;

    // Front end alone, keeping the observations for the tracker-only pass.
    let mut fe = FrontEnd::<SIDE, 64>::new(cfg.frontend).map_err(|e| anyhow::anyhow!("{e:?}"))?;
    let mut obs: Vec<Vec<Observation>> = Vec::with_capacity(n as usize);
    let start = Instant::now();
    for k in 0..n {
        let img = &frames[(k % PERIOD) as usize];
        let mut blobs = Vec::with_capacity(64);
        fe.begin_frame(k);
        for row in img.chunks_exact(SIDE) {
            fe.push_row(row, &mut |b| blobs.push(b))
                .map_err(|e| anyhow::anyhow!("{e:?}"))?;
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
    let mut ia = ImpactAnalyser::<64>::new(cfg.impact).map_err(|e| anyhow::anyhow!("{e:?}"))?;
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
    let mut an = Analyser::<SIDE, 64, 64>::new(cfg).map_err(|e| anyhow::anyhow!("{e:?}"))?;
    let mut records = 0u64;
    let start = Instant::now();
    for k in 0..n {
        an.begin_frame(k);
        for row in frames[(k % PERIOD) as usize].chunks_exact(SIDE) {
            an.push_row(row, &mut |r: &Record| {
                black_box(r);
            })
            .map_err(|e| anyhow::anyhow!("{e:?}"))?;
        }
        an.end_frame(&mut |r| {
            records += 1;
            black_box(r);
        });
    }
    let an_s = start.elapsed().as_secs_f64();

    let per = |s: f64| s / f64::from(n) * 1e6;
    let overhead = track_s / fe_s * 100.0;
    let size = std::mem::size_of::<Analyser<SIDE, 64, 64>>();
    println!(
        "{n} frames of {SIDE}x{SIDE}, {PARTICLES} particles: front end {:.1} us/frame, tracker + \
         impact {:.1} us/frame ({overhead:.1} % of the front end), whole analyser {:.1} us/frame",
        per(fe_s),
        per(track_s),
        per(an_s)
    );
    println!(
        "mean live tracks {:.1}, {impacts} impacts ({qualified} qualified), {records} records; \
         analyser state {size} bytes",
        live as f64 / f64::from(n)
    );
    let rejected: serde_json::Map<String, serde_json::Value> = Reject::NAMES
        .iter()
        .zip(reasons)
        .filter(|(_, n)| *n > 0)
        .map(|(name, n)| (name.to_string(), json!(n)))
        .collect();
    println!(
        "rejected by reason: {}",
        serde_json::Value::Object(rejected.clone())
    );
    println!(
        "{}",
        json!({
            "bench": "tracker",
            "frames": n,
            "particles": PARTICLES,
            "frontend_us_per_frame": per(fe_s),
            "tracker_impact_us_per_frame": per(track_s),
            "analyser_us_per_frame": per(an_s),
            "tracker_overhead_percent": overhead,
            "mean_live_tracks": live as f64 / f64::from(n),
            "impacts": impacts,
            "qualified": qualified,
            "rejected": rejected,
            "analyser_state_bytes": size,
        })
    );
    Ok(())
}
