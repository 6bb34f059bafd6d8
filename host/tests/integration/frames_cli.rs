//! `analyse frames` end to end on synthetic frames with known trajectories, and on bad input.

use std::path::Path;

use rebound_host::collisions::CollisionTable;
use rebound_host::image::{GrayImage, write_pgm, write_tiff_gray16};
use rebound_host::synthetic::bounces::{Scene, SyntheticParticle};

use crate::support::{Run, analyse, scratch};

/// Four separated particles falling onto y = 370, rebounding with en 0.3..0.6 and spins
/// 0..400 rev/s.
pub(crate) fn scene() -> Scene {
    let mut s = Scene::jiang2019();
    for (k, (x, en, spin)) in [
        (60.0, 0.3, 0.0),
        (150.0, 0.4, 100.0),
        (240.0, 0.5, 250.0),
        (320.0, 0.6, 400.0),
    ]
    .into_iter()
    .enumerate()
    {
        s.particles.push(SyntheticParticle {
            start_frame: 10 * k as u64,
            x0_px: x,
            y0_px: 8.0,
            v0: (0.05, 0.6),
            en,
            et: 0.8,
            spin2_rev_s: spin,
            semi_major_px: 4.8,
            semi_minor_px: 3.5,
            orientation_deg: 20.0,
            after_frames: 45,
        });
    }
    s
}

pub(crate) fn write_frames(s: &Scene, dir: &Path, n: u64) {
    let mut img = GrayImage::new(0, 0, 0);
    for k in 0..n {
        s.render(k, &mut img);
        write_pgm(&img, &dir.join(format!("frame_{k:04}.pgm"))).unwrap();
    }
}

/// What the paper's window-mean estimator should read for `p` around the lowest frame `k`:
/// mean velocities from the exact positions at k-26..k-1 and k+1..k+26 (window 25, guard 1).
fn window_mean_expectation(s: &Scene, p: &SyntheticParticle, k: u64) -> (f64, f64) {
    let pos = |f: u64| s.pose(p, f).unwrap();
    let (b0, b1, a0, a1) = (pos(k - 26), pos(k - 1), pos(k + 1), pos(k + 26));
    let v1 = ((b1.0 - b0.0) / 25.0, (b1.1 - b0.1) / 25.0);
    let v2 = ((a1.0 - a0.0) / 25.0, (a1.1 - a0.1) / 25.0);
    (v2.0.hypot(v2.1) / v1.0.hypot(v1.1), v2.1.abs() / v1.1.abs())
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn synthetic_bounces_are_measured_by_both_estimators() {
    let d = scratch("bounce");
    let s = scene();
    let frames = d.join("frames");
    std::fs::create_dir_all(&frames).unwrap();
    write_frames(&s, &frames, 190);
    let mut tables = Vec::new();
    for est in ["fit", "mean"] {
        let out = d.join(est);
        let stream = d.join(format!("{est}.rec"));
        let Run { ok, stdout, stderr } = analyse(&[
            "frames",
            frames.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--estimator",
            est,
            "--records",
            stream.to_str().unwrap(),
            "--no-plots",
        ]);
        assert!(ok, "{stderr}");
        assert!(
            stdout.contains("Statistics over 4 qualified of 4 impacts"),
            "{stdout}"
        );
        assert!(stderr.contains("190 frames of 384x384 10-bit"), "{stderr}");
        let t = CollisionTable::read(&out.join("collisions.csv")).unwrap();
        assert_eq!(t.rows.len(), 4, "{t:?}");
        for (row, p) in t.rows.iter().zip(&s.particles) {
            assert!(row.qualified, "{row:?}");
            let truth = s.impact(p).unwrap();
            // The analyser's impact frame is the lowest measured position.
            let lowest = [truth.frame.floor() as u64, truth.frame.ceil() as u64]
                .into_iter()
                .max_by(|a, b| {
                    s.pose(p, *a)
                        .unwrap()
                        .1
                        .total_cmp(&s.pose(p, *b).unwrap().1)
                })
                .unwrap();
            assert_eq!(row.impact_frame, lowest, "{row:?}");
            let (e, en) = if est == "fit" {
                (truth.e(), truth.en())
            } else {
                window_mean_expectation(&s, p, lowest)
            };
            assert!((row.e - e).abs() < 0.01, "{est}: e {} vs {e}", row.e);
            assert!((row.en - en).abs() < 0.01, "{est}: en {} vs {en}", row.en);
            if p.spin2_rev_s > 0.0 {
                let rel = (row.omega2 - p.spin2_rev_s).abs() / p.spin2_rev_s;
                assert!(rel < 0.05, "omega2 {} vs {}", row.omega2, p.spin2_rev_s);
            }
        }
        let sm = summary(&out);
        assert_eq!(sm["counts"]["frames"], 190);
        assert_eq!(sm["counts"]["tracked"], 4);
        assert_eq!(sm["counts"]["qualified"], 4);
        let tracks = std::fs::read_to_string(out.join("tracks.csv")).unwrap();
        // Each particle is seen in every frame of its life: ~100 frames falling, 45 after.
        assert!(
            tracks.lines().count() > 4 * 130,
            "{}",
            tracks.lines().count()
        );

        // The record stream of the same run gives the same collisions.csv.
        let again = d.join(format!("{est}-records"));
        let Run { ok, stderr, .. } = analyse(&[
            "records",
            stream.to_str().unwrap(),
            "--out",
            again.to_str().unwrap(),
            "--no-plots",
        ]);
        assert!(ok, "{stderr}");
        assert_eq!(
            std::fs::read_to_string(out.join("collisions.csv")).unwrap(),
            std::fs::read_to_string(again.join("collisions.csv")).unwrap()
        );
        tables.push(t);
    }
    // Under gravity the window means read the rebound low: the mean estimator gives a lower en.
    for (fit, mean) in tables[0].rows.iter().zip(&tables[1].rows) {
        assert!(mean.en < fit.en - 0.01, "mean {} fit {}", mean.en, fit.en);
    }

    // The qualification limits and the substrate line reach the analyser.
    for (flags, reason) in [
        (["--area-cv-max", "0.001"], "area_cv"),
        (["--substrate", "390"], "above_substrate"),
    ] {
        let out = d.join(reason);
        let mut args = vec![
            "frames",
            frames.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--no-plots",
        ];
        args.extend(flags);
        let Run { ok, stdout, stderr } = analyse(&args);
        assert!(ok, "{stderr}");
        assert!(
            stdout.contains("Statistics over 0 qualified of 4 impacts"),
            "{stdout}"
        );
        assert_eq!(summary(&out)["counts"]["rejected"][reason], 4, "{stdout}");
    }

    // The same frames as one multi-page 16-bit TIFF give the same impacts.
    let mut pages = Vec::new();
    let mut img = GrayImage::new(0, 0, 0);
    for k in 0..190 {
        s.render(k, &mut img);
        img.bit_depth = 16;
        pages.push(img.clone());
    }
    let tif = d.join("rec.tif");
    write_tiff_gray16(&pages, &tif).unwrap();
    let out = d.join("tiff");
    let Run { ok, stderr, .. } = analyse(&[
        "frames",
        tif.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--estimator",
        "fit",
    ]);
    assert!(ok, "{stderr}");
    let t = CollisionTable::read(&out.join("collisions.csv")).unwrap();
    let key = |t: &CollisionTable| {
        t.rows
            .iter()
            .map(|r| (r.impact_frame, r.en, r.e))
            .collect::<Vec<_>>()
    };
    assert_eq!(key(&t), key(&tables[0]));
    assert!(out.join("cdf_cor.svg").exists() && out.join("cdf_cor.png").exists());
    let _ = std::fs::remove_dir_all(&d);
}

fn assert_clean_error(args: &[&str], needles: &[&str]) {
    let Run { ok, stderr, .. } = analyse(args);
    assert!(!ok, "{args:?} succeeded");
    assert!(!stderr.contains("panicked"), "{stderr}");
    for n in needles {
        assert!(stderr.contains(n), "{args:?}: `{n}` not in: {stderr}");
    }
}

#[test]
fn bad_frames_are_clear_errors() {
    let d = scratch("bad");
    let out = d.join("out");
    let out = out.to_str().unwrap();
    let mut img = GrayImage::new(32, 24, 10);
    img.pixels.fill(800);

    let empty = d.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    assert_clean_error(
        &["frames", empty.to_str().unwrap(), "--out", out],
        &["empty", "no frames"],
    );

    let cut = d.join("cut");
    std::fs::create_dir_all(&cut).unwrap();
    write_pgm(&img, &cut.join("f1.pgm")).unwrap();
    let bytes = std::fs::read(cut.join("f1.pgm")).unwrap();
    std::fs::write(cut.join("f2.pgm"), &bytes[..bytes.len() - 100]).unwrap();
    assert_clean_error(
        &["frames", cut.to_str().unwrap(), "--out", out],
        &["f2.pgm", "truncated"],
    );

    let size = d.join("size");
    std::fs::create_dir_all(&size).unwrap();
    write_pgm(&img, &size.join("f1.pgm")).unwrap();
    write_pgm(&GrayImage::new(32, 25, 10), &size.join("f2.pgm")).unwrap();
    assert_clean_error(
        &["frames", size.to_str().unwrap(), "--out", out],
        &["f2.pgm", "32x25", "32x24"],
    );

    let maxval = d.join("maxval");
    std::fs::create_dir_all(&maxval).unwrap();
    std::fs::write(maxval.join("f1.pgm"), b"P5 2 2 0\n\0\0\0\0").unwrap();
    assert_clean_error(
        &["frames", maxval.to_str().unwrap(), "--out", out],
        &["f1.pgm", "maxval 0"],
    );
    std::fs::write(maxval.join("f1.pgm"), b"P5 2 2 70000\n\0\0\0\0\0\0\0\0").unwrap();
    assert_clean_error(
        &["frames", maxval.to_str().unwrap(), "--out", out],
        &["f1.pgm", "maxval 70000"],
    );

    let header = d.join("header");
    std::fs::create_dir_all(&header).unwrap();
    std::fs::write(header.join("f1.pgm"), b"P7 garbage").unwrap();
    assert_clean_error(
        &["frames", header.to_str().unwrap(), "--out", out],
        &["f1.pgm", "bad header"],
    );

    let tif = d.join("bad.tif");
    let mut tbytes = Vec::new();
    {
        let mut c = std::io::Cursor::new(&mut tbytes);
        let mut enc = tiff::encoder::TiffEncoder::new(&mut c).unwrap();
        enc.write_image::<tiff::encoder::colortype::RGB8>(2, 2, &[0; 12])
            .unwrap();
    }
    std::fs::write(&tif, &tbytes).unwrap();
    assert_clean_error(
        &["frames", tif.to_str().unwrap(), "--out", out],
        &["bad.tif", "unsupported"],
    );
    std::fs::write(&tif, &tbytes[..tbytes.len() / 3]).unwrap();
    assert_clean_error(
        &["frames", tif.to_str().unwrap(), "--out", out],
        &["bad.tif"],
    );

    assert_clean_error(
        &[
            "frames",
            cut.join("f1.pgm").to_str().unwrap(),
            "--out",
            out,
            "--window",
            "1",
        ],
        &["refuses", "window", "at least 2"],
    );
    let _ = std::fs::remove_dir_all(&d);
}
