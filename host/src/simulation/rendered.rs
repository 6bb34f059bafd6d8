//! Drop batches with effects seen through the rendered lens (`camera::lens`): what
//! `analyse simulate --effect ... --observe camera` writes and the diagnosis's held-out check
//! through the camera renders. Every effect of `--list-effects` renders:
//! - contact effects (adhesion, rolling resistance), the speed-dependent COR (plasticity), the
//!   shape population and the feeder's spin change the impactor or the start, as in the stand-in;
//! - substrate roughness tilts the wall's facet at the contact (`Flyer::wall_tilt`, the very tilt
//!   the stand-in's batch draws per particle), the rendered flight leaving in the turned direction;
//! - drag: the rendered flight always flies in the scene's air (the stand-in's k_drag = 1); k_drag
//!   adds k_drag times that drag (air density and viscosity both scaled by 1 + k_drag, which scales
//!   the Schiller-Naumann force at the same Reynolds number, and the rotational damping with it);
//! - lens: the stand-in's jitter factor is 1 + strength, so the rendered sensor's noise (shot and
//!   read noise standard deviations) is scaled by 1 + strength; the segmentation jitter follows
//!   the noise (the part pixelation adds does not scale).

use nalgebra::UnitQuaternion;
use rayon::prelude::*;

use super::SimulationError;
use super::effects::{Setup, impactors, particle_start, plastic};
use crate::camera::lens::{Lens, LensConfig, LensResult};
use crate::collisions::CollisionRow;
use crate::dem::air::Air;
use crate::dem::drop::Impactor;
use crate::effects::start::wall_tilt;
use crate::effects::{Effect, Effects};

/// Whether the rendered lens can show effect `e` (every one: the list says how; a new effect must
/// say whether it renders).
pub fn expressible(e: Effect) -> bool {
    match e {
        Effect::Drag
        | Effect::RollingResistance
        | Effect::Adhesion
        | Effect::SubstrateRoughness
        | Effect::Plasticity
        | Effect::ShapePopulation
        | Effect::InitialSpin
        | Effect::Lens => true,
    }
}

/// The lens `base` with the measurement-side effects of `fx`: extra drag (air scaled by
/// 1 + k_drag) and sensor noise scaled by 1 + jitter strength. None when both are off.
pub fn lens_with(base: &LensConfig, fx: &Effects) -> Option<Lens> {
    if fx.drag <= 0.0 && fx.lens <= 0.0 {
        return None;
    }
    let (k, j) = (1.0 + fx.drag.max(0.0), 1.0 + fx.lens.max(0.0));
    let mut cfg = base.clone();
    cfg.air = Air {
        density: base.air.density * k,
        viscosity: base.air.viscosity * k,
        ..base.air
    };
    cfg.camera.read_noise *= j;
    // Shot-noise variance = gain x grey value: its sd scales by j with the gain by j^2.
    cfg.camera.gain *= j * j;
    Some(Lens::new(cfg))
}

/// Qualified records of particles `range` of batch `seed` with effects `fx`, through the rendered
/// lens.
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
    camera_results_counted(setup, fx, seed, range, lens, &|| {})
}

/// [`camera_results`], calling `done` once per particle (in any order).
pub fn camera_results_counted(
    setup: &Setup,
    fx: &Effects,
    seed: u64,
    range: std::ops::Range<u64>,
    lens: &Lens,
    done: &(dyn Fn() + Sync),
) -> Result<Vec<LensResult>, SimulationError> {
    let imps: Vec<Impactor> = impactors(setup, fx)?
        .into_iter()
        .map(|(imp, _)| imp)
        .collect();
    let own = lens_with(&lens.cfg, fx);
    let lens = own.as_ref().unwrap_or(lens);
    Ok(range
        .into_par_iter()
        .map(|i| {
            let (start, k) = particle_start(setup, fx, seed, i, imps.len());
            let tilt = if fx.substrate_roughness > 0.0 {
                wall_tilt(seed, i, fx.substrate_roughness, &start.velocity)
            } else {
                UnitQuaternion::identity()
            };
            let imp = plastic(&imps[k], setup, fx, -start.velocity.y);
            let r = lens.observe_on(&imp, &start, i, tilt);
            done();
            r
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
    fn rendered_rows_are_the_lens_records_and_every_effect_renders() {
        let setup = Setup::jiang2019(
            Shape::Superquadric(Superquadric::spheroid(150e-6, 98e-6).unwrap()),
            Observation::StandIn,
        );
        let lens = Lens::new(LensConfig::default());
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
        assert!(crate::effects::ALL.into_iter().all(expressible));
        // Roughness turns the rebound: the ideal rebound angles of the tilted walls scatter
        // where the flat wall's do not change.
        let flat = camera_results(&setup, &Effects::default(), 3, 0..6, &lens).unwrap();
        let rough = Effects::default().with(Effect::SubstrateRoughness, 10.0);
        let tilted = camera_results(&setup, &rough, 3, 0..6, &lens).unwrap();
        let turned = flat
            .iter()
            .zip(&tilted)
            .filter(|(a, b)| (a.ideal.theta2 - b.ideal.theta2).abs() > 1.0)
            .count();
        assert!(turned >= 4, "{turned} of 6 rebounds turned");
        // Drag and jitter go to the lens: more air, more noise.
        let more = lens_with(&lens.cfg, &Effects::default().with(Effect::Drag, 1.0)).unwrap();
        assert!((more.cfg.air.viscosity / lens.cfg.air.viscosity - 2.0).abs() < 1e-12);
        let noisy = lens_with(&lens.cfg, &Effects::default().with(Effect::Lens, 1.0)).unwrap();
        assert!((noisy.cfg.camera.read_noise / lens.cfg.camera.read_noise - 2.0).abs() < 1e-12);
        assert!(lens_with(&lens.cfg, &Effects::default()).is_none());
    }
}
