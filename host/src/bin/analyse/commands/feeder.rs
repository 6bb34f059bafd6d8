//! `analyse feeder`: the feeder controller closed around the feeder model, against fixed
//! frequencies, on the scenario as given and on its stationary version (no drift, no step)
//! (`rebound_host::feeder::report`).

use std::path::PathBuf;

use anyhow::bail;
use clap::ValueEnum;
use rebound_host::feeder::FeederScenario;
use rebound_host::feeder::report::{Driver, compare_counted, planned_runs};
use rebound_host::limits;
use rebound_host::report::provenance::Provenance;

use crate::args::out::OutDir;
use crate::args::progress;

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
    /// Fixed frequency in Hz for --controller off.
    #[arg(long, default_value_t = 65.0)]
    fixed: f64,
    /// Simulated time per run in seconds. The yield of one run carries Poisson noise of about
    /// 1/sqrt(qualified impacts): 600 s keeps it near 1 %; shorter runs cannot rank controller
    /// and sweep (a warning says so).
    #[arg(long, default_value_t = 600.0)]
    duration: f64,
    /// Step of the fixed-frequency sweep in Hz; 0 = no sweep.
    #[arg(long, default_value_t = 1.0)]
    sweep_step: f64,
    /// Runs averaged for the step response, a count (0 = none).
    #[arg(long, default_value_t = 128)]
    step_runs: u32,
    /// Seed of the feeder's random release and of the runs [default: the scenario's, 1].
    #[arg(long)]
    seed: Option<u64>,
    /// Output folder: feeder.json and feeder_*.svg/png (an earlier feeder output is replaced).
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    figures: crate::args::report::FigureArgs,
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".to_string(), |x| format!("{x:.digits$}"))
}

pub fn run(a: Args, mut provenance: Provenance) -> anyhow::Result<()> {
    // Everything is checked before the runs, and nothing is written before they are done.
    if !(a.duration > 1.0 && a.duration <= 3600.0) {
        bail!("--duration must be in (1, 3600] s");
    }
    if !(a.sweep_step.is_finite() && a.sweep_step >= 0.0) {
        bail!("--sweep-step must be a number >= 0 (0: no sweep)");
    }
    if !a.fixed.is_finite() {
        bail!("--fixed must be a number, got {}", a.fixed);
    }
    limits::check("--step-runs", u64::from(a.step_runs), limits::MAX_STEP_RUNS)?;
    let mut scenario = match &a.scenario {
        Some(p) => FeederScenario::load(p)?,
        None => FeederScenario::jiang2019(),
    };
    if let Some(seed) = a.seed {
        scenario.seed = seed;
    }
    if a.sweep_step > 0.0 {
        let points = ((scenario.max_hz - scenario.min_hz) / a.sweep_step).floor() + 1.0;
        limits::check_f64(
            "sweep points ((max_hz - min_hz) / --sweep-step + 1)",
            points,
            limits::MAX_SWEEP_POINTS as f64,
        )?;
    }
    if a.controller == OnOff::Off && !(scenario.min_hz..=scenario.max_hz).contains(&a.fixed) {
        bail!(
            "--fixed {} Hz is outside the feeder's range {}-{} Hz",
            a.fixed,
            scenario.min_hz,
            scenario.max_hz
        );
    }
    let inputs: Vec<PathBuf> = a.scenario.iter().cloned().collect();
    let fig = a.figures.options(&a.out)?;
    let mut out = OutDir::prepare(&a.out, "feeder", &inputs)?;
    let driver = match a.controller {
        OnOff::On => Driver::Controller,
        OnOff::Off => Driver::Fixed(a.fixed),
    };
    let bar = progress::bar(planned_runs(&scenario, a.sweep_step), "runs");
    let mut report = compare_counted(
        &scenario,
        driver,
        a.duration,
        a.sweep_step,
        a.step_runs,
        &|| bar.inc(1),
    );
    bar.finish_and_clear();
    provenance.seed = Some(scenario.seed);
    report.provenance = Some(provenance);
    let written = report.write_with(out.path()?, &fig)?;
    out.commit()?;
    let path = a.out.join(written.file_name().unwrap_or_default());

    let step = report.step_response.as_ref();
    if let Some(r) = step {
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
    for v in &report.variants {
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
                step.filter(|_| v.name != "stationary")
                    .map(|x| x.settling_s),
                2
            ),
            opt(b.map(|b| b.frequency_hz), 0),
            opt(b.map(|b| b.qualified_per_min), 0),
            opt(b.map(|b| b.ambiguity * 100.0), 2),
            opt(v.yield_ratio, 3),
        );
    }
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    println!("wrote {} and feeder_*.svg/png", path.display());
    Ok(())
}
