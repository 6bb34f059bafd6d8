//! The statistics report of an analysis: the paper's Table 4 figures over qualified impacts, the
//! cumulative distributions (Figure 5 style), the binned trends of en against omega2 and dtheta
//! with their linear fits (Figures 7 and 9), `summary.json`, a printed table and SVG/PNG plots.
//!
//! Conventions (docs/architecture.md, "Statistics"): statistics are [`crate::report::stats::describe`] over the *qualified* rows,
//! non-finite values skipped and their number reported; cv in percent; span = (x90 - x10)/x50.

pub mod html;
pub mod number;
mod plots;
pub mod provenance;
pub mod stats;
pub mod style;
pub(crate) mod table;
mod trend;
pub mod truth;

pub use plots::{
    Drawn, FigureOptions, PlotError, plot_svgs, register_font, trend_label, write_plots,
};
pub use table::{REFERENCES, Reference, ReferenceStat, format_table};
pub use trend::{Bin, TrendConfig, bin_trend, cumulative};

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::collisions::{CollisionRow, CollisionTable};
use crate::file_error::FileError;
use crate::report::stats::{Describe, LineFit, describe, fit_line};

/// The observables of the report, in the printed order, with their units: Table 4's seven, then
/// et, theta1 and theta2.
pub const OBSERVABLES: [(&str, &str); 10] = [
    ("e", "-"),
    ("en", "-"),
    ("omega2", "rev/s"),
    ("dtheta", "deg"),
    ("v1", "m/s"),
    ("v1n", "m/s"),
    ("v1t", "m/s"),
    ("et", "-"),
    ("theta1", "deg"),
    ("theta2", "deg"),
];

/// The trends of Figures 7 and 9: (name, x observable, y observable).
pub const TRENDS: [(&str, &str, &str); 4] = [
    ("en_vs_omega2", "omega2", "en"),
    ("e_vs_omega2", "omega2", "e"),
    ("en_vs_dtheta", "dtheta", "en"),
    ("e_vs_dtheta", "dtheta", "e"),
];

/// The extra `collisions.csv` column that names why an impact was rejected.
pub const REJECT_REASON_COLUMN: &str = "reject_reason";

/// What the analysis counted on the way (docs/architecture.md, "summary.json, report.txt, plots": detected, tracked, impacts, qualified,
/// rejected by reason), plus every counted drop.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Counts {
    /// Frames analysed (or frame summaries received).
    pub frames: u64,
    /// Blobs detected, summed over frames.
    pub detected: u64,
    /// Tracks started.
    pub tracked: u64,
    pub impacts: u64,
    pub qualified: u64,
    /// Rejected impacts by reason.
    pub rejected: BTreeMap<String, u64>,
    /// Counted losses (capacity overflows, corrupt stream frames, ...), by what was lost.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub dropped: BTreeMap<String, u64>,
    /// Other counted events that lose nothing but are worth knowing (ambiguous matches, merges).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub events: BTreeMap<String, u64>,
}

/// A trend: its bins and the line fitted through the bin means.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Trend {
    pub x: String,
    pub y: String,
    pub bins: Vec<Bin>,
    pub fit: Option<LineFit>,
}

/// Trends fitted through fewer bins than this are reported with a warning: a line through two
/// bin means has R² = 1 whatever the data.
pub const MIN_TREND_BINS: usize = style::MIN_FIT_BINS;

/// `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// How the analysis was run (`report::provenance`); set by `analyse`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub provenance: Option<provenance::Provenance>,
    /// What the numbers below cannot carry (also printed on stderr), e.g. a trend from too few
    /// bins.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
    /// Per observable over the qualified impacts; `null` when there is no finite value.
    pub observables: BTreeMap<String, Option<Describe>>,
    /// Per observable, qualified impacts whose value is not finite (e.g. et when v1t = 0).
    pub non_finite: BTreeMap<String, u64>,
    pub counts: Counts,
    /// Linear fits y = k1 x + k2 through the bin means, by trend name ("en_vs_omega2", ...).
    pub fits: BTreeMap<String, Option<LineFit>>,
    pub trends: BTreeMap<String, Trend>,
    /// Measured against the truth of a rendered scenario, when one was given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub truth: Option<truth::TruthComparison>,
}

#[derive(Debug, Error)]
pub enum ReportError {
    #[error(transparent)]
    File(#[from] FileError),
    #[error(transparent)]
    Plot(#[from] PlotError),
}

/// Rejected impacts by reason, from the [`REJECT_REASON_COLUMN`] when the table has it (reasons
/// joined by `;` count in each; "unspecified" without the column or where it is empty).
pub fn rejections(table: &CollisionTable) -> BTreeMap<String, u64> {
    let col = table
        .extra_columns
        .iter()
        .position(|c| c == REJECT_REASON_COLUMN);
    let mut out = BTreeMap::new();
    for (row, extra) in table.rows.iter().zip(&table.extra) {
        if row.qualified {
            continue;
        }
        let text = col.and_then(|i| extra.get(i)).map_or("", |s| s.trim());
        let mut any = false;
        for reason in text.split(';').map(str::trim).filter(|s| !s.is_empty()) {
            *out.entry(reason.to_string()).or_insert(0) += 1;
            any = true;
        }
        if !any {
            *out.entry("unspecified".to_string()).or_insert(0) += 1;
        }
    }
    out
}

fn values<'a>(rows: &'a [&CollisionRow], name: &'a str) -> impl Iterator<Item = f64> + 'a {
    rows.iter().filter_map(move |r| r.get(name))
}

/// The report of `table`; `counts` brings what only the analysis knows (frames, detections,
/// tracks, drops); impacts, qualified and rejected are taken from the table.
pub fn summarise(table: &CollisionTable, mut counts: Counts, trend: &TrendConfig) -> Summary {
    let rows: Vec<&CollisionRow> = table.qualified().collect();
    counts.impacts = table.rows.len() as u64;
    counts.qualified = rows.len() as u64;
    counts.rejected = rejections(table);
    let mut observables = BTreeMap::new();
    let mut non_finite = BTreeMap::new();
    for (name, _) in OBSERVABLES {
        let d = describe(values(&rows, name));
        let bad = rows.len() as u64 - d.map_or(0, |d| d.n as u64);
        observables.insert(name.to_string(), d);
        non_finite.insert(name.to_string(), bad);
    }
    let mut fits = BTreeMap::new();
    let mut trends = BTreeMap::new();
    let mut warnings = Vec::new();
    for (name, x, y) in TRENDS {
        let points: Vec<(f64, f64)> = rows
            .iter()
            .filter_map(|r| Some((r.get(x)?, r.get(y)?)))
            .collect();
        let bins = bin_trend(&points, trend);
        // Two points always lie on a line (R² = 1): a fit needs MIN_FIT_BINS bins to mean anything.
        let fit = (bins.len() >= style::MIN_FIT_BINS)
            .then(|| fit_line(bins.iter().map(|b| (b.x_mean, b.y_mean))))
            .flatten();
        if (1..MIN_TREND_BINS).contains(&bins.len()) {
            warnings.push(format!(
                "trend {name}: {} bin(s) with at least {} impacts, fewer than {MIN_TREND_BINS}: \
                 not fitted, drawn as points only (more impacts, or fewer --bins / --min-bin-count)",
                bins.len(),
                trend.min_count
            ));
        }
        fits.insert(name.to_string(), fit);
        trends.insert(
            name.to_string(),
            Trend {
                x: x.to_string(),
                y: y.to_string(),
                bins,
                fit,
            },
        );
    }
    Summary {
        provenance: None,
        warnings,
        observables,
        non_finite,
        counts,
        fits,
        trends,
        truth: None,
    }
}

/// Write `summary.json` into `dir`.
pub fn write_summary(summary: &Summary, dir: &Path) -> Result<(), ReportError> {
    let path = dir.join("summary.json");
    let text = serde_json::to_string_pretty(summary).map_err(FileError::json(&path))?;
    std::fs::write(&path, text + "\n").map_err(FileError::io(&path))?;
    Ok(())
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A deterministic table: 100 qualified impacts with en falling linearly in omega2, and 10
    /// rejected ones.
    pub(crate) fn sample_table() -> CollisionTable {
        let mut rows = Vec::new();
        let mut reasons = Vec::new();
        for i in 0..110u64 {
            let k = i as f64;
            let omega2 = 50.0 + 5.0 * k;
            let en = 0.581 - 7.2e-4 * omega2 + if i % 2 == 0 { 0.01 } else { -0.01 };
            let v1n = 0.635 + 0.0004 * (k - 55.0);
            let v1t = if i == 3 { 0.0 } else { 0.05 + 0.001 * k };
            let v2n = en * v1n;
            let v2t = 0.1 + 0.0015 * k;
            let theta1 = (v1t.abs() / v1n).atan().to_degrees();
            let theta2 = (v2t.abs() / v2n).atan().to_degrees();
            let v1 = v1n.hypot(v1t);
            let v2 = v2n.hypot(v2t);
            let qualified = i < 100;
            rows.push(CollisionRow {
                track: i,
                impact_frame: 100 + i,
                e: v2 / v1,
                en,
                et: if v1t == 0.0 { f64::NAN } else { v2t / v1t },
                omega2,
                theta1,
                theta2,
                dtheta: (theta2 - theta1).abs(),
                v1,
                v1n,
                v1t,
                v2,
                v2n,
                v2t,
                area_cv: 0.03,
                aspect_cv: if qualified { 0.02 } else { 0.2 },
                qualified,
                omega1: f64::NAN,
                aspect: f64::NAN,
            });
            reasons.push(match (qualified, i % 2) {
                (true, _) => String::new(),
                (false, 0) => "aspect_cv".into(),
                (false, _) => "area_cv;aspect_cv".into(),
            });
        }
        let mut t = CollisionTable::from_rows(rows);
        t.push_column(REJECT_REASON_COLUMN, reasons).unwrap();
        t
    }

    #[test]
    fn summary_counts_and_statistics_are_over_qualified_rows() {
        let t = sample_table();
        let s = summarise(
            &t,
            Counts {
                frames: 7,
                ..Default::default()
            },
            &TrendConfig::default(),
        );
        assert_eq!(s.counts.frames, 7);
        assert_eq!((s.counts.impacts, s.counts.qualified), (110, 100));
        assert_eq!(s.counts.rejected.get("aspect_cv"), Some(&10));
        assert_eq!(s.counts.rejected.get("area_cv"), Some(&5));
        let om = s.observables["omega2"].unwrap();
        // omega2 = 50 + 5 k for k = 0..99: mean and median 297.5, x10 = 99.5, x90 = 495.5 (type 7).
        assert_eq!(om.n, 100);
        assert!((om.mean - 297.5).abs() < 1e-9 && (om.x50 - 297.5).abs() < 1e-9);
        assert!((om.span - (495.5 - 99.5) / 297.5).abs() < 1e-9);
        assert_eq!(s.non_finite["et"], 1);
        assert_eq!(s.observables["et"].unwrap().n, 99);
        assert_eq!(s.trends["en_vs_omega2"].bins.len(), 10);
        // The trend of en against omega2 is the line the rows were made from.
        let fit = s.fits["en_vs_omega2"].unwrap();
        assert!((fit.k1 + 7.2e-4).abs() < 5e-5, "{fit:?}");
        assert!((fit.k2 - 0.581).abs() < 0.01, "{fit:?}");
        assert!(fit.r2 > 0.95, "{fit:?}");
        let json = serde_json::to_string(&s).unwrap();
        let back: Summary = serde_json::from_str(&json).unwrap();
        assert_eq!(back.counts, s.counts);
        // serde_json's float parsing may differ in the last bit; compare fits to 1e-12.
        let a = back.fits["en_vs_dtheta"].unwrap();
        let b = s.fits["en_vs_dtheta"].unwrap();
        assert!((a.r2 - b.r2).abs() < 1e-12 && (a.k1 - b.k1).abs() < 1e-12 && a.n == b.n);
    }

    #[test]
    fn rejections_without_reason_column_are_unspecified() {
        let mut t = sample_table();
        t.extra_columns.clear();
        t.extra.iter_mut().for_each(Vec::clear);
        assert_eq!(rejections(&t).get("unspecified"), Some(&10));
    }
}
