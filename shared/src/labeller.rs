//! Single-pass connected components over runs: 8-connectivity between the runs of consecutive
//! rows, union-find over a bounded label table, integer raw moments accumulated per run in closed
//! form and added on union. A blob is emitted at the end of the first row that no longer touches it.
//!
//! Invariant between rows: every run of the previous row carries the label of a *root* (labels
//! merged away during a row are resolved and freed at its end), so freed labels are never
//! referenced and the table only holds blobs that are still open.

use crate::blob::{BBox, Blob, BlobFlags, RawMoments};

/// A horizontal run of foreground pixels `x0..=x1` and its label.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Run {
    pub x0: u16,
    pub x1: u16,
    pub label: u16,
}

/// Label of a run whose pixels could not be accumulated (label table full).
pub(crate) const NO_LABEL: u16 = u16::MAX;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
enum State {
    #[default]
    Free,
    Root,
    /// Merged into `parent` during the current row; freed at its end.
    Merged,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct Slot {
    moments: RawMoments,
    bbox: BBox,
    parent: u16,
    /// Last row a run of this blob was seen on.
    last_row: u16,
    flags: u8,
    state: State,
}

/// Counts of one frame's labelling.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct LabelStats {
    pub blobs: u32,
    pub small_blobs: u32,
    pub runs_dropped: u32,
    pub blobs_dropped: u32,
}

/// What the labeller needs to know of the frame when it emits.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Frame {
    pub number: u32,
    pub width: u16,
    pub height: u16,
    pub min_area: u32,
}

/// The label table: B slots, a free stack and the labels merged during the current row.
#[derive(Clone, Debug)]
pub(crate) struct Labeller<const B: usize> {
    slots: [Slot; B],
    free: [u16; B],
    n_free: usize,
    merged: [u16; B],
    n_merged: usize,
    /// The smallest `n_free` since the last reset: labels `0..B - low` (free stack positions
    /// `low..B`) are the only ones touched, so a reset restores just those.
    low: usize,
    pub stats: LabelStats,
}

impl<const B: usize> Labeller<B> {
    /// `B` must be below `NO_LABEL` (the front end checks).
    pub fn new() -> Self {
        let mut l = Labeller {
            slots: [Slot::default(); B],
            free: [0; B],
            n_free: 0,
            merged: [0; B],
            n_merged: 0,
            low: 0,
            stats: LabelStats::default(),
        };
        l.reset();
        l
    }

    /// Forgets every open blob; returns how many were open.
    pub fn reset(&mut self) -> u32 {
        // Labels come off the fresh stack in order 0, 1, 2, ... and released ones are pushed
        // back above `low`, so only labels below `B - low` and stack positions from `low` on
        // differ from a fresh table (a frame uses a handful of the B slots).
        let used = B - self.low.min(B);
        let slots = self.slots.get_mut(..used).unwrap_or(&mut []);
        let open = slots.iter().filter(|s| s.state == State::Root).count() as u32;
        slots.fill(Slot::default());
        // Stack top is the end: labels come out as 0, 1, 2, ...
        for (i, f) in self.free.iter_mut().enumerate().skip(B - used) {
            *f = (B - 1 - i) as u16;
        }
        self.n_free = B;
        self.low = B;
        self.n_merged = 0;
        self.stats = LabelStats::default();
        open
    }

    fn slot(&mut self, label: u16) -> Option<&mut Slot> {
        self.slots.get_mut(usize::from(label))
    }

    /// Root of `label` (NO_LABEL stays NO_LABEL); chains only exist within a row and are short.
    fn find(&self, mut label: u16) -> u16 {
        for _ in 0..B {
            match self.slots.get(usize::from(label)) {
                Some(s) if s.state == State::Merged => label = s.parent,
                _ => return label,
            }
        }
        label
    }

    fn alloc(&mut self) -> Option<u16> {
        self.n_free = self.n_free.checked_sub(1)?;
        self.low = self.low.min(self.n_free);
        let label = *self.free.get(self.n_free)?;
        *self.slot(label)? = Slot {
            state: State::Root,
            ..Slot::default()
        };
        Some(label)
    }

    fn release(&mut self, label: u16) {
        if let Some(s) = self.slot(label) {
            s.state = State::Free;
        }
        if let Some(f) = self.free.get_mut(self.n_free) {
            *f = label;
            self.n_free += 1;
        }
    }

    /// Merges the blob of `b` into the blob of `a`; returns the surviving root.
    fn union(&mut self, a: u16, b: u16, y: u16) -> u16 {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra == rb || ra == NO_LABEL || rb == NO_LABEL {
            return if ra == NO_LABEL { rb } else { ra };
        }
        let (Some(&sb), Some(m)) = (
            self.slots.get(usize::from(rb)),
            self.merged.get_mut(self.n_merged),
        ) else {
            return ra;
        };
        *m = rb;
        self.n_merged += 1;
        if let Some(sa) = self.slot(ra) {
            sa.moments = add_moments(sa.moments, sb.moments);
            sa.bbox = union_bbox(sa.bbox, sb.bbox);
            sa.flags |= sb.flags;
            sa.last_row = y;
        }
        if let Some(s) = self.slot(rb) {
            s.state = State::Merged;
            s.parent = ra;
        }
        ra
    }

    /// Labels the runs `cur` of row `y` against the runs `prev` of row `y - 1` (empty for y = 0),
    /// emits the blobs of `prev` that `cur` does not continue, and leaves root labels on `cur`.
    pub fn row(
        &mut self,
        prev: &[Run],
        cur: &mut [Run],
        y: u16,
        frame: &Frame,
        sink: &mut impl FnMut(Blob),
    ) {
        let mut p0 = 0;
        for run in cur.iter_mut() {
            let mut label = NO_LABEL;
            let mut tainted = false;
            while prev
                .get(p0)
                .is_some_and(|p| u32::from(p.x1) + 1 < u32::from(run.x0))
            {
                p0 += 1;
            }
            // 8-connectivity: prev [a, b] touches cur [c, d] iff a <= d + 1 and c <= b + 1.
            for p in prev.iter().skip(p0) {
                if u32::from(p.x0) > u32::from(run.x1) + 1 {
                    break;
                }
                if p.label == NO_LABEL {
                    tainted = true;
                } else if label == NO_LABEL {
                    label = self.find(p.label);
                } else {
                    label = self.union(label, p.label, y);
                }
            }
            if label == NO_LABEL {
                match self.alloc() {
                    Some(l) => label = l,
                    None => {
                        self.stats.runs_dropped += 1;
                        self.stats.blobs_dropped += u32::from(!tainted);
                        run.label = NO_LABEL;
                        continue;
                    }
                }
            }
            run.label = label;
            if let Some(s) = self.slot(label) {
                accumulate(s, run.x0, run.x1, y);
                if tainted {
                    s.flags |= BlobFlags::INCOMPLETE;
                }
            }
        }
        for run in cur.iter_mut() {
            run.label = self.find(run.label);
        }
        for p in prev {
            self.close_if_ended(self.find(p.label), y, frame, sink);
        }
        for i in 0..self.n_merged {
            if let Some(&l) = self.merged.get(i) {
                self.release(l);
            }
        }
        self.n_merged = 0;
    }

    /// Emits every blob still open (end of frame); `extra_flags` e.g. INCOMPLETE when truncated.
    pub fn finish(
        &mut self,
        last: &[Run],
        frame: &Frame,
        extra_flags: u8,
        sink: &mut impl FnMut(Blob),
    ) {
        for p in last {
            let r = self.find(p.label);
            if let Some(s) = self.slot(r) {
                s.flags |= extra_flags;
            }
            self.close_if_ended(r, u16::MAX, frame, sink);
        }
    }

    /// Emits root `r` if its last run was before row `y`.
    fn close_if_ended(&mut self, r: u16, y: u16, frame: &Frame, sink: &mut impl FnMut(Blob)) {
        let Some(&s) = self.slots.get(usize::from(r)) else {
            return;
        };
        if s.state != State::Root || s.last_row == y {
            return;
        }
        self.release(r);
        if s.moments.m00 < u64::from(frame.min_area) {
            self.stats.small_blobs += 1;
            return;
        }
        let b = s.bbox;
        let mut flags = s.flags;
        flags |= if b.x_min == 0 {
            BlobFlags::TOUCHES_LEFT
        } else {
            0
        };
        flags |= if u32::from(b.x_max) + 1 >= u32::from(frame.width) {
            BlobFlags::TOUCHES_RIGHT
        } else {
            0
        };
        flags |= if b.y_min == 0 {
            BlobFlags::TOUCHES_TOP
        } else {
            0
        };
        flags |= if u32::from(b.y_max) + 1 >= u32::from(frame.height) {
            BlobFlags::TOUCHES_BOTTOM
        } else {
            0
        };
        self.stats.blobs += 1;
        sink(Blob {
            frame: frame.number,
            moments: s.moments,
            bbox: b,
            flags: BlobFlags(flags),
        });
    }
}

/// Adds run `x0..=x1` on row `y` in closed form: sum x = (x0 + x1) n / 2, sum x^2 = S(x1) - S(x0 - 1)
/// with S(k) = k (k + 1) (2k + 1) / 6. Bounded by the u16 geometry, the u64 sums cannot wrap
/// (M20 < 2^16 * 2^48 / 3 per column of rows); wrapping ops only keep release and debug alike.
fn accumulate(s: &mut Slot, x0: u16, x1: u16, y: u16) {
    let (a, b, yy) = (u64::from(x0), u64::from(x1), u64::from(y));
    let n = b - a + 1;
    let sx = (a + b) * n / 2;
    let s2 = |k: u64| k * (k + 1) * (2 * k + 1) / 6;
    let sxx = s2(b) - if a == 0 { 0 } else { s2(a - 1) };
    let m = &mut s.moments;
    if m.m00 == 0 {
        s.bbox = BBox {
            x_min: x0,
            y_min: y,
            x_max: x1,
            y_max: y,
        };
    } else {
        s.bbox = union_bbox(
            s.bbox,
            BBox {
                x_min: x0,
                y_min: y,
                x_max: x1,
                y_max: y,
            },
        );
    }
    m.m00 = m.m00.wrapping_add(n);
    m.m10 = m.m10.wrapping_add(sx);
    m.m01 = m.m01.wrapping_add(n * yy);
    m.m20 = m.m20.wrapping_add(sxx);
    m.m11 = m.m11.wrapping_add(sx * yy);
    m.m02 = m.m02.wrapping_add(n * yy * yy);
    s.last_row = y;
}

fn add_moments(a: RawMoments, b: RawMoments) -> RawMoments {
    RawMoments {
        m00: a.m00.wrapping_add(b.m00),
        m10: a.m10.wrapping_add(b.m10),
        m01: a.m01.wrapping_add(b.m01),
        m20: a.m20.wrapping_add(b.m20),
        m11: a.m11.wrapping_add(b.m11),
        m02: a.m02.wrapping_add(b.m02),
    }
}

fn union_bbox(a: BBox, b: BBox) -> BBox {
    BBox {
        x_min: a.x_min.min(b.x_min),
        y_min: a.y_min.min(b.y_min),
        x_max: a.x_max.max(b.x_max),
        y_max: a.y_max.max(b.y_max),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn same_table<const B: usize>(a: &Labeller<B>, b: &Labeller<B>) -> bool {
        a.slots == b.slots
            && a.free == b.free
            && a.n_free == b.n_free
            && a.n_merged == b.n_merged
            && a.stats == b.stats
    }

    fn run(x0: u16, x1: u16) -> Run {
        Run { x0, x1, label: 0 }
    }

    #[test]
    fn reset_restores_a_fresh_table() {
        let frame = Frame {
            number: 0,
            width: 32,
            height: 8,
            min_area: 0,
        };
        let mut sink = |_: Blob| {};
        let mut l = Labeller::<8>::new();
        for _ in 0..3 {
            // Three blobs, two of them merged on the next row, the third closed; then two new
            // blobs on released labels, left open.
            let mut r0 = [run(0, 1), run(4, 5), run(10, 11)];
            l.row(&[], &mut r0, 0, &frame, &mut sink);
            let mut r1 = [run(1, 4)];
            l.row(&r0, &mut r1, 1, &frame, &mut sink);
            let mut r2 = [run(20, 22), run(25, 26)];
            l.row(&r1, &mut r2, 2, &frame, &mut sink);
            assert!(!same_table(&l, &Labeller::new()));
            assert_eq!(l.reset(), 2);
            assert!(same_table(&l, &Labeller::new()));
        }
        assert_eq!(l.reset(), 0);
        assert!(same_table(&l, &Labeller::new()));
        // A full table (runs dropped) resets whole as well.
        let mut l = Labeller::<2>::new();
        let mut r0 = [run(0, 1), run(4, 5), run(10, 11)];
        l.row(&[], &mut r0, 0, &frame, &mut sink);
        assert_eq!(l.stats.runs_dropped, 1);
        assert_eq!(l.reset(), 2);
        assert!(same_table(&l, &Labeller::new()));
    }
}
