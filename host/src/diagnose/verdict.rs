//! The verdict, in this order: `none` without a significant gap; the effect or model-form candidate
//! that shrinks the held-out gap beyond the calibrated base (by `min_shrink`, interval above 0);
//! `none` when calibration alone closes the gap to the noise floor; else `unexplained`, with the
//! closest model-form candidate and where the gap remains.

use super::calibrate::words;
use super::shrink::rivals_text;
use super::{
    Calibrated, CalibrationReport, Candidate, GapReport, Options, Remaining, Rival, Verdict,
};

pub(super) struct VerdictInput<'a> {
    pub gap: &'a GapReport,
    pub calibration: Option<&'a CalibrationReport>,
    /// Ranked, with their batch indices.
    pub candidates: &'a [(Candidate, usize)],
    pub confidence: f64,
    pub rivals: Vec<Rival>,
    pub opt: &'a Options,
    /// Summary mode: fits and shrinks on the same statistics.
    pub in_sample: bool,
    /// Where the gap of batch k (named) remains.
    pub remaining: &'a dyn Fn(usize, &str) -> Option<Remaining>,
}

/// The parameters that moved significantly or ended on a bound.
fn moved(params: &[Calibrated]) -> Vec<Calibrated> {
    params
        .iter()
        .filter(|c| c.moved || c.at_bound)
        .cloned()
        .collect()
}

fn listed(params: &[Calibrated]) -> String {
    params.iter().map(words).collect::<Vec<_>>().join(", ")
}

/// Words on parameters at a bound (empty without).
fn bound_text(params: &[Calibrated]) -> String {
    let at: Vec<&str> = params
        .iter()
        .filter(|c| c.at_bound)
        .map(|c| c.parameter.as_str())
        .collect();
    if at.is_empty() {
        String::new()
    } else {
        format!(
            "; WARNING: {} ended on a bound of the search range, which is not a fit (the model \
             cannot follow the data there)",
            at.join(", ")
        )
    }
}

fn pct(x: f64) -> String {
    format!("{:.0}", 100.0 * x)
}

pub(super) fn verdict(v: &VerdictInput<'_>) -> Verdict {
    let (gap, opt) = (v.gap, v.opt);
    let p_total = gap.p_value;
    let cal_params = v.calibration.map_or(Vec::new(), |c| c.parameters.clone());
    let cal_moved = moved(&cal_params);
    let cal_words = |c: &CalibrationReport| {
        let moved = moved(&c.parameters);
        format!(
            "{} closes {} % [{}, {}] of the {} gap above its noise floor ({} % raw; {:.3} -> {:.3})",
            if moved.is_empty() {
                "calibration (nothing moved significantly)".to_string()
            } else {
                listed(&moved)
            },
            pct(c.excess_shrink),
            pct(c.excess_interval[0]),
            pct(c.excess_interval[1]),
            if v.in_sample { "in-sample" } else { "held-out" },
            pct(c.shrink),
            c.gap_before,
            c.gap_after
        )
    };
    let empty =
        |effect: &str, confidence: f64, reason: String, calibration: Vec<Calibrated>| Verdict {
            effect: effect.into(),
            at_bound: calibration.iter().any(|c| c.at_bound),
            calibration,
            closest_form: None,
            remaining: None,
            strength: None,
            shrink: None,
            excess_shrink: None,
            confidence,
            rivals: Vec::new(),
            reason,
        };
    if !gap.significant {
        let reason = format!(
            "no significant gap (p = {p_total:.3} > {}){}",
            opt.alpha,
            bound_text(&cal_moved)
        );
        return empty("none", 1.0 - p_total, reason, cal_moved);
    }
    let cal_text = v
        .calibration
        .map_or(String::new(), |c| format!("; {}", cal_words(c)));
    let beyond = if v.calibration.is_some() {
        "beyond the calibrated base, "
    } else {
        ""
    };
    match v.candidates.first() {
        Some((c, _)) if c.shrink >= opt.min_shrink && c.interval[0] > 0.0 => {
            let calibration = moved(&c.parameters);
            let what = match &c.variant {
                Some(variant) => format!("{} {variant}", c.effect),
                None => format!("{} at {:.4} {}", c.effect, c.strength, c.unit),
            };
            let with = if calibration.is_empty() {
                String::new()
            } else {
                format!(" (fitted with {})", listed(&calibration))
            };
            Verdict {
                effect: c.effect.clone(),
                at_bound: calibration.iter().any(|p| p.at_bound),
                closest_form: None,
                remaining: None,
                strength: c.variant.is_none().then_some(c.strength),
                shrink: Some(c.shrink),
                excess_shrink: Some(c.excess_shrink),
                confidence: v.confidence,
                reason: format!(
                    "significant gap (p = {p_total:.3}){cal_text}; {beyond}{what}{with} shrinks the held-out gap by {} % [{}, {}], its part above the noise floor by {} % [{}, {}]{}{}",
                    pct(c.shrink),
                    pct(c.interval[0]),
                    pct(c.interval[1]),
                    pct(c.excess_shrink),
                    pct(c.excess_interval[0]),
                    pct(c.excess_interval[1]),
                    rivals_text(&v.rivals, v.confidence),
                    bound_text(&calibration)
                ),
                calibration,
                rivals: v.rivals.clone(),
            }
        }
        _ if v.calibration.is_some_and(|c| c.closes_gap) => {
            let c = v.calibration.expect("checked");
            let reason = format!(
                "significant gap (p = {p_total:.3}); {}; what is left is not significantly above \
                 the held-out noise floor (p = {:.3} > {}) and no candidate shrinks it by {:.0} % \
                 with an interval above 0: no unmodelled effect needed{}",
                cal_words(c),
                c.p_value,
                opt.alpha,
                100.0 * opt.min_shrink,
                bound_text(&cal_moved)
            );
            empty("none", 1.0 - c.p_value, reason, cal_moved)
        }
        best => {
            let form = v.candidates.iter().find(|c| c.0.kind == "model-form");
            let closest_form = form
                .map(|(c, _)| format!("{} {}", c.effect, c.variant.as_deref().unwrap_or_default()));
            let (k, model) = best.map_or((1, "calibrated base".to_string()), |(c, k)| {
                (*k, c.effect.clone())
            });
            let remaining = (v.remaining)(k, &model);
            let form_text = form.map_or(String::new(), |(c, _)| {
                format!(
                    "; the closest model-form candidate, {} {}, shrinks it by {} %",
                    c.effect,
                    c.variant.as_deref().unwrap_or_default(),
                    pct(c.shrink)
                )
            });
            let where_text = remaining.as_ref().map_or(String::new(), |r| {
                format!(
                    "; the gap remains largest in {} ({:.3} measured SDs against {}), at {}: {:.4} measured, {:.4} simulated",
                    r.observable, r.gap, r.model, r.at, r.measured, r.simulated
                )
            });
            let mut out = empty(
                "unexplained",
                v.confidence,
                format!(
                    "significant gap (p = {p_total:.3}){cal_text} that no candidate shrinks by {:.0} % with an interval above 0{}{form_text}{where_text}{}",
                    100.0 * opt.min_shrink,
                    if v.calibration.is_some() {
                        " beyond the calibrated base"
                    } else {
                        ""
                    },
                    bound_text(&cal_moved)
                ),
                cal_moved,
            );
            out.shrink = best.map(|c| c.0.shrink);
            out.excess_shrink = best.map(|c| c.0.excess_shrink);
            out.closest_form = closest_form;
            out.remaining = remaining;
            out
        }
    }
}
