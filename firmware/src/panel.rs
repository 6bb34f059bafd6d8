//! Trigger input and status LED (`embedded_hal::digital`).
//!
//! The trigger gates acquisition: while it is active, frames are analysed. It is sampled once per
//! frame start, so acquisition always starts and stops on a frame boundary (the analyser never sees
//! half a frame), and a change is accepted only after `debounce` consecutive frame starts agree
//! (at 5000 fps, 25 frames are 5 ms: longer than a push button's bounce).
//! The LED is on while acquiring.

use embedded_hal::digital::{InputPin, OutputPin};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PanelConfig {
    /// Trigger level that means "acquire".
    pub active_high: bool,
    /// Consecutive frame-start samples needed to change state (>= 1).
    pub debounce: u8,
}

impl Default for PanelConfig {
    fn default() -> Self {
        Self {
            active_high: true,
            debounce: 25,
        }
    }
}

#[derive(Debug)]
pub struct Panel<T, L> {
    trigger: T,
    led: L,
    config: PanelConfig,
    acquiring: bool,
    agreeing: u8,
    errors: u32,
}

impl<T: InputPin, L: OutputPin> Panel<T, L> {
    pub fn new(trigger: T, led: L, config: PanelConfig) -> Self {
        Self {
            trigger,
            led,
            config,
            acquiring: false,
            agreeing: 0,
            errors: 0,
        }
    }

    pub const fn acquiring(&self) -> bool {
        self.acquiring
    }

    /// Pin errors (a failed trigger read counts as "not active": stop rather than run unobserved).
    pub const fn errors(&self) -> u32 {
        self.errors
    }

    /// Samples the trigger at a frame start; returns whether this frame is to be acquired.
    pub fn sample(&mut self) -> bool {
        let level = match self.trigger.is_high() {
            Ok(high) => high == self.config.active_high,
            Err(_) => {
                self.errors = self.errors.saturating_add(1);
                false
            }
        };
        if level == self.acquiring {
            self.agreeing = 0;
        } else {
            self.agreeing = self.agreeing.saturating_add(1);
            if self.agreeing >= self.config.debounce.max(1) {
                self.acquiring = level;
                self.agreeing = 0;
                let r = if level {
                    self.led.set_high()
                } else {
                    self.led.set_low()
                };
                if r.is_err() {
                    self.errors = self.errors.saturating_add(1);
                }
            }
        }
        self.acquiring
    }

    pub fn release(self) -> (T, L) {
        (self.trigger, self.led)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use embedded_hal_mock::eh1::digital::{Mock, State, Transaction as T};

    #[test]
    fn debounced_start_and_stop_drive_the_led() {
        let trigger = Mock::new(&[
            T::get(State::High),
            T::get(State::Low), // bounce: resets the count
            T::get(State::High),
            T::get(State::High), // second agreeing sample: start
            T::get(State::High),
            T::get(State::Low),
            T::get(State::Low), // stop
        ]);
        let led = Mock::new(&[T::set(State::High), T::set(State::Low)]);
        let mut p = Panel::new(
            trigger,
            led,
            PanelConfig {
                active_high: true,
                debounce: 2,
            },
        );
        let seen: heapless::Vec<bool, 8> = (0..7).map(|_| p.sample()).collect();
        assert_eq!(&seen[..], &[false, false, false, true, true, true, false]);
        let (mut t, mut l) = p.release();
        t.done();
        l.done();
    }

    #[test]
    fn active_low_trigger() {
        let trigger = Mock::new(&[T::get(State::Low)]);
        let led = Mock::new(&[T::set(State::High)]);
        let mut p = Panel::new(
            trigger,
            led,
            PanelConfig {
                active_high: false,
                debounce: 1,
            },
        );
        assert!(p.sample());
        let (mut t, mut l) = p.release();
        t.done();
        l.done();
    }
}
