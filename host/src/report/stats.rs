//! Distribution statistics as the paper reports them (Table 4): mean, coefficient of variation in
//! percent, median x50 and span = (x90 - x10) / x50.
//!
//! Quantiles are the linear interpolation between order statistics (Hyndman & Fan type 7, the
//! default of R, NumPy and MATLAB's `quantile` after sorting), since the paper does not say which it used.
//! The standard deviation is the sample one (n - 1), as MATLAB's `std`.

use serde::{Deserialize, Serialize};

/// One observable's statistics; `n` counts the finite values that entered them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Describe {
    pub mean: f64,
    /// Coefficient of variation in percent (std / mean * 100).
    pub cv: f64,
    pub x50: f64,
    /// (x90 - x10) / x50.
    pub span: f64,
    pub n: usize,
}

/// Quantile `p` in [0, 1] of already sorted, finite values (type 7). `None` when empty.
pub fn quantile_sorted(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() || !(0.0..=1.0).contains(&p) {
        return None;
    }
    let h = (sorted.len() - 1) as f64 * p;
    let lo = h.floor() as usize;
    let hi = h.ceil() as usize;
    Some(sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo]))
}

/// The finite values of `values`, sorted ascending.
pub fn sorted_finite(values: impl IntoIterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = values.into_iter().filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    v
}

/// Statistics of the finite values; `None` when there are none. Non-finite values are skipped
/// (a caller that must report them counts `values.len() - n`).
pub fn describe(values: impl IntoIterator<Item = f64>) -> Option<Describe> {
    let v = sorted_finite(values);
    let n = v.len();
    if n == 0 {
        return None;
    }
    let mean = v.iter().sum::<f64>() / n as f64;
    let var = if n > 1 {
        v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1) as f64
    } else {
        0.0
    };
    let x10 = quantile_sorted(&v, 0.1)?;
    let x50 = quantile_sorted(&v, 0.5)?;
    let x90 = quantile_sorted(&v, 0.9)?;
    Some(Describe {
        mean,
        cv: var.sqrt() / mean * 100.0,
        x50,
        span: (x90 - x10) / x50,
        n,
    })
}

/// Least-squares line y = k1 x + k2 with its coefficient of determination (Figures 7 and 9).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LineFit {
    pub k1: f64,
    pub k2: f64,
    pub r2: f64,
    pub n: usize,
}

/// Fit a line through the finite (x, y) pairs; `None` with fewer than two distinct x.
pub fn fit_line(points: impl IntoIterator<Item = (f64, f64)>) -> Option<LineFit> {
    let pts: Vec<(f64, f64)> = points
        .into_iter()
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect();
    let n = pts.len();
    if n < 2 {
        return None;
    }
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n as f64;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n as f64;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let syy: f64 = pts.iter().map(|p| (p.1 - my) * (p.1 - my)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let k1 = sxy / sxx;
    let k2 = my - k1 * mx;
    let r2 = if syy > 0.0 {
        sxy * sxy / (sxx * syy)
    } else {
        1.0
    };
    Some(LineFit { k1, k2, r2, n })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_match_type7() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile_sorted(&v, 0.5), Some(3.0));
        assert!((quantile_sorted(&v, 0.1).unwrap() - 1.4).abs() < 1e-12);
        assert!((quantile_sorted(&v, 0.9).unwrap() - 4.6).abs() < 1e-12);
        assert_eq!(quantile_sorted(&[], 0.5), None);
    }

    #[test]
    fn describe_skips_non_finite_and_uses_sample_std() {
        let d = describe([1.0, 2.0, 3.0, f64::NAN, 4.0, 5.0]).unwrap();
        assert_eq!(d.n, 5);
        assert!((d.mean - 3.0).abs() < 1e-12);
        // sample std of 1..5 is sqrt(2.5)
        assert!((d.cv - 2.5f64.sqrt() / 3.0 * 100.0).abs() < 1e-9);
        assert!((d.span - (4.6 - 1.4) / 3.0).abs() < 1e-12);
        assert!(describe([f64::NAN]).is_none());
    }

    #[test]
    fn line_fit_recovers_a_line() {
        let f = fit_line((0..10).map(|i| (i as f64, -7.2e-4 * i as f64 + 0.581))).unwrap();
        assert!((f.k1 + 7.2e-4).abs() < 1e-12 && (f.k2 - 0.581).abs() < 1e-12);
        assert!((f.r2 - 1.0).abs() < 1e-12);
        assert!(fit_line([(1.0, 1.0), (1.0, 2.0)]).is_none());
    }
}
