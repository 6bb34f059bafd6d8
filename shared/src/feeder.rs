//! The feeder-rate controller: picks the vibratory feeder's frequency so that qualified impacts per
//! second are as many as possible while merges + ambiguous matches per new track stay under a
//! ceiling (2 %) and particles in view under theirs (50).
//!
//! # Why model-based and not extremum seeking
//! A particle needs ~0.3 s to fall from the channel tip into the view, and qualified impacts are
//! only known when their track ends (another ~0.1 s). Perturbation-based extremum seeking needs a
//! dither slower than that loop delay and a gradient estimate averaged over many periods of it under
//! Poisson noise: it would take tens of seconds to converge and to follow a step in the powder,
//! against a 2 s target. The physics gives a structure to exploit instead:
//!
//! * particles in view `N` follow the release curve, `N = G (f - f_th)` above a threshold `f_th`,
//!   delayed by the fall time and lagged by the feeder's mechanics; `N` is seen one fall time
//!   after a change (no dwell), so it is the fast signal;
//! * merges and ambiguous matches per track grow with the density in view (`a ~ b + k N`), and so
//!   does the fraction of impacts rejected for ambiguity; the qualified rate is
//!   `Q ~ N (1 - k_q N)`, increasing in `N` up to `1 / (2 k_q)`.
//!
//! So the controller chooses a target density and then the frequency that gives it:
//!
//! 1. **Target density** (slow, seconds): ratio estimators `k = sum(events) / sum(births * N)` and
//!    `k_q = sum(ambiguity rejects) / sum(impacts * N)` over exponential windows, started from a
//!    prior. `N* = min(ceiling * margin / k, max_in_view * margin, 1 / (2 k_q))`. Evaluated at the
//!    operating point, `ceiling / k` is a contraction towards the exact boundary even when `a` has
//!    an offset `b` (bursts): the fixed point solves `b + k N = ceiling` (derivative `b / ceiling`).
//! 2. **Frequency** (fast, one fall time): the release curve's gain is estimated on line as the
//!    secant `G = N_meas / (f_model - f_th)`, where `f_model` is the own setpoint history delayed by
//!    the fall time and passed through the same filters as the measurement (a Smith-predictor-like
//!    model of the delay), then `f = f_th + N* / G`. With the delay modelled the estimate is
//!    consistent while `f` moves, so a step in the powder is followed within about one fall time
//!    plus the gain filter (~1 s). For a concave curve (saturation) the secant iteration converges
//!    monotonically; for a threshold above the assumed one it converges oscillating while the local
//!    slope is below twice the secant.
//!
//! There is no integrator: the setpoint is a function of estimates, clamped to the allowed range
//! and slew-limited, so saturation cannot wind anything up; the gain estimate is only updated
//! when the modelled feed is clearly above the threshold. Work: per frame one comparison; per
//! block (default 50 frames) a fixed number of integer operations (a few 128-bit divisions).
//!
//! # Safety
//! The setpoint never leaves `[min_mhz, max_mhz]` (clamped last, config validated). When the
//! camera stops sending frames (no update for `timeout_ms`, seen by [`Controller::tick`] with a
//! time the caller passes in, or a jump in frame numbers) the controller parks at `park_mhz` and
//! restarts its delay model from there when frames come back.

use crate::record::Reject;
use crate::signals::{FrameCounts, Signals};

/// Controller parameters (frequencies in mHz, fractions in q8/q16, filters as shifts in blocks).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct FeederConfig {
    pub min_mhz: u32,
    pub max_mhz: u32,
    /// Setpoint while parked (no frames) and before the first block.
    pub park_mhz: u32,
    /// Ceiling on (merges + ambiguous matches) per new track, q16 (2 % = 1311).
    pub ambiguity_ceiling_q16: u32,
    /// Fraction of the ceiling aimed at, q8.
    pub ambiguity_margin_q8: u32,
    /// Ceiling on particles in view and the fraction of it aimed at (q8; the mean is aimed at, so
    /// the margin leaves room for the Poisson spread).
    pub max_in_view: u32,
    pub view_margin_q8: u32,
    /// Fall time from the channel tip to the view, in blocks.
    pub delay_blocks: u32,
    /// Assumed threshold of the release curve.
    pub release_threshold_mhz: u32,
    /// Feeder mechanics modelled as a first-order lag of 2^lag_shift blocks.
    pub lag_shift: u8,
    /// Measurement filter of particles in view: 2^meas_shift blocks.
    pub meas_shift: u8,
    /// Gain estimate filter: 2^gain_shift blocks.
    pub gain_shift: u8,
    /// Density-ratio estimators: 2^density_shift blocks.
    pub density_shift: u8,
    /// Initial release gain (particles in view per Hz above threshold, q16) and its floor.
    pub gain0_q16: u32,
    pub gain_min_q16: u32,
    /// Prior of k (ambiguity per track per particle in view, q24) and of k_q (q24), weighted as
    /// `prior_exposure` births (impacts) times particles in view.
    pub k_prior_q24: u32,
    pub kq_prior_q24: u32,
    pub prior_exposure: u32,
    /// Modelled feed must exceed the threshold by this for a gain update.
    pub min_excess_mhz: u32,
    /// Largest setpoint change per block.
    pub slew_mhz_per_block: u32,
    /// Park after this long without a frame.
    pub timeout_ms: u32,
    /// Frame rate and frames per block (must match the [`Signals`] fed in).
    pub frame_rate_hz: u32,
    pub block_frames: u32,
}

impl FeederConfig {
    /// The paper's feeder (50-80 Hz) and camera (5000 fps, 10 ms blocks), fall time 0.3 s.
    pub const fn jiang2019() -> Self {
        Self {
            min_mhz: 50_000,
            max_mhz: 80_000,
            park_mhz: 50_000,
            ambiguity_ceiling_q16: 1311,
            ambiguity_margin_q8: 236,
            max_in_view: 50,
            view_margin_q8: 205,
            delay_blocks: 30,
            release_threshold_mhz: 50_000,
            lag_shift: 3,
            meas_shift: 2,
            gain_shift: 6,
            density_shift: 12,
            gain0_q16: 65536,
            gain_min_q16: 655,
            k_prior_q24: 16_777,
            kq_prior_q24: 8_389,
            prior_exposure: 20_000,
            min_excess_mhz: 2_000,
            slew_mhz_per_block: 200,
            timeout_ms: 100,
            frame_rate_hz: 5000,
            block_frames: 50,
        }
    }

    pub fn validate(&self) -> Result<(), FeederConfigError> {
        if self.min_mhz == 0 || self.min_mhz > self.max_mhz {
            return Err(FeederConfigError::Range);
        }
        if self.park_mhz < self.min_mhz || self.park_mhz > self.max_mhz {
            return Err(FeederConfigError::Park);
        }
        if self.delay_blocks as usize >= DELAY_RING {
            return Err(FeederConfigError::Delay);
        }
        if self.lag_shift > 16
            || self.meas_shift > 16
            || self.gain_shift > 16
            || self.density_shift > 20
        {
            return Err(FeederConfigError::Filter);
        }
        if self.gain_min_q16 == 0 || self.gain0_q16 < self.gain_min_q16 {
            return Err(FeederConfigError::Gain);
        }
        if self.frame_rate_hz == 0 || self.block_frames == 0 || self.slew_mhz_per_block == 0 {
            return Err(FeederConfigError::Timing);
        }
        Ok(())
    }
}

impl Default for FeederConfig {
    fn default() -> Self {
        Self::jiang2019()
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum FeederConfigError {
    /// min_mhz is 0 or above max_mhz.
    Range,
    /// park_mhz outside [min_mhz, max_mhz].
    Park,
    /// delay_blocks does not fit the delay ring.
    Delay,
    /// A filter shift too large.
    Filter,
    /// gain floor 0 or initial gain below it.
    Gain,
    /// frame rate, block length or slew 0.
    Timing,
}

impl core::fmt::Display for FeederConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Range => f.write_str(
                "invalid feeder range: min_mhz is 0 or above max_mhz; it needs 0 < min_mhz <= \
                 max_mhz",
            ),
            Self::Park => {
                f.write_str("invalid park setpoint: park_mhz must lie in [min_mhz, max_mhz]")
            }
            Self::Delay => write!(
                f,
                "invalid delay: delay_blocks must be below the delay ring of {DELAY_RING} blocks"
            ),
            Self::Filter => f.write_str(
                "invalid filter shift: lag_shift, meas_shift and gain_shift must be at most 16, \
                 density_shift at most 20",
            ),
            Self::Gain => f.write_str(
                "invalid gain: it needs 0 < gain_min_q16 <= gain0_q16 (a non-zero floor at or \
                 below the initial gain)",
            ),
            Self::Timing => f.write_str(
                "invalid timing: frame_rate_hz, block_frames and slew_mhz_per_block must all be \
                 above 0",
            ),
        }
    }
}

impl core::error::Error for FeederConfigError {}

/// Setpoints kept for the delay model (blocks); the fall time must be shorter.
pub const DELAY_RING: usize = 128;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Mode {
    /// Steering.
    Running,
    /// No frames: holding the park setpoint.
    Parked,
}

/// What the controller currently believes (for logs and plots).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Telemetry {
    pub setpoint_mhz: u32,
    pub mode: Mode,
    /// Filtered particles in view and the target, q8.
    pub in_view_q8: u32,
    pub target_q8: u32,
    /// Release gain estimate, particles per Hz, q16.
    pub gain_q16: u32,
}

/// The controller. `update` once per frame (after the frame's records went to the [`Signals`]),
/// `tick` from the main loop with the time in ms.
#[derive(Debug)]
pub struct Controller {
    cfg: FeederConfig,
    setpoint: u32,
    mode: Mode,
    hist: [u32; DELAY_RING],
    head: usize,
    seen_blocks: u32,
    last_frame: Option<u32>,
    fresh: bool,
    last_ms: Option<u32>,
    /// Filters with 8 extra fraction bits: particles q16, frequencies mHz q8.
    n_q16: u64,
    f_lag_q8: u64,
    f_model_q8: u64,
    gain_q16: u32,
    target_q8: u32,
    /// Density estimators: event sums q16 and exposure sums (count * N_q8) q8.
    amb_q16: u64,
    amb_exp_q8: u64,
    rej_q16: u64,
    rej_exp_q8: u64,
}

impl Controller {
    pub fn new(cfg: FeederConfig) -> Result<Self, FeederConfigError> {
        cfg.validate()?;
        let prior = u64::from(cfg.prior_exposure);
        let mut c = Self {
            cfg,
            setpoint: cfg.park_mhz,
            mode: Mode::Running,
            hist: [0; DELAY_RING],
            head: 0,
            seen_blocks: 0,
            last_frame: None,
            fresh: false,
            last_ms: None,
            n_q16: 0,
            f_lag_q8: 0,
            f_model_q8: 0,
            gain_q16: cfg.gain0_q16,
            target_q8: 0,
            // sum(events) = k * exposure, exposure in births * particles (q8 of the product).
            amb_q16: (prior * u64::from(cfg.k_prior_q24)) >> 8,
            amb_exp_q8: prior << 8,
            rej_q16: (prior * u64::from(cfg.kq_prior_q24)) >> 8,
            rej_exp_q8: prior << 8,
        };
        c.restart_model(cfg.release_threshold_mhz.min(cfg.park_mhz));
        c.target_q8 = c.density_target_q8();
        Ok(c)
    }

    pub fn config(&self) -> &FeederConfig {
        &self.cfg
    }
    pub fn setpoint_mhz(&self) -> u32 {
        self.setpoint
    }
    pub fn mode(&self) -> Mode {
        self.mode
    }

    pub fn telemetry(&self) -> Telemetry {
        Telemetry {
            setpoint_mhz: self.setpoint,
            mode: self.mode,
            in_view_q8: u32::try_from(self.n_q16 >> 8).unwrap_or(u32::MAX),
            target_q8: self.target_q8,
            gain_q16: self.gain_q16,
        }
    }

    /// The delay model restarts as if the feeder had run at `mhz` for a long time while nothing
    /// was measured.
    fn restart_model(&mut self, mhz: u32) {
        self.hist = [mhz; DELAY_RING];
        self.f_lag_q8 = u64::from(mhz) << 8;
        self.f_model_q8 = self.f_lag_q8;
        self.n_q16 = 0;
    }

    /// Call once per frame with the signals (already fed with this frame's records) and the frame
    /// number. Returns the setpoint in mHz.
    pub fn update<const K: usize>(&mut self, s: &Signals<K>, frame: u32) -> u32 {
        self.fresh = true;
        let timeout_frames =
            u64::from(self.cfg.timeout_ms) * u64::from(self.cfg.frame_rate_hz) / 1000;
        let gap = self
            .last_frame
            .map(|p| u64::from(frame.wrapping_sub(p)))
            .unwrap_or(0);
        self.last_frame = Some(frame);
        if self.mode == Mode::Parked || gap > timeout_frames.max(1) {
            self.resume();
            self.seen_blocks = s.blocks();
            return self.setpoint;
        }
        if s.blocks() != self.seen_blocks {
            self.seen_blocks = s.blocks();
            self.on_block(s.last_block());
        }
        self.setpoint
    }

    /// Call from the main loop with a millisecond clock (wrapping). Parks when no frame came for
    /// `timeout_ms`. Returns the setpoint in mHz.
    pub fn tick(&mut self, now_ms: u32) -> u32 {
        if self.fresh || self.last_ms.is_none() {
            self.fresh = false;
            self.last_ms = Some(now_ms);
        } else if let Some(t) = self.last_ms
            && now_ms.wrapping_sub(t) > self.cfg.timeout_ms
        {
            self.park();
        }
        self.setpoint
    }

    /// Hold the safe setpoint until frames come back.
    pub fn park(&mut self) {
        self.mode = Mode::Parked;
        self.setpoint = self.cfg.park_mhz;
    }

    fn resume(&mut self) {
        self.mode = Mode::Running;
        self.setpoint = self.cfg.park_mhz;
        self.restart_model(self.cfg.park_mhz);
    }

    fn on_block(&mut self, b: &FrameCounts) {
        let cfg = self.cfg;
        // Measurement: mean particles in view of the block, filtered.
        let n_block_q16 = u64::from(b.in_view_mean_q8()) << 8;
        self.n_q16 = ewma(self.n_q16, n_block_q16, cfg.meas_shift);
        let n_q8 = self.n_q16 >> 8;

        // Density estimators, exposure at the filtered density.
        let ds = u32::from(cfg.density_shift);
        let amb = u64::from(b.ambiguous) + u64::from(b.merges);
        self.amb_q16 = decay_add(self.amb_q16, amb << 16, ds);
        self.amb_exp_q8 = decay_add(self.amb_exp_q8, u64::from(b.births) * n_q8, ds);
        let bit = Reject::AMBIGUOUS.trailing_zeros() as usize;
        let rej = u64::from(b.rejected.get(bit).copied().unwrap_or(0));
        self.rej_q16 = decay_add(self.rej_q16, rej << 16, ds);
        self.rej_exp_q8 = decay_add(self.rej_exp_q8, u64::from(b.impacts) * n_q8, ds);
        self.target_q8 = self.density_target_q8();

        // Delay model of the own setpoints: delayed, feeder lag, measurement filter.
        let idx = (self.head + DELAY_RING - cfg.delay_blocks as usize) % DELAY_RING;
        let delayed = u64::from(self.hist.get(idx).copied().unwrap_or(self.setpoint)) << 8;
        self.f_lag_q8 = ewma(self.f_lag_q8, delayed, cfg.lag_shift);
        self.f_model_q8 = ewma(self.f_model_q8, self.f_lag_q8, cfg.meas_shift);
        let th_q8 = u64::from(cfg.release_threshold_mhz) << 8;
        let excess_q8 = self.f_model_q8.saturating_sub(th_q8);
        if excess_q8 >= u64::from(cfg.min_excess_mhz) << 8 {
            // particles / Hz in q16: n_q8 * 256 * 1000 / excess_mhz.
            let inst = (u128::from(self.n_q16) * 1000 * 256 / u128::from(excess_q8)) as u64;
            let g = ewma(u64::from(self.gain_q16) << 8, inst << 8, cfg.gain_shift) >> 8;
            self.gain_q16 = sat_u32(g).max(cfg.gain_min_q16);
        }

        // Frequency for the target density, slew-limited and clamped.
        let need_mhz = u64::from(self.target_q8) * 256 * 1000 / u64::from(self.gain_q16.max(1));
        let want = u64::from(cfg.release_threshold_mhz).saturating_add(need_mhz);
        let lo = self.setpoint.saturating_sub(cfg.slew_mhz_per_block);
        let hi = self.setpoint.saturating_add(cfg.slew_mhz_per_block);
        let next = sat_u32(want).clamp(lo, hi.max(lo));
        self.setpoint = next.clamp(cfg.min_mhz, cfg.max_mhz);
        if let Some(slot) = self.hist.get_mut(self.head) {
            *slot = self.setpoint;
        }
        self.head = (self.head + 1) % DELAY_RING;
    }

    /// `min(ceiling * margin / k, max_in_view * margin, 1 / (2 k_q))` in q8 particles.
    fn density_target_q8(&self) -> u32 {
        let cfg = &self.cfg;
        let view = u64::from(cfg.max_in_view) * u64::from(cfg.view_margin_q8);
        // N_q8 = c_q16 * m_q8 * exp_q8 / amb_q16 / 2^8  (c * m * exposure / events).
        let amb = div_or_max(
            u128::from(cfg.ambiguity_ceiling_q16)
                * u128::from(cfg.ambiguity_margin_q8)
                * u128::from(self.amb_exp_q8),
            u128::from(self.amb_q16) << 8,
        );
        // N_q8 = exposure_q8 * 2^16 / (2 * rej_q16)  (exposure / (2 events)).
        let opt = div_or_max(
            u128::from(self.rej_exp_q8) << 16,
            u128::from(self.rej_q16) << 1,
        );
        sat_u32(view.min(amb).min(opt)).max(256)
    }
}

fn ewma(x: u64, input: u64, shift: u8) -> u64 {
    if input >= x {
        x + ((input - x) >> shift)
    } else {
        x - ((x - input) >> shift)
    }
}

/// Exponential-window sum: `s * (1 - 2^-shift) + add`.
fn decay_add(s: u64, add: u64, shift: u32) -> u64 {
    (s - (s >> shift)).saturating_add(add)
}

fn div_or_max(num: u128, den: u128) -> u64 {
    match num.checked_div(den) {
        Some(v) => u64::try_from(v).unwrap_or(u64::MAX),
        None => u64::MAX,
    }
}

fn sat_u32(v: u64) -> u32 {
    u32::try_from(v).unwrap_or(u32::MAX)
}

#[cfg(test)]
mod tests {
    use std::vec::Vec;

    use proptest::prelude::*;

    use super::*;
    use crate::signals::FrameCounts;

    /// A deterministic plant: particles in view = gain * (f - 50 Hz) of the setpoint 0.3 s ago
    /// (1500 frames at 5000 fps), no noise, no ambiguity (the target is then the view ceiling).
    struct Plant {
        hist: Vec<u32>,
        gain: f64,
    }

    impl Plant {
        fn new(gain: f64) -> Self {
            Self {
                hist: std::vec![50_000; 1500],
                gain,
            }
        }
        fn frame(&mut self, k: u32, setpoint: u32) -> FrameCounts {
            let f = self.hist[k as usize % 1500];
            self.hist[k as usize % 1500] = setpoint;
            let n = (self.gain * (f64::from(f) / 1000.0 - 50.0)).max(0.0);
            FrameCounts {
                frames: 1,
                in_view: n.round() as u32,
                births: u32::from(k.is_multiple_of(25)) * (n / 20.0).round() as u32,
                ..FrameCounts::default()
            }
        }
    }

    /// Runs `frames` frames from `start`, returns the setpoint per frame.
    fn run(
        c: &mut Controller,
        s: &mut Signals<8>,
        p: &mut Plant,
        start: u32,
        frames: u32,
    ) -> Vec<u32> {
        (start..start + frames)
            .map(|k| {
                let counts = p.frame(k, c.setpoint_mhz());
                s.push_counts(&counts);
                c.update(s, k)
            })
            .collect()
    }

    fn target_mhz(c: &Controller, gain: f64) -> f64 {
        let n = f64::from(c.telemetry().target_q8) / 256.0;
        (50.0 + n / gain) * 1000.0
    }

    #[test]
    fn default_config_is_valid_and_bad_ones_are_refused() {
        assert!(FeederConfig::jiang2019().validate().is_ok());
        let mut c = FeederConfig::jiang2019();
        c.park_mhz = 90_000;
        assert_eq!(Controller::new(c).unwrap_err(), FeederConfigError::Park);
        let mut c = FeederConfig::jiang2019();
        c.min_mhz = 81_000;
        assert_eq!(Controller::new(c).unwrap_err(), FeederConfigError::Range);
        let mut c = FeederConfig::jiang2019();
        c.delay_blocks = DELAY_RING as u32;
        assert_eq!(Controller::new(c).unwrap_err(), FeederConfigError::Delay);
    }

    #[test]
    fn settles_within_2_s_after_a_step_in_the_release_gain() {
        let mut c = Controller::new(FeederConfig::jiang2019()).unwrap();
        let mut s = Signals::<8>::jiang2019();
        let mut p = Plant::new(2.5);
        run(&mut c, &mut s, &mut p, 0, 50_000);
        let before = f64::from(c.setpoint_mhz());
        assert!((before - target_mhz(&c, 2.5)).abs() < 500.0, "{before}");
        // New powder: the feeder releases 40 % less per Hz.
        p.gain = 1.5;
        let sp = run(&mut c, &mut s, &mut p, 50_000, 20_000);
        let goal = target_mhz(&c, 1.5);
        assert!(goal > before + 5000.0);
        let band = 0.1 * (goal - before);
        let last_out = sp.iter().rposition(|&f| (f64::from(f) - goal).abs() > band);
        let settle_s = last_out.map_or(0.0, |i| (i + 1) as f64 / 5000.0);
        assert!(settle_s < 2.0, "settled after {settle_s} s");
    }

    #[test]
    fn no_windup_when_the_feeder_saturates() {
        let mut c = Controller::new(FeederConfig::jiang2019()).unwrap();
        let mut s = Signals::<8>::jiang2019();
        // An almost empty feeder: even 80 Hz gives far fewer particles than wanted.
        let mut p = Plant::new(0.2);
        let sp = run(&mut c, &mut s, &mut p, 0, 100_000);
        assert_eq!(*sp.last().unwrap(), 80_000);
        // Refilled: the setpoint must come down within the fall time plus the gain filter (0.3 s +
        // 0.64 s), not unwind an accumulated error for seconds.
        p.gain = 2.0;
        let sp = run(&mut c, &mut s, &mut p, 100_000, 15_000);
        let goal = target_mhz(&c, 2.0);
        let first_off = sp.iter().position(|&f| f < 80_000).unwrap();
        assert!(
            first_off < 5000,
            "left the ceiling after {first_off} frames"
        );
        let last_out = sp
            .iter()
            .rposition(|&f| (f64::from(f) - goal).abs() > 1000.0);
        assert!(last_out.unwrap_or(0) < 12_500, "{last_out:?}");
    }

    #[test]
    fn parks_when_frames_stop_and_resumes_from_park() {
        let mut c = Controller::new(FeederConfig::jiang2019()).unwrap();
        let mut s = Signals::<8>::jiang2019();
        let mut p = Plant::new(2.0);
        let mut now_ms = 0u32;
        for k in 0..25_000u32 {
            let counts = p.frame(k, c.setpoint_mhz());
            s.push_counts(&counts);
            c.update(&s, k);
            if k % 5 == 0 {
                now_ms = k / 5;
                c.tick(now_ms);
            }
        }
        assert!(c.setpoint_mhz() > 60_000);
        assert_eq!(c.mode(), Mode::Running);
        // The camera stops: time goes on, no updates.
        for t in 1..=99 {
            c.tick(now_ms + t);
        }
        assert_eq!(c.mode(), Mode::Running);
        assert_eq!(c.tick(now_ms + 102), 50_000);
        assert_eq!(c.mode(), Mode::Parked);
        assert_eq!(c.tick(now_ms + 10_000), 50_000);
        // Frames come back (numbering continued): running again from the park setpoint.
        let sp = run(&mut c, &mut s, &mut p, 80_000, 25_000);
        assert_eq!(c.mode(), Mode::Running);
        assert_eq!(sp[0], 50_000);
        assert!(*sp.last().unwrap() > 60_000);
    }

    #[test]
    fn a_jump_in_frame_numbers_restarts_from_park() {
        let mut c = Controller::new(FeederConfig::jiang2019()).unwrap();
        let mut s = Signals::<8>::jiang2019();
        let mut p = Plant::new(1.0);
        run(&mut c, &mut s, &mut p, 0, 20_000);
        assert!(c.setpoint_mhz() > 60_000);
        assert_eq!(c.update(&s, 20_000 + 5000), 50_000);
    }

    #[test]
    fn ambiguity_above_the_ceiling_lowers_the_target() {
        let mut c = Controller::new(FeederConfig::jiang2019()).unwrap();
        let before = c.telemetry().target_q8;
        let mut s = Signals::<8>::jiang2019();
        // 20 in view, 4 births and one merge per frame: 25 % per track, far above 2 %.
        for k in 0..20_000u32 {
            let counts = FrameCounts {
                frames: 1,
                in_view: 20,
                births: 4,
                merges: 1,
                ..FrameCounts::default()
            };
            s.push_counts(&counts);
            c.update(&s, k);
        }
        let after = c.telemetry().target_q8;
        assert!(after < before / 4, "{before} -> {after}");
        assert!(c.setpoint_mhz() < 60_000);
    }

    proptest! {
        /// Whatever the signals and the clock do, the setpoint stays in the allowed range.
        #[test]
        fn setpoint_never_leaves_the_range(
            steps in proptest::collection::vec(
                (0u32..400, 0u32..50, 0u32..50, 0u32..50, 0u32..30, 0u32..30, 0u32..1200, 0u8..4),
                1..3000,
            ),
            min_hz in 40u32..60,
            width in 0u32..40,
        ) {
            let mut cfg = FeederConfig::jiang2019();
            cfg.min_mhz = min_hz * 1000;
            cfg.max_mhz = (min_hz + width) * 1000;
            cfg.park_mhz = cfg.min_mhz;
            cfg.block_frames = 5;
            let mut c = Controller::new(cfg).unwrap();
            let mut s = Signals::<8>::new(5, 5000);
            let (mut frame, mut ms) = (0u32, 0u32);
            for (view, births, amb, merges, impacts, rej, dframe, action) in steps {
                let counts = FrameCounts {
                    frames: 1,
                    in_view: view,
                    births,
                    ambiguous: amb,
                    merges,
                    impacts,
                    qualified: impacts.saturating_sub(rej),
                    rejected: [rej; crate::signals::REASONS],
                };
                s.push_counts(&counts);
                frame = frame.wrapping_add(dframe % 3 + if action == 3 { dframe } else { 0 });
                let sp = c.update(&s, frame);
                prop_assert!(sp >= cfg.min_mhz && sp <= cfg.max_mhz, "{}", sp);
                ms = ms.wrapping_add(dframe / 8);
                let sp = c.tick(ms);
                prop_assert!(sp >= cfg.min_mhz && sp <= cfg.max_mhz, "{}", sp);
            }
        }
    }
}
