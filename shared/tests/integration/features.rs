//! Blob features (Eq. 5-10) against f64 computed from the pixel lists, within the documented
//! tolerances: centroid and axes to the 1/256 px rounding (plus 1e-6 relative), orientation to
//! 1 millidegree, aspect to its 1/65536 rounding (plus 1e-5 relative, for minor axes >= 0.5 px).

use crate::reference;

use proptest::prelude::*;
use reference::{Binary, blob_of, components, features_of};

fn check(pixels: &[(usize, usize)], w: usize, h: usize) -> Result<(), TestCaseError> {
    let b = blob_of(
        &reference::Component {
            pixels: pixels.to_vec(),
        },
        w,
        h,
        0,
    );
    let f = b.features();
    let r = features_of(pixels);
    prop_assert_eq!(f.area as usize, pixels.len());
    let q = 1.0 / 512.0 + 1e-9;
    prop_assert!(
        (f64::from(f.cx_q8) / 256.0 - r.cx).abs() <= q,
        "cx {} vs {}",
        f.cx_q8,
        r.cx
    );
    prop_assert!(
        (f64::from(f.cy_q8) / 256.0 - r.cy).abs() <= q,
        "cy {} vs {}",
        f.cy_q8,
        r.cy
    );
    let axis_tol = |x: f64| 1.0 / 512.0 + 1e-6 * x + 1e-5;
    prop_assert!(
        (f64::from(f.major_q8) / 256.0 - r.major).abs() <= axis_tol(r.major),
        "major {} vs {}",
        f.major_q8,
        r.major
    );
    prop_assert!(
        (f64::from(f.minor_q8) / 256.0 - r.minor).abs() <= axis_tol(r.major),
        "minor {} vs {}",
        f.minor_q8,
        r.minor
    );
    let c = b.central_moments();
    if c.c20 != c.c02 || c.c11 != 0 {
        let d = (f64::from(f.orientation_mdeg) / 1000.0 - r.orientation_deg).rem_euclid(180.0);
        let d = d.min(180.0 - d);
        prop_assert!(
            d <= 0.001,
            "orientation {} vs {}",
            f.orientation_mdeg,
            r.orientation_deg
        );
    } else {
        prop_assert_eq!(f.orientation_mdeg, 0, "isotropic blobs report 0");
    }
    prop_assert!(f.orientation_mdeg > -90_000 && f.orientation_mdeg <= 90_000);
    if r.minor >= 0.5 {
        let want = r.major / r.minor;
        let got = f64::from(f.aspect_q16) / 65536.0;
        prop_assert!(
            (got - want).abs() <= 1.0 / 131072.0 + 1e-5 * want,
            "aspect {} vs {}",
            got,
            want
        );
    }
    Ok(())
}

fn binary() -> impl Strategy<Value = Binary> {
    (1usize..=40, 1usize..=30, 0.3f64..0.9).prop_flat_map(|(w, h, p)| {
        proptest::collection::vec(proptest::bool::weighted(p), w * h).prop_map(move |px| Binary {
            w,
            h,
            px,
        })
    })
}

proptest! {
    #![proptest_config(crate::proptest_config(300))]

    #[test]
    fn random_blobs(img in binary()) {
        for c in components(&img) {
            check(&c.pixels, img.w, img.h)?;
        }
    }

    /// Filled ellipses anywhere up to x, y = 65000: the exact central moments keep the precision
    /// that raw moments of order 1e13 would lose in floating point.
    #[test]
    fn ellipses_far_from_the_origin(
        x0 in 0usize..65000, y0 in 0usize..65000,
        a in 0.5f64..12.0, ratio in 0.05f64..1.0, angle in -3.2f64..3.2,
    ) {
        let b = a * ratio;
        let (s, c) = angle.sin_cos();
        let r = a.ceil() as i64 + 1;
        let mut px = Vec::new();
        for dy in -r..=r {
            for dx in -r..=r {
                let (u, v) = (dx as f64 * c + dy as f64 * s, -(dx as f64) * s + dy as f64 * c);
                if (u / a).powi(2) + (v / b).powi(2) <= 1.0 {
                    px.push(((x0 as i64 + r + dx) as usize, (y0 as i64 + r + dy) as usize));
                }
            }
        }
        if !px.is_empty() {
            check(&px, 65535, 65535)?;
        }
    }
}
