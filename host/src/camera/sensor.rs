//! The sensor: back-light with a gentle radial gradient, particle shadows (coverage of the
//! projected primitives, motion blur over the exposure by three weighted time samples), shot and
//! read noise, quantisation to the bit depth.
//!
//! Speed: only each particle's bounding box is shaded; the rest of the frame is the background
//! plus noise. A disc (a clump's members are mostly sub-pixel) is covered over its small square,
//! four pixels at a time without branches, with the very f32 values of `Prim::coverage`. A pixel's standard-normal deviate is a table lookup indexed by a hash of (seed,
//! frame, pixel): no stored noise field to stream through the cache, and a window rendered alone
//! (the lens) has the very noise of the same pixels of the full frame. The table holds the normal
//! quantiles at the midpoints of 2^12 equal-probability bins (tails cut at 3.7 sd, variance
//! rescaled to 1).

use super::optics::{EXPOSURE_WEIGHTS, Prim, View, project, union_bounds};
use super::scenario::Camera;
use crate::dem::flight::Pose;
use crate::dem::shape::Shape;

/// Bits of the noise table index.
const NOISE_BITS: u32 = 12;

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
    normal: Box<[f32; 1 << NOISE_BITS]>,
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
        Self {
            view,
            max_value: ((1u32 << cam.bit_depth) - 1) as u16,
            seed,
            background,
            normal: normal_table(),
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

    /// The noise key of frame `k`.
    fn frame_key(&self, k: u32) -> u32 {
        let h = mix(self.seed ^ mix(u64::from(k) ^ 0x000f_4a3e_0000_0000));
        (h ^ (h >> 32)) as u32
    }

    /// Render `rect` of frame `k` with `items` into `out` (rect.w * rect.h values, row-major).
    pub fn render(&self, k: u32, rect: Rect, items: &[Item<'_>], s: &mut Scratch, out: &mut [u16]) {
        s.att.clear();
        s.att.resize(rect.w as usize * rect.h as usize, 1.0);
        for it in items {
            for (t, pose) in it.poses.iter().enumerate() {
                s.prims[t].clear();
                project(it.shape, pose, &self.view, &mut s.prims[t]);
            }
            let [p0, p1, p2] = &s.prims;
            shade(rect, [p0, p1, p2], self.shadow, &mut s.cov, &mut s.att);
        }
        self.expose(k, rect, &s.att, out);
    }

    /// Render `rect` of frame `k` with one body given by its primitives at the three exposure
    /// samples (as [`project`] gives them): the same image as [`Sensor::render`] of its item.
    pub fn render_projected(
        &self,
        k: u32,
        rect: Rect,
        samples: [&[Prim]; 3],
        s: &mut Scratch,
        out: &mut [u16],
    ) {
        s.att.clear();
        s.att.resize(rect.w as usize * rect.h as usize, 1.0);
        shade(rect, samples, self.shadow, &mut s.cov, &mut s.att);
        self.expose(k, rect, &s.att, out);
    }

    /// The sensor's values of `rect` under attenuation `att`: back-light, noise, quantisation.
    fn expose(&self, k: u32, rect: Rect, att: &[f32], out: &mut [u16]) {
        let rw = rect.w as usize;
        let key = self.frame_key(k);
        let width = self.view.width as usize;
        let maxv = f32::from(self.max_value);
        let (gain, read2) = (self.gain, self.read2);
        let table = &*self.normal;
        for (y, (att, out)) in att
            .chunks_exact(rw)
            .zip(out.chunks_exact_mut(rw))
            .enumerate()
        {
            let row0 = (rect.y0 as usize + y) * width + rect.x0 as usize;
            let Some(bg) = self.background.get(row0..row0 + rw) else {
                continue;
            };
            for (x, ((o, &a), &b)) in out.iter_mut().zip(att).zip(bg).enumerate() {
                // Unshadowed (a = 1): i = b exactly and sd is the background's, the same f32
                // expression `background_sd` holds, so one branch-free formula serves both.
                let i = b * a;
                let sd = (gain * i + read2).sqrt();
                let z = table[noise_index(key, (row0 + x) as u32)];
                // Round half up after the clamp: the same as round() for values >= 0, without
                // the libm call.
                *o = ((i + sd * z).clamp(0.0, maxv) + 0.5) as u16;
            }
        }
    }
}

/// Multiply the attenuation `att` of `rect` by the shadow of one body: the primitives of its
/// three exposure samples, each sample's coverage the largest of its primitives', the samples
/// weighted by EXPOSURE_WEIGHTS.
fn shade(rect: Rect, samples: [&[Prim]; 3], shadow: f32, cov: &mut Vec<f32>, att: &mut [f32]) {
    let bb = union_bounds(samples.iter().flat_map(|s| s.iter()), Prim::bounds);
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
    // Rows padded by LANES - 1 columns (never combined) so that a disc's row is covered in whole
    // groups of LANES pixels.
    let stride = bw + LANES - 1;
    // And one padding row below, for a disc's 2 x 2 square.
    let n = stride * (bh + 1);
    cov.clear();
    cov.resize(3 * n, 0.0);
    for (t, prims) in samples.iter().enumerate() {
        let cov = &mut cov[t * n..(t + 1) * n];
        let area = Area { x0, y0, stride };
        for p in prims.iter() {
            if p.q.is_none() {
                // The disc finds its own square (inside its bounds).
                disc(p, &area, (x0, x1), (y0, y1), cov);
                continue;
            }
            let b = p.bounds();
            let px0 = floor_i(b[0]).max(x0);
            let px1 = ceil_i(b[2]).min(x1);
            let py0 = floor_i(b[1]).max(y0);
            let py1 = ceil_i(b[3]).min(y1);
            generic(p, &area, (px0, px1), (py0, py1), cov);
        }
    }
    let rw = rect.w as usize;
    let (c0, rest) = cov.split_at(n);
    let (c1, c2) = rest.split_at(n);
    for py in 0..bh {
        let ay = (y0 - i64::from(rect.y0)) as usize + py;
        let ax = (x0 - i64::from(rect.x0)) as usize;
        let row = py * stride..py * stride + bw;
        let Some(att) = att.get_mut(ay * rw + ax..ay * rw + ax + bw) else {
            continue;
        };
        for (a, ((&v0, &v1), &v2)) in att
            .iter_mut()
            .zip(c0[row.clone()].iter().zip(&c1[row.clone()]).zip(&c2[row]))
        {
            let c = EXPOSURE_WEIGHTS[0] * v0 + EXPOSURE_WEIGHTS[1] * v1 + EXPOSURE_WEIGHTS[2] * v2;
            // c = 0 multiplies by exactly 1.
            *a *= 1.0 - shadow * c;
        }
    }
}

/// The shaded box: its top-left pixel and width.
struct Area {
    x0: i64,
    y0: i64,
    stride: usize,
}

/// Raise `cov` to the coverage of primitive `p` over pixels `xs` x `ys` (inclusive): only each
/// row's span where the coverage can be non-zero is evaluated, and inside its full span the
/// coverage is the gain.
fn generic(p: &Prim, area: &Area, xs: (i64, i64), ys: (i64, i64), cov: &mut [f32]) {
    for py in ys.0..=ys.1 {
        let row = (py - area.y0) as usize * area.stride;
        let Some((lo, hi)) = p.outer_span(py as f32) else {
            continue;
        };
        let (f0, f1) = p.full_span(py as f32).unwrap_or((f32::MAX, f32::MIN));
        let a = ceil_i(lo - 1e-3).max(xs.0);
        let b = floor_i(hi + 1e-3).min(xs.1);
        for px in a..=b {
            let x = px as f32;
            let slot = &mut cov[row + (px - area.x0) as usize];
            if *slot >= p.gain {
                continue;
            }
            let c = if x > f0 + 1e-3 && x < f1 - 1e-3 {
                p.gain
            } else {
                p.coverage(x, py as f32)
            };
            if c > *slot {
                *slot = c;
            }
        }
    }
}

/// [`generic`] for a disc, pixel by pixel over the square around it: its span and full-core
/// shortcuts only skip work (outside the span the coverage is 0, inside the full core the gain,
/// and where the slot holds the gain already the maximum stays), so each pixel gets the same f32
/// value as `Prim::coverage`. Most of a clump's members are sub-pixel, 2 x 2 to 3 x 3 pixels: a
/// branch-free pass over those beats finding spans row by row.
fn disc(p: &Prim, area: &Area, xs: (i64, i64), ys: (i64, i64), cov: &mut [f32]) {
    let (zero_q, full_q) = p.disc_limits();
    let (gain, r, w) = (p.gain, p.r, p.w);
    // Where |p - c|^2 < zero_q = (r + w / 2)^2 (below it for r < 1e-6 px), with a margin far
    // above the f32 rounding.
    let reach = r + 0.5 * w + 1e-3;
    let ax = ceil_i(p.cx - reach).max(xs.0);
    let bx = floor_i(p.cx + reach).min(xs.1);
    let ay = ceil_i(p.cy - reach).max(ys.0);
    let by = floor_i(p.cy + reach).min(ys.1);
    if bx < ax || by < ay {
        return;
    }
    let cover = |qv: f32| {
        // Branch-free: the outcome of each test is a coin flip over a disc's few pixels.
        let ramp = gain * (0.5 - (qv.sqrt() - r) / w).clamp(0.0, 1.0);
        let c = if qv <= full_q { gain } else { ramp };
        if qv >= zero_q { 0.0 } else { c }
    };
    // Pixels right of bx or below by within a group are outside the disc (coverage 0) or in the
    // padding.
    let i0 = (ax - area.x0) as usize;
    if bx - ax <= 1 && by - ay <= 1 {
        // Most members (reach < 1 px): the 2 x 2 square in one group.
        let (dy0, dy1) = (ay as f32 - p.cy, (ay + 1) as f32 - p.cy);
        let (dx0, dx1) = (ax as f32 - p.cx, (ax + 1) as f32 - p.cx);
        let q = [
            dx0 * dx0 + dy0 * dy0,
            dx1 * dx1 + dy0 * dy0,
            dx0 * dx0 + dy1 * dy1,
            dx1 * dx1 + dy1 * dy1,
        ];
        let c = q.map(cover);
        let row = (ay - area.y0) as usize * area.stride + i0;
        for (k, &c) in c.iter().enumerate() {
            if let Some(slot) = cov.get_mut(row + (k / 2) * area.stride + k % 2) {
                *slot = slot.max(c);
            }
        }
        return;
    }
    let len = ((bx - ax + 1) as usize).next_multiple_of(LANES);
    let axf = ax as f32;
    for py in ay..=by {
        let dy = py as f32 - p.cy;
        let dd = dy * dy;
        let row = (py - area.y0) as usize * area.stride + i0;
        let Some(slots) = cov.get_mut(row..row + len) else {
            continue;
        };
        for (j, group) in slots.chunks_exact_mut(LANES).enumerate() {
            // (ax + j LANES + l) as f32, exactly (integers far below 2^24).
            let gx = axf + (j * LANES) as f32;
            let mut c = [0f32; LANES];
            for (l, c) in c.iter_mut().enumerate() {
                let dx = (gx + l as f32) - p.cx;
                *c = cover(dx * dx + dd);
            }
            for (slot, &c) in group.iter_mut().zip(&c) {
                // c >= +0 and no NaN: the maximum is the `if c > slot` of `generic`.
                *slot = slot.max(c);
            }
        }
    }
}

/// Pixels of a row covered at once (SIMD roots and quotients).
const LANES: usize = 4;

/// floor(x) as an integer without the libm call (x well inside the i64 range).
#[inline]
pub(super) fn floor_i(x: f32) -> i64 {
    let t = x as i64;
    if (t as f32) > x { t - 1 } else { t }
}

/// ceil(x) as an integer without the libm call.
#[inline]
pub(super) fn ceil_i(x: f32) -> i64 {
    let t = x as i64;
    if (t as f32) < x { t + 1 } else { t }
}

/// The noise table index of `pixel` (its index in the sensor) under frame key `key`: a 32-bit
/// mixer (lowbias32) of both, top NOISE_BITS bits.
#[inline]
fn noise_index(key: u32, pixel: u32) -> usize {
    let mut h = key ^ pixel.wrapping_mul(0x9e37_79b9);
    h ^= h >> 16;
    h = h.wrapping_mul(0x7feb_352d);
    h ^= h >> 15;
    h = h.wrapping_mul(0x846c_a68b);
    h ^= h >> 16;
    (h >> (32 - NOISE_BITS)) as usize
}

/// A 64-bit mixer (the finaliser of splitmix64): every input bit reaches every output bit.
#[inline]
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Standard-normal quantiles at the midpoints of 2^NOISE_BITS equal-probability bins, scaled to
/// unit variance.
fn normal_table() -> Box<[f32; 1 << NOISE_BITS]> {
    let n = 1usize << NOISE_BITS;
    let q: Vec<f64> = (0..n)
        .map(|i| normal_quantile((i as f64 + 0.5) / n as f64))
        .collect();
    let sd = (q.iter().map(|x| x * x).sum::<f64>() / n as f64).sqrt();
    let mut t = Box::new([0f32; 1 << NOISE_BITS]);
    for (t, x) in t.iter_mut().zip(&q) {
        *t = (x / sd) as f32;
    }
    t
}

/// The standard-normal quantile function (Acklam's rational approximation, relative error below
/// 1.2e-9 on (0, 1)).
fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.383_577_518_672_69e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-3,
        3.224671290700398e-1,
        2.445134137142996,
        3.754408661907416,
    ];
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    const P_LOW: f64 = 0.02425;
    if p < P_LOW {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - P_LOW {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sphere primitives of radius 0.1-6 px, in and out of focus, at pseudo-random sub-pixel
    /// positions (a clump's members are such discs).
    fn discs() -> Vec<Prim> {
        let view = View::new(&Camera::default());
        let mut out = Vec::new();
        for i in 0..300u64 {
            let u = |k: u64| (mix(i * 7 + k) >> 11) as f64 / (1u64 << 53) as f64;
            let pose = Pose {
                t: 0.0,
                x: nalgebra::Vector3::new(
                    view.centre[0] + (u(1) - 0.5) * 1e-3,
                    view.centre[1] + (u(2) - 0.5) * 1e-3,
                    (u(3) - 0.5) * 0.6e-3,
                ),
                q: nalgebra::UnitQuaternion::identity(),
                v: nalgebra::Vector3::zeros(),
                omega: nalgebra::Vector3::zeros(),
            };
            let radius = (0.1 + 6.0 * u(4) * u(4)) / view.scale;
            let shape = Shape::Sphere(crate::dem::shape::Sphere { radius });
            project(&shape, &pose, &view, &mut out);
        }
        out
    }

    #[test]
    fn disc_kernel_gives_the_coverage_bit_for_bit() {
        for (i, p) in discs().iter().enumerate() {
            let b = p.bounds();
            let (x0, y0) = (floor_i(b[0]), floor_i(b[1]));
            // Every third disc clipped on the right and at the bottom, as by the window's edge.
            let cut = if i % 3 == 0 { 2 } else { 0 };
            let (x1, y1) = (ceil_i(b[2]) - cut, ceil_i(b[3]) - cut);
            let (bw, bh) = ((x1 - x0 + 1) as usize, (y1 - y0 + 1) as usize);
            let stride = bw + LANES - 1;
            let area = Area { x0, y0, stride };
            let len = stride * (bh + 1);
            let (mut fast, mut slow) = (vec![0f32; len], vec![0f32; len]);
            disc(p, &area, (x0, x1), (y0, y1), &mut fast);
            generic(p, &area, (x0, x1), (y0, y1), &mut slow);
            for y in 0..bh {
                for x in 0..bw {
                    let (f, s) = (fast[y * stride + x], slow[y * stride + x]);
                    assert_eq!(f.to_bits(), s.to_bits(), "disc {i} at ({x}, {y})");
                    let c = p.coverage((x0 + x as i64) as f32, (y0 + y as i64) as f32);
                    assert_eq!(f.to_bits(), c.to_bits(), "disc {i} at ({x}, {y})");
                }
            }
            assert!(
                cut > 0 || slow.iter().any(|&c| c > 0.0),
                "disc {i} covers nothing"
            );
        }
    }

    #[test]
    fn projected_and_item_rendering_agree() {
        let cam = Camera::default();
        let sensor = Sensor::new(&cam, 7);
        let prims = discs();
        let rect = Rect {
            x0: 150,
            y0: 160,
            w: 70,
            h: 60,
        };
        let mut s = Scratch::default();
        let mut a = vec![0u16; (rect.w * rect.h) as usize];
        let samples = [&prims[..100], &prims[100..200], &prims[200..]];
        sensor.render_projected(5, rect, samples, &mut s, &mut a);
        let mut b = vec![0u16; a.len()];
        sensor.render(5, rect, &[], &mut s, &mut b);
        // The discs darken the window (against the empty frame's same noise).
        let darker = a.iter().zip(&b).filter(|(x, y)| x < y).count();
        assert!(darker > 100, "{darker}");
        // One body through `render`: the same values as its projected primitives.
        let shape = Shape::Sphere(crate::dem::shape::Sphere { radius: 80e-6 });
        let pose = |dx: f64| Pose {
            t: 0.0,
            x: nalgebra::Vector3::new(sensor.view.centre[0] - 1.3e-3 + dx, 5.3e-3, 2e-5),
            q: nalgebra::UnitQuaternion::identity(),
            v: nalgebra::Vector3::zeros(),
            omega: nalgebra::Vector3::zeros(),
        };
        let poses = [pose(0.0), pose(1e-5), pose(2e-5)];
        sensor.render(
            5,
            rect,
            &[Item {
                shape: &shape,
                poses: &poses,
            }],
            &mut s,
            &mut b,
        );
        let mut p: [Vec<Prim>; 3] = Default::default();
        for (p, pose) in p.iter_mut().zip(&poses) {
            project(&shape, pose, &sensor.view, p);
        }
        sensor.render_projected(5, rect, [&p[0], &p[1], &p[2]], &mut s, &mut a);
        assert_eq!(a, b);
        assert!(b.iter().any(|&v| v < 500), "the sphere is in the window");
    }

    #[test]
    fn integer_floor_and_ceil() {
        for x in [-2.5f32, -2.0, -0.3, 0.0, 0.3, 1.0, 7.9] {
            assert_eq!(floor_i(x), x.floor() as i64, "{x}");
            assert_eq!(ceil_i(x), x.ceil() as i64, "{x}");
        }
    }

    #[test]
    fn noise_table_is_a_unit_normal() {
        let t = normal_table();
        let n = t.len() as f64;
        let mean = t.iter().map(|&x| f64::from(x)).sum::<f64>() / n;
        let var = t.iter().map(|&x| f64::from(x).powi(2)).sum::<f64>() / n;
        assert!(
            mean.abs() < 1e-6 && (var - 1.0).abs() < 1e-5,
            "{mean} {var}"
        );
        assert!((normal_quantile(0.975) - 1.959_963_985).abs() < 1e-8);
        assert!((normal_quantile(0.001) + 3.090_232_306).abs() < 1e-8);
        // 68.3 % within one sd.
        let inside = t.iter().filter(|x| x.abs() < 1.0).count() as f64 / n;
        assert!((inside - 0.6827).abs() < 0.002, "{inside}");
    }

    #[test]
    fn pixel_noise_is_independent_of_the_window() {
        let cam = Camera::default();
        let sensor = Sensor::new(&cam, 7);
        let (mut s, full) = (Scratch::default(), sensor.full());
        let mut a = vec![0u16; (full.w * full.h) as usize];
        sensor.render(3, full, &[], &mut s, &mut a);
        let win = Rect {
            x0: 100,
            y0: 200,
            w: 17,
            h: 9,
        };
        let mut b = vec![0u16; (win.w * win.h) as usize];
        sensor.render(3, win, &[], &mut s, &mut b);
        for y in 0..9 {
            for x in 0..17 {
                assert_eq!(b[y * 17 + x], a[(200 + y) * 384 + 100 + x]);
            }
        }
        // The background's noise has the camera's sd (shot + read) at the centre.
        let c: Vec<f64> = (180..204)
            .flat_map(|y| (180..204).map(move |x| (y, x)))
            .map(|(y, x)| f64::from(a[y * 384 + x]))
            .collect();
        let m = c.iter().sum::<f64>() / c.len() as f64;
        let sd = (c.iter().map(|v| (v - m).powi(2)).sum::<f64>() / c.len() as f64).sqrt();
        let expect = (cam.gain * cam.background + cam.read_noise.powi(2)).sqrt();
        assert!((sd / expect - 1.0).abs() < 0.1, "{sd} vs {expect}");
        // Another frame has other noise.
        let mut d = vec![0u16; a.len()];
        sensor.render(4, full, &[], &mut s, &mut d);
        let same = a.iter().zip(&d).filter(|(x, y)| x == y).count() as f64 / a.len() as f64;
        assert!(same < 0.2, "{same}");
    }
}
