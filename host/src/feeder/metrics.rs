//! Figures of a run and the fixed-frequency sweep.

use rayon::prelude::*;
use serde::Serialize;

use super::scenario::FeederScenario;
use super::sim::{Drive, RunOutput, Sample, run};

/// The figures `analyse feeder` prints for one run.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct RunSummary {
    /// "controller" or "fixed".
    pub drive: String,
    /// The fixed frequency (Hz), or the mean setpoint of the controller.
    pub frequency_hz: f64,
    pub duration_s: f64,
    pub qualified: u64,
    pub qualified_per_min: f64,
    /// (merges + ambiguous matches) / new tracks over the run.
    pub ambiguity: f64,
    pub mean_in_view: f64,
    /// Share of frames with more particles in view than the ceiling.
    pub over_view_ceiling: f64,
    pub time_to_800_s: Option<f64>,
    /// Time after the step until the setpoint stays settled (see [`settling_time`]).
    pub settling_s: Option<f64>,
}

pub fn summarise(s: &FeederScenario, drive: Drive, out: &RunOutput) -> RunSummary {
    let duration_s = out.frames as f64 / s.frame_rate_hz;
    let (name, frequency_hz) = match drive {
        Drive::Fixed(hz) => ("fixed", hz),
        Drive::Controller(_) => {
            let n = out.samples.len().max(1) as f64;
            let mean = out.samples.iter().map(|x| x.setpoint_hz).sum::<f64>() / n;
            ("controller", mean)
        }
    };
    let settling_s = match drive {
        Drive::Controller(_) if s.step.at_s >= 0.0 => settling_time(&out.samples, s.step.at_s),
        _ => None,
    };
    RunSummary {
        drive: name.to_string(),
        frequency_hz,
        duration_s,
        qualified: out.qualified,
        qualified_per_min: out.qualified as f64 / duration_s * 60.0,
        ambiguity: out.ambiguity_events as f64 / out.births.max(1) as f64,
        mean_in_view: out.in_view_sum as f64 / out.frames.max(1) as f64,
        over_view_ceiling: out.frames_over_view_ceiling as f64 / out.frames.max(1) as f64,
        time_to_800_s: out.time_to_800_s,
        settling_s,
    }
}

/// Settling after a step at `at_s`: the setpoint, averaged over 0.1 s, is compared with its mean
/// over 3-8 s after the step; the band is 10 % of the change from its mean over the 5 s before the
/// step, at least 1 Hz. Settling time = end of the last 0.1 s average outside the band within 8 s
/// of the step. None if the run does not cover 8 s after the step.
pub fn settling_time(samples: &[Sample], at_s: f64) -> Option<f64> {
    let mean = |a: f64, b: f64| {
        let v: Vec<f64> = samples
            .iter()
            .filter(|x| x.t_s >= a && x.t_s < b)
            .map(|x| x.setpoint_hz)
            .collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    };
    let last_t = samples.last()?.t_s;
    if last_t < at_s + 8.0 {
        return None;
    }
    let before = mean(at_s - 5.0, at_s)?;
    let after = mean(at_s + 3.0, at_s + 8.0)?;
    let band = (0.1 * (after - before).abs()).max(1.0);
    let mut settled = 0.0;
    let mut t = at_s;
    while t < at_s + 8.0 {
        let m = mean(t, t + 0.1)?;
        if (m - after).abs() > band {
            settled = t + 0.1 - at_s;
        }
        t += 0.1;
    }
    Some(settled)
}

/// Runs of fixed frequencies and the best of them in hindsight.
#[derive(Clone, Debug, Serialize)]
pub struct SweepResult {
    pub runs: Vec<RunSummary>,
    /// Index of the best run that kept the ambiguity ceiling (None if none did).
    pub best: Option<usize>,
}

impl SweepResult {
    pub fn best_run(&self) -> Option<&RunSummary> {
        self.best.and_then(|i| self.runs.get(i))
    }
}

/// Fixed frequencies from `min_hz` to `max_hz` in steps of `step_hz`, in parallel (each run is
/// sequential and seeded by the scenario, so results do not depend on the thread count).
pub fn sweep(s: &FeederScenario, duration_s: f64, step_hz: f64) -> SweepResult {
    let n = ((s.max_hz - s.min_hz) / step_hz).floor() as usize + 1;
    let freqs: Vec<f64> = (0..n).map(|i| s.min_hz + i as f64 * step_hz).collect();
    let runs: Vec<RunSummary> = freqs
        .par_iter()
        .map(|&hz| summarise(s, Drive::Fixed(hz), &run(s, Drive::Fixed(hz), duration_s)))
        .collect();
    let best = runs
        .iter()
        .enumerate()
        .filter(|(_, r)| r.ambiguity <= s.ambiguity_ceiling)
        .max_by(|a, b| a.1.qualified_per_min.total_cmp(&b.1.qualified_per_min))
        .map(|(i, _)| i);
    SweepResult { runs, best }
}
