//! The null side of the diagnosis: the p-value of the gap, its noise floor (the gap two samples of
//! these sizes from one distribution show on average, which no model can close), and bootstrap
//! totals for intervals.

use rand::seq::SliceRandom;

use super::Options;
use super::frame::{Frame, gap_of, rng};
use super::gap::{Cols, Target, joint, per_observable, total};
use super::measured::Stats;
use crate::collisions::CollisionRow;
use crate::report::stats::quantile_sorted;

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
            let v: Vec<f64> = rows
                .iter()
                .map(|r| r[j])
                .filter(|x| x.is_finite())
                .collect();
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

/// `batch`'s own statistics (mean, cv, x50 per observable) as a summary target: the null of
/// summary mode compares parametric resamples of a batch with the batch itself.
fn summary_of(batch: &[CollisionRow], names: &[&str]) -> Target {
    let own = Cols::from_rows(batch, names);
    Target::Summary(
        (0..names.len())
            .map(|k| {
                let (mean, sd, x50) = own.stats(k).unwrap_or((f64::NAN, f64::NAN, f64::NAN));
                Stats {
                    mean,
                    cv: sd / mean.abs() * 100.0,
                    x50,
                }
            })
            .collect(),
    )
}

/// `n` impacts drawn from `batch` with replacement.
fn resample(batch: &[CollisionRow], n: usize, r: &mut rand_pcg::Pcg64) -> Vec<CollisionRow> {
    (0..n)
        .map(|_| batch[rand::RngExt::random_range(r, 0..batch.len())].clone())
        .collect()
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
            let t = summary_of(base, &f.names);
            for _ in 0..opt.perms {
                let pick = resample(base, f.n_meas, &mut r);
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

/// The p-value of the held-out gap of `batch` (a calibrated model) by the gap test's max statistic:
/// permutations of the held-out impacts and the batch pooled (impacts), or parametric resamples of
/// the batch (summary, where the held-out part is the whole measurement).
pub(super) fn holdout_p(f: &Frame, batch: &[CollisionRow], opt: &Options) -> f64 {
    let (_, per) = gap_of(&f.holdout, &f.scale, batch, &f.names);
    let mut r = rng(opt.seed, 8);
    let mut hits = 0usize;
    match &f.holdout {
        Target::Impacts(_) => {
            let observed = max_gap(&per).max(joint(&f.holdout_rows, batch, &f.names, &f.scale));
            let mut pool: Vec<CollisionRow> = f.holdout_rows.iter().chain(batch).cloned().collect();
            for _ in 0..opt.perms {
                pool.shuffle(&mut r);
                let (a, b) = pool.split_at(f.holdout_rows.len());
                let t = Target::Impacts(Cols::from_rows(a, &f.names));
                let (_, p) = gap_of(&t, &f.scale, b, &f.names);
                hits += usize::from(max_gap(&p).max(joint(a, b, &f.names, &f.scale)) >= observed);
            }
        }
        Target::Summary(_) => {
            let observed = max_gap(&per);
            let t = summary_of(batch, &f.names);
            for _ in 0..opt.perms {
                let pick = resample(batch, f.n_meas, &mut r);
                hits += usize::from(max_gap(&gap_of(&t, &f.scale, &pick, &f.names).1) >= observed);
            }
        }
    }
    (1 + hits) as f64 / (1 + opt.perms) as f64
}

/// Bootstrap resamples of the held-out comparison, per batch: totals `total[k][b]` and
/// per-observable gaps `per[k][b][j]`.
pub(super) struct Boot {
    pub total: Vec<Vec<f64>>,
    pub per: Vec<Vec<Vec<f64>>>,
}

/// Bootstrap gaps of each simulated sample against the held-out target, each observable's shifted
/// by its mean excess over the point estimate: resampling adds noise of its own to W1, which would
/// otherwise push every interval of a shrink below the point estimate.
pub(super) fn bootstrap(f: &Frame, sims: &[&[CollisionRow]], opt: &Options) -> Boot {
    let mut r = rng(opt.seed, 3);
    let mut per: Vec<Vec<Vec<f64>>> = (0..sims.len())
        .map(|_| Vec::with_capacity(opt.boot))
        .collect();
    for _ in 0..opt.boot {
        match &f.holdout {
            Target::Impacts(_) => {
                let t = Target::Impacts(Cols::resampled(&f.holdout_rows, &f.names, &mut r));
                for (k, s) in sims.iter().enumerate() {
                    per[k].push(gap_of(&t, &f.scale, s, &f.names).1);
                }
            }
            Target::Summary(_) => {
                for (k, s) in sims.iter().enumerate() {
                    let c = Cols::resampled(s, &f.names, &mut r);
                    per[k].push(per_observable(&f.holdout, &f.scale, &c));
                }
            }
        }
    }
    for (k, s) in sims.iter().enumerate() {
        let point = gap_of(&f.holdout, &f.scale, s, &f.names).1;
        let mean = column_means(&per[k], f.names.len());
        for (j, p) in point.iter().enumerate() {
            let bias = mean[j] - p;
            if bias.is_finite() {
                per[k].iter_mut().for_each(|v| v[j] -= bias);
            }
        }
    }
    let total = per
        .iter()
        .map(|batch| batch.iter().map(|v| total(v)).collect())
        .collect();
    Boot { total, per }
}

#[cfg(test)]
mod tests {
    use rand_distr::{Distribution, StandardNormal};
    use rand_pcg::Pcg64;

    use super::super::frame::frame;
    use super::super::measured::Measured;
    use super::*;

    fn rows(n: usize, shift: f64, rng: &mut Pcg64) -> Vec<CollisionRow> {
        (0..n)
            .map(|i| {
                let mut z = || -> f64 { StandardNormal.sample(rng) };
                let mut r = CollisionRow::undefined(i as u64);
                r.qualified = true;
                r.e = 0.5 + shift + 0.1 * z();
                r.en = 0.4 + 0.1 * z();
                r.omega2 = 50.0 + 20.0 * z();
                r.dtheta = 20.0 + 8.0 * z();
                r.theta1 = 5.0 + 3.0 * z();
                r.theta2 = 25.0 + 8.0 * z();
                r
            })
            .collect()
    }

    #[test]
    fn the_held_out_floor_is_the_gap_of_fresh_samples_of_one_distribution() {
        let mut rng = Pcg64::new(3, 9);
        // For one held-out part the gap of a perfect model scatters about the floor by the luck of
        // that part, so compare over several measurements.
        let (mut floors, mut fresh) = (Vec::new(), Vec::new());
        for seed in 0..8 {
            let opt = Options {
                perms: 49,
                seed,
                ..Options::default()
            };
            let f = frame(&Measured::Impacts(rows(1000, 0.0, &mut rng)), &opt).unwrap();
            let null = significance(&f, &rows(1000, 0.0, &mut rng), 0.0, &opt);
            assert_eq!(null.holdout_floor.len(), 6);
            // Fewer impacts held out than measured: a higher floor.
            assert!(total(&null.holdout_floor) > null.floor);
            floors.push(total(&null.holdout_floor));
            for _ in 0..8 {
                let batch = rows(1000, 0.0, &mut rng);
                fresh.push(gap_of(&f.holdout, &f.scale, &batch, &f.names).0);
            }
            if seed == 0 {
                // A true gap lies above the floor.
                let shifted = gap_of(&f.holdout, &f.scale, &rows(1000, 0.05, &mut rng), &f.names).0;
                assert!(shifted > floors[0] * 1.3, "{shifted} {}", floors[0]);
                assert!(null.p > 0.01);
            }
        }
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let (floor, gap) = (mean(&floors), mean(&fresh));
        assert!((floor / gap - 1.0).abs() < 0.1, "floor {floor} fresh {gap}");
    }

    #[test]
    fn resamples_are_centred_on_the_point_estimate() {
        let mut rng = Pcg64::new(4, 9);
        let opt = Options {
            boot: 60,
            ..Options::default()
        };
        let f = frame(&Measured::Impacts(rows(600, 0.0, &mut rng)), &opt).unwrap();
        let sim = rows(600, 0.03, &mut rng);
        let b = bootstrap(&f, &[sim.as_slice()], &opt).total;
        let point = gap_of(&f.holdout, &f.scale, &sim, &f.names).0;
        let mean = b[0].iter().sum::<f64>() / b[0].len() as f64;
        assert!((mean - point).abs() < 1e-9, "{mean} {point}");
        assert!(b[0].iter().any(|&x| x != point), "resamples vary");
        let [lo, hi] = interval(b[0].clone(), 0.05);
        assert!(lo < point && point < hi, "{lo} {point} {hi}");
    }

    #[test]
    fn floors_scale_with_the_batch_size() {
        assert!((floor_for(0.1, 300, 1000, 1000) - 0.1).abs() < 1e-15);
        let v = |m: f64| 1.0 / 300.0 + 1.0 / m;
        assert!(
            (floor_for(0.1, 300, 1000, 4000) - 0.1 * (v(4000.0) / v(1000.0)).sqrt()).abs() < 1e-15
        );
    }
}
