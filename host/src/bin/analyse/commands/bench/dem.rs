//! `analyse bench dem`: 1000 impacts of the built-in P1 clump and of its superquadric, on all
//! cores and on one, with the time-step rule and with a fixed 2e-8 s step
//! (`rebound_host::bench::dem`).

use rebound_host::bench::dem::{self, IMPACTS, RUNS};
use serde_json::json;

pub fn run() -> anyhow::Result<()> {
    let mut figures = serde_json::Map::new();
    for (model, fixed_dt, threads, key) in RUNS {
        let r = dem::run(model, fixed_dt, threads)?;
        println!(
            "{key} P1 ({} part(s)): {IMPACTS} impacts in {:.3} s on {} thread(s) = \
             {:.0} impacts/s; mean time step {:.3} us ({:.0} steps/impact), {} unfinished",
            r.parts,
            r.wall_s,
            r.threads,
            r.impacts_per_s,
            r.mean_dt_s * 1e6,
            r.mean_steps_per_impact,
            r.unfinished
        );
        figures.insert(
            key.to_string(),
            json!({
                "impacts": IMPACTS,
                "threads": r.threads,
                "parts": r.parts,
                "wall_s": r.wall_s,
                "impacts_per_s": r.impacts_per_s,
                "mean_dt_s": r.mean_dt_s,
                "mean_steps_per_impact": r.mean_steps_per_impact,
                "unfinished": r.unfinished,
            }),
        );
    }
    figures.insert("cores".into(), json!(rayon::current_num_threads()));
    figures.insert("bench".into(), json!("dem"));
    println!("{}", serde_json::Value::Object(figures));
    Ok(())
}
