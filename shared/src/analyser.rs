//! The whole on-line analyser: front end + tracker + impact analysis, rows in, records out.
//! Firmware and `analyse frames` run exactly this.
//!
//! Per frame: `begin_frame(k)`, `push_row` for every row, `end_frame`. At `end_frame` the frame's
//! blobs go to the tracker and the records of the frame come out in this order: track points
//! (if enabled), impact records that became complete, and last the frame's [`FrameRecord`].
//! At the end of a sequence `finish` ends every track and emits the impacts still open.
//!
//! A frame may be a window of the sensor that moves from frame to frame (a region-of-interest
//! readout following one particle): `begin_window` gives its top-left pixel's sensor position, and
//! blob centroids, tracks and impacts are then in sensor pixels, as if the whole frame had been
//! read. The window's size is the configured width and height; its histogram sets the threshold.
//!
//! State for 384-pixel rows, 64 open blobs and 64 tracks: see `size_of` in the tests
//! (`analyser_fits_64_kib`); it prints the figure.

use heapless::Vec;

use crate::blob::Blob;
use crate::frontend::{ConfigError, FrameSummary, FrontEnd, FrontEndConfig, RowError};
use crate::impact::{ImpactAnalyser, ImpactConfig, ImpactConfigError};
use crate::record::{FrameRecord, Record, TrackPoint};
use crate::track::{Observation, StepStats, TrackEvent, Tracker, TrackerConfig};

/// Everything the analyser is configured with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct AnalyserConfig {
    pub frontend: FrontEndConfig,
    pub tracker: TrackerConfig,
    pub impact: ImpactConfig,
    /// Emit a [`TrackPoint`] per measured track point (for `tracks.csv`); impacts and frame
    /// records are always emitted.
    pub track_points: bool,
}

impl AnalyserConfig {
    /// The seed's camera and analysis (Table 1, Sections 2.3-2.4), track points on.
    pub fn seed_camera() -> Self {
        Self {
            frontend: FrontEndConfig::seed_camera(),
            tracker: TrackerConfig::seed_camera(),
            impact: ImpactConfig::seed(),
            track_points: true,
        }
    }
}

impl Default for AnalyserConfig {
    fn default() -> Self {
        Self::seed_camera()
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum AnalyserError {
    FrontEnd(ConfigError),
    Impact(ImpactConfigError),
}

impl From<ConfigError> for AnalyserError {
    fn from(e: ConfigError) -> Self {
        Self::FrontEnd(e)
    }
}

impl From<ImpactConfigError> for AnalyserError {
    fn from(e: ImpactConfigError) -> Self {
        Self::Impact(e)
    }
}

/// Rows of at most `W` pixels, at most `B` open blobs, at most `T` (< 255) tracks and `T` blobs
/// per frame handed to the tracker (more are counted in `FrameRecord::blobs_unprocessed`).
#[derive(Debug)]
pub struct Analyser<const W: usize, const B: usize, const T: usize> {
    frontend: FrontEnd<W, B>,
    tracker: Tracker<T>,
    impact: ImpactAnalyser<T>,
    blobs: Vec<Observation, T>,
    unprocessed: u32,
    track_points: bool,
    /// Sensor position of the open frame's top-left pixel (1/256 px).
    origin_q8: (i32, i32),
}

fn to_observation(b: &Blob, origin_q8: (i32, i32)) -> Observation {
    let mut features = b.features();
    features.cx_q8 = features.cx_q8.saturating_add(origin_q8.0);
    features.cy_q8 = features.cy_q8.saturating_add(origin_q8.1);
    Observation {
        features,
        flags: b.flags,
    }
}

fn sat16(v: u32) -> u16 {
    u16::try_from(v).unwrap_or(u16::MAX)
}

impl<const W: usize, const B: usize, const T: usize> Analyser<W, B, T> {
    pub fn new(cfg: AnalyserConfig) -> Result<Self, AnalyserError> {
        Ok(Self {
            frontend: FrontEnd::new(cfg.frontend)?,
            tracker: Tracker::new(cfg.tracker),
            impact: ImpactAnalyser::new(cfg.impact)?,
            blobs: Vec::new(),
            unprocessed: 0,
            track_points: cfg.track_points,
            origin_q8: (0, 0),
        })
    }

    pub fn frontend(&self) -> &FrontEnd<W, B> {
        &self.frontend
    }

    /// The substrate line in use (1/256 px; None while `Auto` has seen no turning point).
    pub fn substrate_y_q8(&self) -> Option<i32> {
        self.impact.substrate_y_q8()
    }

    /// Start frame `frame` (frame numbers must increase; gaps are frames without data).
    pub fn begin_frame(&mut self, frame: u32) {
        self.begin_window(frame, 0, 0);
    }

    /// Start frame `frame` of a window whose top-left pixel is sensor pixel (`x0`, `y0`).
    pub fn begin_window(&mut self, frame: u32, x0: i32, y0: i32) {
        self.origin_q8 = (x0.saturating_mul(256), y0.saturating_mul(256));
        self.blobs.clear();
        self.unprocessed = 0;
        self.frontend.begin_frame(frame);
    }

    /// Feed the next row. Blobs are collected for `end_frame`; no record is emitted before it
    /// (the sink is part of the signature so that a deployment may stream earlier in future).
    pub fn push_row(
        &mut self,
        row: &[u16],
        _sink: &mut impl FnMut(&Record),
    ) -> Result<(), RowError> {
        let (blobs, unprocessed, o) = (&mut self.blobs, &mut self.unprocessed, self.origin_q8);
        self.frontend.push_row(row, &mut |b| {
            if blobs.push(to_observation(&b, o)).is_err() {
                *unprocessed = unprocessed.saturating_add(1);
            }
        })
    }

    /// End the frame: track, analyse, emit the frame's records; returns its frame record.
    pub fn end_frame(&mut self, sink: &mut impl FnMut(&Record)) -> FrameRecord {
        let (blobs, unprocessed, o) = (&mut self.blobs, &mut self.unprocessed, self.origin_q8);
        let summary = self.frontend.end_frame(&mut |b| {
            if blobs.push(to_observation(&b, o)).is_err() {
                *unprocessed = unprocessed.saturating_add(1);
            }
        });
        let mut impacts = 0u16;
        let (impact, track_points) = (&mut self.impact, self.track_points);
        let stats = self.tracker.step(summary.frame, &self.blobs, &mut |e| {
            if track_points && let TrackEvent::Point { id, frame, obs, .. } = e {
                let f = obs.features;
                sink(&Record::TrackPoint(TrackPoint {
                    track: id,
                    frame,
                    cx_q8: f.cx_q8,
                    cy_q8: f.cy_q8,
                    area: f.area,
                    aspect_q16: f.aspect_q16,
                    orientation_mdeg: f.orientation_mdeg,
                    flags: obs.flags.0,
                }));
            }
            let n = impact.on_event(&e, &mut |r| sink(&Record::Impact(*r)));
            impacts = impacts.saturating_add(n);
        });
        let rec = frame_record(&summary, &stats, self.unprocessed, impacts);
        sink(&Record::Frame(rec));
        rec
    }

    /// End of the sequence: every track ends and every open impact is emitted. Returns how many
    /// impact records this emitted.
    pub fn finish(&mut self, sink: &mut impl FnMut(&Record)) -> u16 {
        let mut n = 0u16;
        let impact = &mut self.impact;
        self.tracker.finish(&mut |e| {
            n = n.saturating_add(impact.on_event(&e, &mut |r| sink(&Record::Impact(*r))));
        });
        n.saturating_add(impact.finish(&mut |r| sink(&Record::Impact(*r))))
    }
}

fn frame_record(s: &FrameSummary, t: &StepStats, unprocessed: u32, impacts: u16) -> FrameRecord {
    FrameRecord {
        frame: s.frame,
        threshold: s.threshold,
        polarity: u8::from(s.polarity),
        flags: s.flags,
        rows: s.rows,
        blobs: sat16(s.blobs),
        runs_dropped: s.runs_dropped,
        blobs_dropped: s.blobs_dropped,
        tracks_live: t.live,
        births: t.births,
        deaths: t.deaths,
        births_dropped: t.births_dropped,
        ambiguous: t.ambiguous,
        merges: t.merges,
        group_overflow: t.group_overflow,
        impacts,
        blobs_unprocessed: unprocessed.saturating_add(t.blobs_unprocessed),
        bad_pixels: s.bad_pixels,
        rejected_rows: sat16(s.rejected_rows),
        abandoned_blobs: sat16(s.abandoned_blobs),
        // Filled in by a sender with a link of its own (the firmware).
        link_dropped: [0; 3],
    }
}

#[cfg(test)]
#[path = "../unit_tests/analyser.rs"]
mod tests;
