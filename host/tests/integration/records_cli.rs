//! `analyse records` end to end: a record stream (clean, damaged, cut, from stdin) becomes the
//! analysis folder, with drops counted and every intact record kept.

use std::path::Path;

use rebound_host::analysis::record_stream::StreamWriter;
use rebound_host::collisions::CollisionTable;
use rebound_shared::record::{
    Estimator, FrameRecord, ImpactRecord, Record, Reject, TrackPoint, Velocities,
};

use crate::support::{Run, analyse_with, scratch};

fn q(px: f64) -> i32 {
    (px * 65536.0).round() as i32
}

/// 30 impacts (every third rejected for aspect cv), each with its frame summary and a point.
fn records() -> Vec<Record> {
    let mut v = Vec::new();
    for k in 0..30u32 {
        v.push(Record::Frame(FrameRecord {
            frame: k,
            threshold: 400,
            polarity: 1,
            rows: 384,
            blobs: 2,
            births: 1,
            impacts: 1,
            ..FrameRecord::default()
        }));
        v.push(Record::TrackPoint(TrackPoint {
            track: k,
            frame: k,
            cx_q8: 200 * 256,
            cy_q8: 300 * 256,
            area: 53,
            aspect_q16: 90_440,
            ..TrackPoint::default()
        }));
        let en = 0.3 + 0.01 * f64::from(k);
        let vel = Velocities {
            v1x_q16: q(0.3),
            v1y_q16: q(3.6),
            v2x_q16: q(0.9),
            v2y_q16: q(-3.6 * en),
        };
        let v1 = 0.3f64.hypot(3.6);
        let v2 = 0.9f64.hypot(3.6 * en);
        v.push(Record::Impact(ImpactRecord {
            track: k,
            impact_frame: 100 + k,
            estimator: Estimator::WindowMean,
            window: 25,
            guard: 1,
            reject: Reject(if k % 3 == 0 { Reject::ASPECT_CV } else { 0 }),
            mean: vel,
            fit: vel,
            e_q16: (v2 / v1 * 65536.0) as u32,
            en_q16: (en * 65536.0) as u32,
            et_q16: 3 * 65536,
            omega2_q8: (100 + 10 * k) * 256 * 72, // 72 q8 units per rev/s at 5000 fps
            area_cv_q16: 2000,
            aspect_cv_q16: if k % 3 == 0 { 9000 } else { 1000 },
            ..ImpactRecord::default()
        }));
    }
    v
}

fn encode(recs: &[Record]) -> (Vec<u8>, Vec<std::ops::Range<usize>>) {
    let mut bytes = Vec::new();
    let mut ranges = Vec::new();
    for r in recs {
        let mut w = StreamWriter::new(Vec::new(), "mem");
        w.write(r).unwrap();
        let one = w.finish().unwrap();
        ranges.push(bytes.len()..bytes.len() + one.len());
        bytes.extend(one);
    }
    (bytes, ranges)
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn clean_stream_from_file_writes_every_output() {
    let d = scratch("clean");
    let (bytes, _) = encode(&records());
    let input = d.join("capture.bin");
    std::fs::write(&input, &bytes).unwrap();
    let out = d.join("out");
    let Run { ok, stdout, stderr } = analyse_with(
        &[
            "records",
            input.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--no-plots",
        ],
        None,
    );
    assert!(ok, "{stderr}");
    assert!(stderr.contains("90 records"), "{stderr}");
    assert!(
        stdout.contains("Statistics over 20 qualified of 30 impacts"),
        "{stdout}"
    );
    let t = CollisionTable::read(&out.join("collisions.csv")).unwrap();
    assert_eq!(t.rows.len(), 30);
    assert_eq!(t.qualified().count(), 20);
    let s = summary(&out);
    assert_eq!(s["counts"]["frames"], 30);
    assert_eq!(s["counts"]["detected"], 60);
    assert_eq!(s["counts"]["rejected"]["aspect_cv"], 10);
    assert!(s["counts"].get("dropped").is_none(), "{}", s["counts"]);
    let tracks = std::fs::read_to_string(out.join("tracks.csv")).unwrap();
    assert!(tracks.starts_with("particle,frame,x_px,y_px,area_px,aspect,orientation_deg\n"));
    assert_eq!(tracks.lines().count(), 31);
    assert!(out.join("frames.csv").exists() && out.join("report.txt").exists());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn damaged_stream_from_stdin_counts_drops_and_keeps_the_rest() {
    let d = scratch("damaged");
    let mut recs = records();
    // The sender reports link drops in its frame records (every tenth: 2 track points, 1 impact).
    for r in recs.iter_mut() {
        if let Record::Frame(f) = r
            && f.frame % 10 == 5
        {
            f.link_dropped = [2, 1, 0];
        }
    }
    let (mut bytes, ranges) = encode(&recs);
    // Flip a byte inside impact 4 (record 3*4+2) and a track point (record 7), then cut the tail
    // in the middle of the last record.
    for k in [14usize, 7] {
        let r = &ranges[k];
        bytes[r.start + 5] ^= 0xff;
    }
    let last = ranges.last().unwrap();
    bytes.truncate(last.start + (last.end - last.start) / 2);
    let out = d.join("out");
    let Run { ok, stderr, .. } = analyse_with(
        &[
            "records",
            "-",
            "--out",
            out.to_str().unwrap(),
            "--bins",
            "3",
        ],
        Some(&bytes),
    );
    assert!(ok, "{stderr}");
    assert!(
        stderr.contains("87 records") && stderr.contains("dropped 3"),
        "{stderr}"
    );
    let t = CollisionTable::read(&out.join("collisions.csv")).unwrap();
    // 30 impacts, minus the flipped one (track 4) and the cut one (track 29).
    let tracks: Vec<u64> = t.rows.iter().map(|r| r.track).collect();
    let want: Vec<u64> = (0..30).filter(|k| *k != 4 && *k != 29).collect();
    assert_eq!(tracks, want);
    let s = summary(&out);
    assert_eq!(s["counts"]["dropped"]["stream_frames"], 3);
    assert_eq!(s["counts"]["dropped"]["link_dropped_track_points"], 6);
    assert_eq!(s["counts"]["dropped"]["link_dropped_impacts"], 3);
    assert!(s["counts"]["dropped"].get("link_dropped_frames").is_none());
    let frames = std::fs::read_to_string(out.join("frames.csv")).unwrap();
    assert!(
        frames
            .lines()
            .next()
            .unwrap()
            .contains("link_dropped_track_points")
    );
    assert!(out.join("cdf_cor.png").exists() && out.join("trend_omega2.svg").exists());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn missing_file_and_bad_flags_are_clear_errors() {
    let d = scratch("errors");
    let out = d.join("out");
    let Run { ok, stderr, .. } = analyse_with(
        &[
            "records",
            "/nonexistent/cap.bin",
            "--out",
            out.to_str().unwrap(),
        ],
        None,
    );
    assert!(!ok && stderr.contains("/nonexistent/cap.bin"), "{stderr}");
    let Run { ok, stderr, .. } = analyse_with(
        &[
            "records",
            "-",
            "--out",
            out.to_str().unwrap(),
            "--scale",
            "0",
        ],
        Some(b""),
    );
    assert!(!ok && stderr.contains("--scale"), "{stderr}");
    let Run { ok, stderr, .. } = analyse_with(
        &[
            "records",
            "-",
            "--out",
            out.to_str().unwrap(),
            "--reference",
            "steel",
        ],
        Some(b""),
    );
    assert!(!ok && stderr.contains("steel"), "{stderr}");
    let _ = std::fs::remove_dir_all(&d);
}
