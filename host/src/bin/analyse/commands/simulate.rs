//! `analyse simulate`: a DEM batch of the paper's drop experiment, with effects and an observation
//! (`rebound_host::simulation::observed`).

use std::path::PathBuf;

use anyhow::{Context, anyhow, bail};
use rebound_host::dem::shape::Model;
use rebound_host::limits;
use rebound_host::particle::resolve::{clumps_of, resolve_shape};
use rebound_host::particle::set::load_dir;
use rebound_host::simulation::batch::Batch;
use rebound_host::simulation::observed::{self, Outcome, PlanError};
use rebound_host::simulation::output::Shard;

use crate::args::model::{ContactArgs, EffectArgs, ParticleArgs, VelocityArgs};
use crate::args::out::OutDir;
use crate::args::progress;
use crate::args::shard::parse_shard;
use rebound_host::report::provenance::Provenance;

/// The defaults that differ from `analyse diagnose`'s: a DEM batch names its model and shape (the
/// paper reports both models and three shapes, none is the batch), and its records are the
/// ideal camera-plane values unless asked otherwise (what the paper's simulated tables are); the
/// diagnosis compares with a measurement, so it defaults to the paper's P1 multi-sphere through
/// the camera's stand-in.
#[derive(Debug, clap::Args)]
#[command(
    // One of the two is required, and the usage line shows it.
    group(clap::ArgGroup::new("particle_shape")
        .args(["shape", "shape_set"])
        .required(true)),
    mut_arg("observe", |a| a.required(false).default_value("none")),
)]
pub struct Args {
    #[command(flatten)]
    particle: ParticleArgs,
    /// A folder of clump CSV files (`x_m,y_m,z_m,r_m`, metres): each particle draws its shape from the set
    /// (multi-sphere only).
    #[arg(long)]
    shape_set: Option<PathBuf>,
    /// Particles in the batch, a count (all shards together).
    #[arg(long, default_value_t = 1000)]
    n: u64,
    /// Seed of the batch: particle i's draws derive from (seed, i) alone, so a shard's rows are
    /// the one run's.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output folder: collisions.csv, summary.json (an earlier simulate output is replaced).
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    velocities: VelocityArgs,
    #[command(flatten)]
    contact: ContactArgs,
    /// Run only the K-th of N slices of the batch (1-based), for job arrays; join with `merge`.
    /// `auto`: K and N from the scheduler's job array (Slurm's SLURM_ARRAY_TASK_ID and
    /// SLURM_ARRAY_TASK_COUNT; docs/cluster.md).
    #[arg(long, value_name = "K/N|auto", value_parser = parse_shard)]
    shard: Option<Shard>,
    #[command(flatten)]
    effects: EffectArgs,
}

/// The effects switched on, `NAME=VALUE, ...`.
fn effects_text(effects: &rebound_host::effects::Effects) -> String {
    let on: Vec<String> = effects
        .active()
        .iter()
        .map(|(e, v)| format!("{}={v}", e.name()))
        .collect();
    if on.is_empty() {
        "no effect".into()
    } else {
        on.join(", ")
    }
}

pub fn run(a: Args, provenance: Provenance) -> anyhow::Result<()> {
    // Everything is checked before the batch runs, and nothing is written before it ran.
    let model = a.particle.model.model();
    let clump_mass = a.contact.clump_mass();
    let material = a.contact.material()?;
    if a.n == 0 {
        bail!("--n must be at least 1");
    }
    limits::check("--n", a.n, limits::MAX_IMPACTS)?;
    if a.shape_set.is_some() && model != Model::MultiSphere {
        bail!("--shape-set holds clumps: use --model ms");
    }
    // The library decides what can run (and seeds a rendered lens with the batch's seed); here
    // only its refusals are put in terms of the flags.
    let observation = a.effects.observation()?;
    let plan = observed::plan(&a.effects.effects, &observation, a.shape_set.is_some()).map_err(
        |e| match e {
            PlanError::RenderedSet => anyhow!("--observe camera takes one shape, not a set"),
            PlanError::SetWithEffects => anyhow!(
                "--shape-set runs without --effect and without --observe lens (the batch with \
                 effects takes one shape)"
            ),
            other => other.into(),
        },
    )?;
    // A --shape that names a file is an input; so is every file of a --shape-set.
    let mut inputs: Vec<PathBuf> = a.shape_set.iter().cloned().collect();
    inputs.extend(
        a.particle
            .shape
            .iter()
            .map(PathBuf::from)
            .filter(|p| p.exists()),
    );
    let mut out = OutDir::prepare(&a.out, "simulate", &inputs)?;
    let (shape_name, shape, shape_note, set) = match (&a.particle.shape, &a.shape_set) {
        (_, Some(dir)) => {
            let set = load_dir(dir)?;
            let shapes = clumps_of(&set, clump_mass)?;
            let first = shapes.first().cloned().context("empty shape set")?;
            (dir.display().to_string(), first, None, Some(shapes))
        }
        (Some(name), None) => {
            let (shape, note) = resolve_shape(name, model, clump_mass)?;
            (name.clone(), shape, note, None)
        }
        (None, None) => bail!("give --shape or --shape-set"),
    };
    let (vn, vt) = a.velocities.spreads();
    a.velocities.warn_beyond_validity(&material);
    let batch = Batch {
        model,
        shape_name: shape_name.clone(),
        shape,
        shape_note,
        clump_mass,
        material,
        seed: a.seed,
        n: a.n,
        vn,
        vt,
        shard: a.shard,
    };
    if let Some(note) = &batch.shape_note {
        eprintln!("note: {note}");
    }

    let count = a.shard.map_or(a.n, |s| {
        let r = s.range(a.n);
        r.end - r.start
    });
    // One bar over every pass of the plan: the DEM batch (and the camera after it).
    let bar = if plan.passes() == 2 {
        progress::labelled(count * 2, "impacts", "DEM, then camera")
    } else {
        progress::bar(count, "impacts")
    };
    let set = set.as_deref().map(|s| (shape_name.as_str(), s));
    let outcome = observed::run(&batch, set, &a.effects.effects, &observation, &|| {
        bar.inc(1)
    });
    bar.finish_and_clear();
    let mut outcome = outcome?;
    outcome.set_provenance(provenance);
    outcome
        .write(out.path()?, Some(&crate::args::out::label_of(&a.out)))
        .with_context(|| format!("writing {}", a.out.display()))?;
    out.commit()?;

    let summary = outcome.summary();
    if summary.energy_gain > 0 {
        eprintln!(
            "warning: {} of {} impacts gained kinetic energy even at a 16 times shorter time step \
             (flagged in the energy_gain column of collisions.csv, not qualified)",
            summary.energy_gain, summary.impacts
        );
    }
    if summary.e_above_1 > 0 {
        eprintln!(
            "warning: {} qualified impacts rebound with e > 1 (counted as e_above_1 in \
             summary.json)",
            summary.e_above_1
        );
    }
    let impacts = outcome.table().rows.len();
    let qualified = outcome.table().qualified().count();
    let out = a.out.display();
    let batch_line = || {
        println!(
            "{} impacts ({} finished) of {} {} in {:.2} s -> {out}",
            summary.impacts,
            summary.finished,
            batch.model.name(),
            shape_name,
            summary.wall_time_s,
        )
    };
    match &outcome {
        Outcome::Ideal { .. } => batch_line(),
        Outcome::Rendered {
            camera: c,
            qualification: q,
            ..
        } => {
            print!("camera: {}", q.describe());
            if let Some(w) = q.warning() {
                eprintln!("{w}");
            }
            println!(
                "camera: {} of {} impacts measured and qualified in {:.2} s; qualified mean e \
                 {:.4} (ideal {:.4}), en {:.4} -> collisions.csv (measured), collisions_ideal.csv",
                c.qualified, c.impacts, c.seconds, c.mean_e, c.mean_ideal_e, c.mean_en,
            );
            println!(
                "camera: the qualified impacts' truth e {:.4} / en {:.4} against the whole \
                 batch's {:.4} / {:.4}: the selection qualification makes (in-focus, in-plane \
                 rebounds); measured against the truth of the same impacts: the estimator's",
                c.mean_ideal_e, c.mean_ideal_en, c.mean_ideal_e_all, c.mean_ideal_en_all,
            );
            batch_line();
        }
        Outcome::Effects { effects, .. } => println!(
            "{} impacts ({} qualified, {} rejected by the lens or unfinished) with {} in {:.2} s \
             -> {out}",
            impacts,
            qualified,
            impacts - qualified,
            effects_text(effects),
            summary.wall_time_s,
        ),
        Outcome::RenderedEffects {
            effects,
            qualification: q,
            ..
        } => {
            // The rendered batch with effects prints its qualification, then no statistics.
            print!("camera: {}", q.describe());
            if let Some(w) = q.warning() {
                eprintln!("{w}");
            }
            println!(
                "camera: {qualified} of {impacts} impacts measured and qualified with {} in \
                 {:.2} s -> {out}",
                effects_text(effects),
                summary.wall_time_s,
            );
            return Ok(());
        }
    }
    for name in ["e", "en", "omega2", "dtheta"] {
        if let Some(Some(d)) = summary.observables.get(name) {
            println!(
                "  {name:7} mean {:9.4}  cv {:6.2} %  x50 {:9.4}  span {:6.3}",
                d.mean, d.cv, d.x50, d.span
            );
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::Command;
    use crate::args::model::{ModelArg, ObserveArg};

    fn simulate(args: &[&str]) -> Result<super::Args, clap::Error> {
        let mut all = vec!["simulate"];
        all.extend(args);
        crate::parse(&all).map(|c| match c {
            Command::Simulate(a) => a,
            other => panic!("{other:?}"),
        })
    }

    #[test]
    fn model_and_shape_are_required_and_observe_defaults_to_none() {
        assert!(simulate(&["--shape", "P1", "--out", "o"]).is_err());
        assert!(simulate(&["--model", "ms", "--out", "o"]).is_err());
        let a = simulate(&["--model", "sq", "--shape", "P2", "--out", "o"]).unwrap();
        assert_eq!(a.particle.model, ModelArg::Sq);
        assert_eq!(a.particle.shape.as_deref(), Some("P2"));
        assert_eq!(a.effects.observe, ObserveArg::None);
        let a = simulate(&["--model", "ms", "--shape-set", "d", "--out", "o"]).unwrap();
        assert!(a.particle.shape.is_none() && a.shape_set.is_some());
        assert!(
            simulate(&[
                "--model",
                "ms",
                "--shape",
                "P1",
                "--shape-set",
                "d",
                "--out",
                "o"
            ])
            .is_err()
        );
    }
}
