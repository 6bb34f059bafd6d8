//! Full frames of a populated scenario, rendered in parallel (rayon over frames; a frame depends
//! only on (seed, frame), so the thread count does not change a pixel), and `analyse render`'s
//! output folder.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use thiserror::Error;

use super::population::Population;
use super::scenario::{Scenario, ScenarioError};
use super::sensor::{Item, Scratch, Sensor};
use super::truth;
use crate::collisions::CollisionsError;
use crate::file_error::FileError;
use crate::image::{GrayImage, ImageError, write_pgm};

#[derive(Debug, Error)]
pub enum RenderError {
    #[error("scenario: {0}")]
    Scenario(#[from] ScenarioError),
    #[error(transparent)]
    File(#[from] FileError),
    #[error(transparent)]
    Image(#[from] ImageError),
    #[error(transparent)]
    Csv(#[from] CollisionsError),
}

/// For each frame, the particles (indices into `pop.particles`) sampled in it.
pub fn frame_index(pop: &Population) -> Vec<Vec<u32>> {
    let mut idx = vec![Vec::new(); pop.frames as usize];
    for (i, p) in pop.particles.iter().enumerate() {
        for k in p.frame_range() {
            if let Some(v) = idx.get_mut(k as usize) {
                v.push(i as u32);
            }
        }
    }
    idx
}

/// Render frame `k` into `img` (resized to the sensor).
pub fn render_frame(
    pop: &Population,
    sensor: &Sensor,
    index: &[Vec<u32>],
    k: u32,
    scratch: &mut Scratch,
    img: &mut GrayImage,
) {
    let items: Vec<Item<'_>> = index
        .get(k as usize)
        .into_iter()
        .flatten()
        .filter_map(|&i| {
            let p = pop.particles.get(i as usize)?;
            Some(Item {
                shape: &pop.impactors.get(p.shape)?.shape,
                poses: p.frame(k)?,
            })
        })
        .collect();
    let full = sensor.full();
    img.width = full.w;
    img.height = full.h;
    img.pixels.resize((full.w * full.h) as usize, 0);
    sensor.render(k, full, &items, scratch, &mut img.pixels);
}

/// Render every frame and hand each to `sink(k, image)` (called from rayon threads, any order).
pub fn render_all<E: Send>(
    pop: &Population,
    sensor: &Sensor,
    bit_depth: u8,
    sink: &(dyn Fn(u32, &GrayImage) -> Result<(), E> + Sync),
) -> Result<(), E> {
    let index = frame_index(pop);
    (0..pop.frames).into_par_iter().try_for_each_init(
        || (Scratch::default(), GrayImage::new(0, 0, bit_depth)),
        |(s, img), k| {
            render_frame(pop, sensor, &index, k, s, img);
            sink(k, img)
        },
    )
}

/// File name of frame k.
pub fn frame_name(k: u32) -> String {
    format!("frame_{k:06}.pgm")
}

/// What `write_render` wrote.
#[derive(Debug)]
pub struct Rendered {
    pub population: Population,
    pub files: Vec<PathBuf>,
    pub truth_points: usize,
    pub truth_impacts: usize,
}

/// Populate, render and write frames, `gt_frames.csv`, `gt_particles.csv` and `scenario.toml`.
pub fn write_render(sc: &Scenario, dir: &Path) -> Result<Rendered, RenderError> {
    let pop = super::populate(sc)?;
    std::fs::create_dir_all(dir).map_err(FileError::io(dir))?;
    let sensor = Sensor::new(&sc.camera, sc.seed);
    render_all(&pop, &sensor, sc.camera.bit_depth, &|k, img| {
        write_pgm(img, &dir.join(frame_name(k)))
    })?;
    let pts: Vec<_> = pop
        .particles
        .par_iter()
        .flat_map_iter(|p| truth::points(&pop, p))
        .collect();
    let gt_frames = dir.join("gt_frames.csv");
    truth::write_points(&gt_frames, &pts)?;
    let table = truth::particles_table(&pop);
    let gt_particles = dir.join("gt_particles.csv");
    table.write(&gt_particles)?;
    let scen = dir.join("scenario.toml");
    std::fs::write(&scen, sc.to_toml()).map_err(FileError::io(&scen))?;
    Ok(Rendered {
        truth_points: pts.len(),
        truth_impacts: table.rows.len(),
        files: vec![gt_frames, gt_particles, scen],
        population: pop,
    })
}
