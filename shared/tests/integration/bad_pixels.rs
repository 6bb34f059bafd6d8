//! Pixels above the bit depth: counted, and otherwise handled exactly as the top grey level, in
//! the histogram (so in the next threshold) and in the segmentation.

use proptest::prelude::*;
use rebound_shared::{Blob, FrameSummary, FrontEnd, FrontEndConfig, Polarity, PolarityMode};

fn run(rows: &[Vec<u16>], w: u16, polarity: Polarity) -> (Vec<Blob>, FrameSummary) {
    let cfg = FrontEndConfig {
        width: w,
        height: rows.len() as u16,
        polarity: PolarityMode::Fixed(polarity),
        first_threshold: Some(500),
        min_area: 1,
        ..FrontEndConfig::jiang2019()
    };
    let mut fe = FrontEnd::<96, 64>::new(cfg).unwrap();
    let mut blobs = Vec::new();
    fe.begin_frame(0);
    for r in rows {
        fe.push_row(r, &mut |b| blobs.push(b)).unwrap();
    }
    let s = fe.end_frame(&mut |b| blobs.push(b));
    (blobs, s)
}

fn frame() -> impl Strategy<Value = (u16, Vec<Vec<u16>>)> {
    (1u16..=96, 1usize..6).prop_flat_map(|(w, h)| {
        let px = prop_oneof![6 => 0u16..1024, 1 => 1024u16..=u16::MAX];
        (
            Just(w),
            proptest::collection::vec(proptest::collection::vec(px, usize::from(w)), h),
        )
    })
}

proptest! {
    #![proptest_config(crate::proptest_config(200))]

    #[test]
    fn bad_pixels_count_and_act_as_the_top_level((w, rows) in frame(), bright in any::<bool>()) {
        let p = if bright { Polarity::BrightOnDark } else { Polarity::DarkOnBright };
        let clamped: Vec<Vec<u16>> = rows.iter().map(|r| r.iter().map(|&v| v.min(1023)).collect()).collect();
        let bad = rows.iter().flatten().filter(|&&v| v > 1023).count() as u32;
        let (b1, s1) = run(&rows, w, p);
        let (b2, s2) = run(&clamped, w, p);
        prop_assert_eq!(b1, b2);
        prop_assert_eq!(s1.bad_pixels, bad);
        prop_assert_eq!(s1.flags & !FrameSummary::BAD_PIXELS, s2.flags);
        prop_assert_eq!(s1.flags & FrameSummary::BAD_PIXELS != 0, bad > 0);
        prop_assert_eq!(s1.next_threshold, s2.next_threshold);
    }
}
