//! The rendered measurement lens in the diagnosis (`--observe camera`): the baseline and the best
//! candidate the rendered camera can express, each observed through `camera::lens::Lens` (flight
//! in air, rendering, the shared analyser and its qualification), compared with the held-out
//! measured impacts. The strength search stays on the statistical stand-in: the rendered lens
//! costs ~10 ms of CPU per particle and qualifies few of them, too slow for ~100 batches.
//!
//! What the rendered scene can express: contact effects (adhesion, rolling resistance), the
//! speed-dependent COR (plasticity), the shape population and the feeder's spin. It cannot express
//! a rough substrate (its wall is flat), drag other than the real air it always flies in, nor a
//! multiple of the stand-in's jitter (it has its own sensor noise): those are skipped with a note.

use rayon::prelude::*;
use serde::Serialize;

use super::gap::{Cols, Target, per_observable, total};
use crate::camera::lens::{Lens, LensConfig, LensResult};
use crate::collisions::CollisionRow;
use crate::dem::drop::Impactor;
use crate::effects::{Effect, Effects};
use crate::simulation::effects::{Setup, impactors, particle_start, plastic};

/// Particles drawn per rendered batch by default.
pub const CAMERA_PARTICLES: u64 = 2000;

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
) -> Result<Vec<CollisionRow>, String> {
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
) -> Result<Vec<LensResult>, String> {
    if let Some((e, _)) = fx.active().into_iter().find(|(e, _)| !expressible(*e)) {
        let why = match e {
            Effect::SubstrateRoughness => "the rendered scene's wall is flat",
            Effect::Drag => "the rendered flight always has the real air's drag",
            _ => "the rendered camera has its own sensor noise",
        };
        return Err(format!(
            "the rendered lens cannot express {} ({why}): use --observe lens",
            e.name()
        ));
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

/// The held-out comparison through the rendered lens.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CameraCheck {
    pub particles: u64,
    pub baseline_qualified: usize,
    pub gap_before: f64,
    /// The best-ranked candidate the rendered lens can express, its strength and result.
    pub effect: Option<String>,
    pub strength: Option<f64>,
    pub qualified: Option<usize>,
    pub gap_after: Option<f64>,
    pub shrink: Option<f64>,
    pub notes: Vec<String>,
    pub seconds: f64,
}

/// Observe the baseline and `best` (effect, strength), the best-ranked expressible candidate,
/// through the rendered lens (`particles` drawn each, batch `seed`) against `holdout`.
#[allow(clippy::too_many_arguments)]
pub fn camera_check(
    setup: &Setup,
    lens: &LensConfig,
    base_fx: &Effects,
    best: Option<(Effect, f64)>,
    skipped: &[String],
    holdout: &Target,
    scale: &[f64],
    names: &[&str],
    seed: u64,
    particles: u64,
) -> Result<CameraCheck, String> {
    let t0 = std::time::Instant::now();
    let lens = Lens::new(LensConfig {
        seed,
        ..lens.clone()
    });
    let mut notes: Vec<String> = skipped
        .iter()
        .map(|n| {
            format!(
                "{n} is not expressible through the rendered lens (see --list-effects); skipped"
            )
        })
        .collect();
    let gap = |rows: &[CollisionRow]| -> Option<f64> {
        (rows.len() >= 20).then(|| {
            total(&per_observable(
                holdout,
                scale,
                &Cols::from_rows(rows, names),
            ))
        })
    };
    let base_fx = Effects {
        substrate_roughness: 0.0,
        drag: 0.0,
        lens: 0.0,
        ..*base_fx
    };
    let base = camera_rows(setup, &base_fx, seed, 0..particles, &lens)?;
    let before = gap(&base);
    if before.is_none() {
        notes.push(format!(
            "only {} of {particles} rendered baseline particles qualified: too few for a gap (raise --camera-n)",
            base.len()
        ));
    }
    let mut c = CameraCheck {
        particles,
        baseline_qualified: base.len(),
        gap_before: before.unwrap_or(f64::NAN),
        effect: None,
        strength: None,
        qualified: None,
        gap_after: None,
        shrink: None,
        notes,
        seconds: 0.0,
    };
    if let Some((e, s)) = best {
        let rows = camera_rows(setup, &base_fx.with(e, s), seed, 0..particles, &lens)?;
        let after = gap(&rows);
        c.effect = Some(e.name().into());
        c.strength = Some(s);
        c.qualified = Some(rows.len());
        c.gap_after = after;
        c.shrink = after.zip(before).map(|(a, b)| 1.0 - a / b);
    }
    c.seconds = t0.elapsed().as_secs_f64();
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Observation;
    use crate::camera::lens_batch::observe_batch;
    use crate::dem::drop::{VN_DEFAULT, VT_DEFAULT, draw_start};
    use crate::dem::material::ContactMaterial;
    use crate::dem::shape::{Shape, Superquadric};

    /// The paper's drop experiment with `shape`, observed through the lens.
    fn lensed(shape: Shape) -> Setup {
        Setup {
            shape,
            material: ContactMaterial::default(),
            vn: VN_DEFAULT,
            vt: VT_DEFAULT,
            observation: Observation::StandIn,
        }
    }

    #[test]
    fn rendered_rows_are_the_lens_records_and_flat_wall_effects_are_refused() {
        let setup = lensed(Shape::Superquadric(
            Superquadric::spheroid(150e-6, 98e-6).unwrap(),
        ));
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

    /// The stand-in's net spin before impact and blob aspect follow the rendered lens on the same
    /// kind of particles (the stand-in's NET_SPIN_JITTER_REV_S is calibrated on it).
    #[test]
    fn stand_in_matches_the_rendered_lens() {
        let shape = crate::particle::resolve::resolve_shape(
            "P1",
            crate::dem::shape::Model::Superquadric,
            crate::dem::shape::ClumpMass::SumOfSpheres,
        )
        .unwrap()
        .0;
        let setup = lensed(shape);
        let lens = Lens::new(LensConfig::default());
        let rendered = camera_rows(&setup, &Effects::default(), 5, 0..400, &lens).unwrap();
        let stand_in = crate::simulation::effects::qualified_rows(
            &crate::simulation::effects::simulate(&setup, &Effects::default(), 5, 0..400).unwrap(),
        );
        assert!(
            rendered.len() >= 30 && stand_in.len() >= 30,
            "{} rendered, {} stand-in qualified",
            rendered.len(),
            stand_in.len()
        );
        let mean = |r: &[CollisionRow], f: fn(&CollisionRow) -> f64| {
            r.iter().map(f).sum::<f64>() / r.len() as f64
        };
        let rms = |r: &[CollisionRow]| mean(r, |x| x.omega1 * x.omega1).sqrt();
        let (a, b) = (rms(&rendered), rms(&stand_in));
        assert!(
            b / a > 0.7 && b / a < 1.4,
            "net spin RMS {a} rendered vs {b} stand-in"
        );
        let (a, b) = (mean(&rendered, |x| x.aspect), mean(&stand_in, |x| x.aspect));
        assert!(
            (b / a - 1.0).abs() < 0.05,
            "aspect {a} rendered vs {b} stand-in"
        );
    }
}
