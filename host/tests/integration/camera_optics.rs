//! The simulated camera of the seed's set-up end to end through `analyse`: Table 1's optics as
//! `render --print-default` derives them, optics that cannot image refused by field, a scene in
//! which nothing can qualify warned about, and the qualified impacts of the rendered camera
//! checked against the truth of the same impacts, also with a rough substrate.

use std::path::Path;

use rebound_host::camera::Scenario;
use rebound_host::collisions::CollisionTable;

use crate::support::{analyse, analyse_ok, scratch};

#[test]
fn print_default_derives_the_optics_and_bad_optics_name_their_field() {
    let run = analyse_ok(&["render", "--print-default"]);
    assert!(
        run.stdout.contains("M = 0.568") && run.stdout.contains("0.54 mm derived"),
        "{}",
        run.stdout
    );
    // The printout is a scenario file (its optics as comments).
    let sc = Scenario::from_toml(&run.stdout).unwrap();
    assert_eq!(sc, Scenario::jiang2019());
    let dir = scratch("bad-optics");
    for (text, field) in [
        ("f_number = 0.0", "f_number"),
        ("pixel_pitch_um = -20.0", "pixel_pitch_um"),
        ("focal_length_mm = 0.0", "focal_length_mm"),
        ("depth_of_field_mm = 0.0", "depth_of_field_mm"),
    ] {
        let file = dir.join("scenario.toml");
        std::fs::write(&file, format!("[camera]\n{text}\n")).unwrap();
        let out = dir.join("out");
        let run = analyse(&[
            "render",
            "--scenario",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(
            !run.ok && run.stderr.contains(field),
            "{text}: {}",
            run.stderr
        );
        assert!(!run.stderr.contains("panicked"), "{}", run.stderr);
        assert!(!out.exists(), "{text}: output written");
    }
}

#[test]
fn a_scene_in_which_nothing_can_qualify_warns_with_the_reason() {
    let dir = scratch("no-focus");
    let file = dir.join("scenario.toml");
    // Released 5 mm off the focal plane (sd), a 0.05 mm depth of field: every impact is blurred.
    std::fs::write(
        &file,
        "frames = 400\n[feeder]\nspread_along_mm = 5.0\n[camera]\ndepth_of_field_mm = 0.05\n",
    )
    .unwrap();
    let out = dir.join("render");
    let run = analyse_ok(&[
        "render",
        "--scenario",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        run.stderr.contains("can qualify")
            && !run.stderr.contains("  ")
            && run
                .stderr
                .contains("out of the depth of field at the touch"),
        "{}\n{}",
        run.stdout,
        run.stderr
    );
    assert!(
        run.stdout
            .contains("depth of field 0.05 mm (camera.depth_of_field_mm)")
    );
}

fn column(t: &CollisionTable, name: &str) -> Vec<f64> {
    let i = t.extra_columns.iter().position(|c| c == name).unwrap();
    t.extra.iter().map(|e| e[i].parse().unwrap()).collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Qualified impacts of a rendered batch against the truth of the same impacts (the ideal
/// camera-plane values the lens writes beside each record).
fn qualified_against_truth(dir: &Path) -> (usize, f64, f64) {
    let t = CollisionTable::read(&dir.join("collisions.csv")).unwrap();
    let (e_ideal, en_ideal) = (column(&t, "e_ideal"), column(&t, "en_ideal"));
    let q: Vec<usize> = (0..t.rows.len()).filter(|&i| t.rows[i].qualified).collect();
    let err = |f: &dyn Fn(usize) -> f64| median(q.iter().map(|&i| f(i)).collect());
    (
        q.len(),
        err(&|i| t.rows[i].e - e_ideal[i]),
        err(&|i| t.rows[i].en - en_ideal[i]),
    )
}

#[test]
fn qualified_camera_impacts_match_the_truth() {
    let dir = scratch("camera-truth");
    let out = dir.join("flat");
    let run = analyse_ok(&[
        "simulate",
        "--model",
        "sq",
        "--shape",
        "P1",
        "--n",
        "120",
        "--observe",
        "camera",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        run.stdout.contains("qualified") && run.stdout.contains("not qualified, area_cv"),
        "{}",
        run.stdout
    );
    let (n, de, den) = qualified_against_truth(&out);
    // A third or more qualify with Table 1's optics (a few per cent with the paper's 0.1 mm).
    assert!(n >= 30, "{n} of 120 qualified");
    // The 25-frame means read the rebound low (gravity and drag over 5 ms): by 0.02-0.08.
    assert!(de < 0.0 && de > -0.1, "median e error {de}");
    assert!(den < 0.0 && den > -0.1, "median en error {den}");
    // The paper's stated depth of field, through --camera-scenario: far fewer qualify.
    let file = dir.join("paper.toml");
    std::fs::write(&file, "[camera]\ndepth_of_field_mm = 0.1\n").unwrap();
    let paper = dir.join("paper");
    analyse_ok(&[
        "simulate",
        "--model",
        "sq",
        "--shape",
        "P1",
        "--n",
        "120",
        "--observe",
        "camera",
        "--camera-scenario",
        file.to_str().unwrap(),
        "--out",
        paper.to_str().unwrap(),
    ]);
    let (n_paper, _, _) = qualified_against_truth(&paper);
    assert!(
        2 * n_paper < n,
        "{n_paper} qualified at 0.1 mm, {n} thin lens"
    );
    // A rough substrate renders: its rebounds scatter wider than the flat wall's.
    let rough = dir.join("rough");
    let run = analyse_ok(&[
        "simulate",
        "--model",
        "sq",
        "--shape",
        "P1",
        "--n",
        "120",
        "--observe",
        "camera",
        "--effect",
        "substrate_roughness=10",
        "--out",
        rough.to_str().unwrap(),
    ]);
    assert!(run.stdout.contains("qualified"), "{}", run.stdout);
    let spread = |d: &Path| {
        let t = CollisionTable::read(&d.join("collisions.csv")).unwrap();
        let v: Vec<f64> = t
            .rows
            .iter()
            .map(|r| r.theta2)
            .filter(|x| x.is_finite())
            .collect();
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / v.len() as f64).sqrt()
    };
    assert!(
        spread(&rough) > spread(&out),
        "theta2 sd {} rough, {} flat",
        spread(&rough),
        spread(&out)
    );
}
