//! The superquadric (Eq. 24) fitted to a silhouette by its image moments, Section 3.2.2:
//! a = b = Lminor / 2, c = Lmajor / 2 with L the FULL axes (twice the value Eq. 8-9 print, see
//! `metrics`), so a, b, c are half-lengths as Eq. 24 wants. n1 = n2 = 2 gives the paper's ellipsoid.
//! Body frame: c along z, a along x, b along y.

use super::ShapeError;
use serde::{Deserialize, Serialize};

/// Blockiness of the paper's ellipsoid.
pub const DEFAULT_BLOCKINESS: [f64; 2] = [2.0, 2.0];

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Superquadric {
    /// Half-lengths along the body x, y, z axes, metres.
    pub a: f64,
    pub b: f64,
    pub c: f64,
    /// Blockiness exponents n1, n2 of Eq. 24.
    pub n1: f64,
    pub n2: f64,
}

impl Superquadric {
    /// From the full major and minor axes (metres) and the blockiness.
    pub fn from_axes(major: f64, minor: f64, blockiness: [f64; 2]) -> Result<Self, ShapeError> {
        let [n1, n2] = blockiness;
        if !(major > 0.0 && minor > 0.0 && major.is_finite() && minor.is_finite()) {
            return Err(ShapeError::Invalid(format!("axes {major} / {minor} m")));
        }
        if !(n1 >= 2.0 && n2 >= 2.0 && n1.is_finite() && n2.is_finite()) {
            // Below 2 the surface is not convex, which the superquadric contact model assumes.
            return Err(ShapeError::Invalid(format!(
                "blockiness {n1},{n2}: both must be >= 2"
            )));
        }
        Ok(Self {
            a: minor / 2.0,
            b: minor / 2.0,
            c: major / 2.0,
            n1,
            n2,
        })
    }

    /// Eq. 24: negative inside, zero on the surface, positive outside.
    pub fn inside_outside(&self, p: [f64; 3]) -> f64 {
        let xy = (p[0] / self.a).abs().powf(self.n2) + (p[1] / self.b).abs().powf(self.n2);
        xy.powf(self.n1 / self.n2) + (p[2] / self.c).abs().powf(self.n1) - 1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_lengths_from_full_axes() {
        let s = Superquadric::from_axes(199e-6, 148e-6, DEFAULT_BLOCKINESS).unwrap();
        assert_eq!((s.a, s.b, s.c), (74e-6, 74e-6, 99.5e-6));
        assert!(s.inside_outside([0.0, 0.0, 99.5e-6]).abs() < 1e-12);
        assert!(s.inside_outside([74e-6, 0.0, 0.0]).abs() < 1e-12);
        assert!(s.inside_outside([0.0; 3]) < 0.0);
        assert!(Superquadric::from_axes(1.0, 1.0, [1.0, 2.0]).is_err());
    }
}
