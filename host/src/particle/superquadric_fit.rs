//! The superquadric (Eq. 24) fitted to a silhouette by its image moments, Section 3.2.2:
//! a = b = Lminor / 2, c = Lmajor / 2 with L the FULL axes (twice the value Eq. 8-9 print, see
//! `metrics`), so a, b, c are half-lengths as Eq. 24 wants. n1 = n2 = 2 gives the paper's ellipsoid.
//! Body frame: c along z, a along x, b along y.

use super::ParticleError;
use crate::dem::shape::Superquadric;

/// Blockiness of the paper's ellipsoid.
pub const DEFAULT_BLOCKINESS: [f64; 2] = [2.0, 2.0];

/// The superquadric of the full major and minor axes (metres) and the blockiness.
pub fn fit(major: f64, minor: f64, blockiness: [f64; 2]) -> Result<Superquadric, ParticleError> {
    let [n1, n2] = blockiness;
    if !(major > 0.0 && minor > 0.0 && major.is_finite() && minor.is_finite()) {
        return Err(ParticleError::Invalid(format!("axes {major} / {minor} m")));
    }
    if !(n1 >= 2.0 && n2 >= 2.0 && n1.is_finite() && n2.is_finite()) {
        // Below 2 the surface is not convex, which the superquadric contact model assumes.
        return Err(ParticleError::Invalid(format!(
            "blockiness {n1},{n2}: both must be >= 2"
        )));
    }
    Superquadric::new(minor / 2.0, minor / 2.0, major / 2.0, n1, n2)
        .map_err(|e| ParticleError::Invalid(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_lengths_from_full_axes() {
        let s = fit(199e-6, 148e-6, DEFAULT_BLOCKINESS).unwrap();
        assert_eq!((s.a, s.b, s.c), (74e-6, 74e-6, 99.5e-6));
        assert!(s.inside_outside([0.0, 0.0, 99.5e-6]).abs() < 1e-12);
        assert!(s.inside_outside([74e-6, 0.0, 0.0]).abs() < 1e-12);
        assert!(s.inside_outside([0.0; 3]) < 0.0);
        assert!(fit(1.0, 1.0, [1.0, 2.0]).is_err());
    }
}
