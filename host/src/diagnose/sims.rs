//! The simulations of one diagnosis, each done once: every (base, effects, seed) batch is memoised
//! (the base: the contact material, which calibration moves, and the shape variant, which the
//! model-form candidates change), and effects that only change the measurement (`drag`, `lens`)
//! re-observe the baseline's DEM outcomes of the same seed instead of simulating the impacts again.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use super::DiagnoseError;
use crate::collisions::CollisionRow;
use crate::dem::material::ContactMaterial;
use crate::dem::shape::Shape;
use crate::effects::Effects;
use crate::simulation::effects::{
    Setup, Simulated, qualified_rows, remeasure, same_impacts, simulate,
};

/// A base model: the contact material and the shape variant (0: the set-up's own shape, then the
/// variants given to [`Simulator::with_shapes`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Base {
    pub material: ContactMaterial,
    pub shape: usize,
}

impl Base {
    /// Every field that changes a simulation, as bits (a memo key).
    fn bits(&self) -> [u64; 6] {
        let m = &self.material;
        [
            m.cor.to_bits(),
            m.friction.to_bits(),
            m.particle.youngs.to_bits(),
            m.normal_force as u64,
            m.damping_mass as u64,
            self.shape as u64,
        ]
    }
}

type Key = (u64, [u64; 8], [u64; 6]);

#[derive(Debug)]
pub struct Simulator<'a> {
    pub setup: &'a Setup,
    pub base_fx: Effects,
    /// Particles drawn per batch (enough for the wanted number of qualified impacts).
    pub n_draw: u64,
    base: HashMap<u64, Vec<Simulated>>,
    /// Shape variants after the set-up's own (index 0).
    shapes: Vec<Shape>,
    memo: Mutex<HashMap<Key, Arc<Vec<CollisionRow>>>>,
    /// DEM outcomes of the batches simulated without the measurement-side effects, which those
    /// effects re-observe (on any base: a calibrated one as well as the set-up's).
    dem: Mutex<HashMap<Key, Arc<Vec<Simulated>>>>,
}

impl<'a> Simulator<'a> {
    /// Simulate the baseline for each of `seeds` (`n_draw` particles each).
    pub fn new(
        setup: &'a Setup,
        base_fx: Effects,
        n_draw: u64,
        seeds: &[u64],
    ) -> Result<Self, DiagnoseError> {
        let mut base = HashMap::new();
        for &s in seeds {
            base.insert(s, simulate(setup, &base_fx, s, 0..n_draw)?);
        }
        Ok(Self::with_base(setup, base_fx, n_draw, base))
    }

    /// As [`new`](Self::new) with baseline batches already simulated (seed -> batch).
    pub fn with_base(
        setup: &'a Setup,
        base_fx: Effects,
        n_draw: u64,
        base: HashMap<u64, Vec<Simulated>>,
    ) -> Self {
        Self {
            setup,
            base_fx,
            n_draw,
            base,
            shapes: vec![setup.shape.clone()],
            memo: Mutex::new(HashMap::new()),
            dem: Mutex::new(HashMap::new()),
        }
    }

    /// The same with shape variants 1, 2, ... (the model-form candidates' and a self-check's).
    pub fn with_shapes(mut self, variants: Vec<Shape>) -> Self {
        self.shapes.truncate(1);
        self.shapes.extend(variants);
        self
    }

    /// The set-up's own base: its material and shape.
    pub fn own(&self) -> Base {
        Base {
            material: self.setup.material,
            shape: 0,
        }
    }

    /// The qualified records of batch `seed` simulated with effects `fx`.
    pub fn rows(&self, fx: &Effects, seed: u64) -> Result<Arc<Vec<CollisionRow>>, DiagnoseError> {
        self.rows_at(&self.own(), fx, seed)
    }

    /// The qualified records of batch `seed` simulated on `base` with effects `fx`.
    pub fn rows_at(
        &self,
        base: &Base,
        fx: &Effects,
        seed: u64,
    ) -> Result<Arc<Vec<CollisionRow>>, DiagnoseError> {
        let key = (seed, fx.bits(), base.bits());
        if let Some(r) = self
            .memo
            .lock()
            .map_err(|_| DiagnoseError::Poisoned)?
            .get(&key)
        {
            return Ok(r.clone());
        }
        // Computed outside the lock: two threads asking for one batch compute equal results.
        let own = *base == self.own();
        let rows = match self.base.get(&seed) {
            Some(b) if own && *fx == self.base_fx => qualified_rows(b),
            Some(b) if own && same_impacts(fx, &self.base_fx) => {
                qualified_rows(&remeasure(self.setup, fx, seed, b)?)
            }
            _ => {
                let shape = self.shapes.get(base.shape).ok_or_else(|| {
                    DiagnoseError::Options(format!("no shape variant {}", base.shape))
                })?;
                let setup = Setup {
                    shape: shape.clone(),
                    material: base.material,
                    ..self.setup.clone()
                };
                let plain = Effects {
                    drag: 0.0,
                    lens: 0.0,
                    ..*fx
                };
                let dem_key = (seed, plain.bits(), base.bits());
                let known = self
                    .dem
                    .lock()
                    .map_err(|_| DiagnoseError::Poisoned)?
                    .get(&dem_key)
                    .cloned();
                let dem = match known {
                    Some(d) => d,
                    None => {
                        let d = Arc::new(simulate(&setup, &plain, seed, 0..self.n_draw)?);
                        self.dem
                            .lock()
                            .map_err(|_| DiagnoseError::Poisoned)?
                            .insert(dem_key, d.clone());
                        d
                    }
                };
                if plain == *fx {
                    qualified_rows(&dem)
                } else {
                    qualified_rows(&remeasure(&setup, fx, seed, &dem)?)
                }
            }
        };
        let rows = Arc::new(rows);
        self.memo
            .lock()
            .map_err(|_| DiagnoseError::Poisoned)?
            .insert(key, rows.clone());
        Ok(rows)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Observation;
    use crate::dem::shape::{Shape, Superquadric};
    use crate::effects::Effect;

    #[test]
    fn reobserved_and_memoised_batches_equal_fresh_simulations() {
        let setup = Setup::jiang2019(
            Shape::Superquadric(Superquadric::spheroid(150e-6, 98e-6).unwrap()),
            Observation::StandIn,
        );
        let sim = Simulator::new(&setup, Effects::default(), 40, &[3]).unwrap();
        for fx in [
            Effects::default(),
            Effects::default().with(Effect::Drag, 1.5),
            Effects::default().with(Effect::Lens, 2.0),
            Effects::default().with(Effect::Adhesion, 0.2),
        ] {
            let fresh = qualified_rows(&simulate(&setup, &fx, 3, 0..40).unwrap());
            let a = sim.rows(&fx, 3).unwrap();
            let b = sim.rows(&fx, 3).unwrap();
            // Bitwise (the rows hold NaN where the camera reports nothing).
            let key = |r: &[CollisionRow]| -> Vec<[u64; 4]> {
                r.iter()
                    .map(|r| [r.track, r.e.to_bits(), r.en.to_bits(), r.omega2.to_bits()])
                    .collect()
            };
            assert_eq!(key(&a), key(&fresh), "{fx:?}");
            assert!(Arc::ptr_eq(&a, &b));
        }
    }
}
