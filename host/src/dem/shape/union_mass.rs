//! Mass properties of the union of overlapping spheres by voxel integration: the exact alternative
//! to Eq. 20-22, which count overlapping volume twice.

use nalgebra::{Matrix3, Vector3};

/// Volume, centroid and inertia tensor (about the centroid, per unit density) of the union of
/// `spheres`, on a grid with `cells` voxels along the longest side of their bounding box (voxel
/// centres inside any sphere count; each voxel adds its own cube inertia).
pub fn union_moments(
    spheres: &[(Vector3<f64>, f64)],
    cells: usize,
) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let lo = spheres
        .iter()
        .fold(Vector3::repeat(f64::INFINITY), |m, (c, r)| {
            m.inf(&(c - Vector3::repeat(*r)))
        });
    let hi = spheres
        .iter()
        .fold(Vector3::repeat(f64::NEG_INFINITY), |m, (c, r)| {
            m.sup(&(c + Vector3::repeat(*r)))
        });
    let h = (hi - lo).max() / cells.max(1) as f64;
    let n = (hi - lo).map(|l| ((l / h).ceil() as usize).max(1));
    let mut inside = vec![false; n.x * n.y * n.z];
    for (c, r) in spheres {
        let first = ((c - Vector3::repeat(*r) - lo) / h).map(|v| v.floor().max(0.0) as usize);
        let last = ((c + Vector3::repeat(*r) - lo) / h).map(|v| v.ceil() as usize);
        for i in first.x..last.x.min(n.x) {
            let x = lo.x + (i as f64 + 0.5) * h - c.x;
            for j in first.y..last.y.min(n.y) {
                let y = lo.y + (j as f64 + 0.5) * h - c.y;
                let rest = r * r - x * x - y * y;
                if rest < 0.0 {
                    continue;
                }
                for k in first.z..last.z.min(n.z) {
                    let z = lo.z + (k as f64 + 0.5) * h - c.z;
                    if z * z <= rest {
                        inside[(i * n.y + j) * n.z + k] = true;
                    }
                }
            }
        }
    }
    let dv = h * h * h;
    let (mut vol, mut first_m, mut second) = (0.0, Vector3::zeros(), Matrix3::zeros());
    for i in 0..n.x {
        for j in 0..n.y {
            for k in 0..n.z {
                if inside[(i * n.y + j) * n.z + k] {
                    let p = lo + Vector3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * h;
                    vol += dv;
                    first_m += p * dv;
                    second += p * p.transpose() * dv;
                }
            }
        }
    }
    let centroid = first_m / vol;
    // Second moment about the centroid, then the inertia tensor; plus the voxels' own h^2/6.
    let central = second - centroid * centroid.transpose() * vol;
    let tensor = Matrix3::identity() * (central.trace() + vol * h * h / 6.0) - central;
    (vol, centroid, tensor)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_and_overlapping_pair_match_closed_forms() {
        let pi = std::f64::consts::PI;
        let (v, c, t) = union_moments(&[(Vector3::new(1.0, 2.0, 3.0), 1.0)], 120);
        assert!((v / (4.0 / 3.0 * pi) - 1.0).abs() < 3e-3, "{v}");
        assert!((c - Vector3::new(1.0, 2.0, 3.0)).norm() < 1e-9);
        assert!((t[(0, 0)] / (0.4 * v) - 1.0).abs() < 5e-3);
        assert!(t[(0, 1)].abs() < 1e-9);
        // Two unit spheres 1 apart: union = 2 V - lens, lens = pi (4r + d)(2r - d)^2 / 12.
        let (v, c, _) = union_moments(
            &[(Vector3::zeros(), 1.0), (Vector3::new(1.0, 0.0, 0.0), 1.0)],
            150,
        );
        let union = 2.0 * 4.0 / 3.0 * pi - pi * 5.0 / 12.0;
        assert!((v / union - 1.0).abs() < 3e-3, "{v} {union}");
        assert!((c.x - 0.5).abs() < 1e-3);
    }

    #[test]
    fn one_sphere_matches_eq_20_22() {
        let s = [(Vector3::new(1.0, -2.0, 0.5), 0.3)];
        let (v, _, t) = union_moments(&s, 120);
        let vol = 4.0 / 3.0 * std::f64::consts::PI * 0.3f64.powi(3);
        assert!((v / vol - 1.0).abs() < 0.01);
        assert!((t[(0, 0)] / (0.4 * vol * 0.09) - 1.0).abs() < 0.02);
        assert!(t[(0, 1)].abs() < 1e-3 * t[(0, 0)]);
    }

    #[test]
    fn a_doubled_sphere_is_counted_once() {
        let a = (Vector3::zeros(), 1.0);
        let (v, _, _) = union_moments(&[a, a], 80);
        assert!((v / (4.0 / 3.0 * std::f64::consts::PI) - 1.0).abs() < 0.01);
    }
}
