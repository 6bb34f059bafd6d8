//! Binary silhouettes: the particle's pixels of one image, as the largest 8-connected blob with its
//! holes filled (the clustering and the shape figures describe the outer outline only).

use super::ParticleError;

/// A binary image, row-major, `true` = particle. Pixel (x, y) has its centre at (x + 0.5, y + 0.5)
/// in pixel units (column x to the right, row y downward).
#[derive(Clone, Debug, PartialEq)]
pub struct Mask {
    pub width: usize,
    pub height: usize,
    pub data: Vec<bool>,
}

impl Mask {
    pub fn new(width: usize, height: usize, data: Vec<bool>) -> Result<Self, ParticleError> {
        if width == 0 || height == 0 || data.len() != width * height {
            return Err(ParticleError::Invalid(format!(
                "mask of {width} x {height} pixels with {} values",
                data.len()
            )));
        }
        Ok(Self {
            width,
            height,
            data,
        })
    }

    /// A mask from a predicate on pixel centres (x, y) in pixel units.
    pub fn from_fn(width: usize, height: usize, f: impl Fn(f64, f64) -> bool) -> Self {
        let data = (0..width * height)
            .map(|i| f((i % width) as f64 + 0.5, (i / width) as f64 + 0.5))
            .collect();
        Self {
            width,
            height,
            data,
        }
    }

    pub fn get(&self, x: i64, y: i64) -> bool {
        x >= 0
            && y >= 0
            && (x as usize) < self.width
            && (y as usize) < self.height
            && self.data[y as usize * self.width + x as usize]
    }

    /// Inclusive bounding box (x0, y0, x1, y1) of the `true` pixels.
    pub fn bounding_box(&self) -> Result<(usize, usize, usize, usize), ParticleError> {
        let mut bb: Option<(usize, usize, usize, usize)> = None;
        for (i, _) in self.data.iter().enumerate().filter(|(_, b)| **b) {
            let (x, y) = (i % self.width, i / self.width);
            bb = Some(match bb {
                None => (x, y, x, y),
                Some((a, b, c, d)) => (a.min(x), b.min(y), c.max(x), d.max(y)),
            });
        }
        bb.ok_or_else(|| ParticleError::Invalid("the silhouette is empty".into()))
    }

    pub fn count(&self) -> usize {
        self.data.iter().filter(|&&b| b).count()
    }

    /// The largest 8-connected blob with its holes filled. Error when the mask is empty.
    pub fn largest_blob(&self) -> Result<Mask, ParticleError> {
        let (w, h) = (self.width, self.height);
        let mut label = vec![0u32; w * h];
        let mut best = (0usize, 0u32);
        let mut next = 0u32;
        let mut stack = Vec::new();
        for start in 0..w * h {
            if !self.data[start] || label[start] != 0 {
                continue;
            }
            next += 1;
            label[start] = next;
            stack.push(start);
            let mut size = 0usize;
            while let Some(i) = stack.pop() {
                size += 1;
                let (x, y) = ((i % w) as i64, (i / w) as i64);
                for (dx, dy) in NEIGHBOURS_8 {
                    let (nx, ny) = (x + dx, y + dy);
                    if self.get(nx, ny) {
                        let j = ny as usize * w + nx as usize;
                        if label[j] == 0 {
                            label[j] = next;
                            stack.push(j);
                        }
                    }
                }
            }
            if size > best.0 {
                best = (size, next);
            }
        }
        if best.0 == 0 {
            return Err(ParticleError::Invalid(
                "the image holds no particle pixels".into(),
            ));
        }
        let blob = Mask {
            width: w,
            height: h,
            data: label.iter().map(|&l| l == best.1).collect(),
        };
        Ok(blob.fill_holes())
    }

    /// Background not 4-connected to the image border becomes particle.
    pub fn fill_holes(&self) -> Mask {
        let (w, h) = (self.width, self.height);
        let mut outside = vec![false; w * h];
        let mut stack: Vec<usize> = (0..w * h)
            .filter(|&i| {
                let (x, y) = (i % w, i / w);
                (x == 0 || y == 0 || x == w - 1 || y == h - 1) && !self.data[i]
            })
            .collect();
        for &i in &stack {
            outside[i] = true;
        }
        while let Some(i) = stack.pop() {
            let (x, y) = ((i % w) as i64, (i / w) as i64);
            for (dx, dy) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                let (nx, ny) = (x + dx, y + dy);
                if nx < 0 || ny < 0 || nx >= w as i64 || ny >= h as i64 {
                    continue;
                }
                let j = ny as usize * w + nx as usize;
                if !self.data[j] && !outside[j] {
                    outside[j] = true;
                    stack.push(j);
                }
            }
        }
        Mask {
            width: w,
            height: h,
            data: outside.iter().map(|&o| !o).collect(),
        }
    }

    /// Fraction of the border pixels that are `true`.
    pub fn border_fraction(&self) -> f64 {
        let (w, h) = (self.width, self.height);
        let border: Vec<usize> = (0..w * h)
            .filter(|&i| {
                let (x, y) = (i % w, i / w);
                x == 0 || y == 0 || x == w - 1 || y == h - 1
            })
            .collect();
        border.iter().filter(|&&i| self.data[i]).count() as f64 / border.len() as f64
    }

    /// The bounding box of the `true` pixels with `margin` background pixels around it.
    pub fn cropped(&self, margin: usize) -> Result<Mask, ParticleError> {
        let (x0, y0, x1, y1) = self.bounding_box()?;
        let (w, h) = (x1 - x0 + 1 + 2 * margin, y1 - y0 + 1 + 2 * margin);
        let (ox, oy) = (x0 as i64 - margin as i64, y0 as i64 - margin as i64);
        let data = (0..w * h)
            .map(|i| self.get((i % w) as i64 + ox, (i / w) as i64 + oy))
            .collect();
        Mask::new(w, h, data)
    }

    /// Bin by `k` x `k` pixels: a binned pixel is particle when at least half its pixels are.
    pub fn binned(&self, k: usize) -> Result<Mask, ParticleError> {
        if k == 0 {
            return Err(ParticleError::Invalid("bin factor 0".into()));
        }
        let (w, h) = (self.width.div_ceil(k), self.height.div_ceil(k));
        let data = (0..w * h)
            .map(|i| {
                let (bx, by) = ((i % w) as i64 * k as i64, (i / w) as i64 * k as i64);
                let n = (0..k as i64)
                    .flat_map(|dy| (0..k as i64).map(move |dx| (dx, dy)))
                    .filter(|&(dx, dy)| self.get(bx + dx, by + dy))
                    .count();
                2 * n >= k * k
            })
            .collect();
        Mask::new(w, h, data)
    }

    pub fn invert(&self) -> Mask {
        Mask {
            width: self.width,
            height: self.height,
            data: self.data.iter().map(|&b| !b).collect(),
        }
    }
}

const NEIGHBOURS_8: [(i64, i64); 8] = [
    (1, 0),
    (-1, 0),
    (0, 1),
    (0, -1),
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
];

/// The particle of a grey image given its threshold: the phase that covers less of the image border
/// is the particle (bright particles on a dark SEM background and dark ones on a backlit background
/// both work), then the largest blob with its holes filled.
pub fn silhouette_from_grey(
    width: usize,
    height: usize,
    pixels: &[u16],
    threshold: u16,
) -> Result<Mask, ParticleError> {
    if pixels.len() != width * height {
        return Err(ParticleError::Invalid(format!(
            "image of {width} x {height} pixels with {} values",
            pixels.len()
        )));
    }
    let bright = Mask::new(
        width,
        height,
        pixels.iter().map(|&p| p > threshold).collect(),
    )?;
    let particle = if bright.border_fraction() > 0.5 {
        bright.invert()
    } else {
        bright
    };
    particle.largest_blob()
}

/// The particle of a grey (or already binary) image: the paper's iterative threshold (Section 2.3.1,
/// mid-range start) on the image's histogram, then `silhouette_from_grey`.
pub fn silhouette_from_image(img: &crate::image::GrayImage) -> Result<Mask, ParticleError> {
    let mut hist = vec![0u32; usize::from(img.max_value()) + 1];
    for &p in &img.pixels {
        if let Some(bin) = hist.get_mut(usize::from(p)) {
            *bin = bin.saturating_add(1);
        }
    }
    let t = rebound_shared::threshold::iterative_threshold(
        &hist,
        rebound_shared::threshold::InitialThreshold::MidRange,
    )
    .ok_or_else(|| {
        ParticleError::Invalid("the image has a single grey level: no particle".into())
    })?;
    silhouette_from_grey(img.width as usize, img.height as usize, &img.pixels, t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn largest_blob_keeps_the_big_one_and_fills_its_hole() {
        let m = Mask::from_fn(40, 40, |x, y| {
            let big = (x - 15.0).powi(2) + (y - 15.0).powi(2) < 100.0;
            let hole = (x - 15.0).powi(2) + (y - 15.0).powi(2) < 4.0;
            let small = (x - 34.0).powi(2) + (y - 34.0).powi(2) < 9.0;
            (big && !hole) || small
        });
        let b = m.largest_blob().unwrap();
        assert!(b.get(15, 15), "hole filled");
        assert!(!b.get(34, 34), "small blob dropped");
        assert!(b.count() > 300);
    }

    #[test]
    fn dark_particle_on_bright_background_is_found() {
        let (w, h) = (30, 20);
        let pixels: Vec<u16> = (0..w * h)
            .map(|i| {
                let (x, y) = (i % w, i / w);
                if (8..20).contains(&x) && (5..15).contains(&y) {
                    100
                } else {
                    900
                }
            })
            .collect();
        let m = silhouette_from_grey(w, h, &pixels, 500).unwrap();
        assert_eq!(m.count(), 12 * 10);
        assert!(m.get(10, 10));
    }

    #[test]
    fn binning_keeps_the_area() {
        let m = Mask::from_fn(64, 64, |x, y| {
            (x - 32.0).powi(2) + (y - 32.0).powi(2) < 400.0
        });
        let b = m.binned(4).unwrap();
        assert_eq!((b.width, b.height), (16, 16));
        let ratio = (b.count() * 16) as f64 / m.count() as f64;
        assert!((ratio - 1.0).abs() < 0.1, "{ratio}");
        assert!(m.binned(0).is_err());
    }

    #[test]
    fn empty_image_is_an_error() {
        let m = Mask::new(4, 4, vec![false; 16]).unwrap();
        assert!(m.largest_blob().is_err());
        assert!(Mask::new(4, 4, vec![false; 15]).is_err());
    }
}
