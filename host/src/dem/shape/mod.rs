//! Particle shapes: a trait for what the DEM needs of a shape's geometry and mass, and an enum for
//! static dispatch. Shapes know nothing of contacts: `dem::contact` finds a shape's wall contacts
//! (one file per pair, as parry organises it).

pub mod clump;
pub mod sphere;
pub mod superquadric;
mod union_mass;

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use thiserror::Error;

pub use clump::{Clump, ClumpMass};
pub use sphere::Sphere;
pub use superquadric::Superquadric;

/// Mass and principal moments of inertia.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassProps {
    pub mass: f64,
    pub inertia: Vector3<f64>,
}

/// What the DEM needs of a shape given in its principal frame (centroid at the origin).
pub trait ShapeGeometry {
    fn mass_properties(&self, density: f64) -> MassProps;
    /// Radius of a sphere about the centroid that contains the body.
    fn bounding_radius(&self) -> f64;
    /// The largest R* a wall contact can have (for the time-step rule).
    fn max_contact_radius(&self) -> f64;
    /// World-y offset of the body's lowest point from the centroid, for body-to-world `rot`.
    fn lowest_offset(&self, rot: &Matrix3<f64>) -> f64;
}

#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    Sphere(Sphere),
    Clump(Clump),
    Superquadric(Superquadric),
}

macro_rules! dispatch {
    ($self:ident, $s:ident => $e:expr) => {
        match $self {
            Shape::Sphere($s) => $e,
            Shape::Clump($s) => $e,
            Shape::Superquadric($s) => $e,
        }
    };
}

impl ShapeGeometry for Shape {
    fn mass_properties(&self, density: f64) -> MassProps {
        dispatch!(self, s => s.mass_properties(density))
    }
    fn bounding_radius(&self) -> f64 {
        dispatch!(self, s => s.bounding_radius())
    }
    fn max_contact_radius(&self) -> f64 {
        dispatch!(self, s => s.max_contact_radius())
    }
    fn lowest_offset(&self, rot: &Matrix3<f64>) -> f64 {
        dispatch!(self, s => s.lowest_offset(rot))
    }
}

impl Shape {
    /// Number of parts that can touch the wall separately (member spheres; 1 otherwise).
    pub fn parts(&self) -> usize {
        match self {
            Shape::Clump(c) => c.len(),
            _ => 1,
        }
    }
}

/// The shape representation of the paper (Section 3.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Model {
    /// Multi-sphere (`ms`).
    #[serde(rename = "ms")]
    MultiSphere,
    /// Superquadric (`sq`).
    #[serde(rename = "sq")]
    Superquadric,
}

impl Model {
    pub fn name(self) -> &'static str {
        match self {
            Model::MultiSphere => "ms",
            Model::Superquadric => "sq",
        }
    }
}

/// A body the DEM cannot use, with what was wrong.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum ShapeError {
    #[error("invalid shape: {0}")]
    Invalid(String),
}
