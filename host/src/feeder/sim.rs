//! The closed loop, frame by frame: feeder -> releases -> flights -> the analyser's records ->
//! `rebound_shared::signals` -> `rebound_shared::feeder::Controller` -> feeder.
//!
//! Kinematic stand-in of the camera and analyser (validated in [`super::flight`] against the
//! ballistic fall with drag): each released particle arrives in the view one fall time later
//! (with a spread), stays for a lognormal dwell around the flight's, and when it arrives it is
//! mismatched or merged with a probability that grows with the particles already in view and with
//! its burst siblings (one ambiguity event during its stay, and its impact rejected as
//! ambiguous); otherwise its impact qualifies with a fixed probability or is rejected for another
//! reason. The impact record is emitted when the track ends, as the analyser does.

use rand::RngExt;
use rand::SeedableRng;
use rand_distr::{Distribution, LogNormal, Normal, Poisson};
use rand_pcg::Pcg64;
use rebound_shared::feeder::{Controller, FeederConfig};
use rebound_shared::record::{FrameRecord, ImpactRecord, Record, Reject};
use rebound_shared::signals::Signals;

use super::flight::Kinematics;
use super::scenario::FeederScenario;

/// What sets the feeder frequency.
#[derive(Clone, Copy, Debug)]
pub enum Drive {
    Controller(FeederConfig),
    Fixed(f64),
}

/// One 10 ms block of the run.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Sample {
    pub t_s: f64,
    pub setpoint_hz: f64,
    /// Mean particles in view over the block, and the controller's target (0 for fixed).
    pub in_view: f64,
    pub target_in_view: f64,
    /// Over the signals' 1 s window: qualified impacts per second and ambiguity per track.
    pub qualified_per_s: f64,
    pub ambiguity: f64,
    /// The frequency that would give the controller's target density under the release curve
    /// of this instant (Little's law with the mean dwell), clamped to the range; NaN for fixed.
    pub ideal_hz: f64,
}

#[derive(Clone, Debug, Default)]
pub struct RunOutput {
    pub samples: Vec<Sample>,
    pub frames: u64,
    pub births: u64,
    pub ambiguity_events: u64,
    pub impacts: u64,
    pub qualified: u64,
    pub time_to_800_s: Option<f64>,
    pub in_view_sum: u64,
    /// Frames with more particles in view than the ceiling.
    pub frames_over_view_ceiling: u64,
}

#[derive(Clone, Copy)]
enum Ev {
    Arrive { siblings: u32 },
    Ambiguity { merge: bool },
    Leave { reject: u16 },
}

/// Controller configuration for a scenario: its range, limits, frame rate and fall time.
pub fn controller_config(s: &FeederScenario) -> FeederConfig {
    let mut c = FeederConfig::jiang2019();
    let k = Kinematics::of(&s.flight);
    c.min_mhz = (s.min_hz * 1000.0).round() as u32;
    c.max_mhz = (s.max_hz * 1000.0).round() as u32;
    c.park_mhz = c.min_mhz;
    c.ambiguity_ceiling_q16 = (s.ambiguity_ceiling * 65536.0).round() as u32;
    c.max_in_view = s.max_in_view;
    c.frame_rate_hz = s.frame_rate_hz.round() as u32;
    c.block_frames = (c.frame_rate_hz / 100).max(1);
    let block_s = f64::from(c.block_frames) / s.frame_rate_hz;
    c.delay_blocks = (k.fall_time_s / block_s).round() as u32;
    c
}

/// Runs the closed loop for `duration_s` of simulated time.
pub fn run(s: &FeederScenario, drive: Drive, duration_s: f64) -> RunOutput {
    let fps = s.frame_rate_hz;
    let kin = Kinematics::of(&s.flight);
    let cfg = match drive {
        Drive::Controller(c) => c,
        Drive::Fixed(_) => controller_config(s),
    };
    let mut ctrl = match drive {
        Drive::Controller(c) => Controller::new(c).ok(),
        Drive::Fixed(_) => None,
    };
    let mut signals = Signals::<100>::new(cfg.block_frames, cfg.frame_rate_hz);
    let mut rng = Pcg64::seed_from_u64(s.seed);
    let fall_sd = Normal::new(0.0, s.flight.fall_time_sd_s * fps).ok();
    let dwell = LogNormal::new((kin.dwell_s * fps).ln(), s.flight.dwell_sigma).ok();
    let mean_dwell_s = kin.dwell_s * (0.5 * s.flight.dwell_sigma * s.flight.dwell_sigma).exp();
    let max_dwell = (4.0 * kin.dwell_s * fps).ceil() as usize;
    let max_fall = ((kin.fall_time_s + 6.0 * s.flight.fall_time_sd_s) * fps).ceil() as usize;
    let wheel_len = max_fall + max_dwell + 2;
    let mut wheel: Vec<Vec<Ev>> = vec![Vec::new(); wheel_len];
    let weights = s.view.reject_weights;
    let wsum: f64 = weights.iter().sum();
    let reasons = [
        Reject::AREA_CV,
        Reject::ASPECT_CV,
        Reject::PRE_ROTATION,
        Reject::BORDER,
        Reject::SHORT_AFTER,
    ];

    let frames = (duration_s * fps).round() as u64;
    let mut out = RunOutput {
        samples: Vec::with_capacity((frames / u64::from(cfg.block_frames)) as usize + 1),
        frames,
        ..RunOutput::default()
    };
    let mut setpoint = match drive {
        Drive::Fixed(hz) => hz.clamp(s.min_hz, s.max_hz),
        Drive::Controller(c) => f64::from(c.park_mhz) / 1000.0,
    };
    let mut feeder_hz = 0.0f64;
    let mut in_view: u32 = 0;
    let dt = 1.0 / fps;
    let lag = (dt / s.release.lag_s.max(dt)).min(1.0);
    let mut blocks_seen = 0u32;
    let mut block_target = 0.0;

    for k in 0..frames {
        let t = k as f64 * dt;
        let slot = (k % wheel_len as u64) as usize;
        feeder_hz += (setpoint - feeder_hz) * lag;
        // Release: bursts of particles, Poisson in time.
        let burst_mean = s.burst_mean(t);
        let bursts_per_frame = s.release_rate(feeder_hz, t) / burst_mean * dt;
        let bursts = poisson(&mut rng, bursts_per_frame);
        for _ in 0..bursts {
            let size = 1 + poisson(&mut rng, burst_mean - 1.0);
            for _ in 0..size {
                let jitter = fall_sd.map_or(0.0, |d| d.sample(&mut rng));
                let delay = (kin.fall_time_s * fps + jitter)
                    .round()
                    .clamp(1.0, max_fall as f64);
                let at = (slot + delay as usize) % wheel_len;
                wheel[at].push(Ev::Arrive { siblings: size - 1 });
            }
        }
        // What the analyser sees in this frame.
        let mut rec = FrameRecord {
            frame: k as u32,
            ..FrameRecord::default()
        };
        // Nothing is scheduled into the current slot (delays are >= 1 frame).
        let mut events = std::mem::take(&mut wheel[slot]);
        for ev in events.drain(..) {
            match ev {
                Ev::Arrive { siblings } => {
                    let p = s.view.ambiguity_per_particle * f64::from(in_view)
                        + s.view.ambiguity_per_sibling * f64::from(siblings);
                    in_view += 1;
                    rec.births = rec.births.saturating_add(1);
                    let stay = dwell
                        .map_or(kin.dwell_s * fps, |d| d.sample(&mut rng))
                        .round()
                        .clamp(1.0, max_dwell as f64) as usize;
                    // Leave at +stay+1 so the ambiguity event (at +1..=+stay) comes first.
                    let reject = if rng.random::<f64>() < p {
                        let when = 1 + rng.random_range(0..stay);
                        let merge = rng.random::<f64>() < s.view.merge_share;
                        wheel[(slot + when) % wheel_len].push(Ev::Ambiguity { merge });
                        Reject::AMBIGUOUS
                    } else if rng.random::<f64>() < s.view.qualify_probability {
                        0
                    } else {
                        let mut u = rng.random::<f64>() * wsum;
                        let mut r = Reject::AREA_CV;
                        for (w, bit) in weights.iter().zip(reasons) {
                            r = bit;
                            if u < *w {
                                break;
                            }
                            u -= w;
                        }
                        r
                    };
                    wheel[(slot + stay + 1) % wheel_len].push(Ev::Leave { reject });
                }
                Ev::Ambiguity { merge } => {
                    if merge {
                        rec.merges = rec.merges.saturating_add(1);
                    } else {
                        rec.ambiguous = rec.ambiguous.saturating_add(1);
                    }
                }
                Ev::Leave { reject } => {
                    in_view = in_view.saturating_sub(1);
                    rec.deaths = rec.deaths.saturating_add(1);
                    rec.impacts = rec.impacts.saturating_add(1);
                    let imp = ImpactRecord {
                        impact_frame: k as u32,
                        reject: Reject(reject),
                        ..ImpactRecord::default()
                    };
                    signals.on_record(&Record::Impact(imp));
                    out.impacts += 1;
                    if reject == 0 {
                        out.qualified += 1;
                        if out.qualified == 800 {
                            out.time_to_800_s = Some(t);
                        }
                    }
                }
            }
        }
        wheel[slot] = events;
        rec.blobs = u16::try_from(in_view).unwrap_or(u16::MAX);
        rec.tracks_live = rec.blobs;
        signals.on_record(&Record::Frame(rec));
        out.births += u64::from(rec.births);
        out.ambiguity_events += u64::from(rec.merges) + u64::from(rec.ambiguous);
        out.in_view_sum += u64::from(in_view);
        if in_view > s.max_in_view {
            out.frames_over_view_ceiling += 1;
        }
        if let Some(c) = ctrl.as_mut() {
            setpoint = f64::from(c.update(&signals, k as u32)) / 1000.0;
            block_target = f64::from(c.telemetry().target_q8) / 256.0;
        }
        if signals.blocks() != blocks_seen {
            blocks_seen = signals.blocks();
            let w = signals.window();
            let ideal_hz = if ctrl.is_some() {
                ideal_frequency(s, block_target / mean_dwell_s, t)
            } else {
                f64::NAN
            };
            out.samples.push(Sample {
                t_s: t,
                setpoint_hz: setpoint,
                in_view: f64::from(signals.last_block().in_view_mean_q8()) / 256.0,
                target_in_view: block_target,
                qualified_per_s: f64::from(signals.qualified_rate_q8()) / 256.0,
                ambiguity: f64::from(w.ambiguity_q16()) / 65536.0,
                ideal_hz,
            });
        }
    }
    out
}

/// The frequency whose release rate is `rate` at time `t` (bisection; the curve is monotone).
pub fn ideal_frequency(s: &FeederScenario, rate: f64, t: f64) -> f64 {
    let (mut lo, mut hi) = (s.min_hz, s.max_hz);
    if s.release_rate(hi, t) <= rate {
        return hi;
    }
    if s.release_rate(lo, t) >= rate {
        return lo;
    }
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if s.release_rate(mid, t) < rate {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

fn poisson(rng: &mut Pcg64, mean: f64) -> u32 {
    if mean <= 0.0 {
        return 0;
    }
    if mean < 0.05 {
        // Rare events: one draw decides, two or more in one frame are second order.
        let u = rng.random::<f64>();
        let p0 = (-mean).exp();
        if u < p0 {
            return 0;
        }
        return if u < p0 * (1.0 + mean) { 1 } else { 2 };
    }
    Poisson::new(mean).map_or(0, |d| d.sample(rng) as u32)
}
