//! Falling and bouncing ellipses drawn into grey frames, with their exact trajectories: the fixture
//! of the `analyse frames` tests and benchmark (the physically rendered camera is elsewhere), and a
//! looping kinematic variant ([`Periodic`]) for the tracker and feeder benchmarks.
//!
//! Image axes (x right, y down, pixels); gravity 9.81 m/s^2 downward, no drag. A particle falls
//! from its start frame until its lowest point touches the substrate line (centroid at
//! `substrate_y - semi_minor`), rebounds with v2y = -en * v1y and v2x = et * v1x, spins at
//! `spin2_rev_s` from then on, and vanishes `after_frames` frames later (as if it left the depth of
//! field). The impact instant is solved exactly, between frames.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

use crate::experiment::{GRAVITY, JIANG2019};
use crate::image::GrayImage;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SyntheticParticle {
    /// Frame of the first appearance, and the centroid then (px).
    pub start_frame: u64,
    pub x0_px: f64,
    pub y0_px: f64,
    /// Velocity at the start frame, m/s in image axes (y down).
    pub v0: (f64, f64),
    pub en: f64,
    pub et: f64,
    /// Spin after impact, omega/(2 pi) in 1/s (positive turns x towards y).
    pub spin2_rev_s: f64,
    pub semi_major_px: f64,
    pub semi_minor_px: f64,
    pub orientation_deg: f64,
    pub after_frames: u64,
}

/// The exact impact of a particle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImpactTruth {
    /// Impact instant in frames (fractional).
    pub frame: f64,
    /// Velocities just before and after, m/s, image axes.
    pub v1: (f64, f64),
    pub v2: (f64, f64),
}

impl ImpactTruth {
    pub fn e(&self) -> f64 {
        self.v2.0.hypot(self.v2.1) / self.v1.0.hypot(self.v1.1)
    }
    pub fn en(&self) -> f64 {
        self.v2.1.abs() / self.v1.1.abs()
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    pub width: u32,
    pub height: u32,
    pub bit_depth: u8,
    pub background: u16,
    pub foreground: u16,
    pub substrate_y_px: f64,
    pub frame_rate_hz: f64,
    pub scale_px_per_mm: f64,
    pub particles: Vec<SyntheticParticle>,
}

impl Scene {
    /// The paper's camera (384 x 384, 10 bit, 5000 fps, 28.4 px/mm), dark particles on a bright
    /// background, substrate line at y = 370, no particles.
    pub fn jiang2019() -> Self {
        Self {
            width: u32::from(JIANG2019.width_px),
            height: u32::from(JIANG2019.height_px),
            bit_depth: JIANG2019.bit_depth,
            background: 800,
            foreground: 150,
            substrate_y_px: 370.0,
            frame_rate_hz: JIANG2019.frame_rate_hz,
            scale_px_per_mm: JIANG2019.scale_px_per_mm,
            particles: Vec::new(),
        }
    }

    /// Metres per second to pixels per frame.
    fn px_per_frame(&self, v: f64) -> f64 {
        v * self.scale_px_per_mm * 1000.0 / self.frame_rate_hz
    }

    fn g_px(&self) -> f64 {
        GRAVITY * self.scale_px_per_mm * 1000.0 / (self.frame_rate_hz * self.frame_rate_hz)
    }

    /// The impact of `p`; `None` if it never reaches the substrate.
    pub fn impact(&self, p: &SyntheticParticle) -> Option<ImpactTruth> {
        let g = self.g_px();
        let vy = self.px_per_frame(p.v0.1);
        let dy = self.substrate_y_px - p.semi_minor_px - p.y0_px;
        // y0 + vy t + g t^2 / 2 = y0 + dy
        let disc = vy * vy + 2.0 * g * dy;
        if dy < 0.0 || disc < 0.0 {
            return None;
        }
        let t = (-vy + disc.sqrt()) / g;
        let v1y = p.v0.1 + GRAVITY * t / self.frame_rate_hz;
        let v1 = (p.v0.0, v1y);
        Some(ImpactTruth {
            frame: p.start_frame as f64 + t,
            v1,
            v2: (p.et * v1.0, -p.en * v1.1),
        })
    }

    /// Centroid (px) and orientation (deg) of `p` at `frame`, `None` when it is not in the scene.
    pub fn pose(&self, p: &SyntheticParticle, frame: u64) -> Option<(f64, f64, f64)> {
        if frame < p.start_frame {
            return None;
        }
        let g = self.g_px();
        let t = (frame - p.start_frame) as f64;
        let (vx, vy) = (self.px_per_frame(p.v0.0), self.px_per_frame(p.v0.1));
        let imp = self.impact(p);
        match imp {
            Some(i) if frame as f64 > i.frame => {
                if frame as f64 > i.frame + p.after_frames as f64 {
                    return None;
                }
                let ti = i.frame - p.start_frame as f64;
                let s = t - ti;
                let x_i = p.x0_px + vx * ti;
                let y_i = self.substrate_y_px - p.semi_minor_px;
                let (v2x, v2y) = (self.px_per_frame(i.v2.0), self.px_per_frame(i.v2.1));
                let turn = p.spin2_rev_s * 360.0 / self.frame_rate_hz * s;
                Some((
                    x_i + v2x * s,
                    y_i + v2y * s + 0.5 * g * s * s,
                    p.orientation_deg + turn,
                ))
            }
            _ => Some((
                p.x0_px + vx * t,
                p.y0_px + vy * t + 0.5 * g * t * t,
                p.orientation_deg,
            )),
        }
    }

    /// Draw frame `frame` into `img` (resized to the scene).
    pub fn render(&self, frame: u64, img: &mut GrayImage) {
        img.reset(self.width, self.height, self.bit_depth, self.background);
        for p in &self.particles {
            if let Some((cx, cy, deg)) = self.pose(p, frame) {
                draw_ellipse(
                    img,
                    cx,
                    cy,
                    p.semi_major_px,
                    p.semi_minor_px,
                    deg,
                    self.foreground,
                );
            }
        }
    }

    /// `n` particles entering from the top at random x every `every` frames (deterministic in
    /// `seed`), falling at about the paper's impact velocity (0.64 m/s), with en in 0.2..0.6,
    /// spin after impact in 0..500 rev/s and the sample particle's size (53 px, aspect 1.38).
    pub fn with_falling_particles(mut self, n: usize, every: u64, seed: u64) -> Self {
        let mut rng = Pcg64::seed_from_u64(seed);
        for k in 0..n {
            self.particles.push(SyntheticParticle {
                start_frame: k as u64 * every,
                x0_px: rng.random_range(30.0..f64::from(self.width) - 30.0),
                y0_px: 8.0,
                v0: (rng.random_range(-0.05..0.05), rng.random_range(0.60..0.64)),
                en: rng.random_range(0.2..0.6),
                et: rng.random_range(0.5..1.0),
                spin2_rev_s: rng.random_range(0.0..500.0),
                semi_major_px: 4.8,
                semi_minor_px: 3.5,
                orientation_deg: rng.random_range(-90.0..90.0),
                after_frames: 60,
            });
        }
        self
    }
}

/// A looping scene: ellipses that fall at a constant speed, rebound at a constant velocity and
/// re-enter at the top, each repeating its path every `period` frames from its own phase, so any
/// stretch of frames shows tracks being born, impacting and dying at a steady rate. Kinematic (no
/// gravity): the fixture of the tracker and feeder benchmarks, where only the workload matters.
#[derive(Clone, Debug, PartialEq)]
pub struct Periodic {
    pub width: u32,
    pub height: u32,
    pub bit_depth: u8,
    pub background: u16,
    pub foreground: u16,
    /// Frames of one loop; frame `k` shows what frame `k % period` shows.
    pub period: u32,
    /// Frames of the fall in each loop (the rebound takes the rest).
    pub fall_frames: u32,
    /// Centroid row at the top of the fall (px) and the fall speed (px/frame, y down).
    pub top_y_px: f64,
    pub fall_px_per_frame: f64,
    /// Rebound velocity (px/frame): x right, y up.
    pub rebound_px_per_frame: (f64, f64),
    pub semi_major_px: f64,
    pub semi_minor_px: f64,
    /// Each particle's column (centroid x during the fall, px) and phase (frames).
    pub paths: Vec<(f64, u32)>,
}

impl Periodic {
    /// The paper's worst case on its 384 x 384 sensor: 50 particles in view, 10 columns 38 px
    /// apart with 5 particles each about 86 px apart; each falls at 3.6 px/frame, rebounds at 1.5
    /// px/frame (one impact per 120 frames) to the right, so that it clears the next particle of
    /// its column falling behind it; ellipses of semi-axes sqrt(12) x sqrt(7) px.
    pub fn jiang2019() -> Self {
        Self {
            width: u32::from(JIANG2019.width_px),
            height: u32::from(JIANG2019.height_px),
            bit_depth: JIANG2019.bit_depth,
            background: 900,
            foreground: 120,
            period: 120,
            fall_frames: 90,
            top_y_px: 20.0,
            fall_px_per_frame: 3.6,
            rebound_px_per_frame: (0.8, 1.5),
            semi_major_px: 12f64.sqrt(),
            semi_minor_px: 7f64.sqrt(),
            paths: (0..50u32)
                .map(|i| {
                    let (c, r) = (i % 10, i / 10);
                    (15.0 + 38.0 * f64::from(c), r * 24 + c * 5)
                })
                .collect(),
        }
    }

    /// Centroid (px) of particle `i` in frame `k`.
    pub fn centre(&self, i: usize, k: u32) -> (f64, f64) {
        let (x0, phase) = self.paths[i];
        let tau = f64::from((k + phase) % self.period);
        let fall = f64::from(self.fall_frames);
        if tau < fall {
            (x0, self.top_y_px + self.fall_px_per_frame * tau)
        } else {
            let (vx, vy) = self.rebound_px_per_frame;
            let bottom = self.top_y_px + self.fall_px_per_frame * fall;
            (x0 + vx * (tau - fall), bottom - vy * (tau - fall))
        }
    }

    /// Draw frame `k` into `img` (resized to the scene).
    pub fn render(&self, k: u32, img: &mut GrayImage) {
        img.reset(self.width, self.height, self.bit_depth, self.background);
        for i in 0..self.paths.len() {
            let (cx, cy) = self.centre(i, k);
            draw_ellipse(
                img,
                cx,
                cy,
                self.semi_major_px,
                self.semi_minor_px,
                0.0,
                self.foreground,
            );
        }
    }

    /// The pixels of every frame of one loop, row-major.
    pub fn loop_frames(&self) -> Vec<Vec<u16>> {
        let mut img = GrayImage::new(0, 0, 0);
        (0..self.period)
            .map(|k| {
                self.render(k, &mut img);
                std::mem::take(&mut img.pixels)
            })
            .collect()
    }
}

/// Fill the pixels whose centres lie inside the ellipse.
pub fn draw_ellipse(img: &mut GrayImage, cx: f64, cy: f64, a: f64, b: f64, deg: f64, v: u16) {
    let (s, c) = deg.to_radians().sin_cos();
    let r = a.max(b).ceil();
    let (x0, x1) = ((cx - r).floor().max(0.0), (cx + r).ceil());
    let (y0, y1) = ((cy - r).floor().max(0.0), (cy + r).ceil());
    let (w, h) = (f64::from(img.width), f64::from(img.height));
    let mut y = y0;
    while y <= y1 && y < h {
        let mut x = x0;
        while x <= x1 && x < w {
            let (dx, dy) = (x - cx, y - cy);
            let u = dx * c + dy * s;
            let t = -dx * s + dy * c;
            if (u / a).powi(2) + (t / b).powi(2) <= 1.0 {
                img.set(x as u32, y as u32, v);
            }
            x += 1.0;
        }
        y += 1.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one() -> (Scene, SyntheticParticle) {
        let p = SyntheticParticle {
            start_frame: 0,
            x0_px: 100.0,
            y0_px: 20.0,
            v0: (0.1, 0.6),
            en: 0.4,
            et: 0.8,
            spin2_rev_s: 250.0,
            semi_major_px: 4.8,
            semi_minor_px: 3.5,
            orientation_deg: 0.0,
            after_frames: 50,
        };
        let mut s = Scene::jiang2019();
        s.particles.push(p);
        (s, p)
    }

    #[test]
    fn impact_is_where_the_particle_touches_the_substrate() {
        let (s, p) = one();
        let i = s.impact(&p).unwrap();
        // Energy: v1y^2 = v0y^2 + 2 g h with h in metres.
        let h = (370.0 - 3.5 - 20.0) / 28_400.0;
        assert!((i.v1.1 - (0.36 + 2.0 * GRAVITY * h).sqrt()).abs() < 1e-9);
        assert!((i.en() - 0.4).abs() < 1e-12);
        let before = s.pose(&p, i.frame.floor() as u64).unwrap();
        let after = s.pose(&p, i.frame.ceil() as u64).unwrap();
        assert!(before.1 <= 366.5 + 1e-9 && after.1 <= 366.5 + 1e-9);
        assert!(after.2 > 0.0 && before.2 == 0.0);
        assert!(s.pose(&p, i.frame.ceil() as u64 + 50).is_none());
    }

    #[test]
    fn rendered_area_is_the_ellipse_area() {
        let (s, _) = one();
        let mut img = GrayImage::new(0, 0, 0);
        s.render(10, &mut img);
        let dark = img.pixels.iter().filter(|&&v| v == 150).count() as f64;
        let area = std::f64::consts::PI * 4.8 * 3.5;
        assert!((dark - area).abs() < 0.15 * area, "{dark} vs {area}");
        assert_eq!(
            img.format(),
            crate::image::FrameFormat {
                width: 384,
                height: 384,
                bit_depth: 10
            }
        );
    }

    /// The tracker benchmark's frames as they were drawn before they became a [`Periodic`]
    /// scene: a 9 x 9 box around each centre, `dx^2 / 12 + dy^2 / 7 <= 1`.
    fn periodic_reference(k: u32) -> Vec<u16> {
        const SIDE: usize = 384;
        let mut img = vec![900u16; SIDE * SIDE];
        for i in 0..50u32 {
            let (c, r) = (i % 10, i / 10);
            let tau = f64::from((k + r * 24 + c * 5) % 120);
            let (dx, y) = if tau < 90.0 {
                (0.0, 20.0 + 3.6 * tau)
            } else {
                (0.8 * (tau - 90.0), 344.0 - 1.5 * (tau - 90.0))
            };
            let (cx, cy) = (15.0 + 38.0 * f64::from(c) + dx, y);
            let (x0, y0) = ((cx - 4.0) as usize, (cy - 4.0).max(0.0) as usize);
            for y in y0..(y0 + 9).min(SIDE) {
                for x in x0..(x0 + 9).min(SIDE) {
                    let (dx, dy) = (x as f64 - cx, y as f64 - cy);
                    if dx * dx / 12.0 + dy * dy / 7.0 <= 1.0 {
                        img[y * SIDE + x] = 120;
                    }
                }
            }
        }
        img
    }

    #[test]
    fn periodic_scene_loops_and_draws_the_benchmark_frames() {
        let p = Periodic::jiang2019();
        let frames = p.loop_frames();
        assert_eq!(frames.len(), 120);
        for (k, f) in frames.iter().enumerate() {
            assert!(*f == periodic_reference(k as u32), "frame {k}");
        }
        let mut img = GrayImage::new(0, 0, 0);
        p.render(120 + 7, &mut img);
        assert!(img.pixels == frames[7]);
        // Every particle reaches the substrate once per loop, at the end of its fall.
        assert_eq!(p.centre(0, 90), (15.0, 344.0));
    }

    #[test]
    fn falling_particles_are_deterministic() {
        let a = Scene::jiang2019().with_falling_particles(5, 7, 42);
        let b = Scene::jiang2019().with_falling_particles(5, 7, 42);
        assert_eq!(a, b);
        assert_eq!(a.particles[3].start_frame, 21);
        assert!(a.particles.iter().all(|p| a.impact(p).is_some()));
    }
}
