//! `analyse bench diagnose`: one diagnosis of 1000 measured impacts with all candidates, timed
//! against the 60 s target (`rebound_host::bench::diagnose`).

use rebound_host::bench::diagnose::{self, MEASURED, TARGET_S};
use serde_json::json;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Timed repeats (the median is reported).
    #[arg(long, default_value_t = 3)]
    repeats: usize,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let r = diagnose::run(a.repeats)?;
    let threads = rayon::current_num_threads();
    println!(
        "diagnose: {MEASURED} measured impacts, {} candidates: median {:.1} s wall over {} \
         repeat(s) on {threads} thread(s) = {:.2} of the {TARGET_S:.0} s target (verdict {})",
        rebound_host::effects::ALL.len(),
        r.median_s,
        r.wall_s.len(),
        r.median_s / TARGET_S,
        r.verdict
    );
    println!(
        "{}",
        json!({"bench": "diagnose", "measured": MEASURED, "threads": threads, "wall_s": r.wall_s,
               "median_s": r.median_s, "ratio_to_target": r.median_s / TARGET_S, "verdict": r.verdict})
    );
    Ok(())
}
