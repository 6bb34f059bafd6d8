//! Multi-sphere particle (Section 3.2.1): rigidly joined spheres of one density. Mass, centroid and
//! inertia by Eq. 20-22 (sums over the member spheres, overlaps counted as the paper counts them),
//! then stored in the principal frame: centroid at the origin, axes the principal axes.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use super::union_mass::union_moments;
use super::{MassProps, ShapeError, ShapeGeometry};

/// Smallest member radius the DEM takes (m): 0.1 um, a tenth of a micrometre-scale particle's
/// finest feature; the time step (proportional to the radius) stays above ~1e-10 s.
pub const MIN_RADIUS: f64 = 1e-7;
/// Largest member radius, and farthest centre from the clump's origin (m): far above any
/// particle, low enough that no mass or inertia overflows.
pub const MAX_RADIUS: f64 = 1e3;

#[derive(Clone, Debug, PartialEq)]
pub struct Clump {
    /// Member centres in the principal frame.
    pub centers: Vec<Vector3<f64>>,
    pub radii: Vec<f64>,
    /// Principal moments per unit density (Eq. 22 diagonalised).
    inertia_per_density: Vector3<f64>,
    volume: f64,
    bounding: f64,
    max_radius: f64,
    /// Radius of the sphere of the members' summed volume, cbrt(sum r^3) (the camera draws a
    /// clump's shadow gain and its far-out-of-focus disc with it).
    equivalent_radius: f64,
}

/// How a clump's mass properties are computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ClumpMass {
    /// Eq. 20-22 of the paper: sums over the member spheres (overlaps counted twice).
    SumOfSpheres,
    /// The union of the spheres by voxel integration (this many voxels along the longest side).
    Voxel(usize),
}

impl Clump {
    /// A clump from spheres `(centre, radius)` in any frame, mass properties by Eq. 20-22.
    pub fn new(spheres: &[(Vector3<f64>, f64)]) -> Result<Self, ShapeError> {
        Self::with_mass(spheres, ClumpMass::SumOfSpheres)
    }

    /// The member spheres `(centre, radius)` in the principal frame.
    pub fn spheres(&self) -> Vec<(Vector3<f64>, f64)> {
        self.centers
            .iter()
            .copied()
            .zip(self.radii.iter().copied())
            .collect()
    }

    /// A clump with mass properties computed by `method`.
    pub fn with_mass(
        spheres: &[(Vector3<f64>, f64)],
        method: ClumpMass,
    ) -> Result<Self, ShapeError> {
        if spheres.is_empty() {
            return Err(ShapeError::Invalid(
                "a clump needs at least one sphere".into(),
            ));
        }
        for (i, (c, r)) in spheres.iter().enumerate() {
            if !(*r > 0.0 && r.is_finite() && c.iter().all(|v| v.is_finite())) {
                return Err(ShapeError::Invalid(format!(
                    "sphere {}: centre ({}, {}, {}) radius {r} (radius must be > 0, all finite)",
                    i + 1,
                    c.x,
                    c.y,
                    c.z
                )));
            }
            if !(MIN_RADIUS..=MAX_RADIUS).contains(r) || c.amax() > MAX_RADIUS {
                return Err(ShapeError::Invalid(format!(
                    "sphere {}: radius {r:e} m, centre {:e} m from the origin: radii must lie in \
                     {MIN_RADIUS:e}..={MAX_RADIUS:e} m and centres within {MAX_RADIUS:e} m (the \
                     time step scales with the radius: a degenerate one never finishes)",
                    i + 1,
                    c.amax()
                )));
            }
        }
        let (volume, centroid, tensor) = match method {
            ClumpMass::SumOfSpheres => sum_of_spheres(spheres),
            ClumpMass::Voxel(cells) => union_moments(spheres, cells.clamp(8, 1000)),
        };
        let eig = SymmetricEigen::new(tensor);
        let mut axes = eig.eigenvectors;
        if axes.determinant() < 0.0 {
            let flipped = -axes.column(2);
            axes.set_column(2, &flipped);
        }
        let centers: Vec<Vector3<f64>> = spheres
            .iter()
            .map(|s| axes.transpose() * (s.0 - centroid))
            .collect();
        let radii: Vec<f64> = spheres.iter().map(|s| s.1).collect();
        let bounding = centers
            .iter()
            .zip(&radii)
            .map(|(c, r)| c.norm() + r)
            .fold(0.0, f64::max);
        let max_radius = radii.iter().copied().fold(0.0, f64::max);
        let equivalent_radius = radii.iter().map(|r| r * r * r).sum::<f64>().cbrt();
        Ok(Self {
            centers,
            radii,
            inertia_per_density: eig.eigenvalues,
            volume,
            bounding,
            max_radius,
            equivalent_radius,
        })
    }

    pub fn len(&self) -> usize {
        self.radii.len()
    }

    pub fn is_empty(&self) -> bool {
        self.radii.is_empty()
    }

    /// Volume (mass per density): the sum of the members (Eq. 20) or the voxel union.
    pub fn volume(&self) -> f64 {
        self.volume
    }

    /// cbrt(sum r^3): the radius of one sphere of the members' summed volume.
    pub fn equivalent_radius(&self) -> f64 {
        self.equivalent_radius
    }
}

/// Eq. 20-22: volume (mass per density), centroid, inertia tensor about it per density.
fn sum_of_spheres(spheres: &[(Vector3<f64>, f64)]) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let vol = |r: f64| 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let volume: f64 = spheres.iter().map(|s| vol(s.1)).sum();
    let centroid = spheres.iter().map(|s| s.0 * vol(s.1)).sum::<Vector3<f64>>() / volume;
    let mut tensor = Matrix3::zeros(); // own inertia + parallel axis
    for (c, r) in spheres {
        let d = c - centroid;
        let m = vol(*r);
        tensor += Matrix3::identity() * (0.4 * m * r * r)
            + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * m;
    }
    (volume, centroid, tensor)
}

impl ShapeGeometry for Clump {
    fn mass_properties(&self, density: f64) -> MassProps {
        MassProps {
            mass: density * self.volume,
            inertia: self.inertia_per_density * density,
        }
    }
    fn bounding_radius(&self) -> f64 {
        self.bounding
    }
    fn max_contact_radius(&self) -> f64 {
        self.max_radius
    }
    fn lowest_offset(&self, rot: &Matrix3<f64>) -> f64 {
        let up = rot.row(1);
        self.centers
            .iter()
            .zip(&self.radii)
            .map(|(c, r)| up.dot(&c.transpose()) - r)
            .fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_spheres_mass_centroid_and_principal_inertia() {
        let s = [
            (Vector3::new(1.0, 1.0, 0.0), 1.0),
            (Vector3::new(3.0, 1.0, 0.0), 1.0),
        ];
        let c = Clump::new(&s).unwrap();
        let m = c.mass_properties(2.0);
        let mi = 2.0 * 4.0 / 3.0 * std::f64::consts::PI;
        assert!((m.mass - 2.0 * mi).abs() < 1e-12);
        // Centroid at the origin of the principal frame, members at distance 1 from it.
        assert!((c.centers[0] + c.centers[1]).norm() < 1e-12);
        assert!((c.centers[0].norm() - 1.0).abs() < 1e-12);
        let mut i: Vec<f64> = m.inertia.iter().copied().collect();
        i.sort_by(f64::total_cmp);
        let own = 0.4 * mi;
        assert!((i[0] - 2.0 * own).abs() < 1e-9);
        assert!((i[1] - (2.0 * own + 2.0 * mi)).abs() < 1e-9);
        assert_eq!(c.bounding_radius(), 2.0);
    }

    #[test]
    fn voxel_mass_removes_the_double_counted_overlap() {
        let s = [(Vector3::zeros(), 1.0), (Vector3::new(1.0, 0.0, 0.0), 1.0)];
        let sum = Clump::new(&s).unwrap();
        let vox = Clump::with_mass(&s, ClumpMass::Voxel(150)).unwrap();
        let lens = std::f64::consts::PI * 5.0 / 12.0;
        assert!(((sum.volume() - vox.volume()) / lens - 1.0).abs() < 0.02);
        // Disjoint spheres: both methods agree.
        let d = [(Vector3::zeros(), 1.0), (Vector3::new(3.0, 0.0, 0.0), 0.5)];
        let (a, b) = (
            Clump::new(&d).unwrap(),
            Clump::with_mass(&d, ClumpMass::Voxel(200)).unwrap(),
        );
        assert!((a.volume() / b.volume() - 1.0).abs() < 5e-3);
        let sorted = |c: &Clump| {
            let mut v: Vec<f64> = c.mass_properties(1.0).inertia.iter().copied().collect();
            v.sort_by(f64::total_cmp);
            Vector3::new(v[0], v[1], v[2])
        };
        let (ia, ib) = (sorted(&a), sorted(&b));
        assert!((ia - ib).norm() < 1e-2 * ia.norm(), "{ia:?} {ib:?}");
    }
}
