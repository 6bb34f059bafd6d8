//! The seam between the firmware and the analyser: whatever turns rows into records.
//!
//! `rebound_shared::analyser::Analyser` plugs in through an adapter (see `analyser_adapter`); tests
//! use small producers of their own. The firmware adds what only it knows (line faults, link drops)
//! through [`FrameReport`] at the end of each frame, and the producer puts it into its frame summary.

use crate::feeder::FrameObservation;
use crate::line::LineFault;
use crate::link::{DropCounts, Priority};
use rebound_shared::threshold::{HIST_BINS, Polarity};
use rebound_shared::{PixelRun, RunError};

/// A record that can go on the link.
pub trait OutgoingRecord {
    fn priority(&self) -> Priority;
    /// Encodes the complete wire frame (delimiters included) into `out`; `None` if it does not fit.
    fn encode_into(&self, out: &mut [u8]) -> Option<usize>;
    /// Link drops this record reports (a frame summary carrying [`FrameReport::link_drops`]); the
    /// link gives them back to the next summary if this record is lost.
    fn carried_drops(&self) -> DropCounts {
        DropCounts::default()
    }
}

/// What the firmware knows about the frame that ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameReport {
    pub frame: u32,
    /// First fault of the frame's line sequence; `Some` flags the frame.
    pub fault: Option<LineFault>,
    /// Rows of the frame that were analysed (filled-in rows included).
    pub rows: u16,
    /// Records dropped on the link since the previous report (at most `u16::MAX` per class, what
    /// a frame record holds; the rest comes with the next report). A summary that reports them
    /// must return them from [`OutgoingRecord::carried_drops`].
    pub link_drops: DropCounts,
    /// Records dropped on the link since start-up (survives the loss of a summary).
    pub link_drops_total: DropCounts,
}

/// Rows in, records out.
pub trait RecordProducer {
    type Record: OutgoingRecord;
    fn begin_frame(&mut self, frame: u32);
    fn push_row<F: FnMut(&Self::Record)>(&mut self, row: &[u16], sink: &mut F);
    /// Ends the frame, emitting its remaining records and its summary.
    fn end_frame<F: FnMut(&Self::Record)>(
        &mut self,
        report: &FrameReport,
        sink: &mut F,
    ) -> FrameObservation;
    /// Acquisition stopped: end every open track and emit what is still pending.
    fn finish<F: FnMut(&Self::Record)>(&mut self, sink: &mut F);
}

/// A producer that also takes the runs of a hardware front end ([`crate::runs`]) instead of rows.
pub trait RunProducer: RecordProducer {
    /// A block of runs of the open frame; an error refuses the whole block.
    fn push_runs<F: FnMut(&Self::Record)>(
        &mut self,
        runs: &[PixelRun],
        sink: &mut F,
    ) -> Result<(), RunError>;
    /// Ends a frame fed with runs, with the hardware front end's histogram and bad pixels (the
    /// rows it received are in `report.rows`).
    fn end_frame_with_histogram<F: FnMut(&Self::Record)>(
        &mut self,
        report: &FrameReport,
        histogram: &[u32; HIST_BINS],
        bad_pixels: u32,
        sink: &mut F,
    ) -> FrameObservation;
    /// The threshold and polarity the next frame is to be segmented with.
    fn next_threshold(&self) -> Option<(u16, Polarity)>;
}
