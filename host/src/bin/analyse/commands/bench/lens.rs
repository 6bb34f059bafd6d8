//! `analyse bench lens`: the measurement lens over 1000 DEM drop starts (P1, both models), on all
//! cores: particles observed per second (flight, window rendering and the shared analyser).

use std::time::Instant;

use rebound_host::camera::lens::{Lens, LensConfig};
use rebound_host::camera::lens_batch::observe_batch;
use rebound_host::dem::drop::{Impactor, VN_DEFAULT, VT_DEFAULT};
use rebound_host::dem::material::ContactMaterial;
use rebound_host::dem::shape::{ClumpMass, Model};
use rebound_host::particle::resolve::resolve_shape;
use serde_json::json;

const PARTICLES: u64 = 1000;

pub fn run() -> anyhow::Result<()> {
    let threads = rayon::current_num_threads();
    let lens = Lens::new(LensConfig::default());
    let mut figures = serde_json::Map::new();
    for (model, key) in [(Model::Superquadric, "sq"), (Model::MultiSphere, "ms")] {
        let (shape, _) = resolve_shape("P1", model, ClumpMass::SumOfSpheres)?;
        let imp = Impactor::new(shape, ContactMaterial::default()).map_err(anyhow::Error::msg)?;
        let start = Instant::now();
        let r = observe_batch(&lens, &imp, 1, 0..PARTICLES, VN_DEFAULT, VT_DEFAULT, &|| {});
        let wall = start.elapsed().as_secs_f64();
        let measured = r.iter().filter(|x| x.measured.is_some()).count();
        let qualified = r
            .iter()
            .filter(|x| x.measured.as_ref().is_some_and(|m| m.qualified))
            .count();
        let px: f64 = r
            .iter()
            .map(|x| f64::from(x.window.w * x.window.h))
            .sum::<f64>()
            / r.len() as f64;
        let rate = PARTICLES as f64 / wall;
        println!(
            "{key} P1: {PARTICLES} particles in {wall:.2} s on {threads} thread(s) = {rate:.0} \
             particles/s (target >= 2000); {measured} measured, {qualified} qualified; mean window \
             {px:.0} px x {} frames",
            r.first().map_or(0, |x| x.frames)
        );
        figures.insert(
            key.into(),
            json!({"particles": PARTICLES, "wall_s": wall, "particles_per_s": rate,
                   "measured": measured, "qualified": qualified, "mean_window_px": px}),
        );
    }
    figures.insert("bench".into(), json!("lens"));
    figures.insert("threads".into(), json!(threads));
    println!("{}", serde_json::Value::Object(figures));
    Ok(())
}
