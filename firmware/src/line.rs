//! The camera's line stream: a trait of its own, and the checks that catch dropped and repeated lines.
//!
//! Whatever delivers rows (a DCMI peripheral writing into a DMA ring, an FPGA FIFO that tags each line
//! with frame and row counters) implements [`LineSource`]. The firmware never trusts the sequence:
//! [`LineChecker`] compares every row number with the one it expects, so a lost or re-delivered DMA
//! buffer is a counted, flagged fault rather than a silently shifted image.

use embedded_hal_nb::nb;
use rebound_shared::RunError;

/// One event of the line stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineEvent<'a> {
    /// Vertical sync: frame `frame` begins (frame numbers come from the source's counter).
    FrameStart { frame: u32 },
    /// Row `row` (0 = top) of frame `frame`; the pixel slice is only borrowed until the next poll,
    /// which is when a DMA ring may reuse the buffer.
    Row {
        frame: u32,
        row: u16,
        pixels: &'a [u16],
    },
    /// Frame `frame` ended (end of vertical sync / last line flag of the FIFO).
    FrameEnd { frame: u32 },
}

/// What the camera interface hands out, one event per successful poll, non-blocking.
///
/// `Err(nb::Error::WouldBlock)` means no event is ready yet; `Err(nb::Error::Other(e))` is a fault of
/// the interface itself (DMA overrun, FIFO overflow) and flags the frame in progress.
pub trait LineSource {
    type Error: core::fmt::Debug;
    fn poll_event(&mut self) -> nb::Result<LineEvent<'_>, Self::Error>;
}

/// Frames already in memory (a recording, or a frame-sized DMA ring), replayed row by row:
/// `pixels` holds `frames` frames of `height` rows of `width` pixels, frame-major.
#[derive(Debug, Clone)]
pub struct Recorded<'a> {
    pixels: &'a [u16],
    width: usize,
    height: u16,
    first: u32,
    frame: u32,
    next: Option<u16>,
    done: bool,
}

impl<'a> Recorded<'a> {
    /// `None` if the width or height is zero; a trailing partial frame is ignored.
    pub fn new(pixels: &'a [u16], width: u16, height: u16, first: u32) -> Option<Self> {
        if width == 0 || height == 0 {
            return None;
        }
        Some(Self {
            pixels,
            width: usize::from(width),
            height,
            first,
            frame: first,
            next: None,
            done: false,
        })
    }

    /// Starts again from the first frame.
    pub fn rewind(&mut self) {
        self.frame = self.first;
        self.next = None;
        self.done = false;
    }

    pub fn is_done(&self) -> bool {
        self.done
    }
}

impl LineSource for Recorded<'_> {
    type Error = core::convert::Infallible;

    fn poll_event(&mut self) -> nb::Result<LineEvent<'_>, Self::Error> {
        if self.done {
            return Err(nb::Error::WouldBlock);
        }
        let frame_len = self.width * usize::from(self.height);
        let index = self.frame.wrapping_sub(self.first) as usize;
        let Some(start) = index.checked_mul(frame_len) else {
            self.done = true;
            return Err(nb::Error::WouldBlock);
        };
        let Some(this) = self.pixels.get(start..start.saturating_add(frame_len)) else {
            self.done = true;
            return Err(nb::Error::WouldBlock);
        };
        let f = self.frame;
        match self.next {
            None => {
                self.next = Some(0);
                Ok(LineEvent::FrameStart { frame: f })
            }
            Some(r) if r >= self.height => {
                self.next = None;
                self.frame = self.frame.wrapping_add(1);
                Ok(LineEvent::FrameEnd { frame: f })
            }
            Some(r) => {
                self.next = Some(r + 1);
                let at = usize::from(r) * self.width;
                let pixels = this.get(at..at + self.width).unwrap_or(&[]);
                Ok(LineEvent::Row {
                    frame: f,
                    row: r,
                    pixels,
                })
            }
        }
    }
}

/// A fault in the line sequence of one frame. The first fault of a frame is kept in its report.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum LineFault {
    /// Rows `expected..got` never arrived.
    Dropped { expected: u16, got: u16 },
    /// Row `row` arrived again (or out of order) after row `last`.
    Repeated { row: u16, last: u16 },
    /// A row tagged with another frame number than the frame in progress.
    WrongFrame { expected: u32, got: u32 },
    /// A row of another width than configured.
    WrongWidth { got: u16 },
    /// A row beyond the configured height.
    TooManyRows { row: u16 },
    /// The frame ended with fewer rows than configured.
    Short { rows: u16 },
    /// A new frame started before this one ended.
    MissingFrameEnd,
    /// The interface reported an error (overrun) during the frame.
    Source,
    /// A block of runs from a hardware front end was refused (out of order, overlapping, beyond
    /// the row or the frame).
    Runs(RunError),
}

/// What the checker decided about one row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowVerdict {
    /// The row is the next one: analyse it.
    Next,
    /// Rows were lost before this one: `missing` rows must be filled in before it to keep the
    /// geometry of the rest of the frame, then the row itself is analysed.
    AfterGap { missing: u16 },
    /// A repeat or a row that cannot be placed: skip it.
    Discard,
}

/// Checks the row sequence of frames of a fixed size.
#[derive(Debug, Clone)]
pub struct LineChecker {
    width: u16,
    height: u16,
    frame: u32,
    next_row: u16,
    fault: Option<LineFault>,
    faults: u32,
}

impl LineChecker {
    pub const fn new(width: u16, height: u16) -> Self {
        Self {
            width,
            height,
            frame: 0,
            next_row: 0,
            fault: None,
            faults: 0,
        }
    }

    pub const fn width(&self) -> u16 {
        self.width
    }

    pub const fn height(&self) -> u16 {
        self.height
    }

    /// Rows of the current frame accepted or filled so far.
    pub const fn rows_seen(&self) -> u16 {
        self.next_row
    }

    /// Total faults since start-up (every fault, not only the first of each frame).
    pub const fn faults(&self) -> u32 {
        self.faults
    }

    /// Starts checking frame `frame`.
    pub fn begin(&mut self, frame: u32) {
        self.frame = frame;
        self.next_row = 0;
        self.fault = None;
    }

    /// Records a fault; the first of the frame is the one reported.
    pub fn flag(&mut self, fault: LineFault) {
        self.faults = self.faults.saturating_add(1);
        if self.fault.is_none() {
            self.fault = Some(fault);
        }
    }

    /// Classifies a row of the frame in progress.
    pub fn check_row(&mut self, frame: u32, row: u16, width: usize) -> RowVerdict {
        if frame != self.frame {
            self.flag(LineFault::WrongFrame {
                expected: self.frame,
                got: frame,
            });
            return RowVerdict::Discard;
        }
        if width != usize::from(self.width) {
            self.flag(LineFault::WrongWidth {
                got: u16::try_from(width).unwrap_or(u16::MAX),
            });
            return RowVerdict::Discard;
        }
        if row >= self.height {
            self.flag(LineFault::TooManyRows { row });
            return RowVerdict::Discard;
        }
        if row < self.next_row {
            self.flag(LineFault::Repeated {
                row,
                last: self.next_row.saturating_sub(1),
            });
            return RowVerdict::Discard;
        }
        let missing = row - self.next_row;
        self.next_row = row + 1;
        if missing == 0 {
            RowVerdict::Next
        } else {
            self.flag(LineFault::Dropped {
                expected: row - missing,
                got: row,
            });
            RowVerdict::AfterGap { missing }
        }
    }

    /// A hardware front end reports the rows it received (its runs carry no sequence to check):
    /// the frame's row count, checked as short or not by [`LineChecker::end`].
    pub fn saw_rows(&mut self, rows: u16) {
        if rows > self.height {
            self.flag(LineFault::TooManyRows { row: rows - 1 });
        }
        self.next_row = rows.min(self.height);
    }

    /// Ends the frame and returns its first fault, if any (a short frame is one).
    pub fn end(&mut self) -> Option<LineFault> {
        if self.next_row < self.height {
            self.flag(LineFault::Short {
                rows: self.next_row,
            });
        }
        self.fault.take()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recorded_frames_replay_in_order() {
        // Two frames of 2 x 2, plus a partial third that must be ignored.
        let px = [1u16, 2, 3, 4, 5, 6, 7, 8, 9];
        let mut r = Recorded::new(&px, 2, 2, 10).unwrap();
        let mut seen: heapless::Vec<(u32, i32, [u16; 2]), 16> = heapless::Vec::new();
        while let Ok(ev) = r.poll_event() {
            let item = match ev {
                LineEvent::FrameStart { frame } => (frame, -1, [0, 0]),
                LineEvent::Row { frame, row, pixels } => {
                    (frame, i32::from(row), [pixels[0], pixels[1]])
                }
                LineEvent::FrameEnd { frame } => (frame, -2, [0, 0]),
            };
            seen.push(item).unwrap();
        }
        assert!(r.is_done());
        assert_eq!(
            &seen[..],
            &[
                (10, -1, [0, 0]),
                (10, 0, [1, 2]),
                (10, 1, [3, 4]),
                (10, -2, [0, 0]),
                (11, -1, [0, 0]),
                (11, 0, [5, 6]),
                (11, 1, [7, 8]),
                (11, -2, [0, 0]),
            ]
        );
        r.rewind();
        assert_eq!(r.poll_event(), Ok(LineEvent::FrameStart { frame: 10 }));
    }

    #[test]
    fn clean_frame_has_no_fault() {
        let mut c = LineChecker::new(4, 3);
        c.begin(7);
        for r in 0..3 {
            assert_eq!(c.check_row(7, r, 4), RowVerdict::Next);
        }
        assert_eq!(c.end(), None);
        assert_eq!(c.faults(), 0);
    }

    #[test]
    fn gap_is_reported_with_the_missing_count() {
        let mut c = LineChecker::new(4, 6);
        c.begin(1);
        assert_eq!(c.check_row(1, 0, 4), RowVerdict::Next);
        assert_eq!(c.check_row(1, 3, 4), RowVerdict::AfterGap { missing: 2 });
        assert_eq!(c.check_row(1, 4, 4), RowVerdict::Next);
        assert_eq!(c.check_row(1, 5, 4), RowVerdict::Next);
        assert_eq!(
            c.end(),
            Some(LineFault::Dropped {
                expected: 1,
                got: 3
            })
        );
    }

    #[test]
    fn repeat_wrong_frame_width_and_overflow_are_discarded() {
        let mut c = LineChecker::new(4, 2);
        c.begin(1);
        assert_eq!(c.check_row(1, 0, 4), RowVerdict::Next);
        assert_eq!(c.check_row(1, 0, 4), RowVerdict::Discard);
        assert_eq!(c.check_row(2, 1, 4), RowVerdict::Discard);
        assert_eq!(c.check_row(1, 1, 3), RowVerdict::Discard);
        assert_eq!(c.check_row(1, 1, 4), RowVerdict::Next);
        assert_eq!(c.check_row(1, 2, 4), RowVerdict::Discard);
        assert_eq!(c.end(), Some(LineFault::Repeated { row: 0, last: 0 }));
        assert_eq!(c.faults(), 4);
        // The next frame starts clean.
        c.begin(2);
        assert_eq!(c.check_row(2, 0, 4), RowVerdict::Next);
        assert_eq!(c.check_row(2, 1, 4), RowVerdict::Next);
        assert_eq!(c.end(), None);
    }

    #[test]
    fn short_frame_is_a_fault() {
        let mut c = LineChecker::new(4, 3);
        c.begin(9);
        assert_eq!(c.check_row(9, 0, 4), RowVerdict::Next);
        assert_eq!(c.end(), Some(LineFault::Short { rows: 1 }));
    }
}
