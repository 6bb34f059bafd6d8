//! A `--shape` name as a DEM body: a built-in P1-P3 (the clumps of the paper's clustering method on
//! the generated silhouettes of `builtin`, or the superquadric ellipsoid of Figure 3's axes), a
//! clump CSV file, or a set of clumps.

use std::path::Path;

use nalgebra::Vector3;

use super::set::{NamedClump, read_clump};
use super::{ParticleError, SphereSpec};
use crate::dem::shape::{Clump, ClumpMass, Model, Shape, Superquadric};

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
) -> Result<(Shape, Option<String>), ParticleError> {
    if let Ok(t) = super::builtin::target(name) {
        return match model {
            Model::MultiSphere => {
                let spheres = members(&super::builtin::clump_spheres(name)?);
                Ok((
                    Shape::Clump(Clump::with_mass(&spheres, mass)?),
                    Some(BUILTIN_CLUMP_NOTE.to_string()),
                ))
            }
            // Figure 3's axes in um; dividing by 1e6 rounds exactly as the literal 199e-6 would.
            Model::Superquadric => Ok((
                Shape::Superquadric(Superquadric::spheroid(t.major_um / 1e6, t.minor_um / 1e6)?),
                None,
            )),
        };
    }
    if !Path::new(name).is_file() {
        // A name that looks like a path is a missing file, not a mistyped built-in name.
        let looks_like_path = name.contains(['/', '\\', '.']);
        if looks_like_path {
            return Err(ParticleError::File {
                path: name.to_string(),
                message: if Path::new(name).exists() {
                    "not a file (a clump CSV `x_m,y_m,z_m,r_m` in metres is expected)".into()
                } else {
                    "no such file (a clump CSV `x_m,y_m,z_m,r_m` in metres, or P1, P2, P3)".into()
                },
            });
        }
        return Err(ParticleError::UnknownShape(name.to_string()));
    }
    match model {
        Model::MultiSphere => {
            let spheres = members(&read_clump(Path::new(name))?);
            let clump = Clump::with_mass(&spheres, mass).map_err(|e| ParticleError::File {
                path: name.to_string(),
                message: e.to_string(),
            })?;
            Ok((Shape::Clump(clump), None))
        }
        Model::Superquadric => Err(ParticleError::Invalid(format!(
            "{name}: a clump file describes a multi-sphere body; use --model ms, or P1-P3 for sq"
        ))),
    }
}

/// The model-form variants of a `--shape` (the diagnosis's model-form candidates): for a
/// multi-sphere body a coarser clustering (the first 60 % of its spheres, the largest, as the
/// clustering chose them) and, for a built-in, a finer one (fill 0.75 instead of 0.6); for a
/// superquadric blockier bodies (n1 = n2 = 3 and 4 instead of 2). Each as (candidate, variant, shape).
pub fn form_variants(
    name: &str,
    shape: &Shape,
    mass: ClumpMass,
) -> Result<Vec<(String, String, Shape)>, ParticleError> {
    let mut out = Vec::new();
    match shape {
        Shape::Clump(c) => {
            let all = c.spheres();
            if all.len() >= 4 {
                let keep = (all.len() * 3).div_ceil(5);
                out.push((
                    "clustering".into(),
                    format!("coarser ({keep} of {} spheres)", all.len()),
                    Shape::Clump(Clump::with_mass(&all[..keep], mass)?),
                ));
            }
            if super::builtin::target(name).is_ok() {
                out.push((
                    "clustering".into(),
                    "finer (fill 0.75)".into(),
                    reclustered(name, 0.75, mass)?,
                ));
            }
        }
        Shape::Superquadric(q) => {
            for n in [3.0, 4.0] {
                out.push((
                    "blockiness".into(),
                    format!("n1 = n2 = {n}"),
                    Shape::Superquadric(Superquadric::new(q.a, q.b, q.c, n, n)?),
                ));
            }
        }
        _ => {}
    }
    Ok(out)
}

/// Built-in `name` (P1-P3) clustered with fill `fill` (see `builtin::clump_spheres_with_fill`).
pub fn reclustered(name: &str, fill: f64, mass: ClumpMass) -> Result<Shape, ParticleError> {
    let spheres = members(&super::builtin::clump_spheres_with_fill(name, fill)?);
    Ok(Shape::Clump(Clump::with_mass(&spheres, mass)?))
}

/// Sphere specifications as the DEM's (centre, radius) members.
fn members(spheres: &[SphereSpec]) -> Vec<(Vector3<f64>, f64)> {
    spheres
        .iter()
        .map(|s| (Vector3::from(s.centre), s.radius))
        .collect()
}

/// The DEM clumps of a loaded set, mass properties by `mass`.
pub fn clumps_of(set: &[NamedClump], mass: ClumpMass) -> Result<Vec<Shape>, ParticleError> {
    set.iter()
        .map(|c| {
            Clump::with_mass(&members(&c.spheres), mass)
                .map(Shape::Clump)
                .map_err(|e| ParticleError::File {
                    path: c.path.display().to_string(),
                    message: e.to_string(),
                })
        })
        .collect()
}
