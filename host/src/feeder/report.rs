//! What `analyse feeder` computes and writes: the controller (or a fixed frequency) against the
//! fixed-frequency sweep on the scenario's stationary version and, if it drifts or steps, on the
//! scenario as given, plus the step response; `feeder.json` ([`Report`]) and a plot per variant.

use std::path::Path;

use serde::Serialize;

use super::metrics::{StepResponse, step_response};
use super::metrics::{sweep_counted, sweep_points};
use super::plots::{self, PlotError};
use super::sim::{Drive, Sample, controller_config, run};
use super::{FeederScenario, RunSummary, summarise};
use crate::file_error::FileError;
use crate::report::provenance::Provenance;

/// Runs shorter than this (s) cannot rank the controller against the sweep: the yield ratio of
/// 60 s runs scatters by +-10 % (docs/validation/feeder.md), 600 s runs keep it near 1 %.
pub const RANKING_DURATION_S: f64 = 600.0;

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
    /// How the comparison was run (`report::provenance`); set by `analyse`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub provenance: Option<Provenance>,
    /// What the figures below do not say by themselves (also printed on stderr).
    pub warnings: Vec<String>,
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
    compare_counted(
        scenario,
        driver,
        duration_s,
        sweep_step_hz,
        step_runs,
        &|| {},
    )
}

/// Whether the comparison has the drifting variant beside the stationary one.
fn drifting(scenario: &FeederScenario) -> bool {
    scenario.step.at_s >= 0.0
        || scenario.release.fill_drift_per_s != 0.0
        || scenario.release.moisture_amplitude != 0.0
}

/// The runs [`compare_counted`] counts: per variant, the driven run and the sweep's.
pub fn planned_runs(scenario: &FeederScenario, sweep_step_hz: f64) -> u64 {
    let variants = if drifting(scenario) { 2 } else { 1 };
    let sweep = if sweep_step_hz > 0.0 {
        sweep_points(scenario, sweep_step_hz)
    } else {
        0
    };
    variants * (1 + sweep as u64)
}

/// [`compare`], calling `done` after each run of [`planned_runs`] (in any order).
pub fn compare_counted(
    scenario: &FeederScenario,
    driver: Driver,
    duration_s: f64,
    sweep_step_hz: f64,
    step_runs: u32,
    done: &(dyn Fn() + Sync),
) -> Report {
    let mut variants = vec![("stationary", scenario.stationary())];
    if drifting(scenario) {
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
                || {
                    let r = run(s, drive, duration_s);
                    done();
                    r
                },
                || (sweep_step_hz > 0.0).then(|| sweep_counted(s, duration_s, sweep_step_hz, done)),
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
        .collect::<Vec<Variant>>();
    let step = (driver == Driver::Controller && scenario.step.at_s >= 0.0 && step_runs > 0)
        .then(|| step_response(scenario, step_runs, 20.0, 5.0));
    Report {
        provenance: None,
        warnings: warnings(scenario, duration_s, &variants),
        scenario: scenario.clone(),
        duration_s,
        variants,
        step_response: step,
    }
}

/// What the README and the validation already know about such runs: a run too short to rank
/// controller and sweep, and a run whose ambiguity lies above the ceiling.
fn warnings(scenario: &FeederScenario, duration_s: f64, variants: &[Variant]) -> Vec<String> {
    let mut out = Vec::new();
    if duration_s < RANKING_DURATION_S && variants.iter().any(|v| v.yield_ratio.is_some()) {
        out.push(format!(
            "runs of {duration_s} s are too short to rank the controller against the sweep: the \
             yield ratio of 60 s runs scatters by +-10 % (docs/validation/feeder.md); give \
             --duration {RANKING_DURATION_S} or more to rank them"
        ));
    }
    let ceiling = scenario.ambiguity_ceiling;
    for v in variants {
        if v.run.ambiguity > ceiling {
            out.push(format!(
                "{}: the {} run's ambiguity {:.2} % is above the ceiling {:.1} %: {}",
                v.name,
                v.run.drive,
                v.run.ambiguity * 100.0,
                ceiling * 100.0,
                if v.run.drive.starts_with("fixed") {
                    "this fixed frequency feeds faster than the ceiling allows"
                } else {
                    "the controller steers the ambiguity to the ceiling from noisy blocks, so a \
                     run may end a little above it; the sweep's best counts only frequencies \
                     that keep it"
                }
            ));
        }
    }
    out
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
