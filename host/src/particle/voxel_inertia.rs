//! Mass properties of the UNION of spheres (overlaps counted once) by integration over a voxel grid:
//! every voxel whose centre lies in at least one sphere contributes its mass at its centre plus its
//! own cube inertia. Converges as the voxel size shrinks (error ~ voxel / radius); a check of Eq.
//! 20-22 and the way to get clumps with overlapping spheres right.

use super::SphereSpec;
use super::mass::MassProperties;
use rayon::prelude::*;

/// Integrate over a grid of `cells` voxels along the longest side of the spheres' bounding box.
pub fn union_mass_properties(spheres: &[SphereSpec], density: f64, cells: usize) -> MassProperties {
    let empty = MassProperties {
        mass: 0.0,
        centre: [0.0; 3],
        inertia: [[0.0; 3]; 3],
    };
    if spheres.is_empty() || cells == 0 {
        return empty;
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for s in spheres {
        for a in 0..3 {
            lo[a] = lo[a].min(s.centre[a] - s.radius);
            hi[a] = hi[a].max(s.centre[a] + s.radius);
        }
    }
    let h = (0..3).map(|a| hi[a] - lo[a]).fold(0.0, f64::max) / cells as f64;
    if h <= 0.0 {
        return empty;
    }
    let n: Vec<usize> = (0..3)
        .map(|a| ((hi[a] - lo[a]) / h).ceil() as usize)
        .collect();
    // Raw moments per z slice (mass, first, second), summed in a fixed order: thread-count independent.
    let slices: Vec<[f64; 10]> = (0..n[2])
        .into_par_iter()
        .map(|k| {
            let z = lo[2] + (k as f64 + 0.5) * h;
            let mut acc = [0.0f64; 10];
            let near: Vec<&SphereSpec> = spheres
                .iter()
                .filter(|s| (s.centre[2] - z).abs() < s.radius)
                .collect();
            for j in 0..n[1] {
                let y = lo[1] + (j as f64 + 0.5) * h;
                for i in 0..n[0] {
                    let x = lo[0] + (i as f64 + 0.5) * h;
                    let inside = near.iter().any(|s| {
                        let d = [x - s.centre[0], y - s.centre[1], z - s.centre[2]];
                        d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < s.radius * s.radius
                    });
                    if inside {
                        let p = [x, y, z];
                        acc[0] += 1.0;
                        acc[1] += x;
                        acc[2] += y;
                        acc[3] += z;
                        let mut t = 4;
                        for a in 0..3 {
                            for b in a..3 {
                                acc[t] += p[a] * p[b];
                                t += 1;
                            }
                        }
                    }
                }
            }
            acc
        })
        .collect();
    let mut sum = [0.0f64; 10];
    for s in &slices {
        for (a, b) in sum.iter_mut().zip(s) {
            *a += b;
        }
    }
    let dm = density * h * h * h;
    let mass = sum[0] * dm;
    if sum[0] == 0.0 {
        return empty;
    }
    let centre = [sum[1] / sum[0], sum[2] / sum[0], sum[3] / sum[0]];
    // Second central moments; each voxel adds its own cube inertia m h^2 / 6 on the diagonal.
    let raw = |a: usize, b: usize| {
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        let t = 4 + [0, 3, 5][a] + (b - a);
        sum[t] * dm - mass * centre[a] * centre[b]
    };
    let mut inertia = [[0.0; 3]; 3];
    let trace = raw(0, 0) + raw(1, 1) + raw(2, 2);
    for a in 0..3 {
        for b in 0..3 {
            inertia[a][b] = if a == b {
                trace - raw(a, a) + mass * h * h / 6.0
            } else {
                -raw(a, b)
            };
        }
    }
    MassProperties {
        mass,
        centre,
        inertia,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particle::mass::clump_mass_properties;

    #[test]
    fn one_sphere_matches_the_closed_form() {
        let s = [SphereSpec {
            centre: [1.0, -2.0, 0.5],
            radius: 0.3,
        }];
        let v = union_mass_properties(&s, 1500.0, 120);
        let e = clump_mass_properties(&s, 1500.0);
        assert!((v.mass / e.mass - 1.0).abs() < 0.01);
        assert!((v.inertia[0][0] / e.inertia[0][0] - 1.0).abs() < 0.02);
        assert!(v.inertia[0][1].abs() < 1e-3 * e.inertia[0][0]);
    }

    #[test]
    fn overlap_is_counted_once() {
        let a = SphereSpec {
            centre: [0.0; 3],
            radius: 1.0,
        };
        let v = union_mass_properties(&[a, a], 1.0, 80);
        assert!((v.mass / (4.0 / 3.0 * std::f64::consts::PI) - 1.0).abs() < 0.01);
    }
}
