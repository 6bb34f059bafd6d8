//! Superquadric (Eq. 24): ((|x|/a)^n2 + (|y|/b)^n2)^(n1/n2) + (|z|/c)^n1 = 1 in the body frame,
//! half-lengths a, b, c, blockiness n1, n2 >= 2. Its axes are principal axes by symmetry.
//! Volume and inertia in closed form after Jaklic, Leonardis and Solina (2000), with their
//! eps1 = 2/n1, eps2 = 2/n2.

use nalgebra::{Matrix3, Vector3};

use super::{MassProps, ShapeError, ShapeGeometry, WallContact};
use crate::dem::contact::wall_superquadric;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Superquadric {
    pub a: f64,
    pub b: f64,
    pub c: f64,
    pub n1: f64,
    pub n2: f64,
}

fn beta(x: f64, y: f64) -> f64 {
    (libm::lgamma(x) + libm::lgamma(y) - libm::lgamma(x + y)).exp()
}

impl Superquadric {
    pub fn new(a: f64, b: f64, c: f64, n1: f64, n2: f64) -> Result<Self, ShapeError> {
        let pos = |v: f64| v > 0.0 && v.is_finite();
        if !(pos(a) && pos(b) && pos(c)) {
            return Err(ShapeError::Invalid(format!(
                "superquadric half-lengths must be > 0, got {a}, {b}, {c}"
            )));
        }
        if !(n1 >= 2.0 && n2 >= 2.0 && n1.is_finite() && n2.is_finite()) {
            return Err(ShapeError::Invalid(format!(
                "superquadric blockiness must be >= 2 (convex), got n1 = {n1}, n2 = {n2}"
            )));
        }
        Ok(Self { a, b, c, n1, n2 })
    }

    /// The seed's ellipsoid: a = b = Lminor/2, c = Lmajor/2, n1 = n2 = 2 (full axis lengths given).
    pub fn seed_ellipsoid(major: f64, minor: f64) -> Result<Self, ShapeError> {
        Self::new(minor / 2.0, minor / 2.0, major / 2.0, 2.0, 2.0)
    }

    pub fn volume(&self) -> f64 {
        let (e1, e2) = (2.0 / self.n1, 2.0 / self.n2);
        2.0 * self.a
            * self.b
            * self.c
            * e1
            * e2
            * beta(e1 / 2.0 + 1.0, e1)
            * beta(e2 / 2.0, e2 / 2.0)
    }

    /// Largest curvature radius of an ellipsoid with these half-lengths (cap of the contact radius).
    pub fn max_curvature_radius(&self) -> f64 {
        let hi = self.a.max(self.b).max(self.c);
        let lo = self.a.min(self.b).min(self.c);
        hi * hi / lo
    }
}

impl ShapeGeometry for Superquadric {
    fn mass_properties(&self, density: f64) -> MassProps {
        let (a, b, c) = (self.a, self.b, self.c);
        let (e1, e2) = (2.0 / self.n1, 2.0 / self.n2);
        let k = 0.5 * density * a * b * c * e1 * e2;
        let t1 = beta(1.5 * e2, 0.5 * e2) * beta(0.5 * e1, 2.0 * e1 + 1.0);
        let t2 = 4.0 * c * c * beta(0.5 * e2, 0.5 * e2 + 1.0) * beta(1.5 * e1, e1 + 1.0);
        MassProps {
            mass: density * self.volume(),
            inertia: Vector3::new(
                k * (b * b * t1 + t2),
                k * (a * a * t1 + t2),
                k * (a * a + b * b) * t1,
            ),
        }
    }
    fn bounding_radius(&self) -> f64 {
        // The superquadric lies inside its box; for n <= 2 also inside the ellipsoid, whose
        // radius is max(a, b, c). The box diagonal bounds every case.
        if self.n1 <= 2.0 && self.n2 <= 2.0 {
            self.a.max(self.b).max(self.c)
        } else {
            (self.a * self.a + self.b * self.b + self.c * self.c).sqrt()
        }
    }
    fn max_contact_radius(&self) -> f64 {
        self.max_curvature_radius()
    }
    fn lowest_offset(&self, rot: &Matrix3<f64>) -> f64 {
        (rot * wall_superquadric::lowest_point(self, rot)).y
    }
    fn wall_contacts(&self, height: f64, rot: &Matrix3<f64>, out: &mut Vec<WallContact>) {
        if let Some(c) = wall_superquadric::contact(self, height, rot) {
            out.push(c);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_and_ellipsoid_in_closed_form() {
        let s = Superquadric::new(2.0, 2.0, 2.0, 2.0, 2.0).unwrap();
        let m = s.mass_properties(3.0);
        let v = 4.0 / 3.0 * std::f64::consts::PI * 8.0;
        assert!((m.mass / (3.0 * v) - 1.0).abs() < 1e-12);
        assert!((m.inertia.x / (0.4 * m.mass * 4.0) - 1.0).abs() < 1e-12);
        let e = Superquadric::new(1.0, 2.0, 3.0, 2.0, 2.0).unwrap();
        let m = e.mass_properties(1.0);
        let i_ref = Vector3::new(4.0 + 9.0, 1.0 + 9.0, 1.0 + 4.0) * (m.mass / 5.0);
        assert!((m.inertia - i_ref).norm() < 1e-12 * i_ref.norm());
        assert!(Superquadric::new(1.0, 1.0, 1.0, 1.5, 2.0).is_err());
    }

    #[test]
    fn blocky_volume_and_inertia_match_grid_integration() {
        let s = Superquadric::new(1.0, 0.8, 1.3, 4.0, 3.0).unwrap();
        let m = s.mass_properties(1.0);
        let n = 120;
        let (mut vol, mut ixx, mut izz) = (0.0, 0.0, 0.0);
        let h = [
            2.0 * s.a / n as f64,
            2.0 * s.b / n as f64,
            2.0 * s.c / n as f64,
        ];
        let dv = h[0] * h[1] * h[2];
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    let x = -s.a + (i as f64 + 0.5) * h[0];
                    let y = -s.b + (j as f64 + 0.5) * h[1];
                    let z = -s.c + (k as f64 + 0.5) * h[2];
                    let f = ((x / s.a).abs().powf(s.n2) + (y / s.b).abs().powf(s.n2))
                        .powf(s.n1 / s.n2)
                        + (z / s.c).abs().powf(s.n1);
                    if f <= 1.0 {
                        vol += dv;
                        ixx += (y * y + z * z) * dv;
                        izz += (x * x + y * y) * dv;
                    }
                }
            }
        }
        assert!((m.mass / vol - 1.0).abs() < 5e-3, "{} {vol}", m.mass);
        assert!((m.inertia.x / ixx - 1.0).abs() < 5e-3);
        assert!((m.inertia.z / izz - 1.0).abs() < 5e-3);
    }
}
