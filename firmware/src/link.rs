//! The record link: a bounded queue of encoded records drained byte by byte into a non-blocking
//! serial writer, which drops whole records by priority when the link cannot keep up.
//!
//! Writer trait: `embedded_hal_nb::serial::Write<u8>`. It is the one HAL trait that is byte-wise and
//! non-blocking by contract (`WouldBlock` when the UART's transmit register or FIFO is full), which is
//! exactly what a main loop that must return to the camera within one line time needs.
//! `embedded_io::Write` blocks until at least one byte is written, so it would stall the line loop
//! on a slow link.
//!
//! Records are kept whole in fixed slots: a record is either sent completely or not at all (a record
//! already partly on the wire is never evicted), so the host's decoder never sees a cut record that
//! was not cut by the line itself.

use embedded_hal_nb::{nb, serial::Write};

/// Priority of a record on a congested link: lower values are dropped first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Priority {
    /// Per-frame track points: the host can interpolate over a lost one.
    TrackPoint = 0,
    /// Frame summaries: carry thresholds, counters and the drop counts.
    FrameSummary = 1,
    /// Impact records: the measurement itself; dropped only when nothing else can make room.
    Impact = 2,
}

impl Priority {
    pub const COUNT: usize = 3;
    pub const ALL: [Priority; 3] = [Self::TrackPoint, Self::FrameSummary, Self::Impact];
    pub const fn index(self) -> usize {
        self as usize
    }
}

/// Dropped records per priority class (index = `Priority::index`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct DropCounts(pub [u32; Priority::COUNT]);

impl DropCounts {
    pub fn get(&self, p: Priority) -> u32 {
        self.0[p.index()]
    }
    pub fn total(&self) -> u32 {
        self.0.iter().fold(0u32, |a, &b| a.saturating_add(b))
    }
    fn bump(&mut self, p: Priority) {
        let c = &mut self.0[p.index()];
        *c = c.saturating_add(1);
    }
    fn add(&mut self, other: DropCounts) {
        for (c, o) in self.0.iter_mut().zip(other.0) {
            *c = c.saturating_add(o);
        }
    }
}

/// What became of a record offered to the queue.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Enqueued {
    /// Queued without loss.
    Queued,
    /// Queued after evicting a queued record of lower priority.
    QueuedEvicting(Priority),
    /// Not queued: the queue holds only records of equal or higher priority, or it is too long.
    Dropped,
}

/// Counters of the link since start-up.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct LinkStats {
    pub records_queued: u32,
    pub records_sent: u32,
    pub bytes_sent: u32,
    /// Every record lost on this side of the wire, by class, since start-up.
    pub dropped: DropCounts,
    /// Records longer than a slot (a configuration error; also counted in `dropped`).
    pub oversize: u32,
    /// Errors other than `WouldBlock` returned by the writer.
    pub writer_errors: u32,
}

#[derive(Debug, Clone)]
struct Slot<const M: usize> {
    priority: Priority,
    /// Drop counts the record reports (a frame summary); given back if the record is lost.
    carried: DropCounts,
    bytes: heapless::Vec<u8, M>,
}

/// `N` slots of at most `M` bytes each (`N` <= 255). RAM: about `N * (M + 4)` bytes.
#[derive(Debug)]
pub struct RecordLink<const N: usize, const M: usize> {
    slots: [Slot<M>; N],
    /// Slot indices in sending order; `order[0]` is on the wire when `sent > 0`.
    order: heapless::Vec<u8, N>,
    free: heapless::Vec<u8, N>,
    sent: usize,
    stats: LinkStats,
    since_taken: DropCounts,
}

impl<const N: usize, const M: usize> Default for RecordLink<N, M> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize, const M: usize> RecordLink<N, M> {
    const SLOTS_FIT_IN_U8: () = assert!(N >= 1 && N <= 255, "1..=255 slots");

    pub fn new() -> Self {
        let () = Self::SLOTS_FIT_IN_U8;
        let mut free = heapless::Vec::new();
        // Lowest index first out, so the order of slot use is deterministic.
        for i in (0..N).rev() {
            let _ = free.push(i as u8);
        }
        Self {
            slots: core::array::from_fn(|_| Slot {
                priority: Priority::TrackPoint,
                carried: DropCounts::default(),
                bytes: heapless::Vec::new(),
            }),
            order: heapless::Vec::new(),
            free,
            sent: 0,
            stats: LinkStats::default(),
            since_taken: DropCounts::default(),
        }
    }

    pub fn stats(&self) -> &LinkStats {
        &self.stats
    }

    /// Records waiting (including the one on the wire).
    pub fn queued(&self) -> usize {
        self.order.len()
    }

    /// Drops no summary has taken yet (what the next one will report).
    pub fn pending_drops(&self) -> DropCounts {
        self.since_taken
    }

    /// Drops since the previous call, for the next frame summary; resets the count.
    pub fn take_drops(&mut self) -> DropCounts {
        core::mem::take(&mut self.since_taken)
    }

    /// Like [`Self::take_drops`], but at most `cap` per class (what a summary field holds); the
    /// rest stays for the following summary, so a saturated field loses nothing.
    pub fn take_drops_capped(&mut self, cap: u32) -> DropCounts {
        let mut out = DropCounts::default();
        for (o, c) in out.0.iter_mut().zip(self.since_taken.0.iter_mut()) {
            *o = (*c).min(cap);
            *c -= *o;
        }
        out
    }

    /// Counts a record lost before it reached the queue (e.g. it could not be encoded).
    pub fn count_lost(&mut self, p: Priority) {
        self.count_drop(p);
    }

    fn count_drop(&mut self, p: Priority) {
        self.stats.dropped.bump(p);
        self.since_taken.bump(p);
    }

    /// Counts a record lost before it reached the queue that carried the drop counts `carried`
    /// (taken with [`Self::take_drops`]): they go back to the next summary with the loss itself.
    pub fn count_lost_carrying(&mut self, p: Priority, carried: DropCounts) {
        self.since_taken.add(carried);
        self.count_drop(p);
    }

    /// Offers an encoded record (one complete frame of bytes, delimiter included).
    pub fn enqueue(&mut self, priority: Priority, bytes: &[u8]) -> Enqueued {
        self.enqueue_carrying(priority, bytes, DropCounts::default())
    }

    /// Offers an encoded record that reports the drop counts `carried` (a frame summary, with
    /// what [`Self::take_drops`] gave): if the record is dropped or evicted before it is sent,
    /// those counts go back to the next summary, so no drop goes unreported or is reported twice.
    pub fn enqueue_carrying(
        &mut self,
        priority: Priority,
        bytes: &[u8],
        carried: DropCounts,
    ) -> Enqueued {
        if bytes.len() > M {
            self.stats.oversize = self.stats.oversize.saturating_add(1);
            self.count_lost_carrying(priority, carried);
            return Enqueued::Dropped;
        }
        let mut outcome = Enqueued::Queued;
        if self.free.is_empty() {
            match self.victim(priority) {
                Some(pos) => {
                    let idx = self.order.remove(pos);
                    let slot = &self.slots[usize::from(idx)];
                    let (evicted, back) = (slot.priority, slot.carried);
                    self.count_lost_carrying(evicted, back);
                    let _ = self.free.push(idx);
                    outcome = Enqueued::QueuedEvicting(evicted);
                }
                None => {
                    self.count_lost_carrying(priority, carried);
                    return Enqueued::Dropped;
                }
            }
        }
        let Some(idx) = self.free.pop() else {
            self.count_lost_carrying(priority, carried);
            return Enqueued::Dropped;
        };
        let slot = &mut self.slots[usize::from(idx)];
        slot.priority = priority;
        slot.carried = carried;
        slot.bytes.clear();
        // Cannot fail: checked against M above.
        let _ = slot.bytes.extend_from_slice(bytes);
        let _ = self.order.push(idx);
        self.stats.records_queued = self.stats.records_queued.saturating_add(1);
        outcome
    }

    /// Position in `order` of the record to evict for one of priority `incoming`: the newest record
    /// of the lowest class below `incoming`, never the one already on the wire.
    fn victim(&self, incoming: Priority) -> Option<usize> {
        let first = usize::from(self.sent > 0);
        let mut best: Option<(usize, Priority)> = None;
        for (pos, &idx) in self.order.iter().enumerate().skip(first) {
            let p = self.slots[usize::from(idx)].priority;
            if p < incoming && best.is_none_or(|(_, bp)| p <= bp) {
                best = Some((pos, p));
            }
        }
        best.map(|(pos, _)| pos)
    }

    /// Writes queued bytes until the writer would block or the queue is empty; returns the bytes
    /// written. A writer error is counted and returned; the byte is retried on the next call.
    pub fn pump<W: Write<u8>>(&mut self, writer: &mut W) -> Result<usize, W::Error> {
        let mut written = 0;
        while let Some(&idx) = self.order.first() {
            let slot = &self.slots[usize::from(idx)];
            let rest = slot.bytes.get(self.sent..).unwrap_or(&[]);
            if rest.is_empty() {
                // Fully sent (or empty): retire it.
                self.order.remove(0);
                let _ = self.free.push(idx);
                self.sent = 0;
                self.stats.records_sent = self.stats.records_sent.saturating_add(1);
                continue;
            }
            // The record's bytes in one loop (the counters once per record, not per byte).
            let mut n = 0;
            let mut outcome = Ok(());
            for &byte in rest {
                match writer.write(byte) {
                    Ok(()) => n += 1,
                    Err(e) => {
                        outcome = Err(e);
                        break;
                    }
                }
            }
            self.sent += n;
            written += n;
            self.stats.bytes_sent = self
                .stats
                .bytes_sent
                .saturating_add(u32::try_from(n).unwrap_or(u32::MAX));
            match outcome {
                Ok(()) => {}
                Err(nb::Error::WouldBlock) => break,
                Err(nb::Error::Other(e)) => {
                    self.stats.writer_errors = self.stats.writer_errors.saturating_add(1);
                    return Err(e);
                }
            }
        }
        Ok(written)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::convert::Infallible;
    use embedded_hal_nb::serial::ErrorType;

    /// Accepts at most `budget` bytes, then blocks until refilled: a slow link.
    struct Throttled {
        budget: usize,
        out: heapless::Vec<u8, 4096>,
    }
    impl ErrorType for Throttled {
        type Error = Infallible;
    }
    impl Write<u8> for Throttled {
        fn write(&mut self, b: u8) -> nb::Result<(), Infallible> {
            if self.budget == 0 {
                return Err(nb::Error::WouldBlock);
            }
            self.budget -= 1;
            self.out.push(b).map_err(|_| nb::Error::WouldBlock)
        }
        fn flush(&mut self) -> nb::Result<(), Infallible> {
            Ok(())
        }
    }

    #[test]
    fn sends_records_in_order_and_whole() {
        let mut link = RecordLink::<4, 8>::new();
        let mut w = Throttled {
            budget: 3,
            out: heapless::Vec::new(),
        };
        assert_eq!(link.enqueue(Priority::Impact, &[1, 2, 0]), Enqueued::Queued);
        assert_eq!(
            link.enqueue(Priority::TrackPoint, &[3, 0]),
            Enqueued::Queued
        );
        assert_eq!(link.pump(&mut w), Ok(3));
        w.budget = 10;
        assert_eq!(link.pump(&mut w), Ok(2));
        assert_eq!(&w.out[..], &[1, 2, 0, 3, 0]);
        assert_eq!(link.queued(), 0);
        assert_eq!(link.stats().records_sent, 2);
    }

    #[test]
    fn a_lost_summary_gives_its_counts_back_once_and_caps_keep_the_rest() {
        let mut link = RecordLink::<2, 4>::new();
        let mut w = Throttled {
            budget: 0,
            out: heapless::Vec::new(),
        };
        // Two track points lost, then a summary reporting them.
        link.enqueue(Priority::Impact, &[1]);
        link.enqueue(Priority::Impact, &[2]);
        link.enqueue(Priority::TrackPoint, &[3]);
        link.enqueue(Priority::TrackPoint, &[4]);
        let carried = link.take_drops();
        assert_eq!(carried.0, [2, 0, 0]);
        // The summary cannot even be queued: its counts come back with its own loss.
        assert_eq!(
            link.enqueue_carrying(Priority::FrameSummary, &[5], carried),
            Enqueued::Dropped
        );
        let carried = link.take_drops();
        assert_eq!(carried.0, [2, 1, 0]);
        // Queued this time, then evicted by an impact (the one on the wire stays).
        link.pump(&mut w).unwrap();
        w.budget = 1;
        link.pump(&mut w).unwrap();
        assert_eq!(
            link.enqueue_carrying(Priority::FrameSummary, &[6], carried),
            Enqueued::Queued
        );
        assert_eq!(
            link.enqueue(Priority::Impact, &[7]),
            Enqueued::QueuedEvicting(Priority::FrameSummary)
        );
        let carried = link.take_drops();
        assert_eq!(carried.0, [2, 2, 0]);
        // Every loss is counted once in the totals; the carried counts are not new losses.
        assert_eq!(link.stats().dropped.0, [2, 2, 0]);
        // A summary that is sent keeps its counts: nothing comes back.
        w.budget = 100;
        link.pump(&mut w).unwrap();
        link.enqueue_carrying(Priority::FrameSummary, &[8], carried);
        link.pump(&mut w).unwrap();
        assert_eq!(&w.out[..], &[1, 2, 7, 8]);
        assert_eq!(link.take_drops().total(), 0);
        // Capped taking leaves the excess for the next summary.
        for _ in 0..5 {
            link.count_lost(Priority::TrackPoint);
        }
        assert_eq!(link.take_drops_capped(3).0, [3, 0, 0]);
        assert_eq!(link.take_drops_capped(3).0, [2, 0, 0]);
        assert_eq!(link.take_drops_capped(3).total(), 0);
    }

    #[test]
    fn full_queue_evicts_lowest_priority_newest_first_and_counts() {
        let mut link = RecordLink::<3, 4>::new();
        assert_eq!(link.enqueue(Priority::TrackPoint, &[1]), Enqueued::Queued);
        assert_eq!(link.enqueue(Priority::FrameSummary, &[2]), Enqueued::Queued);
        assert_eq!(link.enqueue(Priority::TrackPoint, &[3]), Enqueued::Queued);
        // An impact evicts the newest track point.
        assert_eq!(
            link.enqueue(Priority::Impact, &[4]),
            Enqueued::QueuedEvicting(Priority::TrackPoint)
        );
        // A track point finds nothing lower: it is the one dropped.
        assert_eq!(link.enqueue(Priority::TrackPoint, &[5]), Enqueued::Dropped);
        // A summary evicts the remaining track point.
        assert_eq!(
            link.enqueue(Priority::FrameSummary, &[6]),
            Enqueued::QueuedEvicting(Priority::TrackPoint)
        );
        // With no track point left, impacts evict summaries, newest first.
        assert_eq!(
            link.enqueue(Priority::Impact, &[7]),
            Enqueued::QueuedEvicting(Priority::FrameSummary)
        );
        assert_eq!(
            link.enqueue(Priority::Impact, &[8]),
            Enqueued::QueuedEvicting(Priority::FrameSummary)
        );
        assert_eq!(link.enqueue(Priority::Impact, &[9]), Enqueued::Dropped);
        let d = link.take_drops();
        assert_eq!(d.0, [3, 2, 1]);
        assert_eq!(link.take_drops().total(), 0);
        assert_eq!(link.stats().dropped.0, [3, 2, 1]);
        let mut w = Throttled {
            budget: 100,
            out: heapless::Vec::new(),
        };
        link.pump(&mut w).unwrap();
        assert_eq!(&w.out[..], &[4, 7, 8]);
    }

    #[test]
    fn record_on_the_wire_is_never_evicted() {
        let mut link = RecordLink::<2, 4>::new();
        link.enqueue(Priority::TrackPoint, &[1, 1, 1]);
        link.enqueue(Priority::Impact, &[2]);
        let mut w = Throttled {
            budget: 1,
            out: heapless::Vec::new(),
        };
        link.pump(&mut w).unwrap();
        // Only the partly sent track point is lower; it must stay, so the impact is dropped.
        assert_eq!(link.enqueue(Priority::Impact, &[3]), Enqueued::Dropped);
        w.budget = 100;
        link.pump(&mut w).unwrap();
        assert_eq!(&w.out[..], &[1, 1, 1, 2]);
    }

    #[test]
    fn oversize_record_is_counted() {
        let mut link = RecordLink::<2, 2>::new();
        assert_eq!(
            link.enqueue(Priority::Impact, &[1, 2, 3]),
            Enqueued::Dropped
        );
        assert_eq!(link.stats().oversize, 1);
        assert_eq!(link.take_drops().get(Priority::Impact), 1);
    }
}
