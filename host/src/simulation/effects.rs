//! A drop-experiment batch with effects switched on, observed as configured: what
//! `analyse simulate --effect` writes and what the diagnosis simulates at every trial strength.

use std::borrow::Cow;

use rayon::prelude::*;

use super::SimulationError;
use crate::camera::Observation;
use crate::camera::ideal::{EXTRA_COLUMNS, observe};
use crate::camera::stand_in::{DragBody, Rejection, measure};
use crate::collisions::{CollisionRow, CollisionTable, format_value};
use crate::dem::contact::hertz::HertzLaw;
use crate::dem::drop::{
    ImpactOutcome, ImpactStart, Impactor, Spread, VN_DEFAULT, VT_DEFAULT, draw_start, impact,
};
use crate::dem::material::ContactMaterial;
use crate::dem::shape::{Shape, ShapeGeometry};
use crate::effects::Effects;
use crate::effects::start::{
    SHAPE_LEVELS, feeder_spin, into_wall_frame, plastic_cor, shape_level, stretch, wall_tilt,
};

/// The model a diagnosis compares with: shape, material, impact velocities, observation.
#[derive(Clone, Debug)]
pub struct Setup {
    pub shape: Shape,
    pub material: ContactMaterial,
    pub vn: Spread,
    pub vt: Spread,
    /// How the impacts are observed (the rendered lens: through the stand-in here).
    pub observation: Observation,
}

impl Setup {
    /// The paper's drop experiment with `shape`: Table 1 material, Table 4 impact velocities.
    pub fn jiang2019(shape: Shape, observation: Observation) -> Self {
        Self {
            shape,
            material: ContactMaterial::default(),
            vn: VN_DEFAULT,
            vt: VT_DEFAULT,
            observation,
        }
    }
}

/// One simulated impact: its start, its outcome (world frame) and the camera's record.
#[derive(Clone, Debug)]
pub struct Simulated {
    pub index: u64,
    pub start: ImpactStart,
    pub outcome: ImpactOutcome,
    pub row: CollisionRow,
    pub rejection: Option<Rejection>,
}

fn drag_body(shape: &Shape, density: f64) -> DragBody {
    let mp = shape.mass_properties(density);
    let volume = mp.mass / density;
    DragBody {
        mass: mp.mass,
        diameter: (6.0 * volume / std::f64::consts::PI).cbrt(),
    }
}

/// The impactors of the shape set (one per level; just the shape when the population is off).
pub fn impactors(
    setup: &Setup,
    fx: &Effects,
) -> Result<Vec<(Impactor, DragBody)>, SimulationError> {
    let shapes: Vec<Shape> = if fx.shape_population > 0.0 {
        SHAPE_LEVELS
            .iter()
            .map(|z| {
                stretch(
                    &setup.shape,
                    (fx.shape_population * z).exp(),
                    setup.material.density,
                )
            })
            .collect::<Result<_, _>>()?
    } else {
        vec![setup.shape.clone()]
    };
    shapes
        .into_iter()
        .map(|s| {
            let fl = drag_body(&s, setup.material.density);
            let mut imp = Impactor::new(s, setup.material)?;
            imp.surface.surface_energy = fx.adhesion;
            imp.surface.rolling = fx.rolling_resistance;
            Ok((imp, fl))
        })
        .collect()
}

/// Particle `i`'s drop start (with the feeder's spin) and which of `n_shapes` shapes it draws.
pub fn particle_start(
    setup: &Setup,
    fx: &Effects,
    seed: u64,
    i: u64,
    n_shapes: usize,
) -> (ImpactStart, usize) {
    let s0 = draw_start(seed, i, setup.vn, setup.vt);
    let start = ImpactStart {
        spin: s0.spin + feeder_spin(seed, i, fx.initial_spin),
        ..s0
    };
    let k = if n_shapes > 1 {
        shape_level(seed, i)
    } else {
        0
    };
    (start, k.min(n_shapes.saturating_sub(1)))
}

/// `base` with the input COR of plasticity at normal impact speed `vn` (borrowed when it is off).
pub fn plastic<'a>(base: &'a Impactor, setup: &Setup, fx: &Effects, vn: f64) -> Cow<'a, Impactor> {
    if fx.plasticity > 0.0 {
        let mut imp = base.clone();
        let cor = plastic_cor(setup.material.cor, vn, fx.plasticity);
        imp.law = HertzLaw::new_tabulated(&ContactMaterial {
            cor,
            ..imp.material
        });
        Cow::Owned(imp)
    } else {
        Cow::Borrowed(base)
    }
}

/// Simulate and observe particles `range` of the batch seeded `seed` with effects `fx`.
/// Each particle depends only on (seed, index, fx), so any thread count gives the same result.
pub fn simulate(
    setup: &Setup,
    fx: &Effects,
    seed: u64,
    range: std::ops::Range<u64>,
) -> Result<Vec<Simulated>, SimulationError> {
    simulate_counted(setup, fx, seed, range, &|| {})
}

/// [`simulate`], calling `done` once per particle (in any order).
pub fn simulate_counted(
    setup: &Setup,
    fx: &Effects,
    seed: u64,
    range: std::ops::Range<u64>,
    done: &(dyn Fn() + Sync),
) -> Result<Vec<Simulated>, SimulationError> {
    let imps = impactors(setup, fx)?;
    Ok(range
        .into_par_iter()
        .map(|i| {
            let (start, k) = particle_start(setup, fx, seed, i, imps.len());
            let (base, fl) = &imps[k];
            let tilt = wall_tilt(seed, i, fx.substrate_roughness, &start.velocity);
            let local = into_wall_frame(&start, &tilt);
            let mut o = impact(&plastic(base, setup, fx, -local.velocity.y), &local);
            o.v1 = tilt * o.v1;
            o.w1 = tilt * o.w1;
            o.v2 = tilt * o.v2;
            o.w2 = tilt * o.w2;
            let (row, rejection) = measure(
                i,
                seed,
                &start,
                &o,
                fl,
                &base.shape,
                setup.observation.stand_in(fx.lens, fx.drag),
            );
            done();
            Simulated {
                index: i,
                start,
                outcome: o,
                row,
                rejection,
            }
        })
        .collect())
}

/// The batch `sims` (simulated with effects that differ from `fx` only in the measurement-side
/// `drag` and `lens`) observed again with `fx`: the DEM outcomes are reused and only the camera's
/// record is redone, which is what those two effects change.
pub fn remeasure(
    setup: &Setup,
    fx: &Effects,
    seed: u64,
    sims: &[Simulated],
) -> Result<Vec<Simulated>, SimulationError> {
    let imps = impactors(setup, fx)?;
    Ok(sims
        .par_iter()
        .map(|s| {
            let k = if imps.len() > 1 {
                shape_level(seed, s.index)
            } else {
                0
            };
            let (imp, fl) = &imps[k.min(imps.len() - 1)];
            let (row, rejection) = measure(
                s.index,
                seed,
                &s.start,
                &s.outcome,
                fl,
                &imp.shape,
                setup.observation.stand_in(fx.lens, fx.drag),
            );
            Simulated {
                row,
                rejection,
                ..s.clone()
            }
        })
        .collect())
}

/// Whether `a` and `b` differ only in the measurement-side effects (`drag`, `lens`), so one's DEM
/// outcomes serve the other ([`remeasure`]).
pub fn same_impacts(a: &Effects, b: &Effects) -> bool {
    let strip = |e: &Effects| Effects {
        drag: 0.0,
        lens: 0.0,
        ..*e
    };
    strip(a) == strip(b)
}

/// The qualified records of a batch.
pub fn qualified_rows(sims: &[Simulated]) -> Vec<CollisionRow> {
    sims.iter()
        .filter(|s| s.row.qualified)
        .map(|s| s.row.clone())
        .collect()
}

/// The `collisions.csv` of a batch: the camera's records plus the DEM's extra columns and the
/// lens's rejection reason.
pub fn to_table(sims: &[Simulated]) -> CollisionTable {
    let mut extra_columns: Vec<String> = EXTRA_COLUMNS.iter().map(|s| s.to_string()).collect();
    extra_columns.extend(["reject_reason", "omega1_rev_s", "aspect"].map(String::from));
    let (rows, extra) = sims
        .iter()
        .map(|s| {
            let (_, mut ex) = observe(s.index, &s.start, &s.outcome);
            ex.push(s.rejection.map_or("", Rejection::name).to_string());
            ex.push(format_value(s.row.omega1));
            ex.push(format_value(s.row.aspect));
            (s.row.clone(), ex)
        })
        .unzip();
    CollisionTable {
        rows,
        extra_columns,
        extra,
        ..Default::default()
    }
}
