//! The feeder output.
//!
//! A vibratory (electromagnetic) feeder is a spring-mass system driven near its resonance; its
//! throughput is set by the *drive frequency* (50-80 Hz here) relative to that resonance, not by the
//! mean of a square wave. On an MCU that frequency is a timer's period (auto-reload), not its
//! compare register, so `embedded_hal::pwm::SetDutyCycle` (which only sets the compare value at a
//! fixed period) is the wrong abstraction; [`FrequencyOutput`] is a small trait of its own that a
//! board implements on a timer (or on the frequency input of the feeder's drive controller).
//!
//! The setpoint comes from a [`FeedRate`]: [`FixedSetpoint`] for now; the feeder-rate controller in
//! `rebound-shared` will implement the same trait from the frame summaries.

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
