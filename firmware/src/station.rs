//! The firmware's main loop step: line events in, rows to the analyser, records to the link.
//!
//! [`Station`] holds all the portable state (analyser, line checks, link queue, one row of fill);
//! [`Board`] holds the hardware drivers. `Station::poll` does a bounded amount of work and never
//! blocks, so the loop returns to the camera interface at least once per line.

use embedded_hal::digital::{InputPin, OutputPin};
use embedded_hal_nb::{nb, serial::Write};

use crate::feeder::FrameObservation;
use crate::feeder::{FeedRate, Feeder, FrequencyOutput};
use crate::line::{LineChecker, LineEvent, LineFault, LineSource, RowVerdict};
use crate::link::RecordLink;
use crate::log;
use crate::panel::Panel;
use crate::producer::{FrameReport, OutgoingRecord, RecordProducer, RunProducer};
use crate::runs::{RunEvent, RunSource};

/// The hardware the station drives (board-specific types, portable traits).
#[derive(Debug)]
pub struct Board<S, W, O, R, T, L> {
    pub lines: S,
    pub serial: W,
    pub feeder: Feeder<O, R>,
    pub panel: Panel<T, L>,
}

/// Counters of the station since start-up.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct StationStats {
    pub frames_analysed: u32,
    pub frames_faulty: u32,
    /// Frames that started while the trigger was inactive.
    pub frames_idle: u32,
    /// Rows analysed, filled-in rows included.
    pub rows_analysed: u32,
    /// Rows filled in (copies of the last good row) for dropped lines.
    pub rows_filled: u32,
    /// Rows discarded (repeats, wrong frame or width, beyond the height, outside a frame), and
    /// blocks of runs refused or outside a frame.
    pub rows_discarded: u32,
    pub source_errors: u32,
    /// Blocks of runs taken from a hardware front end ([`Station::poll_runs`]).
    pub run_blocks: u32,
    /// Records the producer made that did not fit the encode buffer (also counted as link drops).
    pub encode_failures: u32,
}

/// What one poll did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Activity {
    /// No line event was ready.
    Idle,
    /// An event was handled.
    Event,
    /// A frame was finished and reported (`Some` fault if it was flagged).
    FrameDone {
        frame: u32,
        fault: Option<LineFault>,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    /// Not acquiring or waiting for the next frame start.
    Waiting,
    InFrame {
        frame: u32,
    },
    /// The frame was ended early at a fault; its remaining rows are discarded.
    Skipping,
}

/// What the station does with a frame whose line sequence is faulty.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum FaultPolicy {
    /// End the frame at the first fault: the analyser sees a short frame, which the front end
    /// flags as truncated (and its last blobs as incomplete) in the frame record on the wire, so
    /// the host sees the damage; the rest of the frame is discarded. The default.
    #[default]
    Truncate,
    /// Keep the geometry and analyse the rest of the frame: dropped lines are filled with copies of
    /// the last good row, repeated lines are skipped. More data survives, but the frame record has no
    /// field that says so (only [`StationStats`] and [`FrameReport::fault`] do).
    Fill,
}

/// Portable firmware state: producer `P`, rows up to `W` pixels, `N` link slots of `M` bytes.
#[derive(Debug)]
pub struct Station<P, const W: usize, const N: usize, const M: usize> {
    producer: P,
    checker: LineChecker,
    link: RecordLink<N, M>,
    last_row: heapless::Vec<u16, W>,
    scratch: [u8; M],
    state: State,
    /// Rows handed to the producer in the open frame.
    frame_rows: u16,
    policy: FaultPolicy,
    stats: StationStats,
}

/// A frame geometry the station cannot hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TooWide {
    pub width: u16,
    pub capacity: usize,
}

impl core::fmt::Display for TooWide {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "a frame width of {} pixels does not fit the station: it must be 1..={}",
            self.width, self.capacity
        )
    }
}

impl core::error::Error for TooWide {}

impl<P: RecordProducer, const W: usize, const N: usize, const M: usize> Station<P, W, N, M> {
    pub fn new(producer: P, width: u16, height: u16, policy: FaultPolicy) -> Result<Self, TooWide> {
        if usize::from(width) > W || width == 0 {
            return Err(TooWide { width, capacity: W });
        }
        Ok(Self {
            producer,
            checker: LineChecker::new(width, height),
            link: RecordLink::new(),
            last_row: heapless::Vec::new(),
            scratch: [0; M],
            state: State::Waiting,
            frame_rows: 0,
            policy,
            stats: StationStats::default(),
        })
    }

    pub fn stats(&self) -> &StationStats {
        &self.stats
    }
    pub fn link(&self) -> &RecordLink<N, M> {
        &self.link
    }
    pub fn producer(&self) -> &P {
        &self.producer
    }
    pub fn checker(&self) -> &LineChecker {
        &self.checker
    }

    /// One step: drain the link, handle at most one line event, drain the link again.
    pub fn poll<S, Wr, O, R, T, L>(&mut self, b: &mut Board<S, Wr, O, R, T, L>) -> Activity
    where
        S: LineSource,
        Wr: Write<u8>,
        O: FrequencyOutput,
        R: FeedRate,
        T: InputPin,
        L: OutputPin,
    {
        self.pump(&mut b.serial);
        let activity = match b.lines.poll_event() {
            Err(nb::Error::WouldBlock) => Activity::Idle,
            Err(nb::Error::Other(_)) => self.source_error(&mut b.feeder),
            Ok(LineEvent::FrameStart { frame }) => self.start_frame(frame, b),
            Ok(LineEvent::Row { frame, row, pixels }) => {
                let State::InFrame { frame: open } = self.state else {
                    self.stats.rows_discarded = self.stats.rows_discarded.saturating_add(1);
                    return self.pumped(&mut b.serial, Activity::Event);
                };
                if self.row(frame, row, pixels) {
                    Activity::Event
                } else {
                    self.after_fault(open, &mut b.feeder)
                }
            }
            Ok(LineEvent::FrameEnd { frame }) => match self.state {
                State::InFrame { frame: open } => {
                    self.check_frame_end(open, frame);
                    self.finish_frame(open, &mut b.feeder)
                }
                State::Waiting | State::Skipping => self.end_outside_frame(),
            },
        };
        self.pumped(&mut b.serial, activity)
    }

    /// A frame starts: ends an open one (missing frame end), then opens it if the trigger is
    /// active (acquisition starts or stops on its edges).
    fn start_frame<S, Wr, O, R, T, L>(
        &mut self,
        frame: u32,
        b: &mut Board<S, Wr, O, R, T, L>,
    ) -> Activity
    where
        O: FrequencyOutput,
        R: FeedRate,
        T: InputPin,
        L: OutputPin,
    {
        let mut act = Activity::Event;
        if let State::InFrame { frame: open } = self.state {
            self.checker.flag(LineFault::MissingFrameEnd);
            act = self.finish_frame(open, &mut b.feeder);
        }
        let was = b.panel.acquiring();
        if b.panel.sample() {
            if !was {
                log::info!("acquisition started at frame {}", frame);
            }
            self.checker.begin(frame);
            self.frame_rows = 0;
            self.producer.begin_frame(frame);
            self.state = State::InFrame { frame };
        } else {
            if was {
                log::info!("acquisition stopped at frame {}", frame);
                b.feeder.stop();
                let Self {
                    producer,
                    link,
                    scratch,
                    stats,
                    ..
                } = self;
                producer.finish(&mut |r: &P::Record| enqueue(link, scratch, stats, r));
            }
            self.stats.frames_idle = self.stats.frames_idle.saturating_add(1);
        }
        act
    }

    fn pumped<Wr: Write<u8>>(&mut self, serial: &mut Wr, activity: Activity) -> Activity {
        self.pump(serial);
        activity
    }

    /// The source failed: counted, and an open frame ends as after a fault.
    fn source_error<O: FrequencyOutput, R: FeedRate>(
        &mut self,
        feeder: &mut Feeder<O, R>,
    ) -> Activity {
        self.stats.source_errors = self.stats.source_errors.saturating_add(1);
        match self.state {
            State::InFrame { frame } => {
                self.checker.flag(LineFault::Source);
                self.after_fault(frame, feeder)
            }
            _ => Activity::Event,
        }
    }

    /// A frame end for `frame` while `open` is open: a different number is a line fault.
    fn check_frame_end(&mut self, open: u32, frame: u32) {
        if frame != open {
            self.checker.flag(LineFault::WrongFrame {
                expected: open,
                got: frame,
            });
        }
    }

    /// A frame end with no frame open: a skipped frame is over, otherwise nothing to do.
    fn end_outside_frame(&mut self) -> Activity {
        if self.state == State::Skipping {
            self.state = State::Waiting;
        }
        Activity::Event
    }

    /// A fault was flagged in the open frame: under `Truncate` the frame ends here.
    fn after_fault<O: FrequencyOutput, R: FeedRate>(
        &mut self,
        frame: u32,
        feeder: &mut Feeder<O, R>,
    ) -> Activity {
        match self.policy {
            FaultPolicy::Fill => Activity::Event,
            FaultPolicy::Truncate => {
                let done = self.finish_frame(frame, feeder);
                self.state = State::Skipping;
                done
            }
        }
    }

    fn pump<Wr: Write<u8>>(&mut self, serial: &mut Wr) {
        if let Err(e) = self.link.pump(serial) {
            log::warn!("serial writer error");
            let _ = e;
        }
    }

    /// Checks and analyses a row of the open frame; `false` if it revealed a fault.
    fn row(&mut self, frame: u32, row: u16, pixels: &[u16]) -> bool {
        match self.checker.check_row(frame, row, pixels.len()) {
            RowVerdict::Discard => {
                self.stats.rows_discarded = self.stats.rows_discarded.saturating_add(1);
                return false;
            }
            RowVerdict::AfterGap { .. } if self.policy == FaultPolicy::Truncate => {
                log::warn!("frame {}: lines dropped before row {}", frame, row);
                self.stats.rows_discarded = self.stats.rows_discarded.saturating_add(1);
                return false;
            }
            RowVerdict::AfterGap { missing } => {
                log::warn!(
                    "frame {}: {} lines dropped before row {}",
                    frame,
                    missing,
                    row
                );
                // Keep the geometry of the rest of the frame: repeat the last good row (or, at the
                // top, this row) for each missing one. Blobs crossing the gap are approximate; the
                // frame is flagged so the host knows.
                let Self {
                    producer,
                    link,
                    scratch,
                    last_row,
                    stats,
                    ..
                } = self;
                let fill: &[u16] = if last_row.is_empty() {
                    pixels
                } else {
                    last_row
                };
                let mut sink = |r: &P::Record| enqueue(link, scratch, stats, r);
                for _ in 0..missing {
                    producer.push_row(fill, &mut sink);
                }
                stats.rows_filled = stats.rows_filled.saturating_add(u32::from(missing));
                self.frame_rows = self.frame_rows.saturating_add(missing);
                stats.rows_analysed = stats.rows_analysed.saturating_add(u32::from(missing));
            }
            RowVerdict::Next => {}
        }
        let Self {
            producer,
            link,
            scratch,
            stats,
            ..
        } = self;
        producer.push_row(pixels, &mut |r: &P::Record| {
            enqueue(link, scratch, stats, r)
        });
        stats.rows_analysed = stats.rows_analysed.saturating_add(1);
        self.frame_rows = self.frame_rows.saturating_add(1);
        if self.policy == FaultPolicy::Fill {
            // Only the fill policy needs the last good row (a copy per row is per-pixel work).
            self.last_row.clear();
            // Cannot fail: the checker accepted only rows of the configured width <= W.
            let _ = self.last_row.extend_from_slice(pixels);
        }
        true
    }

    fn finish_frame<O: FrequencyOutput, R: FeedRate>(
        &mut self,
        frame: u32,
        feeder: &mut Feeder<O, R>,
    ) -> Activity {
        let report = self.frame_report(frame);
        let Self {
            producer,
            link,
            scratch,
            stats,
            ..
        } = self;
        let seen = producer.end_frame(&report, &mut |r: &P::Record| {
            enqueue(link, scratch, stats, r)
        });
        self.frame_done(&report, &seen, feeder)
    }

    /// The frame's report: its first line fault, rows, and the link's drops since the last one.
    fn frame_report(&mut self, frame: u32) -> FrameReport {
        let rows = self.frame_rows;
        let fault = self.checker.end();
        let report = FrameReport {
            frame,
            fault,
            rows,
            link_drops: self.link.take_drops_capped(u32::from(u16::MAX)),
            link_drops_total: self.link.stats().dropped,
        };
        if report.link_drops.total() > 0 {
            // The frame summary carries them too (`FrameRecord::link_dropped`).
            let d = report.link_drops.0;
            log::warn!(
                "frame {}: link dropped {} track points, {} frame records, {} impacts",
                frame,
                d[0],
                d[1],
                d[2]
            );
        }
        report
    }

    /// After the producer ended the frame: the feeder's step, the counters, back to waiting.
    fn frame_done<O: FrequencyOutput, R: FeedRate>(
        &mut self,
        report: &FrameReport,
        seen: &FrameObservation,
        feeder: &mut Feeder<O, R>,
    ) -> Activity {
        feeder.after_frame(seen);
        self.stats.frames_analysed = self.stats.frames_analysed.saturating_add(1);
        if report.fault.is_some() {
            self.stats.frames_faulty = self.stats.frames_faulty.saturating_add(1);
            log::warn!("frame {} flagged", report.frame);
        }
        self.last_row.clear();
        self.state = State::Waiting;
        Activity::FrameDone {
            frame: report.frame,
            fault: report.fault,
        }
    }
}

impl<P: RunProducer, const W: usize, const N: usize, const M: usize> Station<P, W, N, M> {
    /// One step behind a hardware front end ([`crate::runs`]): drain the link, handle at most one
    /// event of the run stream, drain the link again. Frames, trigger and faults as in
    /// [`Station::poll`]; a block of runs the analyser refuses (out of order, overlapping, beyond
    /// the row) is a line fault ([`LineFault::Runs`]): under [`FaultPolicy::Truncate`] the frame
    /// ends there, under [`FaultPolicy::Fill`] the block is discarded. At each frame end the
    /// analyser's next threshold is written to the source.
    pub fn poll_runs<S, Wr, O, R, T, L>(&mut self, b: &mut Board<S, Wr, O, R, T, L>) -> Activity
    where
        S: RunSource,
        Wr: Write<u8>,
        O: FrequencyOutput,
        R: FeedRate,
        T: InputPin,
        L: OutputPin,
    {
        self.pump(&mut b.serial);
        let activity = match b.lines.poll_event() {
            Err(nb::Error::WouldBlock) => Activity::Idle,
            Err(nb::Error::Other(_)) => self.source_error(&mut b.feeder),
            Ok(RunEvent::FrameStart { frame }) => self.start_frame(frame, b),
            Ok(RunEvent::Runs { frame, runs }) => {
                let State::InFrame { frame: open } = self.state else {
                    self.stats.rows_discarded = self.stats.rows_discarded.saturating_add(1);
                    return self.pumped(&mut b.serial, Activity::Event);
                };
                let fault = if frame != open {
                    Some(LineFault::WrongFrame {
                        expected: open,
                        got: frame,
                    })
                } else {
                    let Self {
                        producer,
                        link,
                        scratch,
                        stats,
                        ..
                    } = self;
                    producer
                        .push_runs(runs, &mut |r: &P::Record| enqueue(link, scratch, stats, r))
                        .err()
                        .map(LineFault::Runs)
                };
                match fault {
                    None => {
                        self.stats.run_blocks = self.stats.run_blocks.saturating_add(1);
                        Activity::Event
                    }
                    Some(f) => {
                        log::warn!("frame {}: run block refused", open);
                        self.checker.flag(f);
                        self.stats.rows_discarded = self.stats.rows_discarded.saturating_add(1);
                        self.after_fault(open, &mut b.feeder)
                    }
                }
            }
            Ok(RunEvent::FrameEnd {
                frame,
                rows,
                histogram,
                bad_pixels,
            }) => match self.state {
                State::InFrame { frame: open } => {
                    self.check_frame_end(open, frame);
                    self.checker.saw_rows(rows);
                    self.frame_rows = rows.min(self.checker.height());
                    let report = self.frame_report(open);
                    let Self {
                        producer,
                        link,
                        scratch,
                        stats,
                        ..
                    } = self;
                    let seen = producer.end_frame_with_histogram(
                        &report,
                        histogram,
                        bad_pixels,
                        &mut |r: &P::Record| enqueue(link, scratch, stats, r),
                    );
                    self.stats.rows_analysed = self
                        .stats
                        .rows_analysed
                        .saturating_add(u32::from(self.frame_rows));
                    b.lines.set_threshold(self.producer.next_threshold());
                    self.frame_done(&report, &seen, &mut b.feeder)
                }
                State::Waiting | State::Skipping => self.end_outside_frame(),
            },
        };
        self.pumped(&mut b.serial, activity)
    }
}

fn enqueue<R: OutgoingRecord, const N: usize, const M: usize>(
    link: &mut RecordLink<N, M>,
    scratch: &mut [u8; M],
    stats: &mut StationStats,
    record: &R,
) {
    match record.encode_into(scratch) {
        Some(n) if n <= M => {
            link.enqueue_carrying(record.priority(), &scratch[..n], record.carried_drops());
        }
        _ => {
            stats.encode_failures = stats.encode_failures.saturating_add(1);
            // Counted as a drop so the next summary reports it (with what this one carried).
            link.count_lost_carrying(record.priority(), record.carried_drops());
        }
    }
}
