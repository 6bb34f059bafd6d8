//! `analyse bench diagnose`: one diagnosis of 1000 measured impacts with all candidates (built-in
//! multi-sphere P1, lens stand-in, default options), the "measured" impacts simulated with a hidden
//! rolling resistance; the median wall time of the repeats against the 60 s target.

use std::time::Instant;

use super::BenchError;
use crate::camera::Observation;
use crate::dem::shape::{ClumpMass, Model};
use crate::diagnose::Options;
use crate::diagnose::measured::Measured;
use crate::diagnose::run::diagnose;
use crate::effects::{Effect, Effects};
use crate::particle::resolve::resolve_shape;
use crate::simulation::effects::{Setup, qualified_rows, simulate};

pub const MEASURED: usize = 1000;
pub const TARGET_S: f64 = 60.0;

/// The figures of `analyse bench diagnose`.
#[derive(Clone, Debug, PartialEq)]
pub struct DiagnoseBench {
    /// Wall time of each repeat, ascending.
    pub wall_s: Vec<f64>,
    pub median_s: f64,
    pub verdict: String,
}

pub fn run(repeats: usize) -> Result<DiagnoseBench, BenchError> {
    let (shape, _) = resolve_shape("P1", Model::MultiSphere, ClumpMass::SumOfSpheres)?;
    let setup = Setup::jiang2019(shape, Observation::StandIn);
    let hidden = Effects::default().with(Effect::RollingResistance, 0.2);
    // Draw until 1000 impacts qualify, as a measurement would report them.
    let mut rows = Vec::new();
    let mut next = 0;
    while rows.len() < MEASURED {
        rows.extend(qualified_rows(&simulate(
            &setup,
            &hidden,
            0xbe_4c,
            next..next + 1000,
        )?));
        next += 1000;
    }
    rows.truncate(MEASURED);
    let m = Measured::Impacts(rows);
    let mut walls = Vec::new();
    let mut verdict = String::new();
    for _ in 0..repeats.max(1) {
        let t = Instant::now();
        let (d, _) = diagnose(&setup, &m, &Options::default())?;
        walls.push(t.elapsed().as_secs_f64());
        verdict = d.verdict.effect;
    }
    walls.sort_by(f64::total_cmp);
    Ok(DiagnoseBench {
        median_s: walls[walls.len() / 2],
        wall_s: walls,
        verdict,
    })
}
