//! The null side of the diagnosis: the p-value of the gap, its noise floor (the gap two samples of
//! these sizes from one distribution show on average, which no model can close), and bootstrap
//! totals for intervals.

use rand::seq::SliceRandom;

use super::Options;
use super::frame::{Frame, gap_of, rng};
use super::gap::{Cols, Target, joint, per_observable, total};
use super::measured::Stats;
use crate::collisions::CollisionRow;
use crate::stats::quantile_sorted;

/// The null distribution of the measured gap.
pub(super) struct Null {
    /// p-value of the observed statistic.
    pub p: f64,
    /// Mean total gap of the null at the full measured size.
    pub floor: f64,
    /// Mean gap per observable of the held-out comparison's null (held-out size against the
    /// baseline batch).
    pub holdout_floor: Vec<f64>,
}

/// Mean of each column of `rows` (finite values only).
fn column_means(rows: &[Vec<f64>], k: usize) -> Vec<f64> {
    (0..k)
        .map(|j| {
            let v: Vec<f64> = rows.iter().map(|r| r[j]).filter(|x| x.is_finite()).collect();
            v.iter().sum::<f64>() / v.len().max(1) as f64
        })
        .collect()
}

/// The held-out noise floor of a batch of `n` simulated impacts, from the baseline batch's
/// (`n_base` impacts): W1 noise scales as sqrt(1/n_holdout + 1/n).
pub(super) fn floor_for(base_floor: f64, n_hold: usize, n_base: usize, n: usize) -> f64 {
    let v = |m: usize| 1.0 / n_hold.max(1) as f64 + 1.0 / m.max(1) as f64;
    base_floor * (v(n) / v(n_base)).sqrt()
}

pub(super) fn interval(mut v: Vec<f64>, alpha2: f64) -> [f64; 2] {
    v.retain(|x| x.is_finite());
    v.sort_by(f64::total_cmp);
    [
        quantile_sorted(&v, alpha2).unwrap_or(f64::NAN),
        quantile_sorted(&v, 1.0 - alpha2).unwrap_or(f64::NAN),
    ]
}

/// The statistic of the test: the largest per-observable gap (a gap in one observable is not
/// diluted by the others; the permutation null accounts for taking the maximum), together with
/// the joint gap ([`joint`]) in impact mode.
pub(super) fn max_gap(per: &[f64]) -> f64 {
    per.iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(0.0, f64::max)
}

/// The null of `observed` (the largest of the per-observable gaps and the joint gap): its p-value
/// and noise floors. In impact mode the held-out floor comes from its own permutations (held-out
/// impacts and the baseline batch pooled); in summary mode the held-out part is the whole
/// measurement, so it is the null's own.
pub(super) fn significance(f: &Frame, base: &[CollisionRow], observed: f64, opt: &Options) -> Null {
    let mut r = rng(opt.seed, 2);
    let mut null = Vec::with_capacity(opt.perms);
    let mut null_max = Vec::with_capacity(opt.perms);
    let mut hold_per = Vec::with_capacity(opt.perms);
    match &f.all {
        Target::Impacts(_) => {
            let mut pool: Vec<CollisionRow> = f.all_rows.iter().chain(base).cloned().collect();
            for _ in 0..opt.perms {
                pool.shuffle(&mut r);
                let (a, b) = pool.split_at(f.all_rows.len());
                let t = Target::Impacts(Cols::from_rows(a, &f.names));
                let (tot, per) = gap_of(&t, &f.scale, b, &f.names);
                null.push(tot);
                null_max.push(max_gap(&per).max(joint(a, b, &f.names, &f.scale)));
            }
            let mut pool: Vec<CollisionRow> = f.holdout_rows.iter().chain(base).cloned().collect();
            for _ in 0..opt.perms {
                pool.shuffle(&mut r);
                let (a, b) = pool.split_at(f.holdout_rows.len());
                let t = Target::Impacts(Cols::from_rows(a, &f.names));
                hold_per.push(gap_of(&t, &f.scale, b, &f.names).1);
            }
        }
        Target::Summary(_) => {
            let own = Cols::from_rows(base, &f.names);
            let stats: Vec<Stats> = (0..f.names.len())
                .map(|k| {
                    let (mean, sd, x50) = own.stats(k).unwrap_or((f64::NAN, f64::NAN, f64::NAN));
                    Stats {
                        mean,
                        cv: sd / mean.abs() * 100.0,
                        x50,
                    }
                })
                .collect();
            let t = Target::Summary(stats);
            for _ in 0..opt.perms {
                let pick: Vec<CollisionRow> = (0..f.n_meas)
                    .map(|_| base[rand::RngExt::random_range(&mut r, 0..base.len())].clone())
                    .collect();
                let (tot, per) = gap_of(&t, &f.scale, &pick, &f.names);
                null.push(tot);
                null_max.push(max_gap(&per));
                hold_per.push(per);
            }
        }
    }
    let hits = null_max.iter().filter(|&&x| x >= observed).count();
    Null {
        p: (1 + hits) as f64 / (1 + null.len()) as f64,
        floor: null.iter().sum::<f64>() / null.len().max(1) as f64,
        holdout_floor: column_means(&hold_per, f.names.len()),
    }
}

/// Bootstrap totals of each simulated sample against the held-out target, each shifted by its mean
/// excess over the point estimate: resampling adds noise of its own to W1, which would otherwise
/// push every interval of a shrink below the point estimate.
pub(super) fn bootstrap(f: &Frame, sims: &[&[CollisionRow]], opt: &Options) -> Vec<Vec<f64>> {
    let mut r = rng(opt.seed, 3);
    let mut out: Vec<Vec<f64>> = (0..sims.len())
        .map(|_| Vec::with_capacity(opt.boot))
        .collect();
    for _ in 0..opt.boot {
        match &f.holdout {
            Target::Impacts(_) => {
                let t = Target::Impacts(Cols::resampled(&f.holdout_rows, &f.names, &mut r));
                for (k, s) in sims.iter().enumerate() {
                    out[k].push(gap_of(&t, &f.scale, s, &f.names).0);
                }
            }
            Target::Summary(_) => {
                for (k, s) in sims.iter().enumerate() {
                    let c = Cols::resampled(s, &f.names, &mut r);
                    out[k].push(total(&per_observable(&f.holdout, &f.scale, &c)));
                }
            }
        }
    }
    for (k, s) in sims.iter().enumerate() {
        let point = gap_of(&f.holdout, &f.scale, s, &f.names).0;
        let finite: Vec<f64> = out[k].iter().copied().filter(|x| x.is_finite()).collect();
        let bias = finite.iter().sum::<f64>() / finite.len().max(1) as f64 - point;
        if bias.is_finite() {
            out[k].iter_mut().for_each(|x| *x -= bias);
        }
    }
    out
}

