//! `analyse simulate`: a DEM batch of the paper's drop experiment.

use std::path::PathBuf;

use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressStyle};
use rebound_host::dem::drop::{Spread, VN_DEFAULT, VT_DEFAULT};
use rebound_host::dem::material::{ContactMaterial, NormalForce};
use rebound_host::dem::shape::{ClumpMass, Model};
use rebound_host::particle::resolve::{clumps_of, resolve_shape};
use rebound_host::particle::set::load_dir;
use rebound_host::simulation::batch::Batch;
use rebound_host::simulation::output::{Shard, write};
use rebound_host::simulation::shape_set::run_set;

use super::simulate_effects::run_with_effects;
use crate::args::model::ObserveArg;
use rebound_host::effects::{Effect, parse_effect};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Shape representation: multi-sphere or superquadric.
    #[arg(long, value_enum)]
    model: ModelArg,
    /// P1, P2, P3 (Figure 3) or a clump CSV file `x,y,z,r` in metres (multi-sphere).
    #[arg(
        long,
        required_unless_present = "shape_set",
        conflicts_with = "shape_set"
    )]
    shape: Option<String>,
    /// A folder of clump CSV files (`x,y,z,r`, metres): each particle draws its shape from the set
    /// (multi-sphere only).
    #[arg(long)]
    shape_set: Option<PathBuf>,
    /// Particles in the batch.
    #[arg(long, default_value_t = 1000)]
    n: u64,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output directory (collisions.csv, summary.json).
    #[arg(long)]
    out: PathBuf,
    /// Normal impact velocity MEAN,SD in m/s [default: Table 4, 0.635,0.0211]
    #[arg(long, value_parser = parse_spread)]
    vn: Option<Spread>,
    /// Tangential impact velocity (along x, signed) MEAN,SD in m/s [default: Table 4, 0.078,0.0975]
    #[arg(long, value_parser = parse_spread)]
    vt: Option<Spread>,
    /// Normal force where the dashpot pulls: tensile (LIGGGHTS default, sphere e = input e),
    /// clamped (Eq. A.3 as printed), clamped-corrected (clamped, damping remapped to the input e).
    #[arg(long, value_enum, default_value_t = NormalForceArg::Tensile)]
    normal_force: NormalForceArg,
    /// Input coefficient of restitution of the contact law [default: Table 1, 0.536]
    #[arg(long)]
    cor: Option<f64>,
    /// Particle-wall friction coefficient [default: Table 1, 0.5]
    #[arg(long)]
    friction: Option<f64>,
    /// Clump mass properties: `spheres` (Eq. 20-22, overlaps counted twice, as the paper writes
    /// them) or `voxel` (the union of the spheres, integrated on a 200-voxel grid).
    #[arg(long, value_enum, default_value_t = ClumpMassArg::Spheres)]
    clump_mass: ClumpMassArg,
    /// Run only the K-th of N slices of the batch (1-based), for job arrays; join with `merge`.
    #[arg(long, value_parser = parse_shard)]
    shard: Option<Shard>,
    /// Switch on an unmodelled effect, NAME=VALUE (repeatable; `analyse diagnose --list-effects`).
    #[arg(long = "effect", value_parser = parse_effect)]
    effects: Vec<(Effect, f64)>,
    /// none: ideal camera-plane records; lens: the statistical stand-in of the camera
    /// (25-frame windows under gravity, jitter, qualification filters); camera: each impact seen
    /// through the simulated camera and the shared analyser (collisions.csv measured, the ideal
    /// table moved to collisions_ideal.csv).
    #[arg(long, value_enum, default_value_t = ObserveArg::None)]
    observe: ObserveArg,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum ModelArg {
    Ms,
    Sq,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum ClumpMassArg {
    Spheres,
    Voxel,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum NormalForceArg {
    Tensile,
    Clamped,
    ClampedCorrected,
}

pub(crate) fn parse_spread(s: &str) -> Result<Spread, String> {
    let (m, sd) = s
        .split_once(',')
        .ok_or_else(|| format!("expected MEAN,SD in m/s, got `{s}`"))?;
    let mean: f64 = m.trim().parse().map_err(|_| format!("bad mean `{m}`"))?;
    let sd: f64 = sd.trim().parse().map_err(|_| format!("bad SD `{sd}`"))?;
    if !(mean.is_finite() && sd >= 0.0 && sd.is_finite()) {
        return Err(format!("MEAN must be finite and SD >= 0, got `{s}`"));
    }
    Ok(Spread { mean, sd })
}

fn parse_shard(s: &str) -> Result<Shard, String> {
    let (k, n) = s
        .split_once('/')
        .ok_or_else(|| format!("expected K/N, got `{s}`"))?;
    let k: u64 = k.trim().parse().map_err(|_| format!("bad K in `{s}`"))?;
    let of: u64 = n.trim().parse().map_err(|_| format!("bad N in `{s}`"))?;
    if k == 0 || k > of {
        return Err(format!("need 1 <= K <= N, got `{s}`"));
    }
    Ok(Shard { k, of })
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let model = match a.model {
        ModelArg::Ms => Model::MultiSphere,
        ModelArg::Sq => Model::Superquadric,
    };
    let clump_mass = match a.clump_mass {
        ClumpMassArg::Spheres => ClumpMass::SumOfSpheres,
        ClumpMassArg::Voxel => ClumpMass::Voxel(200),
    };
    let (shape_name, shape, shape_note, set) = match (&a.shape, &a.shape_set) {
        (_, Some(dir)) => {
            if model != Model::MultiSphere {
                bail!("--shape-set holds clumps: use --model ms");
            }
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
    let defaults = ContactMaterial::default();
    let material = ContactMaterial {
        normal_force: match a.normal_force {
            NormalForceArg::Tensile => NormalForce::Tensile,
            NormalForceArg::Clamped => NormalForce::Clamped,
            NormalForceArg::ClampedCorrected => NormalForce::ClampedCorrected,
        },
        cor: a.cor.unwrap_or(defaults.cor),
        friction: a.friction.unwrap_or(defaults.friction),
        ..defaults
    };
    material.validate()?;
    if a.n == 0 {
        bail!("--n must be at least 1");
    }
    let batch = Batch {
        model,
        shape_name: shape_name.clone(),
        shape,
        shape_note,
        clump_mass,
        material,
        seed: a.seed,
        n: a.n,
        vn: a.vn.unwrap_or(VN_DEFAULT),
        vt: a.vt.unwrap_or(VT_DEFAULT),
        shard: a.shard,
    };
    if let Some(note) = &batch.shape_note {
        eprintln!("note: {note}");
    }
    let count = a.shard.map_or(a.n, |s| {
        let r = s.range(a.n);
        r.end - r.start
    });
    if !a.effects.is_empty() && a.observe == ObserveArg::Camera {
        if set.is_some() {
            bail!("--observe camera takes one shape, not a set");
        }
        return super::simulate_effects::run_camera_with_effects(&batch, &a.effects, &a.out);
    }
    if !a.effects.is_empty() || a.observe == ObserveArg::Lens {
        return run_with_effects(&batch, &a.effects, a.observe == ObserveArg::Lens, &a.out);
    }
    let bar = ProgressBar::new(count);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} impacts  {elapsed} (eta {eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let (table, summary) = match &set {
        Some(shapes) => {
            run_set(&batch, &shape_name, shapes, &|| bar.inc(1)).map_err(anyhow::Error::msg)?
        }
        None => batch.run(&|| bar.inc(1))?,
    };
    bar.finish_and_clear();
    write(&a.out, &table, &summary).with_context(|| format!("writing {}", a.out.display()))?;
    if a.observe == ObserveArg::Camera {
        if set.is_some() {
            bail!("--observe camera takes one shape, not a set");
        }
        observe_camera(&batch, &a.out)?;
    }
    println!(
        "{} impacts ({} finished) of {} {} in {:.2} s -> {}",
        summary.impacts,
        summary.finished,
        batch.model.name(),
        shape_name,
        summary.wall_time_s,
        a.out.display()
    );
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

/// `--observe camera`: the lens over the batch.
fn observe_camera(batch: &Batch, out: &std::path::Path) -> anyhow::Result<()> {
    use rebound_host::camera::lens::{Lens, LensConfig};
    use rebound_host::camera::lens_batch::{observe_batch, table};
    use rebound_host::dem::drop::Impactor;
    let start = std::time::Instant::now();
    let imp = Impactor::new(batch.shape.clone(), batch.material).map_err(anyhow::Error::msg)?;
    let lens = Lens::new(LensConfig {
        seed: batch.seed,
        ..LensConfig::default()
    });
    let range = batch.shard.map_or(0..batch.n, |s| s.range(batch.n));
    let results = observe_batch(&lens, &imp, batch.seed, range, batch.vn, batch.vt, &|| {});
    let t = table(&results);
    let ideal = out.join("collisions_ideal.csv");
    std::fs::rename(out.join("collisions.csv"), &ideal)
        .with_context(|| format!("moving to {}", ideal.display()))?;
    t.write(&out.join("collisions.csv"))?;
    let q: Vec<_> = t.rows.iter().filter(|r| r.qualified).collect();
    let mean = |f: &dyn Fn(&rebound_host::collisions::CollisionRow) -> f64| {
        q.iter().map(|r| f(r)).sum::<f64>() / q.len().max(1) as f64
    };
    let ideal_e: f64 = results
        .iter()
        .filter(|r| r.measured.as_ref().is_some_and(|m| m.qualified))
        .map(|r| r.ideal.e)
        .sum::<f64>()
        / q.len().max(1) as f64;
    println!(
        "camera: {} of {} impacts measured and qualified in {:.2} s; qualified mean e {:.4} \
         (ideal {:.4}), en {:.4} -> collisions.csv (measured), collisions_ideal.csv",
        q.len(),
        results.len(),
        start.elapsed().as_secs_f64(),
        mean(&|r| r.e),
        ideal_e,
        mean(&|r| r.en),
    );
    Ok(())
}
