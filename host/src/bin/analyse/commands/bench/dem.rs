//! `analyse bench dem`: 1000 impacts of the built-in P1 clump (the one `simulate --shape P1` uses)
//! and of the P1 superquadric, on all cores (rayon), with the paper's material and Table 4
//! velocities; once with the time-step rule and once with the fixed 2e-8 s step of the
//! YADE/LIGGGHTS comparison timings.

use std::time::Instant;

use rebound_host::dem::drop::{Impactor, VN_DEFAULT, VT_DEFAULT, run_batch};
use rebound_host::dem::material::ContactMaterial;
use rebound_host::dem::shape::{ClumpMass, Model};
use rebound_host::particle::resolve::resolve_shape;
use serde_json::json;

const IMPACTS: u64 = 1000;

pub fn run() -> anyhow::Result<()> {
    let all = rayon::current_num_threads();
    let mut figures = serde_json::Map::new();
    // The rule's step on all cores and on one, then the 2e-8 s step the YADE and LIGGGHTS timings
    // were taken with.
    for (model, fixed_dt, threads, key) in [
        (Model::MultiSphere, None, all, "ms"),
        (Model::Superquadric, None, all, "sq"),
        (Model::MultiSphere, None, 1, "ms_1thread"),
        (Model::Superquadric, None, 1, "sq_1thread"),
        (Model::MultiSphere, Some(2e-8), all, "ms_dt2e-8"),
        (Model::Superquadric, Some(2e-8), all, "sq_dt2e-8"),
    ] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()?;
        let (shape, _) = resolve_shape("P1", model, ClumpMass::SumOfSpheres)?;
        let parts = shape.parts();
        let mut imp = Impactor::new(shape, ContactMaterial::default())?;
        imp.fixed_dt = fixed_dt;
        let start = Instant::now();
        let results =
            pool.install(|| run_batch(&imp, 1, 0..IMPACTS, VN_DEFAULT, VT_DEFAULT, &|| {}));
        let wall = start.elapsed().as_secs_f64();
        let n = results.len() as f64;
        let dt = results.iter().map(|r| r.2.dt).sum::<f64>() / n;
        let steps = results.iter().map(|r| r.2.steps as f64).sum::<f64>() / n;
        let unfinished = results.iter().filter(|r| !r.2.finished).count();
        let rate = n / wall;
        println!(
            "{key} P1 ({parts} part(s)): {IMPACTS} impacts in {wall:.3} s on {threads} thread(s) = \
             {rate:.0} impacts/s; mean time step {:.3} us ({:.0} steps/impact), {unfinished} unfinished",
            dt * 1e6,
            steps
        );
        figures.insert(
            key.to_string(),
            json!({
                "impacts": IMPACTS,
                "threads": threads,
                "parts": parts,
                "wall_s": wall,
                "impacts_per_s": rate,
                "mean_dt_s": dt,
                "mean_steps_per_impact": steps,
                "unfinished": unfinished,
            }),
        );
    }
    figures.insert("cores".into(), json!(all));
    figures.insert("bench".into(), json!("dem"));
    println!("{}", serde_json::Value::Object(figures));
    Ok(())
}
