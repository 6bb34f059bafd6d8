//! What `analyse feeder` computes and writes: the controller (or a fixed frequency) against the
//! fixed-frequency sweep on the scenario's stationary version and, if it drifts or steps, on the
//! scenario as given, plus the step response; `feeder.json` ([`Report`]) and a plot per variant.

use std::path::Path;

use serde::Serialize;

use super::metrics::{StepResponse, step_response};
use super::plots::{self, PlotError};
use super::sim::{Drive, Sample, controller_config, run};
use super::{FeederScenario, RunSummary, summarise, sweep};
use crate::file_error::FileError;

/// What drives the feeder in the compared runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Driver {
    /// The controller, configured for each variant's scenario.
    Controller,
    /// A fixed frequency (Hz).
    Fixed(f64),
}

/// One variant of the scenario: its run, the best fixed frequency of its sweep and the sweep.
#[derive(Clone, Debug, Serialize)]
pub struct Variant {
    pub name: String,
    pub run: RunSummary,
    pub best_fixed: Option<RunSummary>,
    /// Qualified impacts per minute of the run over those of the best fixed frequency.
    pub yield_ratio: Option<f64>,
    pub sweep: Vec<RunSummary>,
    /// The run's blocks, for the plot (not in `feeder.json`).
    #[serde(skip)]
    pub samples: Vec<Sample>,
}

/// `feeder.json`.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub scenario: FeederScenario,
    pub duration_s: f64,
    pub variants: Vec<Variant>,
    /// Step response of the controller in expectation (the scenario's step, many seeds).
    pub step_response: Option<StepResponse>,
}

/// Why the report could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error(transparent)]
    Plot(#[from] PlotError),
    #[error(transparent)]
    File(#[from] FileError),
}

/// The comparison: each variant run for `duration_s` by `driver`, with a sweep in steps of
/// `sweep_step_hz` (0: none); the step response over `step_runs` runs when the controller drives,
/// the scenario has a step and `step_runs > 0`.
pub fn compare(
    scenario: &FeederScenario,
    driver: Driver,
    duration_s: f64,
    sweep_step_hz: f64,
    step_runs: u32,
) -> Report {
    let drifting = scenario.step.at_s >= 0.0
        || scenario.release.fill_drift_per_s != 0.0
        || scenario.release.moisture_amplitude != 0.0;
    let mut variants = vec![("stationary", scenario.stationary())];
    if drifting {
        variants.push(("drift+step", scenario.clone()));
    }
    let variants = variants
        .iter()
        .map(|(name, s)| {
            let drive = match driver {
                Driver::Controller => Drive::Controller(controller_config(s)),
                Driver::Fixed(hz) => Drive::Fixed(hz),
            };
            let (output, sw) = rayon::join(
                || run(s, drive, duration_s),
                || (sweep_step_hz > 0.0).then(|| sweep(s, duration_s, sweep_step_hz)),
            );
            let summary = summarise(s, drive, &output);
            let best = sw.as_ref().and_then(|w| w.best_run().cloned());
            let ratio = best
                .as_ref()
                .map(|b| summary.qualified_per_min / b.qualified_per_min.max(1e-9));
            Variant {
                name: name.to_string(),
                run: summary,
                best_fixed: best,
                yield_ratio: ratio,
                sweep: sw.map(|w| w.runs).unwrap_or_default(),
                samples: output.samples,
            }
        })
        .collect();
    let step = (driver == Driver::Controller && scenario.step.at_s >= 0.0 && step_runs > 0)
        .then(|| step_response(scenario, step_runs, 20.0, 5.0));
    Report {
        scenario: scenario.clone(),
        duration_s,
        variants,
        step_response: step,
    }
}

impl Report {
    /// Writes `feeder_<variant>.svg/png` and `feeder.json` into `dir` (created if missing);
    /// returns the path of `feeder.json`.
    pub fn write(&self, dir: &Path) -> Result<std::path::PathBuf, ReportError> {
        self.write_with(dir, &crate::report::FigureOptions::default())
    }

    /// [`Self::write`] with the figures' resolution and label.
    pub fn write_with(
        &self,
        dir: &Path,
        fig: &crate::report::FigureOptions,
    ) -> Result<std::path::PathBuf, ReportError> {
        std::fs::create_dir_all(dir).map_err(FileError::io(dir))?;
        for v in &self.variants {
            plots::write(
                dir,
                &format!("feeder_{}", v.name.replace('+', "_")),
                &v.name,
                &v.samples,
                v.best_fixed
                    .as_ref()
                    .map(|b| (b.frequency_hz, b.qualified_per_min / 60.0)),
                self.scenario.ambiguity_ceiling,
                fig,
            )?;
        }
        let path = dir.join("feeder.json");
        let text = serde_json::to_string_pretty(self).map_err(FileError::json(&path))?;
        std::fs::write(&path, text).map_err(FileError::io(&path))?;
        Ok(path)
    }
}
