//! The demo's first part: the shared front end on synthetic frames, against the drawn truth.

use rebound_host::bench::frontend::{compare_with_truth, run_frames};
use rebound_host::experiment::JIANG2019;
use rebound_host::synthetic::blobs::{SyntheticScene, render_frame};
use rebound_shared::{FrameSummary, FrontEnd, FrontEndConfig};

/// Frames the demo streams through the front end.
const DEMO_FRAMES: u32 = 5;

pub fn run() -> anyhow::Result<()> {
    println!(
        "== front end: threshold, labelling, moments (synthetic 384x384 10-bit frames, 50 particles)"
    );
    let scene = SyntheticScene::default();
    let frames = (0..DEMO_FRAMES)
        .map(|i| render_frame(&scene, i))
        .collect::<Result<Vec<_>, _>>()?;
    let cfg = FrontEndConfig::jiang2019();
    let mut fe = FrontEnd::<{ JIANG2019.width_px as usize }, 64>::new(cfg)?;
    let results = run_frames(&mut fe, &frames, 0);
    println!("frame  threshold  polarity      blobs  exact/drawn  dropped  flags");
    for (r, f) in results.iter().zip(&frames) {
        let s = &r.summary;
        let m = compare_with_truth(&r.blobs, &f.truth);
        let note = if s.flags & FrameSummary::BOOTSTRAP != 0 {
            "bootstrap (histogram only)"
        } else {
            ""
        };
        println!(
            "{:>5}  {:>9}  {:<12}  {:>5}  {:>5}/{:<5}  {:>7}  {:#04x} {note}",
            s.frame,
            s.threshold,
            match s.polarity {
                rebound_shared::threshold::Polarity::DarkOnBright => "dark",
                rebound_shared::threshold::Polarity::BrightOnDark => "bright",
            },
            s.blobs,
            m.exact,
            f.truth.len(),
            s.blobs_dropped + s.runs_dropped,
            s.flags
        );
    }
    let (mut found, mut drawn, mut exact, mut worst) = (0, 0, 0, 0.0f64);
    for (r, f) in results.iter().zip(&frames).skip(1) {
        let m = compare_with_truth(&r.blobs, &f.truth);
        (found, drawn, exact) = (
            found + r.blobs.len(),
            drawn + f.truth.len(),
            exact + m.exact,
        );
        worst = worst.max(m.max_centroid_err_px);
    }
    println!(
        "frames 1..{}: {found} blobs found, {drawn} drawn, {exact} with exactly the drawn pixels; \
         largest centroid difference {worst:.4} px",
        DEMO_FRAMES - 1
    );
    let (Some(last), Some(frame)) = (results.last(), frames.last()) else {
        return Ok(());
    };
    println!(
        "a few blobs of frame {} (features in px and degrees):",
        last.summary.frame
    );
    println!("   area   centroid x, y      major / minor   orientation  aspect  vs drawn");
    for b in last.blobs.iter().take(5) {
        let f = b.features();
        let truth = frame.truth.iter().find(|t| t.bbox == b.bbox);
        let verdict = match truth {
            Some(t) if t.moments == b.moments => "same pixels, same moments".to_string(),
            Some(t) => format!("differs: drawn area {}", t.moments.m00),
            None => "not drawn".to_string(),
        };
        println!(
            "  {:>5}  {:>7.2},{:>7.2}   {:>6.2} / {:<6.2}  {:>9.2}   {:>6.3}  {verdict}",
            f.area,
            f.cx(),
            f.cy(),
            f.major(),
            f.minor(),
            f.orientation_deg(),
            f.aspect()
        );
    }
    Ok(())
}
