//! Shape figures of a silhouette as the paper reports them (Figure 3, Section 2.3.1).
//!
//! Axes from the image moments, Eq. 4-9. Eq. 8-9 as printed,
//! L = sqrt(2 (mu20 + mu02 +/- sqrt((mu20 - mu02)^2 + 4 mu11^2))) with mu_pq the central moments over
//! M00, are the SEMI-axes of the ellipse of equal second moments (a disc of radius R gives R). The
//! figures here are FULL axes, twice that, which is what Figure 3 lists (199/148 um for P1).
//!
//! Perimeter C: the Vossepoel-Smeulders length of the 8-connected chain code through the boundary
//! pixel centres, plus pi pixels, because that chain runs half a pixel inside the outline and a closed
//! curve offset outward by h grows by 2 pi h. (A raw pixel-edge count would overestimate a disc's
//! perimeter by 4/pi = 27 %; this one is within about 1 % for boundaries of any direction.)
//! Sphericity is 4 pi A / C^2 with A the pixel count.

use super::contour::Contour;
use super::mask::Mask;
use serde::Serialize;

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Outline {
    /// Area in pixels.
    pub area_px: f64,
    /// Centroid (x, y) in pixel units, pixel centres at half-integers.
    pub centroid_px: [f64; 2],
    /// Full major and minor axes (twice Eq. 8-9), pixels.
    pub major_px: f64,
    pub minor_px: f64,
    /// Orientation of the major axis to the image x axis, degrees, in (-90, 90] (Eq. 10, atan2).
    pub orientation_deg: f64,
    /// Perimeter estimate, pixels (Vossepoel-Smeulders chain length + pi).
    pub perimeter_px: f64,
}

impl Outline {
    pub fn of(mask: &Mask) -> Outline {
        let pixels: Vec<(f64, f64)> = mask
            .data
            .iter()
            .enumerate()
            .filter(|(_, b)| **b)
            .map(|(i, _)| ((i % mask.width) as f64 + 0.5, (i / mask.width) as f64 + 0.5))
            .collect();
        let m00 = pixels.len() as f64;
        let (cx, cy) = if m00 > 0.0 {
            let (sx, sy) = pixels
                .iter()
                .fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
            (sx / m00, sy / m00)
        } else {
            (0.0, 0.0)
        };
        let (mut mu20, mut mu02, mut mu11) = (0.0f64, 0.0, 0.0);
        for (x, y) in &pixels {
            let (x, y) = (x - cx, y - cy);
            mu20 += x * x;
            mu02 += y * y;
            mu11 += x * y;
        }
        if m00 > 0.0 {
            mu20 /= m00;
            mu02 /= m00;
            mu11 /= m00;
        }
        let root = ((mu20 - mu02).powi(2) + 4.0 * mu11 * mu11).sqrt();
        let semi_major = (2.0 * (mu20 + mu02 + root)).max(0.0).sqrt();
        let semi_minor = (2.0 * (mu20 + mu02 - root)).max(0.0).sqrt();
        let chain_length = Contour::trace(mask).map_or(0.0, |c| c.length());
        Outline {
            area_px: m00,
            centroid_px: [cx, cy],
            major_px: 2.0 * semi_major,
            minor_px: 2.0 * semi_minor,
            orientation_deg: 0.5 * (2.0 * mu11).atan2(mu20 - mu02).to_degrees(),
            perimeter_px: chain_length + std::f64::consts::PI,
        }
    }

    /// Lmajor / Lminor (>= 1), as the paper reports it.
    pub fn aspect(&self) -> f64 {
        self.major_px / self.minor_px
    }

    /// 4 pi A / C^2.
    pub fn sphericity(&self) -> f64 {
        4.0 * std::f64::consts::PI * self.area_px / (self.perimeter_px * self.perimeter_px)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ellipse_axes_are_full_axes() {
        // Semi-axes 60 and 30 px at 30 degrees.
        let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
        let m = Mask::from_fn(200, 200, |x, y| {
            let (u, v) = (x - 100.0, y - 100.0);
            let (a, b) = (u * c + v * s, -u * s + v * c);
            (a / 60.0).powi(2) + (b / 30.0).powi(2) < 1.0
        });
        let o = Outline::of(&m);
        assert!((o.major_px - 120.0).abs() < 1.0, "{}", o.major_px);
        assert!((o.minor_px - 60.0).abs() < 1.0, "{}", o.minor_px);
        assert!(
            (o.orientation_deg - 30.0).abs() < 0.5,
            "{}",
            o.orientation_deg
        );
        assert!((o.aspect() - 2.0).abs() < 0.03);
        // Ramanujan's perimeter of the ellipse: 4 pi A / C^2 = 0.8432 for a/b = 2.
        assert!((o.sphericity() - 0.843).abs() < 0.02, "{}", o.sphericity());
    }

    #[test]
    fn disc_and_diamond_sphericity() {
        let disc = Mask::from_fn(120, 120, |x, y| {
            (x - 60.0).powi(2) + (y - 60.0).powi(2) < 2500.0
        });
        let o = Outline::of(&disc);
        assert!((o.sphericity() - 1.0).abs() < 0.02, "{}", o.sphericity());
        // A square turned by 45 deg: pi/4 (its sharp digital corners cost about 3 %).
        let diamond = Mask::from_fn(120, 120, |x, y| (x - 60.0).abs() + (y - 60.0).abs() < 50.0);
        let s = Outline::of(&diamond).sphericity();
        assert!((s - std::f64::consts::FRAC_PI_4).abs() < 0.03, "{s}");
    }
}
