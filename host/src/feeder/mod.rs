//! Feeder-rate tuning in simulation: a model of the vibratory feeder and of what the camera sees
//! of the particles it releases, closed around the very controller of `rebound_shared::feeder`.
//!
//! * [`scenario`]: the feeder (release curve with threshold and saturation, lag, bursts, fill
//!   and moisture drifts, a step to a new powder), the flight and the view, as TOML with the paper's
//!   set-up as default.
//! * [`flight`]: ballistic fall with Schiller-Naumann drag, which sets the fall time, the speed
//!   on entering the view and the dwell in view of the kinematic stand-in.
//! * [`sim`]: the closed loop, frame by frame; per frame it synthesises the analyser's records
//!   (frame records and impact records) and feeds them through `rebound_shared::signals`, so the
//!   controller sees its inputs through the same code path as on the firmware.
//! * [`metrics`]: qualified impacts per minute, ambiguity, time to 800 qualified, settling after
//!   the step, and the fixed-frequency sweep.
//! * [`report`]: the controller against the sweep on the scenario's variants, and `feeder.json`.

pub mod flight;
pub mod metrics;
pub mod plots;
pub mod report;
pub mod scenario;
pub mod sim;

pub use metrics::{RunSummary, SweepResult, summarise, sweep};
pub use scenario::{FeederScenario, ScenarioError};
pub use sim::{Drive, RunOutput, Sample, run};
