//! Contact laws and contact detection, one file per pair (as parry organises it): the wall is the
//! plane y = 0 with its normal +y pointing into the half-space the particle lives in.

pub mod hertz;
pub mod surface;
pub mod wall_sphere;
pub mod wall_superquadric;

use nalgebra::Vector3;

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
