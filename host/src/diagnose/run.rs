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
use super::calibrate::{self, Point, Resampler, Search, profile};
use super::camera::camera_check;
use super::fits::{Fitted, Kind, fit_all};
use super::forms::remaining;
use super::frame::{MIN_ROWS, baseline_scales, frame, gap_of, rng};
use super::gap::{Target, joint, total};
use super::locate::{locate_impacts, locate_summary};
use super::measured::Measured;
use super::null::{bootstrap, floor_for, holdout_p, interval, max_gap, significance};
use super::search::minimise;
use super::shrink::{Judge, first_shares};
use super::sims::{Base, Simulator};
use super::verdict::{VerdictInput, verdict};
use super::{
    Calibrated, CalibratedObservable, CalibrationReport, Candidate, Diagnosis, GapReport,
    ObservableGap, Options, Pair, Param, RIVAL_SHARE, Rival, Samples,
};
use crate::camera::Observation;
use crate::collisions::CollisionRow;
use crate::dem::shape::Shape;
use crate::effects::{Effect, Effects};
use crate::simulation::effects::{Setup, simulate};
use crate::simulation::rendered::expressible;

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
    // Shape variants: the model-form candidates', then the truth's (a self-check on another shape).
    let mut shapes: Vec<Shape> = opt.shape_forms.iter().map(|s| s.2.clone()).collect();
    let n_shapes = shapes.len() + 1;
    shapes.extend(opt.truth_base.iter().filter_map(|t| t.shape.clone()));
    let sims = Simulator::with_base(
        setup,
        base_fx,
        n_draw,
        HashMap::from([(seed_eval, eval_batch), (seed_fit, fit_batch)]),
    )
    .with_shapes(shapes);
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

    // Calibrate the base, then fit each candidate jointly with it, on the calibration part.
    let (before_own, before_own_per) = gap_of(&f.holdout, &f.scale, &base_eval, &f.names);
    let obj = |b: &Base, fx: &Effects| -> f64 {
        sims.rows_at(b, fx, seed_fit).map_or(f64::INFINITY, |rows| {
            gap_of(&f.calib, &f.scale, &rows, &f.names).0
        })
    };
    let search = Search {
        grid: opt.grid,
        refine: opt.refine,
        own: setup.material,
    };
    let own = Point {
        base: sims.own(),
        fx: base_fx,
        value: f64::NAN,
    };
    let fits = fit_all(&obj, &search, own, opt, done);
    let cal_eval = sims.rows_at(&fits.cal.base, &base_fx, seed_eval)?;
    let fitted: Vec<(Fitted, Arc<Vec<CollisionRow>>)> = fits
        .fitted
        .par_iter()
        .map(|x| {
            Ok((
                x.clone(),
                sims.rows_at(&x.point.base, &x.point.fx, seed_eval)?,
            ))
        })
        .collect::<Result<_, DiagnoseError>>()?;
    // The known truth of a self-check, evaluated like a candidate (last batch), never ranked.
    let truth_base = match &opt.truth_base {
        Some(t) => Base {
            material: t.material,
            shape: if t.shape.is_some() { n_shapes } else { 0 },
        },
        None => sims.own(),
    };
    let truth_rows = match opt.truth {
        Some(fx) if fx != base_fx || truth_base != sims.own() => {
            Some((fx, sims.rows_at(&truth_base, &fx, seed_eval)?))
        }
        _ => None,
    };
    // Batches: 0 the default base, 1 the calibrated base, then the candidates, then the truth.
    let batches: Vec<&[CollisionRow]> = [base_eval.as_slice(), cal_eval.as_slice()]
        .into_iter()
        .chain(fitted.iter().map(|x| x.1.as_slice()))
        .chain(truth_rows.iter().map(|x| x.1.as_slice()))
        .collect();
    let boots = bootstrap(&f, &batches, opt);
    let a2 = 0.05;
    let (before, before_per) = gap_of(&f.holdout, &f.scale, &cal_eval, &f.names);
    let judge_own = Judge {
        boots: &boots,
        base: 0,
        before: before_own,
        before_per: &before_own_per,
        floor: holdout_floor,
        floor_per: &null.holdout_floor,
        n_hold,
        n_base: base_eval.len(),
        alpha2: a2,
    };
    // Candidates are judged beyond the calibrated base: calibration's share is not theirs.
    let judge = Judge {
        base: 1,
        before,
        before_per: &before_per,
        ..judge_own
    };
    let evaluate =
        |j: &Judge<'_>, k: usize, effect: String, strength: f64, unit: &str, cal: [f64; 2]| {
            let (after, after_per) = gap_of(&f.holdout, &f.scale, batches[k], &f.names);
            j.candidate(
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
    let params = &opt.calibrate;
    let plain = |p: &Point| -> Vec<Calibrated> {
        calibrate::report(
            params,
            p,
            &setup.material,
            &|_| ([f64::NAN; 2], false),
            &|_| None,
        )
        .into_iter()
        .map(|mut c| {
            c.interval = None;
            c.moved = false;
            c
        })
        .collect()
    };
    let mut candidates: Vec<(Candidate, usize)> = fitted
        .iter()
        .enumerate()
        .map(|(i, (x, _))| {
            let (strength, unit) = match &x.kind {
                Kind::Effect(e) => (x.point.fx.get(*e), e.spec().unit),
                Kind::Form(..) => (f64::NAN, ""),
            };
            let mut c = evaluate(&judge, i + 2, x.kind.name(), strength, unit, x.calibration);
            if let Kind::Form(_, v) = &x.kind {
                c.kind = "model-form".into();
                c.variant = Some(v.clone());
            }
            c.parameters = plain(&x.point);
            (c, i + 2)
        })
        .collect();
    let truth = truth_rows.as_ref().map(|(fx, _)| {
        let active = fx.active();
        let name: Vec<&str> = active.iter().map(|(e, _)| e.name()).collect();
        let (strength, unit) = active
            .first()
            .map_or((0.0, ""), |(e, s)| (*s, e.spec().unit));
        let name = if name.is_empty() {
            "none".into()
        } else {
            name.join("+")
        };
        evaluate(
            &judge,
            batches.len() - 1,
            name,
            strength,
            unit,
            [f64::NAN; 2],
        )
    });
    candidates.sort_by(|a, b| b.0.shrink.total_cmp(&a.0.shrink));
    // Rank confidence of the top candidate and its rivals: shares of resamples where each shrinks
    // the gap most.
    let first_shares = first_shares(&candidates, &boots.total, 1, opt.boot);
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

    // Intervals of the calibrated parameters: of the calibrated base, and of the top candidate's
    // joint fit.
    let res = Resampler {
        f: &f,
        calib_rows: &f.calib_rows,
        boot: opt.boot,
        seed: opt.seed,
    };
    let n_sim_rows = base_eval.len();
    let fit_batch = |p: &Point| sims.rows_at(&p.base, &p.fx, seed_fit).ok();
    let with_intervals = |p: &Point, variants: &[(Param, Vec<Point>)]| -> Vec<Calibrated> {
        let share = |k: Param| -> Option<f64> {
            let (_, pts) = variants.iter().find(|v| v.0 == k)?;
            let own_v = k.get(&setup.material);
            let d = pts.iter().find(|q| k.get(&q.base.material) == own_v)?;
            let (a, b) = (fit_batch(p)?, fit_batch(d)?);
            let v = res.objectives(&[a.as_slice(), b.as_slice()]);
            Some(v.iter().filter(|x| x[0] < x[1]).count() as f64 / v.len().max(1) as f64)
        };
        calibrate::report(
            params,
            p,
            &setup.material,
            &|k| profile(&search, &fit_batch, &res, p, k, n_sim_rows),
            &share,
        )
    };
    let calibration = if params.is_empty() {
        None
    } else {
        let c = evaluate(
            &judge_own,
            1,
            "calibration".into(),
            f64::NAN,
            "",
            [fits.cal.value, f64::NAN],
        );
        let p_after = holdout_p(&f, &cal_eval, opt);
        Some(CalibrationReport {
            parameters: with_intervals(&fits.cal, &fits.variants),
            gap_before: c.gap_before,
            gap_after: c.gap_after,
            shrink: c.shrink,
            interval: c.interval,
            excess_shrink: c.excess_shrink,
            excess_interval: c.excess_interval,
            per_observable: c
                .per_observable
                .iter()
                .map(|(k, v)| {
                    (
                        k.clone(),
                        CalibratedObservable {
                            before: v[0],
                            after: v[1],
                            shrink: c.per_observable_shrink[k].clone(),
                        },
                    )
                })
                .collect(),
            p_value: p_after,
            closes_gap: p_after > opt.alpha,
        })
    };
    // The top candidate's intervals where the verdict may name it (the profiles cost simulations).
    if let Some((top, k)) = candidates.first_mut() {
        let nameable = gap.significant && top.shrink >= opt.min_shrink && top.interval[0] > 0.0;
        if !params.is_empty() && nameable {
            top.parameters = with_intervals(&fitted[*k - 2].0.point, &[]);
        }
    }

    // Pairs of the top two effects that shrink the gap.
    let mut pairs = Vec::new();
    let good: Vec<&(Candidate, usize)> = candidates
        .iter()
        .filter(|c| c.0.shrink > 0.0 && c.0.kind == "effect")
        .take(2)
        .collect();
    if opt.pairs && good.len() == 2 && gap.significant {
        let (pa, pb) = (&fitted[good[0].1 - 2].0, &fitted[good[1].1 - 2].0);
        let (Kind::Effect(ea), Kind::Effect(eb)) = (&pa.kind, &pb.kind) else {
            unreachable!("pairs are of effects")
        };
        let (ea, eb) = (*ea, *eb);
        // The second effect added to the first's joint fit, then the first refitted.
        let fit1 = |p: Point, e: Effect| -> Point {
            let [lo, hi] = e.spec().range;
            let mut o = |s: f64| obj(&p.base, &p.fx.with(e, s));
            let found = minimise(&mut o, lo, hi, opt.grid, opt.refine);
            Point {
                fx: p.fx.with(e, found.x),
                value: found.value,
                ..p
            }
        };
        let p = fit1(fit1(pa.point, eb), ea);
        let (sa, sb) = (p.fx.get(ea), p.fx.get(eb));
        let rows = sims.rows_at(&p.base, &p.fx, seed_eval)?;
        let (after, _) = gap_of(&f.holdout, &f.scale, &rows, &f.names);
        let pb = &bootstrap(
            &f,
            &[
                cal_eval.as_slice(),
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

    let remaining = |k: usize, model: &str| {
        let (_, per) = gap_of(&f.holdout, &f.scale, batches[k], &f.names);
        remaining(&f.holdout, &f.names, batches[k], &per, model)
    };
    let verdict = verdict(&VerdictInput {
        gap: &gap,
        calibration: calibration.as_ref(),
        candidates: &candidates,
        confidence,
        rivals,
        opt,
        in_sample: matches!(m, Measured::Summary { .. }),
        remaining: &remaining,
    });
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
        calibration,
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
