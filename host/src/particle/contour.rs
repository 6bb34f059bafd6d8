//! The outer boundary of an 8-connected blob as a chain code (Moore-neighbour tracing, clockwise on
//! screen), its length by the Vossepoel-Smeulders estimator (L = 0.980 n_even + 1.406 n_odd -
//! 0.091 n_corner; Vossepoel & Smeulders, CGIP 20, 1982: unbiased for straight segments of all
//! directions to within about 1 %), and the polygon through the boundary pixel centres.

use super::mask::Mask;

/// Clockwise on screen (y down): E, SE, S, SW, W, NW, N, NE.
const DIRS: [(i64, i64); 8] = [
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
    (0, -1),
    (1, -1),
];

#[derive(Clone, Debug, PartialEq)]
pub struct Contour {
    /// The first (top-most, then left-most) boundary pixel.
    pub start: (i64, i64),
    /// Chain codes (indices into E, SE, S, SW, W, NW, N, NE).
    pub chain: Vec<u8>,
}

impl Contour {
    /// Trace the outer boundary of the blob containing the first `true` pixel. None when empty.
    pub fn trace(mask: &Mask) -> Option<Contour> {
        let first = mask.data.iter().position(|&b| b)?;
        let start = ((first % mask.width) as i64, (first / mask.width) as i64);
        let mut p = start;
        let mut back = (start.0 - 1, start.1);
        let mut chain: Vec<u8> = Vec::new();
        let limit = 4 * mask.count() + 8;
        loop {
            let rel = (back.0 - p.0, back.1 - p.1);
            let db = DIRS.iter().position(|&d| d == rel).unwrap_or(4);
            let found = (1..=8)
                .map(|t| (db + t) % 8)
                .find(|&d| mask.get(p.0 + DIRS[d].0, p.1 + DIRS[d].1));
            let Some(d) = found else { break };
            if p == start && chain.first() == Some(&(d as u8)) {
                break;
            }
            let before = DIRS[(d + 7) % 8];
            back = (p.0 + before.0, p.1 + before.1);
            p = (p.0 + DIRS[d].0, p.1 + DIRS[d].1);
            chain.push(d as u8);
            if chain.len() > limit {
                break;
            }
        }
        Some(Contour { start, chain })
    }

    /// Vossepoel-Smeulders length of the pixel-centre boundary, pixels.
    pub fn length(&self) -> f64 {
        let n = self.chain.len();
        let odd = self.chain.iter().filter(|&&c| c % 2 == 1).count();
        let corners = (0..n)
            .filter(|&i| self.chain[i] != self.chain[(i + 1) % n])
            .count();
        0.980 * (n - odd) as f64 + 1.406 * odd as f64 - 0.091 * corners as f64
    }

    /// The boundary pixel centres in order (pixel units, centres at half-integers).
    pub fn points(&self) -> Vec<[f64; 2]> {
        let mut p = self.start;
        let mut out = vec![[p.0 as f64 + 0.5, p.1 as f64 + 0.5]];
        for &c in &self.chain {
            let d = DIRS[c as usize];
            p = (p.0 + d.0, p.1 + d.1);
            out.push([p.0 as f64 + 0.5, p.1 as f64 + 0.5]);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_chain_closes_with_four_sides() {
        let m = Mask::from_fn(12, 12, |x, y| {
            (2.0..10.0).contains(&x) && (3.0..9.0).contains(&y)
        });
        let c = Contour::trace(&m).unwrap();
        assert_eq!(c.chain.len(), 2 * (7 + 5));
        let pts = c.points();
        assert_eq!(pts.first(), pts.last(), "closed");
    }

    #[test]
    fn non_convex_blob_closes() {
        let m = Mask::from_fn(20, 20, |x, y| {
            (2.0..18.0).contains(&x) && (2.0..18.0).contains(&y) && !(x > 8.0 && y < 10.0)
        });
        let c = Contour::trace(&m).unwrap();
        let pts = c.points();
        assert_eq!(pts.first(), pts.last());
        // 16 x 16 square minus a 9 x 8 notch: perimeter of the pixel-centre polygon is that of 15 x 15.
        assert!((c.length() - 0.98 * 60.0).abs() < 2.0, "{}", c.length());
    }
}
