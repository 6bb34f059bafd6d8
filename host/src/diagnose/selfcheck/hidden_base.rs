//! The hidden base of a perturbed self-check trial: reality is not the model. Each trial draws,
//! from its own random stream, the normal-force variant (each of the three with probability 1/3),
//! the input COR and the friction off the set-up's by uniform draws within +-0.04 and +-0.1, the
//! damping mass `member` with probability 1/4, and for a built-in multi-sphere shape with
//! probability 1/3 another clustering of its silhouette (fill uniform in [0.5, 0.7] instead of
//! 0.6; a superquadric: blockiness uniform in [2, 3]). The diagnosis never sees it and
//! calibrates its own base; [`coverage`] says whether the calibration found it.

use std::collections::BTreeMap;

use rand::RngExt;
use rand_pcg::Pcg64;

use crate::dem::material::{ContactMaterial, DampingMass, NormalForce};
use crate::dem::shape::{ClumpMass, Shape, Superquadric};
use crate::diagnose::{Calibrated, DiagnoseError, Diagnosis, Param, Value};
use crate::simulation::effects::Setup;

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

impl BaseDraw {
    /// `fixed` or `perturbed`, as `--base` spells it.
    pub fn name(&self) -> &'static str {
        match self {
            BaseDraw::Fixed => "fixed",
            BaseDraw::Perturbed { .. } => "perturbed",
        }
    }
}

/// A trial's hidden base: its material, and another clustering's fill (built-in multi-sphere) or
/// blockiness (superquadric) when the shape is drawn too.
#[derive(Clone, Debug, PartialEq)]
pub struct HiddenBase {
    pub material: ContactMaterial,
    pub fill: Option<f64>,
    pub blockiness: Option<f64>,
}

impl HiddenBase {
    /// Drawn from `rng` as `draw` says (module docs); `Fixed` is the set-up's own base.
    pub fn draw(setup: &Setup, draw: &BaseDraw, rng: &mut Pcg64) -> Self {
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
        Self {
            material,
            fill,
            blockiness,
        }
    }

    /// The hidden base in words.
    pub fn label(&self, own: &ContactMaterial) -> String {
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

    /// The hidden base's shape, when not the set-up's.
    pub fn shape(&self, setup: &Setup, draw: &BaseDraw) -> Result<Option<Shape>, DiagnoseError> {
        let bad = |e: String| DiagnoseError::Options(format!("self-check base: {e}"));
        match (&setup.shape, draw, self.fill, self.blockiness) {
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
}

/// Whether each calibrated parameter of the diagnosis's model (the named candidate's joint fit,
/// else the calibrated base) contains the hidden value: continuous ones within their interval,
/// variants equal.
pub fn coverage(d: &Diagnosis, hidden: &ContactMaterial) -> BTreeMap<String, bool> {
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
