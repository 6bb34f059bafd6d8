//! Particle flights: free flight under gravity and air (`dem::drag`), wall impacts by the DEM
//! contact (`drop::impact_with_body`), and poses sampled at requested times (the camera's).
//!
//! Integration: away from the wall the translation is stepped by classical RK4 (drag depends only
//! on the velocity) and the rotation by the body's split free rotation with the rotational damping
//! applied exactly per principal axis (L_i *= exp(-c h / I_i)); steps are long (`MAX_FLIGHT_STEP`)
//! and end exactly on every requested sample time. Near the wall a step never exceeds half the
//! time the lowest point needs to reach it, so the flight closes in on the touching instant
//! geometrically; within `TOUCH_GAP` the DEM impact takes over (it starts touching, ignores
//! gravity over its ~0.1 ms) and the flight carries on from where the impact left the body.
//! Sample times that fall inside an impact get the pose before or after it, whichever is nearer.
//!
//! A rough wall (`Flyer::wall_tilt`): the contact sees a facet whose normal is the wall's turned by
//! the tilt; the DEM impact runs in the facet's frame and its result is turned back. The facet is
//! local to the contact, so the body then leaves from the flat wall's level (lifted by the few um
//! its turned silhouette would otherwise dip below y = 0).

use nalgebra::{UnitQuaternion, Vector3};

use super::air::{Air, equivalent_diameter};
use super::body::RigidBody;
use super::drop::{ImpactOutcome, ImpactStart, Impactor, impact_with_body};
use super::shape::ShapeGeometry;

/// Longest free-flight step (s).
pub const MAX_FLIGHT_STEP: f64 = 5e-4;
/// Gap (m) below which a free flight hands over to the contact model.
pub const TOUCH_GAP: f64 = 1e-9;
/// Impacts after which a flight stops (a body coming to rest would otherwise bounce forever).
pub const MAX_IMPACTS: usize = 8;

/// Position, orientation and velocities of a body at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub t: f64,
    pub x: Vector3<f64>,
    pub q: UnitQuaternion<f64>,
    pub v: Vector3<f64>,
    pub omega: Vector3<f64>,
}

impl Pose {
    pub fn of(t: f64, b: &RigidBody) -> Self {
        Self {
            t,
            x: b.x,
            q: b.q,
            v: b.v,
            omega: b.omega(),
        }
    }
}

/// One wall impact of a flight.
#[derive(Clone, Debug, PartialEq)]
pub struct FlightImpact {
    /// Time (s) the body touched the wall, and its pose then.
    pub touch: Pose,
    pub outcome: ImpactOutcome,
}

/// Why a flight ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FlightEnd {
    /// Past the last requested time.
    TimeUp,
    /// The caller's `done` said so (e.g. left the view after an impact).
    Done,
    /// An impact did not finish within the DEM's limit.
    Stuck,
    /// About to hit the wall once more than `Flyer::max_impacts` allows (the flight stops at the
    /// touching instant).
    Landed,
}

#[derive(Clone, Debug)]
pub struct Flight {
    /// The poses at the requested times (in order; those after the end are missing).
    pub samples: Vec<Pose>,
    pub impacts: Vec<FlightImpact>,
    pub end: FlightEnd,
}

/// What flies: the impactor (shape, material) and the air.
#[derive(Clone, Debug)]
pub struct Flyer<'a> {
    pub imp: &'a Impactor,
    pub air: Air,
    /// Volume-equivalent diameter (m) for the air forces.
    pub diameter: f64,
    /// Impacts simulated; the next touch ends the flight (`FlightEnd::Landed`).
    pub max_impacts: usize,
    /// Local tilt of the wall at the contacts (facet frame to world; identity: flat).
    pub wall_tilt: UnitQuaternion<f64>,
}

impl<'a> Flyer<'a> {
    pub fn new(imp: &'a Impactor, air: Air) -> Self {
        let diameter = equivalent_diameter(imp.mass, imp.material.density);
        Self {
            imp,
            air,
            diameter,
            max_impacts: MAX_IMPACTS,
            wall_tilt: UnitQuaternion::identity(),
        }
    }

    pub fn terminal_velocity(&self) -> f64 {
        self.air.terminal_velocity(self.imp.mass, self.diameter)
    }

    /// One free step of length `h` (negative: backwards in time).
    pub fn free_step(&self, b: &mut RigidBody, h: f64) {
        let (m, d) = (self.imp.mass, self.diameter);
        let a = |v: &Vector3<f64>| self.air.acceleration(m, d, v);
        let (x0, v0) = (b.x, b.v);
        let k1v = a(&v0);
        let k1x = v0;
        let k2v = a(&(v0 + k1v * (0.5 * h)));
        let k2x = v0 + k1v * (0.5 * h);
        let k3v = a(&(v0 + k2v * (0.5 * h)));
        let k3x = v0 + k2v * (0.5 * h);
        let k4v = a(&(v0 + k3v * h));
        let k4x = v0 + k3v * h;
        b.drift(h); // the rotation (and a provisional translation, replaced below)
        b.x = x0 + (k1x + k2x * 2.0 + k3x * 2.0 + k4x) * (h / 6.0);
        b.v = v0 + (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (h / 6.0);
        let c = self.air.rotational_damping_coefficient(d);
        if c > 0.0 {
            for i in 0..3 {
                b.l_body[i] *= (-c * h / b.inertia[i]).exp();
            }
        }
    }

    /// Fly `body` from time `t0` through the sorted `times`, impacting the wall y = 0 as it comes,
    /// until the last time, or `done(body, impacts so far)` returns true (checked at each sample).
    pub fn fly(
        &self,
        mut b: RigidBody,
        t0: f64,
        times: &[f64],
        done: &dyn Fn(&RigidBody, usize) -> bool,
    ) -> Flight {
        let shape = &self.imp.shape;
        let r_bound = shape.bounding_radius();
        let mut t = t0;
        let mut samples = Vec::with_capacity(times.len());
        let mut impacts: Vec<FlightImpact> = Vec::new();
        let mut next = times.iter().position(|&s| s >= t0).unwrap_or(times.len());
        let end = loop {
            let Some(&ts) = times.get(next) else {
                break FlightEnd::TimeUp;
            };
            if ts <= t {
                samples.push(Pose::of(ts, &b));
                next += 1;
                if done(&b, impacts.len()) {
                    break FlightEnd::Done;
                }
                continue;
            }
            let mut h = (ts - t).min(MAX_FLIGHT_STEP);
            let rot = b.rotation();
            let gap = b.x.y + shape.lowest_offset(&rot);
            if gap < TOUCH_GAP {
                if b.v.y >= 0.0 && b.x.y > 0.0 && gap > -TOUCH_GAP {
                    // Leaving the wall (numerically grazing): no impact.
                } else {
                    if impacts.len() >= self.max_impacts {
                        break FlightEnd::Landed;
                    }
                    let touch = Pose::of(t, &b);
                    let start = ImpactStart {
                        orientation: b.q,
                        velocity: b.v,
                        spin: b.omega(),
                    };
                    let (nb, outcome, dt_imp) = self.impact(&b, &start);
                    let finished = outcome.finished;
                    impacts.push(FlightImpact { touch, outcome });
                    let t_after = t + dt_imp;
                    while let Some(&s) = times.get(next) {
                        if s > t_after {
                            break;
                        }
                        let src = if s - t < 0.5 * dt_imp { &b } else { &nb };
                        samples.push(Pose::of(s, src));
                        next += 1;
                    }
                    b = nb;
                    t = t_after;
                    if !finished {
                        break FlightEnd::Stuck;
                    }
                    continue;
                }
            } else {
                let w = b.omega().norm();
                let closing = (-b.v.y).max(0.0) + self.air.gravity * h + w * r_bound;
                if closing > 0.0 {
                    h = h.min(0.5 * gap / closing).max(1e-12);
                }
            }
            self.free_step(&mut b, h);
            t += h;
        };
        Flight {
            samples,
            impacts,
            end,
        }
    }

    /// The DEM impact of `b` touching the wall with `start` (its state): the body after it, the
    /// outcome (world frame) and the impact's duration.
    fn impact(&self, b: &RigidBody, start: &ImpactStart) -> (RigidBody, ImpactOutcome, f64) {
        let tilt = self.wall_tilt;
        if tilt == UnitQuaternion::identity() {
            let (outcome, after, dt_imp) = impact_with_body(self.imp, start);
            let mut nb = after;
            nb.x = Vector3::new(b.x.x + after.x.x, after.x.y, b.x.z + after.x.z);
            return (nb, outcome, dt_imp);
        }
        let inv = tilt.inverse();
        let local = ImpactStart {
            orientation: inv * start.orientation,
            velocity: inv * start.velocity,
            spin: inv * start.spin,
        };
        let (mut o, after, dt_imp) = impact_with_body(self.imp, &local);
        let x0 = Vector3::new(
            0.0,
            -self
                .imp
                .shape
                .lowest_offset(local.orientation.to_rotation_matrix().matrix()),
            0.0,
        );
        let mut nb = after;
        nb.q = tilt * after.q;
        nb.v = tilt * after.v;
        nb.x = b.x + tilt * (after.x - x0);
        let dip = nb.x.y + self.imp.shape.lowest_offset(&nb.rotation());
        nb.x.y -= dip.min(0.0);
        (o.v1, o.w1, o.v2, o.w2) = (tilt * o.v1, tilt * o.w1, tilt * o.v2, tilt * o.w2);
        o.final_orientation = tilt * o.final_orientation;
        (nb, o, dt_imp)
    }

    /// Integrate `b` backwards by `duration` (s) in free flight (the approach to a DEM drop start,
    /// which begins touching the wall): steps of at most MAX_FLIGHT_STEP.
    pub fn back_trace(&self, mut b: RigidBody, duration: f64) -> RigidBody {
        let n = (duration / MAX_FLIGHT_STEP).ceil().max(1.0);
        let h = duration / n;
        for _ in 0..n as usize {
            self.free_step(&mut b, -h);
        }
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::air::DragLaw;
    use crate::dem::material::ContactMaterial;
    use crate::dem::shape::{Shape, Sphere};

    fn sphere_impactor() -> Impactor {
        let s = Shape::Sphere(Sphere { radius: 70e-6 });
        Impactor::new(s, ContactMaterial::default()).unwrap()
    }

    #[test]
    fn vacuum_free_fall_is_exact() {
        let imp = sphere_impactor();
        let air = Air {
            drag: DragLaw::None,
            rotational_damping: false,
            ..Air::default()
        };
        let fl = Flyer::new(&imp, air);
        let mut b = RigidBody::new(imp.mass, imp.inertia);
        b.x = Vector3::new(0.0, 0.1, 0.0);
        b.v = Vector3::new(0.1, 0.0, 0.0);
        let f = fl.fly(b, 0.0, &[0.05, 0.1], &|_, _| false);
        assert_eq!(f.samples.len(), 2);
        let p = f.samples[1];
        assert!((p.x.y - (0.1 - 0.5 * 9.81 * 0.01)).abs() < 1e-12);
        assert!((p.x.x - 0.01).abs() < 1e-12);
        assert!(f.impacts.is_empty());
    }

    #[test]
    fn falls_to_terminal_velocity_hits_wall_and_rebounds_with_input_cor() {
        let imp = sphere_impactor();
        let fl = Flyer::new(&imp, Air::default());
        let vt = fl.terminal_velocity();
        let mut b = RigidBody::new(imp.mass, imp.inertia);
        b.x = Vector3::new(0.0, 0.150, 0.0);
        let times: Vec<f64> = (1..=2000).map(|i| i as f64 * 5e-4).collect();
        let f = fl.fly(b, 0.0, &times, &|_, n| n >= 1);
        let hit = &f.impacts[0];
        let v1 = hit.outcome.v1.norm();
        // After 150 mm of fall the speed is within 2 % of terminal.
        assert!((v1 - vt).abs() / vt < 0.02, "v1 {v1} vt {vt}");
        let e = hit.outcome.v2.norm() / v1;
        assert!((e - 0.536).abs() < 0.01, "e {e}");
        assert_eq!(f.end, FlightEnd::Done);
        // The samples are continuous through the impact and on the requested times.
        for w in f.samples.windows(2) {
            assert!((w[1].t - w[0].t - 5e-4).abs() < 1e-12);
            assert!((w[1].x - w[0].x).norm() < 1e-3);
        }
    }

    #[test]
    fn back_trace_inverts_forward_flight() {
        let imp = sphere_impactor();
        let fl = Flyer::new(&imp, Air::default());
        let mut b = RigidBody::new(imp.mass, imp.inertia);
        b.x = Vector3::new(0.0, 0.01, 0.0);
        b.v = Vector3::new(0.05, -0.6, 0.01);
        b.set_omega(Vector3::new(100.0, -50.0, 300.0));
        let back = fl.back_trace(b, 0.01);
        let mut fwd = back;
        for _ in 0..20 {
            fl.free_step(&mut fwd, 5e-4);
        }
        assert!((fwd.x - b.x).norm() < 1e-10);
        assert!((fwd.v - b.v).norm() < 1e-9);
        assert!((fwd.omega() - b.omega()).norm() < 1e-6);
    }
}
