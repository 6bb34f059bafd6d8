//! The rendered measurement lens in the diagnosis (`--observe camera`): the baseline and the best
//! candidate the rendered camera can express ([`crate::simulation::rendered`]), each observed
//! through `camera::lens::Lens` (flight in air, rendering, the shared analyser and its
//! qualification), compared with the held-out measured impacts. The strength search stays on the
//! statistical stand-in: the rendered lens costs ~10 ms of CPU per particle and qualifies few of
//! them, too slow for ~100 batches. Every effect renders (`simulation::rendered`); a candidate
//! the rendered scene could not express would be skipped with a note.

use serde::Serialize;

use super::DiagnoseError;
use super::gap::{Cols, Target, per_observable, total};
use crate::camera::lens::{Lens, LensConfig};
use crate::collisions::CollisionRow;
use crate::effects::{Effect, Effects};
use crate::simulation::effects::Setup;
use crate::simulation::rendered::camera_rows;

/// Particles drawn per rendered batch by default: the rendered lens qualifies about a third of
/// P1's (multi-sphere), so 2400 give the seed's sample size, about 800 qualified.
pub const CAMERA_PARTICLES: u64 = 2400;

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
) -> Result<CameraCheck, DiagnoseError> {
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
    let base = camera_rows(setup, base_fx, seed, 0..particles, &lens)?;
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
