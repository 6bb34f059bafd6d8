//! Effects that change one impact before it is simulated: the feeder's spin, the local tilt of a
//! rough substrate, the velocity-dependent COR of elastic-plastic contact and the shape drawn from
//! a population. Every draw comes from a per-particle RNG (`dem::drop::particle_rng`), so results stay
//! independent of the thread count and equal strengths reuse equal random numbers.

use nalgebra::{UnitQuaternion, Vector3};
use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};

use crate::dem::drop::ImpactStart;
use crate::dem::drop::particle_rng;
use crate::dem::shape::{Clump, Shape, ShapeError, ShapeGeometry, Superquadric};

const TAG_SPIN: u64 = 1;
const TAG_TILT: u64 = 2;
const TAG_SHAPE: u64 = 3;

fn normal(rng: &mut rand_pcg::Pcg64) -> f64 {
    StandardNormal.sample(rng)
}

/// Isotropic random spin (rad/s, world) with RMS rotational frequency `rms_rev_s`: each
/// component N(0, (2 pi rms)^2 / 3).
pub fn feeder_spin(seed: u64, index: u64, rms_rev_s: f64) -> Vector3<f64> {
    if rms_rev_s <= 0.0 {
        return Vector3::zeros();
    }
    let mut rng = particle_rng(seed, index, TAG_SPIN);
    let s = std::f64::consts::TAU * rms_rev_s / 3f64.sqrt();
    Vector3::new(normal(&mut rng), normal(&mut rng), normal(&mut rng)) * s
}

/// The local wall frame of a rough substrate: a rotation taking the flat wall's normal (+y) to the
/// local normal, tilted about a random horizontal axis with RMS angle `rms_deg` (both horizontal
/// components of the rotation vector N(0, rms^2/2)). Redrawn (up to 20 times, then untilted) when
/// the particle would not approach the tilted wall (v . n > -0.05 |v|).
pub fn wall_tilt(seed: u64, index: u64, rms_deg: f64, v: &Vector3<f64>) -> UnitQuaternion<f64> {
    if rms_deg <= 0.0 {
        return UnitQuaternion::identity();
    }
    let mut rng = particle_rng(seed, index, TAG_TILT);
    let s = rms_deg.to_radians() / 2f64.sqrt();
    for _ in 0..20 {
        let r = Vector3::new(normal(&mut rng) * s, 0.0, normal(&mut rng) * s);
        let q = UnitQuaternion::from_scaled_axis(r);
        if v.dot(&(q * Vector3::y())) < -0.05 * v.norm() {
            return q;
        }
    }
    UnitQuaternion::identity()
}

/// A start expressed in the tilted wall's frame (`tilt` maps wall frame to world).
pub fn into_wall_frame(start: &ImpactStart, tilt: &UnitQuaternion<f64>) -> ImpactStart {
    let inv = tilt.inverse();
    ImpactStart {
        orientation: inv * start.orientation,
        velocity: inv * start.velocity,
        spin: inv * start.spin,
    }
}

/// Thornton and Ning (1998) restitution of an elastic-perfectly-plastic sphere at normal impact
/// speed `v` with yield velocity `v_y` (1 for v <= v_y):
/// e = sqrt(6 sqrt3 / 5) sqrt(1 - r^2/6) (r / (r + 2 sqrt(6/5 - r^2/5)))^(1/4), r = v_y / v.
pub fn thornton_ning(v: f64, v_y: f64) -> f64 {
    if v_y <= 0.0 {
        return 0.0;
    }
    if v <= v_y || v.is_nan() {
        return 1.0;
    }
    let r = v_y / v;
    (6.0 * 3f64.sqrt() / 5.0).sqrt()
        * (1.0 - r * r / 6.0).sqrt()
        * (r / (r + 2.0 * (1.2 - r * r / 5.0).sqrt())).powf(0.25)
}

/// The input COR of an impact at normal speed `v_n` with plasticity strength `inv_vy` = 1/v_y (s/m).
pub fn plastic_cor(cor: f64, v_n: f64, inv_vy: f64) -> f64 {
    if inv_vy <= 0.0 {
        return cor;
    }
    (cor * thornton_ning(v_n, 1.0 / inv_vy)).clamp(1e-3, 1.0)
}

/// Levels of the standard normal used for the shape set: the midpoints of 9 equal-probability bins
/// (Phi^-1((k + 0.5)/9)), so a set of 9 shapes stands for the lognormal population.
pub const SHAPE_LEVELS: [f64; 9] = [
    -1.5932, -0.9674, -0.5895, -0.2822, 0.0, 0.2822, 0.5895, 0.9674, 1.5932,
];

/// Which member of the shape set particle `index` gets.
pub fn shape_level(seed: u64, index: u64) -> usize {
    particle_rng(seed, index, TAG_SHAPE).random_range(0..SHAPE_LEVELS.len())
}

/// `shape` stretched by `f` along its axis of least inertia, volume kept: a clump's member centres
/// move apart along that axis by f (radii, and so Eq. 20's volume, unchanged); a superquadric's c
/// grows by f^(2/3) and a, b shrink by f^(-1/3).
pub fn stretch(shape: &Shape, f: f64, density: f64) -> Result<Shape, ShapeError> {
    let long = {
        let i = shape.mass_properties(density).inertia;
        (0..3).min_by(|&a, &b| i[a].total_cmp(&i[b])).unwrap_or(2)
    };
    match shape {
        Shape::Clump(c) => {
            let spheres: Vec<(Vector3<f64>, f64)> = c
                .centers
                .iter()
                .zip(&c.radii)
                .map(|(p, r)| {
                    let mut p = *p;
                    p[long] *= f;
                    (p, *r)
                })
                .collect();
            Ok(Shape::Clump(Clump::new(&spheres)?))
        }
        Shape::Superquadric(s) => {
            let mut h = [s.a, s.b, s.c];
            for (k, v) in h.iter_mut().enumerate() {
                *v *= if k == long {
                    f.powf(2.0 / 3.0)
                } else {
                    f.powf(-1.0 / 3.0)
                };
            }
            Ok(Shape::Superquadric(Superquadric::new(
                h[0], h[1], h[2], s.n1, s.n2,
            )?))
        }
        Shape::Sphere(_) => Ok(shape.clone()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thornton_ning_is_continuous_and_falls_as_quarter_power() {
        assert_eq!(thornton_ning(0.5, 1.0), 1.0);
        assert!((thornton_ning(1.0001, 1.0) - 1.0).abs() < 0.02);
        let (a, b) = (thornton_ning(10.0, 0.01), thornton_ning(160.0, 0.01));
        // Far above yield e ~ v^(-1/4): 16 times the speed halves e.
        assert!((a / b - 2.0).abs() < 0.02, "{a} {b}");
        assert!(plastic_cor(0.536, 0.635, 10.0) < 0.536 * 0.8);
        assert_eq!(plastic_cor(0.536, 0.635, 0.0), 0.536);
    }

    #[test]
    fn tilt_has_the_requested_rms_angle() {
        let v = Vector3::new(0.05, -0.635, 0.0);
        let n = 4000;
        let ms: f64 = (0..n)
            .map(|i| wall_tilt(3, i, 5.0, &v).angle().powi(2))
            .sum::<f64>()
            / n as f64;
        assert!((ms.sqrt().to_degrees() - 5.0).abs() < 0.2, "{}", ms.sqrt());
        let w: f64 = (0..n)
            .map(|i| feeder_spin(3, i, 100.0).norm_squared())
            .sum::<f64>()
            / n as f64;
        assert!((w.sqrt() / std::f64::consts::TAU - 100.0).abs() < 3.0);
    }

    #[test]
    fn stretch_keeps_volume_and_changes_aspect() {
        let sq = Shape::Superquadric(Superquadric::spheroid(199e-6, 148e-6).unwrap());
        let st = stretch(&sq, 1.3, 1500.0).unwrap();
        let (m0, m1) = (sq.mass_properties(1500.0), st.mass_properties(1500.0));
        assert!((m0.mass - m1.mass).abs() / m0.mass < 1e-9);
        if let Shape::Superquadric(s) = st {
            assert!((s.c / s.a - 1.3 * 199.0 / 148.0).abs() < 1e-9);
        } else {
            panic!("not a superquadric");
        }
    }
}
