//! The streaming labeller against the two-pass reference: same blobs, same exact moments, same
//! border flags, each blob emitted on the first row that no longer touches it; under capacity
//! overflow nothing but the affected blobs changes, and those are flagged.

use crate::reference;

use proptest::prelude::*;
use rebound_shared::{
    Blob, BlobFlags, FrameSummary, FrontEnd, FrontEndConfig, InitialThreshold, Polarity,
    PolarityMode,
};
use reference::{Binary, blob_of, components};

const W: usize = 48;
const LO: u16 = 100;
const HI: u16 = 900;

/// Streams `img` (particles dark, or bright if `bright`) through a front end with `B` labels;
/// returns each blob with the number of rows pushed when it came out, and the summary.
fn stream<const B: usize>(img: &Binary, bright: bool) -> (Vec<(Blob, usize)>, FrameSummary) {
    let polarity = if bright {
        Polarity::BrightOnDark
    } else {
        Polarity::DarkOnBright
    };
    let cfg = FrontEndConfig {
        width: img.w as u16,
        height: img.h as u16,
        bit_depth: 10,
        polarity: PolarityMode::Fixed(polarity),
        initial: InitialThreshold::MidRange,
        first_threshold: Some(500),
        min_area: 0,
        ..FrontEndConfig::jiang2019()
    };
    let mut fe = FrontEnd::<W, B>::new(cfg).unwrap();
    let mut out = Vec::new();
    fe.begin_frame(42);
    for y in 0..img.h {
        let row: Vec<u16> = (0..img.w)
            .map(|x| if img.get(x, y) == bright { HI } else { LO })
            .collect();
        fe.push_row(&row, &mut |b| out.push((b, y + 1))).unwrap();
    }
    let s = fe.end_frame(&mut |b| out.push((b, img.h + 1)));
    (out, s)
}

fn key(b: &Blob) -> (u16, u16, u16, u16, u64, u64) {
    (
        b.bbox.y_min,
        b.bbox.x_min,
        b.bbox.y_max,
        b.bbox.x_max,
        b.moments.m00,
        b.moments.m10,
    )
}

fn check_exact(img: &Binary) -> Result<(), TestCaseError> {
    let mut want: Vec<Blob> = components(img)
        .iter()
        .map(|c| blob_of(c, img.w, img.h, 42))
        .collect();
    want.sort_by_key(key);
    for bright in [false, true] {
        let (out, s) = stream::<64>(img, bright);
        // (A uniform image sets NO_NEW_THRESHOLD; nothing else may be flagged.)
        let flags = s.flags & !FrameSummary::NO_NEW_THRESHOLD;
        prop_assert_eq!((s.runs_dropped, s.blobs_dropped, flags), (0, 0, 0));
        prop_assert_eq!(s.blobs as usize, out.len());
        for (b, rows) in &out {
            // Latency one row: out after row y_max + 1 arrives (or at the end of the frame).
            let due = (usize::from(b.bbox.y_max) + 2).min(img.h + 1);
            prop_assert_eq!(*rows, due, "blob {:?} emitted late or early", b.bbox);
        }
        let mut got: Vec<Blob> = out.into_iter().map(|(b, _)| b).collect();
        got.sort_by_key(key);
        prop_assert_eq!(&got, &want);
    }
    Ok(())
}

fn binary() -> impl Strategy<Value = Binary> {
    (1usize..=W, 1usize..=24, 0.05f64..0.8).prop_flat_map(|(w, h, p)| {
        proptest::collection::vec(proptest::bool::weighted(p), w * h).prop_map(move |px| Binary {
            w,
            h,
            px,
        })
    })
}

/// Adversarial shapes, parameterised by size and kind.
fn adversarial(kind: u8, w: usize, h: usize, k: usize) -> Binary {
    let mut img = Binary::new(w, h);
    match kind {
        // Square spiral: one long blob whose arms meet only through the turns.
        0 => {
            let (mut x0, mut y0, mut x1, mut y1) = (0i64, 0i64, w as i64 - 1, h as i64 - 1);
            while x0 <= x1 && y0 <= y1 {
                for x in x0..=x1 {
                    img.set(x as usize, y0 as usize);
                }
                for y in y0..=y1 {
                    img.set(x1 as usize, y as usize);
                }
                for x in x0..=x1 {
                    img.set(x as usize, y1 as usize);
                }
                for y in (y0 + 2)..=y1 {
                    img.set(x0 as usize, y as usize);
                }
                if x0 + 2 <= x1 {
                    img.set(x0 as usize + 1, y0 as usize + 2);
                }
                (x0, y0, x1, y1) = (x0 + 2, y0 + 4, x1 - 2, y1 - 2);
                y0 -= 2;
            }
        }
        // Comb: teeth every k+1 columns, joined only on the last row (U shapes merging late).
        1 => {
            for x in (0..w).step_by(k + 1) {
                for y in 0..h {
                    img.set(x, y);
                }
            }
            for x in 0..w {
                img.set(x, h - 1);
            }
        }
        // Checkerboard: one blob through diagonal contacts only.
        2 => {
            for y in 0..h {
                for x in 0..w {
                    if (x + y) % 2 == 0 {
                        img.set(x, y);
                    }
                }
            }
        }
        // Full rows every k-th row (separate blobs) and a full column joining half of them.
        3 => {
            for y in (0..h).step_by(k + 1) {
                for x in 0..w {
                    img.set(x, y);
                }
            }
            for y in 0..h / 2 {
                img.set(w - 1, y);
            }
        }
        // Single pixels on a sparse lattice.
        4 => {
            for y in (0..h).step_by(2) {
                for x in (0..w).step_by(2 + k % 3) {
                    img.set(x, y);
                }
            }
        }
        // Blobs on every border and corner, plus the frame's outline as one ring.
        5 => {
            for x in 0..w {
                img.set(x, 0);
                img.set(x, h - 1);
            }
            for y in 0..h {
                img.set(0, y);
                img.set(w - 1, y);
            }
            for (x, y) in [
                (2, 2),
                (w / 2, 2),
                (w.saturating_sub(3), h / 2),
                (2, h.saturating_sub(3)),
            ] {
                img.set(x, y);
            }
        }
        // Vertical stripes: the most runs a row can have.
        _ => {
            for y in 0..h {
                for x in (0..w).step_by(2) {
                    img.set(x, y);
                }
            }
        }
    }
    img
}

proptest! {
    #![proptest_config(crate::proptest_config(300))]

    #[test]
    fn random_images_match_the_reference(img in binary()) {
        check_exact(&img)?;
    }

    #[test]
    fn adversarial_images_match_the_reference(kind in 0u8..7, w in 1usize..=W, h in 1usize..=24, k in 0usize..5) {
        check_exact(&adversarial(kind, w, h, k))?;
    }

    /// With only 3 labels: no panic, every blob without INCOMPLETE is an exact reference
    /// component, every INCOMPLETE one is part of one, and losses are counted.
    #[test]
    fn capacity_overflow_is_counted_and_contained(img in binary()) {
        let want: Vec<Blob> = components(&img).iter().map(|c| blob_of(c, img.w, img.h, 42)).collect();
        let (out, s) = stream::<3>(&img, false);
        let mut pixels_out = 0;
        for (b, _) in &out {
            pixels_out += b.moments.m00;
            if b.flags.contains(BlobFlags::INCOMPLETE) {
                // Part of one component: inside its box, no more pixels than it has.
                let inside = want.iter().any(|c| {
                    c.bbox.x_min <= b.bbox.x_min && c.bbox.x_max >= b.bbox.x_max
                        && c.bbox.y_min <= b.bbox.y_min && c.bbox.y_max >= b.bbox.y_max
                        && c.moments.m00 >= b.moments.m00
                });
                prop_assert!(inside, "incomplete blob {:?} is part of no component", b.bbox);
                prop_assert!(s.runs_dropped > 0);
            } else {
                prop_assert!(want.contains(b), "complete blob {:?} is not a component", b.bbox);
            }
        }
        let total: u64 = want.iter().map(|b| b.moments.m00).sum();
        prop_assert!(pixels_out <= total);
        if s.runs_dropped == 0 {
            prop_assert_eq!(pixels_out, total);
            prop_assert_eq!(out.len(), want.len());
        } else {
            prop_assert!(pixels_out < total);
        }
    }
}

#[test]
fn vertical_stripes_fill_the_run_buffer_without_loss() {
    let img = adversarial(6, W, 5, 0);
    let (out, s) = stream::<64>(&img, false);
    assert_eq!((out.len(), s.runs_dropped), (W / 2, 0));
}
