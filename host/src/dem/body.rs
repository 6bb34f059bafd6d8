//! Rigid body: Newton for the centroid (Eq. 18), Euler's equations in the body frame (Eq. 19) and a
//! unit quaternion for the orientation (Eq. 25-26).
//!
//! Integrator: velocity Verlet for the translation; for the rotation, half kicks of the body-frame
//! angular momentum by the torque, and the free rotation over a step split symmetrically into exact
//! rotations about the principal axes (1, 2, 3, 2, 1 with half, half, full, half, half steps; the
//! NO_SQUISH-type splitting of Dullweber, Leimkuhler and McLachlan 1997). Each sub-rotation keeps
//! |L| and the space-frame L exactly, and the scheme is symplectic and time-reversible, so a free
//! asymmetric top keeps its energy to O(h^2) without drift.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// A rigid body in its principal frame: body frame origin at the centroid, axes the principal axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidBody {
    pub mass: f64,
    /// Principal moments of inertia (kg m^2).
    pub inertia: Vector3<f64>,
    /// Centroid position (world).
    pub x: Vector3<f64>,
    /// Centroid velocity (world).
    pub v: Vector3<f64>,
    /// Body-to-world rotation.
    pub q: UnitQuaternion<f64>,
    /// Angular momentum in body-frame components.
    pub l_body: Vector3<f64>,
}

impl RigidBody {
    pub fn new(mass: f64, inertia: Vector3<f64>) -> Self {
        Self {
            mass,
            inertia,
            x: Vector3::zeros(),
            v: Vector3::zeros(),
            q: UnitQuaternion::identity(),
            l_body: Vector3::zeros(),
        }
    }

    /// Body-to-world rotation matrix (Eq. 26).
    pub fn rotation(&self) -> Matrix3<f64> {
        *self.q.to_rotation_matrix().matrix()
    }

    /// Angular velocity in body components (Euler's W of Eq. 19).
    pub fn omega_body(&self) -> Vector3<f64> {
        self.l_body.component_div(&self.inertia)
    }

    /// Angular velocity in world components.
    pub fn omega(&self) -> Vector3<f64> {
        self.q * self.omega_body()
    }

    pub fn set_omega(&mut self, omega_world: Vector3<f64>) {
        self.l_body = (self.q.inverse() * omega_world).component_mul(&self.inertia);
    }

    /// Angular momentum in world components.
    pub fn angular_momentum(&self) -> Vector3<f64> {
        self.q * self.l_body
    }

    pub fn kinetic_energy(&self) -> f64 {
        0.5 * self.mass * self.v.norm_squared() + 0.5 * self.l_body.dot(&self.omega_body())
    }

    /// Half a step of force and torque (world frame): v += F/m h/2, L += T h/2.
    pub fn kick(&mut self, force: &Vector3<f64>, torque: &Vector3<f64>, half_dt: f64) {
        self.v += force * (half_dt / self.mass);
        self.l_body += self.q.inverse() * (torque * half_dt);
    }

    /// Force-free motion over `dt`: translation and the split free rotation.
    pub fn drift(&mut self, dt: f64) {
        self.x += self.v * dt;
        let h = 0.5 * dt;
        self.rotate_about::<0>(h);
        self.rotate_about::<1>(h);
        self.rotate_about::<2>(dt);
        self.rotate_about::<1>(h);
        self.rotate_about::<0>(h);
        self.q = UnitQuaternion::new_normalize(self.q.into_inner());
    }

    /// Exact free rotation about principal axis `A` for time `dt`, the other components of the
    /// angular velocity frozen: the body turns by phi = L_A/I_A dt about its axis A, and the body
    /// components of the fixed space-frame L turn by -phi.
    fn rotate_about<const A: usize>(&mut self, dt: f64) {
        let phi = self.l_body[A] / self.inertia[A] * dt;
        if phi == 0.0 {
            return;
        }
        // One sin_cos of the half angle serves the quaternion and (doubled) the momentum.
        let (hs, hc) = sin_cos(0.5 * phi);
        let (s, c) = (2.0 * hs * hc, hc * hc - hs * hs);
        let (j, k) = ((A + 1) % 3, (A + 2) % 3);
        let (lj, lk) = (self.l_body[j], self.l_body[k]);
        self.l_body[j] = c * lj + s * lk;
        self.l_body[k] = -s * lj + c * lk;
        // q * (hc + hs e_A) = (w hc - hs v_A, hc v + hs (w e_A + v x e_A)).
        let q = self.q.into_inner();
        let (w, v) = (q.w, q.imag());
        let mut axis = Vector3::zeros();
        axis[A] = 1.0;
        let imag = v * hc + (axis * w + v.cross(&axis)) * hs;
        // Products of unit quaternions stay unit up to rounding; `drift` renormalises once.
        self.q = UnitQuaternion::new_unchecked(nalgebra::Quaternion::from_parts(
            w * hc - hs * v[A],
            imag,
        ));
    }
}

/// sin and cos; below 0.01 rad (every contact step: omega dt ~ 1e-3) by their Taylor series, whose
/// first omitted terms (x^9/9!, x^10/10!) lie below 1e-16 of the result there.
fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() < 0.01 {
        let x2 = x * x;
        let s = x * (1.0 - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0)));
        let c = 1.0 - x2 / 2.0 * (1.0 - x2 / 12.0 * (1.0 - x2 / 30.0 * (1.0 - x2 / 56.0)));
        (s, c)
    } else {
        x.sin_cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn top() -> RigidBody {
        let mut b = RigidBody::new(2.0, Vector3::new(1.0, 2.0, 3.0));
        b.q = UnitQuaternion::from_euler_angles(0.3, -0.7, 1.1);
        // Near the unstable middle axis: the hardest case for an integrator.
        b.set_omega(Vector3::new(0.05, 2.0, 0.1));
        b.v = Vector3::new(0.1, -0.2, 0.3);
        b
    }

    #[test]
    fn free_asymmetric_top_keeps_energy_and_angular_momentum() {
        let mut b = top();
        let (e0, l0) = (b.kinetic_energy(), b.angular_momentum());
        let dt = 1e-3;
        let mut worst_e = 0.0f64;
        let mut flipped = false;
        for _ in 0..100_000 {
            b.drift(dt);
            worst_e = worst_e.max((b.kinetic_energy() - e0).abs() / e0);
            flipped |= b.omega_body().y < 0.0;
        }
        let dl = (b.angular_momentum() - l0).norm() / l0.norm();
        assert!(worst_e < 1e-5, "energy error {worst_e}");
        assert!(dl < 1e-10, "angular momentum error {dl}");
        assert!((b.q.norm() - 1.0).abs() < 1e-12);
        // It really tumbled (the middle-axis flip), so the test is not trivial.
        assert!(flipped);
    }

    #[test]
    fn torque_free_rotation_matches_fine_reference() {
        // Second order: halving the step quarters the orientation error against a fine run.
        let run = |dt: f64, n: usize| {
            let mut b = top();
            for _ in 0..n {
                b.drift(dt);
            }
            b.q
        };
        let reference = run(1e-5, 100_000);
        let e1 = run(2e-3, 500).angle_to(&reference);
        let e2 = run(1e-3, 1000).angle_to(&reference);
        assert!(e1 / e2 > 3.5 && e1 / e2 < 4.5, "{e1} {e2}");
    }

    proptest::proptest! {
        #[test]
        fn any_free_body_keeps_its_invariants(
            i1 in 0.5f64..3.0, i2 in 0.5f64..3.0, i3 in 0.5f64..3.0,
            w in proptest::array::uniform3(-3.0f64..3.0),
            angles in proptest::array::uniform3(-3.0f64..3.0),
        ) {
            let mut b = RigidBody::new(1.0, Vector3::new(i1, i2, i3));
            b.q = UnitQuaternion::from_euler_angles(angles[0], angles[1], angles[2]);
            b.set_omega(Vector3::from(w));
            let (e0, l0) = (b.kinetic_energy(), b.angular_momentum());
            for _ in 0..2000 {
                b.drift(2e-3);
            }
            let scale = l0.norm().max(1e-12);
            proptest::prop_assert!((b.angular_momentum() - l0).norm() < 1e-11 * scale);
            proptest::prop_assert!((b.kinetic_energy() - e0).abs() <= 1e-3 * e0 + 1e-15);
        }
    }

    #[test]
    fn small_angle_sin_cos_is_exact_to_rounding() {
        for k in -200..=200 {
            let x = f64::from(k) * 0.5e-4 + 1e-7;
            let (s, c) = sin_cos(x);
            assert!(
                (s - x.sin()).abs() <= 5e-16 * x.abs(),
                "{x}: {}",
                s - x.sin()
            );
            assert!((c - x.cos()).abs() <= 5e-16, "{x}: {}", c - x.cos());
        }
    }

    #[test]
    fn kick_applies_newton_and_torque() {
        let mut b = RigidBody::new(2.0, Vector3::new(1.0, 2.0, 3.0));
        b.q = UnitQuaternion::from_euler_angles(0.0, 0.0, 0.5);
        b.kick(
            &Vector3::new(4.0, 0.0, 0.0),
            &Vector3::new(0.0, 0.0, 6.0),
            0.5,
        );
        assert!((b.v.x - 1.0).abs() < 1e-15);
        assert!((b.angular_momentum() - Vector3::new(0.0, 0.0, 3.0)).norm() < 1e-14);
        assert!((b.omega().z - 1.0).abs() < 1e-14); // body z stays world z, I_z = 3
    }
}
