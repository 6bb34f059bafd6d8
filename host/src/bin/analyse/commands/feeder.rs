//! `analyse feeder`: the feeder controller closed around the feeder model, against fixed
//! frequencies, on the scenario as given and on its stationary version (no drift, no step).

use std::path::PathBuf;

use anyhow::{Context, bail};
use clap::ValueEnum;
use rebound_host::feeder::metrics::{StepResponse, step_response};
use rebound_host::feeder::sim::controller_config;
use rebound_host::feeder::{Drive, FeederScenario, RunSummary, plots, run, summarise, sweep};
use serde::Serialize;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum OnOff {
    On,
    Off,
}

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Feeder scenario (TOML); default: the paper's set-up with the default feeder model.
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// `on`: the controller drives the feeder; `off`: the fixed frequency of --fixed.
    #[arg(long, value_enum, default_value = "on")]
    controller: OnOff,
    /// Fixed frequency (Hz) for --controller off.
    #[arg(long, default_value_t = 65.0)]
    fixed: f64,
    /// Simulated time per run (s). The yield of one run carries Poisson noise of about
    /// 1/sqrt(qualified impacts): 600 s keeps it near 1 %.
    #[arg(long, default_value_t = 600.0)]
    duration: f64,
    /// Step of the fixed-frequency sweep (Hz); 0 = no sweep.
    #[arg(long, default_value_t = 1.0)]
    sweep_step: f64,
    /// Runs averaged for the step response (0 = none).
    #[arg(long, default_value_t = 128)]
    step_runs: u32,
    /// Override the scenario's seed.
    #[arg(long)]
    seed: Option<u64>,
    #[arg(long)]
    out: PathBuf,
}

#[derive(Serialize)]
struct Variant {
    name: String,
    run: RunSummary,
    best_fixed: Option<RunSummary>,
    /// Qualified impacts per minute of the run over those of the best fixed frequency.
    yield_ratio: Option<f64>,
    sweep: Vec<RunSummary>,
}

#[derive(Serialize)]
struct Report<'a> {
    scenario: &'a FeederScenario,
    duration_s: f64,
    variants: Vec<Variant>,
    /// Step response of the controller in expectation (the scenario's step, many seeds).
    step_response: Option<StepResponse>,
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".to_string(), |x| format!("{x:.digits$}"))
}

pub fn run_cmd(a: Args) -> anyhow::Result<()> {
    if !(a.duration > 1.0 && a.duration <= 3600.0) {
        bail!("--duration must be in (1, 3600] s");
    }
    if a.sweep_step.is_nan() || a.sweep_step < 0.0 {
        bail!("--sweep-step must be >= 0");
    }
    let mut scenario = match &a.scenario {
        Some(p) => FeederScenario::load(p)?,
        None => FeederScenario::jiang2019(),
    };
    if let Some(seed) = a.seed {
        scenario.seed = seed;
    }
    if a.controller == OnOff::Off && !(scenario.min_hz..=scenario.max_hz).contains(&a.fixed) {
        bail!(
            "--fixed {} Hz is outside the feeder's range {}-{} Hz",
            a.fixed,
            scenario.min_hz,
            scenario.max_hz
        );
    }
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;

    let drifting = scenario.step.at_s >= 0.0
        || scenario.release.fill_drift_per_s != 0.0
        || scenario.release.moisture_amplitude != 0.0;
    let mut variants = vec![("stationary", scenario.stationary())];
    if drifting {
        variants.push(("drift+step", scenario.clone()));
    }
    let mut out = Vec::new();
    for (name, s) in &variants {
        let drive = match a.controller {
            OnOff::On => Drive::Controller(controller_config(s)),
            OnOff::Off => Drive::Fixed(a.fixed),
        };
        let (output, sw) = rayon::join(
            || run(s, drive, a.duration),
            || (a.sweep_step > 0.0).then(|| sweep(s, a.duration, a.sweep_step)),
        );
        let summary = summarise(s, drive, &output);
        let best = sw.as_ref().and_then(|w| w.best_run().cloned());
        let ratio = best
            .as_ref()
            .map(|b| summary.qualified_per_min / b.qualified_per_min.max(1e-9));
        plots::write(
            &a.out,
            &format!("feeder_{}", name.replace('+', "_")),
            &output.samples,
            best.as_ref()
                .map(|b| (b.frequency_hz, b.qualified_per_min / 60.0)),
            s.ambiguity_ceiling,
        )?;
        out.push(Variant {
            name: name.to_string(),
            run: summary,
            best_fixed: best,
            yield_ratio: ratio,
            sweep: sw.map(|w| w.runs).unwrap_or_default(),
        });
    }

    let step = (a.controller == OnOff::On && scenario.step.at_s >= 0.0 && a.step_runs > 0)
        .then(|| step_response(&scenario, a.step_runs, 20.0, 5.0));
    if let Some(r) = &step {
        println!(
            "step response ({} runs, step at 20 s of the same scenario): ideal frequency {:+.2} Hz, \
             settled within +-{:.2} Hz after {:.2} s",
            r.runs, r.step_hz, r.band_hz, r.settling_s
        );
    }
    println!(
        "feeder: {} s simulated per run, ambiguity ceiling {:.1} %, at most {} in view, {}-{} Hz",
        a.duration,
        scenario.ambiguity_ceiling * 100.0,
        scenario.max_in_view,
        scenario.min_hz,
        scenario.max_hz
    );
    println!(
        "{:<11} {:<10} {:>7} {:>9} {:>8} {:>8} {:>8} {:>9} | {:>9} {:>9} {:>8} {:>7}",
        "scenario",
        "drive",
        "f (Hz)",
        "qual/min",
        "ambig %",
        "in view",
        "t800 (s)",
        "settle(s)",
        "best (Hz)",
        "qual/min",
        "ambig %",
        "ratio"
    );
    for v in &out {
        let r = &v.run;
        let b = v.best_fixed.as_ref();
        println!(
            "{:<11} {:<10} {:>7.1} {:>9.0} {:>8.2} {:>8.1} {:>8} {:>9} | {:>9} {:>9} {:>8} {:>7}",
            v.name,
            r.drive,
            r.frequency_hz,
            r.qualified_per_min,
            r.ambiguity * 100.0,
            r.mean_in_view,
            opt(r.time_to_800_s, 1),
            opt(
                step.as_ref()
                    .filter(|_| v.name != "stationary")
                    .map(|x| x.settling_s),
                2
            ),
            opt(b.map(|b| b.frequency_hz), 0),
            opt(b.map(|b| b.qualified_per_min), 0),
            opt(b.map(|b| b.ambiguity * 100.0), 2),
            opt(v.yield_ratio, 3),
        );
    }
    let report = Report {
        scenario: &scenario,
        duration_s: a.duration,
        variants: out,
        step_response: step,
    };
    let path = a.out.join("feeder.json");
    std::fs::write(&path, serde_json::to_string_pretty(&report)?)
        .with_context(|| format!("writing {}", path.display()))?;
    println!("wrote {} and feeder_*.svg/png", path.display());
    Ok(())
}
