//! Built-in shapes P1, P2, P3: silhouettes generated here to reproduce the paper's Figure 3
//! (axes, aspect ratio, sphericity; irregular, non-convex outlines), then put through the same
//! clustering as an image. Deterministic; computed once per process and cached.
//!
//! Outline (star-shaped, polar about the centre): r(phi) = s * e_q(phi) * (1 + g * h(phi)) * notches,
//! with e_q the ellipse of axis ratio q, h a fixed sum of harmonics 3..12 with amplitudes ~ 1/k and
//! phases from a seeded generator, and two Gaussian notches. A short fixed-point search sets the scale
//! s, the ratio q and the roughness g so that the full moment axes and the sphericity
//! (see `metrics`) of the rasterised silhouette match Figure 3.

use super::mask::Mask;
use super::metrics::Outline;
use super::pipeline::{ShapeModel, ShapeParams, from_silhouette};
use super::{ParticleError, SphereSpec};
use crate::dem::shape::Superquadric;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;
use std::sync::OnceLock;

/// Pixel size of the generated silhouettes: the grid the clustering runs on.
///
/// The clustering's sphere count depends on the grid more than on the outline: for the same fitted
/// outlines the count falls as the grid is refined (P1's: 28-48 spheres at 3 um/px, 23-33 at 1 um,
/// 21-23 at 0.5 um) and d_min/d_max tends to about 0.21, because finer centres and radii pack the
/// body more tightly; at 1 um/px no outline tried brought d_min/d_max below 0.18. The paper does not state the pixel size of its SEM silhouettes; 3 um/px
/// (P1 66 px along its major axis, P3 40 px) is the one value used for all three, chosen as the grid
/// on which the generated outlines give sphere counts near the paper's. See docs/architecture.md, "Built-in P1-P3".
pub const UM_PER_PX: f64 = 3.0;

/// Figure 3 of the paper for one shape (from `assets/jiang2019_figure3.toml`) and the generator's seed.
#[derive(Clone, Debug, PartialEq, serde::Deserialize, serde::Serialize)]
pub struct Target {
    #[serde(skip_deserializing)]
    pub name: String,
    pub major_um: f64,
    pub minor_um: f64,
    /// Lmajor / Lminor as the paper prints it.
    pub aspect: f64,
    pub sphericity: f64,
    pub n_spheres: usize,
    pub dmin_over_dmax: f64,
    /// "Porosity in MS" of Figure 3.
    #[serde(rename = "porosity_ms")]
    pub porosity: f64,
    /// Table 6: mean radius of the spheres touching the wall in the paper's DEM, um.
    pub rs_c_mean_um: f64,
    /// Seed of the harmonic phases and notch angles (fixed: the shape is part of the tool). Chosen
    /// among 1..=64 by `cargo run --release --example shape_phase_search`: with a centroid offset
    /// S1 - G_c under 4.5 % of Lmajor, the smallest |dN|/N + |dq|/q against the paper's sphere count N
    /// and d_min/d_max q.
    #[serde(skip_deserializing)]
    pub phase_seed: u64,
}

/// Phase seeds of P1, P2, P3 (see `Target::phase_seed`).
const PHASE_SEEDS: [(&str, u64); 3] = [("P1", 51), ("P2", 26), ("P3", 29)];

/// The three built-in shapes with the paper's figures.
pub fn targets() -> &'static [Target] {
    static T: OnceLock<Vec<Target>> = OnceLock::new();
    T.get_or_init(|| {
        #[derive(serde::Deserialize)]
        struct File {
            shapes: std::collections::BTreeMap<String, Target>,
        }
        // A fixed asset of the crate: a parse failure is a build defect, caught by the tests.
        let file: File = toml::from_str(include_str!("../../assets/jiang2019_figure3.toml"))
            .expect("assets/jiang2019_figure3.toml parses");
        PHASE_SEEDS
            .iter()
            .map(|&(name, phase_seed)| Target {
                name: name.to_string(),
                phase_seed,
                ..file.shapes[name].clone()
            })
            .collect()
    })
}

pub fn target(name: &str) -> Result<&'static Target, ParticleError> {
    targets()
        .iter()
        .find(|t| t.name.eq_ignore_ascii_case(name))
        .ok_or_else(|| ParticleError::UnknownBuiltin(name.to_string()))
}

struct Outline2 {
    harmonics: Vec<(f64, f64, f64)>,
    notches: [(f64, f64, f64); 2],
}

impl Outline2 {
    fn new(seed: u64) -> Self {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        let harmonics = (3..=12)
            .map(|k| {
                let amp = rng.random_range(0.5..1.0) / k as f64;
                (k as f64, amp, rng.random_range(0.0..std::f64::consts::TAU))
            })
            .collect();
        // Two notches on the flanks (about the minor axis), depth as a fraction of the radius.
        let a = std::f64::consts::FRAC_PI_2 + rng.random_range(-0.6..0.6);
        let b = -std::f64::consts::FRAC_PI_2 + rng.random_range(-0.6..0.6);
        Self {
            harmonics,
            notches: [(a, 0.16, 0.28), (b, 0.12, 0.18)],
        }
    }

    fn radius(&self, phi: f64, q: f64, g: f64) -> f64 {
        let e = 1.0 / (phi.cos().powi(2) + (q * phi.sin()).powi(2)).sqrt();
        let h: f64 = self
            .harmonics
            .iter()
            .map(|(k, a, p)| a * (k * phi + p).cos())
            .sum();
        let notch: f64 = self
            .notches
            .iter()
            .map(|&(c, w, depth)| {
                let d = (phi - c + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                    - std::f64::consts::PI;
                1.0 - depth * (-(d / w).powi(2)).exp()
            })
            .product();
        e * (1.0 + g * h).max(0.2) * notch
    }

    fn raster(&self, s: f64, q: f64, g: f64) -> Mask {
        let size = (2.0 * s * 1.6).ceil() as usize + 8;
        let c = size as f64 / 2.0;
        let data = (0..size * size)
            .into_par_iter()
            .map(|i| {
                let (u, v) = ((i % size) as f64 + 0.5 - c, (i / size) as f64 + 0.5 - c);
                (u * u + v * v).sqrt() < s * self.radius(v.atan2(u), q, g)
            })
            .collect();
        Mask {
            width: size,
            height: size,
            data,
        }
    }
}

/// The silhouette of a built-in shape (pixels of `UM_PER_PX`), by the fixed-point search.
pub fn silhouette(name: &str) -> Result<Mask, ParticleError> {
    let t = target(name)?;
    silhouette_with_phases(t, t.phase_seed)
}

/// The silhouette fitted to `t`'s figures with another phase seed (to compare outlines).
pub fn silhouette_with_phases(t: &Target, phase_seed: u64) -> Result<Mask, ParticleError> {
    silhouette_at(t, phase_seed, UM_PER_PX)
}

/// The silhouette fitted to `t`'s figures, rasterised at `um_per_px` (to compare grids).
pub fn silhouette_at(t: &Target, phase_seed: u64, um_per_px: f64) -> Result<Mask, ParticleError> {
    let shape = Outline2::new(phase_seed);
    let (mut s, mut q, mut g) = (t.major_um / 2.0 / um_per_px, t.major_um / t.minor_um, 0.5);
    let mut mask = shape.raster(s, q, g);
    for _ in 0..40 {
        let o = Outline::of(&mask);
        let major_err = t.major_um / (o.major_px * um_per_px);
        let aspect_err = (t.major_um / t.minor_um) / o.aspect();
        let sph_err = o.sphericity() - t.sphericity;
        if (major_err - 1.0).abs() < 1e-4 && (aspect_err - 1.0).abs() < 1e-4 && sph_err.abs() < 1e-3
        {
            break;
        }
        s *= major_err;
        q *= aspect_err;
        // Rougher lowers the sphericity; damped so the rasterisation's jitter does not oscillate.
        g = (g * (1.0 + 3.0 * sph_err)).clamp(0.0, 3.0);
        mask = shape.raster(s, q, g);
    }
    mask.largest_blob()?.cropped(10)
}

fn cache(name: &str) -> Result<&'static ShapeModel, ParticleError> {
    static MODELS: [OnceLock<Result<ShapeModel, ParticleError>>; 3] =
        [const { OnceLock::new() }; 3];
    let t = target(name)?;
    let idx = targets().iter().position(|x| x.name == t.name).unwrap_or(0);
    MODELS[idx]
        .get_or_init(|| {
            from_silhouette(
                &silhouette(&t.name)?,
                UM_PER_PX,
                &ShapeParams::default(),
                &t.name,
            )
        })
        .as_ref()
        .map_err(Clone::clone)
}

/// The shape model of P1, P2 or P3 with the default parameters (cached).
pub fn model(name: &str) -> Result<&'static ShapeModel, ParticleError> {
    cache(name)
}

/// The clump of P1, P2 or P3: spheres in metres about the centre of mass (cached).
pub fn clump_spheres(name: &str) -> Result<Vec<SphereSpec>, ParticleError> {
    Ok(cache(name)?.spheres.clone())
}

/// The clump of P1, P2 or P3 clustered with another fill (sum V_spheres / V_particle at which the
/// growth stops): a finer (higher fill) or coarser clustering of the same silhouette. Not cached.
pub fn clump_spheres_with_fill(name: &str, fill: f64) -> Result<Vec<SphereSpec>, ParticleError> {
    let t = target(name)?;
    let params = ShapeParams {
        fill,
        ..ShapeParams::default()
    };
    Ok(from_silhouette(&silhouette(&t.name)?, UM_PER_PX, &params, &t.name)?.spheres)
}

/// The ellipsoid (n1 = n2 = 2) of P1, P2 or P3 (cached).
pub fn superquadric(name: &str) -> Result<Superquadric, ParticleError> {
    Ok(cache(name)?.superquadric)
}
