extern crate std;
use std::vec::Vec;

use proptest::prelude::*;

use super::*;
use crate::record::ImpactRecord;

fn frame(k: u32, blobs: u16, births: u16, amb: u16, merges: u16) -> Record {
    Record::Frame(FrameRecord {
        frame: k,
        blobs,
        births,
        ambiguous: amb,
        merges,
        ..FrameRecord::default()
    })
}

fn impact(reject: u16) -> Record {
    Record::Impact(ImpactRecord {
        reject: Reject(reject),
        ..ImpactRecord::default()
    })
}

#[test]
fn impacts_go_to_the_frame_record_that_follows_them() {
    let mut s = Signals::<4>::new(2, 5000);
    s.on_record(&impact(0));
    s.on_record(&impact(Reject::AMBIGUOUS | Reject::AREA_CV));
    s.on_record(&frame(0, 10, 3, 1, 0));
    assert_eq!(s.last_frame_counts().impacts, 2);
    assert_eq!(s.last_frame_counts().qualified, 1);
    assert_eq!(s.last_frame_counts().rejected[7], 1);
    assert_eq!(s.last_frame_counts().rejected[0], 1);
    assert_eq!(s.blocks(), 0);
    s.on_record(&frame(1, 20, 1, 0, 1));
    assert_eq!(s.blocks(), 1);
    let b = s.last_block();
    assert_eq!((b.frames, b.in_view, b.births, b.impacts), (2, 30, 4, 2));
    assert_eq!(b.in_view_mean_q8(), 15 * 256);
    assert_eq!(b.ambiguity_q16(), 65536 / 2);
    assert_eq!(s.last_frame_counts().impacts, 0);
    // 1 qualified in 2 frames at 5000 fps = 2500/s.
    assert_eq!(s.qualified_rate_q8(), 2500 * 256);
}

#[test]
fn gaps_in_frame_numbers_are_counted() {
    let mut s = Signals::<4>::seed_camera();
    s.on_record(&frame(10, 0, 0, 0, 0));
    s.on_record(&frame(11, 0, 0, 0, 0));
    s.on_record(&frame(15, 0, 0, 0, 0));
    assert_eq!(s.frames_missing(), 3);
}

proptest! {
    /// The incremental window equals a plain sum over the last K complete blocks.
    #[test]
    fn window_equals_reference_sum(
        frames in proptest::collection::vec((0u16..60, 0u16..5, 0u16..3, 0u16..3, 0u16..1024), 0..400),
        block in 1u32..9,
    ) {
        let mut s = Signals::<5>::new(block, 5000);
        let mut all = Vec::new();
        for (k, &(blobs, births, amb, merges, rej)) in frames.iter().enumerate() {
            s.on_record(&impact(rej));
            s.on_record(&frame(k as u32, blobs, births, amb, merges));
            all.push((blobs, births, amb, merges, rej));
        }
        let complete = all.len() / block as usize;
        let first = complete.saturating_sub(5) * block as usize;
        let span = &all[first..complete * block as usize];
        let w = s.window();
        prop_assert_eq!(w.frames as usize, span.len());
        prop_assert_eq!(w.in_view, span.iter().map(|f| u32::from(f.0)).sum::<u32>());
        prop_assert_eq!(w.births, span.iter().map(|f| u32::from(f.1)).sum::<u32>());
        prop_assert_eq!(w.ambiguous, span.iter().map(|f| u32::from(f.2)).sum::<u32>());
        prop_assert_eq!(w.merges, span.iter().map(|f| u32::from(f.3)).sum::<u32>());
        prop_assert_eq!(w.qualified as usize, span.iter().filter(|f| f.4 == 0).count());
        for bit in 0..REASONS {
            let n = span.iter().filter(|f| f.4 & (1 << bit) != 0).count();
            prop_assert_eq!(w.rejected[bit] as usize, n);
        }
    }
}
