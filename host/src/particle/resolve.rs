//! A `--shape` name as a DEM body: a built-in P1-P3 (the clumps of the paper's clustering method on
//! the generated silhouettes of `builtin`, or the superquadric ellipsoid of Figure 3's axes), a
//! clump CSV file, or a set of clumps.

use std::path::Path;

use nalgebra::Vector3;

use super::set::NamedClump;
use crate::dem::shape::{Clump, ClumpMass, Model, Shape, ShapeError, builtin};

/// What the output says about the built-in multi-sphere shapes P1-P3.
pub const BUILTIN_CLUMP_NOTE: &str = "built-in multi-sphere P1-P3: clumps of the paper's clustering \
method (particle::builtin) on generated silhouettes fitted to Figure 3's axes and sphericity, not the \
paper's SEM silhouettes";

/// The shape named on the command line: a built-in P1-P3, or a clump CSV file (multi-sphere only).
/// Built-in multi-sphere shapes are the clumps of [`super::builtin`]; the superquadric is the paper's
/// ellipsoid of Figure 3's axes. Clumps get their mass properties by `mass`. Returns the shape and
/// the note the output carries.
pub fn resolve_shape(
    name: &str,
    model: Model,
    mass: ClumpMass,
) -> Result<(Shape, Option<String>), ShapeError> {
    if super::builtin::target(name).is_ok() {
        return match model {
            Model::MultiSphere => {
                let spheres: Vec<(Vector3<f64>, f64)> = super::builtin::clump_spheres(name)
                    .map_err(|e| ShapeError::Invalid(e.to_string()))?
                    .iter()
                    .map(|s| (Vector3::from(s.centre), s.radius))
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

/// The DEM clumps of a loaded set, mass properties by `mass`.
pub fn clumps_of(set: &[NamedClump], mass: ClumpMass) -> Result<Vec<Shape>, ShapeError> {
    set.iter()
        .map(|c| {
            let spheres: Vec<(Vector3<f64>, f64)> = c
                .spheres
                .iter()
                .map(|s| (Vector3::from(s.centre), s.radius))
                .collect();
            Clump::with_mass(&spheres, mass)
                .map(Shape::Clump)
                .map_err(|e| ShapeError::Invalid(format!("{}: {e}", c.path.display())))
        })
        .collect()
}
