//! The shared analyser behind the producer seam: the very `Analyser` that `analyse frames` runs.

use rebound_shared::analyser::{Analyser, AnalyserConfig, AnalyserError};
use rebound_shared::record::{FrameRecord, Record};
use rebound_shared::signals::FrameCounts;

use crate::feeder::FrameObservation;
use crate::producer::{FrameReport, RecordProducer, RunProducer};
use crate::records::to_link_dropped;
use rebound_shared::threshold::{HIST_BINS, Polarity};
use rebound_shared::{PixelRun, RunError};

/// `rebound_shared::analyser::Analyser` as a [`RecordProducer`].
///
/// The firmware's link drops go into the frame record's `link_dropped` (the analyser leaves it
/// zero). The kind of line fault has no field, so it stays in the station's counters; a line fault
/// still shows on the wire under the default `FaultPolicy::Truncate` as a truncated frame (`rows`
/// short, the front end's `TRUNCATED` flag).
#[derive(Debug)]
pub struct AnalyserProducer<const W: usize, const B: usize, const T: usize> {
    analyser: Analyser<W, B, T>,
    row_errors: u32,
}

impl<const W: usize, const B: usize, const T: usize> AnalyserProducer<W, B, T> {
    pub fn new(cfg: AnalyserConfig) -> Result<Self, AnalyserError> {
        Ok(Self {
            analyser: Analyser::new(cfg)?,
            row_errors: 0,
        })
    }

    pub fn analyser(&self) -> &Analyser<W, B, T> {
        &self.analyser
    }

    /// Rows the analyser refused (they are also counted in its frame record).
    pub fn row_errors(&self) -> u32 {
        self.row_errors
    }
}

impl<const W: usize, const B: usize, const T: usize> RecordProducer for AnalyserProducer<W, B, T> {
    type Record = Record;

    fn begin_frame(&mut self, frame: u32) {
        self.analyser.begin_frame(frame);
    }

    fn push_row<F: FnMut(&Record)>(&mut self, row: &[u16], sink: &mut F) {
        if self.analyser.push_row(row, sink).is_err() {
            self.row_errors = self.row_errors.saturating_add(1);
        }
    }

    fn end_frame<F: FnMut(&Record)>(
        &mut self,
        report: &FrameReport,
        sink: &mut F,
    ) -> FrameObservation {
        observe(report, sink, |mut s| self.analyser.end_frame(&mut s))
    }

    fn finish<F: FnMut(&Record)>(&mut self, sink: &mut F) {
        self.analyser.finish(sink);
    }
}

impl<const W: usize, const B: usize, const T: usize> RunProducer for AnalyserProducer<W, B, T> {
    fn push_runs<F: FnMut(&Record)>(
        &mut self,
        runs: &[PixelRun],
        sink: &mut F,
    ) -> Result<(), RunError> {
        self.analyser.push_runs(runs, sink)
    }

    fn end_frame_with_histogram<F: FnMut(&Record)>(
        &mut self,
        report: &FrameReport,
        histogram: &[u32; HIST_BINS],
        bad_pixels: u32,
        sink: &mut F,
    ) -> FrameObservation {
        let rows = report.rows;
        observe(report, sink, |mut s| {
            self.analyser
                .end_frame_with_histogram(rows, histogram, bad_pixels, &mut s)
        })
    }

    fn next_threshold(&self) -> Option<(u16, Polarity)> {
        self.analyser.frontend().next_threshold()
    }
}

/// Ends a frame with `end`, passing its records to `sink`: the frame's impact records are tallied
/// on their way to the link for the feeder controller's signals, and the frame record carries the
/// link's drops.
fn observe<F: FnMut(&Record)>(
    report: &FrameReport,
    sink: &mut F,
    end: impl FnOnce(&mut dyn FnMut(&Record)) -> FrameRecord,
) -> FrameObservation {
    {
        let link_dropped = to_link_dropped(&report.link_drops);
        let mut impacts = FrameCounts::default();
        let rec = end(&mut |r: &Record| match r {
            Record::Frame(f) => sink(&Record::Frame(FrameRecord { link_dropped, ..*f })),
            other => {
                if let Record::Impact(i) = other {
                    impacts.add_impact(i.reject);
                }
                sink(other)
            }
        });
        let mut counts = FrameCounts::from_frame(&rec);
        counts.impacts = impacts.impacts;
        counts.qualified = impacts.qualified;
        counts.rejected = impacts.rejected;
        FrameObservation {
            frame: rec.frame,
            blobs: rec.blobs,
            faulty: report.fault.is_some(),
            counts,
        }
    }
}
