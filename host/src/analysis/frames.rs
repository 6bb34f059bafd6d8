//! `analyse frames`: recorded frames through the very analyser the firmware runs
//! ([`rebound_shared::analyser::Analyser`]), row by row, frame by frame.
//!
//! The options are in the user's units (px, fractions, rev/s) and become the shared analyser's
//! fixed-point configuration here; their defaults are the shared crate's seed values, converted,
//! so each default is defined once.

use std::path::PathBuf;

use rebound_shared::analyser::{Analyser, AnalyserConfig, AnalyserError};
use rebound_shared::impact::Substrate;
use rebound_shared::record::{Estimator, Record};
use rebound_shared::threshold::PolarityMode;
use rebound_shared::track::Observation;
use thiserror::Error;

use crate::analysis::rows::Units;
use crate::image::{FrameFormat, FrameSequence, GrayImage, ImageError};

/// Longest row `analyse frames` takes; wider frames are refused with this limit.
pub const MAX_WIDTH: usize = 4096;
/// Expected particles per frame when the user gives none: one per 48 x 48 px (64 on the paper's
/// 384 x 384 sensor, the firmware's track capacity).
pub const PX_PER_EXPECTED_PARTICLE: u64 = 48 * 48;

/// Sensor capacities: longest row, open blobs, tracks (the paper's experiment has at most 50
/// particles in view).
const SENSOR: (usize, usize, usize) = (2048, 256, 64);
/// Crowd capacities (PTV recordings): longest row, open blobs, tracks and blobs per frame.
const CROWD: (usize, usize, usize) = (MAX_WIDTH, 4096, 2048);

/// The analyser for sensor-sized frames ([`Capacity::Sensor`]). What the camera model runs too.
pub type HostAnalyser = Analyser<{ SENSOR.0 }, { SENSOR.1 }, { SENSOR.2 }>;
/// The analyser for large, crowded frames ([`Capacity::Crowd`]).
pub type CrowdAnalyser = Analyser<{ CROWD.0 }, { CROWD.1 }, { CROWD.2 }>;

/// The capacities `analyse frames` runs the analyser with, picked per recording.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Capacity {
    /// [`HostAnalyser`].
    Sensor,
    /// [`CrowdAnalyser`].
    Crowd,
}

impl Capacity {
    /// Longest row, open blobs, tracks (= blobs handed to the tracker per frame).
    pub const fn limits(self) -> (usize, usize, usize) {
        match self {
            Self::Sensor => SENSOR,
            Self::Crowd => CROWD,
        }
    }

    pub const fn name(self) -> &'static str {
        match self {
            Self::Sensor => "sensor",
            Self::Crowd => "crowd",
        }
    }

    /// The smallest capacity whose rows hold `width` and whose tracks hold `particles` per frame
    /// (`None`: one per [`PX_PER_EXPECTED_PARTICLE`] of the frame); `None` if the rows are longer
    /// than [`MAX_WIDTH`].
    pub fn for_frames(width: u32, height: u32, particles: Option<u32>) -> Option<Self> {
        let expected = particles.map_or(
            u64::from(width) * u64::from(height) / PX_PER_EXPECTED_PARTICLE,
            u64::from,
        );
        [Self::Sensor, Self::Crowd]
            .into_iter()
            .find(|c| {
                let (w, _, t) = c.limits();
                width as usize <= w && expected <= t as u64
            })
            .or((width as usize <= MAX_WIDTH).then_some(Self::Crowd))
    }
}

impl std::fmt::Display for Capacity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (w, b, t) = self.limits();
        write!(
            f,
            "{} (rows up to {w} px, {b} open blobs, {t} tracks)",
            self.name()
        )
    }
}

/// What a user sets; [`FramesOptions::default`] is the paper's analysis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FramesOptions {
    pub units: Units,
    pub polarity: PolarityMode,
    /// Substrate line at this image y (px); `None`: the lowest turning point seen so far.
    pub substrate_y_px: Option<f64>,
    /// Frames averaged (or fitted) before and after the impact.
    pub window: u8,
    /// Frames next to the impact left out on each side.
    pub guard: u8,
    pub estimator: Estimator,
    /// Qualification: cv(area) and cv(aspect ratio) over the track below these fractions.
    pub area_cv_max: f64,
    pub aspect_cv_max: f64,
    /// Qualification: |net rotation rate| before impact at most this, rev/s.
    pub pre_spin_max_rev_s: f64,
    /// Smallest blob (px) that counts as a particle.
    pub min_area_px: u32,
    /// Emit track points (for tracks.csv).
    pub track_points: bool,
    /// Significant bits of the frames (`--bit-depth`); `None`: the PGM maxval, the PNG sBIT or
    /// TIFF MaxSampleValue when the pixels fit them, else from the data for 16-bit samples
    /// ([`crate::image::FrameSequence::set_bit_depth`]).
    pub bit_depth: Option<u8>,
    /// Expected particles per frame, for the choice of the analyser's capacities (`None`: from
    /// the frame size, [`PX_PER_EXPECTED_PARTICLE`]).
    pub particles: Option<u32>,
    /// The capacities to run with (`None`: [`Capacity::for_frames`]).
    pub capacity: Option<Capacity>,
}

impl Default for FramesOptions {
    fn default() -> Self {
        let seed = AnalyserConfig::jiang2019();
        let units = Units::default();
        Self {
            units,
            polarity: seed.frontend.polarity,
            substrate_y_px: match seed.impact.substrate {
                Substrate::Auto => None,
                Substrate::Line { y_q8 } => Some(f64::from(y_q8) / 256.0),
            },
            window: seed.impact.window,
            guard: seed.impact.guard,
            estimator: seed.impact.estimator,
            area_cv_max: f64::from(seed.impact.area_cv_max_q16) / 65536.0,
            aspect_cv_max: f64::from(seed.impact.aspect_cv_max_q16) / 65536.0,
            pre_spin_max_rev_s: units.rev_per_s(f64::from(seed.impact.pre_spin_max_q8)),
            min_area_px: seed.frontend.min_area,
            track_points: seed.track_points,
            bit_depth: None,
            particles: None,
            capacity: None,
        }
    }
}

#[derive(Debug, Error)]
pub enum FramesError {
    #[error(transparent)]
    Image(#[from] ImageError),
    #[error("invalid option: {0}")]
    Option(String),
    #[error("{path}: frames of {format} do not fit the analyser ({what})")]
    Format {
        path: String,
        format: FrameFormat,
        what: String,
    },
    #[error("{path}: frame {frame}, row {row}: {what}")]
    Row {
        path: String,
        frame: u64,
        row: usize,
        what: String,
    },
    #[error("more than {} frames", u32::MAX)]
    TooManyFrames,
}

/// A grey-level figure of the 10-bit seed camera at `bits` significant bits.
fn scale_to_depth(v10: u16, bits: u8) -> u16 {
    let v = u32::from(v10);
    let v = if bits >= 10 {
        v << (bits - 10).min(6)
    } else {
        v >> (10 - bits.max(1))
    };
    u16::try_from(v).unwrap_or(u16::MAX).max(1)
}

fn q(x: f64, scale: f64, what: &str) -> Result<u32, FramesError> {
    let v = (x * scale).round();
    if x.is_finite() && x >= 0.0 && v <= f64::from(u32::MAX) {
        Ok(v as u32)
    } else {
        Err(FramesError::Option(format!(
            "{what} = {x} is out of range: it must be >= 0 and, in the analyser's fixed point \
             (x {scale:e}), at most {}",
            u32::MAX
        )))
    }
}

impl FramesOptions {
    /// The shared analyser's configuration for frames of `format`.
    pub fn analyser_config(&self, format: FrameFormat) -> Result<AnalyserConfig, FramesError> {
        let u = &self.units;
        if !(u.frame_rate_hz.is_finite() && u.frame_rate_hz > 0.0) {
            return Err(FramesError::Option(format!(
                "frame rate {}",
                u.frame_rate_hz
            )));
        }
        if !(u.scale_px_per_mm.is_finite() && u.scale_px_per_mm > 0.0) {
            return Err(FramesError::Option(format!("scale {}", u.scale_px_per_mm)));
        }
        let mut cfg = AnalyserConfig::jiang2019();
        cfg.frontend.width = u16::try_from(format.width).unwrap_or(u16::MAX);
        cfg.frontend.height = u16::try_from(format.height).map_err(|_| {
            FramesError::Option(format!("frame height {} above 65535", format.height))
        })?;
        cfg.frontend.bit_depth = format.bit_depth;
        // The seed's contrast floor is 5 % of the 10-bit full scale; it stays 5 % of the full
        // scale at every depth (the threshold rule itself works in grey levels).
        cfg.frontend.min_contrast = scale_to_depth(cfg.frontend.min_contrast, format.bit_depth);
        cfg.frontend.polarity = self.polarity;
        cfg.frontend.min_area = self.min_area_px;
        cfg.tracker.gravity_q16 = u.gravity_q16();
        cfg.impact.window = self.window;
        cfg.impact.guard = self.guard;
        cfg.impact.estimator = self.estimator;
        cfg.impact.substrate = match self.substrate_y_px {
            None => Substrate::Auto,
            Some(y) if y.is_finite() && y.abs() < 1e6 => Substrate::Line {
                y_q8: (y * 256.0).round() as i32,
            },
            Some(y) => return Err(FramesError::Option(format!("substrate line y = {y}"))),
        };
        cfg.impact.area_cv_max_q16 = q(self.area_cv_max, 65536.0, "area cv limit")?;
        cfg.impact.aspect_cv_max_q16 = q(self.aspect_cv_max, 65536.0, "aspect cv limit")?;
        // rev/s -> 1/256 milli-degree per frame.
        let per_rev = 360.0 * 1000.0 * 256.0 / u.frame_rate_hz;
        cfg.impact.pre_spin_max_q8 = q(self.pre_spin_max_rev_s, per_rev, "pre-rotation limit")?;
        cfg.track_points = self.track_points;
        Ok(cfg)
    }
}

/// What a run saw besides its records.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FramesRun {
    pub frames: u64,
    pub format: Option<FrameFormat>,
    pub files: usize,
    /// The substrate line the analyser ended with (px).
    pub substrate_y_px: Option<i64>,
    /// How the significant bits were found ("from the data (...)", "given (--bit-depth)").
    pub depth_source: String,
    /// The capacities the analyser ran with (`None`: no frame was read).
    pub capacity: Option<Capacity>,
}

fn analyser_error(e: AnalyserError) -> FramesError {
    FramesError::Option(format!("the analyser refuses the configuration: {e}"))
}

/// Analyse the frames of `paths` (folders sorted by name, files, multi-page TIFFs), handing every
/// record to `sink` and calling `progress(frames_done, frames_total_if_known)` after each frame.
pub fn analyse_frames(
    paths: &[PathBuf],
    opts: &FramesOptions,
    sink: &mut (impl FnMut(&Record) + Send),
    progress: &mut (impl FnMut(u64, Option<u64>) + Send),
) -> Result<FramesRun, FramesError> {
    analyse_frames_with(paths, opts, sink, &mut |_, _| {}, progress)
}

/// [`analyse_frames`], also handing each frame's blobs (every blob the tracker was given, in the
/// order the front end emitted them) to `detections(frame, blobs)` after the frame's records.
pub fn analyse_frames_with(
    paths: &[PathBuf],
    opts: &FramesOptions,
    sink: &mut (impl FnMut(&Record) + Send),
    detections: &mut (impl FnMut(u32, &[Observation]) + Send),
    progress: &mut (impl FnMut(u64, Option<u64>) + Send),
) -> Result<FramesRun, FramesError> {
    if let Some(b) = opts.bit_depth
        && !(1..=16).contains(&b)
    {
        return Err(FramesError::Option(format!(
            "bit depth {b}: give 1..=16 significant bits"
        )));
    }
    let mut seq = FrameSequence::open(paths)?;
    seq.set_bit_depth(opts.bit_depth);
    let mut img = GrayImage::new(0, 0, 0);
    let Some(first) = seq.next_into(&mut img)? else {
        return Ok(FramesRun {
            frames: seq.frames_read(),
            format: seq.format(),
            files: seq.files().len(),
            substrate_y_px: None,
            depth_source: seq.depth_source().to_string(),
            capacity: None,
        });
    };
    let format = img.format();
    let capacity =
        match opts.capacity {
            Some(c) => c,
            None => Capacity::for_frames(format.width, format.height, opts.particles).ok_or_else(
                || FramesError::Format {
                    path: first.path.display().to_string(),
                    format,
                    what: format!("rows longer than {MAX_WIDTH} px, the widest frames analysed"),
                },
            )?,
        };
    if format.width as usize > capacity.limits().0 {
        return Err(FramesError::Format {
            path: first.path.display().to_string(),
            format,
            what: format!(
                "rows longer than {} px of the {} capacity",
                capacity.limits().0,
                capacity.name()
            ),
        });
    }
    let cfg = opts.analyser_config(format)?;
    let mut frames = Frames {
        seq: &mut seq,
        img: &mut img,
        first: Some((first.index, first.path)),
    };
    // The crowd analyser is megabytes: it is built and run on a thread of its own with room for
    // it on the stack (it stays there: a copy into a box cost page faults worth a frame).
    let substrate = std::thread::scope(|scope| {
        std::thread::Builder::new()
            .name("analyse frames".into())
            .stack_size(ANALYSER_STACK)
            .spawn_scoped(scope, || match capacity {
                Capacity::Sensor => run::<{ SENSOR.0 }, { SENSOR.1 }, { SENSOR.2 }>(
                    &mut frames,
                    cfg,
                    sink,
                    detections,
                    progress,
                ),
                Capacity::Crowd => run::<{ CROWD.0 }, { CROWD.1 }, { CROWD.2 }>(
                    &mut frames,
                    cfg,
                    sink,
                    detections,
                    progress,
                ),
            })
            .map_err(|e| FramesError::Option(format!("cannot start the analysis thread: {e}")))?
            .join()
            .unwrap_or_else(|p| std::panic::resume_unwind(p))
    })?;
    Ok(FramesRun {
        frames: seq.frames_read(),
        format: seq.format(),
        files: seq.files().len(),
        substrate_y_px: substrate,
        depth_source: seq.depth_source().to_string(),
        capacity: Some(capacity),
    })
}

/// Stack of the analysis thread: a few copies of the crowd analyser while it is built.
pub const ANALYSER_STACK: usize = 64 << 20;

/// The frames of a sequence, the first one already read (its format chose the capacities).
struct Frames<'a> {
    seq: &'a mut FrameSequence,
    img: &'a mut GrayImage,
    first: Option<(u64, PathBuf)>,
}

impl Frames<'_> {
    /// Index and file of the next frame, now in `img`.
    fn next(&mut self) -> Result<Option<(u64, PathBuf)>, FramesError> {
        match self.first.take() {
            Some(f) => Ok(Some(f)),
            None => Ok(self.seq.next_into(self.img)?.map(|i| (i.index, i.path))),
        }
    }
}

fn run<const W: usize, const B: usize, const T: usize>(
    frames: &mut Frames<'_>,
    cfg: AnalyserConfig,
    sink: &mut impl FnMut(&Record),
    detections: &mut impl FnMut(u32, &[Observation]),
    progress: &mut impl FnMut(u64, Option<u64>),
) -> Result<Option<i64>, FramesError> {
    let total = frames.seq.len_hint();
    let mut a = Analyser::<W, B, T>::new(cfg).map_err(analyser_error)?;
    while let Some((index, path)) = frames.next()? {
        let frame = u32::try_from(index).map_err(|_| FramesError::TooManyFrames)?;
        a.begin_frame(frame);
        for (y, row) in frames.img.rows().enumerate() {
            a.push_row(row, sink).map_err(|e| FramesError::Row {
                path: path.display().to_string(),
                frame: index,
                row: y,
                what: e.to_string(),
            })?;
        }
        a.end_frame(sink);
        detections(frame, a.observations());
        progress(index + 1, total);
    }
    a.finish(sink);
    Ok(a.substrate_y_q8().map(|y| i64::from(y) / 256))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_seed_values() {
        let o = FramesOptions::default();
        assert_eq!(o.window, 25);
        assert!((o.area_cv_max - 0.1).abs() < 1e-4 && (o.aspect_cv_max - 0.1).abs() < 1e-4);
        assert!(
            (o.pre_spin_max_rev_s - 50.0).abs() < 1e-9,
            "{}",
            o.pre_spin_max_rev_s
        );
        assert_eq!(o.substrate_y_px, None);
        // Converting back gives the shared analyser's defaults (the paper's camera) for the paper's frames.
        let cfg = o
            .analyser_config(FrameFormat {
                width: 384,
                height: 384,
                bit_depth: 10,
            })
            .unwrap();
        assert_eq!(cfg, AnalyserConfig::jiang2019());
    }

    #[test]
    fn bad_options_are_errors() {
        let f = FrameFormat {
            width: 8,
            height: 8,
            bit_depth: 16,
        };
        let bad = [
            FramesOptions {
                area_cv_max: -0.1,
                ..Default::default()
            },
            FramesOptions {
                pre_spin_max_rev_s: f64::NAN,
                ..Default::default()
            },
            FramesOptions {
                substrate_y_px: Some(f64::INFINITY),
                ..Default::default()
            },
            FramesOptions {
                units: Units {
                    frame_rate_hz: 0.0,
                    ..Units::default()
                },
                ..Default::default()
            },
        ];
        for o in bad {
            assert!(
                matches!(o.analyser_config(f), Err(FramesError::Option(_))),
                "{o:?}"
            );
        }
        let short = FramesOptions {
            window: 1,
            ..Default::default()
        };
        let cfg = short.analyser_config(f).unwrap();
        assert!(HostAnalyser::new(cfg).is_err());
    }
}
