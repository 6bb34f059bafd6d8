//! `analyse frames` sizes the analyser for its input: the crowd capacities give exactly what the
//! sensor ones give where both fit, dense large frames lose no blob with them (and count what the
//! sensor ones cannot take), every blob is listed in detections.csv, and frames wider than the
//! widest analysed are refused with the limit.

use std::path::Path;

use rebound_host::image::{GrayImage, write_pgm};
use rebound_host::synthetic::blobs::{SyntheticScene, render_frame};
use rebound_host::synthetic::bounces::{Scene, SyntheticParticle};

use crate::support::{analyse, analyse_ok, scratch};

fn csv_rows(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(str::to_string)
        .collect()
}

/// The column `name` of a CSV file, as numbers, one per row.
fn column(path: &Path, name: &str) -> Vec<f64> {
    let rows = csv_rows(path);
    let i = rows[0].split(',').position(|c| c == name).unwrap();
    rows[1..]
        .iter()
        .map(|r| r.split(',').nth(i).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn crowd_capacities_give_the_sensor_results_where_both_fit() {
    let d = scratch("capacities");
    let frames = d.join("frames");
    std::fs::create_dir_all(&frames).unwrap();
    let mut s = Scene::jiang2019();
    for (k, x) in [60.0, 150.0, 240.0].into_iter().enumerate() {
        s.particles.push(SyntheticParticle {
            start_frame: 8 * k as u64,
            x0_px: x,
            y0_px: 300.0,
            v0: (0.05, 0.6),
            en: 0.5,
            et: 0.8,
            spin2_rev_s: 100.0,
            semi_major_px: 4.8,
            semi_minor_px: 3.5,
            orientation_deg: 20.0,
            after_frames: 40,
        });
    }
    let mut img = GrayImage::new(0, 0, 0);
    for k in 0..90 {
        s.render(k, &mut img);
        write_pgm(&img, &frames.join(format!("frame_{k:04}.pgm"))).unwrap();
    }
    let mut outs = Vec::new();
    for cap in ["sensor", "crowd"] {
        let out = d.join(cap);
        let rec = d.join(format!("{cap}.rec"));
        let run = analyse_ok(&[
            "frames",
            frames.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--capacity",
            cap,
            "--detections",
            "--records",
            rec.to_str().unwrap(),
            "--no-plots",
        ]);
        assert!(
            run.stderr.contains(&format!("capacities: {cap}")),
            "{}",
            run.stderr
        );
        outs.push((out, rec));
    }
    // The paper's frames pick the sensor capacities by themselves.
    let auto = d.join("auto");
    let run = analyse_ok(&[
        "frames",
        frames.to_str().unwrap(),
        "--out",
        auto.to_str().unwrap(),
        "--no-plots",
    ]);
    assert!(run.stderr.contains("capacities: sensor"), "{}", run.stderr);
    let ((a, ra), (b, rb)) = (&outs[0], &outs[1]);
    assert!(column(&a.join("frames.csv"), "blobs").iter().sum::<f64>() > 150.0);
    assert!(csv_rows(&a.join("collisions.csv")).len() > 1, "no impacts");
    for f in [
        "collisions.csv",
        "tracks.csv",
        "frames.csv",
        "detections.csv",
    ] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f}"
        );
    }
    assert_eq!(std::fs::read(ra).unwrap(), std::fs::read(rb).unwrap());
}

#[test]
fn dense_large_frames_lose_no_blob_and_every_blob_is_listed() {
    let d = scratch("dense");
    let frames = d.join("frames");
    std::fs::create_dir_all(&frames).unwrap();
    let scene = SyntheticScene {
        width: 1280,
        height: 1024,
        blobs: 1200,
        ..SyntheticScene::default()
    };
    let mut drawn = Vec::new();
    let mut img = GrayImage::new(1280, 1024, 10);
    for k in 0..3 {
        let f = render_frame(&scene, k).unwrap();
        img.pixels.copy_from_slice(&f.pixels);
        write_pgm(&img, &frames.join(format!("frame_{k}.pgm"))).unwrap();
        drawn.push(f.truth.len());
    }
    assert!(drawn.iter().all(|&n| n > 1000), "{drawn:?}");
    let out = d.join("out");
    let run = analyse_ok(&[
        "frames",
        frames.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--detections",
        "--no-plots",
    ]);
    assert!(run.stderr.contains("capacities: crowd"), "{}", run.stderr);
    let fr = out.join("frames.csv");
    let blobs = column(&fr, "blobs");
    assert_eq!(column(&fr, "blobs_unprocessed"), [0.0; 3]);
    // Frame 0 sets the first threshold (bootstrap); the others find every drawn particle.
    assert_eq!(blobs[0], 0.0);
    assert_eq!(blobs[1..], [drawn[1] as f64, drawn[2] as f64]);
    let det = out.join("detections.csv");
    let text = std::fs::read_to_string(&det).unwrap();
    assert!(
        text.starts_with(
            "frame,x_px,y_px,area_px,major_px,minor_px,orientation_deg,aspect,flags\n"
        )
    );
    let per_frame = column(&det, "frame");
    for (k, n) in blobs.iter().enumerate() {
        let listed = per_frame.iter().filter(|&&f| f == k as f64).count();
        assert_eq!(listed as f64, *n, "frame {k}");
    }
    assert!(column(&det, "area_px").iter().all(|&a| a >= 3.0));
    // The sensor capacities cannot take them: the overflow is counted per frame, and the list
    // holds only the blobs that were analysed.
    let small = d.join("small");
    analyse_ok(&[
        "frames",
        frames.to_str().unwrap(),
        "--out",
        small.to_str().unwrap(),
        "--capacity",
        "sensor",
        "--detections",
        "--no-plots",
    ]);
    let fr = small.join("frames.csv");
    let (b, u) = (column(&fr, "blobs"), column(&fr, "blobs_unprocessed"));
    assert_eq!(b[1..], blobs[1..]);
    for k in 1..3 {
        assert_eq!(u[k], b[k] - 64.0, "frame {k}");
    }
    assert_eq!(csv_rows(&small.join("detections.csv")).len(), 1 + 2 * 64);
}

#[test]
fn frames_wider_than_the_widest_analysed_are_refused_with_the_limit() {
    let d = scratch("too-wide");
    let img = GrayImage::new(4097, 2, 8);
    let path = d.join("wide.pgm");
    write_pgm(&img, &path).unwrap();
    let run = analyse(&[
        "frames",
        path.to_str().unwrap(),
        "--out",
        d.join("out").to_str().unwrap(),
    ]);
    assert!(!run.ok);
    assert!(run.stderr.contains("4096"), "{}", run.stderr);
    assert!(!run.stderr.contains("Error {") && !run.stderr.contains("panicked"));
    // A frame that fits the crowd rows but not the sensor rows, forced to the sensor capacities.
    let img = GrayImage::new(3000, 2, 8);
    write_pgm(&img, &path).unwrap();
    let run = analyse(&[
        "frames",
        path.to_str().unwrap(),
        "--out",
        d.join("out2").to_str().unwrap(),
        "--capacity",
        "sensor",
    ]);
    assert!(!run.ok);
    assert!(run.stderr.contains("2048"), "{}", run.stderr);
}

#[test]
fn bench_frames_dense_times_the_whole_command_and_writes_its_outputs() {
    let d = scratch("bench-dense");
    let frames = d.join("frames");
    let run = analyse_ok(&[
        "bench",
        "frames",
        "--dense",
        "2",
        "--repeats",
        "1",
        "--dir",
        frames.to_str().unwrap(),
    ]);
    assert!(run.stdout.contains("whole command"), "{}", run.stdout);
    let json: serde_json::Value = run
        .stdout
        .lines()
        .find_map(|l| serde_json::from_str(l).ok())
        .unwrap();
    let whole_s = json["whole_s"].as_f64().unwrap();
    assert!(whole_s >= json["analyse_s"].as_f64().unwrap(), "{json}");
    assert!(json["whole_gpixel_per_s"].as_f64().unwrap() > 0.0, "{json}");
    assert_eq!(json["blobs_unprocessed"], 0);
    assert_eq!(json["detections"], json["blobs"]);
    // The timed pass wrote what `analyse frames --detections --no-plots` writes.
    let out = frames.join("analysis");
    let listed = csv_rows(&out.join("detections.csv")).len() - 1;
    assert_eq!(listed as u64, json["detections"].as_u64().unwrap());
    assert!(out.join("tracks.csv").exists() && out.join("frames.csv").exists());
    std::fs::remove_dir_all(&d).ok();
}
