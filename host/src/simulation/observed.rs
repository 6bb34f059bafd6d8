//! A drop batch with effects and an observation, from its description to what `analyse simulate`
//! writes: `collisions.csv` and `summary.json`; with effects or the stand-in also `effects.json`;
//! rendered through the camera without effects, the measured table as `collisions.csv` beside the
//! ideal one (`collisions_ideal.csv`, which the summary describes).

use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use super::SimulationError;
use super::batch::Batch;
use super::effects::{Setup, simulate_counted, to_table};
use super::output::{OutputError, Summary, summarise, write};
use super::rendered::camera_results_counted;
use super::shape_set::run_set;
use crate::camera::Observation;
use crate::camera::lens::{Lens, LensConfig};
use crate::camera::lens_batch::{observe_batch, table, tally};
use crate::camera::qualification::Tally;
use crate::camera::thin_lens::Optics;
use crate::collisions::{CollisionRow, CollisionTable};
use crate::dem::drop::Impactor;
use crate::dem::shape::Shape;
use crate::effects::{Effect, Effects};
use crate::file_error::FileError;
use crate::report::provenance::Provenance;

/// Which of the four runs a batch is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Plan {
    /// No effects, ideal camera-plane records (a shape set allowed).
    Ideal,
    /// Effects and/or the stand-in of the camera.
    Effects,
    /// No effects, every impact rendered through the camera (the ideal batch beside it).
    Rendered,
    /// Effects seen through the rendered camera.
    RenderedEffects,
}

impl Plan {
    /// Passes over the particles the plan makes, each calling `done` once per particle: the DEM
    /// batch, and for the rendered camera without effects the camera after it.
    pub fn passes(self) -> u64 {
        if self == Plan::Rendered { 2 } else { 1 }
    }
}

/// What a batch asks for that cannot be run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlanError {
    #[error("the rendered camera takes one shape, not a set")]
    RenderedSet,
    #[error("a shape set runs without effects and without the stand-in of the camera")]
    SetWithEffects,
    #[error(transparent)]
    Simulation(#[from] SimulationError),
}

/// The run for the effects `list` (given at all, even at strength 0, makes it a run with effects)
/// observed by `observation`, `set` telling whether the particles draw from a shape set; refuses
/// what cannot run. An effect the rendered camera cannot show is refused by the rendered run
/// before any particle is simulated.
pub fn plan(
    list: &[(Effect, f64)],
    observation: &Observation,
    set: bool,
) -> Result<Plan, PlanError> {
    let plan = match (observation, list.is_empty()) {
        (Observation::Ideal, true) => Plan::Ideal,
        (Observation::Ideal | Observation::StandIn, _) => Plan::Effects,
        (Observation::Rendered(_), true) => Plan::Rendered,
        (Observation::Rendered(_), false) => Plan::RenderedEffects,
    };
    match plan {
        Plan::Rendered | Plan::RenderedEffects if set => Err(PlanError::RenderedSet),
        Plan::Effects if set => Err(PlanError::SetWithEffects),
        _ => Ok(plan),
    }
}

/// What a batch gave, by its [`Plan`].
#[derive(Clone, Debug)]
pub enum Outcome {
    Ideal {
        table: CollisionTable,
        summary: Summary,
    },
    Effects {
        table: CollisionTable,
        summary: Summary,
        effects: Effects,
        /// `lens` (the stand-in) or `none`.
        observe: &'static str,
    },
    Rendered {
        /// The analyser's records of the rendered impacts.
        measured: CollisionTable,
        /// The ideal batch and its summary.
        ideal: CollisionTable,
        summary: Summary,
        camera: CameraFigures,
        qualification: Tally,
    },
    RenderedEffects {
        table: CollisionTable,
        summary: Summary,
        effects: Effects,
        qualification: Tally,
    },
}

/// The depth of field (mm) of a rendered observation's camera (NaN if its optics are invalid).
fn dof_mm(cfg: &LensConfig) -> f64 {
    Optics::of(&cfg.camera).map_or(f64::NAN, |o| o.depth_of_field_mm)
}

/// What the rendered camera made of a batch without effects.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraFigures {
    pub impacts: usize,
    pub qualified: usize,
    /// Seconds of the rendering and analysis.
    pub seconds: f64,
    /// Means over the qualified impacts: measured e, ideal e of the same impacts, measured en.
    pub mean_e: f64,
    pub mean_ideal_e: f64,
    pub mean_en: f64,
    /// Mean ideal e and en of every impact of the batch: against `mean_ideal_e` the selection
    /// qualification makes (it keeps the rebounds that stay in focus and in plane).
    pub mean_ideal_e_all: f64,
    pub mean_ideal_en_all: f64,
    pub mean_ideal_en: f64,
}

/// `effects.json`: the effects and the observation (keys in alphabetical order, as serde_json's
/// map writes them).
#[derive(Serialize)]
struct EffectsFile<'a> {
    effects: &'a Effects,
    observe: &'a str,
}

impl Outcome {
    /// The summary written as `summary.json`.
    pub fn summary(&self) -> &Summary {
        match self {
            Outcome::Ideal { summary, .. }
            | Outcome::Effects { summary, .. }
            | Outcome::Rendered { summary, .. }
            | Outcome::RenderedEffects { summary, .. } => summary,
        }
    }

    /// Record how the batch was run in the summary (`summary.json`'s `provenance`).
    pub fn set_provenance(&mut self, p: Provenance) {
        match self {
            Outcome::Ideal { summary, .. }
            | Outcome::Effects { summary, .. }
            | Outcome::Rendered { summary, .. }
            | Outcome::RenderedEffects { summary, .. } => summary.provenance = Some(p),
        }
    }

    /// The table written as `collisions.csv`: one row per particle of the batch.
    pub fn table(&self) -> &CollisionTable {
        match self {
            Outcome::Ideal { table, .. }
            | Outcome::Effects { table, .. }
            | Outcome::RenderedEffects { table, .. } => table,
            Outcome::Rendered { measured, .. } => measured,
        }
    }

    /// Writes the outcome into `dir` (created if missing).
    pub fn write(&self, dir: &Path, label: Option<&str>) -> Result<(), OutputError> {
        let effects_file = |effects: &Effects, observe: &str| {
            let path = dir.join("effects.json");
            let json = FileError::json(&path);
            let value = serde_json::to_value(EffectsFile { effects, observe }).map_err(&json)?;
            let text = serde_json::to_string_pretty(&value).map_err(&json)?;
            std::fs::write(&path, text).map_err(FileError::io(&path))?;
            Ok::<(), OutputError>(())
        };
        match self {
            Outcome::Ideal { table, summary } => write(dir, table, summary, label),
            Outcome::Effects {
                table,
                summary,
                effects,
                observe,
                ..
            } => {
                write(dir, table, summary, label)?;
                effects_file(effects, observe)
            }
            Outcome::Rendered {
                measured,
                ideal,
                summary,
                ..
            } => {
                write(dir, measured, summary, label)?;
                Ok(ideal.write(&dir.join("collisions_ideal.csv"))?)
            }
            Outcome::RenderedEffects {
                table,
                summary,
                effects,
                ..
            } => {
                write(dir, table, summary, label)?;
                effects_file(effects, "camera")
            }
        }
    }
}

/// Runs `batch` (or its shard) with the effects `list` observed by `observation`; with `set`, each
/// particle draws its shape from the set (`batch.shape` is then ignored). A rendered observation's
/// lens is seeded with the batch's seed. `done` is called once per particle and pass
/// ([`Plan::passes`]).
pub fn run(
    batch: &Batch,
    set: Option<(&str, &[Shape])>,
    list: &[(Effect, f64)],
    observation: &Observation,
    done: &(dyn Fn() + Sync),
) -> Result<Outcome, PlanError> {
    let plan = plan(list, observation, set.is_some())?;
    let fx = &Effects::from_list(list);
    let range = batch.shard.map_or(0..batch.n, |s| s.range(batch.n));
    let setup = Setup {
        shape: batch.shape.clone(),
        material: batch.material,
        vn: batch.vn,
        vt: batch.vt,
        observation: match observation {
            Observation::Ideal => Observation::Ideal,
            // The rendered batch's baseline goes through the stand-in.
            _ => Observation::StandIn,
        },
    };
    let lens = |cfg: &LensConfig| {
        Lens::new(LensConfig {
            seed: batch.seed,
            ..cfg.clone()
        })
    };
    Ok(match (plan, observation) {
        (Plan::Ideal, _) => {
            let (table, summary) = match set {
                Some((name, shapes)) => run_set(batch, name, shapes, done)?,
                None => batch.run(done).map_err(SimulationError::from)?,
            };
            Outcome::Ideal { table, summary }
        }
        (Plan::Effects, _) => {
            let t0 = Instant::now();
            let sims = simulate_counted(&setup, fx, batch.seed, range, done)?;
            let table = to_table(&sims);
            let summary = summarise(
                &table,
                &batch.run_info(),
                batch.shard,
                t0.elapsed().as_secs_f64(),
            );
            Outcome::Effects {
                table,
                summary,
                effects: *fx,
                observe: if observation.through_camera() {
                    "lens"
                } else {
                    "none"
                },
            }
        }
        (Plan::Rendered, Observation::Rendered(cfg)) => {
            let (ideal, summary) = batch.run(done).map_err(SimulationError::from)?;
            let start = Instant::now();
            let imp = Impactor::new(batch.shape.clone(), batch.material)
                .map_err(SimulationError::from)?;
            let results = observe_batch(
                &lens(cfg),
                &imp,
                batch.seed,
                range,
                batch.vn,
                batch.vt,
                done,
            );
            let measured = table(&results);
            let q: Vec<&CollisionRow> = measured.rows.iter().filter(|r| r.qualified).collect();
            let mean = |f: &dyn Fn(&CollisionRow) -> f64| {
                q.iter().map(|r| f(r)).sum::<f64>() / q.len().max(1) as f64
            };
            let mean_ideal_e = results
                .iter()
                .filter(|r| r.measured.as_ref().is_some_and(|m| m.qualified))
                .map(|r| r.ideal.e)
                .sum::<f64>()
                / q.len().max(1) as f64;
            let camera = CameraFigures {
                impacts: results.len(),
                qualified: q.len(),
                seconds: start.elapsed().as_secs_f64(),
                mean_e: mean(&|r| r.e),
                mean_ideal_e,
                mean_en: mean(&|r| r.en),
                mean_ideal_e_all: results.iter().map(|r| r.ideal.e).sum::<f64>()
                    / results.len().max(1) as f64,
                mean_ideal_en_all: results.iter().map(|r| r.ideal.en).sum::<f64>()
                    / results.len().max(1) as f64,
                mean_ideal_en: results
                    .iter()
                    .filter(|r| r.measured.as_ref().is_some_and(|m| m.qualified))
                    .map(|r| r.ideal.en)
                    .sum::<f64>()
                    / q.len().max(1) as f64,
            };
            Outcome::Rendered {
                measured,
                ideal,
                summary,
                camera,
                qualification: tally(&results, dof_mm(cfg)),
            }
        }
        (Plan::RenderedEffects, Observation::Rendered(cfg)) => {
            let t0 = Instant::now();
            let results = camera_results_counted(&setup, fx, batch.seed, range, &lens(cfg), done)?;
            let table = table(&results);
            let summary = summarise(
                &table,
                &batch.run_info(),
                batch.shard,
                t0.elapsed().as_secs_f64(),
            );
            Outcome::RenderedEffects {
                table,
                summary,
                effects: *fx,
                qualification: tally(&results, dof_mm(cfg)),
            }
        }
        (Plan::Rendered | Plan::RenderedEffects, _) => {
            unreachable!("a rendered plan comes from a rendered observation")
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plans_refuse_what_cannot_run() {
        let glue = [(Effect::Adhesion, 0.2)];
        let rendered = Observation::Rendered(Box::default());
        assert_eq!(plan(&[], &Observation::Ideal, true), Ok(Plan::Ideal));
        assert_eq!(plan(&[], &Observation::StandIn, false), Ok(Plan::Effects));
        assert_eq!(plan(&glue, &Observation::Ideal, false), Ok(Plan::Effects));
        // An effect at strength 0 still asks for the run with effects (and its effects.json).
        let off = [(Effect::Adhesion, 0.0)];
        assert_eq!(plan(&off, &Observation::Ideal, false), Ok(Plan::Effects));
        assert!(Effects::from_list(&off).active().is_empty());
        assert_eq!(plan(&[], &rendered, false), Ok(Plan::Rendered));
        assert_eq!(plan(&glue, &rendered, false), Ok(Plan::RenderedEffects));
        assert_eq!(plan(&[], &rendered, true), Err(PlanError::RenderedSet));
        assert_eq!(
            plan(&glue, &Observation::StandIn, true),
            Err(PlanError::SetWithEffects)
        );
    }
}
