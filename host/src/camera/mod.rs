//! Observation: what a camera reports of a simulated impact, in one of three ways
//! ([`Observation`]), and the simulated camera behind the rendered one (scenario, particle flights
//! through the view, the sensor and the silhouettes it renders, a scenario's recording with its
//! ground truth, the measurement lens).

pub mod ideal;
pub mod lens;
pub mod lens_batch;
pub mod optics;
pub mod population;
pub mod qualification;
pub mod recording;
pub mod scenario;
pub mod sensor;
pub mod silhouette;
pub mod stand_in;
pub mod thin_lens;
pub mod truth;

pub use population::{Population, populate};
pub use scenario::Scenario;

/// How a simulated impact is observed (`--observe`).
#[derive(Clone, Debug)]
pub enum Observation {
    /// The DEM's camera-plane values exactly ([`ideal`]): no windows, no jitter, no qualification.
    Ideal,
    /// The statistical stand-in of the camera ([`stand_in`]): 25-frame windowed means under
    /// gravity, segmentation jitter and the qualification filters, at about a microsecond per
    /// impact.
    StandIn,
    /// Every impact rendered in a window that follows the particle and measured by the shared
    /// analyser ([`lens`]), at about 10 ms per impact. Where a statistical record is needed (the
    /// diagnosis's strength search) the stand-in takes its place.
    Rendered(Box<lens::LensConfig>),
}

impl Observation {
    /// Whether the camera's own windows, jitter and filters apply (every observation but
    /// [`Observation::Ideal`]).
    pub fn through_camera(&self) -> bool {
        !matches!(self, Observation::Ideal)
    }

    /// The stand-in's settings for this observation with the measurement-side effects `lens`
    /// (extra jitter) and `drag` (windowed-flight drag) on top.
    pub fn stand_in(&self, lens: f64, drag: f64) -> stand_in::StandIn {
        stand_in::StandIn {
            jitter: lens + if self.through_camera() { 1.0 } else { 0.0 },
            drag,
        }
    }
}
