//! The paper's experiment (Jiang et al. 2019, Table 1 and Section 2): the camera and the drop
//! set-up, defined once. Every default of this crate that names the camera or the set-up reads
//! [`JIANG2019`], the command line's included; a user changes them through options and files.
//! The shared analyser (`rebound_shared`, no_std) keeps its own integer copy of the same figures
//! (`AnalyserConfig::jiang2019()`); a test of `analysis::rows` checks that the two agree.

use serde::{Deserialize, Serialize};

pub use crate::dem::air::GRAVITY;

/// The camera and drop set-up of an experiment, in SI units apart from the image scale.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Experiment {
    /// Image scale (px/mm).
    pub scale_px_per_mm: f64,
    /// Frame rate (frames/s).
    pub frame_rate_hz: f64,
    /// Sensor size at that frame rate (px) and significant bits per pixel.
    pub width_px: u16,
    pub height_px: u16,
    pub bit_depth: u8,
    /// Gravity (m/s^2).
    pub gravity: f64,
    /// Frames averaged before and after an impact by the paper's estimator (Section 2.3.3).
    pub window_frames: u32,
    /// Depth of field (m) as the paper states it ("approximately 0.1 mm"; the rendered camera
    /// derives its own from the lens, `camera::thin_lens`).
    pub depth_of_field_m: f64,
    /// The lens: focal length (m) and f-number (Table 1).
    pub focal_length_m: f64,
    pub f_number: f64,
    /// Height of the feeder's tip above the substrate (m).
    pub drop_height_m: f64,
}

/// The paper's set-up: 28.4 px/mm at 5000 frames/s on a 384 x 384 10-bit sensor (Table 1), 25-frame
/// windows, a 60 mm lens at f/2.8 with a depth of field of "approximately 0.1 mm" and a 150 mm drop.
pub const JIANG2019: Experiment = Experiment::jiang2019();

impl Experiment {
    /// The paper's set-up (see [`JIANG2019`]).
    pub const fn jiang2019() -> Self {
        Self {
            scale_px_per_mm: 28.4,
            frame_rate_hz: 5000.0,
            width_px: 384,
            height_px: 384,
            bit_depth: 10,
            gravity: GRAVITY,
            window_frames: 25,
            depth_of_field_m: 1.0e-4,
            focal_length_m: 0.060,
            f_number: 2.8,
            drop_height_m: 0.150,
        }
    }

    /// Pixels per metre.
    pub fn px_per_m(&self) -> f64 {
        self.scale_px_per_mm * 1e3
    }

    /// Time between frames (s).
    pub fn frame_interval_s(&self) -> f64 {
        1.0 / self.frame_rate_hz
    }

    /// Duration of one averaging window (s).
    pub fn window_s(&self) -> f64 {
        f64::from(self.window_frames) * self.frame_interval_s()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_figures_are_the_literals_they_replace() {
        // The windows last 5 ms; the scale in px/m and the frame interval round exactly as the
        // constants written out before did, so outputs did not change by a bit.
        assert_eq!(JIANG2019.window_s(), 25.0 * 2.0e-4);
        assert_eq!(JIANG2019.px_per_m(), 28.4e3);
        assert_eq!(JIANG2019.frame_interval_s(), 2.0e-4);
    }
}
