//! `analyse bench tracker`: what tracking and impact analysis add to the front end, at 50
//! particles in view on 384 x 384 frames (`rebound_host::bench::tracker`). Each particle falls at
//! 3.6 px/frame, rebounds at 1.5 px/frame (one impact per 120 frames) and re-enters at the top, so
//! tracks are born, impact and die all the time.

use rebound_host::bench::tracker;
use serde_json::json;

pub fn run() -> anyhow::Result<()> {
    let r = tracker::run()?;
    let side = tracker::SIDE;
    println!(
        "{} frames of {side}x{side}, {} particles: front end {:.1} us/frame, tracker + \
         impact {:.1} us/frame ({:.1} % of the front end), whole analyser {:.1} us/frame",
        r.frames,
        r.particles,
        r.frontend_us_per_frame,
        r.tracker_impact_us_per_frame,
        r.tracker_overhead_percent,
        r.analyser_us_per_frame
    );
    println!(
        "mean live tracks {:.1}, {} impacts ({} qualified), {} records; analyser state {} bytes",
        r.mean_live_tracks, r.impacts, r.qualified, r.records, r.analyser_state_bytes
    );
    let rejected: serde_json::Map<String, serde_json::Value> = r
        .rejected
        .iter()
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
            "frames": r.frames,
            "particles": r.particles,
            "frontend_us_per_frame": r.frontend_us_per_frame,
            "tracker_impact_us_per_frame": r.tracker_impact_us_per_frame,
            "analyser_us_per_frame": r.analyser_us_per_frame,
            "tracker_overhead_percent": r.tracker_overhead_percent,
            "mean_live_tracks": r.mean_live_tracks,
            "impacts": r.impacts,
            "qualified": r.qualified,
            "rejected": rejected,
            "analyser_state_bytes": r.analyser_state_bytes,
        })
    );
    Ok(())
}
