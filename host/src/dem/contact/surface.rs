//! Surface forces beside the Hertz law at every wall contact: DMT-type adhesion and rolling
//! resistance. `drop::impact` calls [`SurfaceForces::apply`] after the Hertz law; with both
//! strengths 0 (the default) it changes nothing. The diagnosis switches them on as the `adhesion`
//! and `rolling_resistance` effects.

use nalgebra::Vector3;

use super::WallContact;

/// Per-contact extras (SI). Default: none.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SurfaceForces {
    /// Surface energy w (J/m^2) of the DMT pull-off force 2 pi w R*.
    pub surface_energy: f64,
    /// Rolling-resistance coefficient mu_r (dimensionless).
    pub rolling: f64,
}

impl SurfaceForces {
    pub fn is_off(&self) -> bool {
        self.surface_energy == 0.0 && self.rolling == 0.0
    }

    /// Adjust the contact force `fc` (world) of contact `c` and return an extra torque.
    /// `f_n` is the Hertz normal force, `v_n` the normal velocity of the contact point (> 0 when
    /// separating), `omega` the body's angular velocity, `i_min` its smallest principal moment.
    ///
    /// Adhesion: the DMT pull-off force acts on the unloading branch only (the contact formed under
    /// load resists separation; on the loading branch the neck has not formed), so each contact
    /// dissipates about F_ad d_max. Relative to the kinetic energy (~v^2, d_max ~ v^0.8) that loss
    /// grows as the impact speed falls. The pull is capped at the Hertz force, so the net normal
    /// force never turns attractive and the contact still separates (no capture).
    ///
    /// Rolling resistance: a constant torque mu_r R* |F_n| against the spin component in the
    /// tangent plane, capped so it cannot reverse that spin within one step.
    #[allow(clippy::too_many_arguments)]
    pub fn apply(
        &self,
        c: &WallContact,
        normal: &Vector3<f64>,
        f_n: f64,
        v_n: f64,
        omega: &Vector3<f64>,
        i_min: f64,
        dt: f64,
        fc: &mut Vector3<f64>,
    ) -> Vector3<f64> {
        if self.surface_energy > 0.0 && v_n > 0.0 && f_n > 0.0 {
            let pull = 2.0 * std::f64::consts::PI * self.surface_energy * c.r_star;
            *fc -= normal * pull.min(f_n);
        }
        if self.rolling > 0.0 {
            let w_t = omega - normal * normal.dot(omega);
            let w = w_t.norm();
            if w > 0.0 {
                let m = (self.rolling * c.r_star * f_n.abs()).min(w * i_min / dt);
                return -w_t * (m / w);
            }
        }
        Vector3::zeros()
    }
}
