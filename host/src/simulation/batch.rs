//! One batch of the drop experiment from a description to its outputs (what `analyse simulate`
//! runs, and the demo and benchmark reuse).

use std::time::Instant;

use super::output::{RunInfo, Shard, Summary, summarise, table};
use crate::collisions::CollisionTable;
use crate::dem::drop::{Impactor, STEPS_PER_CONTACT, Spread, run_batch};
use crate::dem::material::{ContactMaterial, MaterialError};
use crate::dem::shape::{ClumpMass, Model, Shape};

/// Everything a batch needs.
#[derive(Clone, Debug)]
pub struct Batch {
    pub model: Model,
    pub shape_name: String,
    pub shape: Shape,
    pub shape_note: Option<String>,
    /// How the clump's mass properties were computed (recorded; the shape already has them).
    pub clump_mass: ClumpMass,
    pub material: ContactMaterial,
    pub seed: u64,
    pub n: u64,
    pub vn: Spread,
    pub vt: Spread,
    pub shard: Option<Shard>,
}

/// The time-step rule as the summary states it.
pub const TIME_STEP_RULE: &str = "dt = t_c / steps_per_contact, t_c = 2.868 (m^2/(R E*^2 |v1|))^(1/5) \
with m the body mass and R the largest contact radius of the shape; force-free flight between \
contacts in long steps that cannot reach the wall";

impl Batch {
    pub fn run_info(&self) -> RunInfo {
        RunInfo {
            model: self.model.name().to_string(),
            shape: self.shape_name.clone(),
            shape_note: self.shape_note.clone(),
            clump_mass: (self.model == Model::MultiSphere).then_some(self.clump_mass),
            seed: self.seed,
            n: self.n,
            vn: self.vn,
            vt: self.vt,
            material: self.material,
            steps_per_contact: STEPS_PER_CONTACT,
            time_step_rule: TIME_STEP_RULE.to_string(),
        }
    }

    /// Run the batch (or its shard); `done` is called once per particle.
    pub fn run(
        &self,
        done: &(dyn Fn() + Sync),
    ) -> Result<(CollisionTable, Summary), MaterialError> {
        let start = Instant::now();
        let imp = Impactor::new(self.shape.clone(), self.material)?;
        let range = self.shard.map_or(0..self.n, |s| s.range(self.n));
        let results = run_batch(&imp, self.seed, range, self.vn, self.vt, done);
        let t = table(&results);
        let wall = start.elapsed().as_secs_f64();
        let s = summarise(&t, &self.run_info(), self.shard, wall);
        Ok((t, s))
    }
}
