//! Model-form candidates beside the unmodelled effects: the model's own structure changed rather
//! than an effect added — the normal-force variant and the damping mass (when not calibrated), and
//! the shape variants of the set-up (`Options::shape_forms`: a coarser or finer clustering of the
//! silhouette, a blockier superquadric). Each is fitted with the calibrated continuous parameters
//! re-fitted for it, and ranked with the effects. Also: where the gap of a model remains.

use super::calibrate::{Param, Point};
use super::gap::{Cols, Target};
use super::sims::Base;
use super::{Options, Remaining};
use crate::collisions::CollisionRow;
use crate::dem::material::{DampingMass, NormalForce};
use crate::report::stats::quantile_sorted;

/// One variant of a model-form candidate: candidate name, variant label, starting point.
pub(super) struct Form {
    pub name: String,
    pub variant: String,
    pub start: Point,
}

/// The model-form variants to try from the calibrated point `cal` (shape variant i of
/// `opt.shape_forms` is the simulator's shape i + 1).
pub(super) fn forms(cal: &Point, opt: &Options) -> Vec<Form> {
    let mut out = Vec::new();
    let m = cal.base.material;
    let at = |material, shape| Point {
        base: Base { material, shape },
        value: f64::NAN,
        ..*cal
    };
    if !opt.calibrate.contains(&Param::NormalForce) {
        for nf in [
            NormalForce::Tensile,
            NormalForce::Clamped,
            NormalForce::ClampedCorrected,
        ] {
            if nf != m.normal_force {
                out.push(Form {
                    name: Param::NormalForce.name().into(),
                    variant: nf.name().into(),
                    start: at(
                        crate::dem::material::ContactMaterial {
                            normal_force: nf,
                            ..m
                        },
                        cal.base.shape,
                    ),
                });
            }
        }
    }
    if !opt.calibrate.contains(&Param::DampingMass) {
        let dm = match m.damping_mass {
            DampingMass::Body => DampingMass::Member,
            DampingMass::Member => DampingMass::Body,
        };
        out.push(Form {
            name: Param::DampingMass.name().into(),
            variant: dm.name().into(),
            start: at(
                crate::dem::material::ContactMaterial {
                    damping_mass: dm,
                    ..m
                },
                cal.base.shape,
            ),
        });
    }
    for (i, (name, variant, _)) in opt.shape_forms.iter().enumerate() {
        out.push(Form {
            name: name.clone(),
            variant: variant.clone(),
            start: at(m, i + 1),
        });
    }
    out
}

/// Where `rows` (the model `model`) differ most from the held-out target: the observable with the
/// largest gap `per`, and there the quantile (impacts: 5 % to 95 % in steps of 5 %) or statistic
/// (summary) of the largest difference in measured SDs.
pub(super) fn remaining(
    target: &Target,
    names: &[&str],
    rows: &[CollisionRow],
    per: &[f64],
    model: &str,
) -> Option<Remaining> {
    let k = (0..per.len())
        .filter(|&k| per[k].is_finite())
        .max_by(|&a, &b| per[a].total_cmp(&per[b]))?;
    let sim = Cols::from_rows(rows, names);
    let (at, measured, simulated) = match target {
        Target::Impacts(c) => (1..20)
            .map(|i| {
                let q = f64::from(i) / 20.0;
                (
                    format!("q{:02}", i * 5),
                    quantile_sorted(&c.0[k], q).unwrap_or(f64::NAN),
                    quantile_sorted(&sim.0[k], q).unwrap_or(f64::NAN),
                )
            })
            .max_by(|a, b| (a.1 - a.2).abs().total_cmp(&(b.1 - b.2).abs()))?,
        Target::Summary(stats) => {
            let s = stats.get(k)?;
            let (mean, sd, x50) = sim.stats(k)?;
            [
                ("mean".to_string(), s.mean, mean),
                ("x50".to_string(), s.x50, x50),
                ("sd".to_string(), s.sd(), sd),
            ]
            .into_iter()
            .filter(|t| t.1.is_finite() && t.2.is_finite())
            .max_by(|a, b| (a.1 - a.2).abs().total_cmp(&(b.1 - b.2).abs()))?
        }
    };
    Some(Remaining {
        model: model.into(),
        observable: names[k].into(),
        gap: per[k],
        at,
        measured,
        simulated,
    })
}
