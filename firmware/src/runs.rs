//! The run stream of a hardware front end (an FPGA between the camera and the MCU), a trait of its
//! own beside [`crate::line::LineSource`].
//!
//! The FPGA does the per-pixel work at the camera's pixel rate: it thresholds each pixel with the
//! threshold and polarity the MCU last set ([`RunSource::set_threshold`]), counts the histogram
//! (1024 bins of the top 10 bits, pixels above the bit depth clamped and counted) and sends only
//! the runs of particle pixels, in blocks of whole rows sorted by row and x. Rows without a
//! particle cost the MCU nothing. At the end of the frame it hands over the row count, the
//! histogram and the bad-pixel count; the MCU computes the next threshold from the histogram and
//! writes it back before the next frame starts. The MCU never trusts the stream: a run out of
//! order, overlapping or beyond the row is a fault like a dropped line (the frame is truncated
//! under the default policy), see `Station::poll_runs`.
//!
//! [`FpgaModel`] is that FPGA in software on frames in memory: the tests and the budget drive the
//! station with it (the work it does stands for the FPGA's and is left out of the MCU's budget).

use embedded_hal_nb::nb;
use rebound_shared::threshold::{HIST_BINS, Polarity};
use rebound_shared::{FrontEndConfig, PixelRun};

/// One event of the run stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunEvent<'a> {
    /// Frame `frame` begins; the FPGA segments it with the threshold set before this event.
    FrameStart { frame: u32 },
    /// The runs of some whole rows of frame `frame`, sorted by row then x (borrowed until the next
    /// poll, when the FIFO may reuse the buffer).
    Runs { frame: u32, runs: &'a [PixelRun] },
    /// Frame `frame` ended after `rows` rows; its histogram and pixels above the bit depth.
    FrameEnd {
        frame: u32,
        rows: u16,
        histogram: &'a [u32; HIST_BINS],
        bad_pixels: u32,
    },
}

/// What the FPGA interface hands out, one event per successful poll, non-blocking, and the
/// threshold register the MCU writes.
pub trait RunSource {
    type Error: core::fmt::Debug;
    fn poll_event(&mut self) -> nb::Result<RunEvent<'_>, Self::Error>;
    /// Threshold and polarity for the next frame (`None`: none yet, send no runs).
    fn set_threshold(&mut self, next: Option<(u16, Polarity)>);
}

/// The FPGA in software on frames in memory (frames of `height` rows of `width` pixels,
/// frame-major), with a FIFO of `R` runs: a frame's runs come in blocks of whole rows of at most
/// `R` runs (`R` holds the most runs a row can have, `ceil(width / 2)`).
#[derive(Debug, Clone)]
pub struct FpgaModel<'a, const R: usize> {
    pixels: &'a [u16],
    width: usize,
    height: u16,
    max_value: u16,
    shift: u8,
    first: u32,
    frame: u32,
    threshold: Option<(u16, Polarity)>,
    state: ModelState,
    /// Next row to segment.
    row: u16,
    fifo: [PixelRun; R],
    hist: [u32; HIST_BINS],
    bad: u32,
    done: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ModelState {
    Start,
    Rows,
    End,
}

impl<'a, const R: usize> FpgaModel<'a, R> {
    /// The FPGA for frames of the front end's configuration `cfg` (width, height, bit depth and
    /// first threshold), frame numbers from `first`; `None` if the geometry is empty or a row's
    /// runs could overflow the FIFO.
    pub fn new(pixels: &'a [u16], cfg: &FrontEndConfig, first: u32) -> Option<Self> {
        if cfg.width == 0 || cfg.height == 0 || R < usize::from(cfg.width).div_ceil(2) {
            return None;
        }
        Some(Self {
            pixels,
            width: usize::from(cfg.width),
            height: cfg.height,
            max_value: cfg.max_value(),
            shift: cfg.bit_depth.saturating_sub(10),
            first,
            frame: first,
            threshold: cfg.first_threshold.map(|t| (t, Polarity::DarkOnBright)),
            state: ModelState::Start,
            row: 0,
            fifo: [PixelRun::default(); R],
            hist: [0; HIST_BINS],
            bad: 0,
            done: false,
        })
    }

    pub fn is_done(&self) -> bool {
        self.done
    }

    fn frame_pixels(&self) -> Option<&'a [u16]> {
        let len = self.width * usize::from(self.height);
        let start = (self.frame.wrapping_sub(self.first) as usize).checked_mul(len)?;
        self.pixels.get(start..start.checked_add(len)?)
    }

    /// Segments rows from `self.row` into the FIFO until the next row might not fit or the frame
    /// ends (the FPGA's work: histogram, thresholding, run coding). Returns the runs filled.
    #[inline(never)]
    pub fn fill_fifo(&mut self) -> usize {
        let Some(px) = self.frame_pixels() else {
            return 0;
        };
        let mut n = 0;
        while self.row < self.height && n + self.width.div_ceil(2) <= R {
            let at = usize::from(self.row) * self.width;
            let row = px.get(at..at + self.width).unwrap_or(&[]);
            let mut start: Option<usize> = None;
            for x in 0..=row.len() {
                let fg = row.get(x).is_some_and(|&v| {
                    self.bad += u32::from(v > self.max_value);
                    let v = v.min(self.max_value);
                    let bin = usize::from(v >> self.shift).min(HIST_BINS - 1);
                    self.hist[bin] += 1;
                    match self.threshold {
                        Some((t, Polarity::DarkOnBright)) => v <= t,
                        Some((t, Polarity::BrightOnDark)) => v > t,
                        None => false,
                    }
                });
                match (fg, start) {
                    (true, None) => start = Some(x),
                    (false, Some(x0)) => {
                        if let Some(slot) = self.fifo.get_mut(n) {
                            *slot = PixelRun {
                                row: self.row,
                                x0: x0 as u16,
                                x1: (x - 1) as u16,
                            };
                            n += 1;
                        }
                        start = None;
                    }
                    _ => {}
                }
            }
            self.row += 1;
        }
        n
    }
}

impl<const R: usize> RunSource for FpgaModel<'_, R> {
    type Error = core::convert::Infallible;

    fn poll_event(&mut self) -> nb::Result<RunEvent<'_>, Self::Error> {
        if self.done || self.frame_pixels().is_none() {
            self.done = true;
            return Err(nb::Error::WouldBlock);
        }
        let frame = self.frame;
        match self.state {
            ModelState::Start => {
                self.state = ModelState::Rows;
                self.row = 0;
                self.hist = [0; HIST_BINS];
                self.bad = 0;
                Ok(RunEvent::FrameStart { frame })
            }
            ModelState::Rows => {
                let n = self.fill_fifo();
                if self.row >= self.height {
                    self.state = ModelState::End;
                }
                if n == 0 {
                    return self.poll_event();
                }
                Ok(RunEvent::Runs {
                    frame,
                    runs: self.fifo.get(..n).unwrap_or(&[]),
                })
            }
            ModelState::End => {
                self.state = ModelState::Start;
                self.frame = self.frame.wrapping_add(1);
                Ok(RunEvent::FrameEnd {
                    frame,
                    rows: self.height,
                    histogram: &self.hist,
                    bad_pixels: self.bad,
                })
            }
        }
    }

    fn set_threshold(&mut self, next: Option<(u16, Polarity)>) {
        self.threshold = next;
    }
}
