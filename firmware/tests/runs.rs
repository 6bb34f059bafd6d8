//! The station behind an FPGA front end (`poll_runs`, `RunSource`): the software FPGA model on
//! the board's test pattern gives exactly the serial bytes of the line path on the same frames,
//! and a run stream out of order, overlapping or beyond the row is a counted line fault that
//! truncates its frame.

mod support;

use rebound_firmware::deploy::{self, BoardStation};
use rebound_firmware::line::{LineFault, Recorded};
use rebound_firmware::pattern::{PatternConfig, TestPattern};
use rebound_firmware::runs::{FpgaModel, RunEvent, RunSource};
use rebound_firmware::station::FaultPolicy;
use rebound_shared::record::{Decoder, Record};
use rebound_shared::threshold::{HIST_BINS, Polarity};
use rebound_shared::{FrameSummary, PixelRun, RunError};
use support::{board_with, finish};

const FRAMES: u32 = 40;

fn frames() -> Vec<u16> {
    let mut p =
        TestPattern::<{ deploy::WIDTH }, 64>::new(PatternConfig::jiang2019(40, 7), 0).unwrap();
    let (w, h) = (
        usize::from(p.config().width),
        usize::from(p.config().height),
    );
    let mut px = vec![0u16; w * h * FRAMES as usize];
    for frame in px.chunks_exact_mut(w * h) {
        for (r, row) in frame.chunks_exact_mut(w).enumerate() {
            p.render_row(r as u16, row);
        }
        p.advance();
    }
    px
}

fn decode(bytes: &[u8]) -> Vec<Record> {
    let mut out = Vec::new();
    let mut d = Decoder::new();
    d.feed(bytes, &mut |r| out.push(r));
    assert_eq!(d.finish().dropped_frames, 0);
    out
}

#[test]
fn the_fpga_model_gives_the_bytes_of_the_line_path() {
    let px = frames();
    let (w, h) = (deploy::WIDTH as u16, 384);
    let levels = vec![true; FRAMES as usize];
    let lines = Recorded::new(&px, w, h, 0).unwrap();
    let mut b = board_with(lines, usize::MAX, &levels, &[true]);
    let mut st: BoardStation = deploy::board_station(w, h).unwrap();
    while !(b.lines.is_done() && st.link().queued() == 0) {
        b.serial.refill();
        st.poll(&mut b);
    }
    let want = decode(&finish(b).1.bytes);

    let cfg = deploy::board_config(w, h).frontend;
    let fpga = FpgaModel::<'_, 256>::new(&px, &cfg, 0).unwrap();
    let mut b = board_with(fpga, usize::MAX, &levels, &[true]);
    let mut st: BoardStation = deploy::board_station(w, h).unwrap();
    while !(b.lines.is_done() && st.link().queued() == 0) {
        b.serial.refill();
        st.poll_runs(&mut b);
    }
    let s = *st.stats();
    let got = decode(&finish(b).1.bytes);
    assert_eq!(s.frames_analysed, FRAMES);
    assert_eq!((s.frames_faulty, s.rows_discarded), (0, 0));
    // Only rows with particles cost a block; far fewer blocks than rows.
    assert!(s.run_blocks > 0 && s.run_blocks < FRAMES * 50, "{s:?}");
    let points = got
        .iter()
        .filter(|r| matches!(r, Record::TrackPoint(_)))
        .count();
    assert!(points > 500, "{points} track points");
    assert_eq!(got, want);
}

/// A scripted FPGA: owned events played in order; records the thresholds it was given.
#[derive(Debug)]
struct Scripted {
    events: Vec<Owned>,
    next: usize,
    thresholds: Vec<Option<(u16, Polarity)>>,
    hist: [u32; HIST_BINS],
}

#[derive(Debug, Clone)]
enum Owned {
    Start(u32),
    Runs(u32, Vec<PixelRun>),
    End(u32, u16),
}

impl RunSource for Scripted {
    type Error = core::convert::Infallible;
    fn poll_event(&mut self) -> embedded_hal_nb::nb::Result<RunEvent<'_>, Self::Error> {
        let Some(ev) = self.events.get(self.next) else {
            return Err(embedded_hal_nb::nb::Error::WouldBlock);
        };
        self.next += 1;
        Ok(match ev {
            Owned::Start(frame) => RunEvent::FrameStart { frame: *frame },
            Owned::Runs(frame, runs) => RunEvent::Runs {
                frame: *frame,
                runs,
            },
            Owned::End(frame, rows) => RunEvent::FrameEnd {
                frame: *frame,
                rows: *rows,
                histogram: &self.hist,
                bad_pixels: 0,
            },
        })
    }
    fn set_threshold(&mut self, next: Option<(u16, Polarity)>) {
        self.thresholds.push(next);
    }
}

#[test]
fn bad_run_streams_are_line_faults_that_truncate_the_frame() {
    let run = |row, x0, x1| PixelRun { row, x0, x1 };
    let good = vec![run(10, 20, 24), run(11, 19, 25), run(12, 20, 24)];
    let bad = [
        (
            vec![run(11, 3, 4), run(10, 3, 4)],
            RunError::OutOfOrder { row: 10, after: 11 },
        ),
        (
            vec![run(10, 3, 6), run(10, 6, 9)],
            RunError::Overlap { row: 10, x0: 6 },
        ),
        (
            vec![run(10, 380, 384)],
            RunError::BeyondWidth { row: 10, x1: 384 },
        ),
    ];
    let mut events = Vec::new();
    for (f, (runs, _)) in bad.iter().enumerate() {
        let f = f as u32;
        events.push(Owned::Start(f));
        events.push(Owned::Runs(
            f,
            good.iter()
                .map(|r| PixelRun {
                    row: r.row - 8,
                    ..*r
                })
                .collect(),
        ));
        events.push(Owned::Runs(f, runs.clone()));
        // The rest of the frame, skipped after the fault.
        events.push(Owned::Runs(f, vec![run(300, 5, 9)]));
        events.push(Owned::End(f, 384));
    }
    events.push(Owned::Start(3));
    events.push(Owned::Runs(3, good.clone()));
    events.push(Owned::End(3, 384));
    let mut src = Scripted {
        events,
        next: 0,
        thresholds: Vec::new(),
        hist: [0; HIST_BINS],
    };
    // A histogram of a real split, so frame 3 sets a threshold.
    src.hist[100] = 40;
    src.hist[900] = 100_000;
    let mut cfg = deploy::board_config(384, 384);
    cfg.frontend.first_threshold = Some(500);
    let mut st = deploy::station_with(cfg, FaultPolicy::Truncate).unwrap();
    let mut b = board_with(src, usize::MAX, &[true; 4], &[true]);
    let mut faults = Vec::new();
    for _ in 0..1000 {
        b.serial.refill();
        if let rebound_firmware::station::Activity::FrameDone { fault, .. } = st.poll_runs(&mut b) {
            faults.push(fault);
        }
    }
    let s = *st.stats();
    assert_eq!((s.frames_analysed, s.frames_faulty), (4, 3));
    // The refused blocks, and the blocks after them in their frames, are counted.
    assert_eq!(s.rows_discarded, 6);
    // Each refused block, and the short frame it leaves (as after a dropped line).
    assert_eq!(st.checker().faults(), 6);
    let want: Vec<_> = bad.iter().map(|(_, e)| Some(LineFault::Runs(*e))).collect();
    assert_eq!(&faults[..3], &want[..]);
    assert_eq!(faults[3], None);
    let (src, serial, _) = finish(b);
    // The threshold goes back to the FPGA after the complete frame only (a truncated frame has
    // no histogram and holds the threshold).
    assert_eq!(src.thresholds.len(), 1);
    let frames: Vec<_> = decode(&serial.bytes)
        .into_iter()
        .filter_map(|r| match r {
            Record::Frame(f) => Some(f),
            _ => None,
        })
        .collect();
    assert_eq!(frames.len(), 4);
    for f in &frames[..3] {
        assert!(f.flags & FrameSummary::TRUNCATED != 0, "{f:?}");
        // The good block was taken: rows up to its last (row 4), one blob.
        assert_eq!((f.rows, f.blobs), (5, 1), "{f:?}");
    }
    assert_eq!(frames[3].flags & FrameSummary::TRUNCATED, 0);
    assert_eq!((frames[3].rows, frames[3].blobs), (384, 1));
}
