//! The streaming front end: rows in, blobs out, one frame summary per frame. No frame buffer:
//! the state is one histogram, two rows of runs and the label table (O(W + B)).
//!
//! Per pixel it does only what is necessary: one histogram increment (the threshold of the *next*
//! frame) with a bitwise OR that checks the pixel range, and one compare towards "does this
//! 32-pixel chunk hold a particle pixel?" (the runs of *this* frame; only such chunks are turned
//! into bit masks and runs). Everything else happens per run or per blob. The label table is
//! reset per frame; blobs never span frames.
//!
//! Thresholds: frame k is segmented with the threshold (and, under [`PolarityMode::Auto`], the
//! polarity) computed from the histogram of the last finished frame before it, because a camera
//! cannot wait for the end of a frame. The first frame uses [`FrontEndConfig::first_threshold`]
//! (with the configured polarity, or dark-on-bright under `Auto`); without one it is a *bootstrap
//! frame*: histogram only, no blobs, flagged [`FrameSummary::BOOTSTRAP`] (at 5000 fps it costs
//! 0.2 ms of recording). A frame whose histogram yields no threshold (fewer than two grey levels),
//! or one that does not separate two populations (class means closer than
//! [`FrontEndConfig::min_contrast`], or a minority under [`FrontEndConfig::min_minority`]: a frame
//! of back-light noise with no particle, e.g. an empty or truncated frame), leaves the threshold
//! as it was ([`FrameSummary::THRESHOLD_HELD`]); a blank bootstrap frame keeps bootstrapping.

use crate::blob::{Blob, BlobFlags};
use crate::labeller::{Frame, Labeller, NO_LABEL, Run};
use crate::runs::scan_row;
use crate::threshold::{Histogram, InitialThreshold, Polarity, PolarityMode};

/// Configuration of a [`FrontEnd`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct FrontEndConfig {
    /// Pixels per row, 1..=W.
    pub width: u16,
    /// Rows per frame, >= 1.
    pub height: u16,
    /// Bits per pixel, 1..=16; values above 2^bit_depth - 1 are counted as bad pixels.
    pub bit_depth: u8,
    pub polarity: PolarityMode,
    pub initial: InitialThreshold,
    /// Threshold of the first frame (low class `I <= T`); `None` makes it a bootstrap frame.
    pub first_threshold: Option<u16>,
    /// Blobs with fewer pixels are not emitted (counted in [`FrameSummary::small_blobs`]).
    pub min_area: u32,
    /// A frame's threshold replaces the current one only if its two classes' means differ by at
    /// least this many grey levels ([`Histogram::separates`]); otherwise the frame holds only one
    /// population (back-light noise, no particle) and the current threshold is kept.
    pub min_contrast: u16,
    /// ... and the smaller class has at least this many pixels.
    pub min_minority: u32,
}

impl FrontEndConfig {
    /// The paper's camera (Table 1): 384 x 384, 10 bit, polarity from the data, mid-range T0,
    /// bootstrapped first frame, and blobs of at least 3 px (the particles are 3-7 px across at
    /// 28.4 px/mm, a lone noise pixel is not one).
    pub fn jiang2019() -> Self {
        FrontEndConfig {
            width: 384,
            height: 384,
            bit_depth: 10,
            polarity: PolarityMode::Auto,
            initial: InitialThreshold::MidRange,
            first_threshold: None,
            min_area: 3,
            // 5 % of the 10-bit full scale: twice the synthetic camera's noise half-width (24),
            // far below a particle's contrast on the back-light (~600).
            min_contrast: 51,
            // One smallest emitted blob.
            min_minority: 3,
        }
    }

    /// Largest valid pixel value, 2^bit_depth - 1.
    pub fn max_value(&self) -> u16 {
        (((1u32 << self.bit_depth.clamp(1, 16)) - 1) & 0xffff) as u16
    }
}

/// Invalid configuration or capacities.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum ConfigError {
    /// Width is 0 or above the row capacity W.
    Width,
    /// Height is 0.
    Height,
    /// Bit depth outside 1..=16.
    BitDepth,
    /// First threshold above 2^bit_depth - 1.
    FirstThreshold,
    /// W above 65535, or B zero or above 65534.
    Capacity,
}

impl core::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Self::Width => {
                "the frame width is 0 or above the front end's row capacity W; it must be 1..=W"
            }
            Self::Height => "the frame height is 0; a frame needs at least 1 row",
            Self::BitDepth => "the bit depth is outside the valid range 1..=16 bits",
            Self::FirstThreshold => {
                "the first threshold is above the largest pixel value 2^bit_depth - 1"
            }
            Self::Capacity => {
                "the front end's capacities are invalid: the row capacity W must be at most \
                 65535 pixels and the blob capacity B 1..=65534"
            }
        })
    }
}

impl core::error::Error for ConfigError {}

/// A row that was not accepted (the frame goes on; the summary counts it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum RowError {
    /// No `begin_frame` before this row.
    NoFrame,
    /// The row's length is not the configured width.
    WrongWidth { expected: u16, got: usize },
    /// The frame already has `height` rows.
    TooManyRows,
}

impl core::fmt::Display for RowError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::NoFrame => f.write_str("a row came before begin_frame; open a frame first"),
            Self::WrongWidth { expected, got } => write!(
                f,
                "a row of {got} pixels was rejected: the configured width is {expected} pixels"
            ),
            Self::TooManyRows => f.write_str(
                "a row was rejected: the frame already has its configured height of rows",
            ),
        }
    }
}

impl core::error::Error for RowError {}

/// A run of particle pixels `x0..=x1` on row `row` of the open frame, as a front end in hardware
/// delivers them (an FPGA that thresholds the pixel stream with the threshold the analyser set,
/// histograms it, and sends only the runs: no work per pixel, and none for rows without a
/// particle). See [`FrontEnd::push_runs`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct PixelRun {
    pub row: u16,
    pub x0: u16,
    pub x1: u16,
}

/// A block of runs that was refused whole (none of its runs is taken; the frame goes on, and a
/// deployment ends it there, like a fault in its line stream).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum RunError {
    /// No `begin_frame` before these runs.
    NoFrame,
    /// A run on row `row` came after runs of the later row `after` (rows must increase).
    OutOfOrder { row: u16, after: u16 },
    /// A run of row `row` starting at `x0` overlaps or touches the run before it (runs of a row
    /// must increase and be apart by at least one pixel).
    Overlap { row: u16, x0: u16 },
    /// A run of row `row` ends beyond the row (`x1` >= width) or before its start.
    BeyondWidth { row: u16, x1: u16 },
    /// A run on row `row`, at or beyond the frame's height.
    BeyondHeight { row: u16 },
}

impl core::fmt::Display for RunError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::NoFrame => f.write_str("runs came before begin_frame; open a frame first"),
            Self::OutOfOrder { row, after } => write!(
                f,
                "a run on row {row} came after runs of row {after}: the rows of a run stream \
                 must increase"
            ),
            Self::Overlap { row, x0 } => write!(
                f,
                "the run at x = {x0} on row {row} overlaps or touches the run before it"
            ),
            Self::BeyondWidth { row, x1 } => write!(
                f,
                "a run on row {row} ends at x = {x1}, beyond the row (or before its start)"
            ),
            Self::BeyondHeight { row } => {
                write!(f, "a run on row {row} is beyond the frame's height")
            }
        }
    }
}

impl core::error::Error for RunError {}

/// What happened in one frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct FrameSummary {
    pub frame: u32,
    /// Threshold this frame was segmented with (0 in a bootstrap frame).
    pub threshold: u16,
    pub polarity: Polarity,
    /// Blobs emitted.
    pub blobs: u32,
    /// Foreground runs whose pixels were lost because the label table was full.
    pub runs_dropped: u32,
    /// Blobs that could not be opened because the label table was full.
    pub blobs_dropped: u32,
    /// Rows accepted.
    pub rows: u16,
    /// `FrameSummary::TRUNCATED` etc.
    pub flags: u8,
    /// Blobs below `min_area`, not emitted.
    pub small_blobs: u32,
    /// Pixels above 2^bit_depth - 1 (histogrammed as the top value; background for dark-on-bright).
    pub bad_pixels: u32,
    /// Rows refused (wrong width, too many rows).
    pub rejected_rows: u32,
    /// Blobs of an unfinished previous frame discarded by this frame's `begin_frame`.
    pub abandoned_blobs: u32,
    /// Threshold and polarity this frame's histogram sets for the next frame.
    pub next_threshold: Option<(u16, Polarity)>,
}

impl FrameSummary {
    /// Fewer than `height` rows arrived; the blobs on the last row are marked INCOMPLETE.
    pub const TRUNCATED: u8 = 1 << 0;
    /// Rows beyond `height` were refused.
    pub const EXTRA_ROWS: u8 = 1 << 1;
    /// Rows of the wrong width were refused.
    pub const BAD_WIDTH: u8 = 1 << 2;
    /// Pixel values above the bit depth occurred.
    pub const BAD_PIXELS: u8 = 1 << 3;
    /// No threshold yet: histogram only, no blobs.
    pub const BOOTSTRAP: u8 = 1 << 4;
    /// `begin_frame` came before the previous frame's `end_frame`.
    pub const ABANDONED_PREVIOUS: u8 = 1 << 5;
    /// `end_frame` without `begin_frame` (an empty summary).
    pub const NOT_STARTED: u8 = 1 << 6;
    /// This frame's histogram gave no valid threshold (fewer than two grey levels, or a split
    /// below `min_contrast` / `min_minority`: no particle in the frame); the next frame keeps
    /// the current one (the threshold is *held*).
    pub const NO_NEW_THRESHOLD: u8 = 1 << 7;
    /// The same bit under the name of what it does to the next frame.
    pub const THRESHOLD_HELD: u8 = Self::NO_NEW_THRESHOLD;
}

/// The streaming front end for rows of at most `W` pixels and at most `B` open blobs.
#[derive(Clone, Debug)]
pub struct FrontEnd<const W: usize, const B: usize> {
    cfg: FrontEndConfig,
    max_value: u16,
    hist: Histogram,
    labeller: Labeller<B>,
    /// Runs of the previous and the current row; `prev` indexes the previous one.
    runs: [[Run; W]; 2],
    n_runs: [usize; 2],
    prev: usize,
    /// Threshold and polarity for the next `begin_frame`.
    threshold: Option<(u16, Polarity)>,
    /// Those of the open frame.
    active: Option<(u16, Polarity)>,
    open: bool,
    summary: FrameSummary,
}

impl<const W: usize, const B: usize> FrontEnd<W, B> {
    pub fn new(cfg: FrontEndConfig) -> Result<Self, ConfigError> {
        if W > usize::from(u16::MAX) || B == 0 || B >= usize::from(NO_LABEL) {
            return Err(ConfigError::Capacity);
        }
        if cfg.width == 0 || usize::from(cfg.width) > W {
            return Err(ConfigError::Width);
        }
        if cfg.height == 0 {
            return Err(ConfigError::Height);
        }
        if !(1..=16).contains(&cfg.bit_depth) {
            return Err(ConfigError::BitDepth);
        }
        if cfg.first_threshold.is_some_and(|t| t > cfg.max_value()) {
            return Err(ConfigError::FirstThreshold);
        }
        let first_polarity = match cfg.polarity {
            PolarityMode::Fixed(p) => p,
            PolarityMode::Auto => Polarity::DarkOnBright,
        };
        Ok(FrontEnd {
            cfg,
            max_value: cfg.max_value(),
            hist: Histogram::new(cfg.bit_depth),
            labeller: Labeller::new(),
            runs: [[Run::default(); W]; 2],
            n_runs: [0; 2],
            prev: 0,
            threshold: cfg.first_threshold.map(|t| (t, first_polarity)),
            active: None,
            open: false,
            summary: FrameSummary::default(),
        })
    }

    pub fn config(&self) -> &FrontEndConfig {
        &self.cfg
    }

    /// The histogram of the open (or last) frame.
    pub fn histogram(&self) -> &Histogram {
        &self.hist
    }

    /// Threshold and polarity the next frame will use (`None`: it will be a bootstrap frame).
    pub fn next_threshold(&self) -> Option<(u16, Polarity)> {
        self.threshold
    }

    /// Starts frame `frame`. An unfinished previous frame is discarded (its open blobs are counted
    /// in `abandoned_blobs`, its histogram is not used).
    pub fn begin_frame(&mut self, frame: u32) {
        let mut flags = 0;
        let abandoned = self.labeller.reset();
        if self.open {
            flags |= FrameSummary::ABANDONED_PREVIOUS;
        }
        self.hist.clear();
        self.n_runs = [0; 2];
        self.active = self.threshold;
        if self.active.is_none() {
            flags |= FrameSummary::BOOTSTRAP;
        }
        let (threshold, polarity) = self.active.unwrap_or((0, Polarity::DarkOnBright));
        self.summary = FrameSummary {
            frame,
            threshold,
            polarity,
            flags,
            abandoned_blobs: if self.open { abandoned } else { 0 },
            ..FrameSummary::default()
        };
        self.open = true;
    }

    /// Feeds the next row of the open frame; blobs the row no longer touches go to `sink`.
    pub fn push_row(&mut self, row: &[u16], sink: &mut impl FnMut(Blob)) -> Result<(), RowError> {
        if !self.open {
            return Err(RowError::NoFrame);
        }
        let frame = self.frame_info();
        let s = &mut self.summary;
        if row.len() != usize::from(self.cfg.width) {
            s.rejected_rows += 1;
            s.flags |= FrameSummary::BAD_WIDTH;
            return Err(RowError::WrongWidth {
                expected: self.cfg.width,
                got: row.len(),
            });
        }
        if s.rows >= self.cfg.height {
            s.rejected_rows += 1;
            s.flags |= FrameSummary::EXTRA_ROWS;
            return Err(RowError::TooManyRows);
        }
        let y = s.rows;
        s.rows += 1;
        let (t, polarity, segment) = match self.active {
            Some((t, p)) => (t, p, true),
            None => (0, Polarity::DarkOnBright, false),
        };
        let [r0, r1] = &mut self.runs;
        let (prev, cur) = if self.prev == 0 {
            (&*r0, r1)
        } else {
            (&*r1, r0)
        };
        let (mv, hist) = (self.max_value, &mut self.hist);
        let scan = match polarity {
            Polarity::DarkOnBright => scan_row::<true>(row, t, segment, mv, hist, cur),
            Polarity::BrightOnDark => scan_row::<false>(row, t, segment, mv, hist, cur),
        };
        if scan.bad_pixels > 0 {
            s.bad_pixels += scan.bad_pixels;
            s.flags |= FrameSummary::BAD_PIXELS;
        }
        if !segment {
            return Ok(());
        }
        self.labeller.stats.runs_dropped += scan.runs_dropped;
        let n_prev = self.n_runs[self.prev];
        self.labeller.row(
            prev.get(..n_prev).unwrap_or(&[]),
            cur.get_mut(..scan.runs).unwrap_or(&mut []),
            y,
            &frame,
            sink,
        );
        self.prev ^= 1;
        self.n_runs[self.prev] = scan.runs;
        Ok(())
    }

    /// Feeds a block of runs of the open frame (sorted by row, then by x; rows without runs are
    /// empty rows, and a block may hold any number of rows). Blobs the runs no longer touch go to
    /// `sink`. The block is checked whole first: a run out of order, overlapping or touching its
    /// neighbour, or beyond the frame is an error and none of the block is taken.
    ///
    /// With the histogram given at [`FrontEnd::end_frame_with_histogram`], a frame fed as the
    /// runs of its pixels at the frame's threshold gives exactly the blobs and the summary that
    /// [`FrontEnd::push_row`] gives on the pixels (a test holds it).
    pub fn push_runs(
        &mut self,
        runs: &[PixelRun],
        sink: &mut impl FnMut(Blob),
    ) -> Result<(), RunError> {
        if !self.open {
            return Err(RunError::NoFrame);
        }
        self.check_runs(runs)?;
        if self.active.is_none() {
            // A bootstrap frame has no threshold: nothing to segment (a hardware front end
            // sends no runs then).
            return Ok(());
        }
        let frame = self.frame_info();
        let mut rest = runs;
        while let Some(first) = rest.first() {
            let y = first.row;
            let n = rest.iter().take_while(|r| r.row == y).count();
            let (this, next) = rest.split_at(n);
            rest = next;
            self.skip_to(y, &frame, sink);
            let [r0, r1] = &mut self.runs;
            let (prev, cur) = if self.prev == 0 {
                (&*r0, r1)
            } else {
                (&*r1, r0)
            };
            // Checked runs of one row fit (at most ceil(width / 2) <= W of them).
            let n = this.len().min(W);
            for (c, r) in cur.iter_mut().zip(this) {
                *c = Run {
                    x0: r.x0,
                    x1: r.x1,
                    label: 0,
                };
            }
            let n_prev = self.n_runs[self.prev];
            self.labeller.row(
                prev.get(..n_prev).unwrap_or(&[]),
                cur.get_mut(..n).unwrap_or(&mut []),
                y,
                &frame,
                sink,
            );
            self.prev ^= 1;
            self.n_runs[self.prev] = n;
            self.summary.rows = y + 1;
        }
        Ok(())
    }

    fn check_runs(&self, runs: &[PixelRun]) -> Result<(), RunError> {
        // The last row taken, and the end of the run before in the same row.
        let mut last: Option<(u16, u16)> = self.summary.rows.checked_sub(1).map(|r| (r, u16::MAX));
        for r in runs {
            if r.row >= self.cfg.height {
                return Err(RunError::BeyondHeight { row: r.row });
            }
            if r.x1 < r.x0 || r.x1 >= self.cfg.width {
                return Err(RunError::BeyondWidth {
                    row: r.row,
                    x1: r.x1,
                });
            }
            match last {
                Some((row, _)) if r.row < row => {
                    return Err(RunError::OutOfOrder {
                        row: r.row,
                        after: row,
                    });
                }
                // u16::MAX: a row already taken by an earlier block, which no run may extend.
                Some((row, end)) if r.row == row && (end == u16::MAX || r.x0 <= end + 1) => {
                    return Err(if end == u16::MAX {
                        RunError::OutOfOrder {
                            row: r.row,
                            after: row,
                        }
                    } else {
                        RunError::Overlap {
                            row: r.row,
                            x0: r.x0,
                        }
                    });
                }
                _ => {}
            }
            last = Some((r.row, r.x1));
        }
        Ok(())
    }

    /// Rows `summary.rows..y` had no runs: the blobs of the last row with runs end there.
    fn skip_to(&mut self, y: u16, frame: &Frame, sink: &mut impl FnMut(Blob)) {
        let next = self.summary.rows;
        if y <= next {
            return;
        }
        let n_prev = self.n_runs[self.prev];
        if n_prev > 0 {
            let prev = self.runs[self.prev].get(..n_prev).unwrap_or(&[]);
            self.labeller.row(prev, &mut [], next, frame, sink);
            self.prev ^= 1;
            self.n_runs[self.prev] = 0;
        }
        self.summary.rows = y;
    }

    /// Ends a frame fed with [`FrontEnd::push_runs`]: `rows` is how many rows the hardware front
    /// end received, `bins` its histogram of the frame (bins as [`Histogram::bins`]) and
    /// `bad_pixels` the pixels it found above the bit depth. Otherwise as [`FrontEnd::end_frame`].
    pub fn end_frame_with_histogram(
        &mut self,
        rows: u16,
        bins: &[u32; crate::threshold::HIST_BINS],
        bad_pixels: u32,
        sink: &mut impl FnMut(Blob),
    ) -> FrameSummary {
        if self.open {
            let rows = rows.min(self.cfg.height);
            let frame = self.frame_info();
            self.skip_to(rows, &frame, sink);
            self.hist.set_bins(bins);
            if bad_pixels > 0 {
                self.summary.bad_pixels = self.summary.bad_pixels.saturating_add(bad_pixels);
                self.summary.flags |= FrameSummary::BAD_PIXELS;
            }
        }
        self.end_frame(sink)
    }

    /// Ends the open frame: emits the remaining blobs, sets the next frame's threshold from this
    /// frame's histogram, and returns the summary.
    pub fn end_frame(&mut self, sink: &mut impl FnMut(Blob)) -> FrameSummary {
        if !self.open {
            let frame = self.summary.frame;
            return FrameSummary {
                frame,
                flags: FrameSummary::NOT_STARTED,
                ..FrameSummary::default()
            };
        }
        self.open = false;
        let truncated = self.summary.rows < self.cfg.height;
        let frame = self.frame_info();
        let last = self.runs[self.prev]
            .get(..self.n_runs[self.prev])
            .unwrap_or(&[]);
        let extra = if truncated { BlobFlags::INCOMPLETE } else { 0 };
        self.labeller.finish(last, &frame, extra, sink);
        let s = &mut self.summary;
        if truncated {
            s.flags |= FrameSummary::TRUNCATED;
        }
        let st = self.labeller.stats;
        s.blobs = st.blobs;
        s.small_blobs = st.small_blobs;
        s.runs_dropped = st.runs_dropped;
        s.blobs_dropped = st.blobs_dropped;
        let (min_contrast, min_minority) = (self.cfg.min_contrast, self.cfg.min_minority);
        // Class means never differ by more than the grey range: a `min_contrast` above it holds
        // the threshold for good, and the rule need not run.
        let next = if min_contrast > self.max_value {
            None
        } else {
            let (initial, mode) = (self.cfg.initial, self.cfg.polarity);
            self.hist
                .separated_threshold(initial, mode, min_contrast, min_minority)
        };
        match next {
            Some(next) => self.threshold = Some(next),
            None => s.flags |= FrameSummary::NO_NEW_THRESHOLD,
        }
        s.next_threshold = self.threshold;
        *s
    }

    fn frame_info(&self) -> Frame {
        Frame {
            number: self.summary.frame,
            width: self.cfg.width,
            height: self.cfg.height,
            min_area: self.cfg.min_area,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blob::RawMoments;

    const BG: u16 = 900;
    const FG: u16 = 100;

    fn cfg(width: u16, height: u16) -> FrontEndConfig {
        FrontEndConfig {
            width,
            height,
            first_threshold: Some(500),
            min_area: 1,
            ..FrontEndConfig::jiang2019()
        }
    }

    /// Runs one frame of an ASCII picture ('#' = particle) and returns the blobs with the row after
    /// which each was emitted (rows.len() for end_frame), and the summary.
    fn run<const B: usize>(
        fe: &mut FrontEnd<64, B>,
        pic: &[&str],
    ) -> ([(Blob, usize); 16], usize, FrameSummary) {
        let mut out = [(Blob::default(), 0); 16];
        let mut n = 0;
        fe.begin_frame(7);
        for (y, line) in pic.iter().enumerate() {
            let mut row = [BG; 64];
            for (x, c) in line.bytes().enumerate() {
                if c == b'#' {
                    row[x] = FG;
                }
            }
            let w = usize::from(fe.config().width);
            fe.push_row(&row[..w], &mut |b| {
                out[n] = (b, y);
                n += 1;
            })
            .unwrap();
        }
        let s = fe.end_frame(&mut |b| {
            out[n] = (b, pic.len());
            n += 1;
        });
        (out, n, s)
    }

    #[test]
    fn u_shape_merges_late_and_is_emitted_one_row_after_its_end() {
        let mut fe = FrontEnd::<64, 8>::new(cfg(8, 6)).unwrap();
        let (out, n, s) = run(
            &mut fe,
            &[
                "#..#....", "#..#....", "####....", "........", "......##", "......##",
            ],
        );
        assert_eq!((n, s.blobs, s.flags), (2, 2, 0));
        let (u, after) = out[0];
        assert_eq!(after, 3, "emitted on the first row that does not touch it");
        assert_eq!(u.frame, 7);
        assert_eq!(u.moments.m00, 8);
        // x: 0,3,0,3,0,1,2,3 ; y: 0,0,1,1,2,2,2,2
        assert_eq!(
            u.moments,
            RawMoments {
                m00: 8,
                m10: 12,
                m01: 10,
                m20: 32,
                m11: 15,
                m02: 18
            }
        );
        assert_eq!(
            (u.bbox.x_min, u.bbox.y_min, u.bbox.x_max, u.bbox.y_max),
            (0, 0, 3, 2)
        );
        assert!(
            u.flags.contains(BlobFlags::TOUCHES_LEFT) && u.flags.contains(BlobFlags::TOUCHES_TOP)
        );
        let (sq, after) = out[1];
        assert_eq!((sq.moments.m00, after), (4, 6));
        assert!(
            sq.flags.contains(BlobFlags::TOUCHES_RIGHT)
                && sq.flags.contains(BlobFlags::TOUCHES_BOTTOM)
        );
    }

    #[test]
    fn diagonal_neighbours_are_connected() {
        let mut fe = FrontEnd::<64, 8>::new(cfg(6, 3)).unwrap();
        let (_, n, _) = run(&mut fe, &["#.....", ".#....", "..#..#"]);
        assert_eq!(n, 2);
    }

    #[test]
    fn label_table_overflow_is_counted_and_marks_incomplete() {
        let mut fe = FrontEnd::<64, 2>::new(cfg(12, 3)).unwrap();
        // Three blobs open at once on row 0; the third finds no label. Row 1 joins it to the second.
        let (out, n, s) = run(&mut fe, &["#.#.#.......", "#..##.......", "............"]);
        assert_eq!((s.blobs_dropped, s.runs_dropped), (1, 1));
        assert_eq!(n, 2);
        assert!(!out[0].0.flags.contains(BlobFlags::INCOMPLETE));
        assert_eq!(out[0].0.moments.m00, 2);
        assert!(out[1].0.flags.contains(BlobFlags::INCOMPLETE));
        assert_eq!(
            out[1].0.moments.m00, 3,
            "the dropped pixel is missing, nothing else"
        );
    }

    #[test]
    fn bad_input_is_refused_or_counted_never_panics() {
        let mut fe = FrontEnd::<64, 8>::new(cfg(4, 2)).unwrap();
        let sink = &mut |_b: Blob| {};
        assert_eq!(fe.push_row(&[BG; 4], sink), Err(RowError::NoFrame));
        assert_eq!(fe.end_frame(sink).flags, FrameSummary::NOT_STARTED);
        fe.begin_frame(1);
        assert_eq!(
            fe.push_row(&[BG; 5], sink),
            Err(RowError::WrongWidth {
                expected: 4,
                got: 5
            })
        );
        fe.push_row(&[FG, 2000, u16::MAX, BG], sink).unwrap();
        fe.begin_frame(2); // previous frame abandoned with one open blob
        fe.push_row(&[FG; 4], sink).unwrap();
        fe.push_row(&[FG; 4], sink).unwrap();
        assert_eq!(fe.push_row(&[FG; 4], sink), Err(RowError::TooManyRows));
        let s = fe.end_frame(sink);
        assert_eq!(s.abandoned_blobs, 1);
        let want = FrameSummary::ABANDONED_PREVIOUS | FrameSummary::EXTRA_ROWS;
        // All pixels alike: no new threshold either.
        assert_eq!(s.flags, want | FrameSummary::NO_NEW_THRESHOLD);
        assert_eq!((s.rows, s.rejected_rows, s.blobs), (2, 1, 1));
        fe.begin_frame(3);
        fe.push_row(&[FG, 2000, u16::MAX, BG], sink).unwrap();
        let s = fe.end_frame(sink);
        assert_eq!(s.bad_pixels, 2);
        assert_eq!(s.flags & FrameSummary::BAD_PIXELS, FrameSummary::BAD_PIXELS);
        assert_eq!(s.flags & FrameSummary::TRUNCATED, FrameSummary::TRUNCATED);
        assert!(FrontEnd::<64, 8>::new(cfg(65, 2)).is_err());
        assert!(FrontEnd::<64, 0>::new(cfg(8, 2)).is_err());
        assert!(
            FrontEnd::<64, 8>::new(FrontEndConfig {
                bit_depth: 17,
                ..cfg(8, 2)
            })
            .is_err()
        );
    }

    #[test]
    fn bootstrap_then_threshold_of_previous_frame_with_auto_polarity() {
        let c = FrontEndConfig {
            first_threshold: None,
            ..cfg(8, 4)
        };
        let mut fe = FrontEnd::<64, 8>::new(c).unwrap();
        let pic = ["........", ".##.....", ".##.....", "........"];
        let (_, n, s) = run(&mut fe, &pic);
        assert_eq!((n, s.flags), (0, FrameSummary::BOOTSTRAP));
        assert_eq!(s.next_threshold, Some((500, Polarity::DarkOnBright)));
        let (out, n, s) = run(&mut fe, &pic);
        assert_eq!((n, s.threshold, s.flags), (1, 500, 0));
        assert_eq!(out[0].0.moments.m00, 4);
        // Inverted picture: the minority is now bright, found from the histogram of frame 2.
        let mut fe = FrontEnd::<64, 8>::new(c).unwrap();
        let inv = ["########", "#..#####", "#..#####", "########"];
        let (_, n, s) = run(&mut fe, &inv);
        assert_eq!(
            (n, s.next_threshold),
            (0, Some((500, Polarity::BrightOnDark)))
        );
        let (_, n, s) = run(&mut fe, &inv);
        assert_eq!((n, s.polarity), (1, Polarity::BrightOnDark));
    }

    /// What a hardware front end sends for a frame at threshold `t`: the runs of each row and the
    /// histogram (pixels above the bit depth clamped and counted), straight from the pixels.
    fn runs_of_frame(
        rows: &[std::vec::Vec<u16>],
        active: Option<(u16, Polarity)>,
        max_value: u16,
    ) -> (
        std::vec::Vec<PixelRun>,
        [u32; crate::threshold::HIST_BINS],
        u32,
    ) {
        let mut runs = std::vec::Vec::new();
        let mut hist = [0u32; crate::threshold::HIST_BINS];
        let mut bad = 0;
        for (y, row) in rows.iter().enumerate() {
            let mut start = None;
            for (x, &v) in row.iter().chain([&u16::MAX]).enumerate() {
                let inside = x < row.len();
                let v = if inside {
                    bad += u32::from(v > max_value);
                    let v = v.min(max_value);
                    hist[usize::from(v)] += 1;
                    v
                } else {
                    0
                };
                let fg = inside
                    && match active {
                        Some((t, Polarity::DarkOnBright)) => v <= t,
                        Some((t, Polarity::BrightOnDark)) => v > t,
                        None => false,
                    };
                match (fg, start) {
                    (true, None) => start = Some(x as u16),
                    (false, Some(x0)) => {
                        runs.push(PixelRun {
                            row: y as u16,
                            x0,
                            x1: x as u16 - 1,
                        });
                        start = None;
                    }
                    _ => {}
                }
            }
        }
        (runs, hist, bad)
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]

        /// Frames fed as runs and a histogram give exactly what the same frames give as pixels:
        /// blobs, summaries and the thresholds they set, over several frames (so the runs follow
        /// the threshold the previous frame set), delivered in blocks of any number of rows.
        #[test]
        fn runs_give_what_the_pixels_give(
            frames in proptest::collection::vec(
                proptest::collection::vec(
                    proptest::collection::vec(
                        proptest::prop_oneof![3 => 850u16..950, 2 => 50u16..200, 1 => 1000u16..1100],
                        20,
                    ),
                    1..11,
                ),
                1..4,
            ),
            block in 1usize..6,
        ) {
            let c = FrontEndConfig {
                first_threshold: None,
                min_area: 2,
                min_contrast: 10,
                min_minority: 1,
                ..cfg(20, 10)
            };
            let mut pixels = FrontEnd::<64, 8>::new(c).unwrap();
            let mut runs = FrontEnd::<64, 8>::new(c).unwrap();
            for (k, rows) in frames.iter().enumerate() {
                let (mut want, mut got) = (std::vec::Vec::new(), std::vec::Vec::new());
                pixels.begin_frame(k as u32);
                for r in rows {
                    pixels.push_row(r, &mut |b| want.push(b)).unwrap();
                }
                let s_want = pixels.end_frame(&mut |b| want.push(b));
                let active = runs.next_threshold();
                runs.begin_frame(k as u32);
                let (list, hist, bad) = runs_of_frame(rows, active, c.max_value());
                let mut i = 0;
                while i < list.len() {
                    // Blocks of `block` rows' runs.
                    let first = list[i].row;
                    let n = list[i..]
                        .iter()
                        .take_while(|r| usize::from(r.row) < usize::from(first) + block)
                        .count();
                    runs.push_runs(&list[i..i + n], &mut |b| got.push(b)).unwrap();
                    i += n;
                }
                let s_got =
                    runs.end_frame_with_histogram(rows.len() as u16, &hist, bad, &mut |b| got.push(b));
                proptest::prop_assert_eq!(&got, &want);
                proptest::prop_assert_eq!(s_got, s_want);
            }
        }
    }

    #[test]
    fn bad_run_streams_are_refused_whole() {
        let mut fe = FrontEnd::<64, 8>::new(cfg(8, 4)).unwrap();
        let sink = &mut |_b: Blob| {};
        let run = |row, x0, x1| PixelRun { row, x0, x1 };
        assert_eq!(fe.push_runs(&[run(0, 0, 1)], sink), Err(RunError::NoFrame));
        fe.begin_frame(1);
        fe.push_runs(&[run(1, 0, 1), run(1, 3, 4)], sink).unwrap();
        let bad = [
            (
                std::vec![run(2, 0, 1), run(2, 1, 3)],
                RunError::Overlap { row: 2, x0: 1 },
            ),
            (
                std::vec![run(2, 0, 1), run(2, 2, 3)],
                RunError::Overlap { row: 2, x0: 2 },
            ),
            (
                std::vec![run(3, 0, 1), run(2, 4, 5)],
                RunError::OutOfOrder { row: 2, after: 3 },
            ),
            (
                std::vec![run(1, 6, 7)],
                RunError::OutOfOrder { row: 1, after: 1 },
            ),
            (
                std::vec![run(2, 6, 8)],
                RunError::BeyondWidth { row: 2, x1: 8 },
            ),
            (
                std::vec![run(2, 5, 4)],
                RunError::BeyondWidth { row: 2, x1: 4 },
            ),
            (std::vec![run(4, 0, 0)], RunError::BeyondHeight { row: 4 }),
        ];
        for (runs, err) in bad {
            assert_eq!(fe.push_runs(&runs, sink), Err(err));
        }
        // Nothing of the refused blocks was taken: the frame goes on from row 2.
        fe.push_runs(&[run(2, 0, 0)], sink).unwrap();
        let mut blobs = std::vec::Vec::new();
        let s = fe.end_frame_with_histogram(3, &[0; crate::threshold::HIST_BINS], 0, &mut |b| {
            blobs.push(b)
        });
        assert_eq!((s.rows, s.blobs), (3, 2));
        assert!(s.flags & FrameSummary::TRUNCATED != 0);
        // The run at x = 3..4 ended on row 2 (emitted then); the other, on the last row, now.
        let areas: std::vec::Vec<u64> = blobs.iter().map(|b| b.moments.m00).collect();
        assert_eq!(areas, [3]);
    }

    #[test]
    fn state_fits_the_paper_sensor_budget() {
        assert!(core::mem::size_of::<FrontEnd<384, 64>>() <= 16 * 1024);
    }

    /// A 16 x 16 frame of back-light noise (900 +- 24) with, optionally, a dark 3 x 3 particle.
    fn noisy_frame<const B: usize>(
        fe: &mut FrontEnd<64, B>,
        frame: u32,
        particle: Option<(usize, usize)>,
    ) -> ([Blob; 16], usize, FrameSummary) {
        let mut out = [Blob::default(); 16];
        let mut n = 0;
        let mut sink = |b: Blob| {
            if let Some(o) = out.get_mut(n) {
                *o = b;
            }
            n += 1;
        };
        fe.begin_frame(frame);
        for y in 0..16 {
            let mut row = [0u16; 16];
            for (x, px) in row.iter_mut().enumerate() {
                let noise = ((x * 7 + y * 13 + frame as usize * 5) % 49) as u16;
                *px = BG - 24 + noise;
                if particle.is_some_and(|(px0, py0)| {
                    (px0..px0 + 3).contains(&x) && (py0..py0 + 3).contains(&y)
                }) {
                    *px = FG;
                }
            }
            fe.push_row(&row, &mut sink).unwrap();
        }
        let s = fe.end_frame(&mut sink);
        (out, n, s)
    }

    #[test]
    fn a_blank_noisy_frame_holds_the_threshold_and_the_next_frame_is_unchanged() {
        let c = FrontEndConfig {
            min_area: 1,
            ..cfg(16, 16)
        };
        let mut direct = FrontEnd::<64, 32>::new(c).unwrap();
        let mut gapped = FrontEnd::<64, 32>::new(c).unwrap();
        let first = noisy_frame(&mut direct, 0, Some((4, 4)));
        assert_eq!(noisy_frame(&mut gapped, 0, Some((4, 4))).1, first.1);
        // Back-light alone: its iterative threshold cuts the noise, so it is not taken over.
        let (_, n, blank) = noisy_frame(&mut gapped, 1, None);
        assert_eq!(n, 0);
        assert!(blank.flags & FrameSummary::THRESHOLD_HELD != 0, "{blank:?}");
        assert_eq!(blank.next_threshold, first.2.next_threshold);
        let want = noisy_frame(&mut direct, 2, Some((9, 6)));
        let got = noisy_frame(&mut gapped, 2, Some((9, 6)));
        assert_eq!((want.1, got.1), (1, 1));
        assert_eq!(got.0, want.0);
        assert_eq!(got.2.threshold, want.2.threshold);
        // Without the hold rule the blank frame's threshold would sit inside the noise.
        let mut no_gate = FrontEnd::<64, 32>::new(FrontEndConfig {
            min_contrast: 0,
            min_minority: 0,
            ..c
        })
        .unwrap();
        noisy_frame(&mut no_gate, 0, Some((4, 4)));
        noisy_frame(&mut no_gate, 1, None);
        let (_, n, s) = noisy_frame(&mut no_gate, 2, Some((9, 6)));
        assert!(
            s.threshold > BG - 24 && n > 1,
            "{n} blobs at {}",
            s.threshold
        );
    }
}
