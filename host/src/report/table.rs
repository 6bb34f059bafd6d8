//! The printed statistics table, optionally beside the paper's measured values (Table 4 and the
//! fits of Section 4.3), embedded here so the tool needs no data files.

use std::fmt::Write;

use super::{OBSERVABLES, Summary, TRENDS};

/// One observable of a reference column; `None` where the paper gives no (readable) value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceStat {
    pub name: &'static str,
    pub mean: f64,
    pub cv: Option<f64>,
    pub x50: Option<f64>,
    pub span: Option<f64>,
}

/// Published figures to print beside ours.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference {
    /// Name on the command line.
    pub key: &'static str,
    pub label: &'static str,
    pub n: u64,
    pub stats: &'static [ReferenceStat],
    /// (trend name, k1, k2, R^2).
    pub fits: &'static [(&'static str, f64, f64, f64)],
}

const fn rs(
    name: &'static str,
    mean: f64,
    cv: Option<f64>,
    x50: Option<f64>,
    span: Option<f64>,
) -> ReferenceStat {
    ReferenceStat {
        name,
        mean,
        cv,
        x50,
        span,
    }
}

/// The paper's Table 4 (maltodextrin DE 6 on a tablet and on glass) and its tablet fits. v1t's cv
/// is printed in the paper as "1.25"/"1.08" and read here as a fraction (125 %, 108 %); glass
/// omega2's span is garbled in the seed and left out.
pub const REFERENCES: [Reference; 2] = [
    Reference {
        key: "tablet",
        label: "seed, tablet",
        n: 808,
        stats: &[
            rs("e", 0.536, Some(15.71), Some(0.523), Some(0.382)),
            rs("en", 0.386, Some(39.44), Some(0.382), Some(1.023)),
            rs("omega2", 261.0, Some(55.23), Some(233.0), Some(1.657)),
            rs("dtheta", 20.56, Some(71.97), Some(18.28), Some(2.143)),
            rs("v1", 0.64, Some(3.21), None, None),
            rs("v1n", 0.635, Some(3.33), None, None),
            rs("v1t", 0.078, Some(125.0), None, None),
        ],
        fits: &[
            ("en_vs_omega2", -7.2e-4, 0.581, 0.966),
            ("en_vs_dtheta", -9.8e-3, 0.620, 0.975),
        ],
    },
    Reference {
        key: "glass",
        label: "seed, glass",
        n: 395,
        stats: &[
            rs("e", 0.651, Some(14.77), Some(0.633), Some(0.356)),
            rs("en", 0.487, Some(35.98), Some(0.479), Some(0.837)),
            rs("omega2", 237.0, Some(49.12), Some(214.0), None),
            rs("dtheta", 18.73, Some(63.75), Some(17.69), Some(2.079)),
            rs("v1", 0.66, Some(2.79), None, None),
            rs("v1n", 0.656, Some(2.83), None, None),
            rs("v1t", 0.071, Some(108.0), None, None),
        ],
        fits: &[],
    },
];

impl Reference {
    pub fn by_key(key: &str) -> Option<&'static Reference> {
        REFERENCES.iter().find(|r| r.key == key)
    }
}

/// `x` with about `sig` significant digits, fixed notation for ordinary magnitudes.
pub(crate) fn sig(x: f64, digits: i32) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".into();
    }
    let mag = x.abs().log10().floor() as i32;
    if !(-3..6).contains(&mag) {
        return format!("{:.*e}", (digits - 1).max(0) as usize, x);
    }
    let decimals = (digits - 1 - mag).clamp(0, 8) as usize;
    format!("{x:.decimals$}")
}

fn opt(x: Option<f64>) -> String {
    x.map_or_else(|| "-".into(), |v| sig(v, 4))
}

/// The report as text: the statistics table (with `reference` beside it), the fits and the
/// counts.
pub fn format_table(s: &Summary, reference: Option<&Reference>) -> String {
    let mut out = String::new();
    let c = &s.counts;
    let _ = writeln!(
        out,
        "Statistics over {} qualified of {} impacts (cv in %, span = (x90 - x10)/x50)",
        c.qualified, c.impacts
    );
    let _ = write!(
        out,
        "{:<10} {:<5} {:>6} {:>10} {:>8} {:>10} {:>7}",
        "observable", "unit", "n", "mean", "cv%", "x50", "span"
    );
    if let Some(r) = reference {
        let _ = write!(
            out,
            " | {:>10} {:>8} {:>10} {:>7}  ({}, n = {})",
            "mean", "cv%", "x50", "span", r.label, r.n
        );
    }
    out.push('\n');
    for (name, unit) in OBSERVABLES {
        let d = s.observables.get(name).copied().flatten();
        let _ = write!(
            out,
            "{:<10} {:<5} {:>6} {:>10} {:>8} {:>10} {:>7}",
            name,
            unit,
            d.map_or(0, |d| d.n),
            opt(d.map(|d| d.mean)),
            opt(d.map(|d| d.cv)),
            opt(d.map(|d| d.x50)),
            opt(d.map(|d| d.span)),
        );
        if let Some(p) = reference.and_then(|r| r.stats.iter().find(|p| p.name == name)) {
            let _ = write!(
                out,
                " | {:>10} {:>8} {:>10} {:>7}",
                sig(p.mean, 4),
                opt(p.cv),
                opt(p.x50),
                opt(p.span)
            );
        }
        out.push('\n');
    }
    let _ = write!(
        out,
        "\n{:<14} {:>11} {:>9} {:>7} {:>5}",
        "fit y=k1*x+k2", "k1", "k2", "R^2", "bins"
    );
    if reference.is_some_and(|r| !r.fits.is_empty()) {
        let _ = write!(out, " | {:>11} {:>9} {:>7}", "k1", "k2", "R^2");
    }
    out.push('\n');
    for (name, _, _) in TRENDS {
        let fit = s.fits.get(name).copied().flatten();
        let _ = write!(
            out,
            "{:<14} {:>11} {:>9} {:>7} {:>5}",
            name,
            opt(fit.map(|f| f.k1)),
            opt(fit.map(|f| f.k2)),
            fit.map_or_else(|| "-".into(), |f| format!("{:.3}", f.r2)),
            s.trends.get(name).map_or(0, |t| t.bins.len()),
        );
        if let Some((_, k1, k2, r2)) = reference.and_then(|r| r.fits.iter().find(|f| f.0 == name)) {
            let _ = write!(out, " | {:>11} {:>9} {:>7.3}", sig(*k1, 4), sig(*k2, 4), r2);
        }
        out.push('\n');
    }
    let few: Vec<String> = TRENDS
        .iter()
        .filter_map(|(name, _, _)| {
            let n = s.trends.get(*name)?.bins.len();
            (n > 0 && n < crate::report::style::MIN_FIT_BINS).then(|| format!("{name} ({n})"))
        })
        .collect();
    if !few.is_empty() {
        let _ = writeln!(
            out,
            "warning: trends from fewer than {} bins are not fitted (drawn as points only): {}",
            crate::report::style::MIN_FIT_BINS,
            few.join(", ")
        );
    }
    let _ = writeln!(
        out,
        "\nframes {}, blobs detected {}, tracks {}, impacts {}, qualified {}",
        c.frames, c.detected, c.tracked, c.impacts, c.qualified
    );
    let list = |m: &std::collections::BTreeMap<String, u64>| {
        m.iter()
            .map(|(k, v)| format!("{k} {v}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    if !c.rejected.is_empty() {
        let _ = writeln!(
            out,
            "rejected {} (by reason; an impact may have several): {}",
            c.impacts.saturating_sub(c.qualified),
            list(&c.rejected)
        );
    }
    if !c.dropped.is_empty() {
        let _ = writeln!(out, "dropped: {}", list(&c.dropped));
    }
    if !c.events.is_empty() {
        let _ = writeln!(out, "events: {}", list(&c.events));
    }
    let nf: Vec<String> = s
        .non_finite
        .iter()
        .filter(|(_, v)| **v > 0)
        .map(|(k, v)| format!("{k} {v}"))
        .collect();
    if !nf.is_empty() {
        let _ = writeln!(out, "not finite (left out): {}", nf.join(", "));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::tests::sample_table;
    use super::super::{Counts, TrendConfig, summarise};
    use super::*;

    #[test]
    fn significant_digits() {
        assert_eq!(sig(0.536, 4), "0.5360");
        assert_eq!(sig(261.0, 4), "261.0");
        assert_eq!(sig(-7.2e-4, 4), "-7.200e-4");
        assert_eq!(sig(20.56, 4), "20.56");
        assert_eq!(sig(0.0, 4), "0");
    }

    /// The printed table for a fixed input, against the file in `host/tests/golden/`. Set
    /// `REBOUND_UPDATE_GOLDEN=1` to rewrite it after an intended change (and review the diff).
    #[test]
    fn printed_table_matches_golden_file() {
        let counts = Counts {
            frames: 1200,
            detected: 9000,
            tracked: 50,
            dropped: [("blob_overflow".to_string(), 2)].into_iter().collect(),
            ..Default::default()
        };
        let s = summarise(&sample_table(), counts, &TrendConfig::default());
        let text = format_table(&s, Reference::by_key("tablet"));
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/stats_table.txt");
        if std::env::var_os("REBOUND_UPDATE_GOLDEN").is_some() {
            std::fs::write(path, &text).unwrap();
        }
        let golden = std::fs::read_to_string(path).unwrap();
        assert_eq!(text, golden, "printed table changed:\n{text}");
    }
}
