//! The built-in shapes P1-P3 with the axes and sphere counts of the paper's Figure 3.
//!
//! The superquadric is the paper's own construction (ellipsoid a = b = Lminor/2, c = Lmajor/2).
//! The multi-sphere bodies are STAND-INS until clumps generated from the SEM silhouettes replace
//! them: spheres packed greedily into that ellipsoid, largest first (the biggest inscribed sphere
//! at the centre, like the paper's S1), each new centre outside the spheres already placed, radii
//! not below the figure's dmin/dmax, until the figure's number of spheres is reached.

use nalgebra::Vector3;

use super::{Clump, Model, Shape, ShapeError, Superquadric};

/// What the output says about the built-in multi-sphere shapes.
pub const STAND_IN_NOTE: &str = "built-in multi-sphere P1-P3 are stand-in clumps (spheres packed \
into the Figure 3 ellipsoid with its sphere count), not the clumps of the paper's SEM silhouettes";

/// Figure 3: (name, major axis m, minor axis m, number of spheres, dmin/dmax).
const FIGURE3: [(&str, f64, f64, usize, f64); 3] = [
    ("P1", 199e-6, 148e-6, 51, 0.092),
    ("P2", 150e-6, 98e-6, 48, 0.117),
    ("P3", 119e-6, 98e-6, 33, 0.154),
];

/// The built-in shape `name` (P1, P2, P3) for `model`.
pub fn builtin(name: &str, model: Model) -> Result<Shape, ShapeError> {
    let &(_, major, minor, n_spheres, ratio) = FIGURE3
        .iter()
        .find(|f| f.0.eq_ignore_ascii_case(name))
        .ok_or_else(|| ShapeError::Unknown(name.to_string()))?;
    match model {
        Model::Superquadric => Ok(Shape::Superquadric(Superquadric::spheroid(major, minor)?)),
        Model::MultiSphere => Ok(Shape::Clump(Clump::new(&pack_ellipsoid(
            minor / 2.0,
            major / 2.0,
            n_spheres,
            ratio,
        ))?)),
    }
}

/// Radical inverse of `i` in base `b` (Halton sequence): deterministic, evenly spread candidates.
fn halton(mut i: usize, b: usize) -> f64 {
    let (mut f, mut r) = (1.0, 0.0);
    while i > 0 {
        f /= b as f64;
        r += f * (i % b) as f64;
        i /= b;
    }
    r
}

/// Greedy packing of `n` spheres into the spheroid with half-lengths (a, a, c).
fn pack_ellipsoid(a: f64, c: f64, n: usize, ratio: f64) -> Vec<(Vector3<f64>, f64)> {
    let scale = Vector3::new(a, a, c);
    // Surface samples (Fibonacci lattice mapped onto the spheroid) to measure clearances.
    let m = 2000;
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let surface: Vec<Vector3<f64>> = (0..m)
        .map(|k| {
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / m as f64;
            let s = (1.0 - z * z).sqrt();
            let phi = golden * k as f64;
            Vector3::new(s * phi.cos(), s * phi.sin(), z).component_mul(&scale)
        })
        .collect();
    let clearance = |p: &Vector3<f64>| {
        surface
            .iter()
            .map(|s| (s - p).norm())
            .fold(f64::INFINITY, f64::min)
    };
    let mut candidates: Vec<(Vector3<f64>, f64)> = (1..4000)
        .map(|i| {
            Vector3::new(halton(i, 2), halton(i, 3), halton(i, 5)) * 2.0 - Vector3::repeat(1.0)
        })
        .filter(|u| u.norm_squared() < 1.0)
        .map(|u| {
            let p = u.component_mul(&scale);
            (p, clearance(&p))
        })
        .collect();
    candidates.push((Vector3::zeros(), a.min(c)));
    candidates.sort_by(|x, y| y.1.total_cmp(&x.1));
    let r_max = candidates[0].1;
    let mut chosen: Vec<(Vector3<f64>, f64)> = Vec::with_capacity(n);
    for (p, r) in candidates {
        if chosen.len() == n {
            break;
        }
        if chosen.iter().all(|(q, rq)| (p - q).norm() > *rq) {
            chosen.push((p, r.max(ratio * r_max)));
        }
    }
    chosen
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::shape::ShapeGeometry;

    #[test]
    fn stand_ins_have_the_figure3_counts_and_axes() {
        for (name, major, minor, n, _) in FIGURE3 {
            let Shape::Clump(c) = builtin(name, Model::MultiSphere).unwrap() else {
                panic!("not a clump")
            };
            assert_eq!(c.len(), n, "{name}");
            // Fits the spheroid (up to the sampling of its surface) and spans most of it.
            let b = c.bounding_radius();
            assert!(
                b <= major / 2.0 * 1.05 && b > major / 2.0 * 0.8,
                "{name} {b}"
            );
            let rmax = c.radii.iter().copied().fold(0.0, f64::max);
            assert!((rmax - minor / 2.0).abs() < 1e-12);
            let Shape::Superquadric(s) = builtin(name, Model::Superquadric).unwrap() else {
                panic!("not a superquadric")
            };
            assert_eq!((s.a, s.b, s.c), (minor / 2.0, minor / 2.0, major / 2.0));
        }
        assert!(builtin("P4", Model::MultiSphere).is_err());
    }
}
