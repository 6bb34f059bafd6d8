//! Measured against truth: the impacts of an analysis (`collisions.csv`) matched to the impacts of
//! a rendered scenario's `gt_particles.csv` (the ideal camera-plane values), and per observable the
//! measured statistics, the truth over the same impacts, and the per-impact error and ratio.
//!
//! Matching rule: both tables carry the impact frame (the measured tracks are the analyser's, the
//! truth's are particle indices, so tracks cannot be compared). Every (measured, truth) pair whose
//! impact frames differ by at most [`MATCH_FRAMES`] is a candidate; candidates are taken one-to-one,
//! smallest frame difference first (ties: lower measured, then lower truth row), greedily. Truth
//! rows with `in_view = 0` (impact outside the frames or the image) are left out when the column
//! is present.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use super::OBSERVABLES;
use crate::collisions::{CollisionRow, CollisionTable};
use crate::report::stats::{Describe, describe, quantile_sorted, sorted_finite};

/// Largest impact-frame difference of a match (frames).
pub const MATCH_FRAMES: u64 = 3;

/// Counts of the comparison.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TruthCounts {
    /// Truth impacts inside the view (the ones that could be measured).
    pub truth_impacts: u64,
    /// Measured impacts (qualified or not).
    pub measured_impacts: u64,
    pub matched: u64,
    /// Matched impacts whose measurement qualified.
    pub matched_qualified: u64,
    pub unmatched_truth: u64,
    pub unmatched_measured: u64,
}

/// One observable measured against truth.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TruthObservable {
    /// Measured, over the qualified impacts (as the report's main table).
    pub measured_qualified: Option<Describe>,
    /// Measured, over all matched impacts.
    pub measured_matched: Option<Describe>,
    /// Truth (ideal camera-plane), over the same matched impacts.
    pub truth_matched: Option<Describe>,
    /// Per matched impact, measured - truth: mean and median.
    pub error_mean: Option<f64>,
    pub error_median: Option<f64>,
    /// Per matched impact, measured / truth (finite ratios only): mean and median.
    pub ratio_mean: Option<f64>,
    pub ratio_median: Option<f64>,
}

/// The `truth` section of `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TruthComparison {
    pub match_frames: u64,
    pub counts: TruthCounts,
    pub observables: BTreeMap<String, TruthObservable>,
}

fn in_view(truth: &CollisionTable) -> Vec<bool> {
    let col = truth.extra_columns.iter().position(|c| c == "in_view");
    truth
        .extra
        .iter()
        .map(|e| col.and_then(|i| e.get(i)).is_none_or(|v| v.trim() != "0"))
        .chain(std::iter::repeat(true))
        .take(truth.rows.len())
        .collect()
}

/// Matched (measured row, truth row) index pairs, by the rule of the module's documentation.
pub fn match_impacts(
    measured: &CollisionTable,
    truth: &CollisionTable,
    tol: u64,
) -> Vec<(usize, usize)> {
    let usable = in_view(truth);
    let mut cand = Vec::new();
    for (m, mr) in measured.rows.iter().enumerate() {
        for (t, tr) in truth.rows.iter().enumerate() {
            let d = mr.impact_frame.abs_diff(tr.impact_frame);
            if usable[t] && d <= tol {
                cand.push((d, m, t));
            }
        }
    }
    cand.sort_unstable();
    let mut m_used = vec![false; measured.rows.len()];
    let mut t_used = vec![false; truth.rows.len()];
    let mut out = Vec::new();
    for (_, m, t) in cand {
        if !m_used[m] && !t_used[t] {
            m_used[m] = true;
            t_used[t] = true;
            out.push((m, t));
        }
    }
    out.sort_unstable();
    out
}

fn mean_median(values: impl IntoIterator<Item = f64>) -> (Option<f64>, Option<f64>) {
    let v = sorted_finite(values);
    if v.is_empty() {
        return (None, None);
    }
    (
        Some(v.iter().sum::<f64>() / v.len() as f64),
        quantile_sorted(&v, 0.5),
    )
}

/// Compare `measured` (an analysis' `collisions.csv`) with `truth` (`gt_particles.csv`).
pub fn compare(measured: &CollisionTable, truth: &CollisionTable) -> TruthComparison {
    let pairs = match_impacts(measured, truth, MATCH_FRAMES);
    let truth_impacts = in_view(truth).iter().filter(|&&u| u).count() as u64;
    let matched: Vec<(&CollisionRow, &CollisionRow)> = pairs
        .iter()
        .map(|&(m, t)| (&measured.rows[m], &truth.rows[t]))
        .collect();
    let counts = TruthCounts {
        truth_impacts,
        measured_impacts: measured.rows.len() as u64,
        matched: matched.len() as u64,
        matched_qualified: matched.iter().filter(|(m, _)| m.qualified).count() as u64,
        unmatched_truth: truth_impacts - matched.len() as u64,
        unmatched_measured: (measured.rows.len() - matched.len()) as u64,
    };
    let mut observables = BTreeMap::new();
    for (name, _) in OBSERVABLES {
        let both: Vec<(f64, f64)> = matched
            .iter()
            .filter_map(|(m, t)| Some((m.get(name)?, t.get(name)?)))
            .collect();
        let (error_mean, error_median) = mean_median(both.iter().map(|(m, t)| m - t));
        let (ratio_mean, ratio_median) = mean_median(both.iter().map(|(m, t)| m / t));
        observables.insert(
            name.to_string(),
            TruthObservable {
                measured_qualified: describe(measured.qualified().filter_map(|r| r.get(name))),
                measured_matched: describe(matched.iter().filter_map(|(m, _)| m.get(name))),
                truth_matched: describe(matched.iter().filter_map(|(_, t)| t.get(name))),
                error_mean,
                error_median,
                ratio_mean,
                ratio_median,
            },
        );
    }
    TruthComparison {
        match_frames: MATCH_FRAMES,
        counts,
        observables,
    }
}

/// The printed "measured against truth" table.
pub fn format_truth(c: &TruthComparison) -> String {
    let n = &c.counts;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "\nMeasured against truth (impact frames within +-{} frames): {} truth impacts in view, \
         {} measured, {} matched ({} qualified), {} truth unmatched, {} measured unmatched",
        c.match_frames,
        n.truth_impacts,
        n.measured_impacts,
        n.matched,
        n.matched_qualified,
        n.unmatched_truth,
        n.unmatched_measured
    );
    let _ = writeln!(
        s,
        "{:<8} {:>10} {:>10} {:>10} {:>10} {:>10} {:>9} {:>9}",
        "", "meas.qual", "meas.match", "truth", "err.mean", "err.med", "ratio.mn", "ratio.md"
    );
    let f = |x: Option<f64>| x.map_or_else(|| "-".to_string(), |v| format!("{v:.4}"));
    for (name, _) in OBSERVABLES {
        let Some(o) = c.observables.get(name) else {
            continue;
        };
        let _ = writeln!(
            s,
            "{:<8} {:>10} {:>10} {:>10} {:>10} {:>10} {:>9} {:>9}",
            name,
            f(o.measured_qualified.map(|d| d.mean)),
            f(o.measured_matched.map(|d| d.mean)),
            f(o.truth_matched.map(|d| d.mean)),
            f(o.error_mean),
            f(o.error_median),
            f(o.ratio_mean),
            f(o.ratio_median)
        );
    }
    s
}

#[cfg(test)]
mod tests;
