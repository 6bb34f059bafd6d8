//! Camera geometry and the projected silhouette of a body.
//!
//! Orthographic projection along z (the 60 mm lens at ~13.5 mm field of view is close to
//! telecentric over a particle's size). World (x, y) maps to pixel column/row with the image centre
//! at `view_centre_mm`, rows growing downward. A clump projects to one disc per member sphere; a
//! superquadric to the silhouette ellipse of its n1 = n2 = 2 ellipsoid (exact for the paper's
//! ellipsoids; blockier superquadrics are drawn with the ellipsoid of the same half-lengths).
//!
//! Edges: every primitive gets a linear edge ramp of width w = sqrt(1 + b^2) px centred on its
//! outline: one pixel of anti-aliasing (box-filtered coverage) combined with the defocus blur
//! circle b. The blur circle grows linearly with the distance from the focal plane (geometric
//! optics, b = `blur_per_m` |dz|), at the thin lens's rate of Table 1's optics or that of a
//! depth-of-field override ([`super::thin_lens`]). A blurred primitive smaller than its blur circle
//! therefore never reaches full shadow, as a real one. Beyond MERGE_BLUR_PX of blur a clump is
//! drawn as one disc of its volume.
//!
//! Blur conserves the shadow: a defocused image spreads the light a body blocks, it does not block
//! more. A ramp centred on the outline alone would (its integral grows as the ramp widens, to
//! ~w^2 for w >> r, so an out-of-focus particle would cast a large dark blob); each primitive's
//! coverage is therefore scaled by [`shadow_gain`], the body's true shadow area over the ramp's.

use nalgebra::{Matrix2, Matrix3, Vector2};

use super::scenario::Camera;
use super::thin_lens::Optics;
use crate::dem::flight::Pose;
use crate::dem::shape::Shape;

/// Pixel geometry of the camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    pub width: u32,
    pub height: u32,
    /// Pixels per metre.
    pub scale: f64,
    pub centre: [f64; 2],
    pub focus_z: f64,
    /// Blur circle diameter per metre of defocus (px/m).
    pub blur_per_m: f64,
    pub frame_rate: f64,
    pub exposure: f64,
}

impl View {
    /// The view of a valid camera (`Scenario::validate`, [`Optics::of`]).
    pub fn new(c: &Camera) -> Self {
        Self {
            width: c.width,
            height: c.height,
            scale: c.scale_px_per_mm * 1e3,
            centre: [c.view_centre_mm[0] * 1e-3, c.view_centre_mm[1] * 1e-3],
            focus_z: c.focus_z_mm * 1e-3,
            // A camera `Scenario::validate` refused has no blur (NaN): nothing renders from it.
            blur_per_m: Optics::of(c).map_or(f64::NAN, |o| o.blur_px_per_mm * 1e3),
            frame_rate: c.frame_rate_hz,
            exposure: c.exposure_s,
        }
    }

    /// Pixel coordinates (column, row) of world (x, y).
    pub fn to_px(&self, x: f64, y: f64) -> (f64, f64) {
        (
            (x - self.centre[0]) * self.scale + 0.5 * (self.width as f64 - 1.0),
            0.5 * (self.height as f64 - 1.0) - (y - self.centre[1]) * self.scale,
        )
    }

    /// World y of image row `row`.
    pub fn row_to_y(&self, row: f64) -> f64 {
        self.centre[1] + (0.5 * (self.height as f64 - 1.0) - row) / self.scale
    }

    /// Blur circle diameter (px) at depth z.
    pub fn blur_px(&self, z: f64) -> f64 {
        (z - self.focus_z).abs() * self.blur_per_m
    }

    /// Edge ramp width (px) at depth z.
    pub fn ramp_px(&self, z: f64) -> f64 {
        (1.0 + self.blur_px(z).powi(2)).sqrt()
    }

    /// Centre time (s) of frame k's exposure.
    pub fn frame_time(&self, k: u32) -> f64 {
        k as f64 / self.frame_rate
    }

    /// The three sample times of frame k's exposure (start, middle, end).
    pub fn exposure_times(&self, k: u32) -> [f64; 3] {
        let t = self.frame_time(k);
        [t - 0.5 * self.exposure, t, t + 0.5 * self.exposure]
    }
}

/// Blur circle (px) above which a clump is drawn as one disc of its volume (its members' detail
/// is far below the blur, and drawing 50 wide ramps per particle would dominate the frame time).
pub const MERGE_BLUR_PX: f64 = 4.0;

/// Weights of the three exposure samples (trapezoidal rule of the box exposure).
pub const EXPOSURE_WEIGHTS: [f32; 3] = [0.25, 0.5, 0.25];

/// A projected primitive in pixel units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prim {
    pub cx: f32,
    pub cy: f32,
    /// Disc radius or, for an ellipse, its largest semi-axis (for bounds).
    pub r: f32,
    /// Ellipse quadratic form q(p) = p^T Q p (q = 1 on the outline); None for a disc.
    pub q: Option<[f32; 3]>,
    /// Edge ramp width (px).
    pub w: f32,
    /// Peak coverage (1 for a sharp body; below 1 when the blur spreads the shadow).
    pub gain: f32,
    /// Quadratic form value (|p|^2 for a disc, q(p) for an ellipse) at or below which the
    /// coverage is surely full (-1: nowhere) and at or above which it is surely 0: only the band
    /// between needs the signed distance.
    full_q: f32,
    zero_q: f32,
}

/// The factor that makes the ramped shadow of a disc of radius `r` (px) with ramp width `w` (px)
/// as large as the disc: pi r^2 over the ramp profile's integral, which is pi (r^2 + w^2 / 12)
/// while the ramp leaves a full core (w <= 2 r) and pi L^3 / (3 w), L = r + w / 2, beyond.
pub fn shadow_gain(r: f64, w: f64) -> f64 {
    if r <= 0.0 || w <= 0.0 {
        return 1.0;
    }
    if w <= 2.0 * r {
        r * r / (r * r + w * w / 12.0)
    } else {
        let l = r + 0.5 * w;
        3.0 * w * r * r / (l * l * l)
    }
}

impl Prim {
    /// Signed distance (px, negative inside) of pixel centre (x, y) from the outline.
    #[inline]
    pub fn signed_distance(&self, x: f32, y: f32) -> f32 {
        let (dx, dy) = (x - self.cx, y - self.cy);
        match self.q {
            None => (dx * dx + dy * dy).sqrt() - self.r,
            Some([a, b, c]) => {
                let qv = a * dx * dx + 2.0 * b * dx * dy + c * dy * dy;
                if qv <= 0.0 {
                    return -self.r;
                }
                let rho = qv.sqrt();
                let gx = (a * dx + b * dy) / rho;
                let gy = (b * dx + c * dy) / rho;
                (rho - 1.0) / (gx * gx + gy * gy).sqrt().max(1e-6)
            }
        }
    }

    /// Whether pixel centre (x, y) lies inside the sharp outline (the sign of the signed distance,
    /// without its square root).
    #[inline]
    pub fn inside(&self, x: f32, y: f32) -> bool {
        let (dx, dy) = (x - self.cx, y - self.cy);
        match self.q {
            None => dx * dx + dy * dy < self.r * self.r,
            Some([a, b, c]) => a * dx * dx + 2.0 * b * dx * dy + c * dy * dy < 1.0,
        }
    }

    /// A disc of radius `r` (q None) or an ellipse q(p) = 1 whose smallest semi-axis is
    /// `minor` (px), with ramp width `w` and shadow gain `gain`.
    fn new(cx: f32, cy: f32, r: f32, q: Option<[f32; 3]>, w: f32, gain: f32, minor: f32) -> Self {
        // The signed distance d and rho = sqrt(q) (rho = |p| / r for a disc) satisfy
        // |d| >= |rho - 1| * minor, so |rho - 1| * minor >= w / 2 settles the coverage.
        let h = 0.5 * w / minor.max(1e-6);
        let scale = if q.is_some() { 1.0 } else { r * r };
        Self {
            cx,
            cy,
            r,
            q,
            w,
            gain,
            full_q: if h < 1.0 {
                (1.0 - h) * (1.0 - h) * scale
            } else {
                -1.0
            },
            zero_q: (1.0 + h) * (1.0 + h) * scale,
        }
    }

    /// The x-interval of row `y` where the quadratic form is below `lim` (None: empty).
    fn span(&self, y: f32, lim: f32) -> Option<(f32, f32)> {
        let dy = y - self.cy;
        let (a, b, c) = match self.q {
            None => (1.0, 0.0, 1.0),
            Some([a, b, c]) => (a, b, c),
        };
        let bd = b * dy;
        let disc = bd * bd - a * (c * dy * dy - lim);
        if disc <= 0.0 || a <= 0.0 {
            return None;
        }
        let r = disc.sqrt();
        Some((self.cx + (-bd - r) / a, self.cx + (-bd + r) / a))
    }

    /// The quadratic form's limits (`zero_q`, `full_q`): at or above the first the coverage is
    /// 0, at or below the second (-1: nowhere) it is the gain.
    pub(super) fn disc_limits(&self) -> (f32, f32) {
        (self.zero_q, self.full_q)
    }

    /// Where on row `y` the coverage can be non-zero.
    pub fn outer_span(&self, y: f32) -> Option<(f32, f32)> {
        self.span(y, self.zero_q)
    }

    /// Where on row `y` the coverage is surely full (the gain).
    pub fn full_span(&self, y: f32) -> Option<(f32, f32)> {
        if self.full_q < 0.0 {
            None
        } else {
            self.span(y, self.full_q)
        }
    }

    /// Coverage 0..gain with the edge ramp.
    #[inline]
    pub fn coverage(&self, x: f32, y: f32) -> f32 {
        let dx = x - self.cx;
        let dy = y - self.cy;
        let qv = match self.q {
            None => dx * dx + dy * dy,
            Some([a, b, c]) => a * dx * dx + 2.0 * b * dx * dy + c * dy * dy,
        };
        if qv >= self.zero_q {
            return 0.0;
        }
        if qv <= self.full_q {
            return self.gain;
        }
        self.gain * (0.5 - self.signed_distance(x, y) / self.w).clamp(0.0, 1.0)
    }

    /// Pixel bounds (x0, y0, x1, y1) of where the coverage can reach `floor` (a defocused
    /// primitive's faint outer ramp is left out; floor 0 gives [`Prim::bounds`]).
    pub fn bounds_above(&self, floor: f32) -> [f32; 4] {
        // gain (0.5 - d / w) >= floor  <=>  d <= w (0.5 - floor / gain).
        let ramp = self.w * (0.5 - floor / self.gain.max(1e-6)).max(-0.5);
        let reach = (self.r + ramp).max(0.0) + 0.5;
        [
            self.cx - reach,
            self.cy - reach,
            self.cx + reach,
            self.cy + reach,
        ]
    }

    /// Pixel bounds (x0, y0, x1, y1) of where the coverage can be non-zero.
    pub fn bounds(&self) -> [f32; 4] {
        let reach = self.r + 0.5 * self.w + 0.5;
        [
            self.cx - reach,
            self.cy - reach,
            self.cx + reach,
            self.cy + reach,
        ]
    }
}

/// The union (x0, y0, x1, y1) of the boxes `bounds` gives the primitives (empty: inverted).
pub fn union_bounds<'a>(
    prims: impl IntoIterator<Item = &'a Prim>,
    bounds: impl Fn(&Prim) -> [f32; 4],
) -> [f32; 4] {
    prims
        .into_iter()
        .fold([f32::MAX, f32::MAX, f32::MIN, f32::MIN], |bb, p| {
            let b = bounds(p);
            [
                bb[0].min(b[0]),
                bb[1].min(b[1]),
                bb[2].max(b[2]),
                bb[3].max(b[3]),
            ]
        })
}

/// The most primitives [`project`] appends for one pose of `shape` (one per member sphere of a
/// clump, one otherwise).
pub fn max_prims(shape: &Shape) -> usize {
    match shape {
        Shape::Clump(c) => c.radii.len().max(1),
        _ => 1,
    }
}

/// Append the primitives of `shape` at `pose`.
pub fn project(shape: &Shape, pose: &Pose, view: &View, out: &mut Vec<Prim>) {
    let rot = *pose.q.to_rotation_matrix().matrix();
    let s = view.scale;
    match shape {
        Shape::Sphere(sp) => push_disc(view, &pose.x, sp.radius, None, out),
        Shape::Clump(c) if view.blur_px(pose.x.z) > MERGE_BLUR_PX => {
            // Far out of focus the members' detail is gone: one disc of the clump's volume.
            push_disc(view, &pose.x, c.equivalent_radius(), None, out);
        }
        Shape::Clump(c) => {
            // The members overlap (their coverage is a union), so the gain is the whole clump's,
            // that of its volume-equivalent disc, not each member's.
            let gain = shadow_gain(c.equivalent_radius() * s, view.ramp_px(pose.x.z));
            out.reserve(c.radii.len());
            for (centre, r) in c.centers.iter().zip(&c.radii) {
                push_disc(view, &(pose.x + rot * centre), *r, Some(gain), out);
            }
        }
        Shape::Superquadric(sq) => {
            let d = Matrix3::from_diagonal(&nalgebra::Vector3::new(
                1.0 / (sq.a * sq.a),
                1.0 / (sq.b * sq.b),
                1.0 / (sq.c * sq.c),
            ));
            let a = rot * d * rot.transpose();
            // Silhouette along z: minimise over z -> Schur complement of A_zz.
            let azz = a[(2, 2)];
            let axy = Vector2::new(a[(0, 2)], a[(1, 2)]);
            let m = Matrix2::new(a[(0, 0)], a[(0, 1)], a[(1, 0)], a[(1, 1)])
                - axy * axy.transpose() / azz;
            let (cx, cy) = view.to_px(pose.x.x, pose.x.y);
            // Pixel offsets (u, v) = s (dx, -dy).
            let q = [
                (m[(0, 0)] / (s * s)) as f32,
                (-m[(0, 1)] / (s * s)) as f32,
                (m[(1, 1)] / (s * s)) as f32,
            ];
            // Silhouette semi-axes (px) multiply to det(Q)^(-1/2): the equivalent disc's r^2;
            // the smallest is 1/sqrt of Q's largest eigenvalue.
            let (qa, qb, qc) = (f64::from(q[0]), f64::from(q[1]), f64::from(q[2]));
            let det = qa * qc - qb * qb;
            let lmax = 0.5 * (qa + qc) + (0.25 * (qa - qc) * (qa - qc) + qb * qb).sqrt();
            let w = view.ramp_px(pose.x.z);
            out.push(Prim::new(
                cx as f32,
                cy as f32,
                (sq.a.max(sq.b).max(sq.c) * s) as f32,
                Some(q),
                w as f32,
                shadow_gain(det.max(1e-12).powf(-0.25), w) as f32,
                (1.0 / lmax.max(1e-12).sqrt()) as f32,
            ));
        }
    }
}

/// A disc of radius `r` (m) at `c`, with the given shadow gain or (None) its own. Inlined: a
/// clump's members are then independent iterations the processor overlaps.
#[inline(always)]
fn push_disc(
    view: &View,
    c: &nalgebra::Vector3<f64>,
    r: f64,
    gain: Option<f64>,
    out: &mut Vec<Prim>,
) {
    let (cx, cy) = view.to_px(c.x, c.y);
    let (r, w) = (r * view.scale, view.ramp_px(c.z));
    let gain = gain.unwrap_or_else(|| shadow_gain(r, w));
    out.push(Prim::new(
        cx as f32,
        cy as f32,
        r as f32,
        None,
        w as f32,
        gain as f32,
        r as f32,
    ));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::shape::Superquadric;
    use nalgebra::{UnitQuaternion, Vector3};

    fn pose(q: UnitQuaternion<f64>) -> Pose {
        Pose {
            t: 0.0,
            x: Vector3::new(0.0, 5.96e-3, 0.0),
            q,
            v: Vector3::zeros(),
            omega: Vector3::zeros(),
        }
    }

    #[test]
    fn view_maps_centre_and_blur() {
        let v = View::new(&Camera::default());
        let (c, r) = v.to_px(0.0, 5.96e-3);
        assert!((c - 191.5).abs() < 1e-9 && (r - 191.5).abs() < 1e-9);
        assert!((v.row_to_y(r) - 5.96e-3).abs() < 1e-12);
        assert!(
            (v.blur_px(0.45e-3) - 1.653).abs() < 1e-3,
            "{}",
            v.blur_px(0.45e-3)
        );
        let paper = View::new(&Camera {
            depth_of_field_mm: Some(0.1),
            ..Camera::default()
        });
        assert!((paper.blur_px(0.05e-3) - 1.0).abs() < 1e-9);
        // 1 mm above the centre is 28.4 rows up.
        assert!((v.to_px(0.0, 6.96e-3).1 - (191.5 - 28.4)).abs() < 1e-9);
    }

    #[test]
    fn blur_conserves_the_shadow() {
        // The paper's stated depth of field: blur up to 10 px at 0.5 mm.
        let v = View::new(&Camera {
            depth_of_field_mm: Some(0.1),
            ..Camera::default()
        });
        let sq = Superquadric::new(60e-6, 60e-6, 100e-6, 2.0, 2.0).unwrap();
        let area = |z: f64| {
            let mut p = pose(UnitQuaternion::identity());
            p.x.z = z;
            let mut out = Vec::new();
            project(&Shape::Superquadric(sq), &p, &v, &mut out);
            let p = out[0];
            let (mut sum, step) = (0.0, 0.1f32);
            let n = (2.0 * (p.r + p.w) / step) as i32;
            for i in 0..n {
                for j in 0..n {
                    let x = p.cx - p.r - p.w + i as f32 * step;
                    let y = p.cy - p.r - p.w + j as f32 * step;
                    sum += f64::from(p.coverage(x, y) * step * step);
                }
            }
            (sum, p.gain)
        };
        let sharp = std::f64::consts::PI * (60e-6 * v.scale) * (60e-6 * v.scale);
        for z in [0.0, 0.05e-3, 0.2e-3, 0.5e-3] {
            let (a, gain) = area(z);
            assert!((a / sharp - 1.0).abs() < 0.03, "z {z}: {a} vs {sharp}");
            // Far out of focus the shadow is spread thin, not dark.
            if z > 0.4e-3 {
                assert!(gain < 0.3, "{gain}");
            }
        }
        assert!((shadow_gain(3.0, 1e-6) - 1.0).abs() < 1e-9);
        assert!((shadow_gain(3.0, 6.0) - 0.75).abs() < 1e-9);
        assert!((shadow_gain(3.0, 6.0 + 1e-9) - 0.75).abs() < 1e-6);
    }

    #[test]
    fn ellipsoid_silhouette_axes() {
        let v = View::new(&Camera::default());
        let sq = Superquadric::new(50e-6, 50e-6, 100e-6, 2.0, 2.0).unwrap();
        // Long axis (body z) turned to world x: the outline reaches 100 um along x, 50 along y.
        let q = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::FRAC_PI_2);
        let mut out = Vec::new();
        project(&Shape::Superquadric(sq), &pose(q), &v, &mut out);
        let p = out[0];
        let ax = 100e-6 * v.scale as f32;
        let ay = 50e-6 * v.scale as f32;
        assert!(p.signed_distance(p.cx + ax, p.cy).abs() < 1e-3);
        assert!(p.signed_distance(p.cx, p.cy - ay).abs() < 1e-3);
        assert!(p.signed_distance(p.cx, p.cy).abs() > 0.5);
        // Signed distance is ~Euclidean near the outline.
        assert!((p.signed_distance(p.cx + ax + 0.5, p.cy) - 0.5).abs() < 0.05);
        assert!((p.coverage(p.cx + ax, p.cy) - 0.5 * p.gain).abs() < 1e-3);
        assert!(p.gain > 0.97 && p.gain < 1.0, "{}", p.gain);
    }
}
