//! `analyse diagnose`: the sim-to-real gap, which effect explains it, how far it shrinks.

use std::path::PathBuf;

use anyhow::{Context, bail};
use rebound_host::diagnose::Options;
use rebound_host::diagnose::measured::load;
use rebound_host::diagnose::report::write_outputs;
use rebound_host::diagnose::run::diagnose;
use rebound_host::diagnose::selfcheck::{confusion_text, self_check};
use rebound_host::effects::{ALL, Effect};

use rebound_host::camera::Observation;
use rebound_host::simulation::effects::Setup;

use crate::args::model::ModelArgs;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The measurement: a collisions.csv, a summary.json, or a TOML with `[measured.X]` tables.
    #[arg(long)]
    measured: Option<PathBuf>,
    /// Which `[measured.X]` table of a TOML file [default: the first].
    #[arg(long)]
    table: Option<String>,
    #[command(flatten)]
    model: ModelArgs,
    /// Candidate effects, comma-separated [default: all].
    #[arg(long, value_delimiter = ',')]
    candidates: Option<Vec<String>>,
    /// Share of the measured impacts held out for the before/after check.
    #[arg(long, default_value_t = 0.3)]
    holdout: f64,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Simulated impacts per evaluation.
    #[arg(long, default_value_t = 1000)]
    n_sim: u64,
    /// Bootstrap resamples (intervals) and permutations (p-values).
    #[arg(long, default_value_t = 200)]
    boot: usize,
    #[arg(long, default_value_t = 199)]
    perms: usize,
    /// `--observe camera`: particles rendered per batch of the held-out check (the rendered lens
    /// qualifies a few % of them).
    #[arg(long, default_value_t = rebound_host::diagnose::camera::CAMERA_PARTICLES)]
    camera_n: u64,
    /// Output directory (diagnosis.json, report.md, plots).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print the candidate effects as JSON and exit.
    #[arg(long)]
    list_effects: bool,
    /// Blind diagnoses of data simulated with a hidden effect (or none).
    #[arg(long)]
    self_check: bool,
    /// Trials of the self-check.
    #[arg(long, default_value_t = 18)]
    trials: usize,
    /// Self-check: hide only the effects the identifiability check finds detectable at these sizes
    /// (all candidates are still offered to the diagnosis).
    #[arg(long)]
    identifiable_only: bool,
    /// Measured impacts per self-check trial.
    #[arg(long, default_value_t = 1000)]
    n_meas: u64,
}

fn candidates(list: &Option<Vec<String>>) -> anyhow::Result<Vec<Effect>> {
    match list {
        None => Ok(ALL.to_vec()),
        Some(v) => v
            .iter()
            .map(|n| {
                Effect::from_name(n)
                    .with_context(|| format!("unknown effect `{n}` (see --list-effects)"))
            })
            .collect(),
    }
}

pub fn run(a: Args) -> anyhow::Result<()> {
    if a.list_effects {
        let specs: Vec<_> = ALL.iter().map(|e| e.spec()).collect();
        println!("{}", serde_json::to_string_pretty(&specs)?);
        return Ok(());
    }
    if !(a.holdout > 0.0 && a.holdout < 1.0) {
        bail!("--holdout must lie in (0, 1)");
    }
    if a.n_sim < 50 {
        bail!("--n-sim must be at least 50");
    }
    let (setup, baseline) = a.model.setup()?;
    let opt = Options {
        candidates: candidates(&a.candidates)?,
        holdout: a.holdout,
        seed: a.seed,
        n_sim: a.n_sim,
        boot: a.boot.max(20),
        perms: a.perms.max(19),
        baseline,
        camera_particles: a.camera_n.max(100),
        ..Options::default()
    };
    if a.self_check {
        // The trials' "measured" impacts are simulated through the stand-in, so a rendered
        // held-out check would compare two different lenses.
        let setup = if let Observation::Rendered(_) = setup.observation {
            eprintln!(
                "note: the self-check simulates its measured impacts through the stand-in lens; the rendered check of --observe camera is skipped"
            );
            Setup {
                observation: Observation::StandIn,
                ..setup
            }
        } else {
            setup
        };
        let s = self_check(&setup, &opt, a.trials.max(1), a.n_meas, a.identifiable_only)
            .map_err(anyhow::Error::msg)?;
        let id = &s.identifiability;
        println!(
            "identifiability at {} measured / {} simulated qualified impacts (gap-test critical value {:.3}):",
            id.n_measured, id.n_simulated, id.critical
        );
        for e in &id.effects {
            println!("  {:>20}: {}", e.effect, e.reason);
            println!(
                "  {:>20}  without the joint gap (critical {:.3}): {} {:.3} vs {:.3} needed",
                "", id.critical_marginal, e.marginal.0, e.marginal.1, e.marginal.2
            );
        }
        for t in &s.trials {
            println!(
                "hidden {:>20} {:>9.4}{} -> verdict {:>20}{}  top {:>20}  rank {:?}  fitted {:?}  shrink {:?} (truth {:?}; above the floor {:?})  p {:.3}",
                t.hidden,
                t.strength,
                if t.identifiable { " " } else { "*" },
                t.verdict,
                if t.rivals.is_empty() {
                    String::new()
                } else {
                    format!(" (rivals {})", t.rivals.join(", "))
                },
                t.top,
                t.rank,
                t.fitted.map(|x| (x * 1e4).round() / 1e4),
                t.shrink.map(|x| (x * 1e3).round() / 1e3),
                t.truth_shrink.map(|x| (x * 1e3).round() / 1e3),
                t.excess_shrink.map(|x| (x * 1e3).round() / 1e3),
                t.p_value
            );
        }
        println!("(* not identifiable at these sizes)");
        print!("{}", confusion_text(&s));
        println!(
            "ranked first (upper half) {:.0} % (or a rival the verdict names: {:.0} %), identified {:.0} %, none on no-effect trials {:.0} %, median held-out shrink of the gap above the noise floor {:.0} % (the true effect at its true strength: {:.0} %); of the raw gap {:.0} % (true effect: {:.0} %), {:.1} s",
            100.0 * s.ranked_first_upper,
            100.0 * s.first_or_rival_upper,
            100.0 * s.identified,
            100.0 * s.none_correct,
            100.0 * s.median_excess_shrink,
            100.0 * s.median_truth_excess_shrink,
            100.0 * s.median_shrink,
            100.0 * s.median_truth_shrink,
            s.seconds
        );
        let i = &s.identifiable;
        println!(
            "over the {} identifiable effects ({}; the others are listed above as not identifiable from these observables): ranked first in {:.0} % of {} upper-half trials ({:.0} % counting a confusable partner as its class), identified {:.0} %, median held-out shrink above the noise floor {:.0} %, of the raw gap {:.0} % (true effect: {:.0} %)",
            i.effects.len(),
            i.effects.join(", "),
            100.0 * i.ranked_first_upper,
            i.upper_trials,
            100.0 * i.class_first_upper,
            100.0 * i.identified,
            100.0 * i.median_excess_shrink,
            100.0 * i.median_shrink,
            100.0 * i.median_truth_shrink
        );
        if let Some(dir) = &a.out {
            std::fs::create_dir_all(dir)?;
            std::fs::write(
                dir.join("selfcheck.json"),
                serde_json::to_string_pretty(&s)?,
            )?;
        }
        println!(
            "{}",
            serde_json::to_string(&serde_json::json!({
                "trials": s.trials.len(), "ranked_first_upper": s.ranked_first_upper, "first_or_rival_upper": s.first_or_rival_upper, "identified": s.identified,
                "none_correct": s.none_correct, "median_shrink": s.median_shrink,
            "median_excess_shrink": s.median_excess_shrink, "median_truth_shrink": s.median_truth_shrink,
            "median_truth_excess_shrink": s.median_truth_excess_shrink, "identifiable": s.identifiable, "seconds": s.seconds
            }))?
        );
        return Ok(());
    }
    let Some(path) = &a.measured else {
        bail!("give --measured FILE (or --list-effects, --self-check)");
    };
    let Some(out) = &a.out else {
        bail!("give --out DIR");
    };
    let m = load(path, a.table.as_deref())?;
    let (d, samples) = diagnose(&setup, &m, &opt).map_err(anyhow::Error::msg)?;
    write_outputs(out, &d, &samples)
        .map_err(|e| anyhow::anyhow!("writing {}: {e}", out.display()))?;
    print!("{}", rebound_host::diagnose::report::short(&d));
    println!("-> {}", out.display());
    Ok(())
}
