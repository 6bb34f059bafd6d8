//! The clustering method and the shape figures on known shapes, and the built-in P1-P3 against the paper.

use nalgebra::Vector3;
use rebound_host::dem::shape::{Clump, ClumpMass, ShapeGeometry};
use rebound_host::particle::builtin;
use rebound_host::particle::mask::Mask;
use rebound_host::particle::mass::clump_mass_properties;
use rebound_host::particle::pipeline::{ShapeParams, from_silhouette, from_voxels};

fn ellipse(a: f64, b: f64) -> Mask {
    let (w, h) = ((2.0 * a) as usize + 20, (2.0 * b) as usize + 20);
    let (cx, cy) = (w as f64 / 2.0, h as f64 / 2.0);
    Mask::from_fn(w, h, |x, y| {
        ((x - cx) / a).powi(2) + ((y - cy) / b).powi(2) < 1.0
    })
}

#[test]
fn ellipse_gives_a_chain_along_its_major_axis() {
    // Semi-axes 60 x 20 px: S1 has radius ~20, the body depth ~40.
    let mask = ellipse(60.0, 20.0);
    let m = from_silhouette(&mask, 1.0, &ShapeParams::default(), "ellipse").unwrap();
    let (cx, cy) = (mask.width as f64 / 2.0, mask.height as f64 / 2.0);
    let big: Vec<_> = m.spheres_px.iter().filter(|s| s.radius > 12.0).collect();
    assert!(big.len() >= 3, "a chain of large spheres: {}", big.len());
    for s in &big {
        assert!(
            (s.centre[1] - cy).abs() < 2.0,
            "on the major axis: {:?}",
            s.centre
        );
    }
    // Extent along the major axis: the spheres reach towards the ellipse's ends.
    let lo = m
        .spheres_px
        .iter()
        .map(|s| s.centre[0] - s.radius)
        .fold(f64::INFINITY, f64::min);
    let hi = m
        .spheres_px
        .iter()
        .map(|s| s.centre[0] + s.radius)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(lo > cx - 61.0 && lo < cx - 45.0, "left end {lo}");
    assert!(hi < cx + 61.0 && hi > cx + 45.0, "right end {hi}");
    assert!(m.report.fill >= 0.6);
}

#[test]
fn l_shape_keeps_its_notch_empty() {
    // 80 x 80 px square without its top-right 45 x 45 px quarter.
    let notch = |x: f64, y: f64| x > 45.0 && y < 55.0;
    let inside =
        |x: f64, y: f64| (10.0..90.0).contains(&x) && (10.0..90.0).contains(&y) && !notch(x, y);
    let mask = Mask::from_fn(100, 100, inside);
    let m = from_silhouette(&mask, 1.0, &ShapeParams::default(), "L").unwrap();
    assert!(m.report.n_spheres > 2);
    for s in &m.spheres_px {
        assert!(
            inside(s.centre[0], s.centre[1]),
            "centre in the notch: {:?}",
            s.centre
        );
        for i in 46..90 {
            for j in 10..55 {
                let (x, y) = (i as f64 + 0.5, j as f64 + 0.5);
                let d = ((s.centre[0] - x).powi(2) + (s.centre[1] - y).powi(2)).sqrt();
                // Half a pixel of digitisation at the notch's edge.
                assert!(
                    d >= s.radius - 1.0,
                    "sphere {:?} r {} covers notch pixel {i},{j}",
                    s.centre,
                    s.radius
                );
            }
        }
    }
}

#[test]
fn clump_inertia_eq_20_22_agrees_with_voxel_integration() {
    let m = builtin::model("P3").unwrap();
    // The clump is written about its centre of mass (Eq. 21).
    let com = clump_mass_properties(&m.spheres, 1500.0).centre;
    assert!(com.iter().all(|c| c.abs() < 1e-9), "{com:?}");
    let spheres: Vec<(Vector3<f64>, f64)> = m
        .spheres
        .iter()
        .map(|s| (Vector3::from(s.centre), s.radius))
        .collect();
    let props = |mass| {
        Clump::with_mass(&spheres, mass)
            .unwrap()
            .mass_properties(1500.0)
    };
    let (exact, vox) = (props(ClumpMass::SumOfSpheres), props(ClumpMass::Voxel(160)));
    assert!(
        (vox.mass / exact.mass - 1.0).abs() < 0.02,
        "{} vs {}",
        vox.mass,
        exact.mass
    );
    let sorted = |i: Vector3<f64>| {
        let mut v = [i.x, i.y, i.z];
        v.sort_by(f64::total_cmp);
        v
    };
    for (v, e) in sorted(vox.inertia).iter().zip(sorted(exact.inertia)) {
        assert!((v / e - 1.0).abs() < 0.03, "{v} vs {e}");
    }
}

#[test]
fn generator_is_deterministic() {
    let a = builtin::silhouette("P2").unwrap();
    let b = builtin::silhouette("P2").unwrap();
    assert_eq!(a, b);
    let p = ShapeParams::default();
    let x = from_silhouette(&a, 1.0, &p, "a").unwrap();
    let y = from_silhouette(&b, 1.0, &p, "b").unwrap();
    assert_eq!(x.spheres, y.spheres);
    assert_eq!(
        builtin::clump_spheres("P2").unwrap(),
        builtin::clump_spheres("p2").unwrap()
    );
}

/// Rows or columns along which the silhouette is interrupted: a concavity.
fn interrupted_lines(mask: &Mask) -> usize {
    let broken = |line: Vec<bool>| {
        let first = line.iter().position(|&b| b);
        let last = line.iter().rposition(|&b| b);
        matches!((first, last), (Some(f), Some(l)) if line[f..=l].iter().any(|&b| !b))
    };
    let rows = (0..mask.height)
        .filter(|&y| broken(mask.data[y * mask.width..(y + 1) * mask.width].to_vec()))
        .count();
    let cols = (0..mask.width)
        .filter(|&x| {
            broken(
                (0..mask.height)
                    .map(|y| mask.data[y * mask.width + x])
                    .collect(),
            )
        })
        .count();
    rows + cols
}

#[test]
fn builtins_match_figure_3() {
    for t in builtin::targets() {
        let r = &builtin::model(&t.name).unwrap().report;
        assert!(
            (r.major_um - t.major_um).abs() < 2.0,
            "{} major {}",
            t.name,
            r.major_um
        );
        assert!(
            (r.minor_um - t.minor_um).abs() < 2.0,
            "{} minor {}",
            t.name,
            r.minor_um
        );
        assert!(
            (r.aspect - t.major_um / t.minor_um).abs() < 0.02,
            "{} aspect {}",
            t.name,
            r.aspect
        );
        assert!(
            (r.sphericity - t.sphericity).abs() < 0.02,
            "{} sphericity {}",
            t.name,
            r.sphericity
        );
        assert!(r.fill >= 0.6 && r.porosity <= 0.4);
        let sq = builtin::superquadric(&t.name).unwrap();
        assert!((sq.c * 2e6 - r.major_um).abs() < 1e-6 && (sq.a * 2e6 - r.minor_um).abs() < 1e-6);
        let mask = builtin::silhouette(&t.name).unwrap();
        assert!(interrupted_lines(&mask) > 0, "{} has no concavity", t.name);
    }
    assert!(builtin::clump_spheres("P4").is_err());
}

#[test]
fn ct_stack_of_a_ball_gives_one_sphere() {
    // A ball of radius 12 voxels about a voxel centre in a 30^3 stack: the largest inscribed sphere
    // fills it (up to a voxel of digitisation).
    let n = 30;
    let inside: Vec<bool> = (0..n * n * n)
        .map(|i| {
            let (x, y, z) = (
                (i % n) as f64 + 0.5,
                ((i / n) % n) as f64 + 0.5,
                (i / (n * n)) as f64 + 0.5,
            );
            (x - 15.5).powi(2) + (y - 15.5).powi(2) + (z - 15.5).powi(2) < 144.0
        })
        .collect();
    let m = from_voxels(&inside, [n, n, n], 2.0, &ShapeParams::default(), "ball").unwrap();
    assert_eq!(m.report.n_spheres, 1);
    assert!(
        (m.spheres[0].radius - 24e-6).abs() < 2.0e-6,
        "{}",
        m.spheres[0].radius
    );
}

/// How close the built-in clumps come to the paper's Figure 3 (docs/validation/shapes.md states these bounds): sphere
/// count within 20 %, d_min/d_max between the paper's and 1.8 times it, porosity within 0.01, and the
/// S1 - G_c offset under the paper's 5 %.
#[test]
fn builtin_clumps_come_close_to_the_paper() {
    for t in builtin::targets() {
        let r = &builtin::model(&t.name).unwrap().report;
        let dn = (r.n_spheres as f64 - t.n_spheres as f64) / t.n_spheres as f64;
        assert!(
            dn.abs() <= 0.2,
            "{}: {} spheres vs {}",
            t.name,
            r.n_spheres,
            t.n_spheres
        );
        let q = r.dmin_over_dmax / t.dmin_over_dmax;
        assert!(
            (0.9..1.8).contains(&q),
            "{}: d_min/d_max {} vs {}",
            t.name,
            r.dmin_over_dmax,
            t.dmin_over_dmax
        );
        assert!(
            (r.porosity - t.porosity).abs() < 0.01,
            "{} porosity {}",
            t.name,
            r.porosity
        );
        assert!(
            r.centroid_offset_rel < 0.05,
            "{} offset {}",
            t.name,
            r.centroid_offset_rel
        );
    }
}

#[test]
fn builtin_report_carries_the_paper_values_and_the_differences() {
    let t = builtin::target("P3").unwrap();
    let m = builtin::model("P3").unwrap();
    let dir = std::env::temp_dir().join(format!("rebound-shape-ref-{}", std::process::id()));
    rebound_host::particle::output::write_all(m, &dir, Some(t)).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(json["paper"]["n_spheres"], 33);
    assert_eq!(json["paper"]["dmin_over_dmax"], 0.154);
    assert_eq!(json["n_spheres"], m.report.n_spheres);
    let rows = json["vs_paper"].as_array().unwrap();
    let n = rows.iter().find(|r| r["figure"] == "n_spheres").unwrap();
    let expected = (m.report.n_spheres as f64 - 33.0) / 33.0;
    assert!((n["rel_diff"].as_f64().unwrap() - expected).abs() < 1e-12);
    assert_eq!(
        json["centroid_offset_within_paper_bound"],
        m.report.centroid_offset_rel < 0.05
    );
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(
        md.contains("| spheres | ") && md.contains("| 33 | "),
        "{md}"
    );
    // A user image has no paper values: the plain report.
    let plain = rebound_host::particle::output::report_md(m, None);
    assert!(!plain.contains(" %  |") && !plain.contains("within the paper"));
    std::fs::remove_dir_all(&dir).ok();
}
