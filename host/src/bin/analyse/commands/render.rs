//! `analyse render`: simulated camera frames of a scenario with their ground truth.

use std::path::PathBuf;

use anyhow::bail;
use rebound_host::camera::Scenario;
use rebound_host::camera::recording::write_render;

use crate::args::out::OutDir;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario TOML (every field optional) [default: the paper's set-up]
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Output directory: frame_NNNNNN.pgm, gt_frames.csv, gt_particles.csv, scenario.toml.
    #[arg(long)]
    out: PathBuf,
    /// Frames to render [default: the scenario's, 1000]
    #[arg(long)]
    frames: Option<u32>,
    /// Seed [default: the scenario's]
    #[arg(long)]
    seed: Option<u64>,
    /// Print the default scenario as TOML and exit.
    #[arg(long)]
    print_default: bool,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    if a.print_default {
        print!("{}", Scenario::jiang2019().to_toml());
        return Ok(());
    }
    let mut sc = match &a.scenario {
        Some(p) => Scenario::read(p)?,
        None => Scenario::jiang2019(),
    };
    if let Some(n) = a.frames {
        if n == 0 {
            bail!("--frames must be at least 1");
        }
        sc.frames = n;
        // The limits on frames and released particles, as for a scenario file's `frames`.
        sc.validate()?;
    }
    if let Some(s) = a.seed {
        sc.seed = s;
    }
    let inputs: Vec<PathBuf> = a.scenario.iter().cloned().collect();
    let mut out = OutDir::prepare(&a.out, "render", &inputs)?;
    let start = std::time::Instant::now();
    let r = write_render(&sc, out.path()?)?;
    out.commit()?;
    let pop = &r.population;
    println!(
        "{} frames of {}x{} with {} particles ({} truth points, {} impacts) in {:.2} s -> {}",
        sc.frames,
        sc.camera.width,
        sc.camera.height,
        pop.particles.len(),
        r.truth_points,
        r.truth_impacts,
        start.elapsed().as_secs_f64(),
        a.out.display()
    );
    for (name, vt) in pop.shape_names.iter().zip(&pop.terminal_velocity) {
        println!("  terminal velocity of {name}: {vt:.3} m/s");
    }
    Ok(())
}
