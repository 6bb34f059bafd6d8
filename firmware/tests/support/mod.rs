//! Mocks shared by the firmware's host tests: a scripted line source, a slow serial link, a feeder
//! output that logs, and a board built from them with `embedded-hal-mock` pins.
#![allow(dead_code)]

pub mod probe;

use std::collections::VecDeque;
use std::convert::Infallible;

use embedded_hal_mock::eh1::digital::{Mock as Pin, State, Transaction as PinT};
use embedded_hal_nb::nb;
use embedded_hal_nb::serial::{ErrorType, Write};
use rebound_firmware::feeder::{Feeder, FixedSetpoint, FrequencyOutput};
use rebound_firmware::line::{LineEvent, LineSource};
use rebound_firmware::panel::{Panel, PanelConfig};
use rebound_firmware::station::Board;

/// An owned line event (the source lends its pixels to the firmware one row at a time).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Ev {
    Start(u32),
    Row(u32, u16, Vec<u16>),
    End(u32),
    Overrun,
}

/// Plays a script of events; `WouldBlock` every `stall`-th poll to exercise the non-blocking path.
#[derive(Debug, Default)]
pub struct ScriptedLines {
    pub events: VecDeque<Ev>,
    current: Option<Ev>,
    polls: usize,
    pub stall: usize,
}

impl ScriptedLines {
    pub fn new(events: Vec<Ev>) -> Self {
        Self {
            events: events.into(),
            ..Self::default()
        }
    }
    pub fn is_empty(&self) -> bool {
        self.events.is_empty()
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Overrun;

impl LineSource for ScriptedLines {
    type Error = Overrun;
    fn poll_event(&mut self) -> nb::Result<LineEvent<'_>, Overrun> {
        self.polls += 1;
        if self.stall > 0 && self.polls.is_multiple_of(self.stall) {
            return Err(nb::Error::WouldBlock);
        }
        self.current = self.events.pop_front();
        match &self.current {
            None => Err(nb::Error::WouldBlock),
            Some(Ev::Start(f)) => Ok(LineEvent::FrameStart { frame: *f }),
            Some(Ev::End(f)) => Ok(LineEvent::FrameEnd { frame: *f }),
            Some(Ev::Row(f, r, px)) => Ok(LineEvent::Row {
                frame: *f,
                row: *r,
                pixels: px,
            }),
            Some(Ev::Overrun) => Err(nb::Error::Other(Overrun)),
        }
    }
}

/// The events of a sequence of frames, rows in order.
pub fn script(frames: &[(u32, Vec<Vec<u16>>)]) -> Vec<Ev> {
    let mut ev = Vec::new();
    for (f, rows) in frames {
        ev.push(Ev::Start(*f));
        for (r, px) in rows.iter().enumerate() {
            ev.push(Ev::Row(*f, r as u16, px.clone()));
        }
        ev.push(Ev::End(*f));
    }
    ev
}

/// A serial link that takes at most `per_poll` bytes between two refills (`usize::MAX`: no limit).
#[derive(Debug, Default)]
pub struct SlowSerial {
    pub per_poll: usize,
    budget: usize,
    pub bytes: Vec<u8>,
}

impl SlowSerial {
    pub fn new(per_poll: usize) -> Self {
        Self {
            per_poll,
            budget: per_poll,
            bytes: Vec::new(),
        }
    }
    /// Time passes: the UART has emptied its FIFO.
    pub fn refill(&mut self) {
        self.budget = self.per_poll;
    }
}

impl ErrorType for SlowSerial {
    type Error = Infallible;
}

impl Write<u8> for SlowSerial {
    fn write(&mut self, b: u8) -> nb::Result<(), Infallible> {
        if self.budget == 0 {
            return Err(nb::Error::WouldBlock);
        }
        self.budget -= 1;
        self.bytes.push(b);
        Ok(())
    }
    fn flush(&mut self) -> nb::Result<(), Infallible> {
        Ok(())
    }
}

/// Logs every frequency written.
#[derive(Debug, Default)]
pub struct FreqLog {
    pub set: Vec<u32>,
    pub stops: usize,
}

impl FrequencyOutput for FreqLog {
    type Error = Infallible;
    fn set_frequency_mhz(&mut self, f: u32) -> Result<(), Infallible> {
        self.set.push(f);
        Ok(())
    }
    fn stop(&mut self) -> Result<(), Infallible> {
        self.stops += 1;
        Ok(())
    }
}

pub type MockBoard<S = ScriptedLines> = Board<S, SlowSerial, FreqLog, FixedSetpoint, Pin, Pin>;

/// A board playing `events` whose trigger reads `levels` at successive frame starts (debounce 1)
/// and whose LED expects `led` writes, in order.
pub fn board(events: Vec<Ev>, per_poll: usize, levels: &[bool], led: &[bool]) -> MockBoard {
    board_with(ScriptedLines::new(events), per_poll, levels, led)
}

/// The same with any line source.
pub fn board_with<S>(lines: S, per_poll: usize, levels: &[bool], led: &[bool]) -> MockBoard<S> {
    let st = |b: bool| if b { State::High } else { State::Low };
    let trig: Vec<PinT> = levels.iter().map(|&l| PinT::get(st(l))).collect();
    let led: Vec<PinT> = led.iter().map(|&l| PinT::set(st(l))).collect();
    Board {
        lines,
        serial: SlowSerial::new(per_poll),
        feeder: Feeder::new(
            FreqLog::default(),
            FixedSetpoint::new(60_000).expect("in range"),
        ),
        panel: Panel::new(
            Pin::new(&trig),
            Pin::new(&led),
            PanelConfig {
                active_high: true,
                debounce: 1,
            },
        ),
    }
}

/// Checks that the pin mocks saw exactly their expectations.
pub fn finish<S>(board: MockBoard<S>) -> (S, SlowSerial, FreqLog) {
    let Board {
        lines,
        serial,
        feeder,
        panel,
    } = board;
    let (mut t, mut l) = panel.release();
    t.done();
    l.done();
    (lines, serial, feeder.release().0)
}

/// A line fault to inject into a [`Faulty`] stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Inject {
    /// Row `row` of frame `frame` never arrives.
    Drop { frame: u32, row: u16 },
    /// Row `row` of frame `frame` arrives twice.
    Repeat { frame: u32, row: u16 },
}

/// Wraps a line source and injects dropped and repeated rows; stops after frame `last`.
#[derive(Debug)]
pub struct Faulty<S> {
    pub inner: S,
    pub inject: Vec<Inject>,
    pub last: u32,
    done: bool,
    pending: Option<(u32, u16)>,
    row: Vec<u16>,
}

impl<S: LineSource> Faulty<S> {
    pub fn new(inner: S, last: u32, inject: Vec<Inject>) -> Self {
        Self {
            inner,
            inject,
            last,
            done: false,
            pending: None,
            row: Vec::new(),
        }
    }
    pub fn is_done(&self) -> bool {
        self.done
    }
}

impl<S: LineSource> LineSource for Faulty<S> {
    type Error = S::Error;
    fn poll_event(&mut self) -> nb::Result<LineEvent<'_>, S::Error> {
        if self.done {
            return Err(nb::Error::WouldBlock);
        }
        if let Some((frame, row)) = self.pending.take() {
            return Ok(LineEvent::Row {
                frame,
                row,
                pixels: &self.row,
            });
        }
        loop {
            let (frame, row) = match self.inner.poll_event()? {
                LineEvent::Row { frame, row, pixels } => {
                    self.row.clear();
                    self.row.extend_from_slice(pixels);
                    (frame, row)
                }
                LineEvent::FrameEnd { frame } => {
                    self.done = frame >= self.last;
                    return Ok(LineEvent::FrameEnd { frame });
                }
                LineEvent::FrameStart { frame } => return Ok(LineEvent::FrameStart { frame }),
            };
            if self.inject.contains(&Inject::Drop { frame, row }) {
                continue;
            }
            if self.inject.contains(&Inject::Repeat { frame, row }) {
                self.pending = Some((frame, row));
            }
            return Ok(LineEvent::Row {
                frame,
                row,
                pixels: &self.row,
            });
        }
    }
}
