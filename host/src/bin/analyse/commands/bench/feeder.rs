//! `analyse bench feeder`: what the on-line signals and the feeder controller add to the
//! firmware's per-frame work, against the whole analyser on the tracker benchmark's frames
//! (`rebound_host::bench::feeder`).

use rebound_host::bench::feeder;
use serde_json::json;

pub fn run() -> anyhow::Result<()> {
    let r = feeder::run()?;
    println!(
        "analyser {:.1} us/frame ({:.1} records/frame); signals + controller \
         {:.1} ns/frame = {:.3} % of the analyser; state {} bytes (signals with a 1 s \
         window of 100 blocks + controller)",
        r.analyser_us_per_frame,
        r.records_per_frame,
        r.controller_ns_per_frame,
        r.controller_share_percent,
        r.state_bytes
    );
    println!(
        "{}",
        json!({
            "bench": "feeder",
            "analyser_us_per_frame": r.analyser_us_per_frame,
            "controller_ns_per_frame": r.controller_ns_per_frame,
            "controller_share_percent": r.controller_share_percent,
            "records_per_frame": r.records_per_frame,
            "state_bytes": r.state_bytes,
        })
    );
    Ok(())
}
