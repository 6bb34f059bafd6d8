//! The paper's drop experiment (Section 3.2.2): each particle meets the wall alone, with a random
//! orientation, zero spin and normally distributed impact velocity components; it starts touching
//! the wall and is followed until it has left and cannot come back.
//!
//! Time-step rule: dt = t_c / STEPS_PER_CONTACT, with t_c the undamped Hertz contact time
//! (2.868 (m*^2/(R* E*^2 v))^(1/5)) of the whole body's mass m*, the largest contact radius R* the
//! shape can offer and the impact speed |v1|: the shortest contact this impact can have is resolved
//! by STEPS_PER_CONTACT steps. Between contacts (rattling re-contacts of irregular bodies) the body
//! moves freely; those phases are crossed with long force-free steps bounded so that no point of
//! the body can reach the wall within one (gap / (max(0, -v_y) + |omega| r_bound)).
//! Gravity is left out: over the ~0.1 ms of an impact it changes v_y by ~1e-3 m/s (0.15 % of v_n).
//! The body is done when it moves up and its bounding sphere is clear of the wall.

use nalgebra::{UnitQuaternion, Vector3};
use rand::RngExt;
use rand_distr::{Distribution, Normal};
use rand_pcg::Pcg64;
use rayon::prelude::*;

use super::body::RigidBody;
use super::contact::hertz::{self, HertzLaw};
use super::contact::surface::SurfaceForces;
use super::contact::{WallContact, wall_contacts};
use super::material::{ContactMaterial, MaterialError};
use super::shape::{Shape, ShapeGeometry};

/// Steps per shortest Hertz contact (the time-step rule in the module docs).
pub const STEPS_PER_CONTACT: f64 = 100.0;
/// Simulated time after which an impact is given up and reported as unfinished (s).
pub const MAX_IMPACT_TIME: f64 = 0.05;
/// Steps after which an impact is given up and reported as unfinished: a bound on the work of
/// one impact whatever the body (a P1 impact takes a few thousand).
pub const MAX_IMPACT_STEPS: u64 = 5_000_000;
/// Relative gain of kinetic energy above which an impact counts as gaining energy (a contact
/// only dissipates; a gain means the time step does not resolve the contact).
pub const ENERGY_GAIN_TOLERANCE: f64 = 1e-3;
/// Times the time step is cut by 4 and the impact rerun when it gained energy.
pub const ENERGY_RETRIES: u32 = 2;

/// A shape with its material, ready to simulate impacts.
#[derive(Clone, Debug)]
pub struct Impactor {
    pub shape: Shape,
    pub material: ContactMaterial,
    pub law: HertzLaw,
    pub mass: f64,
    pub inertia: Vector3<f64>,
    /// The time-step rule's divisor (default STEPS_PER_CONTACT; tests raise it).
    pub steps_per_contact: f64,
    /// A fixed time step instead of the rule (benchmarks against codes run at a given step).
    pub fixed_dt: Option<f64>,
    /// Adhesion and rolling resistance (off by default; the sim-to-real diagnosis switches them).
    pub surface: SurfaceForces,
}

impl Impactor {
    pub fn new(shape: Shape, material: ContactMaterial) -> Result<Self, MaterialError> {
        material.validate()?;
        let mp = shape.mass_properties(material.density);
        Ok(Self {
            law: HertzLaw::new(&material),
            mass: mp.mass,
            inertia: mp.inertia,
            steps_per_contact: STEPS_PER_CONTACT,
            fixed_dt: None,
            surface: SurfaceForces::default(),
            shape,
            material,
        })
    }

    /// The time step for an impact at speed `speed` (module docs).
    pub fn time_step(&self, speed: f64) -> f64 {
        if let Some(dt) = self.fixed_dt {
            return dt;
        }
        let tc = hertz::contact_time(
            self.mass,
            self.shape.max_contact_radius(),
            self.law.e_star,
            speed.max(1e-6),
        );
        tc / self.steps_per_contact
    }
}

/// Initial state of one impact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImpactStart {
    pub orientation: UnitQuaternion<f64>,
    pub velocity: Vector3<f64>,
    pub spin: Vector3<f64>,
}

/// What one impact did (world frame, SI).
#[derive(Clone, Debug, PartialEq)]
pub struct ImpactOutcome {
    pub v1: Vector3<f64>,
    pub w1: Vector3<f64>,
    pub v2: Vector3<f64>,
    pub w2: Vector3<f64>,
    /// Radii (R*) of the distinct parts that touched the wall (member spheres; for a sphere or
    /// superquadric, R* at the deepest overlap).
    pub contact_radii: Vec<f64>,
    /// Most parts in contact at one time.
    pub max_simultaneous: usize,
    /// Separate contact phases (1 + rattling re-contacts).
    pub episodes: u32,
    /// Total time in contact (s).
    pub contact_time: f64,
    /// Largest overlap of any part (m) and largest total normal force (N).
    pub max_overlap: f64,
    pub peak_force: f64,
    pub dt: f64,
    pub steps: u64,
    /// False if the body was still near the wall after MAX_IMPACT_TIME or MAX_IMPACT_STEPS, or
    /// its velocities are not finite numbers.
    pub finished: bool,
    /// Kinetic energy (translation and rotation) after the impact over before; above
    /// 1 + ENERGY_GAIN_TOLERANCE the impact gained energy ([`ImpactOutcome::gains_energy`]).
    pub energy_ratio: f64,
    /// Orientation when the impact ended (body to world).
    pub final_orientation: UnitQuaternion<f64>,
}

/// Simulate one impact from touching the wall until the body leaves it for good.
pub fn impact(imp: &Impactor, start: &ImpactStart) -> ImpactOutcome {
    impact_with_body(imp, start).0
}

impl ImpactOutcome {
    /// More kinetic energy after the impact than before (beyond ENERGY_GAIN_TOLERANCE).
    pub fn gains_energy(&self) -> bool {
        self.energy_ratio.is_nan() || self.energy_ratio > 1.0 + ENERGY_GAIN_TOLERANCE
    }
}

/// [`impact_with_body`] at the time-step rule's step, rerun up to ENERGY_RETRIES times with a
/// step 4 times shorter while it gains energy (many spheres in contact at once stiffen the
/// contact beyond what the rule's single-contact time assumes). An impact that still gains
/// energy is returned as it is: [`ImpactOutcome::gains_energy`] flags it.
pub fn impact_with_body(imp: &Impactor, start: &ImpactStart) -> (ImpactOutcome, RigidBody, f64) {
    let mut result = impact_at_step(imp, start);
    if imp.fixed_dt.is_some() || !result.0.gains_energy() {
        return result;
    }
    let mut finer = imp.clone();
    for _ in 0..ENERGY_RETRIES {
        finer.steps_per_contact *= 4.0;
        result = impact_at_step(&finer, start);
        if !result.0.gains_energy() {
            break;
        }
    }
    result
}

/// [`impact`], also returning the body at the end (centroid relative to the start, which has the
/// centroid at x = z = 0 with the body touching the wall) and the simulated time (s), so flights
/// (`dem::flight`) can carry on from there.
fn impact_at_step(imp: &Impactor, start: &ImpactStart) -> (ImpactOutcome, RigidBody, f64) {
    let shape = &imp.shape;
    let mut b = RigidBody::new(imp.mass, imp.inertia);
    b.q = start.orientation;
    b.v = start.velocity;
    b.set_omega(start.spin);
    let mut rot = b.rotation();
    b.x = Vector3::new(0.0, -shape.lowest_offset(&rot), 0.0);
    let (v1, w1) = (b.v, b.omega());
    let energy_before = b.kinetic_energy();
    let dt = imp.time_step(start.velocity.norm());
    let r_bound = shape.bounding_radius();
    let parts = shape.parts();
    let mut xi = vec![Vector3::zeros(); parts];
    let mut was_active = vec![false; parts];
    let mut now_active = vec![false; parts];
    let mut touched = vec![false; parts];
    let mut radius_at = vec![0.0f64; parts];
    let mut deepest = vec![0.0f64; parts];
    let mut contacts: Vec<WallContact> = Vec::with_capacity(8);
    let (mut force, mut torque) = (Vector3::zeros(), Vector3::zeros());
    let (mut t, mut steps, mut episodes, mut contact_time) = (0.0, 0u64, 0u32, 0.0);
    let mut max_simultaneous = 0usize;
    let (mut max_overlap, mut peak_force) = (0.0f64, 0.0f64);
    let mut in_contact = false;
    let up = Vector3::y();
    let finished = loop {
        if t > MAX_IMPACT_TIME || steps > MAX_IMPACT_STEPS {
            break false;
        }
        if !in_contact {
            let h = b.x.y;
            if b.v.y > 0.0 && h > r_bound {
                break true;
            }
            let gap = h + shape.lowest_offset(&rot);
            let w = b.omega().norm();
            let closing = (-b.v.y).max(0.0) + w * r_bound;
            if gap > closing * dt * 2.0 {
                // Free flight: no point can reach the wall within `free`.
                let mut free = 0.5 * gap / closing.max(1e-300);
                if w > 0.0 {
                    free = free.min(0.05 / w);
                }
                if b.v.y > 0.0 {
                    free = free.min((r_bound - h) / b.v.y + dt);
                }
                free = free.max(dt);
                b.drift(free);
                rot = b.rotation();
                t += free;
                steps += 1;
                continue;
            }
        }
        b.kick(&force, &torque, 0.5 * dt);
        b.drift(dt);
        rot = b.rotation();
        t += dt;
        steps += 1;
        contacts.clear();
        wall_contacts(shape, b.x.y, &rot, &mut contacts);
        // Velocities at the end of the step, predicted with the last force, for the dashpots
        // (the half-step velocity alone makes a heavily damped contact first-order in dt).
        let mut pred = b;
        pred.kick(&force, &torque, 0.5 * dt);
        let (v_now, omega) = (pred.v, pred.omega());
        force = Vector3::zeros();
        torque = Vector3::zeros();
        now_active.fill(false);
        for c in &contacts {
            let id = c.id.min(parts - 1);
            if !was_active[id] {
                xi[id] = Vector3::zeros();
            }
            now_active[id] = true;
            touched[id] = true;
            if c.overlap > deepest[id] {
                deepest[id] = c.overlap;
                radius_at[id] = c.r_star;
            }
            let vc = v_now + omega.cross(&c.arm);
            let vn = vc.y;
            let vt = vc - up * vn;
            let m_damp = imp
                .material
                .damping_mass
                .mass(imp.mass, imp.material.density, c.r_star);
            let f = imp
                .law
                .force(c.overlap, c.r_star, m_damp, &up, vn, &vt, &mut xi[id], dt);
            let mut fc = up * f.normal + f.tangential;
            if !imp.surface.is_off() {
                let i_min = imp.inertia.min();
                torque += imp
                    .surface
                    .apply(c, &up, f.normal, vn, &omega, i_min, dt, &mut fc);
            }
            force += fc;
            torque += c.arm.cross(&fc);
        }
        std::mem::swap(&mut was_active, &mut now_active);
        b.kick(&force, &torque, 0.5 * dt);
        let touching = !contacts.is_empty();
        if touching {
            contact_time += dt;
            max_simultaneous = max_simultaneous.max(contacts.len());
            peak_force = peak_force.max(force.y);
            max_overlap = contacts
                .iter()
                .map(|c| c.overlap)
                .fold(max_overlap, f64::max);
            if !in_contact {
                episodes += 1;
            }
        }
        in_contact = touching;
    };
    let contact_radii = touched
        .iter()
        .zip(&radius_at)
        .filter(|(t, _)| **t)
        .map(|(_, r)| *r)
        .collect();
    let finite = b.v.iter().chain(b.omega().iter()).all(|x| x.is_finite());
    let outcome = ImpactOutcome {
        energy_ratio: match (energy_before, b.kinetic_energy()) {
            (before, after) if before > 0.0 => after / before,
            (_, after) if after > 0.0 => f64::INFINITY,
            _ => 1.0,
        },
        finished: finished && finite,
        v1,
        w1,
        v2: b.v,
        w2: b.omega(),
        contact_radii,
        max_simultaneous,
        episodes,
        contact_time,
        max_overlap,
        peak_force,
        dt,
        steps,
        final_orientation: b.q,
    };
    (outcome, b, t)
}

/// Normal distribution parameters (mean, standard deviation), m/s.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Spread {
    pub mean: f64,
    pub sd: f64,
}

/// `MEAN,SD`, as the command line takes it.
impl std::fmt::Display for Spread {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{},{}", self.mean, self.sd)
    }
}

/// Table 4 (tablet): v_n 0.635 m/s with CV 3.33 %.
pub const VN_DEFAULT: Spread = Spread {
    mean: 0.635,
    sd: 0.635 * 0.0333,
};
/// Table 4 (tablet): v_t 0.078 m/s with CV 125 % (paper.toml reads the printed 1.25 as a fraction;
/// marked uncertain there). Signed along x, so half the impacts move to -x only when v_t < 0.
pub const VT_DEFAULT: Spread = Spread {
    mean: 0.078,
    sd: 0.078 * 1.25,
};

/// The drawn start of particle `index` of the batch seeded `seed`: orientation uniform on SO(3)
/// (Shoemake's method), zero spin, v = (v_t, -v_n, 0) with v_n redrawn until positive.
pub fn draw_start(seed: u64, index: u64, vn: Spread, vt: Spread) -> ImpactStart {
    let mut rng = Pcg64::new(
        (u128::from(seed) << 64) | 0x5eed_0000_0000_0001,
        u128::from(index),
    );
    let (u1, u2, u3): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
    let tau = std::f64::consts::TAU;
    let (s1, s2) = ((1.0 - u1).sqrt(), u1.sqrt());
    let q = nalgebra::Quaternion::new(
        s2 * (tau * u3).cos(),
        s1 * (tau * u2).sin(),
        s1 * (tau * u2).cos(),
        s2 * (tau * u3).sin(),
    );
    let normal = |s: Spread| Normal::new(s.mean, s.sd.max(0.0)).ok();
    let mut v_n = vn.mean;
    if let Some(d) = normal(vn) {
        for _ in 0..1000 {
            v_n = d.sample(&mut rng);
            if v_n > 0.0 {
                break;
            }
        }
    }
    let v_t = normal(vt).map_or(vt.mean, |d| d.sample(&mut rng));
    ImpactStart {
        orientation: UnitQuaternion::new_normalize(q),
        velocity: Vector3::new(v_t, -v_n.abs().max(1e-9), 0.0),
        spin: Vector3::zeros(),
    }
}

/// A per-particle RNG for one `purpose` (a tag), independent of the batch's own draws
/// ([`draw_start`]) and of every other purpose: effects and the camera stand-in draw from their own
/// streams, so switching one on leaves the others' random numbers unchanged.
pub fn particle_rng(seed: u64, index: u64, purpose: u64) -> Pcg64 {
    Pcg64::new(
        (u128::from(seed) << 64) | (0xeffe_c700_0000_0000 | u128::from(purpose)),
        u128::from(index),
    )
}

/// Impacts of particles `range` of the batch (rayon across particles; each particle's result
/// depends only on (seed, index), so any thread count gives the same bits). `done` is called once
/// per finished particle (progress display).
pub fn run_batch(
    imp: &Impactor,
    seed: u64,
    range: std::ops::Range<u64>,
    vn: Spread,
    vt: Spread,
    done: &(dyn Fn() + Sync),
) -> Vec<(u64, ImpactStart, ImpactOutcome)> {
    range
        .into_par_iter()
        .map(|i| {
            let s = draw_start(seed, i, vn, vt);
            let o = impact(imp, &s);
            done();
            (i, s, o)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drawn_starts_follow_table4_and_cover_so3() {
        let n = 20_000u64;
        let starts: Vec<ImpactStart> = (0..n)
            .map(|i| draw_start(9, i, VN_DEFAULT, VT_DEFAULT))
            .collect();
        let stat = |f: &dyn Fn(&ImpactStart) -> f64| {
            let v: Vec<f64> = starts.iter().map(f).collect();
            let m = v.iter().sum::<f64>() / n as f64;
            let sd = (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1) as f64).sqrt();
            (m, sd)
        };
        let (m, sd) = stat(&|s| -s.velocity.y);
        assert!((m - 0.635).abs() < 0.001 && (sd / VN_DEFAULT.sd - 1.0).abs() < 0.03);
        let (m, sd) = stat(&|s| s.velocity.x);
        assert!((m - 0.078).abs() < 0.003 && (sd / VT_DEFAULT.sd - 1.0).abs() < 0.03);
        assert!(
            starts
                .iter()
                .all(|s| s.velocity.z == 0.0 && s.spin == Vector3::zeros())
        );
        // Uniform on SO(3): the mean rotation matrix vanishes, and so does the mean of any body
        // axis in world coordinates.
        let mean: nalgebra::Matrix3<f64> = starts
            .iter()
            .map(|s| *s.orientation.to_rotation_matrix().matrix())
            .sum::<nalgebra::Matrix3<f64>>()
            / n as f64;
        assert!(mean.abs().max() < 0.02, "{mean}");
        // Same (seed, index), same start; another index, another start.
        assert_eq!(draw_start(9, 5, VN_DEFAULT, VT_DEFAULT), starts[5]);
        assert_ne!(starts[5], starts[6]);
    }
}
