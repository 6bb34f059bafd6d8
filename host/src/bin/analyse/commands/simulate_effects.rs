//! `analyse simulate --effect NAME=VALUE` / `--observe lens`: the batch with effects switched on
//! and/or observed through the lens stand-in; writes what a plain batch writes plus `effects.json`.

use std::path::Path;
use std::time::Instant;

use anyhow::Context;
use rebound_host::camera::Observation;
use rebound_host::effects::{Effect, Effects};
use rebound_host::simulation::batch::Batch;
use rebound_host::simulation::effects::{Setup, simulate, to_table};
use rebound_host::simulation::output::{summarise, write};

/// The effects switched on and the simulation set-up of a batch (`lens`: the baseline is observed
/// through the lens stand-in).
fn setup_of(batch: &Batch, effects: &[(Effect, f64)], lens: bool) -> (Effects, Setup) {
    let mut fx = Effects::default();
    for (e, v) in effects {
        fx.set(*e, *v);
    }
    let setup = Setup {
        shape: batch.shape.clone(),
        material: batch.material,
        vn: batch.vn,
        vt: batch.vt,
        observation: if lens {
            Observation::StandIn
        } else {
            Observation::Ideal
        },
    };
    (fx, setup)
}

pub fn run_with_effects(
    batch: &Batch,
    effects: &[(Effect, f64)],
    lens: bool,
    out: &Path,
) -> anyhow::Result<()> {
    let t0 = Instant::now();
    let (fx, setup) = setup_of(batch, effects, lens);
    let range = batch.shard.map_or(0..batch.n, |s| s.range(batch.n));
    let sims = simulate(&setup, &fx, batch.seed, range).map_err(anyhow::Error::msg)?;
    let table = to_table(&sims);
    let summary = summarise(
        &table,
        &batch.run_info(),
        batch.shard,
        t0.elapsed().as_secs_f64(),
    );
    write(out, &table, &summary).with_context(|| format!("writing {}", out.display()))?;
    let info = serde_json::json!({ "effects": fx, "observe": if lens { "lens" } else { "none" } });
    std::fs::write(
        out.join("effects.json"),
        serde_json::to_string_pretty(&info)?,
    )?;
    let rejected = sims.iter().filter(|s| !s.row.qualified).count();
    println!(
        "{} impacts ({} qualified, {} rejected by the lens or unfinished) with {:?} in {:.2} s -> {}",
        sims.len(),
        sims.len() - rejected,
        rejected,
        fx.active(),
        summary.wall_time_s,
        out.display()
    );
    for name in ["e", "en", "omega2", "dtheta"] {
        if let Some(Some(d)) = summary.observables.get(name) {
            println!(
                "  {name:7} mean {:9.4}  cv {:6.2} %  x50 {:9.4}  span {:6.3}",
                d.mean, d.cv, d.x50, d.span
            );
        }
    }
    Ok(())
}

/// `--effect ... --observe camera`: the batch with effects seen through the rendered lens (effects
/// it cannot express are refused with the reason); collisions.csv holds the measured records as
/// `--observe camera` writes them.
pub fn run_camera_with_effects(
    batch: &Batch,
    effects: &[(Effect, f64)],
    out: &Path,
) -> anyhow::Result<()> {
    use rebound_host::camera::lens::{Lens, LensConfig};
    use rebound_host::camera::lens_batch::table;
    use rebound_host::simulation::rendered::camera_results;
    let t0 = Instant::now();
    let (fx, setup) = setup_of(batch, effects, true);
    let lens = Lens::new(LensConfig {
        seed: batch.seed,
        ..LensConfig::default()
    });
    let range = batch.shard.map_or(0..batch.n, |s| s.range(batch.n));
    let results =
        camera_results(&setup, &fx, batch.seed, range, &lens).map_err(anyhow::Error::msg)?;
    let t = table(&results);
    let summary = summarise(
        &t,
        &batch.run_info(),
        batch.shard,
        t0.elapsed().as_secs_f64(),
    );
    write(out, &t, &summary).with_context(|| format!("writing {}", out.display()))?;
    let info = serde_json::json!({ "effects": fx, "observe": "camera" });
    std::fs::write(
        out.join("effects.json"),
        serde_json::to_string_pretty(&info)?,
    )?;
    let q = t.rows.iter().filter(|r| r.qualified).count();
    println!(
        "camera: {} of {} impacts measured and qualified with {:?} in {:.2} s -> {}",
        q,
        results.len(),
        fx.active(),
        summary.wall_time_s,
        out.display()
    );
    Ok(())
}
