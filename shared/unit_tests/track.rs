extern crate std;
use std::vec::Vec;

use super::*;

/// A blob of `area` px at (x, y) px.
pub(crate) fn obs(x: f64, y: f64, area: u32) -> Observation {
    Observation {
        features: BlobFeatures {
            area,
            cx_q8: (x * 256.0).round() as i32,
            cy_q8: (y * 256.0).round() as i32,
            major_q8: 4 * 256,
            minor_q8: 3 * 256,
            orientation_mdeg: 0,
            aspect_q16: 65536 * 4 / 3,
        },
        flags: BlobFlags::default(),
    }
}

/// Run frames of observations; returns per track id the (frame, x_q8) of its points, and stats.
type Points = std::collections::BTreeMap<u32, Vec<(u32, i32)>>;

fn run(frames: &[Vec<Observation>]) -> (Points, Vec<StepStats>) {
    let mut tr = Tracker::<8>::new(TrackerConfig::seed_camera());
    let mut pts = Points::default();
    let mut stats = Vec::new();
    for (k, blobs) in frames.iter().enumerate() {
        stats.push(tr.step(k as u32, blobs, &mut |e| {
            if let TrackEvent::Point { id, frame, obs, .. } = e {
                pts.entry(id).or_default().push((frame, obs.features.cx_q8));
            }
        }));
    }
    (pts, stats)
}

const G: f64 = 730.0 / 65536.0;

#[test]
fn free_fall_is_one_track() {
    // From rest to ~3.6 px/frame, then out of the view: gravity in the prediction keeps it.
    let frames: Vec<Vec<Observation>> = (0..330)
        .map(|k| {
            let k = f64::from(k);
            let y = 5.0 + 0.5 * G * k * k;
            if y < 380.0 {
                std::vec![obs(100.0 + 0.1 * k, y, 50)]
            } else {
                Vec::new()
            }
        })
        .collect();
    let (pts, stats) = run(&frames);
    assert_eq!(pts.len(), 1, "{:?}", pts.keys());
    let n = pts.values().next().map_or(0, Vec::len);
    assert_eq!(n, frames.iter().filter(|f| !f.is_empty()).count());
    assert_eq!(stats.iter().map(|s| s.deaths).sum::<u16>(), 1);
    assert_eq!(stats.iter().map(|s| s.ambiguous).sum::<u16>(), 0);
}

#[test]
fn a_missed_frame_coasts_and_a_long_gap_kills() {
    let mut frames: Vec<Vec<Observation>> = (0..40)
        .map(|k| std::vec![obs(50.0, 10.0 + 3.0 * f64::from(k), 40)])
        .collect();
    frames[20].clear();
    for f in &mut frames[30..34] {
        f.clear();
    }
    let (pts, stats) = run(&frames);
    // Gap of one frame: same track. Gap of four (> max_coast 2): a new one.
    assert_eq!(pts.len(), 2);
    let first = &pts[&0];
    assert_eq!(first.len(), 29);
    assert_eq!(stats.iter().map(|s| s.births).sum::<u16>(), 2);
}

#[test]
fn crossing_particles_keep_their_identity() {
    // A moves right, B moves left, both falling; they pass 3 px apart vertically.
    let frames: Vec<Vec<Observation>> = (0..60)
        .map(|k| {
            let k = f64::from(k);
            std::vec![
                obs(20.0 + 2.0 * k, 50.0 + 2.0 * k, 40),
                obs(140.0 - 2.0 * k, 53.0 + 2.0 * k, 40),
            ]
        })
        .collect();
    let (pts, stats) = run(&frames);
    assert_eq!(pts.len(), 2);
    for track in pts.values() {
        assert_eq!(track.len(), 60);
        let dir = (track[59].1 - track[0].1).signum();
        assert!(track.windows(2).all(|w| (w[1].1 - w[0].1).signum() == dir));
    }
    assert!(stats.iter().map(|s| s.ambiguous).sum::<u16>() > 0);
}

#[test]
fn merged_blob_is_counted() {
    // Two particles fall side by side, 4 px apart, and overlap into one blob for a few frames.
    let frames: Vec<Vec<Observation>> = (0..30)
        .map(|k| {
            let y = 20.0 + 3.0 * f64::from(k);
            if (10..12).contains(&k) {
                std::vec![obs(62.0, y, 78)]
            } else {
                std::vec![obs(60.0, y, 40), obs(64.0, y, 40)]
            }
        })
        .collect();
    let (pts, stats) = run(&frames);
    assert!(stats.iter().map(|s| s.merges).sum::<u16>() >= 1);
    // Both come back as the same two tracks (the coasting one re-acquires).
    assert_eq!(pts.len(), 2, "{:?}", pts.keys());
}

#[test]
fn full_table_counts_dropped_births() {
    let blobs: Vec<Observation> = (0..12)
        .map(|i| obs(30.0 * f64::from(i), 10.0, 30))
        .collect();
    let mut tr = Tracker::<8>::new(TrackerConfig::seed_camera());
    let s = tr.step(0, &blobs, &mut |_| {});
    assert_eq!((s.births, s.blobs_unprocessed, s.live), (8, 4, 8));
    let mut died = 0;
    tr.finish(&mut |e| died += u32::from(matches!(e, TrackEvent::Died { .. })));
    assert_eq!(died, 8);
}

#[test]
fn a_hard_bounce_stays_one_track() {
    // 0.66 m/s down, e = 0.8: the velocity jumps by ~6.8 px/frame at the impact frame.
    let frames: Vec<Vec<Observation>> = (0..80)
        .map(|k| {
            let s = f64::from(k) - 40.05;
            let (vx, vy) = if s <= 0.0 { (0.0, 3.75) } else { (1.0, -2.8) };
            std::vec![obs(100.0 + vx * s, 300.0 + vy * s + 0.5 * G * s * s, 50)]
        })
        .collect();
    let (pts, _) = run(&frames);
    assert_eq!(pts.len(), 1);
    assert_eq!(pts[&0].len(), 80);
}

#[test]
fn impacts_at_every_phase_stay_one_track_beside_a_neighbour() {
    // The prediction still falls in the frame after the touch and misses by up to |v1| + |v2|:
    // 3.75 px/frame down, e up to 0.9 and a sideways kick of 1.5 px/frame stay inside the 8 px
    // search radius whatever the sub-frame instant of the touch, and a particle falling 10 px to
    // the side (passing the rebound in the other direction) never takes the track.
    for phase in [0.0, 0.25, 0.5, 0.75, 0.95] {
        for e in [0.3, 0.6, 0.9] {
            for kick in [-1.5, 1.5] {
                let frames: Vec<Vec<Observation>> = (0..80)
                    .map(|k| {
                        let s = f64::from(k) - 40.0 - phase;
                        let (vx, vy) = if s <= 0.0 {
                            (0.0, 3.75)
                        } else {
                            (kick, -3.75 * e)
                        };
                        let bouncer = obs(100.0 + vx * s, 300.0 + vy * s + 0.5 * G * s * s, 50);
                        let neighbour = obs(110.0, 150.0 + 3.75 * f64::from(k), 50);
                        std::vec![bouncer, neighbour]
                    })
                    .collect();
                let (pts, _) = run(&frames);
                // Two tracks of 80 points each; the neighbour's only ever at its own x.
                assert_eq!(pts.len(), 2, "phase {phase} e {e} kick {kick}: {pts:?}");
                for t in pts.values() {
                    assert_eq!(t.len(), 80, "phase {phase} e {e} kick {kick}");
                    let own = t[0].1;
                    assert!(own != 110 * 256 || t.iter().all(|p| p.1 == own));
                }
            }
        }
    }
}

mod garbage {
    use super::*;
    use crate::impact::{ImpactAnalyser, ImpactConfig};
    use proptest::prelude::*;

    fn arb_obs() -> impl Strategy<Value = Observation> {
        (
            any::<[i32; 3]>(),
            any::<[u32; 4]>(),
            any::<u8>(),
            any::<bool>(),
        )
            .prop_map(|(i, u, f, near)| {
                // Half near each other (real tracking work), half anywhere in the i32 range.
                let (x, y) = if near {
                    (i[0] % 4096, i[1] % 4096)
                } else {
                    (i[0], i[1])
                };
                Observation {
                    features: BlobFeatures {
                        area: u[0],
                        cx_q8: x,
                        cy_q8: y,
                        major_q8: u[1],
                        minor_q8: u[2],
                        orientation_mdeg: i[2],
                        aspect_q16: u[3],
                    },
                    flags: BlobFlags(f),
                }
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]

        /// Arbitrary blobs and frame numbers (jumps, repeats, going back): no panic, bounded.
        #[test]
        fn tracker_and_impacts_never_panic(
            steps in proptest::collection::vec(
                (any::<u32>(), 0u32..3, proptest::collection::vec(arb_obs(), 0..12)), 1..40),
        ) {
            let mut tr = Tracker::<8>::new(TrackerConfig::seed_camera());
            let mut ia = ImpactAnalyser::<8>::new(ImpactConfig::seed()).unwrap();
            let mut frame = 0u32;
            for (jump, kind, blobs) in steps {
                frame = match kind {
                    0 => frame.wrapping_add(1),
                    1 => jump,
                    _ => frame,
                };
                let s = tr.step(frame, &blobs, &mut |e| {
                    ia.on_event(&e, &mut |_| {});
                });
                prop_assert!(usize::from(s.live) <= 8);
            }
            tr.finish(&mut |e| {
                ia.on_event(&e, &mut |_| {});
            });
            ia.finish(&mut |_| {});
        }
    }
}
