//! Which candidate effects data of a given size can identify at all, computed before the self-check
//! counts its successes (so an effect that no statistic of these observables resolves is reported
//! as such, with the figures, rather than counted as a miss or silently left out).
//!
//! Criterion (a lower bound on power from the triangle inequality of W1): let N_k be the scaled W1
//! of observable k between two baseline samples of the diagnosis's sizes (measured n, simulated n)
//! or, as one more k, their joint gap (square root of the energy distance: also a metric),
//! q the (1 - alpha) quantile of max_k N_k (the gap test's critical value) and q90_k the 0.9
//! quantile of N_k. An effect whose pure signal S_k (W1 between the effect and the baseline on the
//! same particles, common random numbers) satisfies S_k >= q + q90_k for some k is detected by the
//! gap test in at least 90 % of trials: the measured statistic is at least S_k - N_k. It is tested
//! at the lower end of the upper half of its range (half its maximum), the target's weakest case.
//! Two detectable effects A, B are *confusable* (B may rank above a hidden A) when B's strength
//! fitted to A's data (at 3/4 of A's range) leaves no observable with D_k >= q + q90_k.

use rand::seq::SliceRandom;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use super::DiagnoseError;
use super::Options;
use super::gap::{Cols, Target, joint, per_observable, scales, total};
use super::measured::observables_of;
use super::search::minimise;
use super::sims::Simulator;
use crate::collisions::CollisionRow;
use crate::effects::Effect;
use crate::report::number::f64_or_nan;
use crate::report::stats::{quantile_sorted, sorted_finite};
use crate::simulation::effects::{Setup, simulate};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Identifiability {
    pub effect: String,
    /// The strength tested for detection (half the range's maximum).
    pub strength: f64,
    /// The observable with the largest margin S_k - (q + q90_k), its signal and threshold.
    pub observable: String,
    #[serde(deserialize_with = "f64_or_nan")]
    pub signal: f64,
    #[serde(deserialize_with = "f64_or_nan")]
    pub threshold: f64,
    pub detectable: bool,
    /// The same margin without the joint gap (the per-observable test alone, its own critical
    /// value): observable, signal, threshold. Shows what the joint statistic adds.
    #[serde(deserialize_with = "marginal_or_nan")]
    pub marginal: (String, f64, f64),
    /// Detectable effects whose best fit to this effect's data the observables cannot reject.
    pub confusable_with: Vec<String>,
    pub reason: String,
}

/// [`Identifiability::marginal`] as written (a NaN as `null`).
fn marginal_or_nan<'de, D: serde::Deserializer<'de>>(d: D) -> Result<(String, f64, f64), D::Error> {
    let (name, signal, threshold) = <(String, Option<f64>, Option<f64>)>::deserialize(d)?;
    Ok((
        name,
        signal.unwrap_or(f64::NAN),
        threshold.unwrap_or(f64::NAN),
    ))
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IdentifiabilityReport {
    pub n_measured: u64,
    pub n_simulated: u64,
    /// The gap test's critical value q (max statistic, level alpha).
    #[serde(deserialize_with = "f64_or_nan")]
    pub critical: f64,
    /// The critical value of the per-observable maximum alone (without the joint gap).
    #[serde(deserialize_with = "f64_or_nan")]
    pub critical_marginal: f64,
    pub effects: Vec<Identifiability>,
}

impl IdentifiabilityReport {
    pub fn get(&self, name: &str) -> Option<&Identifiability> {
        self.effects.iter().find(|e| e.effect == name)
    }
}

fn draws_for(setup: &Setup, opt: &Options, n: u64) -> Result<u64, DiagnoseError> {
    let probe = simulate(setup, &opt.baseline, 0x1d_5eed, 0..400)?;
    let q = probe.iter().filter(|s| s.row.qualified).count();
    let rate = (q.max(1) as f64 / 400.0).max(0.05);
    Ok(((n as f64 / rate).ceil() as u64).max(n))
}

fn scaled(t: &Target, scale: &[f64], rows: &[CollisionRow], names: &[&str]) -> Vec<f64> {
    per_observable(t, scale, &Cols::from_rows(rows, names))
}

/// The name of statistic `k`: an observable, or the joint gap after the last one.
fn stat_name<'a>(names: &[&'a str], k: usize) -> &'a str {
    names.get(k).copied().unwrap_or("joint")
}

/// The identifiability of every candidate of `opt` for `n_meas` measured and `opt.n_sim` simulated
/// qualified impacts.
pub fn identifiability(
    setup: &Setup,
    opt: &Options,
    n_meas: u64,
) -> Result<IdentifiabilityReport, DiagnoseError> {
    let (seed_a, seed_b) = (0x1d_000a, 0x1d_000b);
    let draw_a = draws_for(setup, opt, n_meas)?;
    let draw_b = draws_for(setup, opt, opt.n_sim)?;
    let sim_a = Simulator::new(setup, opt.baseline, draw_a, &[seed_a])?;
    let base_a = sim_a.rows(&opt.baseline, seed_a)?;
    let sim_b = Simulator::new(setup, opt.baseline, draw_b, &[seed_b])?;
    let base_b = sim_b.rows(&opt.baseline, seed_b)?;
    let names = observables_of(&base_a);
    let target = Target::Impacts(Cols::from_rows(base_a.iter(), &names));
    let scale = scales(&target);
    // Null of the gap test: relabel the pooled baseline samples.
    let mut rng = Pcg64::new(u128::from(opt.seed) | (0x1d << 64), 0x1d);
    let mut pool: Vec<CollisionRow> = base_a.iter().chain(base_b.iter()).cloned().collect();
    let mut per_k: Vec<Vec<f64>> = vec![Vec::new(); names.len() + 1];
    let (mut maxes, mut maxes_marginal) = (Vec::new(), Vec::new());
    for _ in 0..opt.perms.max(99) {
        pool.shuffle(&mut rng);
        let (a, b) = pool.split_at(base_a.len());
        let t = Target::Impacts(Cols::from_rows(a, &names));
        let mut per = scaled(&t, &scale, b, &names);
        maxes_marginal.push(per.iter().copied().fold(0.0, f64::max));
        per.push(joint(a, b, &names, &scale));
        maxes.push(per.iter().copied().fold(0.0, f64::max));
        for (k, v) in per.into_iter().enumerate() {
            per_k[k].push(v);
        }
    }
    let critical = quantile_sorted(&sorted_finite(maxes), 1.0 - opt.alpha).unwrap_or(f64::NAN);
    let critical_marginal =
        quantile_sorted(&sorted_finite(maxes_marginal), 1.0 - opt.alpha).unwrap_or(f64::NAN);
    let q90: Vec<f64> = per_k
        .into_iter()
        .map(|v| quantile_sorted(&sorted_finite(v), 0.9).unwrap_or(f64::NAN))
        .collect();
    // The largest margin over the observables of a distance vector.
    let margin = |d: &[f64]| -> (usize, f64) {
        (0..d.len())
            .map(|k| (k, d[k] - (critical + q90[k])))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap_or((0, f64::NEG_INFINITY))
    };
    let mut out = Vec::new();
    for &e in &opt.candidates {
        let s = 0.5 * e.spec().range[1];
        let rows = sim_a.rows(&opt.baseline.with(e, s), seed_a)?;
        let mut d = scaled(&target, &scale, &rows, &names);
        d.push(joint(&base_a, &rows, &names, &scale));
        let (k, m) = margin(&d);
        let (km, _) = (0..names.len())
            .map(|k| (k, d[k] - (critical_marginal + q90[k])))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap_or((0, f64::NEG_INFINITY));
        out.push(Identifiability {
            effect: e.name().into(),
            strength: s,
            observable: stat_name(&names, k).into(),
            signal: d[k],
            threshold: critical + q90[k],
            detectable: m >= 0.0,
            marginal: (names[km].into(), d[km], critical_marginal + q90[km]),
            confusable_with: Vec::new(),
            reason: String::new(),
        });
    }
    // Confusion among the detectable effects: fit each other one to A's data on the same particles
    // (half the particles suffice: with common random numbers the distance is hardly noisy).
    let detectable: Vec<Effect> = opt
        .candidates
        .iter()
        .copied()
        .filter(|e| out.iter().any(|o| o.effect == e.name() && o.detectable))
        .collect();
    let half = Simulator::new(setup, opt.baseline, (draw_a / 2).max(100), &[seed_a])?;
    for (i, &a) in opt.candidates.iter().enumerate() {
        if !out[i].detectable {
            let o = &mut out[i];
            o.reason = format!(
                "not identifiable from these observables: at {} {} its largest signal ({} {:.3} measured SDs) stays below the {:.3} that {} measured and {} simulated impacts resolve with 90 % power",
                o.strength,
                a.spec().unit,
                o.observable,
                o.signal,
                o.threshold,
                n_meas,
                opt.n_sim
            );
            continue;
        }
        let rows_a = half.rows(&opt.baseline.with(a, 0.75 * a.spec().range[1]), seed_a)?;
        let t = Target::Impacts(Cols::from_rows(rows_a.iter(), &names));
        let mut conf = Vec::new();
        for &b in detectable.iter().filter(|&&b| b != a) {
            let [lo, hi] = b.spec().range;
            let mut obj = |s: f64| {
                half.rows(&opt.baseline.with(b, s), seed_a)
                    .map_or(f64::INFINITY, |r| total(&scaled(&t, &scale, &r, &names)))
            };
            let found = minimise(&mut obj, lo, hi, 4, 3);
            let rows_b = half.rows(&opt.baseline.with(b, found.x), seed_a)?;
            let mut d = scaled(&t, &scale, &rows_b, &names);
            d.push(joint(&rows_a, &rows_b, &names, &scale));
            if margin(&d).1 < 0.0 {
                conf.push(b.name().to_string());
            }
        }
        let o = &mut out[i];
        o.reason = if conf.is_empty() {
            format!(
                "identifiable: {} {:.3} >= {:.3} at {} {}; no other detectable effect fits its data",
                o.observable,
                o.signal,
                o.threshold,
                o.strength,
                a.spec().unit
            )
        } else {
            format!(
                "detectable ({} {:.3} >= {:.3}) but confusable with {}: their best fit to its data leaves no observable gap the data resolve",
                o.observable,
                o.signal,
                o.threshold,
                conf.join(", ")
            )
        };
        o.confusable_with = conf;
    }
    Ok(IdentifiabilityReport {
        n_measured: n_meas,
        n_simulated: opt.n_sim,
        critical,
        critical_marginal,
        effects: out,
    })
}
