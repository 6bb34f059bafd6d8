//! Proof on withheld effects: "measured" data are simulated with a hidden effect at a random
//! strength (or with none), with seeds the diagnosis never sees, and the diagnosis runs blind.
//! Before the trials, [`identifiability`] says which candidates these observables and sample sizes
//! can identify at all; the target shares are given over all trials and over the trials of
//! identifiable effects (where a confusable partner ranking first counts as the class found), and
//! both are printed.
//!
//! With a perturbed base (the default) reality is not the model: each trial first draws its hidden
//! base ([`plan_trial`], from the seed and the trial's index alone) — the normal-force variant
//! (each of the three with probability 1/3), the input COR and the friction off the set-up's by
//! uniform draws within +-0.04 and +-0.1, the damping mass `member` with probability 1/4, and for a
//! built-in multi-sphere shape with probability 1/3 another clustering of its silhouette (fill
//! uniform in [0.5, 0.7] instead of 0.6; a superquadric: blockiness uniform in [2, 3]) — and the
//! diagnosis, which never sees it, calibrates its own base.

use std::collections::BTreeMap;

use rand::RngExt;
use rand_pcg::Pcg64;
use serde::Serialize;

use super::identify::{IdentifiabilityReport, identifiability};
use super::measured::Measured;
use super::run::diagnose;
use super::{Calibrated, DiagnoseError, Diagnosis, Options, Param, TruthBase, Value};
use crate::dem::material::{ContactMaterial, DampingMass, NormalForce};
use crate::dem::shape::{ClumpMass, Shape, Superquadric};
use crate::effects::Effect;
use crate::simulation::effects::{Setup, qualified_rows, simulate};

/// How a self-check trial's hidden base is drawn.
#[derive(Clone, Debug, PartialEq)]
pub enum BaseDraw {
    /// The diagnosis's own base (the closed world).
    Fixed,
    /// Perturbed (module docs); `builtin` names a built-in multi-sphere shape whose silhouette can
    /// be clustered again.
    Perturbed {
        builtin: Option<String>,
        clump_mass: ClumpMass,
    },
}

/// What trial t hides: an effect (or none) at a strength, on a base.
#[derive(Clone, Debug, PartialEq)]
pub struct TrialPlan {
    pub hidden: Option<Effect>,
    pub strength: f64,
    pub material: ContactMaterial,
    /// Another clustering's fill (built-in multi-sphere) or the blockiness (superquadric).
    pub fill: Option<f64>,
    pub blockiness: Option<f64>,
}

impl TrialPlan {
    /// The hidden base in words.
    pub fn base_label(&self, own: &ContactMaterial) -> String {
        let m = &self.material;
        let mut s = format!(
            "{} cor {:.3} friction {:.3}",
            m.normal_force.name(),
            m.cor,
            m.friction
        );
        if m.damping_mass != own.damping_mass {
            s += &format!(" damping-mass {}", m.damping_mass.name());
        }
        if let Some(f) = self.fill {
            s += &format!(" fill {f:.3}");
        }
        if let Some(n) = self.blockiness {
            s += &format!(" blockiness {n:.2}");
        }
        s
    }
}

/// The plan of trial `t` from the seed and `t` alone (so trials can run apart): the hidden effect
/// of slot (t + offset) mod (k + 1) of `pool` (k: none), the offset drawn from the seed; the
/// strength uniform over the effect's range and the base (module docs) from the trial's own stream.
pub fn plan_trial(
    setup: &Setup,
    opt: &Options,
    pool: &[Effect],
    draw: &BaseDraw,
    t: usize,
) -> TrialPlan {
    let k = pool.len();
    let offset = Pcg64::new(u128::from(opt.seed) | (0x5e1f << 64), 0xc4ec).random_range(0..=k);
    let mut rng = Pcg64::new(
        u128::from(opt.seed) | (0x5e1f << 64) | (u128::from(t as u64 + 1) << 80),
        0x7121,
    );
    let hidden: Option<Effect> = pool.get((t + offset) % (k + 1)).copied();
    let strength = hidden.map_or(0.0, |e| {
        let [lo, hi] = e.spec().range;
        lo + (hi - lo) * rng.random::<f64>()
    });
    let mut material = setup.material;
    let (mut fill, mut blockiness) = (None, None);
    if let BaseDraw::Perturbed { builtin, .. } = draw {
        material.normal_force = [
            NormalForce::Tensile,
            NormalForce::Clamped,
            NormalForce::ClampedCorrected,
        ][rng.random_range(0..3)];
        material.cor = (material.cor + rng.random_range(-0.04..=0.04)).clamp(0.05, 1.0);
        material.friction = (material.friction + rng.random_range(-0.1..=0.1)).max(0.0);
        if rng.random::<f64>() < 0.25 {
            material.damping_mass = match material.damping_mass {
                DampingMass::Body => DampingMass::Member,
                DampingMass::Member => DampingMass::Body,
            };
        }
        let other_shape = rng.random::<f64>() < 1.0 / 3.0;
        let x = rng.random::<f64>();
        match &setup.shape {
            Shape::Clump(_) if other_shape && builtin.is_some() => fill = Some(0.5 + 0.2 * x),
            Shape::Superquadric(_) if other_shape => blockiness = Some(2.0 + x),
            _ => {}
        }
    }
    TrialPlan {
        hidden,
        strength,
        material,
        fill,
        blockiness,
    }
}

/// The hidden base's shape, when not the set-up's.
fn plan_shape(
    setup: &Setup,
    plan: &TrialPlan,
    draw: &BaseDraw,
) -> Result<Option<Shape>, DiagnoseError> {
    let bad = |e: String| DiagnoseError::Options(format!("self-check base: {e}"));
    match (&setup.shape, draw, plan.fill, plan.blockiness) {
        (
            Shape::Clump(_),
            BaseDraw::Perturbed {
                builtin: Some(name),
                clump_mass,
            },
            Some(fill),
            _,
        ) => crate::particle::resolve::reclustered(name, fill, *clump_mass)
            .map(Some)
            .map_err(|e| bad(e.to_string())),
        (Shape::Superquadric(q), _, _, Some(n)) => Superquadric::new(q.a, q.b, q.c, n, n)
            .map(|q| Some(Shape::Superquadric(q)))
            .map_err(|e| bad(e.to_string())),
        _ => Ok(None),
    }
}

/// Whether each calibrated parameter of the diagnosis's model (the named candidate's joint fit,
/// else the calibrated base) contains the hidden value: continuous ones within their interval,
/// variants equal.
fn coverage(d: &Diagnosis, hidden: &ContactMaterial) -> BTreeMap<String, bool> {
    let named = d
        .candidates
        .first()
        .filter(|c| c.effect == d.verdict.effect && !c.parameters.is_empty());
    let params: Vec<Calibrated> = match (named, &d.calibration) {
        (Some(c), _) => c.parameters.clone(),
        (None, Some(cal)) => cal.parameters.clone(),
        (None, None) => Vec::new(),
    };
    params
        .iter()
        .filter_map(|c| {
            let p = Param::from_name(&c.parameter)?;
            let inside = match (p.value(hidden), &c.value, c.interval) {
                (Value::Number(h), _, Some([lo, hi])) => lo <= h && h <= hi,
                (Value::Name(h), Value::Name(v), _) => h == *v,
                _ => false,
            };
            Some((c.parameter.clone(), inside))
        })
        .collect()
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Trial {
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
    /// `perturbed` (each trial's hidden base drawn, module docs) or `fixed` (the closed world).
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

/// Run `trials` blind diagnoses: trial t hides effect (t + offset) mod (k + 1) of the k hidden
/// ones, where index k means no effect, at a strength uniform over the effect's range; measured
/// impacts `n_meas`. The hidden effects are all candidates, or with `identifiable_only` those the
/// identifiability check finds detectable (every candidate is still offered to the diagnosis).
pub fn self_check(
    setup: &Setup,
    opt: &Options,
    trials: usize,
    n_meas: u64,
    identifiable_only: bool,
    draw: &BaseDraw,
) -> Result<SelfCheck, DiagnoseError> {
    let t0 = std::time::Instant::now();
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
    let mut out = Vec::new();
    for t in 0..trials {
        let plan = plan_trial(setup, opt, &pool, draw, t);
        let (hidden, strength) = (plan.hidden, plan.strength);
        let fx = hidden.map_or(opt.baseline, |e| opt.baseline.with(e, strength));
        let shape = plan_shape(setup, &plan, draw)?;
        let hidden_setup = Setup {
            material: plan.material,
            shape: shape.clone().unwrap_or_else(|| setup.shape.clone()),
            ..setup.clone()
        };
        let perturbed = plan.material != setup.material || shape.is_some();
        let meas_seed = 0x00ff_0000_0000 + opt.seed * 1000 + t as u64;
        let rows = qualified_rows(&simulate(&hidden_setup, &fx, meas_seed, 0..n_draw)?);
        let dopt = Options {
            seed: opt.seed.wrapping_add(7919 * (t as u64 + 1)),
            truth: (hidden.is_some() || perturbed).then_some(fx),
            truth_base: perturbed.then_some(TruthBase {
                material: plan.material,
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
        out.push(Trial {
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
            base: plan.base_label(&setup.material),
            base_covered: coverage(&d, &plan.material),
            calibration: d.verdict.calibration.clone(),
        });
    }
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
            .filter(|t| t.p_value <= opt.alpha && (t.identifiable || !only_identifiable))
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
    Ok(SelfCheck {
        base: match draw {
            BaseDraw::Fixed => "fixed",
            BaseDraw::Perturbed { .. } => "perturbed",
        }
        .into(),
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
        seconds: t0.elapsed().as_secs_f64(),
    })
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
    let mut out = format!("{:>20} |", "hidden \\ verdict");
    for c in &cols {
        out += &format!(" {:>10.10}", c);
    }
    out.push('\n');
    for (h, m) in &s.confusion {
        out += &format!("{h:>20} |");
        for c in &cols {
            out += &format!(" {:>10}", m.get(c).copied().unwrap_or(0));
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
