//! `analyse bench lens`: the measurement lens over 1000 DEM drop starts (P1, both models), on all
//! cores (`rebound_host::bench::lens`).

use rebound_host::bench::lens::{self, PARTICLES};
use rebound_host::camera::lens::{Lens, LensConfig};
use rebound_host::dem::shape::Model;
use serde_json::json;

pub fn run() -> anyhow::Result<()> {
    let threads = rayon::current_num_threads();
    let lens = Lens::new(LensConfig::default());
    let mut figures = serde_json::Map::new();
    for (model, key) in [(Model::Superquadric, "sq"), (Model::MultiSphere, "ms")] {
        let r = lens::run(&lens, model)?;
        println!(
            "{key} P1: {PARTICLES} particles in {:.2} s on {threads} thread(s) = {:.0} \
             particles/s (target >= 2000); {} measured, {} qualified; mean window \
             {:.0} px x {} frames",
            r.wall_s, r.particles_per_s, r.measured, r.qualified, r.mean_window_px, r.frames
        );
        figures.insert(
            key.into(),
            json!({"particles": PARTICLES, "wall_s": r.wall_s, "particles_per_s": r.particles_per_s,
                   "measured": r.measured, "qualified": r.qualified, "mean_window_px": r.mean_window_px}),
        );
    }
    figures.insert("bench".into(), json!("lens"));
    figures.insert("threads".into(), json!(threads));
    println!("{}", serde_json::Value::Object(figures));
    Ok(())
}
