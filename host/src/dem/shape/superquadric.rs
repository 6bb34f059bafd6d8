//! Superquadric (Eq. 24): ((|x|/a)^n2 + (|y|/b)^n2)^(n1/n2) + (|z|/c)^n1 = 1 in the body frame,
//! half-lengths a, b, c, blockiness n1, n2 >= 2. Its axes are principal axes by symmetry.
//! Volume and inertia in closed form after Jaklic, Leonardis and Solina (2000), with their
//! eps1 = 2/n1, eps2 = 2/n2. The support point (the surface point furthest along a direction) and
//! the Gaussian curvature there, which the wall contact needs, are in closed form too.
//!
//! Contact radius: R* = 1/sqrt(K) with K the Gaussian curvature of the surface at the deepest
//! point, i.e. the geometric mean sqrt(R1 R2) of the principal radii (the usual Hertz equivalent
//! radius of a non-spherical convex body on a plane). It is capped at max(a,b,c)^2/min(a,b,c), the
//! largest radius an ellipsoid with these half-lengths has, so flat faces (n > 2) stay finite.

use nalgebra::{Matrix3, Vector3};

use super::{MassProps, ShapeError, ShapeGeometry};

#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Superquadric {
    pub a: f64,
    pub b: f64,
    pub c: f64,
    pub n1: f64,
    pub n2: f64,
}

fn beta(x: f64, y: f64) -> f64 {
    (libm::lgamma(x) + libm::lgamma(y) - libm::lgamma(x + y)).exp()
}

impl Superquadric {
    pub fn new(a: f64, b: f64, c: f64, n1: f64, n2: f64) -> Result<Self, ShapeError> {
        let pos = |v: f64| v > 0.0 && v.is_finite();
        if !(pos(a) && pos(b) && pos(c)) {
            return Err(ShapeError::Invalid(format!(
                "superquadric half-lengths must be > 0, got {a}, {b}, {c}"
            )));
        }
        let (lo, hi) = (super::clump::MIN_RADIUS, super::clump::MAX_RADIUS);
        if [a, b, c].iter().any(|v| !(lo..=hi).contains(v)) {
            return Err(ShapeError::Invalid(format!(
                "superquadric half-lengths {a:e}, {b:e}, {c:e} m: each must lie in {lo:e}..={hi:e} m (the \
                 time step scales with the size: a degenerate one never finishes)"
            )));
        }
        if !(n1 >= 2.0 && n2 >= 2.0 && n1.is_finite() && n2.is_finite()) {
            return Err(ShapeError::Invalid(format!(
                "superquadric blockiness must be >= 2 (convex), got n1 = {n1}, n2 = {n2}"
            )));
        }
        Ok(Self { a, b, c, n1, n2 })
    }

    /// The paper's ellipsoid: a = b = Lminor/2, c = Lmajor/2, n1 = n2 = 2 (full axis lengths given).
    pub fn spheroid(major: f64, minor: f64) -> Result<Self, ShapeError> {
        Self::new(minor / 2.0, minor / 2.0, major / 2.0, 2.0, 2.0)
    }

    pub fn volume(&self) -> f64 {
        let (e1, e2) = (2.0 / self.n1, 2.0 / self.n2);
        2.0 * self.a
            * self.b
            * self.c
            * e1
            * e2
            * beta(e1 / 2.0 + 1.0, e1)
            * beta(e2 / 2.0, e2 / 2.0)
    }

    /// Eq. 24: negative inside, zero on the surface, positive outside (body frame).
    pub fn inside_outside(&self, p: [f64; 3]) -> f64 {
        let xy = (p[0] / self.a).abs().powf(self.n2) + (p[1] / self.b).abs().powf(self.n2);
        xy.powf(self.n1 / self.n2) + (p[2] / self.c).abs().powf(self.n1) - 1.0
    }

    /// Largest curvature radius of an ellipsoid with these half-lengths (cap of the contact radius).
    pub fn max_curvature_radius(&self) -> f64 {
        let hi = self.a.max(self.b).max(self.c);
        let lo = self.a.min(self.b).min(self.c);
        hi * hi / lo
    }
}

impl ShapeGeometry for Superquadric {
    fn mass_properties(&self, density: f64) -> MassProps {
        let (a, b, c) = (self.a, self.b, self.c);
        let (e1, e2) = (2.0 / self.n1, 2.0 / self.n2);
        let k = 0.5 * density * a * b * c * e1 * e2;
        let t1 = beta(1.5 * e2, 0.5 * e2) * beta(0.5 * e1, 2.0 * e1 + 1.0);
        let t2 = 4.0 * c * c * beta(0.5 * e2, 0.5 * e2 + 1.0) * beta(1.5 * e1, e1 + 1.0);
        MassProps {
            mass: density * self.volume(),
            inertia: Vector3::new(
                k * (b * b * t1 + t2),
                k * (a * a * t1 + t2),
                k * (a * a + b * b) * t1,
            ),
        }
    }
    fn bounding_radius(&self) -> f64 {
        // The superquadric lies inside its box; for n <= 2 also inside the ellipsoid, whose
        // radius is max(a, b, c). The box diagonal bounds every case.
        if self.n1 <= 2.0 && self.n2 <= 2.0 {
            self.a.max(self.b).max(self.c)
        } else {
            (self.a * self.a + self.b * self.b + self.c * self.c).sqrt()
        }
    }
    fn max_contact_radius(&self) -> f64 {
        self.max_curvature_radius()
    }
    fn lowest_offset(&self, rot: &Matrix3<f64>) -> f64 {
        (rot * lowest_point(self, rot)).y
    }
}

/// The surface point of `s` (body frame) furthest along the direction `d` (need not be unit).
///
/// Lagrange's condition d = lambda grad f gives, with p, q, r = |d_x| a, |d_y| b, |d_z| c,
/// m = n/(n-1): x/a = t p^(1/(n2-1)), y/b = t q^(1/(n2-1)), P = p^m2 + q^m2,
/// z/c = t r^(1/(n1-1)) P^((n1-n2)/(n2 (n1-1))), and t from the surface equation
/// t^n1 (P^(n1/n2) + r^m1 P^(n1 (n1-n2)/(n2 (n1-1)))) = 1.
pub fn support(s: &Superquadric, d: &Vector3<f64>) -> Vector3<f64> {
    let (n1, n2) = (s.n1, s.n2);
    if n1 == 2.0 && n2 == 2.0 {
        // Ellipsoid (the paper's case): the same formula without powers.
        let w = Vector3::new(s.a * s.a * d.x, s.b * s.b * d.y, s.c * s.c * d.z);
        return w / w.dot(d).sqrt();
    }
    let p = (d.x * s.a).abs();
    let q = (d.y * s.b).abs();
    let r = (d.z * s.c).abs();
    let big_p = p.powf(n2 / (n2 - 1.0)) + q.powf(n2 / (n2 - 1.0));
    let (u, v, w) = if big_p == 0.0 {
        (0.0, 0.0, 1.0)
    } else {
        let e = (n1 - n2) / (n2 * (n1 - 1.0));
        let pe = big_p.powf(e);
        let sum = big_p.powf(n1 / n2) + r.powf(n1 / (n1 - 1.0)) * big_p.powf(n1 * e);
        let t = sum.powf(-1.0 / n1);
        let inv = 1.0 / (n2 - 1.0);
        (
            t * p.powf(inv),
            t * q.powf(inv),
            t * r.powf(1.0 / (n1 - 1.0)) * pe,
        )
    };
    Vector3::new(
        s.a * u.copysign(d.x),
        s.b * v.copysign(d.y),
        s.c * w.copysign(d.z),
    )
}

/// Gaussian curvature of the surface f = 0 of Eq. 24 at the body-frame point `x`:
/// K = g^T adj(H) g / |g|^4 with the gradient g and Hessian H of f.
pub fn gaussian_curvature(s: &Superquadric, x: &Vector3<f64>) -> f64 {
    let (n1, n2) = (s.n1, s.n2);
    if n1 == 2.0 && n2 == 2.0 {
        // Ellipsoid: K = 1 / (a^2 b^2 c^2 (x^2/a^4 + y^2/b^4 + z^2/c^4)^2).
        let (a2, b2, c2) = (s.a * s.a, s.b * s.b, s.c * s.c);
        let q = x.x * x.x / (a2 * a2) + x.y * x.y / (b2 * b2) + x.z * x.z / (c2 * c2);
        return 1.0 / (a2 * b2 * c2 * q * q);
    }
    let pw = n1 / n2;
    let u = (x.x / s.a).abs();
    let v = (x.y / s.b).abs();
    let w = (x.z / s.c).abs();
    let sm = (u.powf(n2) + v.powf(n2)).max(1e-300);
    let (sx, sy, sz) = (x.x.signum(), x.y.signum(), x.z.signum());
    let s1 = sm.powf(pw - 1.0);
    let gx = n1 * s1 * u.powf(n2 - 1.0) * sx / s.a;
    let gy = n1 * s1 * v.powf(n2 - 1.0) * sy / s.b;
    let gz = n1 * w.powf(n1 - 1.0) * sz / s.c;
    // The S^(p-2) cross terms vanish when n1 = n2 (and would read 0 * inf at the poles).
    let cross = if pw != 1.0 {
        n1 * (pw - 1.0) * sm.powf(pw - 2.0) * n2
    } else {
        0.0
    };
    let hxx =
        (cross * u.powf(2.0 * n2 - 2.0) + n1 * s1 * (n2 - 1.0) * u.powf(n2 - 2.0)) / (s.a * s.a);
    let hyy =
        (cross * v.powf(2.0 * n2 - 2.0) + n1 * s1 * (n2 - 1.0) * v.powf(n2 - 2.0)) / (s.b * s.b);
    let hxy = cross * u.powf(n2 - 1.0) * v.powf(n2 - 1.0) * sx * sy / (s.a * s.b);
    let hzz = n1 * (n1 - 1.0) * w.powf(n1 - 2.0) / (s.c * s.c);
    let h = Matrix3::new(hxx, hxy, 0.0, hxy, hyy, 0.0, 0.0, 0.0, hzz);
    let g = Vector3::new(gx, gy, gz);
    let adj = adjugate(&h);
    let g2 = g.norm_squared();
    (g.transpose() * adj * g)[0] / (g2 * g2)
}

fn adjugate(m: &Matrix3<f64>) -> Matrix3<f64> {
    let c = |r0: usize, r1: usize, c0: usize, c1: usize| {
        m[(r0, c0)] * m[(r1, c1)] - m[(r0, c1)] * m[(r1, c0)]
    };
    // Transpose of the cofactor matrix.
    Matrix3::new(
        c(1, 2, 1, 2),
        -c(0, 2, 1, 2),
        c(0, 1, 1, 2),
        -c(1, 2, 0, 2),
        c(0, 2, 0, 2),
        -c(0, 1, 0, 2),
        c(1, 2, 0, 1),
        -c(0, 2, 0, 1),
        c(0, 1, 0, 1),
    )
}

/// Curvature radius used as R* at the body-frame surface point `x` (module docs).
pub fn contact_radius(s: &Superquadric, x: &Vector3<f64>) -> f64 {
    let cap = s.max_curvature_radius();
    let k = gaussian_curvature(s, x);
    if k.is_finite() && k > 0.0 {
        (1.0 / k.sqrt()).min(cap)
    } else {
        cap
    }
}

/// The body-frame point of `s` lowest along the world y axis, for body-to-world rotation `rot`.
pub fn lowest_point(s: &Superquadric, rot: &Matrix3<f64>) -> Vector3<f64> {
    let up_body = rot.row(1).transpose();
    support(s, &(-up_body))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn sphere_and_ellipsoid_in_closed_form() {
        let s = Superquadric::new(2.0, 2.0, 2.0, 2.0, 2.0).unwrap();
        let m = s.mass_properties(3.0);
        let v = 4.0 / 3.0 * std::f64::consts::PI * 8.0;
        assert!((m.mass / (3.0 * v) - 1.0).abs() < 1e-12);
        assert!((m.inertia.x / (0.4 * m.mass * 4.0) - 1.0).abs() < 1e-12);
        let e = Superquadric::new(1.0, 2.0, 3.0, 2.0, 2.0).unwrap();
        let m = e.mass_properties(1.0);
        let i_ref = Vector3::new(4.0 + 9.0, 1.0 + 9.0, 1.0 + 4.0) * (m.mass / 5.0);
        assert!((m.inertia - i_ref).norm() < 1e-12 * i_ref.norm());
        assert!(Superquadric::new(1.0, 1.0, 1.0, 1.5, 2.0).is_err());
    }

    #[test]
    fn blocky_volume_and_inertia_match_grid_integration() {
        let s = Superquadric::new(1.0, 0.8, 1.3, 4.0, 3.0).unwrap();
        let m = s.mass_properties(1.0);
        let n = 120;
        let (mut vol, mut ixx, mut izz) = (0.0, 0.0, 0.0);
        let h = [
            2.0 * s.a / n as f64,
            2.0 * s.b / n as f64,
            2.0 * s.c / n as f64,
        ];
        let dv = h[0] * h[1] * h[2];
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    let x = -s.a + (i as f64 + 0.5) * h[0];
                    let y = -s.b + (j as f64 + 0.5) * h[1];
                    let z = -s.c + (k as f64 + 0.5) * h[2];
                    let f = ((x / s.a).abs().powf(s.n2) + (y / s.b).abs().powf(s.n2))
                        .powf(s.n1 / s.n2)
                        + (z / s.c).abs().powf(s.n1);
                    if f <= 1.0 {
                        vol += dv;
                        ixx += (y * y + z * z) * dv;
                        izz += (x * x + y * y) * dv;
                    }
                }
            }
        }
        assert!((m.mass / vol - 1.0).abs() < 5e-3, "{} {vol}", m.mass);
        assert!((m.inertia.x / ixx - 1.0).abs() < 5e-3);
        assert!((m.inertia.z / izz - 1.0).abs() < 5e-3);
    }

    fn f(s: &Superquadric, x: &Vector3<f64>) -> f64 {
        ((x.x / s.a).abs().powf(s.n2) + (x.y / s.b).abs().powf(s.n2)).powf(s.n1 / s.n2)
            + (x.z / s.c).abs().powf(s.n1)
            - 1.0
    }

    #[test]
    fn ellipsoid_support_and_curvature_in_closed_form() {
        let s = Superquadric::new(74e-6, 74e-6, 99.5e-6, 2.0, 2.0).unwrap();
        let d = Vector3::new(0.3, -0.5, 0.8);
        let x = support(&s, &d);
        let scaled = Vector3::new(s.a * s.a * d.x, s.b * s.b * d.y, s.c * s.c * d.z);
        let expect =
            scaled / (d.x * d.x * s.a * s.a + d.y * d.y * s.b * s.b + d.z * d.z * s.c * s.c).sqrt();
        assert!((x - expect).norm() < 1e-15);
        let k = gaussian_curvature(&s, &x);
        // The general Hessian path agrees with the closed form as n -> 2.
        let s_gen = Superquadric::new(s.a, s.b, s.c, 2.0 + 1e-9, 2.0 + 1e-9).unwrap();
        let k_gen = gaussian_curvature(&s_gen, &support(&s_gen, &d));
        let q = x.x * x.x / s.a.powi(4) + x.y * x.y / s.b.powi(4) + x.z * x.z / s.c.powi(4);
        let k_ref = 1.0 / ((s.a * s.b * s.c).powi(2) * q * q);
        assert!((k / k_ref - 1.0).abs() < 1e-9, "{k} {k_ref}");
        assert!((k_gen / k_ref - 1.0).abs() < 1e-6, "{k_gen} {k_ref}");
        let x_gen = support(&s_gen, &d);
        assert!((x_gen - expect).norm() < 1e-6 * s.c);
        // At the tip of the long axis the radius is a^2/c.
        let tip = support(&s, &Vector3::z());
        assert!((contact_radius(&s, &tip) - s.a * s.a / s.c).abs() < 1e-12);
    }

    proptest! {
        #[test]
        fn support_point_is_on_the_surface_and_furthest(
            n1 in 2.0f64..8.0, n2 in 2.0f64..8.0,
            dx in -1.0f64..1.0, dy in -1.0f64..1.0, dz in -1.0f64..1.0,
            ux in -1.0f64..1.0, uy in -1.0f64..1.0, uz in -1.0f64..1.0,
        ) {
            let s = Superquadric::new(1.0, 0.7, 1.6, n1, n2).unwrap();
            let d = Vector3::new(dx, dy, dz);
            prop_assume!(d.norm() > 1e-3);
            let x = support(&s, &d);
            prop_assert!(f(&s, &x).abs() < 1e-9);
            // Any other surface point (a ray from the centre scaled onto the surface) lies no further.
            let u = Vector3::new(ux, uy, uz);
            prop_assume!(u.norm() > 1e-3);
            let scale = (f(&s, &u) + 1.0).powf(-1.0 / n1);
            let y = u * scale;
            prop_assert!(y.dot(&d) <= x.dot(&d) + 1e-9);
        }
    }
}
