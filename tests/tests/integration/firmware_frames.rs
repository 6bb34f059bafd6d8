//! The firmware against `analyse frames`, end to end: the same synthetic frames are written as
//! 16-bit PGM files and run through the host's frames pipeline (`rebound_host::analysis::frames`, what
//! `analyse frames` calls), and streamed line by line through the firmware station, whose serial
//! bytes are decoded with the shared decoder. The two record streams must be identical.

use std::convert::Infallible;
use std::path::PathBuf;

use embedded_hal::digital::{ErrorType as PinError, InputPin};
use embedded_hal_nb::nb;
use embedded_hal_nb::serial::{ErrorType, Write};
use rebound_firmware::deploy;
use rebound_firmware::feeder::{Feeder, FixedSetpoint};
use rebound_firmware::panel::{Panel, PanelConfig};
use rebound_firmware::pattern::{PatternConfig, TestPattern};
use rebound_firmware::placeholder::{MemoryDrive, MemoryLed};
use rebound_firmware::station::{Board, FaultPolicy};
use rebound_host::analysis::frames::{FramesOptions, analyse_frames};
use rebound_host::image::{FrameFormat, GrayImage, write_pgm};
use rebound_shared::record::{Decoder, Record};

const FRAMES: u32 = 60;

/// Active for the first `n` frame starts, then released (which ends the firmware's sequence).
struct ActiveFor(u32);
impl PinError for ActiveFor {
    type Error = Infallible;
}
impl InputPin for ActiveFor {
    fn is_high(&mut self) -> Result<bool, Infallible> {
        let on = self.0 > 0;
        self.0 = self.0.saturating_sub(1);
        Ok(on)
    }
    fn is_low(&mut self) -> Result<bool, Infallible> {
        self.is_high().map(|h| !h)
    }
}

/// Keeps every byte (a link fast enough for everything).
#[derive(Default)]
struct Capture(Vec<u8>);
impl ErrorType for Capture {
    type Error = Infallible;
}
impl Write<u8> for Capture {
    fn write(&mut self, b: u8) -> nb::Result<(), Infallible> {
        self.0.push(b);
        Ok(())
    }
    fn flush(&mut self) -> nb::Result<(), Infallible> {
        Ok(())
    }
}

fn pattern() -> TestPattern<{ deploy::WIDTH }, 64> {
    TestPattern::new(PatternConfig::jiang2019(40, 7), 0).expect("384 px fit")
}

#[test]
fn firmware_serial_stream_equals_analyse_frames_on_the_same_frames() {
    let dir: PathBuf =
        std::env::temp_dir().join(format!("rebound-fw-frames-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut p = pattern();
    let (w, h) = (p.config().width, p.config().height);
    for f in 0..FRAMES {
        let mut img = GrayImage::new(u32::from(w), u32::from(h), 10);
        for (r, row) in img.pixels.chunks_exact_mut(usize::from(w)).enumerate() {
            p.render_row(r as u16, row);
        }
        write_pgm(&img, &dir.join(format!("frame{f:04}.pgm"))).unwrap();
        p.advance();
    }
    let opts = FramesOptions::default();
    let mut host = Vec::new();
    let run = analyse_frames(
        std::slice::from_ref(&dir),
        &opts,
        &mut |r| host.push(*r),
        &mut |_, _| {},
    );
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(run.unwrap().frames, u64::from(FRAMES));

    // The firmware, configured exactly as `analyse frames` configures the analyser.
    let cfg = opts
        .analyser_config(FrameFormat {
            width: u32::from(w),
            height: u32::from(h),
            bit_depth: 10,
        })
        .unwrap();
    let mut st = Box::new(deploy::station_with(cfg, FaultPolicy::Truncate).unwrap());
    let mut b = Board {
        lines: pattern(),
        serial: Capture::default(),
        feeder: Feeder::new(MemoryDrive::default(), FixedSetpoint::new(60_000).unwrap()),
        panel: Panel::new(
            ActiveFor(FRAMES),
            MemoryLed::default(),
            PanelConfig {
                active_high: true,
                debounce: 1,
            },
        ),
    };
    // Frames 0..FRAMES acquired, then the start of the next one (trigger released) ends the sequence.
    while b.lines.frame() <= FRAMES || st.link().queued() > 0 {
        st.poll(&mut b);
        if b.lines.frame() == FRAMES + 1 && st.link().queued() == 0 {
            break;
        }
    }
    let mut dec = Decoder::new();
    let mut fw = Vec::new();
    dec.feed(&b.serial.0, &mut |r| fw.push(r));
    assert_eq!(dec.finish().dropped_frames, 0);
    let impacts = host
        .iter()
        .filter(|r| matches!(r, Record::Impact(_)))
        .count();
    assert!(
        impacts > 0 && host.len() > 1500,
        "{impacts} impacts of {} records",
        host.len()
    );
    assert_eq!(fw.len(), host.len());
    assert_eq!(fw, host);
}
