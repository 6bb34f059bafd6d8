//! Sim-to-real gap diagnosis: where the measured and simulated distributions differ, how much of it
//! calibrating the base model's uncertain parameters closes, which candidate unmodelled effect or
//! model-form change explains what is left (each fitted jointly with the base parameters on a
//! calibration part of the impacts with common random numbers), and how far the gap shrinks on the
//! held-out part.

pub mod calibrate;
pub mod camera;
pub mod distance;
mod fits;
pub mod forms;
mod frame;
pub mod gap;
pub mod identify;
pub mod locate;
pub mod measured;
mod null;
pub mod plot;
pub mod report;
pub mod run;
pub mod search;
pub mod selfcheck;
mod shrink;
pub mod sims;
mod verdict;

use std::collections::BTreeMap;

use serde::Serialize;

use crate::collisions::CollisionRow;
use crate::dem::material::ContactMaterial;
use crate::dem::shape::Shape;
use crate::effects::{ALL, Effect, Effects};
pub use calibrate::{Calibrated, DEFAULT_CALIBRATE, Param, Value};
pub use locate::WhereEntry;

use crate::file_error::FileError;
use crate::simulation::SimulationError;

/// A diagnosis that cannot be made or written, with what was wrong.
#[derive(Debug, thiserror::Error)]
pub enum DiagnoseError {
    #[error(transparent)]
    Simulation(#[from] SimulationError),
    #[error(
        "{found} impacts are too few to split for a held-out check: a held-out share of {holdout} \
         needs at least {need} ({} for the calibration of the base and the effects, {} held out)",
        frame::MIN_ROWS,
        frame::MIN_ROWS
    )]
    TooFewToSplit {
        found: usize,
        need: usize,
        holdout: f64,
    },
    #[error("{0}")]
    Options(String),
    #[error("the baseline model qualifies only {qualified} of {drawn} simulated impacts")]
    BaselineQualifies { qualified: usize, drawn: u64 },
    #[error(transparent)]
    File(#[from] FileError),
    #[error("{file}: {message}")]
    Plot { file: String, message: String },
    #[error("a simulation thread panicked while holding the batch cache")]
    Poisoned,
}

/// How a diagnosis runs (defaults: 30 % held out, 1000 simulated impacts per trial strength).
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    pub candidates: Vec<Effect>,
    /// Share of the measured impacts held out (by impact) for the before/after comparison.
    pub holdout: f64,
    pub seed: u64,
    /// Qualified simulated impacts per evaluation (more are drawn when the lens rejects some).
    pub n_sim: u64,
    /// Bootstrap resamples for intervals, permutations for p-values.
    pub boot: usize,
    pub perms: usize,
    /// Significance level of "there is a gap" (p <= alpha; with permutations the smallest p is
    /// 1 / (perms + 1), so perms must be at least 1 / alpha - 1).
    pub alpha: f64,
    /// Smallest held-out shrink that names an effect.
    pub min_shrink: f64,
    /// Grid points of the 1-D search and golden-section refinements after it.
    pub grid: usize,
    pub refine: usize,
    /// Effects already in the model (the `--effect` flags of the baseline).
    pub baseline: Effects,
    /// Pairs of the top effects to test for interaction.
    pub pairs: bool,
    /// The effects that made the data, when known (a self-check): evaluated on the held-out part
    /// like a candidate and reported as `truth`, never ranked.
    pub truth: Option<Effects>,
    /// Particles per batch of the held-out check through the rendered lens, which runs when the
    /// set-up's observation is [`Observation::Rendered`](crate::camera::Observation::Rendered).
    pub camera_particles: u64,
    /// Base parameters calibrated before the candidates are fitted (empty: none, and no model-form
    /// candidates, as the diagnosis was before calibration).
    pub calibrate: Vec<Param>,
    /// Shape variants offered as model-form candidates: (candidate name, variant label, shape),
    /// e.g. a coarser or finer clustering of the silhouette, a blockier superquadric.
    pub shape_forms: Vec<(String, String, Shape)>,
    /// The base the data were made on, when known (a self-check): the truth is simulated on it.
    pub truth_base: Option<TruthBase>,
}

/// The hidden base of a self-check trial: its material and, if not the set-up's, its shape.
#[derive(Clone, Debug, PartialEq)]
pub struct TruthBase {
    pub material: ContactMaterial,
    pub shape: Option<Shape>,
}

/// The fewest measured impacts a diagnosis (or a self-check trial) takes with held-out share
/// `holdout`: both parts of the split need [`frame::MIN_ROWS`] impacts. The one minimum: the
/// measured-file reader and the split both use it.
pub fn min_measured(holdout: f64) -> usize {
    (2 * frame::MIN_ROWS..1 << 20)
        .find(|&n| {
            let hold = frame::holdout_size(n, holdout);
            hold >= frame::MIN_ROWS && n - hold >= frame::MIN_ROWS
        })
        .unwrap_or(usize::MAX)
}

/// The fewest permutations whose smallest p-value, 1 / (perms + 1), reaches `alpha`.
pub fn min_perms(alpha: f64) -> usize {
    (1.0 / alpha - 1.0).ceil().max(1.0) as usize
}

impl Options {
    /// Refuses options under which the diagnosis cannot answer: a permutation count whose
    /// smallest p-value is above alpha (every verdict would be `none`), too few resamples for an
    /// interval, a held-out share outside (0, 1).
    pub fn check(&self) -> Result<(), DiagnoseError> {
        if !(self.alpha > 0.0 && self.alpha < 1.0) {
            return Err(DiagnoseError::Options(format!(
                "alpha {} must lie in (0, 1)",
                self.alpha
            )));
        }
        let need = min_perms(self.alpha);
        if self.perms < need {
            return Err(DiagnoseError::Options(format!(
                "--perms {}: the smallest p-value {} permutations can give, 1/{} = {:.3}, is \
                 above alpha = {}, so no gap could ever be significant; give at least {need}",
                self.perms,
                self.perms,
                self.perms + 1,
                1.0 / (self.perms + 1) as f64,
                self.alpha
            )));
        }
        if self.boot < MIN_BOOT {
            return Err(DiagnoseError::Options(format!(
                "--boot {}: the intervals need at least {MIN_BOOT} resamples",
                self.boot
            )));
        }
        if !(self.holdout > 0.0 && self.holdout < 1.0) {
            return Err(DiagnoseError::Options(format!(
                "--holdout {} must lie in (0, 1)",
                self.holdout
            )));
        }
        Ok(())
    }
}

/// The fewest bootstrap resamples (`--boot`) for the 90 % intervals.
pub const MIN_BOOT: usize = 20;

impl Default for Options {
    fn default() -> Self {
        Self {
            candidates: ALL.to_vec(),
            holdout: 0.3,
            seed: 1,
            n_sim: 1000,
            boot: 200,
            perms: 199,
            alpha: 0.01,
            min_shrink: 0.25,
            grid: 6,
            refine: 5,
            baseline: Effects::default(),
            pairs: true,
            truth: None,
            camera_particles: camera::CAMERA_PARTICLES,
            calibrate: DEFAULT_CALIBRATE.to_vec(),
            shape_forms: Vec::new(),
            truth_base: None,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ObservableGap {
    pub gap: f64,
    pub ks: Option<f64>,
    pub p_value: Option<f64>,
    /// Noise floor of this observable's held-out gap against the baseline batch.
    pub holdout_floor: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GapReport {
    pub total: f64,
    pub per_observable: BTreeMap<String, ObservableGap>,
    /// The joint gap (sqrt energy distance of the standardised observables; `null` in summary
    /// mode), one of the statistics of the test.
    pub joint: Option<f64>,
    /// Permutation (impacts) or parametric-bootstrap (summary) p-value of the largest
    /// per-observable gap or the joint gap (max statistic, so one gap is not diluted by the others).
    pub p_value: f64,
    pub significant: bool,
    /// The total gap two samples of these sizes from one distribution show on average.
    pub noise_floor: f64,
    /// The same for the held-out part against the baseline batch (its own permutations).
    pub holdout_noise_floor: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Candidate {
    /// An effect's name, or a model-form candidate's (`normal-force`, `damping-mass`,
    /// `clustering`, `blockiness`).
    pub effect: String,
    /// `effect` or `model-form`.
    pub kind: String,
    /// A model-form candidate's variant (e.g. `clamped`); `null` for an effect.
    pub variant: Option<String>,
    /// An effect's fitted strength (`null` for a model-form candidate).
    pub strength: f64,
    pub unit: String,
    /// The base parameters fitted jointly with it (empty without calibration); intervals for the
    /// verdict's candidate only.
    pub parameters: Vec<Calibrated>,
    pub gap_before: f64,
    pub gap_after: f64,
    /// 1 - gap_after / gap_before on the held-out part.
    pub shrink: f64,
    /// The held-out gap above its noise floor (the floor of a batch of this size), before and
    /// after; it estimates the distance between the distributions rather than between samples.
    pub excess_before: f64,
    pub excess_after: f64,
    /// 1 - excess_after / excess_before: the share of the gap above the floor that closes.
    pub excess_shrink: f64,
    /// 90 % bootstrap intervals of the shrink and of the excess shrink.
    pub interval: [f64; 2],
    pub excess_interval: [f64; 2],
    /// Per observable: [before, after].
    pub per_observable: BTreeMap<String, [f64; 2]>,
    /// Per observable: the shrinks with their intervals.
    pub per_observable_shrink: BTreeMap<String, ObservableShrink>,
    /// Calibration objective at the fitted strength and at 0.
    pub calibration: [f64; 2],
}

/// How far one observable's held-out gap shrinks, with 90 % bootstrap intervals; the part above
/// the noise floor only where the gap before lies above it (`null` otherwise).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ObservableShrink {
    pub shrink: f64,
    pub interval: [f64; 2],
    pub excess_shrink: Option<f64>,
    pub excess_interval: Option<[f64; 2]>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Pair {
    pub effects: [String; 2],
    pub strengths: [f64; 2],
    pub gap_after: f64,
    pub shrink: f64,
    /// The share of the held-out gap above the noise floor that the pair closes.
    pub excess_shrink: f64,
    pub interval: [f64; 2],
    /// Shrink of the pair minus that of its better member, with a 90 % interval.
    pub gain: f64,
    pub gain_interval: [f64; 2],
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Verdict {
    /// An effect or model-form name, `none` (no significant gap, or calibration alone closes it
    /// to the noise floor) or `unexplained`.
    pub effect: String,
    /// The base parameters of the verdict's model that moved significantly.
    pub calibration: Vec<Calibrated>,
    /// A calibrated parameter of the verdict's model ended on a bound of its search range.
    pub at_bound: bool,
    /// `unexplained`: the model-form candidate that came closest, and where the gap remains.
    pub closest_form: Option<String>,
    pub remaining: Option<Remaining>,
    pub strength: Option<f64>,
    pub shrink: Option<f64>,
    /// The same of the part of the held-out gap above its noise floor.
    pub excess_shrink: Option<f64>,
    /// Share of bootstrap resamples in which the named effect shrinks the gap most (for `none`,
    /// 1 - p-value of the gap).
    pub confidence: f64,
    /// Other candidates that shrink the held-out gap most in at least `RIVAL_SHARE` of the
    /// resamples: the data do not separate them from the named effect (empty unless an effect is
    /// named).
    pub rivals: Vec<Rival>,
    pub reason: String,
}

/// Where the held-out gap of the best model remains largest.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Remaining {
    /// The model it is measured against (the best candidate, or the calibrated base).
    pub model: String,
    pub observable: String,
    /// Its held-out gap (measured SDs).
    pub gap: f64,
    /// The quantile (impacts) or statistic (summary: mean, x50, sd) where measurement and model
    /// differ most, and their values there.
    pub at: String,
    pub measured: f64,
    pub simulated: f64,
}

/// What calibrating the base closes of the gap, held out (in-sample in summary mode).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CalibrationReport {
    pub parameters: Vec<Calibrated>,
    /// Held-out gap of the default base and of the calibrated one.
    pub gap_before: f64,
    pub gap_after: f64,
    pub shrink: f64,
    pub interval: [f64; 2],
    /// The share of the gap above the held-out noise floor that calibration closes (the figure to
    /// read: a perfect model closes all of it, but its raw shrink stays below 100 %).
    pub excess_shrink: f64,
    pub excess_interval: [f64; 2],
    /// Per observable: held-out gap before and after, and the shrinks.
    pub per_observable: BTreeMap<String, CalibratedObservable>,
    /// p-value of the held-out gap left after calibration (permutations of the held-out part and
    /// the calibrated batch, the gap test's max statistic).
    pub p_value: f64,
    /// Calibration alone closes the gap to the noise floor (p_value > alpha).
    pub closes_gap: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CalibratedObservable {
    pub before: f64,
    pub after: f64,
    #[serde(flatten)]
    pub shrink: ObservableShrink,
}

/// A candidate the data hardly separate from the verdict's effect.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Rival {
    pub effect: String,
    pub strength: f64,
    pub shrink: f64,
    /// Share of bootstrap resamples in which it shrinks the gap most.
    pub share: f64,
}

/// Smallest share of resamples in which a candidate ranks first for it to count as a rival.
pub const RIVAL_SHARE: f64 = 0.1;

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Diagnosis {
    /// How the diagnosis was run (`report::provenance`); set by `analyse`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub provenance: Option<crate::report::provenance::Provenance>,
    /// `impacts` or `summary` (distances on published statistics).
    pub mode: String,
    pub notes: Vec<String>,
    pub observables: Vec<String>,
    pub measured_n: usize,
    pub calibration_n: usize,
    pub holdout_n: usize,
    pub gap: GapReport,
    /// What calibrating the base closes (`null` with `--calibrate none`).
    pub calibration: Option<CalibrationReport>,
    #[serde(rename = "where")]
    pub where_: Vec<WhereEntry>,
    pub candidates: Vec<Candidate>,
    pub pairs: Vec<Pair>,
    pub verdict: Verdict,
    /// The known truth at its true strength (self-check only), for comparison with the best fit.
    pub truth: Option<Candidate>,
    /// The held-out check through the rendered lens (`--observe camera`).
    pub camera: Option<camera::CameraCheck>,
    pub seconds: f64,
}

/// The samples behind a diagnosis (for the plots): the held-out measured impacts (empty in
/// summary mode), the baseline and the best candidate's simulated impacts.
#[derive(Clone, Debug, Default)]
pub struct Samples {
    pub measured: Vec<CollisionRow>,
    pub baseline: Vec<CollisionRow>,
    pub best: Vec<CollisionRow>,
    pub best_label: String,
}
