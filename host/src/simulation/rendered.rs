//! Drop batches with effects seen through the rendered lens (`camera::lens`): what
//! `analyse simulate --effect ... --observe camera` writes and the diagnosis's held-out check
//! through the camera renders. The rendered scene can express contact effects (adhesion, rolling
//! resistance), the speed-dependent COR (plasticity), the shape population and the feeder's spin;
//! it cannot express a rough substrate (its wall is flat), drag other than the real air it always
//! flies in, nor a multiple of the stand-in's jitter (it has its own sensor noise).

use rayon::prelude::*;

use super::SimulationError;
use super::effects::{Setup, impactors, particle_start, plastic};
use crate::camera::lens::{Lens, LensResult};
use crate::collisions::CollisionRow;
use crate::dem::drop::Impactor;
use crate::effects::{Effect, Effects};

/// Whether the rendered lens can show effect `e`.
pub fn expressible(e: Effect) -> bool {
    !matches!(e, Effect::SubstrateRoughness | Effect::Drag | Effect::Lens)
}

/// Qualified records of particles `range` of batch `seed` with effects `fx`, through the rendered
/// lens. Errors when `fx` holds an effect the rendered scene cannot express.
pub fn camera_rows(
    setup: &Setup,
    fx: &Effects,
    seed: u64,
    range: std::ops::Range<u64>,
    lens: &Lens,
) -> Result<Vec<CollisionRow>, SimulationError> {
    Ok(camera_results(setup, fx, seed, range, lens)?
        .into_iter()
        .filter_map(|r| r.measured.filter(|m| m.qualified))
        .collect())
}

/// What the rendered lens reports of each particle of `range` (in index order) with effects `fx`
/// (`analyse simulate --effect ... --observe camera`).
pub fn camera_results(
    setup: &Setup,
    fx: &Effects,
    seed: u64,
    range: std::ops::Range<u64>,
    lens: &Lens,
) -> Result<Vec<LensResult>, SimulationError> {
    if let Some((effect, _)) = fx.active().into_iter().find(|(e, _)| !expressible(*e)) {
        let why = match effect {
            Effect::SubstrateRoughness => "the rendered scene's wall is flat",
            Effect::Drag => "the rendered flight always has the real air's drag",
            _ => "the rendered camera has its own sensor noise",
        };
        return Err(SimulationError::NotRenderable { effect, why });
    }
    let imps: Vec<Impactor> = impactors(setup, fx)?
        .into_iter()
        .map(|(imp, _)| imp)
        .collect();
    Ok(range
        .into_par_iter()
        .map(|i| {
            let (start, k) = particle_start(setup, fx, seed, i, imps.len());
            lens.observe(&plastic(&imps[k], setup, fx, -start.velocity.y), &start, i)
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Observation;
    use crate::camera::lens::LensConfig;
    use crate::camera::lens_batch::observe_batch;
    use crate::dem::drop::{VN_DEFAULT, VT_DEFAULT, draw_start};
    use crate::dem::shape::{Shape, Superquadric};

    #[test]
    fn rendered_rows_are_the_lens_records_and_flat_wall_effects_are_refused() {
        let setup = Setup::jiang2019(
            Shape::Superquadric(Superquadric::spheroid(150e-6, 98e-6).unwrap()),
            Observation::StandIn,
        );
        let lens = Lens::new(LensConfig::default());
        let rough = Effects::default().with(Effect::SubstrateRoughness, 5.0);
        assert!(camera_rows(&setup, &rough, 3, 0..4, &lens).is_err());
        let rows = camera_rows(&setup, &Effects::default(), 3, 0..12, &lens).unwrap();
        let imp = Impactor::new(setup.shape.clone(), setup.material).unwrap();
        let direct: Vec<u64> = observe_batch(&lens, &imp, 3, 0..12, VN_DEFAULT, VT_DEFAULT, &|| {})
            .into_iter()
            .filter_map(|r| r.measured.filter(|m| m.qualified).map(|m| m.e.to_bits()))
            .collect();
        assert_eq!(
            rows.iter().map(|r| r.e.to_bits()).collect::<Vec<_>>(),
            direct
        );
        // Adhesion reaches the rendered flight's contact: the ideal rebound changes.
        let glue = Effects::default().with(Effect::Adhesion, 0.4);
        let s = draw_start(3, 0, VN_DEFAULT, VT_DEFAULT);
        let mut sticky = imp.clone();
        sticky.surface.surface_energy = 0.4;
        assert!(expressible(Effect::Adhesion) && glue.adhesion > 0.0);
        assert!(lens.observe(&sticky, &s, 0).ideal.en < lens.observe(&imp, &s, 0).ideal.en);
    }
}
