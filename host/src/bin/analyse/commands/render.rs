//! `analyse render`: simulated camera frames of a scenario with their ground truth.

use std::path::PathBuf;

use anyhow::bail;
use rebound_host::camera::Scenario;
use rebound_host::camera::qualification::SceneFocus;
use rebound_host::camera::recording::write_render;
use rebound_host::camera::thin_lens::Optics;

use rebound_host::report::provenance::Provenance;

use crate::args::out::OutDir;

#[derive(Debug, clap::Args)]
#[command(
    override_usage = "analyse render --out <DIR> [OPTIONS]\n       analyse render --print-default"
)]
pub struct Args {
    /// Scenario TOML (every field optional) [default: the paper's set-up]
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Output folder: frame_NNNNNN.pgm, gt_frames.csv, gt_particles.csv, scenario.toml (with
    /// the run's provenance).
    #[arg(long, required_unless_present = "print_default")]
    out: Option<PathBuf>,
    /// Frames to render, a count [default: the scenario's, 1000]
    #[arg(long)]
    frames: Option<u32>,
    /// Seed of the particles' release and the sensor noise [default: the scenario's, 1]
    #[arg(long)]
    seed: Option<u64>,
    /// Print the default scenario as TOML (with the optics derived from it as comments) and exit
    /// (takes no other option).
    #[arg(long, exclusive = true)]
    print_default: bool,
}

pub fn run(a: Args, mut provenance: Provenance) -> anyhow::Result<()> {
    if a.print_default {
        let sc = Scenario::jiang2019();
        print!("{}{}", Optics::of(&sc.camera)?.describe(), sc.to_toml());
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
    let Some(out_dir) = a.out else {
        bail!("give --out DIR");
    };
    let inputs: Vec<PathBuf> = a.scenario.iter().cloned().collect();
    let mut out = OutDir::prepare(&out_dir, "render", &inputs)?;
    let start = std::time::Instant::now();
    provenance.seed = Some(sc.seed);
    sc.provenance = Some(provenance);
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
        out_dir.display()
    );
    for (name, vt) in pop.shape_names.iter().zip(&pop.terminal_velocity) {
        println!("  terminal velocity of {name}: {vt:.3} m/s");
    }
    let optics = Optics::of(&sc.camera)?;
    let dof = optics.depth_of_field_mm;
    let focus = SceneFocus::of(pop, dof);
    println!(
        "  depth of field {dof:.2} mm ({}): of {} impacts in view, {} out of it at the touch, \
         {} leave it within the 25-frame windows, {} stay in it",
        if optics.overridden {
            "camera.depth_of_field_mm"
        } else {
            "thin lens"
        },
        focus.impacts,
        focus.blurred_at_touch,
        focus.leave_in_windows,
        focus.in_focus
    );
    if let Some(w) = focus.warning(dof) {
        eprintln!("{w}");
    }
    Ok(())
}
