//! The 3-D body the spheres are grown in (steps 1-3 of the paper's Section 3.2.1, or a CT voxel body
//! for step 4 directly), held as the field of inscribed-sphere radii: for every voxel centre, the
//! radius of the largest sphere centred there that stays inside the body.
//!
//! Radii are in voxel units. A voxel's centre lies at (i + 0.5, j + 0.5, k + 0.5); the body's
//! boundary is taken half-way between an inside and an outside voxel centre, so the radius at a voxel
//! is its exact Euclidean distance to the nearest outside voxel centre minus 0.5.

use super::ParticleError;
use super::edt::squared_edt;
use super::mask::Mask;
use rayon::prelude::*;

/// A sphere in voxel units of its body's grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VoxSphere {
    pub centre: [f64; 3],
    pub radius: f64,
}

/// The voxel body: grid size, inscribed radius per voxel (negative outside), particle volume.
#[derive(Clone, Debug)]
pub struct Body {
    pub dims: [usize; 3],
    pub radius: Vec<f32>,
    /// Particle volume V_P in voxel units (area x depth for an extruded silhouette).
    pub volume: f64,
    /// S1, the first sphere (step 2-3 for a silhouette; the largest inscribed sphere for CT).
    pub first: VoxSphere,
    /// Position of voxel (0, 0, 0)'s corner in the source grid (pixels/voxels), to map back.
    pub origin: [f64; 3],
    /// The body's depth d(S1) for an extruded silhouette, in voxels; the z extent for CT.
    pub depth: f64,
}

const OUTSIDE: f32 = -1.0;

/// Largest voxel body accepted (4 bytes a voxel for the field, twice during the growth: ~1 GB).
pub const MAX_VOXELS: usize = 120_000_000;

fn check_size(voxels: usize) -> Result<(), ParticleError> {
    if voxels > MAX_VOXELS {
        return Err(ParticleError::Invalid(format!(
            "the voxel body would have {voxels} voxels (limit {MAX_VOXELS}); bin the image \
             (--bin K) so the particle spans fewer pixels"
        )));
    }
    Ok(())
}

impl Body {
    /// Steps 1-3: the largest inscribed circle S1 of the silhouette (exact EDT), extrusion to depth
    /// d(S1), S1 moved to the mid-plane z = d(S1)/2. The body is a prism, so the distance from a voxel
    /// to its boundary is exactly the smaller of the in-plane distance and the distance to the two
    /// faces, which gives the same field as a 3-D transform of the extruded voxels, without it.
    pub fn extrude(mask: &Mask) -> Result<Body, ParticleError> {
        let (x0, y0, x1, y1) = mask.bounding_box()?;
        // One background pixel around the crop, so the grid edge counts as outside.
        let (w, h) = (x1 - x0 + 3, y1 - y0 + 3);
        let local: Vec<bool> = (0..w * h)
            .map(|i| {
                let (x, y) = ((i % w) as i64, (i / w) as i64);
                mask.get(x + x0 as i64 - 1, y + y0 as i64 - 1)
            })
            .collect();
        let area = local.iter().filter(|&&b| b).count() as f64;
        let d2 = squared_edt(&local, &[w, h]);
        let (best, best_d2) =
            d2.iter().enumerate().fold(
                (0usize, 0.0f32),
                |acc, (i, &d)| if d > acc.1 { (i, d) } else { acc },
            );
        let r1 = f64::from(best_d2).sqrt() - 0.5;
        if r1 <= 0.0 {
            return Err(ParticleError::Invalid(
                "the silhouette is thinner than a pixel".into(),
            ));
        }
        let depth = 2.0 * r1;
        let nz = (depth.round() as usize).max(1);
        check_size(w * h * nz)?;
        // In-plane radius once per pixel; each plane is its minimum with the distance to the faces.
        let planar: Vec<f32> = d2
            .iter()
            .map(|&d| {
                if d > 0.0 {
                    (f64::from(d).sqrt() - 0.5) as f32
                } else {
                    OUTSIDE
                }
            })
            .collect();
        let mut radius = vec![OUTSIDE; w * h * nz];
        radius
            .par_chunks_mut(w * h)
            .enumerate()
            .for_each(|(k, plane)| {
                let zc = k as f64 + 0.5;
                let dz = (zc.min(depth - zc)).max(0.0) as f32;
                for (cell, &r) in plane.iter_mut().zip(&planar) {
                    if r >= 0.0 {
                        *cell = r.min(dz);
                    }
                }
            });
        Ok(Body {
            dims: [w, h, nz],
            radius,
            volume: area * depth,
            first: VoxSphere {
                centre: [
                    (best % w) as f64 + 0.5,
                    (best / w) as f64 + 0.5,
                    depth / 2.0,
                ],
                radius: r1,
            },
            origin: [x0 as f64 - 1.0, y0 as f64 - 1.0, 0.0],
            depth,
        })
    }

    /// Step 4 directly, for a 3-D voxel body (a stack of binary CT slices, x fastest, then y, then
    /// slice z): exact 3-D EDT, S1 the largest inscribed sphere.
    pub fn from_voxels(inside: &[bool], dims: [usize; 3]) -> Result<Body, ParticleError> {
        let [nx, ny, nz] = dims;
        if nx == 0 || ny == 0 || nz == 0 || inside.len() != nx * ny * nz {
            return Err(ParticleError::Invalid(format!(
                "voxel stack of {nx} x {ny} x {nz} with {} values",
                inside.len()
            )));
        }
        let (w, h, d) = (nx + 2, ny + 2, nz + 2);
        check_size(w * h * d)?;
        let mut padded = vec![false; w * h * d];
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    padded[(k + 1) * w * h + (j + 1) * w + i + 1] =
                        inside[k * nx * ny + j * nx + i];
                }
            }
        }
        let volume = padded.iter().filter(|&&b| b).count() as f64;
        if volume == 0.0 {
            return Err(ParticleError::Invalid(
                "the voxel stack holds no particle voxels".into(),
            ));
        }
        let d2 = squared_edt(&padded, &[w, h, d]);
        let radius: Vec<f32> = d2
            .iter()
            .map(|&q| {
                if q > 0.0 {
                    (f64::from(q).sqrt() - 0.5) as f32
                } else {
                    OUTSIDE
                }
            })
            .collect();
        let (best, r1) = radius
            .iter()
            .enumerate()
            .fold(
                (0usize, f32::MIN),
                |acc, (i, &r)| if r > acc.1 { (i, r) } else { acc },
            );
        let centre = [
            (best % w) as f64 + 0.5,
            ((best / w) % h) as f64 + 0.5,
            (best / (w * h)) as f64 + 0.5,
        ];
        Ok(Body {
            dims: [w, h, d],
            radius,
            volume,
            first: VoxSphere {
                centre,
                radius: f64::from(r1),
            },
            origin: [-1.0, -1.0, -1.0],
            depth: nz as f64,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn oversized_body_is_an_error_not_an_allocation() {
        let mask = Mask::from_fn(1000, 1000, |x, y| {
            (x - 500.0).powi(2) + (y - 500.0).powi(2) < 490.0 * 490.0
        });
        let e = Body::extrude(&mask).unwrap_err().to_string();
        assert!(e.contains("--bin"), "{e}");
        assert!(Body::extrude(&mask.binned(4).unwrap()).is_ok());
    }

    #[test]
    fn prism_field_equals_3d_transform_of_the_extruded_voxels() {
        let mask = Mask::from_fn(30, 24, |x, y| {
            let e = ((x - 15.0) / 12.0).powi(2) + ((y - 12.0) / 8.0).powi(2) < 1.0;
            e && !(x > 18.0 && y < 9.0)
        });
        let body = Body::extrude(&mask).unwrap();
        let [w, h, nz] = body.dims;
        // The extruded voxels: the transforms agree up to the rounding of the depth to whole voxels.
        let inside: Vec<bool> = body.radius.iter().map(|&r| r >= 0.0).collect();
        let vox = Body::from_voxels(&inside, [w, h, nz]).unwrap();
        let tol = (nz as f64 - body.depth).abs() as f32 + 1e-4;
        for k in 0..nz {
            for j in 0..h {
                for i in 0..w {
                    let a = body.radius[k * w * h + j * w + i];
                    let b = vox.radius[(k + 1) * (w + 2) * (h + 2) + (j + 1) * (w + 2) + i + 1];
                    if a >= 0.0 {
                        assert!((a - b).abs() <= tol, "{a} vs {b} at {i},{j},{k}");
                    }
                }
            }
        }
        assert!(
            (body.first.radius - 7.5).abs() < 1.0,
            "S1 radius {}",
            body.first.radius
        );
    }
}
