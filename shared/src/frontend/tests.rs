use super::*;
use crate::blob::RawMoments;

const BG: u16 = 900;
const FG: u16 = 100;

fn cfg(width: u16, height: u16) -> FrontEndConfig {
    FrontEndConfig {
        width,
        height,
        first_threshold: Some(500),
        min_area: 1,
        ..FrontEndConfig::seed_camera()
    }
}

/// Runs one frame of an ASCII picture ('#' = particle) and returns the blobs with the row after
/// which each was emitted (rows.len() for end_frame), and the summary.
fn run<const B: usize>(
    fe: &mut FrontEnd<64, B>,
    pic: &[&str],
) -> ([(Blob, usize); 16], usize, FrameSummary) {
    let mut out = [(Blob::default(), 0); 16];
    let mut n = 0;
    fe.begin_frame(7);
    for (y, line) in pic.iter().enumerate() {
        let mut row = [BG; 64];
        for (x, c) in line.bytes().enumerate() {
            if c == b'#' {
                row[x] = FG;
            }
        }
        let w = usize::from(fe.config().width);
        fe.push_row(&row[..w], &mut |b| {
            out[n] = (b, y);
            n += 1;
        })
        .unwrap();
    }
    let s = fe.end_frame(&mut |b| {
        out[n] = (b, pic.len());
        n += 1;
    });
    (out, n, s)
}

#[test]
fn u_shape_merges_late_and_is_emitted_one_row_after_its_end() {
    let mut fe = FrontEnd::<64, 8>::new(cfg(8, 6)).unwrap();
    let (out, n, s) = run(
        &mut fe,
        &[
            "#..#....", "#..#....", "####....", "........", "......##", "......##",
        ],
    );
    assert_eq!((n, s.blobs, s.flags), (2, 2, 0));
    let (u, after) = out[0];
    assert_eq!(after, 3, "emitted on the first row that does not touch it");
    assert_eq!(u.frame, 7);
    assert_eq!(u.moments.m00, 8);
    // x: 0,3,0,3,0,1,2,3 ; y: 0,0,1,1,2,2,2,2
    assert_eq!(
        u.moments,
        RawMoments {
            m00: 8,
            m10: 12,
            m01: 10,
            m20: 32,
            m11: 15,
            m02: 18
        }
    );
    assert_eq!(
        (u.bbox.x_min, u.bbox.y_min, u.bbox.x_max, u.bbox.y_max),
        (0, 0, 3, 2)
    );
    assert!(u.flags.contains(BlobFlags::TOUCHES_LEFT) && u.flags.contains(BlobFlags::TOUCHES_TOP));
    let (sq, after) = out[1];
    assert_eq!((sq.moments.m00, after), (4, 6));
    assert!(
        sq.flags.contains(BlobFlags::TOUCHES_RIGHT) && sq.flags.contains(BlobFlags::TOUCHES_BOTTOM)
    );
}

#[test]
fn diagonal_neighbours_are_connected() {
    let mut fe = FrontEnd::<64, 8>::new(cfg(6, 3)).unwrap();
    let (_, n, _) = run(&mut fe, &["#.....", ".#....", "..#..#"]);
    assert_eq!(n, 2);
}

#[test]
fn label_table_overflow_is_counted_and_marks_incomplete() {
    let mut fe = FrontEnd::<64, 2>::new(cfg(12, 3)).unwrap();
    // Three blobs open at once on row 0; the third finds no label. Row 1 joins it to the second.
    let (out, n, s) = run(&mut fe, &["#.#.#.......", "#..##.......", "............"]);
    assert_eq!((s.blobs_dropped, s.runs_dropped), (1, 1));
    assert_eq!(n, 2);
    assert!(!out[0].0.flags.contains(BlobFlags::INCOMPLETE));
    assert_eq!(out[0].0.moments.m00, 2);
    assert!(out[1].0.flags.contains(BlobFlags::INCOMPLETE));
    assert_eq!(
        out[1].0.moments.m00, 3,
        "the dropped pixel is missing, nothing else"
    );
}

#[test]
fn bad_input_is_refused_or_counted_never_panics() {
    let mut fe = FrontEnd::<64, 8>::new(cfg(4, 2)).unwrap();
    let sink = &mut |_b: Blob| {};
    assert_eq!(fe.push_row(&[BG; 4], sink), Err(RowError::NoFrame));
    assert_eq!(fe.end_frame(sink).flags, FrameSummary::NOT_STARTED);
    fe.begin_frame(1);
    assert_eq!(
        fe.push_row(&[BG; 5], sink),
        Err(RowError::WrongWidth {
            expected: 4,
            got: 5
        })
    );
    fe.push_row(&[FG, 2000, u16::MAX, BG], sink).unwrap();
    fe.begin_frame(2); // previous frame abandoned with one open blob
    fe.push_row(&[FG; 4], sink).unwrap();
    fe.push_row(&[FG; 4], sink).unwrap();
    assert_eq!(fe.push_row(&[FG; 4], sink), Err(RowError::TooManyRows));
    let s = fe.end_frame(sink);
    assert_eq!(s.abandoned_blobs, 1);
    let want = FrameSummary::ABANDONED_PREVIOUS | FrameSummary::EXTRA_ROWS;
    // All pixels alike: no new threshold either.
    assert_eq!(s.flags, want | FrameSummary::NO_NEW_THRESHOLD);
    assert_eq!((s.rows, s.rejected_rows, s.blobs), (2, 1, 1));
    fe.begin_frame(3);
    fe.push_row(&[FG, 2000, u16::MAX, BG], sink).unwrap();
    let s = fe.end_frame(sink);
    assert_eq!(s.bad_pixels, 2);
    assert_eq!(s.flags & FrameSummary::BAD_PIXELS, FrameSummary::BAD_PIXELS);
    assert_eq!(s.flags & FrameSummary::TRUNCATED, FrameSummary::TRUNCATED);
    assert!(FrontEnd::<64, 8>::new(cfg(65, 2)).is_err());
    assert!(FrontEnd::<64, 0>::new(cfg(8, 2)).is_err());
    assert!(
        FrontEnd::<64, 8>::new(FrontEndConfig {
            bit_depth: 17,
            ..cfg(8, 2)
        })
        .is_err()
    );
}

#[test]
fn bootstrap_then_threshold_of_previous_frame_with_auto_polarity() {
    let c = FrontEndConfig {
        first_threshold: None,
        ..cfg(8, 4)
    };
    let mut fe = FrontEnd::<64, 8>::new(c).unwrap();
    let pic = ["........", ".##.....", ".##.....", "........"];
    let (_, n, s) = run(&mut fe, &pic);
    assert_eq!((n, s.flags), (0, FrameSummary::BOOTSTRAP));
    assert_eq!(s.next_threshold, Some((500, Polarity::DarkOnBright)));
    let (out, n, s) = run(&mut fe, &pic);
    assert_eq!((n, s.threshold, s.flags), (1, 500, 0));
    assert_eq!(out[0].0.moments.m00, 4);
    // Inverted picture: the minority is now bright, found from the histogram of frame 2.
    let mut fe = FrontEnd::<64, 8>::new(c).unwrap();
    let inv = ["########", "#..#####", "#..#####", "########"];
    let (_, n, s) = run(&mut fe, &inv);
    assert_eq!(
        (n, s.next_threshold),
        (0, Some((500, Polarity::BrightOnDark)))
    );
    let (_, n, s) = run(&mut fe, &inv);
    assert_eq!((n, s.polarity), (1, Polarity::BrightOnDark));
}

#[test]
fn state_fits_the_seed_sensor_budget() {
    assert!(core::mem::size_of::<FrontEnd<384, 64>>() <= 16 * 1024);
}

/// A 16 x 16 frame of back-light noise (900 +- 24) with, optionally, a dark 3 x 3 particle.
fn noisy_frame<const B: usize>(
    fe: &mut FrontEnd<64, B>,
    frame: u32,
    particle: Option<(usize, usize)>,
) -> ([Blob; 16], usize, FrameSummary) {
    let mut out = [Blob::default(); 16];
    let mut n = 0;
    let mut sink = |b: Blob| {
        if let Some(o) = out.get_mut(n) {
            *o = b;
        }
        n += 1;
    };
    fe.begin_frame(frame);
    for y in 0..16 {
        let mut row = [0u16; 16];
        for (x, px) in row.iter_mut().enumerate() {
            let noise = ((x * 7 + y * 13 + frame as usize * 5) % 49) as u16;
            *px = BG - 24 + noise;
            if particle.is_some_and(|(px0, py0)| {
                (px0..px0 + 3).contains(&x) && (py0..py0 + 3).contains(&y)
            }) {
                *px = FG;
            }
        }
        fe.push_row(&row, &mut sink).unwrap();
    }
    let s = fe.end_frame(&mut sink);
    (out, n, s)
}

#[test]
fn a_blank_noisy_frame_holds_the_threshold_and_the_next_frame_is_unchanged() {
    let c = FrontEndConfig {
        min_area: 1,
        ..cfg(16, 16)
    };
    let mut direct = FrontEnd::<64, 32>::new(c).unwrap();
    let mut gapped = FrontEnd::<64, 32>::new(c).unwrap();
    let first = noisy_frame(&mut direct, 0, Some((4, 4)));
    assert_eq!(noisy_frame(&mut gapped, 0, Some((4, 4))).1, first.1);
    // Back-light alone: its iterative threshold cuts the noise, so it is not taken over.
    let (_, n, blank) = noisy_frame(&mut gapped, 1, None);
    assert_eq!(n, 0);
    assert!(blank.flags & FrameSummary::THRESHOLD_HELD != 0, "{blank:?}");
    assert_eq!(blank.next_threshold, first.2.next_threshold);
    let want = noisy_frame(&mut direct, 2, Some((9, 6)));
    let got = noisy_frame(&mut gapped, 2, Some((9, 6)));
    assert_eq!((want.1, got.1), (1, 1));
    assert_eq!(got.0, want.0);
    assert_eq!(got.2.threshold, want.2.threshold);
    // Without the hold rule the blank frame's threshold would sit inside the noise.
    let mut no_gate = FrontEnd::<64, 32>::new(FrontEndConfig {
        min_contrast: 0,
        min_minority: 0,
        ..c
    })
    .unwrap();
    noisy_frame(&mut no_gate, 0, Some((4, 4)));
    noisy_frame(&mut no_gate, 1, None);
    let (_, n, s) = noisy_frame(&mut no_gate, 2, Some((9, 6)));
    assert!(
        s.threshold > BG - 24 && n > 1,
        "{n} blobs at {}",
        s.threshold
    );
}
