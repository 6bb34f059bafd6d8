//! The drop experiment end to end: thread-count independence, sharding and merging through the
//! `analyse` command, and sanity of the batch.

use std::path::{Path, PathBuf};
use std::process::Command;

use rebound_host::dem::drop::{Impactor, VN_DEFAULT, VT_DEFAULT, run_batch};
use rebound_host::dem::material::ContactMaterial;
use rebound_host::dem::shape::Model;
use rebound_host::simulation::output::table;

use crate::support::{analyse_ok, builtin, scratch};

fn csv_text(model: Model, threads: usize) -> String {
    let imp = Impactor::new(builtin("P1", model), ContactMaterial::default()).unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let results = pool.install(|| run_batch(&imp, 42, 0..24, VN_DEFAULT, VT_DEFAULT, &|| {}));
    let mut buf = Vec::new();
    table(&results).write_to(&mut buf).unwrap();
    String::from_utf8(buf).unwrap()
}

#[test]
fn drop_batch_is_bit_identical_for_one_and_two_threads() {
    for model in [Model::MultiSphere, Model::Superquadric] {
        let one = csv_text(model, 1);
        assert_eq!(one, csv_text(model, 2), "{model:?}");
        assert_eq!(one.lines().count(), 25);
    }
}

#[test]
fn drop_batch_is_physical() {
    let imp = Impactor::new(
        builtin("P1", Model::MultiSphere),
        ContactMaterial::default(),
    )
    .unwrap();
    let results = run_batch(&imp, 7, 0..40, VN_DEFAULT, VT_DEFAULT, &|| {});
    for (_, s, o) in &results {
        assert!(o.finished);
        assert_eq!(o.v1, s.velocity);
        // Energy cannot grow in a dissipative impact.
        let e1 = 0.5 * imp.mass * o.v1.norm_squared();
        let w = o.w2;
        let e2 =
            0.5 * imp.mass * o.v2.norm_squared() + 0.5 * (w.norm_squared() * imp.inertia.min());
        assert!(e2 < e1, "{e2} >= {e1}");
        assert!(o.v2.y > 0.0);
        assert!(!o.contact_radii.is_empty());
    }
}

#[test]
fn tilted_dumbbell_rattles_and_is_followed_to_the_second_contact() {
    use nalgebra::{UnitQuaternion, Vector3};
    use rebound_host::dem::drop::{ImpactStart, impact};
    use rebound_host::dem::shape::{Clump, Shape};
    let r = 20e-6;
    let clump = Clump::new(&[
        (Vector3::new(0.0, 0.0, -60e-6), r),
        (Vector3::new(0.0, 0.0, 60e-6), r),
    ])
    .unwrap();
    let imp = Impactor::new(Shape::Clump(clump), ContactMaterial::default()).unwrap();
    // Principal axis along the rod tilted 20 degrees from horizontal in the camera plane.
    let Shape::Clump(c) = &imp.shape else {
        unreachable!()
    };
    let axis = (c.centers[1] - c.centers[0]).normalize();
    let to_x = UnitQuaternion::rotation_between(&axis, &Vector3::x()).unwrap();
    let tilt = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 20f64.to_radians());
    let o = impact(
        &imp,
        &ImpactStart {
            orientation: tilt * to_x,
            velocity: Vector3::new(0.0, -0.635, 0.0),
            spin: Vector3::zeros(),
        },
    );
    assert!(o.finished);
    assert_eq!(o.contact_radii.len(), 2, "both ends touched");
    assert!(o.episodes >= 2, "episodes {}", o.episodes);
    assert_eq!(o.max_simultaneous, 1);
    assert!(o.v2.y > 0.0);
}

/// summary.json without what differs between a merged and the one-run summary by design
/// (docs/cluster.md): the wall time and the provenance's command line and output folder.
fn without_wall_time(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let o = v.as_object_mut().unwrap();
    o.remove("wall_time_s");
    let p = o["provenance"].as_object_mut().unwrap();
    p.remove("command");
    p["settings"].as_object_mut().unwrap().remove("out");
    serde_json::to_string_pretty(&v).unwrap()
}

#[test]
fn merged_shards_equal_one_run() {
    let common = [
        "simulate", "--model", "ms", "--shape", "P3", "--n", "11", "--seed", "5",
    ];
    let whole = scratch("whole");
    let mut args = common.to_vec();
    args.extend(["--out", whole.to_str().unwrap()]);
    analyse_ok(&args);
    let shards: Vec<PathBuf> = (1..=3).map(|k| scratch(&format!("shard{k}"))).collect();
    for (k, dir) in shards.iter().enumerate() {
        let spec = format!("{}/3", k + 1);
        let mut args = common.to_vec();
        args.extend(["--shard", &spec, "--out", dir.to_str().unwrap()]);
        analyse_ok(&args);
    }
    let merged = scratch("merged");
    // Shards in any order.
    analyse_ok(&[
        "merge",
        shards[2].to_str().unwrap(),
        shards[0].to_str().unwrap(),
        shards[1].to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    let csv = |d: &Path| std::fs::read(d.join("collisions.csv")).unwrap();
    assert_eq!(csv(&whole), csv(&merged));
    assert_eq!(without_wall_time(&whole), without_wall_time(&merged));
    // The built-in clump is the clustering method's (shape::builtin), and the output says so.
    assert!(without_wall_time(&whole).contains("clustering method"));
    // A missing shard is an error, not a silently short table.
    let out = Command::new(env!("CARGO_BIN_EXE_analyse"))
        .args([
            "merge",
            shards[0].to_str().unwrap(),
            shards[1].to_str().unwrap(),
        ])
        .args(["--out", merged.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("shard 3/3 is missing"));
    for d in shards.iter().chain([&whole, &merged]) {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn demo_prints_the_dem_batch_beside_the_paper_values() {
    let out = Command::new(env!("CARGO_BIN_EXE_analyse"))
        .arg("demo")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    // Seed Table 5 (ms P1 e mean 0.488) and Table 7 (sq P1 omega2 mean 154) beside the run.
    assert!(
        text.contains(" 0.488)") && text.contains("(154.000)"),
        "{text}"
    );
    assert!(
        text.contains("ms P1: 200 impacts") && text.contains("sq P1: 200 impacts"),
        "{text}"
    );
    // The built-in clump note (the clustering method's clumps, shape::builtin).
    assert!(text.contains("clustering method"));
}
