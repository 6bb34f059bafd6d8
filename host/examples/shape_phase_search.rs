//! How the phase seeds of the built-in shapes P1-P3 were chosen: every seed in 1..=12 gives an
//! outline fitted to the same Figure 3 axes and sphericity; this prints the clustering's sphere count,
//! d_min/d_max and centroid offset of each, beside the seed paper's values.

use rebound_host::shape::builtin::{TARGETS, silhouette_with_phases};
use rebound_host::shape::pipeline::{ShapeParams, from_silhouette};

fn main() -> Result<(), rebound_host::shape::ShapeError> {
    for t in TARGETS {
        println!(
            "{}: seed paper {} spheres, d_min/d_max {}",
            t.name, t.n_spheres, t.dmin_over_dmax
        );
        for phases in 1..=12u64 {
            let mask = silhouette_with_phases(&t, phases)?;
            let r = from_silhouette(&mask, 1.0, &ShapeParams::default(), t.name)?.report;
            println!(
                "  phases {phases:2}: major {:.1} minor {:.1} sphericity {:.3} | spheres {:2} d_min/d_max {:.3} offset {:.3}",
                r.major_um,
                r.minor_um,
                r.sphericity,
                r.n_spheres,
                r.dmin_over_dmax,
                r.centroid_offset_rel
            );
        }
    }
    Ok(())
}
