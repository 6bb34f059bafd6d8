//! The diagnosis itself: baseline gap and where it lies, a fitted strength per candidate on the
//! calibration part, held-out shrink with bootstrap intervals, pairs of the top effects, verdict.
//!
//! Seeds: the searches simulate every strength with one seed (common random numbers); the
//! held-out comparison uses a second, independent seed for the baseline and every fitted effect,
//! so a strength that fitted the first seed's noise gains nothing there.

use std::collections::{BTreeMap, HashMap};
use std::sync::Arc;
use std::time::Instant;

use rand::seq::SliceRandom;
use rand_pcg::Pcg64;
use rayon::prelude::*;

use super::camera::{camera_check, expressible};
use super::gap::{Cols, Target, joint, per_observable, scales, total};
use super::locate::{locate_impacts, locate_summary};
use super::measured::{Measured, Stats, observables_of};
use super::search::minimise;
use super::sims::Simulator;
use super::{Candidate, Diagnosis, GapReport, ObservableGap, Options, Pair, Samples, Verdict};
use crate::collisions::CollisionRow;
use crate::dem::effects::run::{Setup, simulate};
use crate::dem::effects::{Effect, Effects};
use crate::stats::quantile_sorted;

const MIN_ROWS: usize = 20;

/// A fitted candidate: effect, strength, calibration objective [fitted, at 0], held-out batch.
type Fitted = (Effect, f64, [f64; 2], Arc<Vec<CollisionRow>>);

fn rng(seed: u64, purpose: u64) -> Pcg64 {
    Pcg64::new(
        (u128::from(seed) << 64) | 0xd1a9_0000 | u128::from(purpose),
        0x5eed,
    )
}

/// What is compared: the target (calibration and held-out), the names and the scales.
struct Frame {
    names: Vec<&'static str>,
    calib: Target,
    holdout: Target,
    holdout_rows: Vec<CollisionRow>,
    all: Target,
    all_rows: Vec<CollisionRow>,
    scale: Vec<f64>,
    summary: Vec<(String, Stats)>,
    n_meas: usize,
}

fn frame(m: &Measured, opt: &Options) -> Result<Frame, String> {
    match m {
        Measured::Impacts(rows) => {
            let names = observables_of(rows);
            let mut idx: Vec<usize> = (0..rows.len()).collect();
            idx.shuffle(&mut rng(opt.seed, 1));
            let n_hold = ((rows.len() as f64) * opt.holdout.clamp(0.05, 0.95)).round() as usize;
            let hold: Vec<CollisionRow> = idx[..n_hold].iter().map(|&i| rows[i].clone()).collect();
            let cal: Vec<CollisionRow> = idx[n_hold..].iter().map(|&i| rows[i].clone()).collect();
            if hold.len() < MIN_ROWS || cal.len() < MIN_ROWS {
                return Err(format!(
                    "{} impacts are too few to split for a held-out check",
                    rows.len()
                ));
            }
            let all = Target::Impacts(Cols::from_rows(rows, &names));
            Ok(Frame {
                scale: scales(&all),
                calib: Target::Impacts(Cols::from_rows(&cal, &names)),
                holdout: Target::Impacts(Cols::from_rows(&hold, &names)),
                holdout_rows: hold,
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
                all: t,
                all_rows: Vec::new(),
                names,
                summary,
                n_meas: *n,
            })
        }
    }
}

fn gap_of(t: &Target, scale: &[f64], rows: &[CollisionRow], names: &[&str]) -> (f64, Vec<f64>) {
    if rows.len() < MIN_ROWS {
        return (f64::INFINITY, vec![f64::INFINITY; names.len()]);
    }
    let per = per_observable(t, scale, &Cols::from_rows(rows, names));
    (total(&per), per)
}

fn interval(mut v: Vec<f64>, alpha2: f64) -> [f64; 2] {
    v.retain(|x| x.is_finite());
    v.sort_by(f64::total_cmp);
    [
        quantile_sorted(&v, alpha2).unwrap_or(f64::NAN),
        quantile_sorted(&v, 1.0 - alpha2).unwrap_or(f64::NAN),
    ]
}

/// Significance of the total gap and its noise floor.
/// The statistic of the test: the largest per-observable gap (a gap in one observable is not
/// diluted by the others; the permutation null accounts for taking the maximum), together with
/// the joint gap ([`joint`]) in impact mode.
fn max_gap(per: &[f64]) -> f64 {
    per.iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(0.0, f64::max)
}

/// p-value of `observed`, the largest of the per-observable gaps and the joint gap, and the noise
/// floor of the total gap.
fn significance(f: &Frame, base: &[CollisionRow], observed: f64, opt: &Options) -> (f64, f64) {
    let mut r = rng(opt.seed, 2);
    let mut null = Vec::with_capacity(opt.perms);
    let mut null_max = Vec::with_capacity(opt.perms);
    match &f.all {
        Target::Impacts(_) => {
            let mut pool: Vec<CollisionRow> = f.all_rows.iter().chain(base).cloned().collect();
            for _ in 0..opt.perms {
                pool.shuffle(&mut r);
                let (a, b) = pool.split_at(f.all_rows.len());
                let t = Target::Impacts(Cols::from_rows(a, &f.names));
                let (tot, per) = gap_of(&t, &f.scale, b, &f.names);
                null.push(tot);
                null_max.push(max_gap(&per).max(joint(a, b, &f.names, &f.scale)));
            }
        }
        Target::Summary(_) => {
            let own = Cols::from_rows(base, &f.names);
            let stats: Vec<Stats> = (0..f.names.len())
                .map(|k| {
                    let (mean, sd, x50) = own.stats(k).unwrap_or((f64::NAN, f64::NAN, f64::NAN));
                    Stats {
                        mean,
                        cv: sd / mean.abs() * 100.0,
                        x50,
                    }
                })
                .collect();
            let t = Target::Summary(stats);
            for _ in 0..opt.perms {
                let pick: Vec<CollisionRow> = (0..f.n_meas)
                    .map(|_| base[rand::RngExt::random_range(&mut r, 0..base.len())].clone())
                    .collect();
                let (tot, per) = gap_of(&t, &f.scale, &pick, &f.names);
                null.push(tot);
                null_max.push(max_gap(&per));
            }
        }
    }
    let hits = null_max.iter().filter(|&&x| x >= observed).count();
    let floor = null.iter().sum::<f64>() / null.len().max(1) as f64;
    ((1 + hits) as f64 / (1 + null.len()) as f64, floor)
}

/// Bootstrap totals of each simulated sample against the held-out target.
fn bootstrap(f: &Frame, sims: &[&[CollisionRow]], opt: &Options) -> Vec<Vec<f64>> {
    let mut r = rng(opt.seed, 3);
    let mut out: Vec<Vec<f64>> = (0..sims.len())
        .map(|_| Vec::with_capacity(opt.boot))
        .collect();
    for _ in 0..opt.boot {
        match &f.holdout {
            Target::Impacts(_) => {
                let t = Target::Impacts(Cols::resampled(&f.holdout_rows, &f.names, &mut r));
                for (k, s) in sims.iter().enumerate() {
                    out[k].push(gap_of(&t, &f.scale, s, &f.names).0);
                }
            }
            Target::Summary(_) => {
                for (k, s) in sims.iter().enumerate() {
                    let c = Cols::resampled(s, &f.names, &mut r);
                    out[k].push(total(&per_observable(&f.holdout, &f.scale, &c)));
                }
            }
        }
    }
    out
}

/// Diagnose measurement `m` against the model `setup`.
pub fn diagnose(
    setup: &Setup,
    m: &Measured,
    opt: &Options,
) -> Result<(Diagnosis, Samples), String> {
    let t0 = Instant::now();
    let f = frame(m, opt)?;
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
        return Err(format!(
            "the baseline model qualifies only {} of {} simulated impacts",
            base_eval.len(),
            n_draw
        ));
    }
    let (total_all, per_all) = gap_of(&f.all, &f.scale, &base_eval, &f.names);
    // The test statistic: the largest of the per-observable gaps and the joint gap (NaN, so
    // ignored, in summary mode); the permutation null takes the same maximum.
    let joint_all = joint(&f.all_rows, &base_eval, &f.names, &f.scale);
    let (p_total, floor) = significance(&f, &base_eval, max_gap(&per_all).max(joint_all), opt);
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
            },
        );
    }
    let (n_all, n_hold, n_s) = (
        f.n_meas as f64,
        if f.holdout_rows.is_empty() {
            f.n_meas
        } else {
            f.holdout_rows.len()
        } as f64,
        base_eval.len() as f64,
    );
    let holdout_floor = floor * ((1.0 / n_hold + 1.0 / n_s) / (1.0 / n_all + 1.0 / n_s)).sqrt();
    let gap = GapReport {
        total: total_all,
        per_observable,
        joint: Some(joint_all).filter(|x| x.is_finite()),
        p_value: p_total,
        significant: p_total <= opt.alpha,
        noise_floor: floor,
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
            Ok((e, s, cal, sims.rows(&base_fx.with(e, s), seed_eval)?))
        })
        .collect::<Result<_, String>>()?;
    let batches: Vec<&[CollisionRow]> = std::iter::once(base_eval.as_slice())
        .chain(fitted.iter().map(|x| x.3.as_slice()))
        .collect();
    let boots = bootstrap(&f, &batches, opt);
    let shrink_b = |k: usize| -> Vec<f64> {
        boots[0]
            .iter()
            .zip(&boots[k])
            .map(|(b, a)| 1.0 - a / b)
            .collect()
    };
    let a2 = 0.05;
    let mut candidates: Vec<(Candidate, usize)> = fitted
        .iter()
        .enumerate()
        .map(|(i, (e, s, cal, rows))| {
            let (after, after_per) = gap_of(&f.holdout, &f.scale, rows, &f.names);
            let per = f
                .names
                .iter()
                .enumerate()
                .map(|(k, n)| (n.to_string(), [before_per[k], after_per[k]]))
                .collect();
            let c = Candidate {
                effect: e.name().into(),
                strength: *s,
                unit: e.spec().unit.into(),
                gap_before: before,
                gap_after: after,
                shrink: 1.0 - after / before,
                excess_shrink: (before - after) / (before - holdout_floor),
                interval: interval(shrink_b(i + 1), a2),
                per_observable: per,
                calibration: *cal,
            };
            (c, i + 1)
        })
        .collect();
    candidates.sort_by(|a, b| b.0.shrink.total_cmp(&a.0.shrink));
    // Rank confidence of the top candidate: share of resamples where it shrinks most.
    let confidence = candidates.first().map_or(0.0, |(_, top)| {
        let wins = (0..opt.boot)
            .filter(|&b| {
                let s = |k: usize| 1.0 - boots[k][b] / boots[0][b];
                candidates.iter().all(|(_, k)| s(*top) >= s(*k))
            })
            .count();
        wins as f64 / opt.boot.max(1) as f64
    });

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
        let pb = bootstrap(
            &f,
            &[
                base_eval.as_slice(),
                rows.as_slice(),
                batches[good[0].1],
                batches[good[1].1],
            ],
            opt,
        );
        let sh =
            |k: usize| -> Vec<f64> { pb[0].iter().zip(&pb[k]).map(|(b, a)| 1.0 - a / b).collect() };
        let gain: Vec<f64> = (0..opt.boot)
            .map(|b| sh(1)[b] - sh(2)[b].max(sh(3)[b]))
            .collect();
        let shrink = 1.0 - after / before;
        pairs.push(Pair {
            effects: [ea.name().into(), eb.name().into()],
            strengths: [sa, sb],
            gap_after: after,
            shrink,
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
            confidence: 1.0 - p_total,
            reason: format!("no significant gap (p = {p_total:.3} > {})", opt.alpha),
        }
    } else {
        match candidates.first() {
            Some((c, _)) if c.shrink >= opt.min_shrink && c.interval[0] > 0.0 => Verdict {
                effect: c.effect.clone(),
                strength: Some(c.strength),
                shrink: Some(c.shrink),
                confidence,
                reason: format!(
                    "significant gap (p = {p_total:.3}); {} at {:.4} {} shrinks the held-out gap by {:.0} % [{:.0}, {:.0}]",
                    c.effect,
                    c.strength,
                    c.unit,
                    100.0 * c.shrink,
                    100.0 * c.interval[0],
                    100.0 * c.interval[1]
                ),
            },
            best => Verdict {
                effect: "unexplained".into(),
                strength: None,
                shrink: best.map(|c| c.0.shrink),
                confidence,
                reason: format!(
                    "significant gap (p = {p_total:.3}) that no candidate shrinks by {:.0} % with an interval above 0",
                    100.0 * opt.min_shrink
                ),
            },
        }
    };
    let camera = match opt.camera {
        None => None,
        Some(n) => {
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
                setup, &base_fx, best, &skipped, &f.holdout, &f.scale, &f.names, seed_eval, n,
            )?)
        }
    };
    let best_rows = candidates
        .first()
        .map(|c| batches[c.1].to_vec())
        .unwrap_or_default();
    let mut notes = Vec::new();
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
        holdout_n: if f.holdout_rows.is_empty() {
            f.n_meas
        } else {
            f.holdout_rows.len()
        },
        gap,
        where_,
        candidates: candidates.into_iter().map(|c| c.0).collect(),
        pairs,
        verdict,
        camera,
        seconds: t0.elapsed().as_secs_f64(),
    };
    Ok((d, samples))
}
