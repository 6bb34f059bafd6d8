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
use crate::frontend::{
    ConfigError, FrameSummary, FrontEnd, FrontEndConfig, PixelRun, RowError, RunError,
};
use crate::impact::{ImpactAnalyser, ImpactConfig, ImpactConfigError};
use crate::record::{FrameRecord, Record, TrackPoint};
use crate::threshold::HIST_BINS;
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
    /// The paper's camera and analysis (Table 1, Sections 2.3-2.4), track points on.
    pub fn jiang2019() -> Self {
        Self {
            frontend: FrontEndConfig::jiang2019(),
            tracker: TrackerConfig::jiang2019(),
            impact: ImpactConfig::jiang2019(),
            track_points: true,
        }
    }
}

impl Default for AnalyserConfig {
    fn default() -> Self {
        Self::jiang2019()
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum AnalyserError {
    FrontEnd(ConfigError),
    Impact(ImpactConfigError),
}

/// The text names the part of the configuration and gives the inner error's text (so
/// [`core::error::Error::source`] is `None`: printing the chain would repeat it).
impl core::fmt::Display for AnalyserError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::FrontEnd(e) => write!(f, "invalid front-end configuration: {e}"),
            Self::Impact(e) => write!(f, "invalid impact configuration: {e}"),
        }
    }
}

impl core::error::Error for AnalyserError {}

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

/// Rows of at most `W` pixels, at most `B` open blobs, at most `T` (at most 4094) tracks and `T` blobs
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

    /// The blobs of the open (or the last ended) frame that went to the tracker, in the order the
    /// front end emitted them: every blob of the frame unless its `blobs_unprocessed` is non-zero.
    pub fn observations(&self) -> &[Observation] {
        &self.blobs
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

    /// Feed a block of runs from a hardware front end ([`FrontEnd::push_runs`]) instead of rows.
    pub fn push_runs(
        &mut self,
        runs: &[PixelRun],
        _sink: &mut impl FnMut(&Record),
    ) -> Result<(), RunError> {
        let (blobs, unprocessed, o) = (&mut self.blobs, &mut self.unprocessed, self.origin_q8);
        self.frontend.push_runs(runs, &mut |b| {
            if blobs.push(to_observation(&b, o)).is_err() {
                *unprocessed = unprocessed.saturating_add(1);
            }
        })
    }

    /// End a frame fed with runs, with the hardware front end's row count, histogram and bad
    /// pixels ([`FrontEnd::end_frame_with_histogram`]); otherwise as [`Analyser::end_frame`].
    pub fn end_frame_with_histogram(
        &mut self,
        rows: u16,
        bins: &[u32; HIST_BINS],
        bad_pixels: u32,
        sink: &mut impl FnMut(&Record),
    ) -> FrameRecord {
        let (blobs, unprocessed, o) = (&mut self.blobs, &mut self.unprocessed, self.origin_q8);
        let summary = self
            .frontend
            .end_frame_with_histogram(rows, bins, bad_pixels, &mut |b| {
                if blobs.push(to_observation(&b, o)).is_err() {
                    *unprocessed = unprocessed.saturating_add(1);
                }
            });
        self.after_front_end(&summary, sink)
    }

    /// End the frame: track, analyse, emit the frame's records; returns its frame record.
    pub fn end_frame(&mut self, sink: &mut impl FnMut(&Record)) -> FrameRecord {
        let (blobs, unprocessed, o) = (&mut self.blobs, &mut self.unprocessed, self.origin_q8);
        let summary = self.frontend.end_frame(&mut |b| {
            if blobs.push(to_observation(&b, o)).is_err() {
                *unprocessed = unprocessed.saturating_add(1);
            }
        });
        self.after_front_end(&summary, sink)
    }

    /// The frame's blobs are in: track, analyse impacts, emit the records.
    fn after_front_end(
        &mut self,
        summary: &FrameSummary,
        sink: &mut impl FnMut(&Record),
    ) -> FrameRecord {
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
        let rec = frame_record(summary, &stats, self.unprocessed, impacts);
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
mod tests {
    //! End to end on rendered frames: rows -> records -> wire -> records.

    use std::vec::Vec;

    use super::*;
    use crate::impact::chosen;
    use crate::record::{Decoder, Estimator, ImpactRecord, MAX_ENCODED_LEN, encode};

    const G: f64 = 730.0 / 65536.0;
    const SIDE: usize = 192;

    /// An elliptical dark particle (semi-axes 5 and 3.6 px: aspect 1.39, ~57 px) on a bright field.
    #[derive(Clone, Copy)]
    struct Particle {
        x: f64,
        y: f64,
        theta_deg: f64,
    }

    fn render(ps: &[Particle]) -> Vec<[u16; SIDE]> {
        let mut img = std::vec![[900u16; SIDE]; SIDE];
        for p in ps {
            let (s, c) = p.theta_deg.to_radians().sin_cos();
            for (y, row) in img.iter_mut().enumerate() {
                let dy = y as f64 - p.y;
                if dy.abs() > 6.0 {
                    continue;
                }
                for (x, px) in row.iter_mut().enumerate() {
                    let dx = x as f64 - p.x;
                    let (u, v) = (dx * c + dy * s, -dx * s + dy * c);
                    if (u / 5.0).powi(2) + (v / 3.6).powi(2) <= 1.0 {
                        *px = 100;
                    }
                }
            }
        }
        img
    }

    /// Particle A: falls at 3.6 px/frame, impacts at frame 60.4 on y = 170, rebounds with
    /// (0.9, -1.5) px/frame and 18 deg/frame (250 rev/s). Particle B falls through and leaves.
    fn scene(k: u32) -> Vec<Particle> {
        let s = f64::from(k) - 60.4;
        let (vx, vy, spin) = if s <= 0.0 {
            (0.2, 3.6, 0.0)
        } else {
            (0.9, -1.5, 18.0)
        };
        let a = Particle {
            x: 60.0 + vx * s,
            y: 170.0 + vy * s + 0.5 * G * s * s,
            theta_deg: 20.0 + spin * s,
        };
        let b = Particle {
            x: 140.0,
            y: -20.0 + 3.0 * f64::from(k),
            theta_deg: -30.0,
        };
        std::vec![a, b]
            .into_iter()
            .filter(|p| p.y > -8.0 && p.y < SIDE as f64 + 8.0)
            .collect()
    }

    fn config(estimator: Estimator) -> AnalyserConfig {
        let mut cfg = AnalyserConfig::jiang2019();
        cfg.frontend.width = SIDE as u16;
        cfg.frontend.height = SIDE as u16;
        cfg.impact.estimator = estimator;
        cfg
    }

    fn run(estimator: Estimator) -> Vec<Record> {
        let mut an = Analyser::<384, 64, 64>::new(config(estimator)).unwrap();
        let mut out = Vec::new();
        for k in 0..120 {
            an.begin_frame(k);
            for row in render(&scene(k)) {
                an.push_row(&row, &mut |r| out.push(*r)).unwrap();
            }
            let f = an.end_frame(&mut |r| out.push(*r));
            assert_eq!(f.frame, k);
        }
        an.finish(&mut |r| out.push(*r));
        out
    }

    fn impacts(records: &[Record]) -> Vec<ImpactRecord> {
        records
            .iter()
            .filter_map(|r| match r {
                Record::Impact(i) => Some(*i),
                _ => None,
            })
            .collect()
    }

    /// What the estimator gives on the exact trajectory of particle A (impact frame `k`).
    fn expected(estimator: Estimator, k: i32) -> (f64, f64) {
        let pos = |k: i32| {
            let s = f64::from(k) - 60.4;
            let (vx, vy) = if s <= 0.0 { (0.2, 3.6) } else { (0.9, -1.5) };
            (vx * s, vy * s + 0.5 * G * s * s)
        };
        let mean = |a: i32, b: i32| {
            let (p, q) = (pos(a), pos(b));
            ((q.0 - p.0) / 25.0, (q.1 - p.1) / 25.0)
        };
        // Gravity only: each fit is exact; it gives its own curve's velocity at the impact frame.
        let s = f64::from(k) - 60.4;
        let (v1, v2) = match estimator {
            Estimator::WindowMean => (mean(k - 26, k - 1), mean(k + 1, k + 26)),
            Estimator::Fit => ((0.2, 3.6 + G * s), (0.9, -1.5 + G * s)),
        };
        (v2.0.hypot(v2.1) / v1.0.hypot(v1.1), v2.1.abs() / v1.1.abs())
    }

    #[test]
    fn rendered_impact_gives_e_en_and_spin() {
        for estimator in [Estimator::WindowMean, Estimator::Fit] {
            let recs = run(estimator);
            let frames = recs
                .iter()
                .filter(|r| matches!(r, Record::Frame(_)))
                .count();
            assert_eq!(frames, 120);
            let imp = impacts(&recs);
            assert_eq!(imp.len(), 1, "{imp:?}");
            let r = imp[0];
            // The frame of largest y: 61 (y 169.1) rather than 60 (168.6).
            assert_eq!(r.impact_frame, 61);
            assert!(r.reject.is_qualified(), "{:?} {r:?}", r.reject);
            let (e, en) = expected(estimator, 61);
            let got_e = f64::from(r.e_q16) / 65536.0;
            let got_en = f64::from(r.en_q16) / 65536.0;
            assert!((got_e - e).abs() < 0.01, "{estimator:?} e {got_e} vs {e}");
            assert!(
                (got_en - en).abs() < 0.01,
                "{estimator:?} en {got_en} vs {en}"
            );
            let rev_s = f64::from(r.omega2_q8) / 256e3 * 5000.0 / 360.0;
            assert!((rev_s - 250.0).abs() < 15.0, "{rev_s}");
            assert!(f64::from(r.area_cv_q16) / 65536.0 < 0.05);
            assert!(chosen(&r).v1y_q16 > 0 && chosen(&r).v2y_q16 < 0);
            // Particle B's track and A's: two tracks, points for both.
            let mut ids: Vec<u32> = recs
                .iter()
                .filter_map(|r| match r {
                    Record::TrackPoint(p) => Some(p.track),
                    _ => None,
                })
                .collect();
            ids.dedup();
            ids.sort_unstable();
            ids.dedup();
            assert_eq!(ids.len(), 2, "{ids:?}");
            // B enters at the top: its first point touches the border, later ones do not.
            let b: Vec<&TrackPoint> = recs
                .iter()
                .filter_map(|r| match r {
                    Record::TrackPoint(p) if p.cx_q8 > 120 * 256 => Some(p),
                    _ => None,
                })
                .collect();
            assert!(b[0].flags & crate::blob::BlobFlags::TOUCHES_TOP != 0);
            assert!(b.iter().any(|p| p.flags == 0));
            assert!(b.iter().all(|p| p.track == b[0].track), "one track for B");
        }
    }

    #[test]
    fn records_survive_the_wire() {
        let recs = run(Estimator::WindowMean);
        let mut bytes = Vec::new();
        let mut buf = [0u8; MAX_ENCODED_LEN];
        for r in &recs {
            let n = encode(r, &mut buf).unwrap();
            bytes.extend_from_slice(&buf[..n]);
        }
        let mut d = Decoder::new();
        let mut back = Vec::new();
        d.feed(&bytes, &mut |r| back.push(r));
        assert_eq!(back, recs);
        assert_eq!(d.finish().dropped_frames, 0);
    }

    #[test]
    fn analyser_fits_64_kib() {
        let size = core::mem::size_of::<Analyser<384, 64, 64>>();
        std::println!("size_of::<Analyser<384, 64, 64>>() = {size} bytes");
        std::println!(
            "front end {}, tracker {}, impact {}, blobs {}",
            core::mem::size_of::<FrontEnd<384, 64>>(),
            core::mem::size_of::<Tracker<64>>(),
            core::mem::size_of::<ImpactAnalyser<64>>(),
            core::mem::size_of::<heapless::Vec<Observation, 64>>()
        );
        assert!(size <= 64 * 1024, "{size}");
    }

    #[test]
    fn bad_config_is_an_error() {
        let mut cfg = config(Estimator::Fit);
        cfg.frontend.width = 500;
        assert_eq!(
            Analyser::<384, 64, 64>::new(cfg).err(),
            Some(AnalyserError::FrontEnd(ConfigError::Width))
        );
        let mut cfg = config(Estimator::Fit);
        cfg.impact.window = 1;
        assert!(matches!(
            Analyser::<384, 64, 64>::new(cfg),
            Err(AnalyserError::Impact(_))
        ));
    }

    /// A window that follows particle A through its impact (a moving region of interest) gives the
    /// track points and the impact record of the full frame, in sensor coordinates.
    #[test]
    fn moving_window_gives_the_full_frame_records() {
        const WIN: usize = 40;
        let only_a = |k: u32| {
            scene(k)
                .into_iter()
                .filter(|p| p.x < 120.0)
                .collect::<Vec<_>>()
        };
        let mut cfg = config(Estimator::WindowMean);
        // The histogram of a window differs from the frame's: fix the threshold for both.
        cfg.frontend.first_threshold = Some(500);
        cfg.frontend.polarity =
            crate::threshold::PolarityMode::Fixed(crate::threshold::Polarity::DarkOnBright);
        cfg.frontend.min_contrast = u16::MAX;
        let mut full = Analyser::<384, 64, 64>::new(cfg).unwrap();
        cfg.frontend.width = WIN as u16;
        cfg.frontend.height = WIN as u16;
        let mut win = Analyser::<384, 64, 64>::new(cfg).unwrap();
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for k in 0..120 {
            let img = render(&only_a(k));
            full.begin_frame(k);
            for row in &img {
                full.push_row(row, &mut |r| a.push(*r)).unwrap();
            }
            full.end_frame(&mut |r| a.push(*r));
            // Centred on the particle, inside the image.
            let (x, y) = only_a(k)
                .first()
                .map_or((0, 0), |p| (p.x as i32, p.y as i32));
            let x0 = (x - WIN as i32 / 2).clamp(0, (SIDE - WIN) as i32);
            let y0 = (y - WIN as i32 / 2).clamp(0, (SIDE - WIN) as i32);
            win.begin_window(k, x0, y0);
            for row in &img[y0 as usize..y0 as usize + WIN] {
                win.push_row(&row[x0 as usize..x0 as usize + WIN], &mut |r| b.push(*r))
                    .unwrap();
            }
            win.end_frame(&mut |r| b.push(*r));
        }
        full.finish(&mut |r| a.push(*r));
        win.finish(&mut |r| b.push(*r));
        let points = |v: &[Record]| {
            v.iter()
                .filter_map(|r| match r {
                    Record::TrackPoint(p) => Some((p.frame, p.cx_q8, p.cy_q8, p.area)),
                    _ => None,
                })
                .collect::<Vec<_>>()
        };
        let pa = points(&a);
        assert!(pa.len() > 100, "{}", pa.len());
        assert_eq!(pa, points(&b));
        let (ia, ib) = (impacts(&a), impacts(&b));
        assert_eq!(ia.len(), 1);
        assert_eq!(ia, ib);
    }
}
