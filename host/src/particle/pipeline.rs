//! From a silhouette (or a voxel body) to the shape model: clump in metres, superquadric, figures.

use super::body::{Body, VoxSphere};
use super::cluster::{ClusterParams, StopReason, grow};
use super::mask::Mask;
use super::mass::clump_mass_properties;
use super::metrics::Outline;
use super::superquadric_fit::{DEFAULT_BLOCKINESS, fit};
use super::{ParticleError, SphereSpec};
use crate::dem::shape::Superquadric;
use serde::Serialize;

/// Options of the shape generation, physical units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeParams {
    /// sum V_spheres / V_particle at which the growth stops (rho_p / rho_solid).
    pub fill: f64,
    pub max_spheres: usize,
    /// Smallest sphere radius accepted, metres (0: the grid's resolution).
    pub min_radius: f64,
    pub blockiness: [f64; 2],
}

impl Default for ShapeParams {
    fn default() -> Self {
        let c = ClusterParams::default();
        Self {
            fill: c.fill,
            max_spheres: c.max_spheres,
            min_radius: 0.0,
            blockiness: DEFAULT_BLOCKINESS,
        }
    }
}

/// The figures of Figure 3 / Section 3.2.1 for one shape (lengths in micrometres).
#[derive(Clone, Debug, Serialize)]
pub struct ShapeReport {
    /// How the shape was made (`report::provenance`); set by `analyse`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub provenance: Option<crate::report::provenance::Provenance>,
    pub source: String,
    pub um_per_px: f64,
    pub n_spheres: usize,
    pub d_min_um: f64,
    pub d_max_um: f64,
    pub dmin_over_dmax: f64,
    /// sum V_spheres / V_particle reached.
    pub fill: f64,
    /// 1 - fill: the "porosity in MS" of Figure 3.
    pub porosity: f64,
    pub stop: StopReason,
    /// Depth d(S1) of the extruded body (z extent for CT).
    pub depth_um: f64,
    pub major_um: f64,
    pub minor_um: f64,
    pub aspect: f64,
    pub area_um2: f64,
    pub perimeter_um: f64,
    pub sphericity: f64,
    /// |G_c - centre of S1| / Lmajor (Eq. 21; the paper: under 5 %).
    pub centroid_offset_rel: f64,
    /// Radii of the clump's spheres in um (mean, cv %, x50, span): to set beside Table 6's radii of
    /// the spheres touching the wall.
    pub radius_um: Option<crate::report::stats::Describe>,
    pub voxels: usize,
}

#[derive(Clone, Debug)]
pub struct ShapeModel {
    /// Clump frame: origin at the centre of mass, x = image x, y = image up, z = depth; metres.
    pub spheres: Vec<SphereSpec>,
    /// The same spheres in source pixel units (x right, y down, z depth) for pictures.
    pub spheres_px: Vec<VoxSphere>,
    pub silhouette: Mask,
    pub superquadric: Superquadric,
    pub report: ShapeReport,
}

/// Steps 1-7 on a silhouette with `um_per_px` micrometres per pixel.
pub fn from_silhouette(
    mask: &Mask,
    um_per_px: f64,
    params: &ShapeParams,
    source: &str,
) -> Result<ShapeModel, ParticleError> {
    check(um_per_px, params)?;
    let body = Body::extrude(mask)?;
    finish(&body, mask.clone(), um_per_px, params, source)
}

/// Step 4 onwards on a voxel body (binary slices stacked along z, cubic voxels of `um_per_voxel`).
/// The figures of the outline are those of the body's projection along z.
pub fn from_voxels(
    inside: &[bool],
    dims: [usize; 3],
    um_per_voxel: f64,
    params: &ShapeParams,
    source: &str,
) -> Result<ShapeModel, ParticleError> {
    check(um_per_voxel, params)?;
    let body = Body::from_voxels(inside, dims)?;
    let [nx, ny, nz] = dims;
    let projection = (0..nx * ny)
        .map(|p| (0..nz).any(|k| inside[k * nx * ny + p]))
        .collect();
    finish(
        &body,
        Mask::new(nx, ny, projection)?,
        um_per_voxel,
        params,
        source,
    )
}

fn check(scale: f64, params: &ShapeParams) -> Result<(), ParticleError> {
    if !(scale > 0.0 && scale.is_finite()) {
        return Err(ParticleError::Invalid(format!("pixel size {scale} um")));
    }
    if !(params.fill > 0.0 && params.fill <= 1.0) {
        return Err(ParticleError::Invalid(format!(
            "fill {} (0 < fill <= 1)",
            params.fill
        )));
    }
    if params.max_spheres == 0 || params.min_radius.is_nan() || params.min_radius < 0.0 {
        return Err(ParticleError::Invalid(
            "max spheres >= 1 and min radius >= 0".into(),
        ));
    }
    Ok(())
}

fn finish(
    body: &Body,
    silhouette: Mask,
    um: f64,
    params: &ShapeParams,
    source: &str,
) -> Result<ShapeModel, ParticleError> {
    let m_per_px = um * 1e-6;
    let clump = grow(
        body,
        &ClusterParams {
            fill: params.fill,
            max_spheres: params.max_spheres,
            min_radius: params.min_radius / m_per_px,
        },
    );
    let spheres_px: Vec<VoxSphere> = clump
        .spheres
        .iter()
        .map(|s| VoxSphere {
            centre: [
                s.centre[0] + body.origin[0],
                s.centre[1] + body.origin[1],
                s.centre[2] + body.origin[2],
            ],
            radius: s.radius,
        })
        .collect();
    // Image frame in metres (y down) for the centre of mass, then the clump frame (y up).
    let image_m: Vec<SphereSpec> = spheres_px
        .iter()
        .map(|s| SphereSpec {
            centre: s.centre.map(|c| c * m_per_px),
            radius: s.radius * m_per_px,
        })
        .collect();
    let com = clump_mass_properties(&image_m, 1.0).centre;
    let spheres: Vec<SphereSpec> = image_m
        .iter()
        .map(|s| SphereSpec {
            centre: [
                s.centre[0] - com[0],
                com[1] - s.centre[1],
                s.centre[2] - com[2],
            ],
            radius: s.radius,
        })
        .collect();
    let outline = Outline::of(&silhouette);
    let (major, minor) = (outline.major_px * um, outline.minor_px * um);
    let superquadric = fit(major * 1e-6, minor * 1e-6, params.blockiness)?;
    let s1 = image_m[0].centre;
    let offset = (0..3).map(|a| (s1[a] - com[a]).powi(2)).sum::<f64>().sqrt();
    let d_max = 2.0 * clump.spheres.iter().map(|s| s.radius).fold(0.0, f64::max) * um;
    let d_min = 2.0
        * clump
            .spheres
            .iter()
            .map(|s| s.radius)
            .fold(f64::INFINITY, f64::min)
        * um;
    let report = ShapeReport {
        provenance: None,
        source: source.to_string(),
        um_per_px: um,
        n_spheres: clump.spheres.len(),
        d_min_um: d_min,
        d_max_um: d_max,
        dmin_over_dmax: d_min / d_max,
        fill: clump.fill,
        porosity: 1.0 - clump.fill,
        stop: clump.stop,
        depth_um: body.depth * um,
        major_um: major,
        minor_um: minor,
        aspect: outline.aspect(),
        area_um2: outline.area_px * um * um,
        perimeter_um: outline.perimeter_px * um,
        sphericity: outline.sphericity(),
        centroid_offset_rel: offset / (major * 1e-6),
        radius_um: crate::report::stats::describe(clump.spheres.iter().map(|s| s.radius * um)),
        voxels: body.radius.len(),
    };
    Ok(ShapeModel {
        spheres,
        spheres_px,
        silhouette,
        superquadric,
        report,
    })
}
