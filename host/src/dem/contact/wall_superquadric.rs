//! Superquadric against the wall y = 0: the deepest point from the shape's support function, the
//! overlap along the wall normal, and R* from the local curvature there (both in
//! `dem::shape::superquadric`).

use nalgebra::{Matrix3, Vector3};

use super::WallContact;
use crate::dem::shape::superquadric::{Superquadric, contact_radius, lowest_point};

/// The wall contact of a superquadric whose centroid is at height `height`, if any.
pub fn contact(s: &Superquadric, height: f64, rot: &Matrix3<f64>) -> Option<WallContact> {
    let xb = lowest_point(s, rot);
    let offset = rot * xb;
    let overlap = -(height + offset.y);
    (overlap > 0.0).then(|| WallContact {
        id: 0,
        overlap,
        r_star: contact_radius(s, &xb),
        arm: Vector3::new(offset.x, -height, offset.z),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ellipsoid_resting_on_its_b_axis() {
        // Axis-aligned: the lowest point is (0, -b, 0), where the principal radii are a^2/b and
        // c^2/b, so R* = a c / b.
        let s = Superquadric::new(2.0, 1.0, 3.0, 2.0, 2.0).unwrap();
        let c = contact(&s, 0.9, &Matrix3::identity()).unwrap();
        assert!((c.overlap - 0.1).abs() < 1e-12);
        assert!((c.r_star - 6.0).abs() < 1e-9, "{}", c.r_star);
        assert!((c.arm - Vector3::new(0.0, -0.9, 0.0)).norm() < 1e-12);
        assert!(contact(&s, 1.1, &Matrix3::identity()).is_none());
    }
}
