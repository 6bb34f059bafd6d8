//! Sphere against the wall y = 0 (used by spheres and by clumps, per member sphere).

use nalgebra::Vector3;

use super::WallContact;

/// Contact of a sphere of radius `r` whose centre sits at `offset` (world frame) from a body
/// centroid at height `height`. The contact point is the centre's foot on the wall plane.
pub fn contact(id: usize, height: f64, offset: &Vector3<f64>, r: f64) -> Option<WallContact> {
    let y = height + offset.y;
    let overlap = r - y;
    (overlap > 0.0).then(|| WallContact {
        id,
        overlap,
        r_star: r,
        arm: Vector3::new(offset.x, -height, offset.z),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overlap_and_arm() {
        let c = contact(3, 1.0, &Vector3::new(0.5, -0.2, 0.1), 0.9).unwrap();
        assert!((c.overlap - 0.1).abs() < 1e-12);
        assert_eq!(c.arm, Vector3::new(0.5, -1.0, 0.1));
        assert_eq!(c.id, 3);
        assert!(contact(0, 1.0, &Vector3::zeros(), 1.0).is_none());
    }
}
