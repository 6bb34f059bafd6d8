//! Where the gap lies: per observable (scaled W1, KS with a permutation p-value, the shift
//! function) and conditioned on the trends the paper reports (en within terciles of omega2 and of
//! dtheta, e, en and dtheta within terciles of the incidence angle theta1), plus the slopes of the
//! en-omega2 and en-dtheta trends.

use rand_pcg::Pcg64;
use serde::Serialize;

use super::distance::{Decile, permutation_p, shift_function, w1_ks};
use super::measured::{Stats, value};
use crate::collisions::CollisionRow;
use crate::report::stats::{fit_line, quantile_sorted, sorted_finite};

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WhereEntry {
    pub observable: String,
    /// `all`, or the subset compared (e.g. `omega2 in tercile 1 [0, 150)`), or `trend`.
    pub condition: String,
    /// Scaled W1 (or, for a trend, |slope difference| / |measured slope|).
    pub gap: f64,
    pub ks: Option<f64>,
    pub p_value: Option<f64>,
    /// Simulated minus measured deciles with 90 % bootstrap intervals (impacts mode).
    pub shift: Vec<Decile>,
    pub measured: Option<f64>,
    pub simulated: Option<f64>,
}

fn col(rows: &[&CollisionRow], name: &str) -> Vec<f64> {
    rows.iter().map(|r| value(r, name)).collect()
}

#[allow(clippy::too_many_arguments)]
fn entry(
    name: &str,
    condition: String,
    m: &[f64],
    s: &[f64],
    scale: f64,
    perms: usize,
    boot: usize,
    rng: &mut Pcg64,
) -> WhereEntry {
    let (sm, ss) = (
        sorted_finite(m.iter().copied()),
        sorted_finite(s.iter().copied()),
    );
    let (w, k) = w1_ks(&sm, &ss);
    let ok = sm.len() >= 5 && ss.len() >= 5;
    WhereEntry {
        observable: name.into(),
        condition,
        gap: w / scale,
        ks: ok.then_some(k),
        p_value: ok.then(|| permutation_p(m, s, perms, rng).1),
        shift: if boot > 0 && ok {
            shift_function(m, s, boot, rng)
        } else {
            Vec::new()
        },
        measured: quantile_sorted(&sm, 0.5),
        simulated: quantile_sorted(&ss, 0.5),
    }
}

/// The located gap of measured impacts against simulated ones, largest first within each part
/// (per observable first, then the conditioned comparisons and trends).
#[allow(clippy::too_many_arguments)]
pub fn locate_impacts(
    meas: &[CollisionRow],
    sim: &[CollisionRow],
    names: &[&str],
    scale: &[f64],
    perms: usize,
    boot: usize,
    rng: &mut Pcg64,
) -> Vec<WhereEntry> {
    let (m, s): (Vec<&CollisionRow>, Vec<&CollisionRow>) =
        (meas.iter().collect(), sim.iter().collect());
    let sc = |n: &str| names.iter().position(|x| *x == n).map_or(1.0, |k| scale[k]);
    let mut whole: Vec<WhereEntry> = names
        .iter()
        .map(|n| {
            entry(
                n,
                "all".into(),
                &col(&m, n),
                &col(&s, n),
                sc(n),
                perms,
                boot,
                rng,
            )
        })
        .collect();
    whole.sort_by(|a, b| b.gap.total_cmp(&a.gap));
    let mut cond = Vec::new();
    for (by, targets) in [
        ("omega2", &["en"][..]),
        ("dtheta", &["en"][..]),
        ("theta1", &["e", "en", "dtheta"][..]),
    ] {
        let edges = sorted_finite(col(&m, by));
        let (Some(t1), Some(t2)) = (
            quantile_sorted(&edges, 1.0 / 3.0),
            quantile_sorted(&edges, 2.0 / 3.0),
        ) else {
            continue;
        };
        let bins = [(f64::NEG_INFINITY, t1), (t1, t2), (t2, f64::INFINITY)];
        for (b, (lo, hi)) in bins.iter().enumerate() {
            let inside = |rows: &[&CollisionRow]| -> Vec<CollisionRow> {
                rows.iter()
                    .filter(|r| {
                        let v = value(r, by);
                        v >= *lo && v < *hi
                    })
                    .map(|r| (*r).clone())
                    .collect()
            };
            let (mb, sb) = (inside(&m), inside(&s));
            let (mb, sb): (Vec<&CollisionRow>, Vec<&CollisionRow>) =
                (mb.iter().collect(), sb.iter().collect());
            for t in targets {
                let label = format!(
                    "{by} tercile {} [{:.3}, {:.3})",
                    b + 1,
                    lo.max(edges[0]),
                    hi.min(edges[edges.len() - 1])
                );
                cond.push(entry(
                    t,
                    label,
                    &col(&mb, t),
                    &col(&sb, t),
                    sc(t),
                    perms / 2,
                    0,
                    rng,
                ));
            }
        }
    }
    for x in ["omega2", "dtheta"] {
        let line =
            |rows: &[&CollisionRow]| fit_line(rows.iter().map(|r| (value(r, x), value(r, "en"))));
        if let (Some(a), Some(b)) = (line(&m), line(&s)) {
            cond.push(WhereEntry {
                observable: "en".into(),
                condition: format!("trend: slope of en vs {x}"),
                gap: (b.k1 - a.k1).abs() / a.k1.abs().max(1e-12),
                ks: None,
                p_value: None,
                shift: Vec::new(),
                measured: Some(a.k1),
                simulated: Some(b.k1),
            });
        }
    }
    cond.sort_by(|a, b| b.gap.total_cmp(&a.gap));
    whole.extend(cond);
    whole
}

/// The located gap when only statistics were published: per observable, which statistic differs.
pub fn locate_summary(
    stats: &[(String, Stats)],
    sim: &[CollisionRow],
    per: &[f64],
) -> Vec<WhereEntry> {
    let s: Vec<&CollisionRow> = sim.iter().collect();
    let mut out = Vec::new();
    for ((name, st), g) in stats.iter().zip(per) {
        let v = sorted_finite(col(&s, name));
        let n = v.len().max(1) as f64;
        let mean = v.iter().sum::<f64>() / n;
        let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt();
        let x50 = quantile_sorted(&v, 0.5).unwrap_or(f64::NAN);
        for (what, mv, sv) in [
            ("mean", st.mean, mean),
            ("x50", st.x50, x50),
            ("sd", st.sd(), sd),
        ] {
            out.push(WhereEntry {
                observable: name.clone(),
                condition: format!("statistic {what}"),
                gap: (sv - mv).abs() / st.sd().max(1e-12),
                ks: None,
                p_value: None,
                shift: Vec::new(),
                measured: Some(mv),
                simulated: Some(sv),
            });
        }
        let _ = g;
    }
    out.sort_by(|a, b| b.gap.total_cmp(&a.gap));
    out
}
