//! Contact laws and contact detection, one file per pair (as parry organises it): the wall is the
//! plane y = 0 with its normal +y pointing into the half-space the particle lives in.

pub mod hertz;
pub mod surface;
pub mod wall_clump;
pub mod wall_sphere;
pub mod wall_superquadric;

use nalgebra::{Matrix3, Vector3};

use crate::dem::shape::Shape;

/// One contact of a body with the wall at this step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallContact {
    /// Which part touches (member sphere index; 0 for a sphere or superquadric), for the
    /// tangential history and the contact statistics.
    pub id: usize,
    /// Overlap along the wall normal (> 0).
    pub overlap: f64,
    /// Contact radius R* of the Hertz law (the member sphere's radius, or the local curvature radius).
    pub r_star: f64,
    /// Contact point (on the wall plane) minus the body centroid, world frame.
    pub arm: Vector3<f64>,
}

/// Append the wall contacts of `shape` with its centroid at `height` and body-to-world `rot`.
pub fn wall_contacts(shape: &Shape, height: f64, rot: &Matrix3<f64>, out: &mut Vec<WallContact>) {
    match shape {
        Shape::Sphere(s) => {
            out.extend(wall_sphere::contact(0, height, &Vector3::zeros(), s.radius))
        }
        Shape::Clump(c) => wall_clump::contacts(c, height, rot, out),
        Shape::Superquadric(s) => out.extend(wall_superquadric::contact(s, height, rot)),
    }
}
