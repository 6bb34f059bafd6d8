//! The sensor: back-light with a gentle radial gradient, particle shadows (coverage of the
//! projected primitives, motion blur over the exposure by three weighted time samples), shot and
//! read noise, quantisation to the bit depth.
//!
//! Speed: only each particle's bounding box is shaded; the rest of the frame is the background
//! plus noise drawn from a few precomputed standard-normal fields, picked and cyclically shifted
//! per frame by a hash of (seed, frame). So a pixel's noise depends only on (seed, frame, pixel):
//! a window rendered alone (the lens) has the very noise of the same pixels of the full frame.

use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;

use super::optics::{EXPOSURE_WEIGHTS, Prim, View, project};
use super::scenario::Camera;
use crate::dem::flight::Pose;
use crate::dem::shape::Shape;

/// Number of precomputed noise fields.
const NOISE_FIELDS: usize = 4;

/// A rectangle of sensor pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rect {
    pub x0: u32,
    pub y0: u32,
    pub w: u32,
    pub h: u32,
}

/// One body in one frame: its shape and the poses at the three exposure samples.
#[derive(Clone, Copy, Debug)]
pub struct Item<'a> {
    pub shape: &'a Shape,
    pub poses: &'a [Pose; 3],
}

/// Reusable buffers of one rendering thread.
#[derive(Debug, Default)]
pub struct Scratch {
    att: Vec<f32>,
    cov: Vec<f32>,
    prims: [Vec<Prim>; 3],
}

#[derive(Debug)]
pub struct Sensor {
    pub view: View,
    pub max_value: u16,
    seed: u64,
    background: Vec<f32>,
    background_sd: Vec<f32>,
    noise: Vec<Vec<f32>>,
    shadow: f32,
    gain: f32,
    read2: f32,
}

impl Sensor {
    pub fn new(cam: &Camera, seed: u64) -> Self {
        let view = View::new(cam);
        let (w, h) = (cam.width as usize, cam.height as usize);
        let (cx, cy) = (0.5 * (w as f64 - 1.0), 0.5 * (h as f64 - 1.0));
        let r2max = cx * cx + cy * cy;
        let mut background = Vec::with_capacity(w * h);
        for y in 0..h {
            for x in 0..w {
                let r2 = ((x as f64 - cx).powi(2) + (y as f64 - cy).powi(2)) / r2max.max(1.0);
                background.push((cam.background * (1.0 - cam.background_gradient * r2)) as f32);
            }
        }
        let (gain, read2) = (cam.gain as f32, (cam.read_noise * cam.read_noise) as f32);
        let background_sd = background
            .iter()
            .map(|b| (gain * b + read2).sqrt())
            .collect();
        let noise = (0..NOISE_FIELDS)
            .map(|j| {
                let mut rng = Pcg64::new(u128::from(seed) << 64 | 0x0015e, j as u128);
                (0..w * h)
                    .map(|_| StandardNormal.sample(&mut rng))
                    .collect()
            })
            .collect();
        Self {
            view,
            max_value: ((1u32 << cam.bit_depth) - 1) as u16,
            seed,
            background,
            background_sd,
            noise,
            shadow: (1.0 - cam.shadow_transmission) as f32,
            gain,
            read2,
        }
    }

    pub fn full(&self) -> Rect {
        Rect {
            x0: 0,
            y0: 0,
            w: self.view.width,
            h: self.view.height,
        }
    }

    /// The noise field and shift of frame `k`.
    fn noise_of(&self, k: u32) -> (&[f32], usize) {
        let mut rng = Pcg64::new(u128::from(self.seed) << 64 | 0xf4a3e, u128::from(k));
        let n = self.background.len();
        let j = rng.random_range(0..NOISE_FIELDS);
        (&self.noise[j], rng.random_range(0..n))
    }

    /// Render `rect` of frame `k` with `items` into `out` (rect.w * rect.h values, row-major).
    pub fn render(&self, k: u32, rect: Rect, items: &[Item<'_>], s: &mut Scratch, out: &mut [u16]) {
        let (rw, rh) = (rect.w as usize, rect.h as usize);
        s.att.clear();
        s.att.resize(rw * rh, 1.0);
        for it in items {
            self.shade(rect, it, s);
        }
        let (field, shift) = self.noise_of(k);
        let n = field.len();
        let width = self.view.width as usize;
        let maxv = f32::from(self.max_value);
        for y in 0..rh {
            let row0 = (rect.y0 as usize + y) * width + rect.x0 as usize;
            let mut ni = (row0 + shift) % n;
            for x in 0..rw {
                let p = row0 + x;
                let a = s.att[y * rw + x];
                let (i, sd) = if a == 1.0 {
                    (self.background[p], self.background_sd[p])
                } else {
                    let i = self.background[p] * a;
                    (i, (self.gain * i + self.read2).sqrt())
                };
                let v = (i + sd * field[ni]).round().clamp(0.0, maxv);
                if let Some(o) = out.get_mut(y * rw + x) {
                    *o = v as u16;
                }
                ni += 1;
                if ni == n {
                    ni = 0;
                }
            }
        }
    }

    /// Multiply the attenuation of `rect` by the shadow of one item.
    fn shade(&self, rect: Rect, it: &Item<'_>, s: &mut Scratch) {
        let mut bb = [f32::MAX, f32::MAX, f32::MIN, f32::MIN];
        for (t, pose) in it.poses.iter().enumerate() {
            s.prims[t].clear();
            project(it.shape, pose, &self.view, &mut s.prims[t]);
            for p in &s.prims[t] {
                let b = p.bounds();
                bb = [
                    bb[0].min(b[0]),
                    bb[1].min(b[1]),
                    bb[2].max(b[2]),
                    bb[3].max(b[3]),
                ];
            }
        }
        let clip = |lo: f32, hi: f32, start: u32, len: u32| {
            let a = (lo.floor().max(start as f32)) as i64;
            let b = (hi.ceil().min((start + len) as f32 - 1.0)) as i64;
            (a, b)
        };
        let (x0, x1) = clip(bb[0], bb[2], rect.x0, rect.w);
        let (y0, y1) = clip(bb[1], bb[3], rect.y0, rect.h);
        if x1 < x0 || y1 < y0 {
            return;
        }
        let (bw, bh) = ((x1 - x0 + 1) as usize, (y1 - y0 + 1) as usize);
        s.cov.clear();
        s.cov.resize(3 * bw * bh, 0.0);
        for t in 0..3 {
            let cov = &mut s.cov[t * bw * bh..(t + 1) * bw * bh];
            for p in &s.prims[t] {
                let b = p.bounds();
                let px0 = (b[0].floor() as i64).max(x0);
                let px1 = (b[2].ceil() as i64).min(x1);
                let py0 = (b[1].floor() as i64).max(y0);
                let py1 = (b[3].ceil() as i64).min(y1);
                for py in py0..=py1 {
                    let row = (py - y0) as usize * bw;
                    for px in px0..=px1 {
                        let c = p.coverage(px as f32, py as f32);
                        let slot = &mut cov[row + (px - x0) as usize];
                        if c > *slot {
                            *slot = c;
                        }
                    }
                }
            }
        }
        let rw = rect.w as usize;
        for py in 0..bh {
            for px in 0..bw {
                let i = py * bw + px;
                let c = EXPOSURE_WEIGHTS[0] * s.cov[i]
                    + EXPOSURE_WEIGHTS[1] * s.cov[bw * bh + i]
                    + EXPOSURE_WEIGHTS[2] * s.cov[2 * bw * bh + i];
                if c > 0.0 {
                    let ay = (y0 - i64::from(rect.y0)) as usize + py;
                    let ax = (x0 - i64::from(rect.x0)) as usize + px;
                    s.att[ay * rw + ax] *= 1.0 - self.shadow * c;
                }
            }
        }
    }
}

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
    let mut bb = [f32::MAX, f32::MAX, f32::MIN, f32::MIN];
    for p in &prims {
        let b = p.bounds();
        bb = [
            bb[0].min(b[0]),
            bb[1].min(b[1]),
            bb[2].max(b[2]),
            bb[3].max(b[3]),
        ];
    }
    const SS: usize = 4;
    let step = 1.0 / SS as f64;
    let (mut m0, mut mx, mut my, mut mxx, mut mxy, mut myy) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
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
                m0 += 1.0;
                mx += x;
                my += y;
                mxx += x * x;
                mxy += x * y;
                myy += y * y;
            }
        }
    }
    if m0 == 0.0 {
        return None;
    }
    let (cx, cy) = (mx / m0, my / m0);
    let c20 = mxx / m0 - cx * cx;
    let c02 = myy / m0 - cy * cy;
    let c11 = mxy / m0 - cx * cy;
    let d = (c20 - c02).hypot(2.0 * c11);
    let (l1, l2) = (0.5 * (c20 + c02 + d), (0.5 * (c20 + c02 - d)).max(1e-12));
    let mut o = 0.5 * (2.0 * c11).atan2(c20 - c02).to_degrees();
    if o <= -90.0 {
        o += 180.0;
    }
    Some(Silhouette {
        cx,
        cy,
        area: m0 * step * step,
        orientation_deg: o,
        aspect: (l1 / l2).sqrt(),
    })
}
