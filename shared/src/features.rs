//! Blob finalisation (Eq. 5-10 of the paper): exact integer central moments, then the equivalent
//! ellipse in `f32` with `libm` — once per blob, never per pixel.
//!
//! Precision. The central moments are exact: `c_pq = M00^2 mu_pq` (e.g. `c20 = M00 M20 - M10^2`)
//! in i128, and the determinant `c20 c02 - c11^2` is exact too, so the minor axis is computed as
//! det / lambda_max without the cancellation of `(s - sqrt(D)) / 2` on thin blobs. The only rounding
//! is the conversion of these exact integers to f32 (relative 2^-24) and libm's `sqrtf`, `hypotf`,
//! `atan2f` (< 1 ulp / ~2 ulp), so against f64 the axes agree to a relative 1e-6 and the orientation
//! to 1e-5 deg before the fixed-point rounding of [`BlobFeatures`] (1/256 px, 1 millidegree,
//! 1/65536 aspect), which dominates. Why libm and not micromath: measured on 3-7 px ellipses,
//! micromath's `sqrt` is off by up to 6.1 % and its `atan2` by up to 0.16 deg (figures in the crate
//! docs), far above what a 1/256 px axis or a millidegree orientation needs; at blob rate (about
//! 50 blobs per frame) the cost of libm does not matter even on a Cortex-M4F. f32 rather than f64
//! because those cores have a single-precision FPU only. The tolerances are checked against f64 by
//! property tests (`shared/tests/integration/features.rs`): centroid and axes within 1/512 px +
//! 1e-6 relative, orientation within 1 millidegree, aspect within 1/131072 + 1e-5 relative.

use crate::blob::{Blob, BlobFeatures};

/// Central moments scaled by M00^2 (exact): `c20 = M00^2 mu20` etc. with mu as in Eq. 6.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct CentralMoments {
    pub m00: u64,
    pub c20: i128,
    pub c11: i128,
    pub c02: i128,
}

impl Blob {
    /// The exact second-order central moments, `M00^2` times the paper's mu_pq.
    pub fn central_moments(&self) -> CentralMoments {
        let m = self.moments;
        let (m00, m10, m01) = (i128::from(m.m00), i128::from(m.m10), i128::from(m.m01));
        // Exact for any real blob (|c| < 2^97 with u16 coordinates); wrapping only keeps made-up
        // moments (a hand-built `Blob`) from panicking.
        let m20 = i128::from(m.m20);
        CentralMoments {
            m00: m.m00,
            c20: m00.wrapping_mul(m20).wrapping_sub(m10.wrapping_mul(m10)),
            c11: m00
                .wrapping_mul(i128::from(m.m11))
                .wrapping_sub(m10.wrapping_mul(m01)),
            c02: m00
                .wrapping_mul(i128::from(m.m02))
                .wrapping_sub(m01.wrapping_mul(m01)),
        }
    }

    /// Area, centroid and the equivalent ellipse (Eq. 5-10); see the module docs for precision.
    ///
    /// Axes are the paper's L (Eq. 8-9: `L = sqrt(2 (mu20 + mu02 +- sqrt(..)))`, the semi-axes of
    /// the equivalent ellipse). A single pixel has zero axes and aspect 1; a blob of zero width
    /// (a line) has aspect `u32::MAX`.
    pub fn features(&self) -> BlobFeatures {
        let m = self.moments;
        if m.m00 == 0 {
            return BlobFeatures::default();
        }
        let c = self.central_moments();
        let centre_q8 = |sum: u64| {
            // In u64 when it fits (any real blob; the same quotient), else in u128.
            let q = match (sum.checked_mul(512), m.m00.checked_mul(2)) {
                (Some(a), Some(d)) if a.checked_add(m.m00).is_some() => u128::from((a + m.m00) / d),
                _ => (u128::from(sum) * 512 + u128::from(m.m00)) / (2 * u128::from(m.m00)),
            };
            i32::try_from(q).unwrap_or(i32::MAX)
        };
        // Scale so that the determinant below fits i128 (k = 0 for any blob below ~2^30 px).
        let big = c
            .c20
            .unsigned_abs()
            .max(c.c02.unsigned_abs())
            .max(c.c11.unsigned_abs());
        let k = (128 - big.leading_zeros()).saturating_sub(62);
        let (c20, c11, c02) = (c.c20 >> k, c.c11 >> k, c.c02 >> k);
        // |c| < 2^62 now, so these cannot overflow.
        let det = c20 * c02 - c11 * c11;
        let s = to_f32(c20 + c02);
        let d = libm::hypotf(to_f32(c20 - c02), to_f32(2 * c11));
        let lam_max = (s + d) / 2.0;
        let lam_min = if lam_max > 0.0 {
            (to_f32(det) / lam_max).max(0.0)
        } else {
            0.0
        };
        // L = 2 sqrt(lambda / M00^2) with lambda of the scaled covariance (times 2^k).
        let scale = libm::sqrtf(libm::ldexpf(1.0, k as i32)) / m.m00 as f32;
        let major = 2.0 * libm::sqrtf(lam_max) * scale;
        let minor = 2.0 * libm::sqrtf(lam_min) * scale;
        let theta = 0.5 * libm::atan2f(to_f32(2 * c11), to_f32(c20 - c02));
        let mut mdeg = libm::roundf(theta.to_degrees() * 1000.0) as i32;
        if mdeg <= -90_000 {
            mdeg += 180_000;
        }
        let aspect_q16 = if minor > 0.0 {
            libm::roundf(major / minor * 65536.0) as u32
        } else if major > 0.0 {
            u32::MAX
        } else {
            65536
        };
        BlobFeatures {
            area: u32::try_from(m.m00).unwrap_or(u32::MAX),
            cx_q8: centre_q8(m.m10),
            cy_q8: centre_q8(m.m01),
            major_q8: libm::roundf(major * 256.0) as u32,
            minor_q8: libm::roundf(minor * 256.0) as u32,
            orientation_mdeg: mdeg,
            aspect_q16,
        }
    }
}

/// `v as f32`, through i64 when it fits: the same rounded value, without the software i128
/// conversion (per blob on the MCU).
fn to_f32(v: i128) -> f32 {
    match i64::try_from(v) {
        Ok(v) => v as f32,
        Err(_) => v as f32,
    }
}

impl BlobFeatures {
    pub fn cx(&self) -> f32 {
        self.cx_q8 as f32 / 256.0
    }
    pub fn cy(&self) -> f32 {
        self.cy_q8 as f32 / 256.0
    }
    pub fn major(&self) -> f32 {
        self.major_q8 as f32 / 256.0
    }
    pub fn minor(&self) -> f32 {
        self.minor_q8 as f32 / 256.0
    }
    pub fn orientation_deg(&self) -> f32 {
        self.orientation_mdeg as f32 / 1000.0
    }
    pub fn aspect(&self) -> f32 {
        self.aspect_q16 as f32 / 65536.0
    }
}

#[cfg(test)]
mod tests {
    use crate::blob::{Blob, RawMoments};

    fn blob_of(pixels: &[(u64, u64)]) -> Blob {
        let mut m = RawMoments::default();
        for &(x, y) in pixels {
            m.add_pixel(x, y);
        }
        Blob {
            moments: m,
            ..Blob::default()
        }
    }

    #[test]
    fn made_up_moments_do_not_panic() {
        let m = RawMoments {
            m00: 3,
            m10: u64::MAX,
            m01: 1,
            m20: u64::MAX,
            m11: u64::MAX,
            m02: 7,
        };
        let _ = Blob {
            moments: m,
            ..Blob::default()
        }
        .features();
        let m = RawMoments {
            m00: u64::MAX,
            m10: 0,
            m01: 0,
            m20: u64::MAX,
            m11: 0,
            m02: u64::MAX,
        };
        let _ = Blob {
            moments: m,
            ..Blob::default()
        }
        .features();
    }

    #[test]
    fn single_pixel_and_horizontal_line() {
        let f = blob_of(&[(5, 7)]).features();
        assert_eq!(
            (f.area, f.cx_q8, f.cy_q8, f.major_q8, f.minor_q8),
            (1, 5 * 256, 7 * 256, 0, 0)
        );
        assert_eq!(f.aspect_q16, 65536);
        let line: [(u64, u64); 5] = core::array::from_fn(|i| (i as u64 + 2, 3));
        let f = blob_of(&line).features();
        // var = 2 px^2 -> L = 2 sqrt(2)
        assert_eq!(
            f.major_q8,
            libm::round(2.0 * libm::sqrt(2.0) * 256.0) as u32
        );
        assert_eq!(
            (f.minor_q8, f.orientation_mdeg, f.aspect_q16),
            (0, 0, u32::MAX)
        );
        assert_eq!(f.cx_q8, 4 * 256);
    }

    #[test]
    fn vertical_and_diagonal_lines_orientation() {
        let v: [(u64, u64); 4] = core::array::from_fn(|i| (3, i as u64));
        assert_eq!(blob_of(&v).features().orientation_mdeg, 90_000);
        // y grows downward: the pixels (0,0),(1,1),(2,2) run "down-right", +45 deg in image axes.
        let d: [(u64, u64); 3] = core::array::from_fn(|i| (i as u64, i as u64));
        assert_eq!(blob_of(&d).features().orientation_mdeg, 45_000);
        let a: [(u64, u64); 3] = core::array::from_fn(|i| (i as u64, 2 - i as u64));
        assert_eq!(blob_of(&a).features().orientation_mdeg, -45_000);
    }

    #[test]
    fn rectangle_axes_and_aspect() {
        // 6 x 2 block: var_x = 35/12, var_y = 1/4 -> aspect = sqrt(35/3).
        let mut px = [(0u64, 0u64); 12];
        for (i, p) in px.iter_mut().enumerate() {
            *p = (i as u64 % 6 + 10, i as u64 / 6 + 20);
        }
        let f = blob_of(&px).features();
        assert_eq!(
            f.major_q8,
            libm::round(2.0 * libm::sqrt(35.0 / 12.0) * 256.0) as u32
        );
        assert_eq!(f.minor_q8, 256);
        assert_eq!(
            f.aspect_q16,
            libm::round(libm::sqrt(35.0 / 3.0) * 65536.0) as u32
        );
        assert_eq!(f.orientation_mdeg, 0);
    }
}
