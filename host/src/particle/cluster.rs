//! Steps 4-7 of the paper's clustering method (Section 3.2.1): spheres grown inside the 3-D body and
//! outside the spheres already chosen, the largest kept each round.
//!
//! The field F(p) holds, for every voxel centre p, the radius a primary sphere centred at p reaches
//! when expanded to the boundaries of the body and of the chosen spheres:
//! F(p) = min(R_body(p), min_k |p - c_k| - r_k). Centres inside a chosen sphere have F <= 0 and are
//! removed (step 4-5). Each round takes the voxel of largest F as the next sphere (S2, S3, ...) and
//! updates F only where the new sphere can lower it: a voxel p changes only if F(p) > |p - c| - r,
//! so only voxels within r_new + max F of the centre, and within a row only those within r_new + the
//! row's maximum. Per-row maxima also make the arg-max a scan of rows, not voxels.
//!
//! Readings of the paper's text (docs/architecture.md, "Readings of Section 3.2.1"): spheres touch but never overlap the chosen ones
//! ("the boundary of S1 is considered to constrain the expansion"); every voxel centre of the body
//! is a candidate (mid-plane-only candidates cap the fill near 0.42, below the stop rule); V_P is the
//! body's volume (area x d(S1) for a silhouette), the "3D structure of the irregular particle".

use super::body::{Body, VoxSphere};
use rayon::prelude::*;

/// Parameters of the clustering. Defaults: the paper's maltodextrin fill rho_p / rho_solid = 900/1500.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClusterParams {
    /// Stop once sum V_spheres / V_particle reaches this (the paper's rho_p / rho_solid).
    pub fill: f64,
    /// Stop after this many spheres (the DEM's cost grows with it).
    pub max_spheres: usize,
    /// Smallest sphere radius accepted, in voxels; never below half a voxel (resolution).
    pub min_radius: f64,
}

impl Default for ClusterParams {
    fn default() -> Self {
        Self {
            fill: DEFAULT_FILL,
            max_spheres: DEFAULT_MAX_SPHERES,
            min_radius: 0.0,
        }
    }
}

/// rho_p / rho_solid of maltodextrin DE 6 (Table 1: 900 / 1500 kg/m3).
pub const DEFAULT_FILL: f64 = 900.0 / 1500.0;
/// A safety bound rather than a model choice: the paper's clumps have 33-51 spheres.
pub const DEFAULT_MAX_SPHERES: usize = 1000;
/// Spheres below half a voxel are not resolved by the grid.
pub const RESOLUTION_FLOOR: f64 = 0.5;

/// Why the growth stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    FillReached,
    MaxSpheres,
    MinRadius,
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::FillReached => "the fill (solid share) was reached",
            Self::MaxSpheres => "the sphere limit (--max-spheres) was reached",
            Self::MinRadius => "the next sphere was below the grid's resolution",
        })
    }
}

#[derive(Clone, Debug)]
pub struct Clump {
    /// S1, S2, ... in the order chosen (non-increasing radius), voxel units of the body grid.
    pub spheres: Vec<VoxSphere>,
    /// sum V_spheres / V_particle.
    pub fill: f64,
    pub stop: StopReason,
}

/// Grow the clump in `body` (steps 4-7).
pub fn grow(body: &Body, params: &ClusterParams) -> Clump {
    let mut field = Field::new(body);
    let floor = params.min_radius.max(RESOLUTION_FLOOR);
    let sphere_volume = |r: f64| 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let mut spheres = vec![body.first];
    let mut volume = sphere_volume(body.first.radius);
    field.carve(&body.first);
    let stop = loop {
        if volume / body.volume >= params.fill {
            break StopReason::FillReached;
        }
        if spheres.len() >= params.max_spheres {
            break StopReason::MaxSpheres;
        }
        let Some(next) = field.best().filter(|s| s.radius >= floor) else {
            break StopReason::MinRadius;
        };
        field.carve(&next);
        volume += sphere_volume(next.radius);
        spheres.push(next);
    };
    Clump {
        spheres,
        fill: volume / body.volume,
        stop,
    }
}

struct Field {
    dims: [usize; 3],
    f: Vec<f32>,
    row_max: Vec<f32>,
}

impl Field {
    fn new(body: &Body) -> Self {
        let [w, h, d] = body.dims;
        let f = body.radius.clone();
        let row_max = f
            .chunks(w)
            .map(|row| row.iter().copied().fold(f32::MIN, f32::max))
            .collect();
        debug_assert_eq!(f.len(), w * h * d);
        Self {
            dims: body.dims,
            f,
            row_max,
        }
    }

    /// The voxel of largest F (first in index order on ties) as a sphere.
    fn best(&self) -> Option<VoxSphere> {
        let [w, h, _] = self.dims;
        let (row, &m) =
            self.row_max
                .iter()
                .enumerate()
                .fold(None, |acc: Option<(usize, &f32)>, (i, m)| match acc {
                    Some((_, b)) if *b >= *m => acc,
                    _ => Some((i, m)),
                })?;
        if m <= 0.0 {
            return None;
        }
        let i = self.f[row * w..(row + 1) * w]
            .iter()
            .position(|&v| v == m)?;
        Some(VoxSphere {
            centre: [
                i as f64 + 0.5,
                (row % h) as f64 + 0.5,
                (row / h) as f64 + 0.5,
            ],
            radius: f64::from(m),
        })
    }

    /// Add sphere `s` as a constraint: F(p) = min(F(p), |p - c| - r) where that can matter.
    fn carve(&mut self, s: &VoxSphere) {
        let [w, h, d] = self.dims;
        let gmax = self.row_max.iter().copied().fold(0.0f32, f32::max);
        let reach = s.radius + f64::from(gmax);
        let [cx, cy, cz] = s.centre;
        let r = s.radius as f32;
        let range = |c: f64, half: f64, n: usize| {
            let lo = (c - half - 0.5).floor().max(0.0) as usize;
            let hi = ((c + half - 0.5).ceil().max(-1.0) as i64 + 1).clamp(0, n as i64) as usize;
            lo..hi.max(lo)
        };
        let ks = range(cz, reach, d);
        let (k0, k1) = (ks.start, ks.end);
        // Planes are disjoint, so they are carved in parallel; the result does not depend on the
        // thread count.
        self.f[k0 * w * h..k1 * w * h]
            .par_chunks_mut(w * h)
            .zip(self.row_max[k0 * h..k1 * h].par_chunks_mut(h))
            .enumerate()
            .for_each(|(dk, (plane, plane_max))| {
                let k = k0 + dk;
                let dz = k as f64 + 0.5 - cz;
                let rem_z = reach * reach - dz * dz;
                if rem_z < 0.0 {
                    return;
                }
                for j in range(cy, rem_z.sqrt(), h) {
                    let dy = j as f64 + 0.5 - cy;
                    // A voxel changes only if its F exceeds |p - c| - r, and F <= the row's maximum:
                    // that bounds the row's x range more tightly than the global maximum does.
                    let lim = f64::from(plane_max[j]) + s.radius;
                    let rem_y = lim * lim - dy * dy - dz * dz;
                    if plane_max[j] <= 0.0 || rem_y < 0.0 {
                        continue;
                    }
                    let row = &mut plane[j * w..(j + 1) * w];
                    let dyz = (dy * dy + dz * dz) as f32;
                    let mut touched = false;
                    for i in range(cx, rem_y.sqrt(), w) {
                        let v = row[i];
                        if v <= 0.0 {
                            continue;
                        }
                        let dx = (i as f64 + 0.5 - cx) as f32;
                        let d2 = dx * dx + dyz;
                        let lim = v + r;
                        if d2 < lim * lim {
                            row[i] = d2.sqrt() - r;
                            touched = true;
                        }
                    }
                    if touched {
                        plane_max[j] = row.iter().copied().fold(f32::MIN, f32::max);
                    }
                }
            });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particle::mask::Mask;

    fn dist(a: &VoxSphere, b: &VoxSphere) -> f64 {
        (0..3)
            .map(|i| (a.centre[i] - b.centre[i]).powi(2))
            .sum::<f64>()
            .sqrt()
    }

    #[test]
    fn disc_gives_one_sphere() {
        let mask = Mask::from_fn(80, 80, |x, y| {
            (x - 40.0).powi(2) + (y - 40.0).powi(2) < 900.0
        });
        let body = Body::extrude(&mask).unwrap();
        let c = grow(&body, &ClusterParams::default());
        assert_eq!(c.spheres.len(), 1);
        assert_eq!(c.stop, StopReason::FillReached);
        // Sphere over cylinder of the same radius and height 2r: 2/3.
        // Digitisation costs up to a pixel of radius at r = 30 px.
        assert!((c.fill - 2.0 / 3.0).abs() < 0.06, "fill {}", c.fill);
        assert!((c.spheres[0].radius - 30.0).abs() < 1.5);
    }

    #[test]
    fn spheres_never_overlap_and_stay_inside() {
        let mask = Mask::from_fn(90, 60, |x, y| {
            ((x - 45.0) / 40.0).powi(2) + ((y - 30.0) / 22.0).powi(2) < 1.0
        });
        let body = Body::extrude(&mask).unwrap();
        let c = grow(&body, &ClusterParams::default());
        assert!(c.fill >= DEFAULT_FILL, "fill {}", c.fill);
        // The stop rule: the fill was still below the target before the last sphere.
        let last = c.spheres.last().unwrap();
        let before = c.fill - 4.0 / 3.0 * std::f64::consts::PI * last.radius.powi(3) / body.volume;
        assert!(before < DEFAULT_FILL);
        for (a, s) in c.spheres.iter().enumerate() {
            for t in &c.spheres[a + 1..] {
                assert!(dist(s, t) >= s.radius + t.radius - 1e-3);
            }
            assert!(s.centre[2] - s.radius >= -1e-6 && s.centre[2] + s.radius <= body.depth + 0.5);
        }
        for pair in c.spheres.windows(2) {
            assert!(pair[0].radius >= pair[1].radius - 1e-6, "largest first");
        }
    }

    #[test]
    fn options_cap_the_count_and_the_radius() {
        let mask = Mask::from_fn(90, 60, |x, y| {
            ((x - 45.0) / 40.0).powi(2) + ((y - 30.0) / 22.0).powi(2) < 1.0
        });
        let body = Body::extrude(&mask).unwrap();
        let capped = grow(
            &body,
            &ClusterParams {
                max_spheres: 3,
                ..Default::default()
            },
        );
        assert_eq!(capped.spheres.len(), 3);
        assert_eq!(capped.stop, StopReason::MaxSpheres);
        let coarse = grow(
            &body,
            &ClusterParams {
                min_radius: 8.0,
                fill: 0.99,
                ..Default::default()
            },
        );
        assert_eq!(coarse.stop, StopReason::MinRadius);
        assert!(coarse.spheres.iter().all(|s| s.radius >= 8.0));
    }
}
