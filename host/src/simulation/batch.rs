//! One batch of the drop experiment from a description to its outputs (what `analyse simulate`
//! runs, and the demo and benchmark reuse).

use std::path::Path;
use std::time::Instant;

use super::output::{RunInfo, Shard, Summary, summarise, table};
use crate::collisions::CollisionTable;
use crate::dem::drop::{Impactor, STEPS_PER_CONTACT, Spread, run_batch};
use crate::dem::material::{ContactMaterial, MaterialError};
use crate::dem::shape::{Clump, ClumpMass, Model, Shape, ShapeError, builtin};

/// What the output says about the built-in multi-sphere shapes P1-P3.
pub const BUILTIN_CLUMP_NOTE: &str = "built-in multi-sphere P1-P3: clumps of the seed's clustering \
method (shape::builtin) on generated silhouettes fitted to Figure 3's axes and sphericity, not the \
seed's SEM silhouettes";

/// The shape named on the command line: a built-in P1-P3, or a clump CSV file (multi-sphere only).
/// Built-in multi-sphere shapes are the clumps of `shape::builtin`; the superquadric is the seed's
/// ellipsoid of Figure 3's axes. Clumps get their mass properties by `mass`. Returns the shape and
/// the note the output carries.
pub fn resolve_shape(
    name: &str,
    model: Model,
    mass: ClumpMass,
) -> Result<(Shape, Option<String>), ShapeError> {
    if crate::particle::builtin::target(name).is_ok() {
        return match model {
            Model::MultiSphere => {
                let spheres: Vec<(nalgebra::Vector3<f64>, f64)> =
                    crate::particle::builtin::clump_spheres(name)
                        .map_err(|e| ShapeError::Invalid(e.to_string()))?
                        .iter()
                        .map(|s| (nalgebra::Vector3::from(s.centre), s.radius))
                        .collect();
                Ok((
                    Shape::Clump(Clump::with_mass(&spheres, mass)?),
                    Some(BUILTIN_CLUMP_NOTE.to_string()),
                ))
            }
            Model::Superquadric => Ok((builtin(name, model)?, None)),
        };
    }
    if !Path::new(name).is_file() {
        return Err(ShapeError::Unknown(name.to_string()));
    }
    match model {
        Model::MultiSphere => {
            let c = Clump::read_csv(Path::new(name))?;
            let c = if mass == ClumpMass::SumOfSpheres {
                c
            } else {
                Clump::with_mass(&c.spheres(), mass)?
            };
            Ok((Shape::Clump(c), None))
        }
        Model::Superquadric => Err(ShapeError::Invalid(format!(
            "{name}: a clump file describes a multi-sphere body; use --model ms, or P1-P3 for sq"
        ))),
    }
}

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
