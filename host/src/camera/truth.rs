//! Ground truth of a rendered scenario.
//!
//! `gt_frames.csv`: `particle,frame,x_px,y_px,orientation_deg,area_px,aspect,z_mm,blur_px` — the
//! sharp silhouette (no blur, zero exposure) at each frame's mid-exposure pose, for every frame in
//! which the particle's silhouette lies inside the image.
//! `gt_particles.csv`: one row per wall impact, in the collisions.csv format: `track` is the
//! particle, `impact_frame` the frame nearest the touching instant, and e, en, et, omega2, theta1,
//! theta2, dtheta, v1.. the ideal camera-plane measurement of the DEM impact (velocities just before
//! and after contact, the definitions of docs/architecture.md, as `analyse simulate` reports them); the true 3-D
//! values follow as extra columns, then `impact`, `z_mm`, `blur_px`, `in_view`.

use std::path::Path;

use super::population::{Particle, Population};
use super::silhouette::silhouette;
use crate::camera::ideal::{EXTRA_COLUMNS, observe};
use crate::collisions::{CollisionRow, CollisionTable, CollisionsError, format_value};
use crate::dem::drop::ImpactStart;
use crate::file_error::FileError;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TruthPoint {
    pub particle: u32,
    pub frame: u32,
    pub x_px: f64,
    pub y_px: f64,
    pub orientation_deg: f64,
    pub area_px: f64,
    pub aspect: f64,
    pub z_mm: f64,
    pub blur_px: f64,
}

/// Truth points of one particle (frames where its sharp silhouette is inside the image).
pub fn points(pop: &Population, p: &Particle) -> Vec<TruthPoint> {
    let view = &pop.view;
    let shape = &pop.impactors[p.shape].shape;
    let mut out = Vec::new();
    for (i, poses) in p.frames.iter().enumerate() {
        let mid = &poses[1];
        let Some(s) = silhouette(shape, mid, view) else {
            continue;
        };
        let inside = s.cx >= 0.0
            && s.cy >= 0.0
            && s.cx <= view.width as f64 - 1.0
            && s.cy <= view.height as f64 - 1.0;
        if inside {
            out.push(TruthPoint {
                particle: p.index,
                frame: p.first_frame + i as u32,
                x_px: s.cx,
                y_px: s.cy,
                orientation_deg: s.orientation_deg,
                area_px: s.area,
                aspect: s.aspect,
                z_mm: mid.x.z * 1e3,
                blur_px: view.blur_px(mid.x.z),
            });
        }
    }
    out
}

/// One truth row per impact, with its extra columns.
pub fn impact_rows(pop: &Population, p: &Particle) -> Vec<(CollisionRow, Vec<String>)> {
    let view = &pop.view;
    p.impacts
        .iter()
        .enumerate()
        .map(|(n, imp)| {
            let start = ImpactStart {
                orientation: imp.touch.q,
                velocity: imp.outcome.v1,
                spin: imp.outcome.w1,
            };
            let (mut row, mut extra) = observe(u64::from(p.index), &start, &imp.outcome);
            let frame = (imp.touch.t * view.frame_rate).round();
            row.impact_frame = frame.max(0.0) as u64;
            let inside = frame >= 0.0 && frame < f64::from(pop.frames);
            let (c, _) = view.to_px(imp.touch.x.x, imp.touch.x.y);
            let in_view = inside && c >= 0.0 && c <= view.width as f64 - 1.0;
            extra.push(n.to_string());
            extra.push(format_value(imp.touch.x.z * 1e3));
            extra.push(format_value(view.blur_px(imp.touch.x.z)));
            extra.push(u8::from(in_view).to_string());
            (row, extra)
        })
        .collect()
}

pub fn particles_table(pop: &Population) -> CollisionTable {
    let (rows, extra): (Vec<_>, Vec<_>) = pop
        .particles
        .iter()
        .flat_map(|p| impact_rows(pop, p))
        .unzip();
    let mut cols: Vec<String> = EXTRA_COLUMNS.iter().map(|s| s.to_string()).collect();
    cols.extend(["impact", "z_mm", "blur_px", "in_view"].map(String::from));
    CollisionTable {
        rows,
        extra_columns: cols,
        extra,
        ..Default::default()
    }
}

pub fn write_points(path: &Path, pts: &[TruthPoint]) -> Result<(), CollisionsError> {
    let io = FileError::csv(path);
    let mut w = csv::Writer::from_path(path).map_err(&io)?;
    w.write_record([
        "particle",
        "frame",
        "x_px",
        "y_px",
        "orientation_deg",
        "area_px",
        "aspect",
        "z_mm",
        "blur_px",
    ])
    .map_err(&io)?;
    for p in pts {
        w.write_record([
            p.particle.to_string(),
            p.frame.to_string(),
            format_value(p.x_px),
            format_value(p.y_px),
            format_value(p.orientation_deg),
            format_value(p.area_px),
            format_value(p.aspect),
            format_value(p.z_mm),
            format_value(p.blur_px),
        ])
        .map_err(&io)?;
    }
    Ok(w.flush().map_err(FileError::io(path))?)
}
