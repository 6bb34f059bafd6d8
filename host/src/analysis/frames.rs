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
use thiserror::Error;

use crate::analysis::rows::Units;
use crate::image::{FrameFormat, FrameSequence, GrayImage, ImageError};

/// Longest row the host analyser takes (the firmware's is the camera's 384).
pub const MAX_WIDTH: usize = 2048;
/// Blobs open at once in the labeller.
pub const MAX_OPEN_BLOBS: usize = 256;
/// Tracks (the paper's experiment has at most 50 particles in view).
pub const MAX_TRACKS: usize = 64;

/// The analyser `analyse frames` runs.
pub type HostAnalyser = Analyser<MAX_WIDTH, MAX_OPEN_BLOBS, MAX_TRACKS>;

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
}

fn analyser_error(e: AnalyserError) -> FramesError {
    FramesError::Option(format!("the analyser refuses the configuration: {e}"))
}

/// Analyse the frames of `paths` (folders sorted by name, files, multi-page TIFFs), handing every
/// record to `sink` and calling `progress(frames_done, frames_total_if_known)` after each frame.
pub fn analyse_frames(
    paths: &[PathBuf],
    opts: &FramesOptions,
    sink: &mut impl FnMut(&Record),
    progress: &mut impl FnMut(u64, Option<u64>),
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
    let total = seq.len_hint();
    let mut img = GrayImage::new(0, 0, 0);
    let mut analyser: Option<Box<HostAnalyser>> = None;
    while let Some(info) = seq.next_into(&mut img)? {
        let a = match &mut analyser {
            Some(a) => a,
            None => {
                let format = img.format();
                if format.width as usize > MAX_WIDTH {
                    return Err(FramesError::Format {
                        path: info.path.display().to_string(),
                        format,
                        what: format!("rows longer than {MAX_WIDTH} px"),
                    });
                }
                let cfg = opts.analyser_config(format)?;
                analyser.insert(Box::new(HostAnalyser::new(cfg).map_err(analyser_error)?))
            }
        };
        let frame = u32::try_from(info.index).map_err(|_| FramesError::TooManyFrames)?;
        a.begin_frame(frame);
        for (y, row) in img.rows().enumerate() {
            a.push_row(row, sink).map_err(|e| FramesError::Row {
                path: info.path.display().to_string(),
                frame: info.index,
                row: y,
                what: e.to_string(),
            })?;
        }
        a.end_frame(sink);
        progress(info.index + 1, total);
    }
    let substrate = analyser.as_mut().and_then(|a| {
        a.finish(sink);
        a.substrate_y_q8().map(|y| i64::from(y) / 256)
    });
    Ok(FramesRun {
        frames: seq.frames_read(),
        format: seq.format(),
        files: seq.files().len(),
        substrate_y_px: substrate,
        depth_source: seq.depth_source().to_string(),
    })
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
