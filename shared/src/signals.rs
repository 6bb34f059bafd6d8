//! On-line signals for feeder control: per-frame counts taken from the analyser's own records and
//! their sums over a sliding window, in integers with bounded memory.
//!
//! Feed every [`Record`] the analyser emits to [`Signals::on_record`]. Impact records of a frame
//! come before its [`FrameRecord`] (see [`crate::analyser`]), so they are tallied into the pending
//! frame and the frame record closes it. Per frame the signals are ([`FrameCounts`]): particles in
//! view (the front end's blob count), new tracks, merges, ambiguous matches, impacts, qualified
//! impacts and rejected impacts by reason (one counter per [`Reject`] bit; an impact with several
//! reasons counts under each).
//!
//! Windows: frames are summed into blocks of `block_frames` frames (10 ms at 5000 fps by default);
//! the last `K` complete blocks are kept in a ring and their total is maintained incrementally
//! (add the new block, subtract the evicted one), so the sliding window of `K * block_frames`
//! frames costs O(1) per frame and `K` blocks of memory. Rates derive from the window total and
//! the frame rate. The controller reads whole blocks ([`Signals::last_block`]) as they complete.
//! Frame-number gaps (frames without a record) are counted in [`Signals::frames_missing`]; the
//! block then covers the frames that did arrive.

use crate::record::{FrameRecord, Record, Reject};

/// Number of reject reasons ([`Reject::NAMES`]).
pub const REASONS: usize = Reject::NAMES.len();

/// Counts of one frame, or sums over a block or a window of frames.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct FrameCounts {
    /// Frames summed.
    pub frames: u32,
    /// Sum over frames of particles in view (blobs finished in the frame).
    pub in_view: u32,
    pub births: u32,
    pub ambiguous: u32,
    pub merges: u32,
    pub impacts: u32,
    pub qualified: u32,
    /// Rejected impacts by reason, in [`Reject::NAMES`] order.
    pub rejected: [u32; REASONS],
}

impl FrameCounts {
    /// Counts of one frame record (impacts are tallied separately, from the impact records).
    pub fn from_frame(r: &FrameRecord) -> Self {
        Self {
            frames: 1,
            in_view: u32::from(r.blobs),
            births: u32::from(r.births),
            ambiguous: u32::from(r.ambiguous),
            merges: u32::from(r.merges),
            ..Self::default()
        }
    }

    /// Tally one impact by its reject bits.
    pub fn add_impact(&mut self, reject: Reject) {
        self.impacts = self.impacts.saturating_add(1);
        if reject.is_qualified() {
            self.qualified = self.qualified.saturating_add(1);
        }
        for (i, c) in self.rejected.iter_mut().enumerate() {
            if reject.contains(1 << i) {
                *c = c.saturating_add(1);
            }
        }
    }

    /// Field-wise saturating sum (`sign` false) or wrapping difference (`sign` true; only used
    /// to take back what was added before, so it cannot underflow).
    fn combine(&mut self, o: &Self, sub: bool) {
        let f = |a: &mut u32, b: u32| {
            *a = if sub {
                a.saturating_sub(b)
            } else {
                a.saturating_add(b)
            }
        };
        f(&mut self.frames, o.frames);
        f(&mut self.in_view, o.in_view);
        f(&mut self.births, o.births);
        f(&mut self.ambiguous, o.ambiguous);
        f(&mut self.merges, o.merges);
        f(&mut self.impacts, o.impacts);
        f(&mut self.qualified, o.qualified);
        for (a, b) in self.rejected.iter_mut().zip(o.rejected) {
            f(a, b);
        }
    }

    /// Rejected impacts (any reason).
    pub fn rejected_total(&self) -> u32 {
        self.impacts.saturating_sub(self.qualified)
    }

    /// Mean particles in view, q8.
    pub fn in_view_mean_q8(&self) -> u32 {
        ratio_q(u64::from(self.in_view), u64::from(self.frames), 8)
    }

    /// Merges + ambiguous matches per new track, q16 (0 without births).
    pub fn ambiguity_q16(&self) -> u32 {
        let events = u64::from(self.merges) + u64::from(self.ambiguous);
        ratio_q(events, u64::from(self.births), 16)
    }

    /// Rate of a count per second over these frames, q8 (count * fps / frames).
    pub fn rate_q8(&self, count: u32, frame_rate_hz: u32) -> u32 {
        ratio_q(
            u64::from(count) * u64::from(frame_rate_hz),
            u64::from(self.frames),
            8,
        )
    }
}

/// `num / den` in q`shift`, saturated to u32; 0 when `den` is 0.
pub(crate) fn ratio_q(num: u64, den: u64, shift: u32) -> u32 {
    match (num << shift).checked_div(den) {
        Some(v) => u32::try_from(v).unwrap_or(u32::MAX),
        None => 0,
    }
}

/// Sliding-window signals over `K` blocks.
#[derive(Debug)]
pub struct Signals<const K: usize> {
    block_frames: u32,
    frame_rate_hz: u32,
    pending: FrameCounts,
    block: FrameCounts,
    ring: [FrameCounts; K],
    head: usize,
    filled: usize,
    window: FrameCounts,
    last_block: FrameCounts,
    blocks: u32,
    last_frame: Option<u32>,
    frames_missing: u32,
    last: FrameCounts,
}

impl<const K: usize> Signals<K> {
    /// `block_frames` frames per block (at least 1), frame rate for the rates.
    pub fn new(block_frames: u32, frame_rate_hz: u32) -> Self {
        Self {
            block_frames: block_frames.max(1),
            frame_rate_hz,
            pending: FrameCounts::default(),
            block: FrameCounts::default(),
            ring: [FrameCounts::default(); K],
            head: 0,
            filled: 0,
            window: FrameCounts::default(),
            last_block: FrameCounts::default(),
            blocks: 0,
            last_frame: None,
            frames_missing: 0,
            last: FrameCounts::default(),
        }
    }

    /// The paper's camera: 5000 fps, blocks of 50 frames (10 ms).
    pub fn jiang2019() -> Self {
        Self::new(50, 5000)
    }

    pub fn block_frames(&self) -> u32 {
        self.block_frames
    }
    pub fn frame_rate_hz(&self) -> u32 {
        self.frame_rate_hz
    }

    /// Feed one record of the analyser's output.
    pub fn on_record(&mut self, r: &Record) {
        match r {
            Record::Impact(i) => self.pending.add_impact(i.reject),
            Record::Frame(f) => self.on_frame(f),
            Record::TrackPoint(_) => {}
        }
    }

    /// Close a frame: its record plus the impacts tallied since the previous frame record.
    pub fn on_frame(&mut self, f: &FrameRecord) {
        let mut c = FrameCounts::from_frame(f);
        c.impacts = self.pending.impacts;
        c.qualified = self.pending.qualified;
        c.rejected = self.pending.rejected;
        self.pending = FrameCounts::default();
        if let Some(prev) = self.last_frame {
            let gap = f.frame.wrapping_sub(prev).wrapping_sub(1);
            if gap < u32::MAX / 2 {
                self.frames_missing = self.frames_missing.saturating_add(gap);
            }
        }
        self.last_frame = Some(f.frame);
        self.push_counts(&c);
    }

    /// Add one frame's counts directly (for sources that do not produce records).
    pub fn push_counts(&mut self, c: &FrameCounts) {
        self.last = *c;
        self.block.combine(c, false);
        if self.block.frames >= self.block_frames {
            self.close_block();
        }
    }

    fn close_block(&mut self) {
        let b = core::mem::take(&mut self.block);
        if K > 0 {
            if self.filled == K {
                if let Some(old) = self.ring.get(self.head) {
                    let old = *old;
                    self.window.combine(&old, true);
                }
            } else {
                self.filled += 1;
            }
            if let Some(slot) = self.ring.get_mut(self.head) {
                *slot = b;
            }
            self.head = (self.head + 1) % K;
            self.window.combine(&b, false);
        }
        self.last_block = b;
        self.blocks = self.blocks.wrapping_add(1);
    }

    /// Counts of the last frame closed.
    pub fn last_frame_counts(&self) -> &FrameCounts {
        &self.last
    }
    /// The last complete block.
    pub fn last_block(&self) -> &FrameCounts {
        &self.last_block
    }
    /// Blocks completed so far (wrapping); a change means [`Self::last_block`] is new.
    pub fn blocks(&self) -> u32 {
        self.blocks
    }
    /// Sum over the sliding window (the last `K` complete blocks).
    pub fn window(&self) -> &FrameCounts {
        &self.window
    }
    /// Frames skipped in the frame numbering (no record arrived for them).
    pub fn frames_missing(&self) -> u32 {
        self.frames_missing
    }
    /// Qualified impacts per second over the window, q8.
    pub fn qualified_rate_q8(&self) -> u32 {
        self.window
            .rate_q8(self.window.qualified, self.frame_rate_hz)
    }
    /// New tracks per second over the window, q8.
    pub fn birth_rate_q8(&self) -> u32 {
        self.window.rate_q8(self.window.births, self.frame_rate_hz)
    }
}

#[cfg(test)]
mod tests {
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
        let mut s = Signals::<4>::jiang2019();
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
}
