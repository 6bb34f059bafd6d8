//! The sharp silhouette of a body: what a perfect lens with a zero exposure would show (the
//! ground truth of a rendered scenario), and the blob aspect the analyser's pixel-centre moments
//! give of it (the statistical stand-in's aspect).

use rebound_shared::blob::{Blob, RawMoments};

use super::optics::{Prim, View, project, union_bounds};
use super::sensor::{ceil_i, floor_i};
use crate::dem::flight::Pose;
use crate::dem::shape::Shape;

/// The sharp silhouette of a body at one pose (4 x 4 supersampling, no blur): the ground truth
/// the camera would see with a perfect lens and a zero exposure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Silhouette {
    pub cx: f64,
    pub cy: f64,
    pub area: f64,
    /// Orientation of the major axis (deg, image axes, y down, (-90, 90]) as the front end has it.
    pub orientation_deg: f64,
    /// Lmajor / Lminor of the equivalent ellipse.
    pub aspect: f64,
}

pub fn silhouette(shape: &Shape, pose: &Pose, view: &View) -> Option<Silhouette> {
    let mut prims = Vec::new();
    project(shape, pose, view, &mut prims);
    for p in &mut prims {
        p.w = 0.0; // sharp: the bounds need no ramp
    }
    let bb = union_bounds(&prims, Prim::bounds);
    const SS: usize = 4;
    let step = 1.0 / SS as f64;
    let mut m = Moments::default();
    let nx = (((bb[2] - bb[0]) as f64) / step).ceil() as usize;
    let ny = (((bb[3] - bb[1]) as f64) / step).ceil() as usize;
    for j in 0..ny {
        let y = f64::from(bb[1]) + (j as f64 + 0.5) * step;
        for i in 0..nx {
            let x = f64::from(bb[0]) + (i as f64 + 0.5) * step;
            if prims
                .iter()
                .any(|p| p.signed_distance(x as f32, y as f32) < 0.0)
            {
                m.add(x, y);
            }
        }
    }
    let e = m.ellipse()?;
    let mut o = e.angle.to_degrees();
    if o <= -90.0 {
        o += 180.0;
    }
    Some(Silhouette {
        cx: e.cx,
        cy: e.cy,
        area: m.m0 * step * step,
        orientation_deg: o,
        aspect: (e.l1 / e.l2.max(1e-12)).sqrt(),
    })
}

/// Raw moments of a set of points.
#[derive(Clone, Copy, Debug, Default)]
struct Moments {
    m0: f64,
    mx: f64,
    my: f64,
    mxx: f64,
    mxy: f64,
    myy: f64,
}

/// The equivalent ellipse of a set of points: centroid, eigenvalues of the central second
/// moments (l1 >= l2) and the major axis' angle (rad, atan2 convention, image axes).
struct Ellipse {
    cx: f64,
    cy: f64,
    l1: f64,
    l2: f64,
    angle: f64,
}

impl Moments {
    fn add(&mut self, x: f64, y: f64) {
        self.m0 += 1.0;
        self.mx += x;
        self.my += y;
        self.mxx += x * x;
        self.mxy += x * y;
        self.myy += y * y;
    }

    /// None for no points.
    fn ellipse(&self) -> Option<Ellipse> {
        let m0 = self.m0;
        if m0 == 0.0 {
            return None;
        }
        let (cx, cy) = (self.mx / m0, self.my / m0);
        let c20 = self.mxx / m0 - cx * cx;
        let c02 = self.myy / m0 - cy * cy;
        let c11 = self.mxy / m0 - cx * cy;
        let d = (c20 - c02).hypot(2.0 * c11);
        Some(Ellipse {
            cx,
            cy,
            l1: 0.5 * (c20 + c02 + d),
            l2: 0.5 * (c20 + c02 - d),
            angle: 0.5 * (2.0 * c11).atan2(c20 - c02),
        })
    }
}

/// The aspect ratio Lmajor / Lminor of a body's blob as a thresholded camera image gives it: the
/// pixels whose centre lies inside the sharp silhouette at orientation `q`, the body's centre at
/// sub-pixel offset `phase` (px) from a pixel centre, by the shared front end's own moments and
/// features: a cheap stand-in for the analyser's blob (no blur, no noise). NaN when fewer than
/// three pixels are inside or they form a line.
pub fn pixel_aspect(
    shape: &Shape,
    q: &nalgebra::UnitQuaternion<f64>,
    view: &View,
    phase: [f64; 2],
) -> f64 {
    let pose = Pose {
        t: 0.0,
        x: nalgebra::Vector3::new(view.centre[0], view.centre[1], view.focus_z),
        q: *q,
        v: nalgebra::Vector3::zeros(),
        omega: nalgebra::Vector3::zeros(),
    };
    let mut prims = Vec::new();
    project(shape, &pose, view, &mut prims);
    let (ox, oy) = (phase[0] as f32, phase[1] as f32);
    for p in &mut prims {
        p.cx += ox;
        p.cy += oy;
    }
    let bb = union_bounds(&prims, |p| [p.cx - p.r, p.cy - p.r, p.cx + p.r, p.cy + p.r]);
    // The shared front end's exact integer moments and features (pixel coordinates relative to
    // the box's corner: the features are translation invariant).
    let (x0, y0) = (floor_i(bb[0]), floor_i(bb[1]));
    let mut m = RawMoments::default();
    for y in y0..=ceil_i(bb[3]) {
        for x in x0..=ceil_i(bb[2]) {
            if prims.iter().any(|p| p.inside(x as f32, y as f32)) {
                m.add_pixel((x - x0) as u64, (y - y0) as u64);
            }
        }
    }
    let aspect_q16 = Blob {
        moments: m,
        ..Blob::default()
    }
    .features()
    .aspect_q16;
    // A line of pixels has no minor axis (the front end's u32::MAX).
    if m.m00 < 3 || aspect_q16 == u32::MAX {
        f64::NAN
    } else {
        f64::from(aspect_q16) / 65536.0
    }
}
