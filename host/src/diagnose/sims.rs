//! The simulations of one diagnosis, each done once: every (effects, seed) batch is memoised, and
//! effects that only change the measurement (`drag`, `lens`) re-observe the baseline's DEM outcomes
//! of the same seed instead of simulating the impacts again.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use super::DiagnoseError;
use crate::collisions::CollisionRow;
use crate::effects::Effects;
use crate::simulation::effects::{
    Setup, Simulated, qualified_rows, remeasure, same_impacts, simulate,
};

type Key = (u64, [u64; 8]);

#[derive(Debug)]
pub struct Simulator<'a> {
    pub setup: &'a Setup,
    pub base_fx: Effects,
    /// Particles drawn per batch (enough for the wanted number of qualified impacts).
    pub n_draw: u64,
    base: HashMap<u64, Vec<Simulated>>,
    memo: Mutex<HashMap<Key, Arc<Vec<CollisionRow>>>>,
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
            memo: Mutex::new(HashMap::new()),
        }
    }

    /// The qualified records of batch `seed` simulated with effects `fx`.
    pub fn rows(&self, fx: &Effects, seed: u64) -> Result<Arc<Vec<CollisionRow>>, DiagnoseError> {
        let key = (seed, fx.bits());
        if let Some(r) = self
            .memo
            .lock()
            .map_err(|_| DiagnoseError::Poisoned)?
            .get(&key)
        {
            return Ok(r.clone());
        }
        // Computed outside the lock: two threads asking for one batch compute equal results.
        let rows = match self.base.get(&seed) {
            Some(b) if *fx == self.base_fx => qualified_rows(b),
            Some(b) if same_impacts(fx, &self.base_fx) => {
                qualified_rows(&remeasure(self.setup, fx, seed, b)?)
            }
            _ => qualified_rows(&simulate(self.setup, fx, seed, 0..self.n_draw)?),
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
