//! A synthetic camera: dark elliptical particles falling on a noisy back-lit background, bouncing
//! off a substrate with a set restitution and spinning after the bounce. It is a [`LineSource`], so it
//! stands in for the camera during board bring-up (records flow with no sensor attached), and it
//! makes the frames of the host tests and of `analyse bench firmware`.
//!
//! Floats are used per particle and per row span (never per pixel, except the noise, which is an
//! integer xorshift).

use embedded_hal_nb::nb;

use crate::line::{LineEvent, LineSource};

/// Parameters of the pattern, in pixels and frames.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PatternConfig {
    pub width: u16,
    pub height: u16,
    /// Back-light level, particle level and the half-width of the uniform noise (10-bit values).
    pub background: u16,
    pub foreground: u16,
    pub noise: u16,
    /// Gravity in px/frame^2 (9.81 m/s^2 at 28.4 px/mm and 5000 fps: 0.0111).
    pub gravity: f32,
    /// Row of the substrate surface.
    pub substrate: f32,
    /// Downward speed range at entry, px/frame.
    pub speed: (f32, f32),
    /// Largest horizontal speed, px/frame.
    pub drift: f32,
    /// Semi-major axis range, px (3-7 px across: 1.5..3.5).
    pub size: (f32, f32),
    /// Normal restitution range.
    pub restitution: (f32, f32),
    /// Particles that respawn above the frame after leaving it (the pattern holds at most `P`).
    pub particles: usize,
    /// Seed of the pattern's random number generator (positions, sizes, noise).
    pub seed: u32,
}

impl PatternConfig {
    /// The paper's camera (384 x 384, 10 bit, 5000 fps, 28.4 px/mm) and impacts (Table 4:
    /// |v1| about 0.64 m/s = 3.6 px/frame, |v1t| about 0.08 m/s).
    pub fn jiang2019(particles: usize, seed: u32) -> Self {
        Self {
            width: 384,
            height: 384,
            background: 800,
            foreground: 150,
            noise: 24,
            gravity: 9.81 * 28_400.0 / (5000.0 * 5000.0),
            substrate: 340.0,
            speed: (3.3, 4.0),
            drift: 0.4,
            size: (1.5, 3.5),
            restitution: (0.4, 0.7),
            particles,
            seed,
        }
    }
}

#[derive(Debug, Clone, Copy, Default)]
struct Particle {
    x: f32,
    y: f32,
    vx: f32,
    vy: f32,
    a: f32,
    b: f32,
    angle: f32,
    spin: f32,
    e: f32,
    bounced: bool,
    // Implicit ellipse P dx^2 + 2 Q dx dy + R dy^2 <= 1 at the current pose.
    p: f32,
    q: f32,
    r: f32,
}

impl Particle {
    fn pose(&mut self) {
        let (s, c) = libm::sincosf(self.angle);
        let (ia, ib) = (1.0 / (self.a * self.a), 1.0 / (self.b * self.b));
        self.p = c * c * ia + s * s * ib;
        self.q = c * s * (ia - ib);
        self.r = s * s * ia + c * c * ib;
    }
}

/// The synthetic camera with at most `P` particles and rows of at most `W` pixels.
#[derive(Debug, Clone)]
pub struct TestPattern<const W: usize, const P: usize> {
    config: PatternConfig,
    particles: heapless::Vec<Particle, P>,
    rng: u32,
    frame: u32,
    next: Next,
    row: [u16; W],
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Next {
    Start,
    Row(u16),
    End,
}

impl<const W: usize, const P: usize> TestPattern<W, P> {
    /// A pattern starting at frame `first`; `None` if the width exceeds `W`.
    pub fn new(config: PatternConfig, first: u32) -> Option<Self> {
        if usize::from(config.width) > W || config.width == 0 || config.height == 0 {
            return None;
        }
        let mut t = Self {
            config,
            particles: heapless::Vec::new(),
            rng: config.seed | 1,
            frame: first,
            next: Next::Start,
            row: [0; W],
        };
        for _ in 0..config.particles.min(P) {
            let mut p = t.spawn();
            // Spread the first generation over the fall so the frame is full from the start.
            p.y = t.uniform(-p.a - 60.0, config.substrate - 2.0 * p.a);
            let _ = t.particles.push(p);
        }
        Some(t)
    }

    pub fn config(&self) -> &PatternConfig {
        &self.config
    }

    /// Frame the next event belongs to.
    pub fn frame(&self) -> u32 {
        self.frame
    }

    fn next_u32(&mut self) -> u32 {
        let mut x = self.rng;
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        self.rng = x;
        x
    }

    fn uniform(&mut self, lo: f32, hi: f32) -> f32 {
        let u = (self.next_u32() >> 8) as f32 / (1u32 << 24) as f32;
        lo + (hi - lo) * u
    }

    fn spawn(&mut self) -> Particle {
        let c = self.config;
        let a = self.uniform(c.size.0, c.size.1);
        let mut p = Particle {
            x: self.uniform(8.0, f32::from(c.width) - 8.0),
            y: self.uniform(-120.0, -a - 1.0),
            vx: self.uniform(-c.drift, c.drift),
            vy: self.uniform(c.speed.0, c.speed.1),
            a,
            b: a / self.uniform(1.0, 1.6),
            angle: self.uniform(-1.5, 1.5),
            spin: self.uniform(-0.08, 0.08),
            e: self.uniform(c.restitution.0, c.restitution.1),
            bounced: false,
            ..Particle::default()
        };
        p.pose();
        p
    }

    /// Goes on to the next frame without emitting events (for callers that render rows themselves).
    pub fn advance(&mut self) {
        self.step();
        self.frame = self.frame.wrapping_add(1);
        self.next = Next::Start;
    }

    /// Moves every particle by one frame; particles that left the view respawn above it.
    fn step(&mut self) {
        let c = self.config;
        for i in 0..self.particles.len() {
            let mut p = self.particles[i];
            p.vy += c.gravity;
            p.x += p.vx;
            p.y += p.vy;
            if !p.bounced && p.y + p.a >= c.substrate {
                p.y = c.substrate - p.a;
                p.vy *= -p.e;
                p.bounced = true;
            }
            if p.bounced {
                p.angle += p.spin;
            }
            let gone = p.x < -p.a || p.x > f32::from(c.width) + p.a || (p.bounced && p.y < -p.a);
            if gone {
                p = self.spawn();
            }
            p.pose();
            self.particles[i] = p;
        }
    }

    /// Renders row `r` of the current frame into `out` (its length is the width to render).
    pub fn render_row(&self, r: u16, out: &mut [u16]) {
        render(&self.config, &self.particles, self.frame, r, out);
    }
}

fn render(c: &PatternConfig, particles: &[Particle], frame: u32, r: u16, out: &mut [u16]) {
    // Per-row noise seed: the same frame, row and seed always give the same pixels.
    let mut s =
        (frame.wrapping_mul(0x9E37_79B9) ^ u32::from(r).wrapping_mul(0x85EB_CA6B) ^ c.seed) | 1;
    let span = 2 * u32::from(c.noise) + 1;
    for px in out.iter_mut() {
        s ^= s << 13;
        s ^= s >> 17;
        s ^= s << 5;
        let n = ((u64::from(s) * u64::from(span)) >> 32) as u16;
        *px = c.background.saturating_sub(c.noise).saturating_add(n);
    }
    let y = f32::from(r);
    let last = out.len().saturating_sub(1) as f32;
    for p in particles {
        let dy = y - p.y;
        // Discriminant of P dx^2 + 2 Q dy dx + (R dy^2 - 1) = 0.
        let d = p.q * p.q * dy * dy - p.p * (p.r * dy * dy - 1.0);
        if d < 0.0 {
            continue;
        }
        let mid = p.x - p.q * dy / p.p;
        let half = libm::sqrtf(d) / p.p;
        let lo = libm::ceilf(mid - half).max(0.0);
        let hi = libm::floorf(mid + half).min(last);
        if lo > hi {
            continue;
        }
        for px in out.iter_mut().take(hi as usize + 1).skip(lo as usize) {
            *px = c.foreground;
        }
    }
}

impl<const W: usize, const P: usize> LineSource for TestPattern<W, P> {
    type Error = core::convert::Infallible;

    fn poll_event(&mut self) -> nb::Result<LineEvent<'_>, Self::Error> {
        let f = self.frame;
        match self.next {
            Next::Start => {
                self.next = Next::Row(0);
                Ok(LineEvent::FrameStart { frame: f })
            }
            Next::Row(r) => {
                self.next = if r + 1 >= self.config.height {
                    Next::End
                } else {
                    Next::Row(r + 1)
                };
                let w = usize::from(self.config.width);
                render(&self.config, &self.particles, f, r, &mut self.row[..w]);
                Ok(LineEvent::Row {
                    frame: f,
                    row: r,
                    pixels: &self.row[..w],
                })
            }
            Next::End => {
                self.next = Next::Start;
                self.step();
                self.frame = self.frame.wrapping_add(1);
                Ok(LineEvent::FrameEnd { frame: f })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pattern_is_deterministic_and_shows_particles() {
        let cfg = PatternConfig::jiang2019(50, 7);
        let mut a = TestPattern::<384, 64>::new(cfg, 0).unwrap();
        let b = a.clone();
        let mut dark = 0usize;
        let mut rows = 0;
        let mut first_row = [0u16; 384];
        b.render_row(0, &mut first_row);
        loop {
            match a.poll_event() {
                Ok(LineEvent::Row { row, pixels, .. }) => {
                    if row == 0 {
                        assert_eq!(pixels, &first_row[..]);
                    }
                    rows += 1;
                    dark += pixels.iter().filter(|&&p| p == cfg.foreground).count();
                    assert!(
                        pixels.iter().all(
                            |&p| p == cfg.foreground || p.abs_diff(cfg.background) <= cfg.noise
                        )
                    );
                }
                Ok(LineEvent::FrameEnd { frame }) => {
                    assert_eq!(frame, 0);
                    break;
                }
                Ok(LineEvent::FrameStart { frame }) => assert_eq!(frame, 0),
                Err(_) => unreachable!(),
            }
        }
        assert_eq!(rows, 384);
        // Tens of particles of 5-35 px each are in view.
        assert!(dark > 20 * 5 && dark < 50 * 45, "{dark}");
        assert_eq!(a.frame(), 1);
    }

    #[test]
    fn too_wide_is_refused() {
        assert!(TestPattern::<100, 4>::new(PatternConfig::jiang2019(4, 1), 0).is_none());
    }
}
