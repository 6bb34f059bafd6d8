//! The iterative threshold against a straightforward implementation of the paper's rule on the
//! pixel list (both readings of T0), and the frame-to-frame hand-over inside the front end.

use crate::reference;

use proptest::prelude::*;
use rebound_shared::{
    FrameSummary, FrontEnd, FrontEndConfig, InitialThreshold, Polarity, PolarityMode,
    iterative_threshold,
};
use reference::paper_threshold;

fn histogram(pixels: &[u16]) -> Vec<u32> {
    let mut h = vec![0u32; 1024];
    for &p in pixels {
        h[usize::from(p)] += 1;
    }
    h
}

/// Pixels from two or three normal-ish populations (the back-lit case) or uniform noise.
fn pixels() -> impl Strategy<Value = Vec<u16>> {
    let population = (0u16..1024, 0u16..80, 1usize..400);
    let mixture = proptest::collection::vec(population, 1..4).prop_flat_map(|pops| {
        let parts: Vec<_> = pops
            .into_iter()
            .map(|(mean, spread, n)| {
                proptest::collection::vec(-i32::from(spread)..=i32::from(spread), n).prop_map(
                    move |d| {
                        d.into_iter()
                            .map(|d| (i32::from(mean) + d).clamp(0, 1023) as u16)
                            .collect::<Vec<_>>()
                    },
                )
            })
            .collect();
        parts.prop_map(|p| p.concat())
    });
    prop_oneof![mixture, proptest::collection::vec(0u16..1024, 1..600)]
}

/// The hold rule on the pixel list: class means at least `min_contrast` apart, minority at least
/// `min_minority` pixels.
fn separates(px: &[u16], t: u16, min_contrast: u16, min_minority: u32) -> bool {
    let (lo, hi): (Vec<u16>, Vec<u16>) = px.iter().partition(|&&v| v <= t);
    if lo.is_empty() || hi.is_empty() {
        return false;
    }
    let mean = |v: &[u16]| v.iter().map(|&x| f64::from(x)).sum::<f64>() / v.len() as f64;
    (mean(&hi) - mean(&lo)).floor() >= f64::from(min_contrast)
        && lo.len().min(hi.len()) >= min_minority as usize
}

/// Back-light noise alone (uniform, half-width `noise`), or with a dark particle of `n` pixels.
fn backlit(noise: u16, particle: usize) -> impl Strategy<Value = Vec<u16>> {
    (
        proptest::collection::vec(800 - noise..=800 + noise, 64 - particle),
        proptest::collection::vec(100u16..200, particle),
    )
        .prop_map(|(a, b)| [a, b].concat())
}

proptest! {
    #![proptest_config(crate::proptest_config(400))]

    /// The hold rule itself: noise alone never replaces the threshold; a particle always does,
    /// with the paper's threshold. Also the front end against the reference rule on arbitrary
    /// contrast (the minority and contrast limits varied).
    #[test]
    fn noise_alone_holds_the_threshold_and_a_particle_replaces_it(
        (particle, px) in (1u16..=24, prop_oneof![Just(0usize), 3usize..20])
            .prop_flat_map(|(noise, particle)| (Just(particle), backlit(noise, particle))),
        min_contrast in 0u16..200,
        min_minority in 0u32..10,
    ) {
        let run = |px: &[u16], min_contrast: u16, min_minority: u32| {
            let cfg = FrontEndConfig {
                width: 8, height: 8, first_threshold: Some(300), min_contrast, min_minority,
                ..FrontEndConfig::jiang2019()
            };
            let mut fe = FrontEnd::<8, 16>::new(cfg).unwrap();
            let sink = &mut |_b| {};
            fe.begin_frame(0);
            for row in px.chunks(8) {
                fe.push_row(row, sink).unwrap();
            }
            fe.end_frame(sink)
        };
        let d = FrontEndConfig::jiang2019();
        let s = run(&px, d.min_contrast, d.min_minority);
        let paper = iterative_threshold(&histogram(&px), InitialThreshold::MidRange);
        if particle == 0 {
            prop_assert_eq!(s.next_threshold.map(|t| t.0), Some(300));
            prop_assert!(s.flags & FrameSummary::THRESHOLD_HELD != 0);
        } else {
            prop_assert_eq!(s.next_threshold.map(|t| t.0), paper);
            prop_assert!(s.flags & FrameSummary::THRESHOLD_HELD == 0);
        }
        let s = run(&px, min_contrast, min_minority);
        let want = paper.filter(|&t| separates(&px, t, min_contrast, min_minority));
        prop_assert_eq!(s.next_threshold.map(|t| t.0), want.or(Some(300)));
    }

    #[test]
    fn equals_the_paper_rule_on_pixels(px in pixels()) {
        let h = histogram(&px);
        prop_assert_eq!(iterative_threshold(&h, InitialThreshold::MidRange), paper_threshold(&px, false));
        prop_assert_eq!(iterative_threshold(&h, InitialThreshold::HalfRange), paper_threshold(&px, true));
    }

    /// The threshold of frame k is the one frame k + 1 is segmented with.
    #[test]
    fn frame_k_sets_frame_k_plus_1(px in proptest::collection::vec(0u16..1024, 64)) {
        let cfg = FrontEndConfig { width: 8, height: 8, first_threshold: Some(300), ..FrontEndConfig::jiang2019() };
        let mut fe = FrontEnd::<8, 16>::new(cfg).unwrap();
        let sink = &mut |_b| {};
        fe.begin_frame(0);
        for row in px.chunks(8) {
            fe.push_row(row, sink).unwrap();
        }
        let s0 = fe.end_frame(sink);
        prop_assert_eq!(s0.threshold, 300);
        // The paper's rule, then the hold rule on the pixel list (reference: float class means).
        let want = iterative_threshold(&histogram(&px), InitialThreshold::MidRange)
            .filter(|&t| separates(&px, t, cfg.min_contrast, cfg.min_minority));
        prop_assert_eq!(s0.next_threshold.map(|t| t.0), want.or(Some(300)));
        prop_assert_eq!(s0.flags & FrameSummary::THRESHOLD_HELD != 0, want.is_none());
        if let Some(t) = want {
            let low = px.iter().filter(|&&v| v <= t).count();
            let p = if low <= 32 { Polarity::DarkOnBright } else { Polarity::BrightOnDark };
            prop_assert_eq!(s0.next_threshold.map(|t| t.1), Some(p));
            fe.begin_frame(1);
            let s1 = fe.end_frame(sink);
            prop_assert_eq!((s1.threshold, s1.polarity), (t, p));
        }
    }
}

#[test]
fn the_two_readings_of_t0_on_a_back_lit_histogram() {
    // 900 background pixels around 800, 100 particle pixels around 150.
    let mut px: Vec<u16> = (0..900).map(|i| 780 + (i % 41) as u16).collect();
    px.extend((0..100).map(|i| 140 + (i % 21) as u16));
    let h = histogram(&px);
    let mid = iterative_threshold(&h, InitialThreshold::MidRange).unwrap();
    let half = iterative_threshold(&h, InitialThreshold::HalfRange).unwrap();
    // Mid-range starts between the classes and stays; the printed (Imax - Imin)/2 = 330 also
    // lies between them here, so both split the classes (the means are 150 and 800).
    let mean = |v: &[u16]| v.iter().map(|&x| f64::from(x)).sum::<f64>() / v.len() as f64;
    let (bg, fg) = px.split_at(900);
    assert_eq!(f64::from(mid), ((mean(bg) + mean(fg)) / 2.0).floor());
    assert!((160..780).contains(&half), "{half}");
    // A narrow bright histogram: (Imax - Imin)/2 falls below Imin and is clamped to it.
    let px: Vec<u16> = (0..200).map(|i| 700 + (i % 101) as u16).collect();
    let h = histogram(&px);
    assert_eq!(
        iterative_threshold(&h, InitialThreshold::HalfRange),
        paper_threshold(&px, true)
    );
    assert!(iterative_threshold(&h, InitialThreshold::HalfRange).unwrap() >= 700);
}

#[test]
fn polarity_fixed_is_kept_and_bit_depth_12_is_binned() {
    let cfg = FrontEndConfig {
        width: 4,
        height: 1,
        bit_depth: 12,
        polarity: PolarityMode::Fixed(Polarity::DarkOnBright),
        // One dark pixel is the whole minority here.
        min_minority: 1,
        ..FrontEndConfig::jiang2019()
    };
    let mut fe = FrontEnd::<4, 4>::new(cfg).unwrap();
    let sink = &mut |_b| {};
    fe.begin_frame(0);
    fe.push_row(&[4000, 4001, 4002, 100], sink).unwrap();
    let s = fe.end_frame(sink);
    let (t, p) = s.next_threshold.unwrap();
    assert_eq!(p, Polarity::DarkOnBright);
    assert!((100..4000).contains(&t) && t % 4 == 3, "{t}");
}
