//! End to end: the default scenario rendered (`analyse render`), its frames through the shared
//! analyser exactly as `analyse frames` runs it, and the records checked against the DEM truth.

use std::path::PathBuf;

use rebound_host::analysis::frames::{FramesOptions, analyse_frames};
use rebound_host::analysis::rows::{RecordRows, Units, collision_row};
use rebound_host::camera::ideal::observe;
use rebound_host::camera::recording::write_render;
use rebound_host::camera::truth::{TruthPoint, particles_table, points};
use rebound_host::camera::{Population, Scenario};
use rebound_host::collisions::CollisionRow;
use rebound_host::report::truth::{MATCH_FRAMES, compare, match_impacts};

const FRAMES: u32 = 400;

struct Run {
    pop: Population,
    truth: Vec<TruthPoint>,
    rows: RecordRows,
    units: Units,
}

fn run() -> Run {
    let dir: PathBuf =
        std::env::temp_dir().join(format!("rebound-camera-e2e-{}", std::process::id()));
    let mut sc = Scenario::jiang2019();
    sc.frames = FRAMES;
    sc.feeder.release_rate_hz = 300.0;
    let r = write_render(&sc, &dir).expect("render");
    let opts = FramesOptions {
        track_points: true,
        ..FramesOptions::default()
    };
    let mut rows = RecordRows::default();
    let run = analyse_frames(
        std::slice::from_ref(&dir),
        &opts,
        &mut |rec| rows.push(rec),
        &mut |_, _| {},
    )
    .expect("analyse frames");
    assert_eq!(run.frames, u64::from(FRAMES));
    std::fs::remove_dir_all(&dir).ok();
    let pop = r.population;
    let truth = pop.particles.iter().flat_map(|p| points(&pop, p)).collect();
    Run {
        pop,
        truth,
        rows,
        units: opts.units,
    }
}

/// A truth point the analyser must see: sharp (blur under 2 px), big enough, clear of the border.
fn must_see(t: &TruthPoint) -> bool {
    t.blur_px < 2.0
        && t.area_px > 6.0
        && (8.0..376.0).contains(&t.x_px)
        && (8.0..350.0).contains(&t.y_px)
}

/// The paper's window-mean estimator applied to the true centroids of `particle` around impact
/// frame `k`: (e, en), None when the truth does not cover both windows.
fn window_mean_on_truth(
    truth: &[TruthPoint],
    particle: u32,
    k: u32,
    opts: &FramesOptions,
) -> Option<(f64, f64)> {
    let at = |f: i64| {
        truth
            .iter()
            .find(|t| t.particle == particle && i64::from(t.frame) == f)
            .map(|t| (t.x_px, t.y_px))
    };
    let (w, g, k) = (i64::from(opts.window), i64::from(opts.guard), i64::from(k));
    let mean = |a: i64, b: i64| -> Option<(f64, f64)> {
        let (p, q) = (at(a)?, at(b)?);
        Some(((q.0 - p.0) / w as f64, (q.1 - p.1) / w as f64))
    };
    let (v1, v2) = (mean(k - g - w, k - g)?, mean(k + g, k + g + w)?);
    Some((v2.0.hypot(v2.1) / v1.0.hypot(v1.1), v2.1.abs() / v1.1.abs()))
}

fn dist(ax: f64, ay: f64, bx: f64, by: f64) -> f64 {
    (ax - bx).hypot(ay - by)
}

/// A truth impact: particle, frame of the touch, ideal camera-plane row, blur at the touch (px),
/// and the touch position (px).
struct TruthImpact {
    particle: u32,
    frame: f64,
    ideal: CollisionRow,
    blur: f64,
    px: (f64, f64),
}

fn truth_impacts(pop: &Population) -> Vec<TruthImpact> {
    let v = &pop.view;
    pop.particles
        .iter()
        .flat_map(|p| {
            p.impacts.iter().map(move |imp| {
                let start = rebound_host::dem::drop::ImpactStart {
                    orientation: imp.touch.q,
                    velocity: imp.outcome.v1,
                    spin: imp.outcome.w1,
                };
                TruthImpact {
                    particle: p.index,
                    frame: imp.touch.t * v.frame_rate,
                    ideal: observe(u64::from(p.index), &start, &imp.outcome).0,
                    blur: v.blur_px(imp.touch.x.z),
                    px: v.to_px(imp.touch.x.x, imp.touch.x.y),
                }
            })
        })
        .collect()
}

#[test]
fn rendered_scenario_through_the_analyser_matches_the_truth() {
    let r = run();
    let tracks = &r.rows.tracks;
    // Detection: in-focus truth points have a track point within 1.5 px in the same frame.
    let seen: Vec<&TruthPoint> = r.truth.iter().filter(|t| must_see(t)).collect();
    assert!(
        seen.len() > 500,
        "too few in-focus points to test: {}",
        seen.len()
    );
    let mut errors = Vec::new();
    for t in &seen {
        let best = tracks
            .iter()
            .filter(|p| p.frame == u64::from(t.frame))
            .map(|p| dist(p.x_px, p.y_px, t.x_px, t.y_px))
            .fold(f64::INFINITY, f64::min);
        if best < 1.5 {
            errors.push(best);
        }
    }
    let recall = errors.len() as f64 / seen.len() as f64;
    // Misses: touching or crossing particles merge into one blob, and track points start only
    // once a track is confirmed.
    eprintln!("in-focus points {}, recall {recall:.3}", seen.len());
    assert!(recall > 0.97, "recall {recall}");
    errors.sort_by(f64::total_cmp);
    let median = errors[errors.len() / 2];
    eprintln!("median centroid error {median:.3} px");
    assert!(median < 0.25, "median centroid error {median} px");
    // Precision: a track point lies within 3 px of some particle's truth in that frame.
    let real = tracks
        .iter()
        .filter(|p| {
            r.truth.iter().any(|t| {
                u64::from(t.frame) == p.frame && dist(p.x_px, p.y_px, t.x_px, t.y_px) < 3.0
            })
        })
        .count();
    let precision = real as f64 / tracks.len() as f64;
    eprintln!("precision {precision:.3}");
    // Not near one particle: merged blobs of touching particles (centroid between them).
    assert!(precision > 0.97, "precision {precision}");

    // Impacts: sharp impacts with room for both windows are found, on one unbroken track.
    let impacts = truth_impacts(&r.pop);
    let testable: Vec<&TruthImpact> = impacts
        .iter()
        .filter(|i| {
            i.blur < 1.5
                && i.frame > 32.0
                && i.frame < f64::from(FRAMES) - 32.0
                && (20.0..364.0).contains(&i.px.0)
        })
        .collect();
    assert!(
        testable.len() >= 3,
        "too few testable impacts: {}",
        testable.len()
    );
    let (mut found, mut located, mut continuous) = (0, 0, 0);
    let mut sharp_after = Vec::new();
    let mut ratios = Vec::new();
    for ti in &testable {
        // The track passing through the touch position at the touch frame.
        let k = ti.frame.round() as u64;
        let Some(tp) = tracks
            .iter()
            .filter(|p| p.frame == k)
            .min_by(|a, b| {
                dist(a.x_px, a.y_px, ti.px.0, ti.px.1)
                    .total_cmp(&dist(b.x_px, b.y_px, ti.px.0, ti.px.1))
            })
            .filter(|p| dist(p.x_px, p.y_px, ti.px.0, ti.px.1) < 6.0)
        else {
            continue;
        };
        let frames: Vec<u64> = tracks
            .iter()
            .filter(|p| p.track == tp.track)
            .map(|p| p.frame)
            .collect();
        located += 1;
        // The track must hold the particle through the impact for as long as it is sharp (blur
        // under 2 px, as `must_see`, within the 25-frame windows).
        let sharp_frames: Vec<u64> = (k - 25..=k + 25)
            .filter(|&f| {
                r.truth.iter().any(|t| {
                    t.particle == ti.particle
                        && u64::from(t.frame) == f
                        && t.blur_px < 2.0
                        && t.area_px > 6.0
                })
            })
            .collect();
        sharp_after.push(sharp_frames.iter().filter(|&&f| f > k).count());
        // Up to two coasted frames (a blob missed in a frame, bridged by the tracker) keep the
        // track whole: with Table 1's optics a rebound stays sharp for some 25 frames.
        let held = sharp_frames.iter().filter(|f| frames.contains(f)).count();
        if held + 2 >= sharp_frames.len() {
            continuous += 1;
        } else {
            let missing: Vec<i64> = sharp_frames
                .iter()
                .filter(|f| !frames.contains(f))
                .map(|&f| f as i64 - k as i64)
                .collect();
            eprintln!(
                "track of particle {} broken near its impact (frames {missing:?} from it)",
                ti.particle
            );
        }
        let Some(rec) = r.rows.impacts.iter().find(|m| {
            u64::from(m.track) == tp.track && (i64::from(m.impact_frame) - k as i64).abs() <= 2
        }) else {
            continue;
        };
        found += 1;
        let m = collision_row(rec, &r.units);
        eprintln!(
            "particle {}: measured e {:.3} en {:.3}, ideal e {:.3} en {:.3}, reject {}",
            ti.particle,
            m.e,
            m.en,
            ti.ideal.e,
            ti.ideal.en,
            rebound_host::analysis::rows::reject_reasons(rec.reject)
        );
        // Complete windows on both sides (the cv filters aside: most rendered particles leave
        // the depth of field after the impact and fail cv(area) < 10 %, as the paper's filter
        // intends).
        // A merge or an ambiguous assignment puts another particle's pixels into the windows.
        let clean = !rec
            .reject
            .contains(rebound_shared::record::Reject::AMBIGUOUS);
        let complete = clean && m.e.is_finite() && m.en.is_finite() && m.v1 > 0.0 && m.v2 > 0.0;
        if complete {
            // The estimator's own reading: the paper's window means on the true centroids.
            let est = window_mean_on_truth(
                &r.truth,
                ti.particle,
                rec.impact_frame,
                &FramesOptions::default(),
            )
            .map(|(e, en)| (e / ti.ideal.e, en / ti.ideal.en));
            ratios.push((m.e / ti.ideal.e, m.en / ti.ideal.en, est));
        }
    }
    eprintln!(
        "impacts: {} testable, {found} found, e/en ratios {ratios:?}",
        testable.len()
    );
    eprintln!(
        "tracks through impacts: {continuous} of {located} continuous while sharp (sharp frames \
         after the touch: {sharp_after:?})"
    );
    assert!(
        f64::from(continuous) >= 0.75 * f64::from(located),
        "{continuous} of {located}"
    );
    let share = f64::from(found) / testable.len() as f64;
    assert!(share >= 0.8, "impacts found {found} of {}", testable.len());
    // The 25-frame mean reads e and en low near terminal velocity (gravity and drag slow the
    // rebound inside the window): measured/ideal between 0.6 and 1.05, below 1 on average.
    assert!(
        !ratios.is_empty(),
        "no qualified impact among the found ones"
    );
    for (re, ren, est) in &ratios {
        let (est_e, est_en) = est.expect("truth through both windows");
        eprintln!(
            "estimator on truth / ideal: e {:.3} en {:.3}; measured / estimator on truth: e \
             {:.3} en {:.3}",
            est_e,
            est_en,
            re / est_e,
            ren / est_en
        );
        // The estimator's bias is the truth's: the camera and analyser add only noise.
        assert!(
            (re / est_e - 1.0).abs() < 0.03,
            "e {re} vs estimator on truth {est_e}"
        );
        assert!(
            (ren / est_en - 1.0).abs() < 0.05,
            "en {ren} vs estimator on truth {est_en}"
        );
        // And that bias is low near terminal velocity (gravity and drag slow the rebound inside
        // the 5 ms window; slow rebounds lose most).
        assert!((0.6..1.0).contains(&est_e), "estimator e ratio {est_e}");
        assert!((0.4..1.0).contains(&est_en), "estimator en ratio {est_en}");
    }

    // Every qualified impact belongs to an in-focus particle: blurred ones are rejected.
    for rec in r.rows.impacts.iter().filter(|m| m.reject.is_qualified()) {
        let k = u64::from(rec.impact_frame);
        let Some(tp) = tracks
            .iter()
            .find(|p| u64::from(rec.track) == p.track && p.frame == k)
        else {
            continue;
        };
        let near = r
            .truth
            .iter()
            .filter(|t| u64::from(t.frame) == k && dist(t.x_px, t.y_px, tp.x_px, tp.y_px) < 3.0)
            .map(|t| t.blur_px)
            .fold(f64::INFINITY, f64::min);
        assert!(
            near < 3.0,
            "qualified impact of a particle blurred by {near} px"
        );
    }
    // The report's "measured against truth" section on the same run: the impacts are matched by
    // frame, and the matched e reads low as above.
    let measured = r.rows.collision_table(&r.units).expect("collision table");
    let truth_table = particles_table(&r.pop);
    // Qualified impacts against the truth they are matched to: the 25-frame means read low by
    // what gravity and drag take from the rebound inside the window, never high.
    for (m, t) in match_impacts(&measured, &truth_table, MATCH_FRAMES) {
        let (m, t) = (&measured.rows[m], &truth_table.rows[t]);
        if m.qualified {
            eprintln!(
                "qualified: e {:.3} en {:.3} against truth e {:.3} en {:.3}",
                m.e, m.en, t.e, t.en
            );
            assert!(
                (0.6..1.05).contains(&(m.e / t.e)),
                "e {} truth {}",
                m.e,
                t.e
            );
            assert!(
                (0.4..1.05).contains(&(m.en / t.en)),
                "en {} truth {}",
                m.en,
                t.en
            );
        }
    }
    let c = compare(&measured, &truth_table);
    let n = &c.counts;
    eprintln!("truth comparison counts {n:?}");
    assert_eq!(n.matched + n.unmatched_truth, n.truth_impacts);
    assert_eq!(n.matched + n.unmatched_measured, n.measured_impacts);
    // Three quarters: 25 of 27 with the shadow-conserving blur (13 of 27 before it, when
    // defocused shadows merged with in-focus particles).
    assert!(n.matched * 4 >= n.truth_impacts * 3, "{n:?}");
    let e = &c.observables["e"];
    assert_eq!(e.truth_matched.map(|d| d.n), Some(n.matched as usize));
    // Over the impacts with both windows filled (a rebound that fades gives e = 0).
    let mut filled = measured.clone();
    let keep: Vec<bool> = filled.rows.iter().map(|m| m.v2 > 0.0).collect();
    let mut it = keep.iter();
    filled.rows.retain(|_| *it.next().unwrap_or(&false));
    let mut it = keep.iter();
    filled.extra.retain(|_| *it.next().unwrap_or(&false));
    let c = compare(&filled, &truth_table);
    eprintln!("filled: counts {:?}", c.counts);
    let ratio = c.observables["e"].ratio_median.expect("e ratio");
    assert!((0.6..1.0).contains(&ratio), "median e ratio {ratio}");
}
