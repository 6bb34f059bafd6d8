//! Host reference model for the tests: a plain two-pass labeller (8-connectivity, equivalence
//! table), moments and features in f64 straight from the pixel lists, and the paper's threshold
//! rule evaluated on a list of pixels.
#![allow(dead_code)]

use rebound_shared::{BBox, Blob, BlobFlags, RawMoments};

/// A binary image, row-major.
#[derive(Clone, Debug)]
pub struct Binary {
    pub w: usize,
    pub h: usize,
    pub px: Vec<bool>,
}

impl Binary {
    pub fn new(w: usize, h: usize) -> Self {
        Binary {
            w,
            h,
            px: vec![false; w * h],
        }
    }
    pub fn get(&self, x: usize, y: usize) -> bool {
        self.px[y * self.w + x]
    }
    pub fn set(&mut self, x: usize, y: usize) {
        if x < self.w && y < self.h {
            self.px[y * self.w + x] = true;
        }
    }
}

/// A component: its pixels, in scan order.
#[derive(Clone, Debug)]
pub struct Component {
    pub pixels: Vec<(usize, usize)>,
}

fn find(parent: &mut [usize], mut a: usize) -> usize {
    while parent[a] != a {
        parent[a] = parent[parent[a]];
        a = parent[a];
    }
    a
}

/// Classic two-pass labelling: provisional labels from the four causal neighbours, equivalences
/// in a union-find table, second pass to resolve.
pub fn components(img: &Binary) -> Vec<Component> {
    let (w, h) = (img.w, img.h);
    let mut label = vec![0usize; w * h];
    let mut parent = vec![0usize];
    for y in 0..h {
        for x in 0..w {
            if !img.get(x, y) {
                continue;
            }
            let mut neigh = Vec::new();
            if x > 0 && img.get(x - 1, y) {
                neigh.push(label[y * w + x - 1]);
            }
            if y > 0 {
                for dx in [-1i64, 0, 1] {
                    let nx = x as i64 + dx;
                    if nx >= 0 && (nx as usize) < w && img.get(nx as usize, y - 1) {
                        neigh.push(label[(y - 1) * w + nx as usize]);
                    }
                }
            }
            let l = match neigh.iter().min() {
                None => {
                    parent.push(parent.len());
                    parent.len() - 1
                }
                Some(&m) => {
                    for &n in &neigh {
                        let (a, b) = (find(&mut parent, m), find(&mut parent, n));
                        if a != b {
                            parent[a.max(b)] = a.min(b);
                        }
                    }
                    m
                }
            };
            label[y * w + x] = l;
        }
    }
    let mut by_root: std::collections::BTreeMap<usize, Component> = Default::default();
    for y in 0..h {
        for x in 0..w {
            if img.get(x, y) {
                let r = find(&mut parent, label[y * w + x]);
                by_root
                    .entry(r)
                    .or_insert(Component { pixels: vec![] })
                    .pixels
                    .push((x, y));
            }
        }
    }
    by_root.into_values().collect()
}

/// The blob the front end should emit for a component (moments summed in f64, exact here since
/// every sum stays far below 2^53).
pub fn blob_of(c: &Component, w: usize, h: usize, frame: u32) -> Blob {
    let s = |f: &dyn Fn(f64, f64) -> f64| {
        c.pixels
            .iter()
            .map(|&(x, y)| f(x as f64, y as f64))
            .sum::<f64>() as u64
    };
    let moments = RawMoments {
        m00: c.pixels.len() as u64,
        m10: s(&|x, _| x),
        m01: s(&|_, y| y),
        m20: s(&|x, _| x * x),
        m11: s(&|x, y| x * y),
        m02: s(&|_, y| y * y),
    };
    let bbox = BBox {
        x_min: c.pixels.iter().map(|p| p.0).min().unwrap() as u16,
        y_min: c.pixels.iter().map(|p| p.1).min().unwrap() as u16,
        x_max: c.pixels.iter().map(|p| p.0).max().unwrap() as u16,
        y_max: c.pixels.iter().map(|p| p.1).max().unwrap() as u16,
    };
    let mut f = 0;
    if bbox.x_min == 0 {
        f |= BlobFlags::TOUCHES_LEFT;
    }
    if usize::from(bbox.x_max) == w - 1 {
        f |= BlobFlags::TOUCHES_RIGHT;
    }
    if bbox.y_min == 0 {
        f |= BlobFlags::TOUCHES_TOP;
    }
    if usize::from(bbox.y_max) == h - 1 {
        f |= BlobFlags::TOUCHES_BOTTOM;
    }
    Blob {
        frame,
        moments,
        bbox,
        flags: BlobFlags(f),
    }
}

/// Equivalent-ellipse features in f64 from the pixels (Eq. 5-10 with mu_pq = central sum / M00).
#[derive(Clone, Copy, Debug)]
pub struct RefFeatures {
    pub cx: f64,
    pub cy: f64,
    pub major: f64,
    pub minor: f64,
    pub orientation_deg: f64,
}

pub fn features_of(pixels: &[(usize, usize)]) -> RefFeatures {
    let n = pixels.len() as f64;
    let cx = pixels.iter().map(|p| p.0 as f64).sum::<f64>() / n;
    let cy = pixels.iter().map(|p| p.1 as f64).sum::<f64>() / n;
    let mu = |p: i32, q: i32| {
        pixels
            .iter()
            .map(|&(x, y)| (x as f64 - cx).powi(p) * (y as f64 - cy).powi(q))
            .sum::<f64>()
            / n
    };
    let (m20, m11, m02) = (mu(2, 0), mu(1, 1), mu(0, 2));
    let root = ((m20 - m02).powi(2) + 4.0 * m11 * m11).sqrt();
    RefFeatures {
        cx,
        cy,
        major: (2.0 * (m20 + m02 + root)).max(0.0).sqrt(),
        minor: (2.0 * (m20 + m02 - root)).max(0.0).sqrt(),
        orientation_deg: 0.5 * (2.0 * m11).atan2(m20 - m02).to_degrees(),
    }
}

/// The paper's iterative threshold, straight from its text, on a list of pixel values: class means
/// over the pixels themselves, T as an exact fraction, the 5 % rule by cross-multiplication (the
/// lists here are small enough for u128). Same documented edge rules as the crate: T0 clamped into
/// [Imin, Imax - 1], stop at a fixed point, at most 64 iterations, None for < 2 grey levels.
pub fn paper_threshold(pixels: &[u16], half_range: bool) -> Option<u16> {
    let imin = *pixels.iter().min()? as u128;
    let imax = *pixels.iter().max()? as u128;
    if imin == imax {
        return None;
    }
    let t0 = if half_range {
        (imax - imin) / 2
    } else {
        (imax + imin) / 2
    };
    let (mut num, mut den) = (t0.clamp(imin, imax - 1), 1u128);
    for _ in 0..64 {
        let split = num / den;
        let low: Vec<u128> = pixels
            .iter()
            .map(|&v| v as u128)
            .filter(|&v| v <= split)
            .collect();
        let high: Vec<u128> = pixels
            .iter()
            .map(|&v| v as u128)
            .filter(|&v| v > split)
            .collect();
        let (nb, sb) = (low.len() as u128, low.iter().sum::<u128>());
        let (np, sp) = (high.len() as u128, high.iter().sum::<u128>());
        let (n1, d1) = (sb * np + sp * nb, 2 * nb * np);
        let (a, b) = (n1 * den, num * d1);
        if a == b || 20 * a.abs_diff(b) < b {
            return Some((n1 / d1) as u16);
        }
        (num, den) = (n1, d1);
    }
    Some((num / den) as u16)
}
