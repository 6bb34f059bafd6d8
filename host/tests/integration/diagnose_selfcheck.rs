//! The diagnosis finds an effect it was not told about, says `none` when there is none, and the
//! self-check reports its trials (small sizes, so CI stays fast).

use rebound_host::camera::Observation;
use rebound_host::dem::shape::Model;
use rebound_host::diagnose::identify::identifiability;
use rebound_host::diagnose::measured::Measured;
use rebound_host::diagnose::run::diagnose;
use rebound_host::diagnose::selfcheck::{BaseDraw, Planner, plan_trial, self_check};
use rebound_host::diagnose::{Options, Param};
use rebound_host::effects::{Effect, Effects};
use rebound_host::simulation::effects::{Setup, qualified_rows, simulate};

use crate::support::builtin;

fn setup() -> Setup {
    Setup::jiang2019(builtin("P1", Model::MultiSphere), Observation::Ideal)
}

fn options() -> Options {
    Options {
        candidates: vec![
            Effect::SubstrateRoughness,
            Effect::Adhesion,
            Effect::RollingResistance,
        ],
        n_sim: 300,
        boot: 40,
        perms: 99,
        grid: 4,
        refine: 4,
        pairs: false,
        // The effects alone on the model's own base: the diagnosis as it was before calibration.
        calibrate: Vec::new(),
        ..Options::default()
    }
}

fn measured(fx: Effects, seed: u64) -> Measured {
    Measured::Impacts(qualified_rows(
        &simulate(&setup(), &fx, seed, 0..600).unwrap(),
    ))
}

#[test]
fn hidden_roughness_is_found_and_its_strength_recovered() {
    let m = measured(
        Effects::default().with(Effect::SubstrateRoughness, 14.0),
        777,
    );
    let truth = Effects::default().with(Effect::SubstrateRoughness, 14.0);
    let opt = Options {
        truth: Some(truth),
        ..options()
    };
    let (d, s) = diagnose(&setup(), &m, &opt).unwrap();
    assert!(d.gap.significant, "p = {}", d.gap.p_value);
    // The joint gap of impact data is reported (and is one of the test's statistics).
    assert!(d.gap.joint.is_some_and(|j| j > 0.0), "{:?}", d.gap.joint);
    assert_eq!(
        d.verdict.effect, "substrate_roughness",
        "{:?}",
        d.candidates
    );
    let best = &d.candidates[0];
    assert!(
        (best.strength - 14.0).abs() < 4.0,
        "fitted {}",
        best.strength
    );
    // Held-out shrink above the verdict's own floor (`Options::min_shrink`, 0.25): 0.29 with the
    // 48-sphere P1 of the 3 um grid (0.4 and more with the former 30-sphere clump, whose en answered
    // the roughness more strongly).
    assert!(best.shrink > 0.25 && best.interval[0] > 0.0, "{best:?}");
    // Intervals bracket their point estimates.
    assert!(
        best.interval[0] <= best.shrink && best.shrink <= best.interval[1],
        "{best:?}"
    );
    // The held-out floor (fewer impacts than the whole measurement) lies under the gap, and the
    // fitted strength closes a good part of the gap above it.
    assert!(d.gap.holdout_noise_floor > d.gap.noise_floor);
    assert!(best.excess_before > 0.0 && best.excess_before < best.gap_before);
    assert!(best.excess_shrink > 0.3, "{best:?}");
    // Per observable, the widened angles close with intervals around their shrinks.
    let angles = ["dtheta", "theta2"].map(|k| &best.per_observable_shrink[k]);
    assert!(angles.iter().any(|o| o.shrink > 0.1), "{angles:?}");
    for o in angles {
        assert!(
            o.interval[0] <= o.shrink && o.shrink <= o.interval[1],
            "{o:?}"
        );
    }
    // The truth at its true strength is reported (not ranked): it closes most of the gap above
    // the floor, while the raw gap keeps the floor (at these small sizes half of it).
    let t = d.truth.as_ref().expect("the truth is evaluated");
    assert_eq!(
        (t.effect.as_str(), t.strength),
        ("substrate_roughness", 14.0)
    );
    assert!(t.excess_shrink > 0.6, "{t:?}");
    assert!(t.shrink < t.excess_shrink, "{t:?}");
    // Where: dtheta or theta2 is among the three largest per-observable gaps.
    assert!(
        d.where_[..3]
            .iter()
            .any(|w| ["dtheta", "theta2"].contains(&w.observable.as_str())),
        "{:?}",
        d.where_
            .iter()
            .take(3)
            .map(|w| &w.observable)
            .collect::<Vec<_>>()
    );
    assert_eq!(
        d.holdout_n,
        (s.measured.len() as f64 * 0.3).round() as usize
    );
}

#[test]
fn no_effect_gives_none_and_the_self_check_counts_its_trials() {
    let m = measured(Effects::default(), 778);
    let (d, _) = diagnose(&setup(), &m, &options()).unwrap();
    assert_eq!(d.verdict.effect, "none", "p = {}", d.gap.p_value);
    let opt = Options {
        candidates: vec![Effect::SubstrateRoughness],
        ..options()
    };
    let s = self_check(&setup(), &opt, 2, 300, false, &BaseDraw::Fixed).unwrap();
    assert_eq!(s.trials.len(), 2);
    assert_eq!(s.identifiability.effects.len(), 1);
    assert!(!s.identifiability.effects[0].reason.is_empty());
    let counted: usize = s.confusion.values().flat_map(|m| m.values()).sum();
    assert_eq!(counted, 2);
    // One trial hides roughness, the other nothing; each must be diagnosed as a real outcome.
    assert!(s.trials.iter().any(|t| t.hidden == "none"));
    for t in &s.trials {
        assert!(["none", "substrate_roughness", "unexplained"].contains(&t.verdict.as_str()));
    }
}

#[test]
fn identifiability_separates_strong_signatures_from_a_drowned_one() {
    // Adhesion at 0.25 J/m^2 lowers en by far more than 300 impacts resolve. A feeder spin of
    // 30 rev/s is forgotten by the rebound (friction brings the contact to rolling) but the camera
    // sees it before impact (net spin about its axis, ~17 rev/s RMS against 10 of jitter). A
    // 7.5 deg RMS tilt of the wall is drowned in the scatter the irregular shape already gives.
    let opt = Options {
        candidates: vec![
            Effect::Adhesion,
            Effect::InitialSpin,
            Effect::SubstrateRoughness,
        ],
        ..options()
    };
    let r = identifiability(&setup(), &opt, 300).unwrap();
    let get = |n: &str| r.get(n).unwrap();
    assert!(get("adhesion").detectable, "{:?}", get("adhesion"));
    assert!(get("initial_spin").detectable, "{:?}", get("initial_spin"));
    assert_eq!(get("initial_spin").observable, "omega1");
    let rough = get("substrate_roughness");
    assert!(!rough.detectable, "{rough:?}");
    assert!(rough.reason.starts_with("not identifiable"));
    assert!(get("adhesion").signal > get("adhesion").threshold);
    assert!(get("adhesion").confusable_with.is_empty());
}

#[test]
fn confusable_dissipations_are_named_as_rivals() {
    // At one drop height adhesion and plasticity both just lower en: whichever ranks first, the
    // verdict must say the data hardly separate it from the other.
    let m = measured(Effects::default().with(Effect::Adhesion, 0.35), 779);
    let opt = Options {
        candidates: vec![
            Effect::Adhesion,
            Effect::Plasticity,
            Effect::SubstrateRoughness,
        ],
        ..options()
    };
    let (d, _) = diagnose(&setup(), &m, &opt).unwrap();
    let v = &d.verdict;
    assert!(
        ["adhesion", "plasticity"].contains(&v.effect.as_str()),
        "{v:?}"
    );
    let other = if v.effect == "adhesion" {
        "plasticity"
    } else {
        "adhesion"
    };
    let rival = v.rivals.iter().find(|r| r.effect == other);
    assert!(rival.is_some_and(|r| r.share >= 0.1), "{v:?}");
    assert!(v.reason.contains("hardly separate"), "{}", v.reason);
    assert!(
        v.rivals.iter().all(|r| r.effect != "substrate_roughness"),
        "{v:?}"
    );
    assert!(v.confidence + v.rivals.iter().map(|r| r.share).sum::<f64>() <= 1.0 + 1e-12);
}

#[test]
fn an_input_cor_off_comes_out_as_calibration_not_as_an_effect() {
    // "Measured" on the model's own clump with the input COR at 0.60 instead of 0.536 (as the
    // glass substrate's own restitution): calibration must find it, with an interval that
    // contains it and excludes the default, and no effect may take the credit.
    let truth = rebound_host::dem::material::ContactMaterial {
        cor: 0.60,
        ..setup().material
    };
    let real = Setup {
        material: truth,
        ..setup()
    };
    let m = Measured::Impacts(qualified_rows(
        &simulate(&real, &Effects::default(), 780, 0..600).unwrap(),
    ));
    let opt = Options {
        candidates: vec![Effect::SubstrateRoughness, Effect::Plasticity],
        calibrate: vec![Param::Cor, Param::Friction],
        ..options()
    };
    let (d, _) = diagnose(&setup(), &m, &opt).unwrap();
    assert!(d.gap.significant, "p = {}", d.gap.p_value);
    let cal = d.calibration.as_ref().expect("calibration is reported");
    let cor = cal
        .parameters
        .iter()
        .find(|c| c.parameter == "cor")
        .unwrap();
    let [lo, hi] = cor.interval.unwrap();
    assert!(lo <= 0.60 && 0.60 <= hi, "{cor:?}");
    assert!(cor.moved && !cor.at_bound && lo > 0.536, "{cor:?}");
    assert!(
        cal.excess_shrink > 0.5 && cal.gap_after < cal.gap_before,
        "{cal:?}"
    );
    assert!(cal.per_observable["e"].after < 0.5 * cal.per_observable["e"].before);
    assert_eq!(d.verdict.effect, "none", "{}", d.verdict.reason);
    assert!(d.verdict.calibration.iter().any(|c| c.parameter == "cor"));
    assert!(
        d.verdict.reason.contains("input COR"),
        "{}",
        d.verdict.reason
    );
    // Effects are judged beyond the calibrated base.
    assert!(d.candidates.iter().all(|c| c.gap_before == cal.gap_after));
}

#[test]
fn a_perturbed_base_self_check_draws_hidden_bases_and_checks_their_coverage() {
    let opt = Options {
        candidates: vec![Effect::SubstrateRoughness],
        calibrate: vec![Param::Cor],
        ..options()
    };
    let draw = BaseDraw::Perturbed {
        builtin: None,
        clump_mass: rebound_host::dem::shape::ClumpMass::SumOfSpheres,
    };
    // Trial plans depend on (seed, trial) alone, and the perturbed ones move the base.
    let pool = vec![Effect::SubstrateRoughness];
    let planner = Planner::new(&opt, pool.clone(), draw.clone());
    let plans: Vec<_> = (0..4)
        .map(|t| plan_trial(&setup(), &planner, &opt, t))
        .collect();
    let again = Planner::new(&opt, pool.clone(), draw.clone());
    assert_eq!(plans[2], plan_trial(&setup(), &again, &opt, 2));
    assert!(
        plans
            .iter()
            .all(|p| p.base.material.cor != 0.536 && (p.base.material.cor - 0.536).abs() <= 0.04)
    );
    let fixed = Planner::new(&opt, pool, BaseDraw::Fixed);
    assert_eq!(
        plan_trial(&setup(), &fixed, &opt, 1).base.material,
        setup().material
    );
    let s = self_check(&setup(), &opt, 2, 300, false, &draw).unwrap();
    assert_eq!(s.base, "perturbed");
    assert_eq!(s.trials.len(), 2);
    for t in &s.trials {
        assert!(t.base.contains("cor 0."), "{}", t.base);
        assert!(t.base_covered.contains_key("cor"), "{:?}", t.base_covered);
    }
    assert!(s.base_covered_per.contains_key("cor"));
    assert!((0.0..=1.0).contains(&s.base_covered));
}
