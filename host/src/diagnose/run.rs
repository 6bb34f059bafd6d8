//! The diagnosis itself: baseline gap and where it lies, a fitted strength per candidate on the
//! calibration part, held-out shrink with bootstrap intervals, pairs of the top effects, verdict.
//!
//! Seeds: the searches simulate every strength with one seed (common random numbers); the
//! held-out comparison uses a second, independent seed for the baseline and every fitted effect,
//! so a strength that fitted the first seed's noise gains nothing there.

use std::collections::{BTreeMap, HashMap};
use std::sync::Arc;
use std::time::Instant;

use rayon::prelude::*;

use super::DiagnoseError;
use super::camera::camera_check;
use super::frame::{MIN_ROWS, baseline_scales, frame, gap_of, rng};
use super::gap::{Target, joint, total};
use super::locate::{locate_impacts, locate_summary};
use super::measured::Measured;
use super::null::{bootstrap, floor_for, interval, max_gap, significance};
use super::search::minimise;
use super::shrink::{Judge, first_shares, rivals_text};
use super::sims::Simulator;
use super::{
    Candidate, Diagnosis, GapReport, ObservableGap, Options, Pair, RIVAL_SHARE, Rival, Samples,
    Verdict,
};
use crate::camera::Observation;
use crate::collisions::CollisionRow;
use crate::effects::{Effect, Effects};
use crate::simulation::effects::{Setup, simulate};
use crate::simulation::rendered::expressible;

/// A fitted candidate: effect, strength, calibration objective [fitted, at 0], held-out batch.
type Fitted = (Effect, f64, [f64; 2], Arc<Vec<CollisionRow>>);

/// Diagnose measurement `m` against the model `setup`.
pub fn diagnose(
    setup: &Setup,
    m: &Measured,
    opt: &Options,
) -> Result<(Diagnosis, Samples), DiagnoseError> {
    diagnose_counted(setup, m, opt, &|| {})
}

/// [`diagnose`], calling `fitted` once per candidate whose strength is fitted (in any order):
/// the long part of a diagnosis.
pub fn diagnose_counted(
    setup: &Setup,
    m: &Measured,
    opt: &Options,
    fitted: &(dyn Fn() + Sync),
) -> Result<(Diagnosis, Samples), DiagnoseError> {
    let done = fitted;
    let t0 = Instant::now();
    opt.check()?;
    let mut f = frame(m, opt)?;
    let (seed_fit, seed_eval) = (
        opt.seed.wrapping_mul(2).wrapping_add(101),
        opt.seed.wrapping_mul(2).wrapping_add(102),
    );
    let base_fx = opt.baseline;
    // n_sim counts qualified impacts: draw enough impacts for the lens's qualification rate (the
    // probe's particles are the first of the evaluation batch, so they are not simulated twice).
    let mut eval_batch = simulate(setup, &base_fx, seed_eval, 0..opt.n_sim)?;
    let qualified = eval_batch.iter().filter(|s| s.row.qualified).count();
    let rate = (qualified.max(1) as f64 / opt.n_sim as f64).max(0.05);
    let n_draw = ((opt.n_sim as f64 / rate).ceil() as u64).max(opt.n_sim);
    if n_draw > opt.n_sim {
        eval_batch.extend(simulate(setup, &base_fx, seed_eval, opt.n_sim..n_draw)?);
    }
    let fit_batch = simulate(setup, &base_fx, seed_fit, 0..n_draw)?;
    let sims = Simulator::with_base(
        setup,
        base_fx,
        n_draw,
        HashMap::from([(seed_eval, eval_batch), (seed_fit, fit_batch)]),
    );
    let base_eval = sims.rows(&base_fx, seed_eval)?;
    if base_eval.len() < MIN_ROWS {
        return Err(DiagnoseError::BaselineQualifies {
            qualified: base_eval.len(),
            drawn: n_draw,
        });
    }
    let degenerate = baseline_scales(&mut f, &base_eval);
    let (total_all, per_all) = gap_of(&f.all, &f.scale, &base_eval, &f.names);
    // The test statistic: the largest of the per-observable gaps and the joint gap (NaN, so
    // ignored, in summary mode); the permutation null takes the same maximum.
    let joint_all = joint(&f.all_rows, &base_eval, &f.names, &f.scale);
    let null = significance(&f, &base_eval, max_gap(&per_all).max(joint_all), opt);
    let p_total = null.p;
    let mut r = rng(opt.seed, 4);
    let where_ = match m {
        Measured::Impacts(rows) => locate_impacts(
            rows, &base_eval, &f.names, &f.scale, opt.perms, opt.boot, &mut r,
        ),
        Measured::Summary { .. } => locate_summary(&f.summary, &base_eval, &per_all),
    };
    let mut per_observable = BTreeMap::new();
    for (k, n) in f.names.iter().enumerate() {
        let w = where_
            .iter()
            .find(|w| w.observable == *n && w.condition == "all");
        per_observable.insert(
            n.to_string(),
            ObservableGap {
                gap: per_all[k],
                ks: w.and_then(|w| w.ks),
                p_value: w.and_then(|w| w.p_value),
                holdout_floor: null.holdout_floor[k],
            },
        );
    }
    let n_hold = if f.holdout_rows.is_empty() {
        f.n_meas
    } else {
        f.holdout_rows.len()
    };
    let holdout_floor = total(&null.holdout_floor);
    let gap = GapReport {
        total: total_all,
        per_observable,
        joint: Some(joint_all).filter(|x| x.is_finite()),
        p_value: p_total,
        significant: p_total <= opt.alpha,
        noise_floor: null.floor,
        holdout_noise_floor: holdout_floor,
    };

    // Fit each candidate on the calibration part; evaluate on the held-out part.
    let (before, before_per) = gap_of(&f.holdout, &f.scale, &base_eval, &f.names);
    let calib_gap = |fx: &Effects| -> f64 {
        sims.rows(fx, seed_fit).map_or(f64::INFINITY, |rows| {
            gap_of(&f.calib, &f.scale, &rows, &f.names).0
        })
    };
    let fit1 = |fx0: Effects, e: Effect| -> (f64, [f64; 2]) {
        let [lo, hi] = e.spec().range;
        let mut obj = |s: f64| calib_gap(&fx0.with(e, s));
        let found = minimise(&mut obj, lo, hi, opt.grid, opt.refine);
        let at0 = found.trace.first().map_or(f64::NAN, |p| p.1);
        (found.x, [found.value, at0])
    };
    // Candidates in parallel (each fit is deterministic, so the order of work does not matter).
    let fitted: Vec<Fitted> = opt
        .candidates
        .par_iter()
        .map(|&e| {
            let (s, cal) = fit1(base_fx, e);
            let rows = sims.rows(&base_fx.with(e, s), seed_eval)?;
            done();
            Ok((e, s, cal, rows))
        })
        .collect::<Result<_, DiagnoseError>>()?;
    // The known truth of a self-check, evaluated like a candidate (last batch), never ranked.
    let truth_rows = match opt.truth {
        Some(fx) if fx != base_fx => Some((fx, sims.rows(&fx, seed_eval)?)),
        _ => None,
    };
    let batches: Vec<&[CollisionRow]> = std::iter::once(base_eval.as_slice())
        .chain(fitted.iter().map(|x| x.3.as_slice()))
        .chain(truth_rows.iter().map(|x| x.1.as_slice()))
        .collect();
    let boots = bootstrap(&f, &batches, opt);
    let a2 = 0.05;
    let judge = Judge {
        boots: &boots,
        before,
        before_per: &before_per,
        floor: holdout_floor,
        floor_per: &null.holdout_floor,
        n_hold,
        n_base: base_eval.len(),
        alpha2: a2,
    };
    let evaluate = |k: usize, effect: String, strength: f64, unit: &str, cal: [f64; 2]| {
        let (after, after_per) = gap_of(&f.holdout, &f.scale, batches[k], &f.names);
        judge.candidate(
            k,
            &f.names,
            batches[k].len(),
            (after, &after_per),
            effect,
            strength,
            unit,
            cal,
        )
    };
    let mut candidates: Vec<(Candidate, usize)> = fitted
        .iter()
        .enumerate()
        .map(|(i, (e, s, cal, _))| {
            (
                evaluate(i + 1, e.name().into(), *s, e.spec().unit, *cal),
                i + 1,
            )
        })
        .collect();
    let truth = truth_rows.as_ref().map(|(fx, _)| {
        let active = fx.active();
        let name: Vec<&str> = active.iter().map(|(e, _)| e.name()).collect();
        let (strength, unit) = active
            .first()
            .map_or((0.0, ""), |(e, s)| (*s, e.spec().unit));
        evaluate(
            batches.len() - 1,
            name.join("+"),
            strength,
            unit,
            [f64::NAN; 2],
        )
    });
    candidates.sort_by(|a, b| b.0.shrink.total_cmp(&a.0.shrink));
    // Rank confidence of the top candidate and its rivals: shares of resamples where each shrinks
    // the gap most.
    let first_shares = first_shares(&candidates, &boots.total, opt.boot);
    let confidence = first_shares.first().copied().unwrap_or(0.0);
    let rivals: Vec<Rival> = candidates
        .iter()
        .zip(&first_shares)
        .skip(1)
        .filter(|(_, share)| **share >= RIVAL_SHARE)
        .map(|((c, _), &share)| Rival {
            effect: c.effect.clone(),
            strength: c.strength,
            shrink: c.shrink,
            share,
        })
        .collect();

    // Pairs of the top two effects that shrink the gap.
    let mut pairs = Vec::new();
    let good: Vec<&(Candidate, usize)> = candidates
        .iter()
        .filter(|c| c.0.shrink > 0.0)
        .take(2)
        .collect();
    if opt.pairs && good.len() == 2 && gap.significant {
        let (ea, eb) = (fitted[good[0].1 - 1].0, fitted[good[1].1 - 1].0);
        let sa = good[0].0.strength;
        let (sb, _) = fit1(base_fx.with(ea, sa), eb);
        let (sa, _) = fit1(base_fx.with(eb, sb), ea);
        let fx = base_fx.with(ea, sa).with(eb, sb);
        let rows = sims.rows(&fx, seed_eval)?;
        let (after, _) = gap_of(&f.holdout, &f.scale, &rows, &f.names);
        let pb = &bootstrap(
            &f,
            &[
                base_eval.as_slice(),
                rows.as_slice(),
                batches[good[0].1],
                batches[good[1].1],
            ],
            opt,
        )
        .total;
        let sh =
            |k: usize| -> Vec<f64> { pb[0].iter().zip(&pb[k]).map(|(b, a)| 1.0 - a / b).collect() };
        let gain: Vec<f64> = (0..opt.boot)
            .map(|b| sh(1)[b] - sh(2)[b].max(sh(3)[b]))
            .collect();
        let shrink = 1.0 - after / before;
        let excess_after = after - floor_for(holdout_floor, n_hold, base_eval.len(), rows.len());
        pairs.push(Pair {
            effects: [ea.name().into(), eb.name().into()],
            strengths: [sa, sb],
            gap_after: after,
            shrink,
            excess_shrink: 1.0 - excess_after / (before - holdout_floor),
            interval: interval(sh(1), a2),
            gain: shrink - good[0].0.shrink.max(good[1].0.shrink),
            gain_interval: interval(gain, a2),
        });
    }

    let verdict = if !gap.significant {
        Verdict {
            effect: "none".into(),
            strength: None,
            shrink: None,
            excess_shrink: None,
            confidence: 1.0 - p_total,
            rivals: Vec::new(),
            reason: format!("no significant gap (p = {p_total:.3} > {})", opt.alpha),
        }
    } else {
        match candidates.first() {
            Some((c, _)) if c.shrink >= opt.min_shrink && c.interval[0] > 0.0 => Verdict {
                effect: c.effect.clone(),
                strength: Some(c.strength),
                shrink: Some(c.shrink),
                excess_shrink: Some(c.excess_shrink),
                confidence,
                reason: format!(
                    "significant gap (p = {p_total:.3}); {} at {:.4} {} shrinks the held-out gap by {:.0} % [{:.0}, {:.0}], its part above the noise floor by {:.0} % [{:.0}, {:.0}]{}",
                    c.effect,
                    c.strength,
                    c.unit,
                    100.0 * c.shrink,
                    100.0 * c.interval[0],
                    100.0 * c.interval[1],
                    100.0 * c.excess_shrink,
                    100.0 * c.excess_interval[0],
                    100.0 * c.excess_interval[1],
                    rivals_text(&rivals, confidence)
                ),
                rivals,
            },
            best => Verdict {
                effect: "unexplained".into(),
                strength: None,
                shrink: best.map(|c| c.0.shrink),
                excess_shrink: best.map(|c| c.0.excess_shrink),
                confidence,
                rivals: Vec::new(),
                reason: format!(
                    "significant gap (p = {p_total:.3}) that no candidate shrinks by {:.0} % with an interval above 0",
                    100.0 * opt.min_shrink
                ),
            },
        }
    };
    let camera = match &setup.observation {
        Observation::Ideal | Observation::StandIn => None,
        Observation::Rendered(lens) => {
            let pos = candidates
                .iter()
                .position(|c| Effect::from_name(&c.0.effect).is_some_and(expressible));
            let skipped: Vec<String> = candidates[..pos.unwrap_or(candidates.len())]
                .iter()
                .map(|c| c.0.effect.clone())
                .collect();
            let best = pos.and_then(|p| {
                Effect::from_name(&candidates[p].0.effect).map(|e| (e, candidates[p].0.strength))
            });
            Some(camera_check(
                setup,
                lens,
                &base_fx,
                best,
                &skipped,
                &f.holdout,
                &f.scale,
                &f.names,
                seed_eval,
                opt.camera_particles,
            )?)
        }
    };
    let best_rows = candidates
        .first()
        .map(|c| batches[c.1].to_vec())
        .unwrap_or_default();
    let mut notes = Vec::new();
    if !degenerate.is_empty() {
        notes.push(format!(
            "zero spread in the measurement for {}: every measured value is the same, so the gap \
             of these observables is counted in the baseline simulation's SD instead of the \
             measured SD",
            degenerate.join(", ")
        ));
    }
    if matches!(m, Measured::Summary { .. }) {
        notes.push("summary mode: distances work on the published statistics (mean, x50, sd from cv) through matched normal distributions; there are no impacts to hold out, so strengths are fitted and shrinks measured on the same statistics (in-sample), and intervals come from resampling the simulated impacts".into());
    }
    let samples = Samples {
        measured: if f.holdout_rows.is_empty() {
            Vec::new()
        } else {
            f.all_rows.clone()
        },
        baseline: base_eval.to_vec(),
        best_label: candidates
            .first()
            .map(|c| format!("{}={:.4}", c.0.effect, c.0.strength))
            .unwrap_or_default(),
        best: best_rows,
    };
    let d = Diagnosis {
        provenance: None,
        mode: if matches!(m, Measured::Summary { .. }) {
            "summary"
        } else {
            "impacts"
        }
        .into(),
        notes,
        observables: f.names.iter().map(|s| s.to_string()).collect(),
        measured_n: f.n_meas,
        calibration_n: match &f.calib {
            Target::Impacts(c) => c.0.first().map_or(0, Vec::len),
            Target::Summary(_) => f.n_meas,
        },
        holdout_n: n_hold,
        gap,
        where_,
        candidates: candidates.into_iter().map(|c| c.0).collect(),
        pairs,
        verdict,
        truth,
        camera,
        seconds: t0.elapsed().as_secs_f64(),
    };
    Ok((d, samples))
}
