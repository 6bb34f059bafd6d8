//! `analyse bench dem`: 1000 impacts of the built-in P1 clump (the one `simulate --shape P1` uses)
//! and of the P1 superquadric, with the paper's material and Table 4 velocities; with the
//! time-step rule on all cores and on one, then with the fixed 2e-8 s step the YADE and LIGGGHTS
//! comparison timings were taken with.

use std::time::Instant;

use super::BenchError;
use crate::dem::drop::{Impactor, VN_DEFAULT, VT_DEFAULT, run_batch};
use crate::dem::material::ContactMaterial;
use crate::dem::shape::{ClumpMass, Model};
use crate::particle::resolve::resolve_shape;

pub const IMPACTS: u64 = 1000;

/// How many threads a run uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Threads {
    All,
    One,
}

/// The runs of the benchmark: model, fixed time step (none: the rule's), threads, key.
pub const RUNS: [(Model, Option<f64>, Threads, &str); 6] = [
    (Model::MultiSphere, None, Threads::All, "ms"),
    (Model::Superquadric, None, Threads::All, "sq"),
    (Model::MultiSphere, None, Threads::One, "ms_1thread"),
    (Model::Superquadric, None, Threads::One, "sq_1thread"),
    (Model::MultiSphere, Some(2e-8), Threads::All, "ms_dt2e-8"),
    (Model::Superquadric, Some(2e-8), Threads::All, "sq_dt2e-8"),
];

/// The figures of one run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DemRun {
    pub threads: usize,
    /// Parts of the shape (spheres of the clump; 1 for the superquadric).
    pub parts: usize,
    pub wall_s: f64,
    pub impacts_per_s: f64,
    pub mean_dt_s: f64,
    pub mean_steps_per_impact: f64,
    pub unfinished: usize,
}

/// `IMPACTS` impacts of P1 with `model` on `threads`, with the time-step rule or `fixed_dt`.
pub fn run(model: Model, fixed_dt: Option<f64>, threads: Threads) -> Result<DemRun, BenchError> {
    let threads = match threads {
        Threads::All => rayon::current_num_threads(),
        Threads::One => 1,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let (shape, _) = resolve_shape("P1", model, ClumpMass::SumOfSpheres)?;
    let parts = shape.parts();
    let mut imp = Impactor::new(shape, ContactMaterial::default())?;
    imp.fixed_dt = fixed_dt;
    let start = Instant::now();
    let results = pool.install(|| run_batch(&imp, 1, 0..IMPACTS, VN_DEFAULT, VT_DEFAULT, &|| {}));
    let wall = start.elapsed().as_secs_f64();
    let n = results.len() as f64;
    Ok(DemRun {
        threads,
        parts,
        wall_s: wall,
        impacts_per_s: n / wall,
        mean_dt_s: results.iter().map(|r| r.2.dt).sum::<f64>() / n,
        mean_steps_per_impact: results.iter().map(|r| r.2.steps as f64).sum::<f64>() / n,
        unfinished: results.iter().filter(|r| !r.2.finished).count(),
    })
}
