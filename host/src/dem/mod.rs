//! DEM of particle-wall impacts (the paper's Section 3 and Appendix A): Hertzian spring-dashpot
//! contact, rigid multi-sphere and superquadric bodies, the paper's drop experiment and its
//! camera-plane observables.
//!
//! World axes (docs/architecture.md, "Coordinates and units"): x horizontal in the camera plane, y vertical up, z along the camera
//! axis; the wall is the plane y = 0.

pub mod air;
pub mod body;
pub mod contact;
pub mod drop;
pub mod flight;
pub mod material;
pub mod shape;
