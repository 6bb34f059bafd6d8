//! `analyse bench diagnose`: one diagnosis of 1000 measured impacts with all candidates (built-in
//! multi-sphere P1, lens stand-in, default options), the "measured" impacts simulated with a hidden
//! rolling resistance; the median wall time of the repeats against the 60 s target.

use std::time::Instant;

use rebound_host::camera::Observation;
use rebound_host::dem::drop::{VN_DEFAULT, VT_DEFAULT};
use rebound_host::dem::material::{ContactMaterial, NormalForce};
use rebound_host::dem::shape::{ClumpMass, Model};
use rebound_host::diagnose::Options;
use rebound_host::diagnose::measured::Measured;
use rebound_host::diagnose::run::diagnose;
use rebound_host::effects::{Effect, Effects};
use rebound_host::particle::resolve::resolve_shape;
use rebound_host::simulation::effects::{Setup, qualified_rows, simulate};
use serde_json::json;

const MEASURED: usize = 1000;
const TARGET_S: f64 = 60.0;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Timed repeats (the median is reported).
    #[arg(long, default_value_t = 3)]
    repeats: usize,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let (shape, _) = resolve_shape("P1", Model::MultiSphere, ClumpMass::SumOfSpheres)?;
    let setup = Setup {
        shape,
        material: ContactMaterial {
            normal_force: NormalForce::Tensile,
            ..ContactMaterial::default()
        },
        vn: VN_DEFAULT,
        vt: VT_DEFAULT,
        observation: Observation::StandIn,
    };
    let hidden = Effects::default().with(Effect::RollingResistance, 0.2);
    // Draw until 1000 impacts qualify, as a measurement would report them.
    let mut rows = Vec::new();
    let mut next = 0;
    while rows.len() < MEASURED {
        rows.extend(qualified_rows(
            &simulate(&setup, &hidden, 0xbe_4c, next..next + 1000).map_err(anyhow::Error::msg)?,
        ));
        next += 1000;
    }
    rows.truncate(MEASURED);
    let m = Measured::Impacts(rows);
    let mut walls = Vec::new();
    let mut verdict = String::new();
    for _ in 0..a.repeats.max(1) {
        let t = Instant::now();
        let (d, _) = diagnose(&setup, &m, &Options::default()).map_err(anyhow::Error::msg)?;
        walls.push(t.elapsed().as_secs_f64());
        verdict = d.verdict.effect;
    }
    walls.sort_by(f64::total_cmp);
    let median = walls[walls.len() / 2];
    let threads = rayon::current_num_threads();
    println!(
        "diagnose: {MEASURED} measured impacts, {} candidates: median {median:.1} s wall over {} \
         repeat(s) on {threads} thread(s) = {:.2} of the {TARGET_S:.0} s target (verdict {verdict})",
        rebound_host::effects::ALL.len(),
        walls.len(),
        median / TARGET_S
    );
    println!(
        "{}",
        json!({"bench": "diagnose", "measured": MEASURED, "threads": threads, "wall_s": walls,
               "median_s": median, "ratio_to_target": median / TARGET_S, "verdict": verdict})
    );
    Ok(())
}
