//! The paper's Appendix A contact law (Hertzian spring-dashpot, as LIGGGHTS `gran model hertz
//! tangential history`), for one contact.
//!
//! Normal: F_n = k_n d - eta_n v_n with k_n = 4/3 E* sqrt(R* d) (Eq. A.4),
//! eta_n = alpha(e) sqrt(k_n m*) (Eq. A.5), v_n the normal velocity of the contact point (< 0 when
//! approaching). Tangential (Eq. A.6-A.8): a spring on the accumulated tangential displacement xi,
//! k_t = 8 G* sqrt(R* d), eta_t = sqrt(2/3) alpha(e) sqrt(k_t m*). Eq. A.8 as printed is this
//! sqrt(2/3) factor, identical to LIGGGHTS' gamma_t = -2 sqrt(5/6) beta sqrt(S_t m*). Coulomb limit
//! mu |F_n| on the spring force; when it is exceeded the spring is rescaled to the limit and the
//! tangential dashpot is off (LIGGGHTS' rule).

use nalgebra::Vector3;

use crate::dem::material::{ContactMaterial, NormalForce};

/// Damping ratio of Eq. A.9: alpha(e) = -sqrt(5) ln e / sqrt(ln^2 e + pi^2).
pub fn alpha(e: f64) -> f64 {
    if e <= 0.0 {
        return 5f64.sqrt();
    }
    let l = e.ln();
    -(5f64.sqrt()) * l / (l * l + std::f64::consts::PI * std::f64::consts::PI).sqrt()
}

/// Coefficient of restitution of a sphere's normal impact under the clamped law with damping
/// ratio `a`. The Hertz law with eta ~ sqrt(k_n m*) is scale-free, so e depends on `a` alone:
/// integrate the dimensionless x'' = -max(0, 4/3 x^1.5 + a sqrt(4/3) x^0.25 x') once.
pub fn e_clamped(a: f64) -> f64 {
    let steps = 5_000.0;
    let dt = 3.0 / steps;
    let (mut x, mut v) = (0.0f64, 1.0f64); // x = overlap, v = dx/dt
    for _ in 0..1_000_000 {
        x += v * dt * 0.5;
        let xs = x.max(0.0);
        let kn = 4.0 / 3.0 * xs.sqrt();
        let f = (kn * xs + a * kn.sqrt() * v).max(0.0);
        v -= f * dt;
        x += v * dt * 0.5;
        if x <= 0.0 {
            return -v;
        }
    }
    0.0
}

/// Damping ratio that makes the clamped law give a sphere the restitution `e` (bisection on
/// [`e_clamped`]; e_clamped decreases with the damping ratio). Thornton et al. (2013) showed the
/// clamped law needs such a remapping and fitted one; solving it here avoids the fit's error.
pub fn alpha_clamped(e: f64) -> f64 {
    if e >= 1.0 {
        return 0.0;
    }
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    while e_clamped(hi) > e && hi < 1e6 {
        hi *= 2.0;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if e_clamped(mid) > e {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Undamped Hertz contact time of a sphere on a flat wall: 2.868 (m*^2 / (R* E*^2 v))^(1/5).
pub fn contact_time(m_star: f64, r_star: f64, e_star: f64, v: f64) -> f64 {
    2.868 * (m_star * m_star / (r_star * e_star * e_star * v)).powf(0.2)
}

/// Undamped Hertz maximum overlap: (15 m* v^2 / (16 E* sqrt(R*)))^(2/5).
pub fn max_overlap(m_star: f64, r_star: f64, e_star: f64, v: f64) -> f64 {
    (15.0 * m_star * v * v / (16.0 * e_star * r_star.sqrt())).powf(0.4)
}

/// The law with its constants resolved once per run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HertzLaw {
    pub e_star: f64,
    pub g_star: f64,
    pub friction: f64,
    /// Damping ratio actually used (alpha(e), or the corrected one).
    pub alpha: f64,
    pub clamp: bool,
}

/// The force one contact exerts on the particle at this step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactForce {
    /// Signed normal force along the wall normal (positive pushes the particle off).
    pub normal: f64,
    /// Tangential force (world frame, in the tangent plane).
    pub tangential: Vector3<f64>,
    pub sliding: bool,
}

/// [`alpha_clamped`] interpolated (Catmull-Rom) on a table of 512 restitutions in [0.1, 1]
/// built once: for a law built per impact (a velocity-dependent COR), where solving the bisection
/// each time would cost more than the impact. Within 1e-3 relative of it (the integration behind
/// [`e_clamped`] has a stepping jitter of that order itself; unit test); outside the
/// table the exact solution.
pub fn alpha_clamped_tabulated(e: f64) -> f64 {
    const N: usize = 512;
    const LO: f64 = 0.1;
    static TABLE: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    if !(LO..=1.0).contains(&e) {
        return alpha_clamped(e);
    }
    let h = (1.0 - LO) / (N - 1) as f64;
    let t = TABLE.get_or_init(|| (0..N).map(|i| alpha_clamped(LO + h * i as f64)).collect());
    let x = (e - LO) / h;
    let i = (x.floor() as usize).min(N - 2);
    let u = x - i as f64;
    let p = |k: isize| -> f64 {
        let k = (i as isize + k).clamp(0, N as isize - 1) as usize;
        t[k]
    };
    let (p0, p1, p2, p3) = (p(-1), p(0), p(1), p(2));
    0.5 * (2.0 * p1
        + (-p0 + p2) * u
        + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * u * u
        + (-p0 + 3.0 * p1 - 3.0 * p2 + p3) * u * u * u)
}

impl HertzLaw {
    pub fn new(m: &ContactMaterial) -> Self {
        Self::with_alpha(m, alpha_clamped)
    }

    /// As [`new`](Self::new) with the clamped-corrected damping from the table
    /// ([`alpha_clamped_tabulated`]): for laws built per impact.
    pub fn new_tabulated(m: &ContactMaterial) -> Self {
        Self::with_alpha(m, alpha_clamped_tabulated)
    }

    fn with_alpha(m: &ContactMaterial, clamped: fn(f64) -> f64) -> Self {
        let (alpha, clamp) = match m.normal_force {
            NormalForce::Tensile => (alpha(m.cor), false),
            NormalForce::Clamped => (alpha(m.cor), true),
            NormalForce::ClampedCorrected => (clamped(m.cor), true),
        };
        Self {
            e_star: m.e_star(),
            g_star: m.g_star(),
            friction: m.friction,
            alpha,
            clamp,
        }
    }

    /// Force at overlap `d` > 0 with the contact point moving at `v_n` along the unit normal `n`
    /// and `v_t` in the tangent plane. `xi` is the contact's tangential spring, updated here by
    /// `v_t dt` after projecting it on the tangent plane.
    #[allow(clippy::too_many_arguments)]
    pub fn force(
        &self,
        d: f64,
        r_star: f64,
        m_star: f64,
        n: &Vector3<f64>,
        v_n: f64,
        v_t: &Vector3<f64>,
        xi: &mut Vector3<f64>,
        dt: f64,
    ) -> ContactForce {
        let root = (r_star * d).sqrt();
        let kn = 4.0 / 3.0 * self.e_star * root;
        let mut f_n = kn * d - self.alpha * (kn * m_star).sqrt() * v_n;
        if self.clamp {
            f_n = f_n.max(0.0);
        }
        *xi -= n * n.dot(xi);
        *xi += v_t * dt;
        let kt = 8.0 * self.g_star * root;
        let spring = kt * xi.norm();
        let limit = self.friction * f_n.abs();
        if spring > limit {
            let tangential = if spring > 0.0 {
                let t = *xi * (-limit / xi.norm());
                *xi = -t / kt;
                t
            } else {
                Vector3::zeros()
            };
            ContactForce {
                normal: f_n,
                tangential,
                sliding: true,
            }
        } else {
            let eta_t = (2.0f64 / 3.0).sqrt() * self.alpha * (kt * m_star).sqrt();
            ContactForce {
                normal: f_n,
                tangential: -*xi * kt - v_t * eta_t,
                sliding: false,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clamped_law_restitution_and_its_correction() {
        // The tensile law's mapping gives the clamped law a higher e (input 0.536 -> about 0.579).
        let e = e_clamped(alpha(0.536));
        assert!((e - 0.579).abs() < 0.002, "{e}");
        for e in [0.05, 0.1013, 0.3, 0.536, 0.61, 0.9, 0.995] {
            let (x, t) = (alpha_clamped(e), alpha_clamped_tabulated(e));
            assert!((t - x).abs() < 1e-3 * x + 1e-6, "{e}: {t} vs {x}");
        }
        let a = alpha_clamped(0.536);
        assert!(a > alpha(0.536));
        assert!((e_clamped(a) - 0.536).abs() < 1e-6);
        assert_eq!(alpha(1.0), 0.0);
    }

    #[test]
    fn sliding_rescales_spring_and_switches_damping_off() {
        let law = HertzLaw::new(&ContactMaterial::default());
        let n = Vector3::y();
        let mut xi = Vector3::zeros();
        let vt = Vector3::new(1.0, 0.0, 0.0);
        let f = law.force(1e-6, 5e-5, 1e-9, &n, -0.5, &vt, &mut xi, 1e-3);
        assert!(f.sliding);
        let limit = law.friction * f.normal.abs();
        assert!((f.tangential.norm() - limit).abs() < 1e-12 * limit.max(1.0));
        assert!(f.tangential.x < 0.0);
        // The spring now holds exactly the limit force.
        let kt = 8.0 * law.g_star * (5e-5f64 * 1e-6).sqrt();
        assert!((kt * xi.norm() - limit).abs() < 1e-9 * limit);
    }
}
