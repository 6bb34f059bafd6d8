//! Proof on withheld effects: "measured" data are simulated with a hidden effect at a random
//! strength (or with none), with seeds the diagnosis never sees, and the diagnosis runs blind.
//! Before the trials, [`identifiability`] says which candidates these observables and sample sizes
//! can identify at all; the target shares are given over all trials and over the trials of
//! identifiable effects (where a confusable partner ranking first counts as the class found), and
//! both are printed.
//!
//! Trial t depends only on (seed, t) ([`plan_trial`]), so the trials shard like a DEM batch
//! ([`run_trials`] over a range of trial indices) and [`summarise`] joins any set of them into
//! the same summary: `analyse merge` of the shards' `selfcheck.json` writes the unsharded file
//! but for `seconds` (the shards' sum) and the provenance's command and `out`.
//!
//! With a perturbed base (the default) reality is not the model: each trial first draws its
//! hidden base ([`hidden_base`], from the seed and the trial's index alone), and the diagnosis,
//! which never sees it, calibrates its own base.

mod hidden_base;
mod merge;

pub use hidden_base::{BaseDraw, HiddenBase, coverage};
pub use merge::merge;

use std::collections::BTreeMap;

use std::path::Path;

use rand::RngExt;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use super::identify::{IdentifiabilityReport, identifiability};
use super::measured::Measured;
use super::run::diagnose;
use super::{Calibrated, DiagnoseError, Options, TruthBase};
use crate::effects::Effect;
use crate::file_error::FileError;
use crate::report::number::f64_or_nan;
use crate::report::provenance::Provenance;
use crate::simulation::effects::{Setup, qualified_rows, simulate};
use crate::simulation::output::Shard;

/// The file `analyse diagnose --self-check --out DIR` writes (and `analyse merge` joins).
pub const SELF_CHECK_FILE: &str = "selfcheck.json";

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Trial {
    /// The trial's index (0-based) among all trials of the self-check.
    pub index: usize,
    pub hidden: String,
    pub strength: f64,
    /// Strength in the upper half of the effect's range.
    pub upper_half: bool,
    pub verdict: String,
    /// The candidate ranked first.
    pub top: String,
    /// The hidden effect is detectable at these sizes (see `identifiability`); `none` counts as such.
    pub identifiable: bool,
    /// The top candidate is the hidden effect or one it is confusable with.
    pub class_first: bool,
    /// Rank (1 = best) of the hidden effect among the candidates.
    pub rank: Option<usize>,
    /// The verdict's rivals: candidates the held-out data hardly separate from its effect.
    pub rivals: Vec<String>,
    pub fitted: Option<f64>,
    /// Held-out shrink of the hidden effect's candidate, of the total gap and of its part above
    /// the noise floor.
    pub shrink: Option<f64>,
    pub excess_shrink: Option<f64>,
    /// The same for the hidden effect at its true strength: what any diagnosis could reach.
    pub truth_shrink: Option<f64>,
    pub truth_excess_shrink: Option<f64>,
    #[serde(deserialize_with = "f64_or_nan")]
    pub p_value: f64,
    /// The hidden base (perturbed self-check) and, per calibrated parameter, whether the
    /// diagnosis's interval (or chosen variant) contains it.
    pub base: String,
    pub base_covered: BTreeMap<String, bool>,
    /// The verdict's model's calibration as reported (what moved).
    pub calibration: Vec<Calibrated>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SelfCheck {
    /// How the self-check was run (`report::provenance`); set by `analyse`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub provenance: Option<Provenance>,
    /// Trials of the whole self-check (all shards).
    pub planned_trials: usize,
    /// The slice of the trials this file holds (absent: all of them).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
    /// The significance level of the shrink medians' trials.
    pub alpha: f64,
    /// `perturbed` (each trial's hidden base drawn, [`hidden_base`]) or `fixed` (the closed world).
    pub base: String,
    pub identifiability: IdentifiabilityReport,
    pub trials: Vec<Trial>,
    /// hidden -> verdict -> count.
    pub confusion: BTreeMap<String, BTreeMap<String, usize>>,
    /// Upper-half trials whose hidden effect ranked first.
    pub ranked_first_upper: f64,
    /// Upper-half trials whose hidden effect ranked first or is a rival the verdict names (the
    /// data themselves say they do not separate the two).
    pub first_or_rival_upper: f64,
    /// Effect trials whose verdict names the hidden effect.
    pub identified: f64,
    /// No-effect trials with verdict `none`.
    pub none_correct: f64,
    /// Median held-out shrink of the hidden effect over effect trials with a significant gap
    /// (total gap, and the part above the noise floor).
    pub median_shrink: f64,
    pub median_excess_shrink: f64,
    /// The same for the hidden effect at its true strength (the ceiling of the fitted ones).
    pub median_truth_shrink: f64,
    pub median_truth_excess_shrink: f64,
    /// The same over the trials of identifiable effects: ranked first (the hidden effect itself,
    /// and its class: it or a confusable partner), identified, median shrinks.
    pub identifiable: Shares,
    /// Trials whose calibrated parameters all contain the hidden base (their intervals, or the
    /// chosen variant), and the same per parameter.
    pub base_covered: f64,
    pub base_covered_per: BTreeMap<String, f64>,
    pub seconds: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Shares {
    pub effects: Vec<String>,
    pub upper_trials: usize,
    pub ranked_first_upper: f64,
    pub class_first_upper: f64,
    pub identified: f64,
    pub median_shrink: f64,
    pub median_excess_shrink: f64,
    pub median_truth_shrink: f64,
}

/// The one-line summary `analyse diagnose --self-check` prints last, as JSON: the shares of
/// [`SelfCheck`] without the trials and the identifiability report. The keys are in alphabetical
/// order (also inside `identifiable`), as the line has always been printed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary<'a> {
    pub first_or_rival_upper: f64,
    #[serde(serialize_with = "keys_sorted")]
    pub identifiable: &'a Shares,
    pub identified: f64,
    pub median_excess_shrink: f64,
    pub median_shrink: f64,
    pub median_truth_excess_shrink: f64,
    pub median_truth_shrink: f64,
    pub none_correct: f64,
    pub ranked_first_upper: f64,
    pub seconds: f64,
    /// Trials run.
    pub trials: usize,
}

impl SelfCheck {
    pub fn summary(&self) -> Summary<'_> {
        Summary {
            first_or_rival_upper: self.first_or_rival_upper,
            identifiable: &self.identifiable,
            identified: self.identified,
            median_excess_shrink: self.median_excess_shrink,
            median_shrink: self.median_shrink,
            median_truth_excess_shrink: self.median_truth_excess_shrink,
            median_truth_shrink: self.median_truth_shrink,
            none_correct: self.none_correct,
            ranked_first_upper: self.ranked_first_upper,
            seconds: self.seconds,
            trials: self.trials.len(),
        }
    }
}

/// `value` with its keys in alphabetical order (through serde_json's map).
fn keys_sorted<S: serde::Serializer, T: Serialize>(value: &T, s: S) -> Result<S::Ok, S::Error> {
    serde_json::to_value(value)
        .map_err(serde::ser::Error::custom)?
        .serialize(s)
}

fn share(v: impl Iterator<Item = bool>) -> f64 {
    let (mut n, mut k) = (0usize, 0usize);
    for b in v {
        n += 1;
        k += usize::from(b);
    }
    if n == 0 {
        f64::NAN
    } else {
        k as f64 / n as f64
    }
}

/// What every trial shares, from the set-up, the options and the seed alone: the
/// identifiability report, the impacts drawn per trial and how trials are planned.
#[derive(Clone, Debug)]
pub struct Prepared {
    pub identifiability: IdentifiabilityReport,
    n_draw: u64,
    pub planner: Planner,
}

/// How trials are planned: the hidden effects' pool, the rotation's offset (from the seed) and
/// how the hidden base is drawn.
#[derive(Clone, Debug)]
pub struct Planner {
    pool: Vec<Effect>,
    offset: usize,
    draw: BaseDraw,
}

impl Planner {
    pub fn new(opt: &Options, pool: Vec<Effect>, draw: BaseDraw) -> Self {
        let mut rng = Pcg64::new(u128::from(opt.seed) | (0x5e1f << 64), 0xc4ec);
        let offset = rng.random_range(0..=pool.len());
        Self { pool, offset, draw }
    }
}

/// Trial t's hidden effect (None: no effect) at its strength, and the seeds of its measured data
/// and of its diagnosis: a function of (seed, t) only.
#[derive(Clone, Debug, PartialEq)]
pub struct TrialPlan {
    pub index: usize,
    pub hidden: Option<Effect>,
    pub strength: f64,
    pub measured_seed: u64,
    pub diagnosis_seed: u64,
    pub base: HiddenBase,
}

/// The shared part of a self-check whose hidden effects are all candidates, or with
/// `identifiable_only` those the identifiability check finds detectable (every candidate is
/// still offered to the diagnosis); measured impacts `n_meas`.
pub fn prepare(
    setup: &Setup,
    opt: &Options,
    n_meas: u64,
    identifiable_only: bool,
    draw: &BaseDraw,
) -> Result<Prepared, DiagnoseError> {
    opt.check()?;
    let ident = identifiability(setup, opt, n_meas)?;
    let pool: Vec<Effect> = opt
        .candidates
        .iter()
        .copied()
        .filter(|e| !identifiable_only || ident.get(e.name()).is_some_and(|i| i.detectable))
        .collect();
    // n_meas counts qualified impacts, as a measurement reports them.
    let probe = qualified_rows(&simulate(setup, &opt.baseline, 0x0bad_5eed, 0..500)?);
    let rate = (probe.len().max(1) as f64 / 500.0).max(0.05);
    let n_draw = ((n_meas as f64 / rate).ceil() as u64).max(n_meas);
    Ok(Prepared {
        identifiability: ident,
        n_draw,
        planner: Planner::new(opt, pool, draw.clone()),
    })
}

/// Trial t hides effect (t + offset) mod (k + 1) of the k in the pool, where index k means no
/// effect, at a strength uniform over the effect's range, and on its hidden base, both drawn
/// from trial t's own generator.
pub fn plan_trial(setup: &Setup, plan: &Planner, opt: &Options, t: usize) -> TrialPlan {
    let k = plan.pool.len();
    let hidden: Option<Effect> = plan.pool.get((t + plan.offset) % (k + 1)).copied();
    let mut rng = Pcg64::new(
        u128::from(opt.seed) | (0x5e1f << 64),
        0xc4ec ^ ((t as u128 + 1) << 64),
    );
    let strength = hidden.map_or(0.0, |e| {
        let [lo, hi] = e.spec().range;
        lo + (hi - lo) * rng.random::<f64>()
    });
    let base = HiddenBase::draw(setup, &plan.draw, &mut rng);
    TrialPlan {
        index: t,
        hidden,
        strength,
        measured_seed: 0x00ff_0000_0000 + opt.seed * 1000 + t as u64,
        diagnosis_seed: opt.seed.wrapping_add(7919 * (t as u64 + 1)),
        base,
    }
}

/// One blind diagnosis: the measured data simulated by `plan`, the diagnosis never told.
pub fn run_trial(
    setup: &Setup,
    opt: &Options,
    prep: &Prepared,
    plan: &TrialPlan,
) -> Result<Trial, DiagnoseError> {
    let ident = &prep.identifiability;
    let (hidden, strength) = (plan.hidden, plan.strength);
    let fx = hidden.map_or(opt.baseline, |e| opt.baseline.with(e, strength));
    let shape = plan.base.shape(setup, &prep.planner.draw)?;
    let hidden_setup = Setup {
        material: plan.base.material,
        shape: shape.clone().unwrap_or_else(|| setup.shape.clone()),
        ..setup.clone()
    };
    let perturbed = plan.base.material != setup.material || shape.is_some();
    let rows = qualified_rows(&simulate(
        &hidden_setup,
        &fx,
        plan.measured_seed,
        0..prep.n_draw,
    )?);
    let dopt = Options {
        seed: plan.diagnosis_seed,
        truth: (hidden.is_some() || perturbed).then_some(fx),
        truth_base: perturbed.then_some(TruthBase {
            material: plan.base.material,
            shape,
        }),
        ..opt.clone()
    };
    let (d, _) = diagnose(setup, &Measured::Impacts(rows), &dopt)?;
    let name = hidden.map_or("none", |e| e.name());
    let pos = d.candidates.iter().position(|c| c.effect == name);
    let top = d
        .candidates
        .first()
        .map_or(String::new(), |c| c.effect.clone());
    let id = ident.get(name);
    Ok(Trial {
        index: plan.index,
        hidden: name.into(),
        strength,
        upper_half: hidden.is_some_and(|e| strength >= 0.5 * e.spec().range[1]),
        verdict: d.verdict.effect.clone(),
        identifiable: hidden.is_none() || id.is_some_and(|i| i.detectable),
        class_first: top == name || id.is_some_and(|i| i.confusable_with.contains(&top)),
        top,
        rank: pos.map(|p| p + 1),
        rivals: d.verdict.rivals.iter().map(|r| r.effect.clone()).collect(),
        fitted: pos.map(|p| d.candidates[p].strength),
        shrink: pos.map(|p| d.candidates[p].shrink),
        excess_shrink: pos.map(|p| d.candidates[p].excess_shrink),
        truth_shrink: d.truth.as_ref().map(|c| c.shrink),
        truth_excess_shrink: d.truth.as_ref().map(|c| c.excess_shrink),
        p_value: d.gap.p_value,
        base: plan.base.label(&setup.material),
        base_covered: coverage(&d, &plan.base.material),
        calibration: d.verdict.calibration.clone(),
    })
}

/// The trials of indices `range`, in order; `done(t)` after each.
pub fn run_trials(
    setup: &Setup,
    opt: &Options,
    prep: &Prepared,
    range: std::ops::Range<usize>,
    done: &dyn Fn(&Trial),
) -> Result<Vec<Trial>, DiagnoseError> {
    range
        .map(|t| {
            let trial = run_trial(setup, opt, prep, &plan_trial(setup, &prep.planner, opt, t))?;
            done(&trial);
            Ok(trial)
        })
        .collect()
}

/// Run `trials` blind diagnoses (see [`prepare`] and [`plan_trial`]); measured impacts `n_meas`.
pub fn self_check(
    setup: &Setup,
    opt: &Options,
    trials: usize,
    n_meas: u64,
    identifiable_only: bool,
    draw: &BaseDraw,
) -> Result<SelfCheck, DiagnoseError> {
    let t0 = std::time::Instant::now();
    let prep = prepare(setup, opt, n_meas, identifiable_only, draw)?;
    let out = run_trials(setup, opt, &prep, 0..trials, &|_| {})?;
    let mut s = summarise(
        prep.identifiability,
        out,
        trials,
        None,
        opt.alpha,
        draw.name().into(),
    );
    s.seconds = t0.elapsed().as_secs_f64();
    Ok(s)
}

/// The self-check of `trials` (of `planned` in all, `shard` the slice they are), with the
/// identifiability report `ident`, the level `alpha` of the shrink medians and the hidden bases'
/// draw `base` (its name); `seconds` is 0 (the caller sets it).
pub fn summarise(
    ident: IdentifiabilityReport,
    out: Vec<Trial>,
    planned: usize,
    shard: Option<Shard>,
    alpha: f64,
    base: String,
) -> SelfCheck {
    let mut confusion: BTreeMap<String, BTreeMap<String, usize>> = BTreeMap::new();
    for t in &out {
        *confusion
            .entry(t.hidden.clone())
            .or_default()
            .entry(t.verdict.clone())
            .or_default() += 1;
    }
    let effect_trials = || out.iter().filter(|t| t.hidden != "none");
    let id_upper = || out.iter().filter(|t| t.upper_half && t.identifiable);
    let median = |f: fn(&Trial) -> Option<f64>, only_identifiable: bool| {
        let mut v: Vec<f64> = effect_trials()
            .filter(|t| t.p_value <= alpha && (t.identifiable || !only_identifiable))
            .filter_map(f)
            .filter(|s| s.is_finite())
            .collect();
        v.sort_by(f64::total_cmp);
        crate::report::stats::quantile_sorted(&v, 0.5).unwrap_or(f64::NAN)
    };
    let mut per_param: BTreeMap<String, Vec<bool>> = BTreeMap::new();
    for t in &out {
        for (k, v) in &t.base_covered {
            per_param.entry(k.clone()).or_default().push(*v);
        }
    }
    SelfCheck {
        provenance: None,
        planned_trials: planned,
        shard,
        alpha,
        base,
        base_covered: share(
            out.iter()
                .filter(|t| !t.base_covered.is_empty())
                .map(|t| t.base_covered.values().all(|&v| v)),
        ),
        base_covered_per: per_param
            .into_iter()
            .map(|(k, v)| (k, share(v.into_iter())))
            .collect(),
        ranked_first_upper: share(
            out.iter()
                .filter(|t| t.upper_half)
                .map(|t| t.rank == Some(1)),
        ),
        first_or_rival_upper: share(
            out.iter()
                .filter(|t| t.upper_half)
                .map(|t| t.rank == Some(1) || t.rivals.contains(&t.hidden)),
        ),
        identified: share(effect_trials().map(|t| t.verdict == t.hidden)),
        none_correct: share(
            out.iter()
                .filter(|t| t.hidden == "none")
                .map(|t| t.verdict == "none"),
        ),
        median_shrink: median(|t| t.shrink, false),
        median_excess_shrink: median(|t| t.excess_shrink, false),
        median_truth_shrink: median(|t| t.truth_shrink, false),
        median_truth_excess_shrink: median(|t| t.truth_excess_shrink, false),
        identifiable: Shares {
            effects: ident
                .effects
                .iter()
                .filter(|i| i.detectable)
                .map(|i| i.effect.clone())
                .collect(),
            upper_trials: id_upper().count(),
            ranked_first_upper: share(id_upper().map(|t| t.rank == Some(1))),
            class_first_upper: share(id_upper().map(|t| t.class_first)),
            identified: share(
                effect_trials()
                    .filter(|t| t.identifiable)
                    .map(|t| t.verdict == t.hidden),
            ),
            median_shrink: median(|t| t.shrink, true),
            median_excess_shrink: median(|t| t.excess_shrink, true),
            median_truth_shrink: median(|t| t.truth_shrink, true),
        },
        identifiability: ident,
        confusion,
        trials: out,
        seconds: 0.0,
    }
}

impl SelfCheck {
    /// Write as `path` (pretty JSON).
    pub fn write(&self, path: &Path) -> Result<(), DiagnoseError> {
        let text = serde_json::to_string_pretty(self).map_err(FileError::json(path))?;
        std::fs::write(path, text).map_err(FileError::io(path))?;
        Ok(())
    }
}

/// The confusion matrix as text (rows hidden, columns verdict).
pub fn confusion_text(s: &SelfCheck) -> String {
    let mut cols: Vec<String> = s
        .confusion
        .values()
        .flat_map(|m| m.keys().cloned())
        .collect();
    cols.sort();
    cols.dedup();
    // Every column as wide as its name (a verdict is never cut).
    let w = cols.iter().map(String::len).max().unwrap_or(0).max(10);
    let mut out = format!("{:>20} |", "hidden \\ verdict");
    for c in &cols {
        out += &format!(" {c:>w$}");
    }
    out.push('\n');
    for (h, m) in &s.confusion {
        out += &format!("{h:>20} |");
        for c in &cols {
            out += &format!(" {:>w$}", m.get(c).copied().unwrap_or(0));
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The summary line as `analyse diagnose --self-check` built it by hand before [`Summary`].
    fn by_hand(s: &SelfCheck) -> String {
        serde_json::to_string(&serde_json::json!({
            "trials": s.trials.len(), "ranked_first_upper": s.ranked_first_upper,
            "first_or_rival_upper": s.first_or_rival_upper, "identified": s.identified,
            "none_correct": s.none_correct, "median_shrink": s.median_shrink,
            "median_excess_shrink": s.median_excess_shrink,
            "median_truth_shrink": s.median_truth_shrink,
            "median_truth_excess_shrink": s.median_truth_excess_shrink,
            "identifiable": s.identifiable, "seconds": s.seconds
        }))
        .unwrap()
    }

    #[test]
    fn summary_line_is_the_hand_built_one() {
        let s = SelfCheck {
            provenance: None,
            planned_trials: 0,
            shard: None,
            alpha: 0.05,
            base: "fixed".into(),
            base_covered: f64::NAN,
            base_covered_per: BTreeMap::new(),
            identifiability: IdentifiabilityReport {
                n_measured: 300,
                n_simulated: 300,
                critical: 0.1,
                critical_marginal: 0.08,
                effects: Vec::new(),
            },
            trials: Vec::new(),
            confusion: BTreeMap::new(),
            ranked_first_upper: f64::NAN,
            first_or_rival_upper: 0.25,
            identified: 0.5,
            none_correct: 1.0,
            median_shrink: 0.291_215_019_648_438_16,
            median_excess_shrink: 0.83,
            median_truth_shrink: 0.28,
            median_truth_excess_shrink: 0.77,
            identifiable: Shares {
                effects: vec!["drag".into(), "lens".into()],
                upper_trials: 0,
                ranked_first_upper: f64::NAN,
                class_first_upper: 0.5,
                identified: 0.5,
                median_shrink: 0.29,
                median_excess_shrink: 0.82,
                median_truth_shrink: 0.27,
            },
            seconds: 12.442_086_986,
        };
        let line = serde_json::to_string(&s.summary()).unwrap();
        assert_eq!(line, by_hand(&s));
        assert!(line.starts_with(r#"{"first_or_rival_upper":0.25,"identifiable":{"class_first_upper":0.5,"effects":["drag","lens"],"#));
        assert!(line.contains(r#""ranked_first_upper":null"#));
    }
}
