//! Particle shapes from images: the paper's clustering method (multi-sphere clumps, Section 3.2.1)
//! and the moment fit of an ellipsoid/superquadric (Section 3.2.2), built-in shapes P1-P3 and sets.
// Tensor and grid code reads better with explicit indices.
#![allow(clippy::needless_range_loop)]

pub mod body;
pub mod builtin;
pub mod cluster;
pub mod compare;
pub mod contour;
pub mod edt;
pub mod mask;
pub mod mass;
pub mod metrics;
pub mod output;
pub mod pipeline;
pub mod resolve;
pub mod set;
pub mod stack;
pub mod superquadric_fit;

/// Errors of turning particles into bodies: a bad image or parameter, a file, a name.
#[derive(Clone, Debug, thiserror::Error)]
pub enum ParticleError {
    #[error("invalid shape input: {0}")]
    Invalid(String),
    #[error("{path}: {message}")]
    File { path: String, message: String },
    #[error("unknown built-in shape {0:?} (P1, P2 or P3)")]
    UnknownBuiltin(String),
    #[error(
        "unknown built-in shape `{0}` (P1, P2 or P3, or a clump CSV file x_m,y_m,z_m,r_m in metres)"
    )]
    UnknownShape(String),
    #[error(transparent)]
    Body(#[from] crate::dem::shape::ShapeError),
}

/// One sphere of a clump: centre and radius in metres (clump frame).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SphereSpec {
    pub centre: [f64; 3],
    pub radius: f64,
}
