//! A batch whose particles draw their shape from a set of clumps (`analyse simulate --shape-set
//! DIR`): real powders are not three shapes. Particle i takes shape k from its own seeded generator
//! (seed, i), on a stream apart from its start draw, so the result does not depend on shards or the
//! thread count.

use std::time::Instant;

use rand::{RngExt, SeedableRng};
use rayon::prelude::*;

use super::SimulationError;
use super::batch::Batch;
use super::output::{RunInfo, Summary, summarise, table};
use crate::collisions::CollisionTable;
use crate::dem::drop::{Impactor, draw_start, impact};
use crate::dem::shape::Shape;

/// The shape index of particle `index` among `count` shapes.
pub fn shape_index(seed: u64, index: u64, count: usize) -> usize {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(
        seed.rotate_left(17) ^ index.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ 0x5348_4150_4553_4554,
    );
    rng.random_range(0..count.max(1))
}

/// `base` describes everything but the shape (its `shape` is ignored); `shapes` the set.
pub fn run_set(
    base: &Batch,
    set_name: &str,
    shapes: &[Shape],
    done: &(dyn Fn() + Sync),
) -> Result<(CollisionTable, Summary), SimulationError> {
    if shapes.is_empty() {
        return Err(SimulationError::EmptySet);
    }
    let start = Instant::now();
    let imps: Vec<Impactor> = shapes
        .iter()
        .map(|s| Impactor::new(s.clone(), base.material))
        .collect::<Result<_, _>>()?;
    let range = base.shard.map_or(0..base.n, |s| s.range(base.n));
    let results: Vec<_> = range
        .into_par_iter()
        .map(|i| {
            let s = draw_start(base.seed, i, base.vn, base.vt);
            let o = impact(&imps[shape_index(base.seed, i, imps.len())], &s);
            done();
            (i, s, o)
        })
        .collect();
    let t = table(&results);
    let info = RunInfo {
        shape: format!("set:{set_name}"),
        shape_note: Some(format!(
            "{} clumps; particle i uses clump shape_index(seed, i) of the set sorted by file name",
            shapes.len()
        )),
        ..base.run_info()
    };
    let s = summarise(&t, &info, base.shard, start.elapsed().as_secs_f64());
    Ok((t, s))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shape_index_is_spread_and_deterministic() {
        let mut counts = [0usize; 3];
        for i in 0..3000 {
            counts[shape_index(7, i, 3)] += 1;
        }
        assert!(counts.iter().all(|&c| c > 900), "{counts:?}");
        assert_eq!(shape_index(7, 42, 5), shape_index(7, 42, 5));
    }
}
