//! Stand-ins for the board-specific drivers: what the board binary uses until a board's HAL is
//! wired in, and what the budget uses to measure the station alone. Each says what replaces it.

use core::convert::Infallible;

use embedded_hal::digital::{ErrorType as PinErrorType, InputPin, OutputPin};
use embedded_hal_nb::nb;
use embedded_hal_nb::serial::{ErrorType, Write};

use crate::feeder::FrequencyOutput;

/// A serial writer that takes every byte at once and only counts it.
/// Replace by the HAL's UART transmitter (every HAL's `Tx` implements
/// `embedded_hal_nb::serial::Write<u8>`), or a USB CDC class for higher rates.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct CountingSerial {
    pub bytes: u64,
}

impl ErrorType for CountingSerial {
    type Error = Infallible;
}

impl Write<u8> for CountingSerial {
    fn write(&mut self, _word: u8) -> nb::Result<(), Infallible> {
        self.bytes += 1;
        Ok(())
    }
    fn flush(&mut self) -> nb::Result<(), Infallible> {
        Ok(())
    }
}

/// A trigger input held active. Replace by the GPIO input of the start/stop switch.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct HeldHigh;

impl PinErrorType for HeldHigh {
    type Error = Infallible;
}

impl InputPin for HeldHigh {
    fn is_high(&mut self) -> Result<bool, Infallible> {
        Ok(true)
    }
    fn is_low(&mut self) -> Result<bool, Infallible> {
        Ok(false)
    }
}

/// A status LED that remembers its state. Replace by the board's LED GPIO output.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct MemoryLed {
    pub on: bool,
}

impl PinErrorType for MemoryLed {
    type Error = Infallible;
}

impl OutputPin for MemoryLed {
    fn set_low(&mut self) -> Result<(), Infallible> {
        self.on = false;
        Ok(())
    }
    fn set_high(&mut self) -> Result<(), Infallible> {
        self.on = true;
        Ok(())
    }
}

/// A feeder drive that remembers the frequency. Replace by a timer whose auto-reload sets the
/// drive period (e.g. a TIM in PWM mode at 50 % duty, ARR = f_timer / f - 1), feeding the
/// feeder's power stage.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct MemoryDrive {
    pub millihertz: Option<u32>,
}

impl FrequencyOutput for MemoryDrive {
    type Error = Infallible;
    fn set_frequency_mhz(&mut self, millihertz: u32) -> Result<(), Infallible> {
        self.millihertz = Some(millihertz);
        Ok(())
    }
    fn stop(&mut self) -> Result<(), Infallible> {
        self.millihertz = None;
        Ok(())
    }
}
