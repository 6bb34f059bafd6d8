//! `analyse diagnose`: the sim-to-real gap, which effect explains it, how far it shrinks
//! (`rebound_host::diagnose`). Three modes by flag: a diagnosis (`--measured F --out D`),
//! `--self-check` and `--list-effects`.

mod candidates;
mod self_check_text;

use std::path::PathBuf;

use anyhow::{Context, bail};
use rebound_host::camera::Observation;
use rebound_host::diagnose::calibrate::parse_list;
use rebound_host::diagnose::measured::load_counted;
use rebound_host::diagnose::report::{short, write_outputs_with};
use rebound_host::diagnose::run::diagnose_counted;
use rebound_host::diagnose::selfcheck::{
    BaseDraw, SELF_CHECK_FILE, prepare, run_trials, summarise,
};
use rebound_host::diagnose::{Options, Param, min_measured};
use rebound_host::effects::ALL;
use rebound_host::limits;
use rebound_host::particle::resolve::{form_variants, resolve_shape};
use rebound_host::report::provenance::Provenance;
use rebound_host::simulation::effects::Setup;
use rebound_host::simulation::output::Shard;

use crate::args::model::{ContactArgs, EffectArgs, ParticleArgs, VelocityArgs};
use crate::args::out::OutDir;
use crate::args::progress;
use crate::args::report::FigureArgs;
use crate::args::shard::parse_shard;
use candidates::{Candidate, TrimmedCandidate, candidates};

/// The defaults that differ from `analyse simulate`'s: a diagnosis compares a measurement with the
/// model, so it defaults to the paper's multi-sphere P1 seen through the camera's stand-in (a
/// measurement went through a camera), where a DEM batch names its model and shape and defaults to
/// ideal records. `--effect` and `--observe` mean something else here, and say so.
#[derive(Debug, clap::Args)]
#[command(
    override_usage = "analyse diagnose --measured <FILE> --out <DIR> [OPTIONS]\n       \
                      analyse diagnose --self-check [--out <DIR>] [--shard <K/N|auto>] [OPTIONS]\n       \
                      analyse diagnose --list-effects",
    group(clap::ArgGroup::new("mode")
        .args(["measured", "self_check", "list_effects"])
        .required(true)),
    mut_arg("model", |a| a.required(false).default_value("ms")),
    mut_arg("shape", |a| a.default_value("P1")),
    mut_arg("effects", |a| a.help(
        "Effects already in the model, NAME=VALUE (repeatable; `--list-effects` names them)"
    )),
    mut_arg("observe", |a| a.required(false).default_value("lens").help(
        "How the simulated impacts are observed: `lens` (the statistical stand-in for the camera: \
         25-frame windows under gravity, jitter, qualification; the default, fast enough for the \
         strength search), `camera` (the stand-in for the search, then the baseline and the best \
         expressible candidate rendered through the camera and the shared analyser for the \
         held-out check) or `none` (ideal camera-plane records)"
    )),
)]
pub struct Args {
    /// The measurement: a collisions.csv, a summary.json, a TOML with `[measured.X]` tables, or
    /// the seed paper's Table 4 built into the binary: `paper:tablet`, `paper:glass`.
    #[arg(long, requires = "out")]
    measured: Option<PathBuf>,
    /// Which `[measured.X]` table of a TOML file [default: the first].
    #[arg(long)]
    table: Option<String>,
    #[command(flatten)]
    particle: ParticleArgs,
    #[command(flatten)]
    velocities: VelocityArgs,
    #[command(flatten)]
    contact: ContactArgs,
    #[command(flatten)]
    effects: EffectArgs,
    /// Candidate effects, comma-separated [default: all].
    #[arg(long, value_parser = TrimmedCandidate, value_delimiter = ',')]
    candidates: Option<Vec<Candidate>>,
    /// Base parameters fitted before any effect, comma-separated, named as the flags above: cor,
    /// friction, normal-force, modulus, damping-mass; or `none` (effects alone on the given base,
    /// no model-form candidates). Each candidate is then fitted jointly with the continuous ones.
    #[arg(long, default_value = "cor,friction,normal-force", value_parser = parse_calibrate)]
    calibrate: CalibrateList,
    /// Share of the measured impacts held out for the before/after check.
    #[arg(long, default_value_t = 0.3)]
    holdout: f64,
    /// Seed of every random draw of the diagnosis (simulated batches, the held-out split,
    /// resamples); the self-check derives each trial's hidden data and diagnosis from it and the
    /// trial's index.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Simulated impacts per evaluation.
    #[arg(long, default_value_t = 1000)]
    n_sim: u64,
    /// Bootstrap resamples (intervals) and permutations (p-values).
    #[arg(long, default_value_t = 200)]
    boot: usize,
    /// Permutations of the gap test, a count: its smallest p-value is 1 / (perms + 1), so the
    /// diagnosis's level alpha = 0.01 needs at least 99 (fewer are refused).
    #[arg(long, default_value_t = 199)]
    perms: usize,
    /// `--observe camera`: particles rendered per batch of the held-out check (the rendered lens
    /// qualifies about a third of P1's: the default gives the seed's ~800 qualified).
    #[arg(long, default_value_t = rebound_host::diagnose::camera::CAMERA_PARTICLES)]
    camera_n: u64,
    /// Output folder: diagnosis.json, report.md, plots; with --self-check, selfcheck.json
    /// (required with --measured and with --shard).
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
    #[command(flatten)]
    figures: FigureArgs,
    /// Self-check: run only the K-th of N slices of the trials (1-based), for job arrays; join
    /// the outputs with `analyse merge`. `auto`: K and N from the scheduler's job array
    /// (docs/cluster.md).
    #[arg(long, value_name = "K/N|auto", value_parser = parse_shard, requires = "self_check")]
    shard: Option<Shard>,
    /// Self-check: `perturbed` draws each trial's hidden base (normal-force variant, input COR,
    /// friction, damping mass, clustering of the silhouette) from the distribution documented in
    /// docs/validation/diagnosis.md before adding the hidden effect; `fixed` makes the data on the
    /// diagnosis's own base (the closed world).
    #[arg(long, value_enum, default_value_t = BaseArg::Perturbed)]
    base: BaseArg,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum BaseArg {
    Perturbed,
    Fixed,
}

/// `--calibrate`'s parameters.
#[derive(Debug, Clone, PartialEq)]
struct CalibrateList(Vec<Param>);

fn parse_calibrate(s: &str) -> Result<CalibrateList, String> {
    parse_list(s).map(CalibrateList)
}

pub fn run(a: Args, provenance: Provenance) -> anyhow::Result<()> {
    if a.list_effects {
        let specs: Vec<_> = ALL.iter().map(|e| e.spec()).collect();
        println!("{}", serde_json::to_string_pretty(&specs)?);
        return Ok(());
    }
    // Everything is checked before the diagnosis runs, and nothing is written before it ran.
    if !(a.holdout > 0.0 && a.holdout < 1.0) {
        bail!("--holdout must lie in (0, 1)");
    }
    if a.n_sim < 50 {
        bail!("--n-sim must be at least 50");
    }
    limits::check("--n-sim", a.n_sim, limits::MAX_DIAGNOSIS_IMPACTS)?;
    limits::check("--n-meas", a.n_meas, limits::MAX_DIAGNOSIS_IMPACTS)?;
    limits::check("--camera-n", a.camera_n, limits::MAX_DIAGNOSIS_IMPACTS)?;
    limits::check("--perms", a.perms as u64, limits::MAX_RESAMPLES)?;
    limits::check("--boot", a.boot as u64, limits::MAX_RESAMPLES)?;
    limits::check("--trials", a.trials as u64, limits::MAX_TRIALS)?;
    if a.self_check && a.trials == 0 {
        bail!("--trials 0: the self-check needs at least 1 trial");
    }
    if a.self_check {
        let need = min_measured(a.holdout);
        if a.n_meas < need as u64 {
            bail!(
                "--n-meas {}: a held-out share of {} needs at least {need} measured impacts",
                a.n_meas,
                a.holdout
            );
        }
    }
    if a.shard.is_some() && a.out.is_none() {
        bail!("--shard writes a slice of the self-check for `analyse merge`: give --out DIR");
    }
    if a.camera_n < 100 {
        bail!("--camera-n must be at least 100 (fewer rendered particles qualify too few)");
    }
    if !a.self_check {
        if a.measured.is_none() {
            bail!("give --measured FILE (or --list-effects, --self-check)");
        }
        if a.out.is_none() {
            bail!("give --out DIR");
        }
    }
    let inputs: Vec<PathBuf> = a.measured.iter().cloned().collect();
    let out = match &a.out {
        Some(dir) => Some(OutDir::prepare(
            dir,
            if a.self_check {
                "diagnose --self-check"
            } else {
                "diagnose"
            },
            &inputs,
        )?),
        None => None,
    };
    let material = a.contact.material()?;
    let model = a.particle.model.model();
    let name = a.particle.shape.as_deref().context("give --shape")?;
    let (shape, note) = resolve_shape(name, model, a.contact.clump_mass())?;
    if let Some(n) = note {
        eprintln!("note: {n}");
    }
    a.velocities.warn_beyond_validity(&material);
    let (vn, vt) = a.velocities.spreads();
    // Model-form candidates need calibration (`--calibrate none` is the diagnosis without them).
    let shape_forms = if a.calibrate.0.is_empty() {
        Vec::new()
    } else {
        form_variants(name, &shape, a.contact.clump_mass())?
    };
    let setup = Setup {
        shape,
        material,
        vn,
        vt,
        observation: a.effects.observation()?,
    };
    let opt = Options {
        candidates: candidates(&a.candidates),
        holdout: a.holdout,
        seed: a.seed,
        n_sim: a.n_sim,
        boot: a.boot,
        perms: a.perms,
        baseline: a.effects.effects(),
        camera_particles: a.camera_n,
        calibrate: a.calibrate.0.clone(),
        shape_forms,
        ..Options::default()
    };
    opt.check()?;
    if a.self_check {
        return run_self_check(&a, setup, &opt, out, provenance);
    }
    let (Some(path), Some(dir), Some(mut out)) = (&a.measured, &a.out, out) else {
        bail!("give --measured FILE and --out DIR");
    };
    let (m, dropped) = load_counted(path, a.table.as_deref(), a.holdout)?;
    if let Some(note) = rebound_host::columns::legacy_note(path) {
        eprintln!("{note}");
    }
    if let Some(d) = dropped.filter(|d| d.dropped > 0) {
        eprintln!("{}: warning: {d}", path.display());
    }
    let fig = a.figures.options(dir)?;
    let bar = progress::bar(opt.candidates.len() as u64, "candidates fitted");
    let d = diagnose_counted(&setup, &m, &opt, &|| bar.inc(1));
    bar.finish_and_clear();
    let (mut d, samples) = d?;
    d.provenance = Some(provenance);
    write_outputs_with(out.path()?, &d, &samples, &fig)
        .with_context(|| format!("writing {}", dir.display()))?;
    out.commit()?;
    for n in d.notes.iter().filter(|n| n.starts_with("zero spread")) {
        eprintln!("{}: warning: {n}", path.display());
    }
    print!("{}", short(&d));
    println!("-> {}", dir.display());
    Ok(())
}

fn run_self_check(
    a: &Args,
    setup: Setup,
    opt: &Options,
    out: Option<OutDir>,
    provenance: Provenance,
) -> anyhow::Result<()> {
    // The trials' "measured" impacts are simulated through the stand-in, so a rendered held-out
    // check would compare two different lenses.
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
    let draw = match a.base {
        BaseArg::Fixed => BaseDraw::Fixed,
        BaseArg::Perturbed => BaseDraw::Perturbed {
            builtin: a
                .particle
                .shape
                .clone()
                .filter(|n| rebound_host::particle::builtin::target(n).is_ok()),
            clump_mass: a.contact.clump_mass(),
        },
    };
    let t0 = std::time::Instant::now();
    let prep = prepare(&setup, opt, a.n_meas, a.identifiable_only, &draw)?;
    let range = a.shard.map_or(0..a.trials, |s| {
        let r = s.range(a.trials as u64);
        r.start as usize..r.end as usize
    });
    let bar = progress::bar((range.end - range.start) as u64, "trials");
    let trials = run_trials(&setup, opt, &prep, range, &|_| bar.inc(1));
    bar.finish_and_clear();
    let mut s = summarise(
        prep.identifiability,
        trials?,
        a.trials,
        a.shard,
        opt.alpha,
        draw.name().into(),
    );
    s.seconds = t0.elapsed().as_secs_f64();
    s.provenance = Some(provenance);
    if let (Some(mut out), Some(dir)) = (out, &a.out) {
        s.write(&out.path()?.join(SELF_CHECK_FILE))
            .with_context(|| format!("writing {}", dir.display()))?;
        out.commit()?;
    }
    self_check_text::print(&s);
    println!("{}", serde_json::to_string(&s.summary())?);
    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::Command;
    use crate::args::model::{ClumpMassArg, ModelArg, NormalForceArg, ObserveArg};
    use rebound_host::effects::Effect;

    fn diagnose(args: &[&str]) -> super::Args {
        let mut all = vec!["diagnose"];
        all.extend(args);
        match crate::parse(&all).unwrap() {
            Command::Diagnose(a) => a,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn defaults_are_the_papers_p1_through_the_stand_in() {
        let a = diagnose(&["--measured", "m.csv", "--out", "o"]);
        assert_eq!(a.particle.model, ModelArg::Ms);
        assert_eq!(a.particle.shape.as_deref(), Some("P1"));
        assert_eq!(a.effects.observe, ObserveArg::Lens);
        assert_eq!(a.contact.normal_force, NormalForceArg::Tensile);
        assert_eq!(a.contact.clump_mass, ClumpMassArg::Spheres);
        assert!(a.candidates.is_none());
        let a = diagnose(&[
            "--self-check",
            "--normal-force",
            "clamped",
            "--clump-mass",
            "voxel",
            "--observe",
            "none",
            "--candidates",
            "drag, lens",
        ]);
        assert_eq!(a.contact.normal_force, NormalForceArg::Clamped);
        assert_eq!(a.contact.clump_mass, ClumpMassArg::Voxel);
        assert_eq!(a.effects.observe, ObserveArg::None);
        assert_eq!(
            super::candidates(&a.candidates),
            vec![Effect::Drag, Effect::Lens]
        );
        // The flag forms later work relies on.
        assert!(diagnose(&["--list-effects"]).list_effects);
        assert!(diagnose(&["--self-check", "--trials", "2"]).self_check);
    }
}
