//! The particles of a scenario: released from the feeder tip (Poisson times, Gaussian spread of
//! position, velocity and spin, orientation uniform on SO(3)), flown (`dem::flight`) through the
//! view and sampled at the camera's exposure times while they are in view.
//!
//! Releases start `PRE_ROLL` s before frame 0 so that the view is already in its steady state at
//! the first frame. Each particle's draws come from its own generator seeded by (seed, index), and
//! the particles are flown in parallel, so the result does not depend on the thread count.

use nalgebra::{UnitQuaternion, Vector3};
use rand::RngExt;
use rand_distr::{Distribution, Exp, Normal};
use rand_pcg::Pcg64;
use rayon::prelude::*;

use super::optics::View;
use super::scenario::{Scenario, ScenarioError};
use crate::dem::body::RigidBody;
use crate::dem::drop::Impactor;
use crate::dem::flight::{FlightEnd, FlightImpact, Flyer, Pose};
use crate::dem::shape::{ClumpMass, ShapeGeometry};
use crate::particle::resolve::resolve_shape;

/// Seconds of releases before frame 0 (the 150 mm fall takes ~0.3 s at the paper's speeds).
pub const PRE_ROLL: f64 = 0.6;
/// Impacts simulated per particle: a particle that lands a second time leaves the experiment at
/// that instant (in the paper it would come to rest on the substrate after a few ever smaller
/// bounces; those are of no use to the analysis and cost long DEM contacts).
pub const IMPACTS_PER_PARTICLE: usize = 1;
/// Margin (m) around the view within which a body is sampled.
const VIEW_MARGIN: f64 = 0.5e-3;

/// One particle's flight as the camera sees it.
#[derive(Clone, Debug)]
pub struct Particle {
    pub index: u32,
    /// Index into `Population::impactors`.
    pub shape: usize,
    pub release_t: f64,
    /// Frame of `frames[0]`.
    pub first_frame: u32,
    /// Poses at the three exposure samples of each frame from `first_frame` on.
    pub frames: Vec<[Pose; 3]>,
    pub impacts: Vec<FlightImpact>,
    pub end: FlightEnd,
}

impl Particle {
    pub fn frame(&self, k: u32) -> Option<&[Pose; 3]> {
        k.checked_sub(self.first_frame)
            .and_then(|i| self.frames.get(i as usize))
    }
    pub fn frame_range(&self) -> std::ops::Range<u32> {
        self.first_frame..self.first_frame + self.frames.len() as u32
    }
}

#[derive(Debug)]
pub struct Population {
    pub impactors: Vec<Impactor>,
    pub shape_names: Vec<String>,
    pub particles: Vec<Particle>,
    pub view: View,
    pub frames: u32,
    /// Terminal velocity (m/s) of each shape in still air.
    pub terminal_velocity: Vec<f64>,
}

/// Is the bounding sphere (radius r) at `x` within the view plus margin?
pub fn near_view(view: &View, x: &Vector3<f64>, r: f64) -> bool {
    let (c, row) = view.to_px(x.x, x.y);
    let m = (r + VIEW_MARGIN) * view.scale;
    c > -m && c < view.width as f64 - 1.0 + m && row > -m && row < view.height as f64 - 1.0 + m
}

/// The scenario's impactors (one per shape name).
pub fn impactors(sc: &Scenario) -> Result<Vec<Impactor>, ScenarioError> {
    sc.particles
        .shapes
        .iter()
        .map(|name| {
            let (shape, _) = resolve_shape(name, sc.particles.model, ClumpMass::SumOfSpheres)?;
            Ok(Impactor::new(shape, sc.material())?)
        })
        .collect()
}

/// Release, fly and sample every particle of the scenario.
pub fn populate(sc: &Scenario) -> Result<Population, ScenarioError> {
    sc.validate()?;
    let impactors = impactors(sc)?;
    let view = View::new(&sc.camera);
    let t_end = view.frame_time(sc.frames) + view.exposure;
    let mut rng = Pcg64::new(u128::from(sc.seed) << 64 | 0x7e1ea5e, 0);
    let mut releases = Vec::new();
    if sc.feeder.release_rate_hz > 0.0 {
        let gap = Exp::new(sc.feeder.release_rate_hz).map_err(|e| {
            ScenarioError::Invalid(format!(
                "feeder: release_rate_hz {}: {e}",
                sc.feeder.release_rate_hz
            ))
        })?;
        let mut t = -PRE_ROLL;
        loop {
            t += gap.sample(&mut rng);
            if t >= t_end {
                break;
            }
            releases.push(t);
        }
    }
    let air = sc.air;
    let particles: Vec<Particle> = releases
        .par_iter()
        .enumerate()
        .map(|(i, &t0)| fly_one(sc, &impactors, &view, i as u32, t0, air))
        .filter(|p| !p.frames.is_empty())
        .collect();
    let terminal_velocity = impactors
        .iter()
        .map(|imp| Flyer::new(imp, air).terminal_velocity())
        .collect();
    Ok(Population {
        shape_names: sc.particles.shapes.clone(),
        impactors,
        particles,
        view,
        frames: sc.frames,
        terminal_velocity,
    })
}

fn fly_one(
    sc: &Scenario,
    impactors: &[Impactor],
    view: &View,
    index: u32,
    t0: f64,
    air: crate::dem::air::Air,
) -> Particle {
    let f = &sc.feeder;
    let mut rng = Pcg64::new(u128::from(sc.seed) << 64 | 0xfeed, u128::from(index));
    let shape = rng.random_range(0..impactors.len());
    let imp = &impactors[shape];
    let gauss = |rng: &mut Pcg64, sd: f64| {
        Normal::new(0.0, sd.max(0.0))
            .map(|d| d.sample(rng))
            .unwrap_or(0.0)
    };
    let mut b = RigidBody::new(imp.mass, imp.inertia);
    b.x = Vector3::new(
        f.tip_mm[0] * 1e-3 + gauss(&mut rng, f.spread_across_mm * 1e-3),
        f.tip_mm[1] * 1e-3,
        f.tip_mm[2] * 1e-3 + gauss(&mut rng, f.spread_along_mm * 1e-3),
    );
    b.q = random_orientation(&mut rng);
    let vsd = f.velocity_sd_m_s;
    b.v = Vector3::new(
        gauss(&mut rng, vsd),
        gauss(&mut rng, vsd),
        gauss(&mut rng, vsd),
    );
    let wsd = f.spin_sd_rev_s * std::f64::consts::TAU;
    b.set_omega(Vector3::new(
        gauss(&mut rng, wsd),
        gauss(&mut rng, wsd),
        gauss(&mut rng, wsd),
    ));
    let first = ((t0 + view.exposure) * view.frame_rate).ceil().max(0.0) as u32;
    let times: Vec<f64> = (first..sc.frames)
        .flat_map(|k| view.exposure_times(k))
        .collect();
    let r = imp.shape.bounding_radius();
    let v2 = *view;
    let flyer = Flyer {
        max_impacts: IMPACTS_PER_PARTICLE,
        ..Flyer::new(imp, air)
    };
    // Done once it has hit the wall and is outside the view (it cannot come back in still air
    // once it is beyond the side edges; above the top it will fall back, so keep it).
    let done = move |b: &RigidBody, n: usize| {
        n > 0 && !near_view(&v2, &b.x, r) && v2.to_px(b.x.x, b.x.y).1 > 0.0
    };
    let flight = flyer.fly(b, t0, &times, &done);
    let mut frames: Vec<[Pose; 3]> = flight
        .samples
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    let visible = |p: &[Pose; 3]| p.iter().any(|q| near_view(view, &q.x, r));
    let lo = frames.iter().position(visible);
    let hi = frames.iter().rposition(visible);
    let (first_frame, frames) = match (lo, hi) {
        (Some(lo), Some(hi)) => {
            frames.truncate(hi + 1);
            (first + lo as u32, frames.split_off(lo))
        }
        _ => (first, Vec::new()),
    };
    Particle {
        index,
        shape,
        release_t: t0,
        first_frame,
        frames,
        impacts: flight.impacts,
        end: flight.end,
    }
}

/// Uniform on SO(3) (Shoemake).
pub fn random_orientation(rng: &mut Pcg64) -> UnitQuaternion<f64> {
    let (u1, u2, u3): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
    let tau = std::f64::consts::TAU;
    let (s1, s2) = ((1.0 - u1).sqrt(), u1.sqrt());
    UnitQuaternion::new_normalize(nalgebra::Quaternion::new(
        s2 * (tau * u3).cos(),
        s1 * (tau * u2).sin(),
        s1 * (tau * u2).cos(),
        s2 * (tau * u3).sin(),
    ))
}
