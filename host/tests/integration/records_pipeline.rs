//! Rendered frames -> shared analyser -> wire bytes (partly damaged) -> decoder -> host rows.

use rebound_host::analysis::rows::{RecordRows, Units, write_tracks};
use rebound_host::collisions::CollisionTable;
use rebound_host::experiment::GRAVITY;
use rebound_host::image::GrayImage;
use rebound_host::synthetic::bounces::{Scene, SyntheticParticle};
use rebound_shared::analyser::{Analyser, AnalyserConfig};
use rebound_shared::record::{Decoder, MAX_ENCODED_LEN, Record, encode};

const SIDE: usize = 128;

/// One elliptical dark particle on 128 x 128 frames: falls at 3.6 px/frame when it impacts at
/// frame 32.3 with its centroid on y = 110 (the substrate line 3.3 px lower) and rebounds with
/// (0.9, -1.5) px/frame.
fn scene() -> Scene {
    let mut s = Scene::jiang2019();
    (s.width, s.height) = (SIDE as u32, SIDE as u32);
    (s.background, s.foreground) = (900, 150);
    s.substrate_y_px = 113.3;
    let m_per_s = |px_per_frame: f64| px_per_frame * s.frame_rate_hz / (s.scale_px_per_mm * 1e3);
    let (g, t) = (g_px(&s), 32.3);
    s.particles.push(SyntheticParticle {
        start_frame: 0,
        x0_px: 50.0 - 0.1 * t,
        y0_px: 110.0 - 3.6 * t + 0.5 * g * t * t,
        v0: (m_per_s(0.1), m_per_s(3.6 - g * t)),
        en: 1.5 / 3.6,
        et: 9.0,
        spin2_rev_s: 0.0,
        semi_major_px: 4.5,
        semi_minor_px: 3.3,
        orientation_deg: 0.0,
        after_frames: 1000,
    });
    s
}

/// Gravity of `s` in px/frame^2.
fn g_px(s: &Scene) -> f64 {
    GRAVITY * s.scale_px_per_mm * 1e3 / (s.frame_rate_hz * s.frame_rate_hz)
}

fn analyse() -> Vec<Record> {
    let mut cfg = AnalyserConfig::jiang2019();
    cfg.frontend.width = SIDE as u16;
    cfg.frontend.height = SIDE as u16;
    let mut an = Analyser::<SIDE, 16, 16>::new(cfg).expect("valid config");
    let mut out = Vec::new();
    let s = scene();
    let mut img = GrayImage::new(0, 0, 0);
    for k in 0..75 {
        s.render(u64::from(k), &mut img);
        an.begin_frame(k);
        for row in img.pixels.chunks_exact(SIDE) {
            an.push_row(row, &mut |r| out.push(*r))
                .expect("row of the configured width");
        }
        an.end_frame(&mut |r| out.push(*r));
    }
    an.finish(&mut |r| out.push(*r));
    out
}

#[test]
fn damaged_stream_keeps_every_intact_record_and_converts_to_si() {
    let s = scene();
    let truth = s.impact(&s.particles[0]).expect("it reaches the substrate");
    assert!((truth.frame - 32.3).abs() < 1e-9, "{}", truth.frame);
    let records = analyse();
    let mut bytes = Vec::new();
    let mut spans = Vec::new();
    let mut buf = [0u8; MAX_ENCODED_LEN];
    for r in &records {
        let n = encode(r, &mut buf).expect("buffer large enough");
        spans.push((bytes.len(), n));
        bytes.extend_from_slice(&buf[..n]);
    }
    // Damage three track points early in the stream (flip a byte inside each).
    let damaged: Vec<usize> = records
        .iter()
        .enumerate()
        .filter(|(_, r)| matches!(r, Record::TrackPoint(_)))
        .map(|(i, _)| i)
        .skip(3)
        .step_by(5)
        .take(3)
        .collect();
    for &i in &damaged {
        let (start, n) = spans[i];
        bytes[start + n / 2] ^= 0x5a;
    }
    let mut d = Decoder::new();
    let mut rows = RecordRows::default();
    let mut got = Vec::new();
    d.feed(&bytes, &mut |r| {
        rows.push(&r);
        got.push(r);
    });
    let stats = d.finish();
    assert_eq!(stats.dropped_frames, 3);
    let want: Vec<Record> = records
        .iter()
        .enumerate()
        .filter(|(i, _)| !damaged.contains(i))
        .map(|(_, r)| *r)
        .collect();
    assert_eq!(got, want);

    // Host rows in SI units.
    assert_eq!(rows.frames.len(), 75);
    assert_eq!(rows.impacts.len(), 1);
    let units = Units::default();
    let table = rows.collision_table(&units).expect("columns fit");
    let row = &table.rows[0];
    assert!(row.qualified, "{:?}", table.extra[0]);
    // The paper's estimator: the means over 25 frames; v1n is the fall speed at the window's middle.
    let v1n_px = 3.6 + g_px(&s) * (row.impact_frame as f64 - 32.3 - 13.5);
    let v1n = v1n_px * 5000.0 / 28_400.0;
    assert!((row.v1n - v1n).abs() < 0.003, "{} vs {v1n}", row.v1n);
    assert!(row.v2t > 0.0 && row.v1t > 0.0);
    assert!(row.en > 0.3 && row.en < 0.45, "{}", row.en);
    let en_fit = table.extra_f64("en_fit").expect("column")[0];
    assert!(en_fit > row.en, "fit {en_fit} vs mean {}", row.en);

    let mut csv = Vec::new();
    table.write_to(&mut csv).expect("in memory");
    let back = CollisionTable::read_from(&csv[..], "mem").expect("reads back");
    assert_eq!(back.rows.len(), 1);
    let mut tracks = Vec::new();
    write_tracks(&rows.tracks, &mut tracks).expect("in memory");
    let lines = String::from_utf8(tracks).expect("utf8").lines().count();
    assert_eq!(lines, 1 + rows.tracks.len());
}
