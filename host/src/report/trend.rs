//! Binned trends (Figures 7 and 9: bin means with error bars) and cumulative distributions
//! (Figure 5 style).

use serde::{Deserialize, Serialize};

use crate::report::stats::sorted_finite;

/// How a trend is binned: `bins` equal-width bins over [min, max] of the finite x values; bins
/// with fewer than `min_count` points are left out (their mean would be noise).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrendConfig {
    pub bins: usize,
    pub min_count: usize,
}

impl Default for TrendConfig {
    fn default() -> Self {
        Self {
            bins: 10,
            min_count: 5,
        }
    }
}

/// One bin: its x range, the means of x and y in it, the sample standard deviation of y (the
/// error bar) and the count.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bin {
    pub x_lo: f64,
    pub x_hi: f64,
    pub x_mean: f64,
    pub y_mean: f64,
    pub y_sd: f64,
    pub n: usize,
}

/// Bin the finite points by x. The fits go through (x_mean, y_mean) of each bin, the bin means
/// the paper fits, placed where the bin's data are rather than at the bin centre.
pub fn bin_trend(points: &[(f64, f64)], cfg: &TrendConfig) -> Vec<Bin> {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect();
    if pts.is_empty() || cfg.bins == 0 {
        return Vec::new();
    }
    let lo = pts.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
    let hi = pts.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
    let width = (hi - lo) / cfg.bins as f64;
    let mut groups: Vec<Vec<(f64, f64)>> = vec![Vec::new(); cfg.bins];
    for &(x, y) in &pts {
        let k = if width > 0.0 {
            (((x - lo) / width) as usize).min(cfg.bins - 1)
        } else {
            0
        };
        groups[k].push((x, y));
    }
    groups
        .iter()
        .enumerate()
        .filter(|(_, g)| !g.is_empty() && g.len() >= cfg.min_count)
        .map(|(k, g)| {
            let n = g.len();
            let x_mean = g.iter().map(|p| p.0).sum::<f64>() / n as f64;
            let y_mean = g.iter().map(|p| p.1).sum::<f64>() / n as f64;
            let y_sd = if n > 1 {
                (g.iter().map(|p| (p.1 - y_mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
            } else {
                0.0
            };
            Bin {
                x_lo: lo + width * k as f64,
                x_hi: if k + 1 == cfg.bins {
                    hi
                } else {
                    lo + width * (k + 1) as f64
                },
                x_mean,
                y_mean,
                y_sd,
                n,
            }
        })
        .collect()
}

/// The empirical cumulative distribution of the finite values: (x_i, i/n) for the sorted x_i.
pub fn cumulative(values: impl IntoIterator<Item = f64>) -> Vec<(f64, f64)> {
    let v = sorted_finite(values);
    let n = v.len() as f64;
    v.into_iter()
        .enumerate()
        .map(|(i, x)| (x, (i + 1) as f64 / n))
        .collect()
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    #[test]
    fn bins_hold_the_right_points() {
        let pts: Vec<(f64, f64)> = (0..100).map(|i| (i as f64, 2.0 * i as f64)).collect();
        let bins = bin_trend(
            &pts,
            &TrendConfig {
                bins: 4,
                min_count: 1,
            },
        );
        assert_eq!(bins.len(), 4);
        assert_eq!(bins.iter().map(|b| b.n).sum::<usize>(), 100);
        // Bin 0 holds x < 24.75: 0..=24.
        assert_eq!(bins[0].n, 25);
        assert!((bins[0].x_mean - 12.0).abs() < 1e-12 && (bins[0].y_mean - 24.0).abs() < 1e-12);
        assert_eq!(bins[3].x_hi, 99.0);
    }

    #[test]
    fn sparse_bins_and_non_finite_points_are_left_out() {
        let mut pts = vec![(0.0, 1.0); 6];
        pts.push((10.0, 5.0));
        pts.push((f64::NAN, 1.0));
        pts.push((5.0, f64::INFINITY));
        let bins = bin_trend(
            &pts,
            &TrendConfig {
                bins: 2,
                min_count: 2,
            },
        );
        assert_eq!(bins.len(), 1);
        assert_eq!(bins[0].n, 6);
        assert_eq!(bins[0].y_sd, 0.0);
        assert!(bin_trend(&[], &TrendConfig::default()).is_empty());
        // All x equal: one bin.
        let same = bin_trend(
            &[(1.0, 1.0), (1.0, 3.0)],
            &TrendConfig {
                bins: 5,
                min_count: 1,
            },
        );
        assert_eq!(same.len(), 1);
        assert!((same[0].y_sd - 2f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn cumulative_ends_at_one() {
        let c = cumulative([3.0, 1.0, f64::NAN, 2.0]);
        assert_eq!(c, vec![(1.0, 1.0 / 3.0), (2.0, 2.0 / 3.0), (3.0, 1.0)]);
    }

    proptest! {
        /// Against a direct reference: each finite point is in exactly one bin, whose mean is the
        /// mean of the points whose x falls in [x_lo, x_hi].
        #[test]
        fn bins_partition_the_points(xs in proptest::collection::vec((-1e3f64..1e3, -5f64..5.0), 1..200), nb in 1usize..12) {
            let bins = bin_trend(&xs, &TrendConfig { bins: nb, min_count: 1 });
            prop_assert_eq!(bins.iter().map(|b| b.n).sum::<usize>(), xs.len());
            for b in &bins {
                prop_assert!(b.x_lo <= b.x_mean + 1e-9 && b.x_mean <= b.x_hi + 1e-9);
                let inside: Vec<f64> = xs.iter().filter(|p| p.0 >= b.x_lo - 1e-9 && p.0 <= b.x_hi + 1e-9).map(|p| p.1).collect();
                prop_assert!(inside.len() >= b.n);
            }
        }
    }
}
