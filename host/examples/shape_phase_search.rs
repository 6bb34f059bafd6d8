//! How the phase seeds of the built-in shapes P1-P3 were chosen: every seed in 1..=64 gives an
//! outline fitted to the same Figure 3 axes and sphericity; this prints the clustering's sphere count,
//! d_min/d_max and centroid offset of each on the built-in grid, and the pick: centroid offset under
//! 4.5 % (margin to the paper's 5 %), then the smallest |dN|/N + |dq|/q against the paper's count N and
//! d_min/d_max q. `--um-per-px X` runs the same on another grid.

use rebound_host::particle::builtin::{UM_PER_PX, silhouette_at, targets};
use rebound_host::particle::pipeline::{ShapeParams, from_silhouette};

fn main() -> Result<(), rebound_host::particle::ParticleError> {
    let args: Vec<String> = std::env::args().collect();
    let um = match args.iter().position(|a| a == "--um-per-px") {
        Some(i) => args
            .get(i + 1)
            .and_then(|v| v.parse().ok())
            .ok_or_else(|| {
                rebound_host::particle::ParticleError::Invalid("--um-per-px X".into())
            })?,
        None => UM_PER_PX,
    };
    for t in targets() {
        println!(
            "{} ({} um/px): seed paper {} spheres, d_min/d_max {}; built in: phases {}",
            t.name, um, t.n_spheres, t.dmin_over_dmax, t.phase_seed
        );
        let mut best: Option<(f64, u64)> = None;
        for phases in 1..=64u64 {
            let mask = silhouette_at(t, phases, um)?;
            let r = from_silhouette(&mask, um, &ShapeParams::default(), &t.name)?.report;
            let score = (r.n_spheres as f64 - t.n_spheres as f64).abs() / t.n_spheres as f64
                + (r.dmin_over_dmax - t.dmin_over_dmax).abs() / t.dmin_over_dmax;
            if r.centroid_offset_rel < 0.045 && best.is_none_or(|(b, _)| score < b) {
                best = Some((score, phases));
            }
            println!(
                "  phases {phases:2}: major {:.1} minor {:.1} sphericity {:.3} | spheres {:2} d_min/d_max {:.3} offset {:.3} score {score:.3}",
                r.major_um,
                r.minor_um,
                r.sphericity,
                r.n_spheres,
                r.dmin_over_dmax,
                r.centroid_offset_rel
            );
        }
        if let Some((score, phases)) = best {
            println!("  pick: phases {phases} (score {score:.3})");
        }
    }
    Ok(())
}
