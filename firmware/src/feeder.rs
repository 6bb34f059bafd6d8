//! The feeder output.
//!
//! A vibratory (electromagnetic) feeder is a spring-mass system driven near its resonance; its
//! throughput is set by the *drive frequency* (50-80 Hz here) relative to that resonance, not by the
//! mean of a square wave. On an MCU that frequency is a timer's period (auto-reload), not its
//! compare register, so `embedded_hal::pwm::SetDutyCycle` (which only sets the compare value at a
//! fixed period) is the wrong abstraction; [`FrequencyOutput`] is a small trait of its own that a
//! board implements on a timer (or on the frequency input of the feeder's drive controller).
//!
//! The setpoint comes from a [`FeedRate`]: [`FixedSetpoint`], or [`ControlledRate`], the
//! feeder-rate controller of `rebound_shared::feeder` fed each frame with the frame's counts
//! (`rebound_shared::signals`), the same code path `analyse feeder` simulates.

use rebound_shared::feeder::{Controller, FeederConfig, FeederConfigError};
use rebound_shared::signals::{FrameCounts, Signals};

/// Lowest and highest drive frequency accepted, in millihertz.
pub const FEEDER_MIN_MHZ: u32 = 50_000;
pub const FEEDER_MAX_MHZ: u32 = 80_000;

/// A drive output whose frequency can be set.
pub trait FrequencyOutput {
    type Error: core::fmt::Debug;
    /// Sets the drive frequency in millihertz (already clamped to the feeder's range).
    fn set_frequency_mhz(&mut self, millihertz: u32) -> Result<(), Self::Error>;
    /// Stops the drive (acquisition stopped: no particles should fall unobserved).
    fn stop(&mut self) -> Result<(), Self::Error>;
}

/// What the controller sees of a finished frame.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FrameObservation {
    pub frame: u32,
    /// Blobs (particles) seen in the frame.
    pub blobs: u16,
    /// Whether the frame's line sequence was faulty (a controller should not trust its count).
    pub faulty: bool,
    /// The frame's counts for the feeder controller (frame record and impact records).
    pub counts: FrameCounts,
}

/// Decides the drive frequency from what the camera sees.
pub trait FeedRate {
    /// Returns the frequency in millihertz for the frames to come.
    fn update(&mut self, seen: &FrameObservation) -> u32;
}

/// A constant drive frequency.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FixedSetpoint {
    millihertz: u32,
}

/// A setpoint outside 50-80 Hz.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutOfRange(pub u32);

impl core::fmt::Display for OutOfRange {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "a feeder setpoint of {} mHz is outside the drive range {}..={} mHz (50-80 Hz)",
            self.0, FEEDER_MIN_MHZ, FEEDER_MAX_MHZ
        )
    }
}

impl core::error::Error for OutOfRange {}

impl FixedSetpoint {
    pub const fn new(millihertz: u32) -> Result<Self, OutOfRange> {
        if millihertz < FEEDER_MIN_MHZ || millihertz > FEEDER_MAX_MHZ {
            return Err(OutOfRange(millihertz));
        }
        Ok(Self { millihertz })
    }
    pub const fn millihertz(&self) -> u32 {
        self.millihertz
    }
}

impl FeedRate for FixedSetpoint {
    fn update(&mut self, _seen: &FrameObservation) -> u32 {
        self.millihertz
    }
}

/// The feeder-rate controller as a [`FeedRate`]: each frame's counts go into its signals (a faulty
/// frame's counts are left out) and the controller returns the setpoint. `K` blocks of signal
/// window (the controller reads whole blocks; 8 is plenty).
#[derive(Debug)]
pub struct ControlledRate<const K: usize> {
    signals: Signals<K>,
    controller: Controller,
}

impl<const K: usize> ControlledRate<K> {
    pub fn new(cfg: FeederConfig) -> Result<Self, FeederConfigError> {
        Ok(Self {
            signals: Signals::new(cfg.block_frames, cfg.frame_rate_hz),
            controller: Controller::new(cfg)?,
        })
    }
    pub fn controller(&self) -> &Controller {
        &self.controller
    }
    /// Call from the main loop with a millisecond clock: parks the feeder when frames stop.
    pub fn tick(&mut self, now_ms: u32) -> u32 {
        self.controller.tick(now_ms)
    }
}

impl<const K: usize> FeedRate for ControlledRate<K> {
    fn update(&mut self, seen: &FrameObservation) -> u32 {
        if !seen.faulty {
            self.signals.push_counts(&seen.counts);
        }
        self.controller.update(&self.signals, seen.frame)
    }
}

/// The output and its rate, writing only on change (a timer reload glitches the waveform).
#[derive(Debug)]
pub struct Feeder<O, R> {
    out: O,
    rate: R,
    current: Option<u32>,
    errors: u32,
}

impl<O: FrequencyOutput, R: FeedRate> Feeder<O, R> {
    pub const fn new(out: O, rate: R) -> Self {
        Self {
            out,
            rate,
            current: None,
            errors: 0,
        }
    }

    /// Drive frequency now applied, `None` when stopped.
    pub const fn current_mhz(&self) -> Option<u32> {
        self.current
    }

    pub const fn errors(&self) -> u32 {
        self.errors
    }

    /// Applies the rate's decision after a frame; a value outside 50-80 Hz is clamped.
    pub fn after_frame(&mut self, seen: &FrameObservation) {
        let f = self.rate.update(seen).clamp(FEEDER_MIN_MHZ, FEEDER_MAX_MHZ);
        if self.current != Some(f) {
            match self.out.set_frequency_mhz(f) {
                Ok(()) => self.current = Some(f),
                Err(_) => self.errors = self.errors.saturating_add(1),
            }
        }
    }

    pub fn stop(&mut self) {
        if self.current.is_some() {
            match self.out.stop() {
                Ok(()) => self.current = None,
                Err(_) => self.errors = self.errors.saturating_add(1),
            }
        }
    }

    pub fn output(&self) -> &O {
        &self.out
    }

    pub fn rate_mut(&mut self) -> &mut R {
        &mut self.rate
    }

    pub fn release(self) -> (O, R) {
        (self.out, self.rate)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Default)]
    struct Log {
        set: heapless::Vec<u32, 8>,
        stops: u32,
    }
    impl FrequencyOutput for Log {
        type Error = ();
        fn set_frequency_mhz(&mut self, f: u32) -> Result<(), ()> {
            self.set.push(f).map_err(|_| ())
        }
        fn stop(&mut self) -> Result<(), ()> {
            self.stops += 1;
            Ok(())
        }
    }

    struct Ramp(u32);
    impl FeedRate for Ramp {
        fn update(&mut self, _: &FrameObservation) -> u32 {
            self.0 += 20_000;
            self.0
        }
    }

    #[test]
    fn fixed_setpoint_is_written_once_and_validated() {
        assert_eq!(FixedSetpoint::new(49_999), Err(OutOfRange(49_999)));
        assert!(FixedSetpoint::new(80_001).is_err());
        let mut f = Feeder::new(Log::default(), FixedSetpoint::new(62_500).unwrap());
        let seen = FrameObservation::default();
        f.after_frame(&seen);
        f.after_frame(&seen);
        assert_eq!(&f.output().set[..], &[62_500]);
        f.stop();
        f.stop();
        assert_eq!(f.output().stops, 1);
        assert_eq!(f.current_mhz(), None);
        f.after_frame(&seen);
        assert_eq!(&f.output().set[..], &[62_500, 62_500]);
    }

    #[test]
    fn the_shared_controller_drives_the_output_each_frame() {
        let mut f = Feeder::new(
            Log::default(),
            ControlledRate::<8>::new(FeederConfig::jiang2019()).unwrap(),
        );
        // Few particles in view: the controller raises the frequency from its park setpoint.
        let mut seen = FrameObservation::default();
        seen.counts.frames = 1;
        seen.counts.in_view = 1;
        for k in 0..60 {
            seen.frame = k;
            f.after_frame(&seen);
        }
        let set = &f.output().set;
        assert_eq!(set[0], 50_000);
        assert!(set.windows(2).all(|w| w[1] > w[0]), "{set:?}");
        assert!(
            set.iter()
                .all(|&x| (FEEDER_MIN_MHZ..=FEEDER_MAX_MHZ).contains(&x))
        );
        assert_eq!(f.rate_mut().tick(0), f.current_mhz().unwrap());
    }

    #[test]
    fn controller_output_is_clamped_to_the_feeder_range() {
        let mut f = Feeder::new(Log::default(), Ramp(10_000));
        let seen = FrameObservation::default();
        for _ in 0..5 {
            f.after_frame(&seen);
        }
        // 30, 50, 70, 90, 110 Hz requested.
        assert_eq!(&f.output().set[..], &[50_000, 70_000, 80_000]);
    }
}
