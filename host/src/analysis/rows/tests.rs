use super::*;

fn impact() -> ImpactRecord {
    // 3.6 px/frame down, 1.5 px/frame up and 0.8 px/frame right, at 28.4 px/mm and 5000 fps.
    let q = |px: f64| (px * 65536.0).round() as i32;
    ImpactRecord {
        track: 4,
        impact_frame: 120,
        estimator: Estimator::Fit,
        window: 25,
        guard: 1,
        reject: Reject(Reject::AREA_CV | Reject::PRE_ROTATION),
        mean: Velocities {
            v1x_q16: 0,
            v1y_q16: q(3.0),
            v2x_q16: q(0.8),
            v2y_q16: q(-1.2),
        },
        fit: Velocities {
            v1x_q16: 0,
            v1y_q16: q(3.6),
            v2x_q16: q(0.8),
            v2y_q16: q(-1.5),
        },
        e_q16: (1.7_f64 / 3.6 * 65536.0) as u32,
        en_q16: (1.5_f64 / 3.6 * 65536.0) as u32,
        et_q16: RATIO_UNDEFINED,
        theta1_mdeg: 0,
        theta2_mdeg: 28_072,
        dtheta_mdeg: 28_072,
        omega2_q8: 18_000 * 256,
        area_cv_q16: 6554,
        ..ImpactRecord::default()
    }
}

#[test]
fn impact_becomes_si_row() {
    let u = Units::default();
    let row = collision_row(&impact(), &u);
    assert!(
        (row.v1 - 3.6 * 5000.0 / 28_400.0).abs() < 1e-5,
        "{}",
        row.v1
    );
    assert!((row.v1n - row.v1).abs() < 1e-12 && row.v1t == 0.0);
    assert!((row.v2t - 0.8 * 5000.0 / 28_400.0).abs() < 1e-5);
    assert!((row.omega2 - 250.0).abs() < 1e-5, "{}", row.omega2);
    assert!((row.dtheta - 28.072).abs() < 1e-12);
    assert!(row.et.is_nan());
    assert!((row.area_cv - 0.1).abs() < 1e-4);
    assert!(!row.qualified);
    assert!((row.en - 1.5 / 3.6).abs() < 1e-4);
}

#[test]
fn no_velocity_after_impact_is_unknown_not_zero() {
    let mut r = impact();
    r.fit.v2x_q16 = 0;
    r.fit.v2y_q16 = 0;
    (r.e_q16, r.en_q16, r.et_q16) = (RATIO_UNDEFINED, RATIO_UNDEFINED, RATIO_UNDEFINED);
    r.reject.0 |= Reject::SHORT_AFTER;
    let row = collision_row(&r, &Units::default());
    assert!(
        row.v1 > 0.0 && row.theta1 == 0.0,
        "before impact stays known"
    );
    for x in [
        row.e, row.en, row.v2, row.v2n, row.v2t, row.theta2, row.dtheta,
    ] {
        assert!(x.is_nan(), "{row:?}");
    }
    // A rebound that really stops (e = 0 with a defined ratio) keeps its zeros.
    r.e_q16 = 0;
    let row = collision_row(&r, &Units::default());
    assert!(row.e == 0.0 && row.v2 == 0.0);
}

#[test]
fn table_has_both_estimators_and_reasons() {
    let u = Units::default();
    let t = collision_table(&[impact()], &u).unwrap();
    assert_eq!(t.extra[0][0], "area_cv;pre_rotation");
    assert_eq!(t.extra[0][1], "fit");
    let en_mean = t.extra_f64("en_mean").unwrap()[0];
    let en_fit = t.extra_f64("en_fit").unwrap()[0];
    assert!((en_mean - 0.4).abs() < 1e-5 && (en_fit - 1.5 / 3.6).abs() < 1e-5);
    let mut buf = Vec::new();
    t.write_to(&mut buf).unwrap();
    let back = CollisionTable::read_from(&buf[..], "mem").unwrap();
    assert_eq!(back.extra_columns, COLLISION_EXTRA_COLUMNS.to_vec());
}

#[test]
fn gravity_matches_the_camera() {
    // 9.81 m/s^2 * 28.4 px/mm / 5000^2 = 0.011144 px/frame^2.
    assert_eq!(Units::default().gravity_q16(), 730);
    // The paper's defaults of the shared analyser are these units' values.
    let mut cfg = rebound_shared::analyser::AnalyserConfig::jiang2019();
    let before = cfg;
    Units::default().apply(&mut cfg, 50.0);
    assert_eq!(cfg, before);
    let slow = Units {
        frame_rate_hz: 2500.0,
        ..Units::default()
    };
    assert_eq!(slow.gravity_q16(), 2921);
    assert!((slow.rev_per_s(f64::from(slow.spin_rate_q8(250.0))) - 250.0).abs() < 1e-3);
}

#[test]
fn the_shared_analyser_has_the_host_set_up() {
    use crate::experiment::JIANG2019;
    let shared = rebound_shared::analyser::AnalyserConfig::jiang2019();
    assert_eq!(Units::default().gravity_q16(), shared.tracker.gravity_q16);
    assert_eq!(shared.frontend.width, JIANG2019.width_px);
    assert_eq!(shared.frontend.height, JIANG2019.height_px);
    assert_eq!(shared.frontend.bit_depth, JIANG2019.bit_depth);
    assert_eq!(u32::from(shared.impact.window), JIANG2019.window_frames);
}

#[test]
fn rows_from_records_and_tracks_csv() {
    let mut rows = RecordRows::default();
    rows.push(&Record::TrackPoint(TrackPoint {
        track: 2,
        frame: 10,
        cx_q8: 256 * 100 + 128,
        cy_q8: 256 * 50,
        area: 53,
        aspect_q16: 65536 * 138 / 100,
        orientation_mdeg: -45_500,
        flags: 0,
    }));
    rows.push(&Record::Frame(FrameRecord {
        frame: 10,
        blobs: 3,
        merges: 1,
        polarity: 1,
        link_dropped: [4, 1, 2],
        ..FrameRecord::default()
    }));
    rows.push(&Record::Frame(FrameRecord {
        frame: 11,
        link_dropped: [3, 0, 0],
        ..FrameRecord::default()
    }));
    rows.push(&Record::Impact(impact()));
    assert_eq!(rows.totals.frames, 2);
    assert_eq!(rows.totals.merges, 1);
    assert_eq!(
        (
            rows.totals.link_dropped_track_points,
            rows.totals.link_dropped_impacts,
            rows.totals.link_dropped_frames
        ),
        (7, 1, 2)
    );
    assert_eq!(
        (rows.frames[0].polarity, rows.frames[1].polarity),
        ("bright", "dark")
    );
    let by = rows.rejected_by_reason();
    assert_eq!(by[0], ("area_cv", 1));
    assert_eq!(by[1], ("aspect_cv", 0));
    let mut buf = Vec::new();
    write_tracks(&rows.tracks, &mut buf).unwrap();
    let text = String::from_utf8(buf).unwrap();
    assert!(text.starts_with("particle,frame,x_px,y_px,area_px,aspect,orientation_deg\n"));
    assert!(text.contains("2,10,100.5,50,53,"), "{text}");
    assert!(text.trim_end().ends_with(",-45.5"), "{text}");
}
