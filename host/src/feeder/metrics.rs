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
    /// Time after the step until the setpoint of this one run stays settled ([`settling_time`]);
    /// the run's Poisson noise (+-2 Hz) makes it an upper bound: `analyse feeder` prints the
    /// ensemble figure of [`step_response`] instead.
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

/// Settling after a step at `at_s`: the frequency loop has settled when the setpoint, averaged
/// over 0.1 s, stays within a band around the frequency that gives the controller's target
/// density under the new release curve ([`Sample::ideal_hz`]; the density target itself does not
/// move with the release curve). Band: 10 % of the ideal frequency's change at the step, at least
/// 1 Hz. Settling time = end of the last 0.1 s outside the band within 5 s of the step; None if
/// the run ends earlier.
pub fn settling_time(samples: &[Sample], at_s: f64) -> Option<f64> {
    let window = |a: f64, b: f64| samples.iter().filter(move |x| x.t_s >= a && x.t_s < b);
    let mean = |a: f64, b: f64, f: fn(&Sample) -> f64| {
        let (n, sum) = window(a, b).fold((0usize, 0.0), |(n, s), x| (n + 1, s + f(x)));
        (n > 0).then(|| sum / n as f64)
    };
    if samples.last()?.t_s < at_s + 5.0 {
        return None;
    }
    let before = mean(at_s - 1.0, at_s, |x| x.ideal_hz)?;
    let after = mean(at_s, at_s + 1.0, |x| x.ideal_hz)?;
    let band = (0.1 * (after - before).abs()).max(1.0);
    let mut settled = 0.0;
    for i in 0..50 {
        let t = at_s + 0.1 * f64::from(i);
        let err = mean(t, t + 0.1, |x| x.setpoint_hz - x.ideal_hz)?;
        if err.abs() > band {
            settled = t + 0.1 - at_s;
        }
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
    sweep_counted(s, duration_s, step_hz, &|| {})
}

/// Frequencies of the sweep in steps of `step_hz`.
pub fn sweep_points(s: &FeederScenario, step_hz: f64) -> usize {
    ((s.max_hz - s.min_hz) / step_hz).floor() as usize + 1
}

/// [`sweep`], calling `done` after each frequency's run (in any order).
pub fn sweep_counted(
    s: &FeederScenario,
    duration_s: f64,
    step_hz: f64,
    done: &(dyn Fn() + Sync),
) -> SweepResult {
    let n = sweep_points(s, step_hz);
    let freqs: Vec<f64> = (0..n).map(|i| s.min_hz + i as f64 * step_hz).collect();
    let runs: Vec<RunSummary> = freqs
        .par_iter()
        .map(|&hz| {
            let r = summarise(s, Drive::Fixed(hz), &run(s, Drive::Fixed(hz), duration_s));
            done();
            r
        })
        .collect();
    let best = runs
        .iter()
        .enumerate()
        .filter(|(_, r)| r.ambiguity <= s.ambiguity_ceiling)
        .max_by(|a, b| a.1.qualified_per_min.total_cmp(&b.1.qualified_per_min))
        .map(|(i, _)| i);
    SweepResult { runs, best }
}

/// The step response of the frequency loop in expectation: `seeds` runs of the controller that
/// differ only in the seed, the step at `before_s`, each `before_s + after_s` long; the error of
/// the setpoint from [`Sample::ideal_hz`] is averaged over the runs per 10 ms block (the Poisson
/// noise of one run, +-2 Hz at the default release, would hide the loop's own response).
#[derive(Clone, Debug, Serialize)]
pub struct StepResponse {
    pub runs: u32,
    /// Change of the ideal frequency at the step (Hz).
    pub step_hz: f64,
    /// Band used: 10 % of the step, at least 0.5 Hz.
    pub band_hz: f64,
    /// Time after the step until the mean error (0.1 s averages) stays inside the band.
    pub settling_s: f64,
    /// (time after the step, mean setpoint error in Hz) per 0.1 s.
    pub mean_error: Vec<(f64, f64)>,
}

pub fn step_response(s: &FeederScenario, seeds: u32, before_s: f64, after_s: f64) -> StepResponse {
    let mut sc = s.clone();
    sc.step.at_s = before_s;
    let runs: Vec<Vec<Sample>> = (0..seeds)
        .into_par_iter()
        .map(|i| {
            let mut si = sc.clone();
            si.seed = s.seed.wrapping_add(u64::from(i) + 1);
            let cfg = super::sim::controller_config(&si);
            run(&si, Drive::Controller(cfg), before_s + after_s).samples
        })
        .collect();
    let n = runs.iter().map(Vec::len).min().unwrap_or(0);
    let mean_at = |i: usize, f: &dyn Fn(&Sample) -> f64| {
        runs.iter().map(|r| f(&r[i])).sum::<f64>() / runs.len().max(1) as f64
    };
    let t_of = |i: usize| runs.first().map_or(0.0, |r| r[i].t_s);
    let chunk = |a: f64, b: f64, f: &dyn Fn(&Sample) -> f64| {
        let idx: Vec<usize> = (0..n).filter(|&i| t_of(i) >= a && t_of(i) < b).collect();
        idx.iter().map(|&i| mean_at(i, f)).sum::<f64>() / idx.len().max(1) as f64
    };
    let before = chunk(before_s - 1.0, before_s, &|x| x.ideal_hz);
    let after = chunk(before_s, before_s + after_s, &|x| x.ideal_hz);
    let step_hz = after - before;
    let band_hz = (0.1 * step_hz.abs()).max(0.5);
    let mut mean_error = Vec::new();
    let mut settling_s = 0.0;
    let mut t = before_s;
    while t + 0.1 <= before_s + after_s {
        let e = chunk(t, t + 0.1, &|x| x.setpoint_hz - x.ideal_hz);
        mean_error.push((t - before_s, e));
        if e.abs() > band_hz {
            settling_s = t + 0.1 - before_s;
        }
        t += 0.1;
    }
    StepResponse {
        runs: seeds,
        step_hz,
        band_hz,
        settling_s,
        mean_error,
    }
}
