use super::*;

fn row(track: u64, frame: u64, x: f64, qualified: bool) -> CollisionRow {
    CollisionRow {
        track,
        impact_frame: frame,
        e: x,
        en: x * 1.1,
        et: x * 0.5,
        omega2: 100.0 * x,
        theta1: 10.0 + x,
        theta2: 20.0 * x,
        dtheta: 5.0 * x,
        v1: 0.6 + x,
        v1n: 0.5 + x,
        v1t: 0.1 + x,
        v2: x,
        v2n: x,
        v2t: x,
        area_cv: 0.01,
        aspect_cv: 0.01,
        qualified,
        omega1: f64::NAN,
        aspect: f64::NAN,
    }
}

fn scaled(r: &CollisionRow, k: f64, frame: u64, track: u64, qualified: bool) -> CollisionRow {
    let mut m = r.clone();
    for v in [
        &mut m.e,
        &mut m.en,
        &mut m.et,
        &mut m.omega2,
        &mut m.theta1,
        &mut m.theta2,
        &mut m.dtheta,
        &mut m.v1,
        &mut m.v1n,
        &mut m.v1t,
    ] {
        *v *= k;
    }
    m.impact_frame = frame;
    m.track = track;
    m.qualified = qualified;
    m
}

fn truth_table(rows: Vec<CollisionRow>, in_view: &[&str]) -> CollisionTable {
    let extra = in_view.iter().map(|v| vec![v.to_string()]).collect();
    CollisionTable {
        rows,
        extra_columns: vec!["in_view".to_string()],
        extra,
        ..Default::default()
    }
}

#[test]
fn matching_is_one_to_one_nearest_frame_within_tolerance() {
    let t = truth_table(
        vec![
            row(0, 100, 0.5, true),
            row(1, 102, 0.6, true),
            row(2, 200, 0.7, true),
            row(3, 300, 0.8, true),
        ],
        &["1", "1", "1", "0"],
    );
    // 101 is nearer 100 than 102; 103 then takes 102; 205 is outside the tolerance; 300 is out
    // of view.
    let m = CollisionTable::from_rows(vec![
        row(7, 103, 0.6, true),
        row(8, 101, 0.5, true),
        row(9, 205, 0.7, true),
        row(10, 300, 0.8, true),
    ]);
    assert_eq!(match_impacts(&m, &t, MATCH_FRAMES), vec![(0, 1), (1, 0)]);
    let c = compare(&m, &t);
    assert_eq!(
        c.counts,
        TruthCounts {
            truth_impacts: 3,
            measured_impacts: 4,
            matched: 2,
            matched_qualified: 2,
            unmatched_truth: 1,
            unmatched_measured: 2,
        }
    );
}

#[test]
fn measured_at_ninety_percent_of_truth_gives_ratio_point_nine() {
    let truths: Vec<CollisionRow> = (0..5)
        .map(|i| row(i, 100 * (i + 1), 0.4 + 0.05 * i as f64, true))
        .collect();
    // Measured 0.9 x truth, one frame late, the last one not qualified, plus one spurious impact.
    let mut meas: Vec<CollisionRow> = truths
        .iter()
        .enumerate()
        .map(|(i, t)| scaled(t, 0.9, t.impact_frame + 1, 50 + i as u64, i < 4))
        .collect();
    meas.push(row(99, 1000, 3.0, true));
    let c = compare(
        &CollisionTable::from_rows(meas),
        &truth_table(truths.clone(), &["1"; 5]),
    );
    assert_eq!((c.counts.matched, c.counts.matched_qualified), (5, 4));
    assert_eq!(c.counts.unmatched_measured, 1);
    for (name, _) in OBSERVABLES {
        let o = &c.observables[name];
        let rm = o.ratio_mean.unwrap();
        let rd = o.ratio_median.unwrap();
        assert!(
            (rm - 0.9).abs() < 1e-12 && (rd - 0.9).abs() < 1e-12,
            "{name}: {rm} {rd}"
        );
        let t = o.truth_matched.unwrap();
        let mm = o.measured_matched.unwrap();
        assert_eq!(t.n, 5);
        assert!((mm.mean - 0.9 * t.mean).abs() < 1e-9, "{name}");
        let err: f64 = truths
            .iter()
            .map(|r| -0.1 * r.get(name).unwrap())
            .sum::<f64>()
            / 5.0;
        assert!((o.error_mean.unwrap() - err).abs() < 1e-9, "{name}");
        // Qualified includes the spurious impact but not the fifth.
        assert_eq!(o.measured_qualified.unwrap().n, 5);
    }
    let text = format_truth(&c);
    assert!(text.contains("5 matched (4 qualified)"), "{text}");
    assert!(text.contains("0.9000"), "{text}");
}

#[test]
fn without_in_view_column_every_truth_row_counts() {
    let t = CollisionTable::from_rows(vec![row(0, 10, 0.5, true)]);
    let m = CollisionTable::from_rows(vec![row(0, 13, 0.5, false)]);
    let c = compare(&m, &t);
    assert_eq!((c.counts.truth_impacts, c.counts.matched), (1, 1));
    assert_eq!(c.counts.matched_qualified, 0);
    assert!(c.observables["e"].measured_qualified.is_none());
    assert_eq!(c.observables["e"].error_median, Some(0.0));
}
