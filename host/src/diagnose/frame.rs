//! What a diagnosis compares: the measured impacts split by impact into a calibration and a
//! held-out part (or, in summary mode, the published statistics), the observables and their scales.

use rand::seq::SliceRandom;
use rand_pcg::Pcg64;

use super::DiagnoseError;
use super::Options;
use super::gap::{Cols, Target, per_observable, scales, total};
use super::measured::{Measured, Stats, observables_of};
use crate::collisions::CollisionRow;

pub(super) const MIN_ROWS: usize = 20;

/// Impacts held out of `n` at share `holdout`.
pub(super) fn holdout_size(n: usize, holdout: f64) -> usize {
    ((n as f64) * holdout.clamp(0.05, 0.95)).round() as usize
}

pub(super) fn rng(seed: u64, purpose: u64) -> Pcg64 {
    Pcg64::new(
        (u128::from(seed) << 64) | 0xd1a9_0000 | u128::from(purpose),
        0x5eed,
    )
}

/// What is compared: the target (calibration and held-out), the names and the scales.
pub(super) struct Frame {
    pub(super) names: Vec<&'static str>,
    pub(super) calib: Target,
    pub(super) holdout: Target,
    pub(super) holdout_rows: Vec<CollisionRow>,
    /// The calibration part's impacts (empty in summary mode).
    pub(super) calib_rows: Vec<CollisionRow>,
    pub(super) all: Target,
    pub(super) all_rows: Vec<CollisionRow>,
    pub(super) scale: Vec<f64>,
    pub(super) summary: Vec<(String, Stats)>,
    pub(super) n_meas: usize,
}

pub(super) fn frame(m: &Measured, opt: &Options) -> Result<Frame, DiagnoseError> {
    match m {
        Measured::Impacts(rows) => {
            let names = observables_of(rows);
            let mut idx: Vec<usize> = (0..rows.len()).collect();
            idx.shuffle(&mut rng(opt.seed, 1));
            let n_hold = holdout_size(rows.len(), opt.holdout);
            let hold: Vec<CollisionRow> = idx[..n_hold].iter().map(|&i| rows[i].clone()).collect();
            let cal: Vec<CollisionRow> = idx[n_hold..].iter().map(|&i| rows[i].clone()).collect();
            if hold.len() < MIN_ROWS || cal.len() < MIN_ROWS {
                return Err(DiagnoseError::TooFewToSplit {
                    found: rows.len(),
                    need: super::min_measured(opt.holdout),
                    holdout: opt.holdout,
                });
            }
            let all = Target::Impacts(Cols::from_rows(rows, &names));
            Ok(Frame {
                scale: scales(&all),
                calib: Target::Impacts(Cols::from_rows(&cal, &names)),
                holdout: Target::Impacts(Cols::from_rows(&hold, &names)),
                holdout_rows: hold,
                calib_rows: cal,
                all,
                all_rows: rows.clone(),
                names,
                summary: Vec::new(),
                n_meas: rows.len(),
            })
        }
        Measured::Summary { n, stats } => {
            let summary: Vec<(String, Stats)> = super::measured::SUMMARY_OBSERVABLES
                .iter()
                .filter_map(|k| stats.get(*k).map(|s| (k.to_string(), *s)))
                .collect();
            let names: Vec<&'static str> = super::measured::SUMMARY_OBSERVABLES
                .iter()
                .copied()
                .filter(|k| stats.contains_key(*k))
                .collect();
            let t = Target::Summary(summary.iter().map(|s| s.1).collect());
            Ok(Frame {
                scale: scales(&t),
                calib: t.clone(),
                holdout: t.clone(),
                holdout_rows: Vec::new(),
                calib_rows: Vec::new(),
                all: t,
                all_rows: Vec::new(),
                names,
                summary,
                n_meas: *n,
            })
        }
    }
}

/// Observables whose measured spread is zero or not finite (every measured value equal): a gap in
/// measured SDs is undefined for them, so on purpose their unit becomes the spread of the baseline
/// simulation `base` (1 if that is zero too). Returns their names.
pub(super) fn baseline_scales(f: &mut Frame, base: &[CollisionRow]) -> Vec<&'static str> {
    let measured: Vec<Option<f64>> = match &f.all {
        Target::Impacts(c) => (0..f.names.len())
            .map(|k| c.stats(k).map(|s| s.1))
            .collect(),
        Target::Summary(s) => s.iter().map(|s| Some(s.sd())).collect(),
    };
    let sim = Cols::from_rows(base, &f.names);
    let mut out = Vec::new();
    for (k, sd) in measured.iter().enumerate() {
        if sd.is_some_and(|s| s > 0.0 && s.is_finite()) {
            continue;
        }
        let s = sim
            .stats(k)
            .map(|s| s.1)
            .filter(|s| *s > 0.0 && s.is_finite())
            .unwrap_or(1.0);
        if let Some(slot) = f.scale.get_mut(k) {
            *slot = s;
        }
        out.push(f.names[k]);
    }
    out
}

pub(super) fn gap_of(
    t: &Target,
    scale: &[f64],
    rows: &[CollisionRow],
    names: &[&str],
) -> (f64, Vec<f64>) {
    if rows.len() < MIN_ROWS {
        return (f64::INFINITY, vec![f64::INFINITY; names.len()]);
    }
    let per = per_observable(t, scale, &Cols::from_rows(rows, names));
    (total(&per), per)
}
