//! Multi-sphere clump against the wall y = 0: each member sphere touches on its own (its index is
//! the contact's id, so each keeps its own tangential history).

use nalgebra::Matrix3;

use super::{WallContact, wall_sphere};
use crate::dem::shape::{Clump, ShapeGeometry};

/// Append the contacts of clump `c` whose centroid is at `height` with orientation `rot`.
pub fn contacts(c: &Clump, height: f64, rot: &Matrix3<f64>, out: &mut Vec<WallContact>) {
    // Cull by the bounding sphere, then by each member's height (one row of the rotation).
    if height >= c.bounding_radius() {
        return;
    }
    let up = rot.row(1);
    for (i, (m, r)) in c.centers.iter().zip(&c.radii).enumerate() {
        let y = up[0] * m.x + up[1] * m.y + up[2] * m.z;
        if height + y < *r {
            let offset = rot * m;
            if let Some(contact) = wall_sphere::contact(i, height, &offset, *r) {
                out.push(contact);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn only_members_below_their_radius_touch() {
        // Two spheres along x at +-1 (radius 0.5 and 0.8), the clump's centroid at height 0.7.
        let c = Clump::new(&[
            (Vector3::new(-1.0, 0.0, 0.0), 0.5),
            (Vector3::new(1.0, 0.0, 0.0), 0.8),
        ])
        .unwrap();
        let mut out = Vec::new();
        contacts(&c, 0.7, &Matrix3::identity(), &mut out);
        assert_eq!(out.len(), 1);
        let r = out[0].r_star;
        assert_eq!(r, 0.8);
        assert!((out[0].overlap - 0.1).abs() < 1e-12);
        out.clear();
        contacts(&c, 0.9, &Matrix3::identity(), &mut out);
        assert!(out.is_empty());
    }
}
