//! A solid sphere: the reference body of the verification tests.

use nalgebra::{Matrix3, Vector3};

use super::{MassProps, ShapeGeometry};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    pub radius: f64,
}

impl ShapeGeometry for Sphere {
    fn mass_properties(&self, density: f64) -> MassProps {
        let m = density * 4.0 / 3.0 * std::f64::consts::PI * self.radius.powi(3);
        MassProps {
            mass: m,
            inertia: Vector3::repeat(0.4 * m * self.radius * self.radius),
        }
    }
    fn bounding_radius(&self) -> f64 {
        self.radius
    }
    fn max_contact_radius(&self) -> f64 {
        self.radius
    }
    fn lowest_offset(&self, _rot: &Matrix3<f64>) -> f64 {
        -self.radius
    }
}
