//! Distances between a measured and a simulated distribution of one observable: Wasserstein-1
//! (the area between the two empirical CDFs), Kolmogorov-Smirnov (their largest gap), permutation
//! p-values, and the shift function (decile differences with bootstrap intervals, Doksum 1974;
//! Rousselet et al. 2017).

use rand::RngExt;
use rand::seq::SliceRandom;
use rand_pcg::Pcg64;
use serde::Serialize;

use crate::report::stats::quantile_sorted;

/// W1 and KS of two sorted, finite, non-empty samples (one merge walk over both).
pub fn w1_ks(a: &[f64], b: &[f64]) -> (f64, f64) {
    if a.is_empty() || b.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let (mut i, mut j) = (0usize, 0usize);
    let mut x_prev = a[0].min(b[0]);
    let (mut w1, mut ks) = (0.0f64, 0.0f64);
    while i < a.len() || j < b.len() {
        let x = match (a.get(i), b.get(j)) {
            (Some(&p), Some(&q)) => p.min(q),
            (Some(&p), None) => p,
            (None, Some(&q)) => q,
            (None, None) => break,
        };
        let gap = (i as f64 / na - j as f64 / nb).abs();
        w1 += gap * (x - x_prev);
        while i < a.len() && a[i] <= x {
            i += 1;
        }
        while j < b.len() && b[j] <= x {
            j += 1;
        }
        ks = ks.max((i as f64 / na - j as f64 / nb).abs());
        x_prev = x;
    }
    (w1, ks)
}

/// Energy distance (Szekely and Rizzo 2013) of two samples of points in R^d (V-statistic):
/// 2 E|X - Y| - E|X - X'| - E|Y - Y'|. It is zero only for equal distributions and sees the joint
/// distribution, not only the marginals; its square root is a metric, so the triangle inequality
/// bound of the identifiability check holds for it as for W1. O((n + m)^2 d).
pub fn energy_distance(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    if a.is_empty() || b.is_empty() {
        return f64::NAN;
    }
    let dist = |p: &[f64], q: &[f64]| -> f64 {
        p.iter()
            .zip(q)
            .map(|(x, y)| (x - y) * (x - y))
            .sum::<f64>()
            .sqrt()
    };
    // Mean distance within one sample (each unordered pair twice, the zero diagonal included).
    let within = |s: &[Vec<f64>]| -> f64 {
        let mut sum = 0.0;
        for i in 0..s.len() {
            for j in i + 1..s.len() {
                sum += dist(&s[i], &s[j]);
            }
        }
        2.0 * sum / (s.len() as f64 * s.len() as f64)
    };
    let mut cross = 0.0;
    for p in a {
        for q in b {
            cross += dist(p, q);
        }
    }
    let cross = cross / (a.len() as f64 * b.len() as f64);
    (2.0 * cross - within(a) - within(b)).max(0.0)
}

fn sorted(v: impl IntoIterator<Item = f64>) -> Vec<f64> {
    crate::report::stats::sorted_finite(v)
}

/// Permutation p-value of W1 and KS for samples `a`, `b` (any order): the share of `perms`
/// random relabellings of the pooled values whose statistic reaches the observed one, counting
/// the observed labelling ((1 + hits) / (1 + perms)).
pub fn permutation_p(a: &[f64], b: &[f64], perms: usize, rng: &mut Pcg64) -> (f64, f64) {
    let (sa, sb) = (sorted(a.iter().copied()), sorted(b.iter().copied()));
    let (w0, k0) = w1_ks(&sa, &sb);
    let mut pool: Vec<f64> = sa.iter().chain(&sb).copied().collect();
    let (mut hw, mut hk) = (0usize, 0usize);
    for _ in 0..perms {
        pool.shuffle(rng);
        let (pa, pb) = pool.split_at(sa.len());
        let (w, k) = w1_ks(&sorted(pa.iter().copied()), &sorted(pb.iter().copied()));
        hw += usize::from(w >= w0 - 1e-12);
        hk += usize::from(k >= k0 - 1e-12);
    }
    let p = |h: usize| (1 + h) as f64 / (1 + perms) as f64;
    (p(hw), p(hk))
}

/// One decile of the shift function: simulated minus measured, with a bootstrap interval.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Decile {
    pub q: f64,
    pub diff: f64,
    pub lo: f64,
    pub hi: f64,
}

/// Resample with replacement.
pub fn resample(v: &[f64], rng: &mut Pcg64) -> Vec<f64> {
    (0..v.len())
        .map(|_| v[rng.random_range(0..v.len())])
        .collect()
}

/// The shift function: deciles 0.1 .. 0.9 of `sim` minus those of `measured`, each with a 90 %
/// percentile-bootstrap interval (`boot` resamples of both samples).
pub fn shift_function(measured: &[f64], sim: &[f64], boot: usize, rng: &mut Pcg64) -> Vec<Decile> {
    let (m, s) = (
        sorted(measured.iter().copied()),
        sorted(sim.iter().copied()),
    );
    if m.is_empty() || s.is_empty() {
        return Vec::new();
    }
    let deciles = |a: &[f64], b: &[f64]| -> Vec<f64> {
        (1..10)
            .map(|k| {
                let q = k as f64 / 10.0;
                quantile_sorted(b, q).unwrap_or(f64::NAN)
                    - quantile_sorted(a, q).unwrap_or(f64::NAN)
            })
            .collect()
    };
    let point = deciles(&m, &s);
    let mut draws: Vec<Vec<f64>> = (0..9).map(|_| Vec::with_capacity(boot)).collect();
    for _ in 0..boot {
        let (bm, bs) = (sorted(resample(&m, rng)), sorted(resample(&s, rng)));
        for (k, d) in deciles(&bm, &bs).into_iter().enumerate() {
            draws[k].push(d);
        }
    }
    point
        .iter()
        .zip(draws)
        .enumerate()
        .map(|(k, (&diff, d))| {
            let d = sorted(d);
            Decile {
                q: (k + 1) as f64 / 10.0,
                diff,
                lo: quantile_sorted(&d, 0.05).unwrap_or(f64::NAN),
                hi: quantile_sorted(&d, 0.95).unwrap_or(f64::NAN),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        // Equal sizes: W1 is the mean absolute difference of the order statistics, and KS the
        // largest CDF gap evaluated at every data point.
        #[test]
        fn w1_and_ks_match_reference(mut a in prop::collection::vec(-10.0f64..10.0, 1..40),
                                     seed in 0u64..1000) {
            let mut rng = Pcg64::new(u128::from(seed), 7);
            let mut b: Vec<f64> = a.iter().map(|_| rng.random_range(-12.0..12.0)).collect();
            a.sort_by(f64::total_cmp);
            b.sort_by(f64::total_cmp);
            let (w, k) = w1_ks(&a, &b);
            let w_ref = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).sum::<f64>() / a.len() as f64;
            prop_assert!((w - w_ref).abs() < 1e-9 * (1.0 + w_ref));
            let cdf = |v: &[f64], x: f64| v.iter().filter(|&&y| y <= x).count() as f64 / v.len() as f64;
            let k_ref = a.iter().chain(&b).map(|&x| (cdf(&a, x) - cdf(&b, x)).abs()).fold(0.0, f64::max);
            prop_assert!((k - k_ref).abs() < 1e-12);
        }
    }

    #[test]
    fn permutation_and_shift_detect_a_shift_only_when_there_is_one() {
        let mut rng = Pcg64::new(1, 2);
        let a: Vec<f64> = (0..300).map(|_| rng.random::<f64>()).collect();
        let same: Vec<f64> = (0..300).map(|_| rng.random::<f64>()).collect();
        let moved: Vec<f64> = same.iter().map(|x| x + 0.15).collect();
        let (pw, pk) = permutation_p(&a, &moved, 199, &mut rng);
        assert!(pw < 0.02 && pk < 0.02, "{pw} {pk}");
        let (pw, _) = permutation_p(&a, &same, 199, &mut rng);
        assert!(pw > 0.01);
        let far: Vec<f64> = same.iter().map(|x| x + 0.3).collect();
        let sf = shift_function(&a, &far, 200, &mut rng);
        assert_eq!(sf.len(), 9);
        assert!(
            sf.iter()
                .all(|d| d.lo > 0.0 && d.lo <= d.diff && d.diff <= d.hi)
        );
        // The deciles share one sample each, so their errors move together: check the mean shift.
        let mean = sf.iter().map(|d| d.diff).sum::<f64>() / 9.0;
        assert!((mean - 0.3).abs() < 0.06, "{mean}");
    }

    /// In one dimension the energy distance is 2 * integral (F - G)^2 dx (Szekely and Rizzo):
    /// an independent reference through the empirical CDFs.
    fn energy_1d_by_cdfs(a: &[f64], b: &[f64]) -> f64 {
        let (sa, sb) = (sorted(a.iter().copied()), sorted(b.iter().copied()));
        let mut xs: Vec<f64> = sa.iter().chain(&sb).copied().collect();
        xs.sort_by(f64::total_cmp);
        let cdf = |s: &[f64], x: f64| s.partition_point(|&v| v <= x) as f64 / s.len() as f64;
        xs.windows(2)
            .map(|w| 2.0 * (cdf(&sa, w[0]) - cdf(&sb, w[0])).powi(2) * (w[1] - w[0]))
            .sum()
    }

    proptest! {
        #[test]
        fn energy_distance_matches_the_cdf_formula_in_1d(
            a in prop::collection::vec(-10.0f64..10.0, 1..30),
            b in prop::collection::vec(-10.0f64..10.0, 1..30)) {
            let pa: Vec<Vec<f64>> = a.iter().map(|&x| vec![x]).collect();
            let pb: Vec<Vec<f64>> = b.iter().map(|&x| vec![x]).collect();
            let e = energy_distance(&pa, &pb);
            let r = energy_1d_by_cdfs(&a, &b);
            prop_assert!((e - r).abs() < 1e-9 * (1.0 + r), "{} {}", e, r);
        }
    }

    #[test]
    fn energy_distance_is_zero_for_identical_samples_and_grows_with_a_shift() {
        let mut rng = Pcg64::new(9, 9);
        let pts: Vec<Vec<f64>> = (0..200)
            .map(|_| (0..3).map(|_| rng.random_range(-1.0..1.0)).collect())
            .collect();
        assert!(energy_distance(&pts, &pts).abs() < 1e-12);
        let shifted = |d: f64| -> Vec<Vec<f64>> {
            pts.iter()
                .map(|p| p.iter().map(|x| x + d).collect())
                .collect()
        };
        let (e1, e2) = (
            energy_distance(&pts, &shifted(0.3)),
            energy_distance(&pts, &shifted(0.6)),
        );
        assert!(e1 > 0.01 && e2 > e1, "{e1} {e2}");
        // Same marginals, different joint: (x, x) against (x, -x) differ only in correlation.
        let diag: Vec<Vec<f64>> = pts.iter().map(|p| vec![p[0], p[0]]).collect();
        let anti: Vec<Vec<f64>> = pts.iter().map(|p| vec![p[0], -p[0]]).collect();
        assert!(energy_distance(&diag, &anti) > 0.1);
        assert!(energy_distance(&[], &pts).is_nan());
    }
}
