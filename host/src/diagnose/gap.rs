//! The gap between the measurement and a simulated sample, per observable and in total.
//!
//! Impacts: Wasserstein-1 between the empirical distributions divided by the measured standard
//! deviation (so 1 means "one measured spread apart"). Summary (only published statistics): the
//! W1 of two normal distributions matched to the statistics, d = (|dmean| + |dx50|) / (2 sd_m) +
//! sqrt(2/pi) |dsd| / sd_m, which equals the scaled W1 for a pure shift or a pure change of spread
//! of normal data. The total is the mean over the observables compared.

use rand::RngExt;
use rand_pcg::Pcg64;

use super::distance::{energy_distance, w1_ks};
use super::measured::{Stats, value};
use crate::collisions::CollisionRow;
use crate::report::stats::{quantile_sorted, sorted_finite};

/// Sorted columns of a sample, one per observable.
#[derive(Clone, Debug, PartialEq)]
pub struct Cols(pub Vec<Vec<f64>>);

impl Cols {
    pub fn from_rows<'a>(
        rows: impl IntoIterator<Item = &'a CollisionRow> + Clone,
        names: &[&str],
    ) -> Self {
        Cols(
            names
                .iter()
                .map(|n| sorted_finite(rows.clone().into_iter().map(|r| value(r, n))))
                .collect(),
        )
    }

    /// A bootstrap resample of `rows` (with replacement, by impact).
    pub fn resampled(rows: &[CollisionRow], names: &[&str], rng: &mut Pcg64) -> Self {
        let idx: Vec<usize> = (0..rows.len())
            .map(|_| rng.random_range(0..rows.len()))
            .collect();
        Self::from_rows(idx.iter().map(|&i| &rows[i]), names)
    }

    pub fn stats(&self, k: usize) -> Option<(f64, f64, f64)> {
        let v = self.0.get(k)?;
        if v.len() < 2 {
            return None;
        }
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        Some((mean, sd, quantile_sorted(v, 0.5)?))
    }
}

/// What the gap is measured against.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    Impacts(Cols),
    Summary(Vec<Stats>),
}

/// The measured spread of each observable (the gap's unit).
pub fn scales(t: &Target) -> Vec<f64> {
    let pos = |s: f64| if s > 0.0 && s.is_finite() { s } else { 1.0 };
    match t {
        Target::Impacts(c) => (0..c.0.len())
            .map(|k| pos(c.stats(k).map_or(1.0, |s| s.1)))
            .collect(),
        Target::Summary(s) => s.iter().map(|s| pos(s.sd())).collect(),
    }
}

/// Scaled distance per observable of `sim` from target `t`.
pub fn per_observable(t: &Target, scale: &[f64], sim: &Cols) -> Vec<f64> {
    match t {
        Target::Impacts(m) => {
            m.0.iter()
                .zip(&sim.0)
                .zip(scale)
                .map(|((a, b), s)| w1_ks(a, b).0 / s)
                .collect()
        }
        Target::Summary(st) => st
            .iter()
            .enumerate()
            .zip(scale)
            .map(|((k, m), s)| match sim.stats(k) {
                Some((mean, sd, x50)) => {
                    0.5 * ((mean - m.mean).abs() + (x50 - m.x50).abs()) / s
                        + (2.0 / std::f64::consts::PI).sqrt() * (sd - m.sd()).abs() / s
                }
                None => f64::NAN,
            })
            .collect(),
    }
}

/// The observables of the joint statistic (theta1, the drop's orientation, enters through dtheta).
pub const JOINT: [&str; 5] = ["e", "en", "omega2", "dtheta", "theta2"];

/// The joint gap of two samples of impacts: the square root of the energy distance of
/// `JOINT`, each observable divided by its measured SD (`scale`, indexed like `names`). It sees
/// relations between the observables (omega2 at a given dtheta, theta2 at a given dtheta) that the
/// per-observable W1 cannot. Impacts with a non-finite observable are left out; NaN when `names`
/// lacks one of `JOINT` or a side is empty.
pub fn joint(meas: &[CollisionRow], sim: &[CollisionRow], names: &[&str], scale: &[f64]) -> f64 {
    let Some(cols): Option<Vec<(&str, f64)>> = JOINT
        .iter()
        .map(|j| {
            let k = names.iter().position(|n| n == j)?;
            Some((*j, *scale.get(k)?))
        })
        .collect()
    else {
        return f64::NAN;
    };
    let points = |rows: &[CollisionRow]| -> Vec<Vec<f64>> {
        rows.iter()
            .map(|r| {
                cols.iter()
                    .map(|(n, s)| value(r, n) / s)
                    .collect::<Vec<f64>>()
            })
            .filter(|p| p.iter().all(|x| x.is_finite()))
            .collect()
    };
    energy_distance(&points(meas), &points(sim)).sqrt()
}

/// Mean of the finite per-observable distances.
pub fn total(per: &[f64]) -> f64 {
    let f: Vec<f64> = per.iter().copied().filter(|x| x.is_finite()).collect();
    if f.is_empty() {
        f64::NAN
    } else {
        f.iter().sum::<f64>() / f.len() as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_distance_is_scaled_w1_of_normals() {
        let mut rng = Pcg64::new(5, 5);
        let normal = |m: f64, s: f64, rng: &mut Pcg64| -> Vec<f64> {
            (0..20000)
                .map(|_| {
                    let z: f64 = rand_distr::Distribution::sample(&rand_distr::StandardNormal, rng);
                    m + s * z
                })
                .collect()
        };
        let sim = Cols(vec![sorted_finite(normal(1.3, 1.0, &mut rng))]);
        let meas = Cols(vec![sorted_finite(normal(1.0, 1.0, &mut rng))]);
        let st = Stats {
            mean: 1.0,
            cv: 100.0,
            x50: 1.0,
        };
        let d_sum = per_observable(&Target::Summary(vec![st]), &[1.0], &sim)[0];
        let d_imp = per_observable(&Target::Impacts(meas), &[1.0], &sim)[0];
        assert!(
            (d_sum - 0.3).abs() < 0.05 && (d_imp - 0.3).abs() < 0.05,
            "{d_sum} {d_imp}"
        );
        assert!((total(&[0.2, f64::NAN, 0.4]) - 0.3).abs() < 1e-12);
    }
}
