//! Per-track state of the impact analysis: the ring of recent frames and the open impact.

use super::RING;
use super::derive::CvSums;
use super::window::{Entry, WindowSums};
use crate::record::ImpactRecord;

/// What is known at detection: the window before impact and the first part of the record.
#[derive(Clone, Copy, Debug)]
pub(super) struct Active {
    pub rec: ImpactRecord,
    pub post: WindowSums,
}

#[derive(Clone, Copy, Debug, Default)]
pub(super) enum Phase {
    #[default]
    Idle,
    Active(Active),
    Pending(ImpactRecord),
}

#[derive(Clone, Copy, Debug)]
pub(super) struct Slot {
    pub id: u32,
    pub ring: [Entry; RING],
    /// Index of the newest entry; `len` entries are valid.
    pub head: u8,
    pub len: u8,
    pub last_frame: u32,
    pub top_y: i32,
    pub low_y: i32,
    pub low_frame: u32,
    pub cv: CvSums,
    pub phase: Phase,
}

impl Slot {
    pub const fn new(id: u32) -> Self {
        Self {
            id,
            ring: [Entry::missing(); RING],
            head: 0,
            len: 0,
            last_frame: 0,
            top_y: 0,
            low_y: 0,
            low_frame: 0,
            cv: CvSums::new(),
            phase: Phase::Idle,
        }
    }

    pub fn push(&mut self, frame: u32, e: Entry) {
        if self.len > 0 {
            // Frames the tracker skipped are missing entries.
            let gap = frame.saturating_sub(self.last_frame).saturating_sub(1);
            for _ in 0..gap.min(RING as u32) {
                self.put(Entry::missing());
            }
        }
        self.put(e);
        self.last_frame = frame;
    }

    fn put(&mut self, e: Entry) {
        self.head = ((usize::from(self.head) + 1) % RING) as u8;
        if let Some(s) = self.ring.get_mut(usize::from(self.head)) {
            *s = e;
        }
        self.len = (usize::from(self.len) + 1).min(RING) as u8;
    }

    /// The entry of `frame`, if still in the ring.
    pub fn at(&self, frame: u32) -> Option<Entry> {
        let back = self.last_frame.checked_sub(frame)?;
        if back >= u32::from(self.len) {
            return None;
        }
        let i = (usize::from(self.head) + RING - back as usize) % RING;
        self.ring.get(i).copied()
    }
}
