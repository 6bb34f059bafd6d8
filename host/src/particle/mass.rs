//! Mass, centre of mass and inertia tensor of a clump of spheres of one density, by the paper's
//! Eq. 20-22 (sum of the spheres, parallel-axis theorem). Exact for spheres that do not overlap (the
//! clustering makes them touch at most); for overlapping spheres use `dem::shape::ClumpMass::Voxel`.

use super::SphereSpec;
use serde::Serialize;

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MassProperties {
    /// kg
    pub mass: f64,
    /// Centre of mass, same frame and unit as the sphere centres (m).
    pub centre: [f64; 3],
    /// Inertia tensor about the centre of mass, kg m^2.
    pub inertia: [[f64; 3]; 3],
}

/// Eq. 20 (mass), Eq. 21 (centre of gravity), Eq. 22 (inertia about it), spheres of `density`.
pub fn clump_mass_properties(spheres: &[SphereSpec], density: f64) -> MassProperties {
    let masses: Vec<f64> = spheres
        .iter()
        .map(|s| density * 4.0 / 3.0 * std::f64::consts::PI * s.radius.powi(3))
        .collect();
    let mass: f64 = masses.iter().sum();
    let mut centre = [0.0; 3];
    for (s, m) in spheres.iter().zip(&masses) {
        for (c, x) in centre.iter_mut().zip(s.centre) {
            *c += m * x;
        }
    }
    if mass > 0.0 {
        centre.iter_mut().for_each(|c| *c /= mass);
    }
    let mut inertia = [[0.0; 3]; 3];
    for (s, m) in spheres.iter().zip(&masses) {
        let own = 0.4 * m * s.radius * s.radius;
        let g = [
            s.centre[0] - centre[0],
            s.centre[1] - centre[1],
            s.centre[2] - centre[2],
        ];
        let g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
        for a in 0..3 {
            for b in 0..3 {
                let delta = if a == b { 1.0 } else { 0.0 };
                inertia[a][b] += delta * (own + m * g2) - m * g[a] * g[b];
            }
        }
    }
    MassProperties {
        mass,
        centre,
        inertia,
    }
}
