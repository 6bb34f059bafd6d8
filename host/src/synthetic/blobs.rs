//! Static synthetic camera frames with known truth, for the front-end benchmark, the demo and tests:
//! irregular dark blobs 3-7 px across on a noisy, vignetted back-lit background (10 bit by
//! default), about 50 per frame as in the paper's experiments, and regular 1-px patterns
//! ([`Pattern`]: stripes, checkerboard), the labeller's worst cases. Deterministic: frame `i` of a
//! scene depends only on (seed, i).
//!
//! A pixel belongs to a blob iff its centre lies inside the blob's outline, and the particle and
//! background levels are many noise deviations apart, so any threshold between them recovers the
//! drawn pixel sets exactly: the truth is the exact raw moments of those sets.

use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, Normal};
use rand_pcg::Pcg64;
use rebound_shared::{BBox, Blob, BlobFlags, RawMoments};

use crate::experiment::JIANG2019;

/// What a synthetic frame shows.
#[derive(Clone, Debug, PartialEq)]
pub struct SyntheticScene {
    pub width: u16,
    pub height: u16,
    pub bit_depth: u8,
    /// Blobs per frame (fewer if they do not fit without touching).
    pub blobs: usize,
    /// Back-light level at the image centre.
    pub background: u16,
    /// Relative drop of the back-light towards the corners (vignetting).
    pub vignetting: f64,
    /// Mean grey level inside a particle.
    pub particle: u16,
    /// Standard deviation of the pixel noise (grey levels).
    pub noise_sd: f64,
    /// Range of blob diameters in pixels.
    pub diameter_px: (f64, f64),
    pub seed: u64,
}

impl Default for SyntheticScene {
    /// The paper's camera: 384 x 384 px, 10 bit, 50 particles of 3-7 px.
    fn default() -> Self {
        SyntheticScene {
            width: JIANG2019.width_px,
            height: JIANG2019.height_px,
            bit_depth: JIANG2019.bit_depth,
            blobs: 50,
            background: 820,
            vignetting: 0.1,
            particle: 160,
            noise_sd: 12.0,
            diameter_px: (3.0, 7.0),
            seed: 1,
        }
    }
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SyntheticError {
    #[error("frame size {0}x{1} is empty")]
    EmptyFrame(u16, u16),
    #[error("bit depth {0} outside 1..=16")]
    BitDepth(u8),
    #[error("blob diameters {} and {} must be positive and increasing", .0.0, .0.1)]
    Diameter((f64, f64)),
    #[error("noise standard deviation {0} is not a finite non-negative number")]
    Noise(f64),
}

/// One frame: row-major pixels and the blobs drawn into it.
#[derive(Clone, Debug)]
pub struct SyntheticFrame {
    pub width: u16,
    pub height: u16,
    pub pixels: Vec<u16>,
    /// The drawn blobs as the front end should report them (frame number, moments, bbox, border
    /// flags), in drawing order.
    pub truth: Vec<Blob>,
}

impl SyntheticFrame {
    pub fn rows(&self) -> impl Iterator<Item = &[u16]> {
        self.pixels.chunks_exact(usize::from(self.width))
    }
}

/// Renders frame `index` of `scene`.
pub fn render_frame(scene: &SyntheticScene, index: u32) -> Result<SyntheticFrame, SyntheticError> {
    let (w, h) = (usize::from(scene.width), usize::from(scene.height));
    if w == 0 || h == 0 {
        return Err(SyntheticError::EmptyFrame(scene.width, scene.height));
    }
    if !(1..=16).contains(&scene.bit_depth) {
        return Err(SyntheticError::BitDepth(scene.bit_depth));
    }
    let (dmin, dmax) = scene.diameter_px;
    if !(dmin > 0.0 && dmax >= dmin && dmax.is_finite()) {
        return Err(SyntheticError::Diameter(scene.diameter_px));
    }
    let noise =
        Normal::new(0.0, scene.noise_sd).map_err(|_| SyntheticError::Noise(scene.noise_sd))?;
    let mut rng =
        Pcg64::seed_from_u64(scene.seed ^ u64::from(index).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let mut mask = vec![false; w * h];
    let mut truth: Vec<Blob> = Vec::with_capacity(scene.blobs);
    let margin = dmax / 2.0 + 1.0;
    for _ in 0..scene.blobs * 50 {
        if truth.len() == scene.blobs {
            break;
        }
        let cx =
            rng.random_range(margin.min(w as f64 / 2.0)..=(w as f64 - margin).max(w as f64 / 2.0));
        let cy =
            rng.random_range(margin.min(h as f64 / 2.0)..=(h as f64 - margin).max(h as f64 / 2.0));
        let outline = Outline::random(&mut rng, cx, cy, dmin, dmax);
        let Some(blob) = outline.rasterise(w, h, index) else {
            continue;
        };
        // Keep a gap of at least one background pixel (8-connectivity would join them).
        let b = blob.bbox;
        let clear = truth.iter().all(|t| {
            let t = t.bbox;
            b.x_min > t.x_max + 1
                || t.x_min > b.x_max + 1
                || b.y_min > t.y_max + 1
                || t.y_min > b.y_max + 1
        });
        if !clear {
            continue;
        }
        for y in b.y_min..=b.y_max {
            for x in b.x_min..=b.x_max {
                if outline.contains(f64::from(x), f64::from(y)) {
                    mask[usize::from(y) * w + usize::from(x)] = true;
                }
            }
        }
        truth.push(blob);
    }
    let max = f64::from(((1u32 << scene.bit_depth) - 1) as u16);
    let (xc, yc) = ((w as f64 - 1.0) / 2.0, (h as f64 - 1.0) / 2.0);
    let r2max = xc * xc + yc * yc + 1.0;
    let mut pixels = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            let r2 = (x as f64 - xc).powi(2) + (y as f64 - yc).powi(2);
            let level = if mask[y * w + x] {
                f64::from(scene.particle)
            } else {
                f64::from(scene.background) * (1.0 - scene.vignetting * r2 / r2max)
            };
            let v: f64 = level + noise.sample(&mut rng);
            pixels.push(v.round().clamp(0.0, max) as u16);
        }
    }
    Ok(SyntheticFrame {
        width: scene.width,
        height: scene.height,
        pixels,
        truth,
    })
}

/// A blob outline: an ellipse whose radius is modulated by two low harmonics (irregular, convex
/// or slightly concave).
#[derive(Clone, Copy, Debug)]
struct Outline {
    cx: f64,
    cy: f64,
    a: f64,
    b: f64,
    angle: f64,
    harmonics: [(f64, f64); 2],
}

impl Outline {
    fn random(rng: &mut Pcg64, cx: f64, cy: f64, dmin: f64, dmax: f64) -> Outline {
        let a = rng.random_range(dmin..=dmax) / 2.0;
        let b = a * rng.random_range(0.6..=1.0);
        let tau = std::f64::consts::TAU;
        Outline {
            cx,
            cy,
            a,
            b,
            angle: rng.random_range(0.0..tau),
            harmonics: [
                (rng.random_range(0.0..0.12), rng.random_range(0.0..tau)),
                (rng.random_range(0.0..0.08), rng.random_range(0.0..tau)),
            ],
        }
    }

    fn contains(&self, x: f64, y: f64) -> bool {
        let (dx, dy) = (x - self.cx, y - self.cy);
        let (s, c) = self.angle.sin_cos();
        let (u, v) = (dx * c + dy * s, -dx * s + dy * c);
        let phi = v.atan2(u);
        let [(a3, p3), (a5, p5)] = self.harmonics;
        let k = 1.0 + a3 * (3.0 * phi + p3).cos() + a5 * (5.0 * phi + p5).cos();
        (u / self.a).powi(2) + (v / self.b).powi(2) <= k * k
    }

    /// The pixel set as a blob with exact moments, or `None` if it is empty or leaves the frame.
    fn rasterise(&self, w: usize, h: usize, frame: u32) -> Option<Blob> {
        let r = self.a * 1.25 + 1.0;
        let x0 = (self.cx - r).floor().max(0.0) as usize;
        let y0 = (self.cy - r).floor().max(0.0) as usize;
        let x1 = ((self.cx + r).ceil() as usize).min(w - 1);
        let y1 = ((self.cy + r).ceil() as usize).min(h - 1);
        let mut m = RawMoments::default();
        let mut bbox = BBox {
            x_min: u16::MAX,
            y_min: u16::MAX,
            x_max: 0,
            y_max: 0,
        };
        for y in y0..=y1 {
            for x in x0..=x1 {
                if self.contains(x as f64, y as f64) {
                    m.add_pixel(x as u64, y as u64);
                    bbox.x_min = bbox.x_min.min(x as u16);
                    bbox.y_min = bbox.y_min.min(y as u16);
                    bbox.x_max = bbox.x_max.max(x as u16);
                    bbox.y_max = bbox.y_max.max(y as u16);
                }
            }
        }
        if m.m00 == 0 {
            return None;
        }
        let mut flags = 0;
        flags |= if bbox.x_min == 0 {
            BlobFlags::TOUCHES_LEFT
        } else {
            0
        };
        flags |= if usize::from(bbox.x_max) + 1 == w {
            BlobFlags::TOUCHES_RIGHT
        } else {
            0
        };
        flags |= if bbox.y_min == 0 {
            BlobFlags::TOUCHES_TOP
        } else {
            0
        };
        flags |= if usize::from(bbox.y_max) + 1 == h {
            BlobFlags::TOUCHES_BOTTOM
        } else {
            0
        };
        Some(Blob {
            frame,
            moments: m,
            bbox,
            flags: BlobFlags(flags),
        })
    }
}

/// Regular 1-px patterns, the labeller's worst cases: every particle pixel its own run, known
/// without drawing ([`Pattern::runs_per_row`]). Drawn over any frame, row by row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pattern {
    /// 1-px vertical lines every `period` px, from column 0.
    Stripes { period: usize },
    /// A 1-px checkerboard, column 0 of row 0 a particle pixel.
    Checker,
}

impl Pattern {
    /// Whether pixel (`x`, `y`) is a particle pixel.
    pub fn is_particle(self, x: usize, y: usize) -> bool {
        match self {
            Pattern::Stripes { period } => x.is_multiple_of(period.max(1)),
            Pattern::Checker => (x + y).is_multiple_of(2),
        }
    }

    /// Overwrites row `y` with the pattern: `particle` or `background` in every pixel.
    pub fn fill_row(self, y: usize, row: &mut [u16], particle: u16, background: u16) {
        for (x, p) in row.iter_mut().enumerate() {
            *p = if self.is_particle(x, y) {
                particle
            } else {
                background
            };
        }
    }

    /// Runs (horizontal stretches of particle pixels) in a row `width` px wide: the pattern's
    /// truth.
    pub fn runs_per_row(self, width: usize) -> usize {
        match self {
            Pattern::Stripes { period } => width.div_ceil(period.max(1)),
            Pattern::Checker => width.div_ceil(2),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deterministic_and_blobs_as_requested() {
        let scene = SyntheticScene::default();
        let a = render_frame(&scene, 3).unwrap();
        let b = render_frame(&scene, 3).unwrap();
        assert_eq!(a.pixels, b.pixels);
        assert_eq!(a.truth, b.truth);
        assert_ne!(a.pixels, render_frame(&scene, 4).unwrap().pixels);
        assert_eq!(a.truth.len(), 50);
        assert_eq!(a.pixels.len(), 384 * 384);
        for t in &a.truth {
            let across = t.bbox.x_max - t.bbox.x_min + 1;
            assert!((2..=9).contains(&across), "{across}");
            let x = usize::from(t.bbox.x_min);
            let y = usize::from(t.bbox.y_min);
            assert!(
                a.pixels[y * 384..(y + 1) * 384][x..=usize::from(t.bbox.x_max)]
                    .iter()
                    .any(|&v| v < 400)
            );
        }
        assert!(a.pixels.iter().all(|&v| v <= 1023));
    }

    #[test]
    fn patterns_have_the_runs_they_promise() {
        for (p, runs) in [
            (Pattern::Stripes { period: 3 }, 128),
            (Pattern::Checker, 192),
        ] {
            assert_eq!(p.runs_per_row(384), runs);
            for y in 0..3 {
                let mut row = vec![0u16; 384];
                p.fill_row(y, &mut row, 100, 800);
                let counted = (0..384)
                    .filter(|&x| row[x] == 100 && (x == 0 || row[x - 1] != 100))
                    .count();
                assert_eq!(counted, runs, "{p:?} row {y}");
                assert!(row.iter().all(|&v| v == 100 || v == 800));
            }
        }
    }

    #[test]
    fn invalid_scenes_are_errors() {
        let bad = SyntheticScene {
            width: 0,
            ..SyntheticScene::default()
        };
        assert_eq!(
            render_frame(&bad, 0).unwrap_err(),
            SyntheticError::EmptyFrame(0, 384)
        );
        let bad = SyntheticScene {
            diameter_px: (5.0, 2.0),
            ..SyntheticScene::default()
        };
        assert!(render_frame(&bad, 0).is_err());
        let bad = SyntheticScene {
            noise_sd: f64::NAN,
            ..SyntheticScene::default()
        };
        assert!(render_frame(&bad, 0).is_err());
    }
}
