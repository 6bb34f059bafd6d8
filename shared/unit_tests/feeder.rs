extern crate std;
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
fn run(c: &mut Controller, s: &mut Signals<8>, p: &mut Plant, start: u32, frames: u32) -> Vec<u32> {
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
    assert!(FeederConfig::seed().validate().is_ok());
    let mut c = FeederConfig::seed();
    c.park_mhz = 90_000;
    assert_eq!(Controller::new(c).unwrap_err(), FeederConfigError::Park);
    let mut c = FeederConfig::seed();
    c.min_mhz = 81_000;
    assert_eq!(Controller::new(c).unwrap_err(), FeederConfigError::Range);
    let mut c = FeederConfig::seed();
    c.delay_blocks = DELAY_RING as u32;
    assert_eq!(Controller::new(c).unwrap_err(), FeederConfigError::Delay);
}

#[test]
fn settles_within_2_s_after_a_step_in_the_release_gain() {
    let mut c = Controller::new(FeederConfig::seed()).unwrap();
    let mut s = Signals::<8>::seed_camera();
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
    let mut c = Controller::new(FeederConfig::seed()).unwrap();
    let mut s = Signals::<8>::seed_camera();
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
    let mut c = Controller::new(FeederConfig::seed()).unwrap();
    let mut s = Signals::<8>::seed_camera();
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
    let mut c = Controller::new(FeederConfig::seed()).unwrap();
    let mut s = Signals::<8>::seed_camera();
    let mut p = Plant::new(1.0);
    run(&mut c, &mut s, &mut p, 0, 20_000);
    assert!(c.setpoint_mhz() > 60_000);
    assert_eq!(c.update(&s, 20_000 + 5000), 50_000);
}

#[test]
fn ambiguity_above_the_ceiling_lowers_the_target() {
    let mut c = Controller::new(FeederConfig::seed()).unwrap();
    let before = c.telemetry().target_q8;
    let mut s = Signals::<8>::seed_camera();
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
        let mut cfg = FeederConfig::seed();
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
