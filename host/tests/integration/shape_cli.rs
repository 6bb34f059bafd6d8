//! `analyse shape` end to end: a grey PGM of one particle, the outputs it writes, a CT stack.

use rebound_host::image::{GrayImage, write_pgm, write_tiff_gray16};
use rebound_host::particle::set::{load_dir, read_clump};

use crate::support::{analyse, scratch};

#[test]
fn grey_image_to_clump_superquadric_report_and_overlay() {
    let dir = scratch("grey");
    // A dark ellipse (semi-axes 50 x 30 px) on a bright, noisy-free 10-bit background.
    let mut img = GrayImage::new(160, 120, 10);
    for y in 0..120u32 {
        for x in 0..160u32 {
            let (u, v) = (
                (x as f64 + 0.5 - 80.0) / 50.0,
                (y as f64 + 0.5 - 60.0) / 30.0,
            );
            img.set(
                x,
                y,
                if u * u + v * v < 1.0 {
                    150
                } else {
                    800 + (x % 7) as u16
                },
            );
        }
    }
    let path = dir.join("particle.pgm");
    write_pgm(&img, &path).unwrap();
    let out = dir.join("out");
    let missing = analyse(&[
        "shape",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!missing.ok, "the pixel size is required");
    let run = analyse(&[
        "shape",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--um-per-px",
        "2",
    ]);
    assert!(run.ok, "{}", run.stderr);
    for f in [
        "clump.csv",
        "superquadric.toml",
        "superquadric.json",
        "report.json",
        "report.md",
        "overlay.svg",
        "overlay.png",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    // Full axes 200 x 120 um at 2 um/px.
    assert!(
        (report["major_um"].as_f64().unwrap() - 200.0).abs() < 3.0,
        "{report}"
    );
    assert!(
        (report["minor_um"].as_f64().unwrap() - 120.0).abs() < 3.0,
        "{report}"
    );
    let spheres = read_clump(&out.join("clump.csv")).unwrap();
    assert_eq!(spheres.len() as u64, report["n_spheres"].as_u64().unwrap());
    // S1 of an ellipse has the minor semi-axis as radius: 60 um.
    assert!(
        (spheres[0].radius - 60e-6).abs() < 3e-6,
        "{}",
        spheres[0].radius
    );
    let sq: toml::Table =
        toml::from_str(&std::fs::read_to_string(out.join("superquadric.toml")).unwrap()).unwrap();
    assert!((sq["c"].as_float().unwrap() - 100e-6).abs() < 2e-6);
    // The clump file is what a shape set reads.
    let set_dir = scratch("set");
    std::fs::copy(out.join("clump.csv"), set_dir.join("p01.csv")).unwrap();
    assert_eq!(load_dir(&set_dir).unwrap()[0].spheres, spheres);
}

#[test]
fn ct_stack_as_multi_page_tiff_starts_at_step_4() {
    let dir = scratch("ct");
    // A 40 x 24 x 24 voxel capsule: a chain of spheres along x.
    let pages: Vec<GrayImage> = (0..24u32)
        .map(|z| {
            let mut p = GrayImage::new(40, 24, 8);
            for y in 0..24u32 {
                for x in 0..40u32 {
                    let (fx, fy, fz) = (x as f64 + 0.5, y as f64 + 0.5, z as f64 + 0.5);
                    let ax = fx.clamp(12.0, 28.0);
                    let d2 = (fx - ax).powi(2) + (fy - 12.0).powi(2) + (fz - 12.0).powi(2);
                    p.set(x, y, if d2 < 100.0 { 255 } else { 0 });
                }
            }
            p
        })
        .collect();
    let stack = dir.join("stack.tif");
    write_tiff_gray16(&pages, &stack).unwrap();
    let out = dir.join("out");
    let run = analyse(&[
        "shape",
        "--ct",
        stack.to_str().unwrap(),
        "--um-per-voxel",
        "1.5",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(run.ok, "{}", run.stderr);
    let spheres = read_clump(&out.join("clump.csv")).unwrap();
    assert!(spheres.len() >= 2);
    assert!(
        (spheres[0].radius - 15e-6).abs() < 1.6e-6,
        "{}",
        spheres[0].radius
    );
    // The same stack as a folder of slices (names sort in z order) gives the same clump.
    let slices = dir.join("slices");
    std::fs::create_dir_all(&slices).unwrap();
    for (z, page) in pages.iter().enumerate() {
        write_pgm(page, &slices.join(format!("slice{z:03}.pgm"))).unwrap();
    }
    let out2 = dir.join("out2");
    let run = analyse(&[
        "shape",
        "--ct",
        slices.to_str().unwrap(),
        "--um-per-voxel",
        "1.5",
        "--out",
        out2.to_str().unwrap(),
    ]);
    assert!(run.ok, "{}", run.stderr);
    assert_eq!(read_clump(&out2.join("clump.csv")).unwrap(), spheres);
}

#[test]
fn builtin_p3_writes_the_seed_comparison() {
    let out = scratch("p3");
    let run = analyse(&["shape", "--builtin", "P3", "--out", out.to_str().unwrap()]);
    assert!(run.ok, "{}", run.stderr);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let blocky = analyse(&[
        "shape",
        "--builtin",
        "P3",
        "--blockiness",
        "3,2.5",
        "--out",
        out.join("b").to_str().unwrap(),
    ]);
    assert!(blocky.ok, "{}", blocky.stderr);
    let sq: toml::Table =
        toml::from_str(&std::fs::read_to_string(out.join("b/superquadric.toml")).unwrap()).unwrap();
    assert_eq!(
        (sq["n1"].as_float(), sq["n2"].as_float()),
        (Some(3.0), Some(2.5))
    );
    assert!(md.contains("| spheres |") && md.contains("| 33 |"), "{md}");
}

#[test]
fn simulate_draws_shapes_from_a_set_and_uses_the_built_in_clumps() {
    let set = scratch("sim-set");
    let big = "x,y,z,r\n-3e-5,0,0,4e-5\n5e-5,0,0,2e-5\n";
    let small = "x,y,z,r\n0,0,0,3e-5\n0,4.5e-5,0,1.5e-5\n0,-4.5e-5,0,1.5e-5\n";
    std::fs::write(set.join("a.csv"), big).unwrap();
    std::fs::write(set.join("b.csv"), small).unwrap();
    let out = set.join("out");
    let run = analyse(&[
        "simulate",
        "--model",
        "ms",
        "--shape-set",
        set.to_str().unwrap(),
        "--n",
        "20",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(run.ok, "{}", run.stderr);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(
        summary["run"]["shape"]
            .as_str()
            .unwrap()
            .starts_with("set:"),
        "{summary}"
    );
    assert_eq!(summary["impacts"].as_u64(), Some(20));
    let sq = analyse(&[
        "simulate",
        "--model",
        "sq",
        "--shape-set",
        set.to_str().unwrap(),
        "--n",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!sq.ok, "a clump set is multi-sphere only");

    // The built-in P3 clump the DEM simulates is the clustering's clump.
    let out3 = set.join("p3");
    let run = analyse(&[
        "simulate",
        "--model",
        "ms",
        "--shape",
        "P3",
        "--n",
        "4",
        "--out",
        out3.to_str().unwrap(),
    ]);
    assert!(run.ok, "{}", run.stderr);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out3.join("summary.json")).unwrap()).unwrap();
    assert!(
        summary["run"]["shape_note"]
            .as_str()
            .unwrap()
            .contains("clustering"),
        "{summary}"
    );
}
