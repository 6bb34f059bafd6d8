//! Tracking (Section 2.3.2 of the paper): blobs of frame k+1 are matched to the live tracks of
//! frame k inside a search circle around a gravity-aware prediction, by [`assign`].
//!
//! Fixed point: positions in 1/256 px (`_q8`), velocities in 1/65536 px per frame (`_q16`),
//! gravity in 1/65536 px per frame^2, all with y pointing down as the image rows do.
//!
//! Prediction from the last measured point `p` (frame `k`) to frame `k + dt`:
//! `p + v dt + g dt^2 / 2`, where `v` is the velocity at frame `k`, estimated from the last two
//! measured points as their mean velocity plus `g dt_prev / 2` (the mean velocity over an interval
//! is the velocity at its middle). A track born in this frame has no velocity yet and searches in
//! the wider `birth_radius`.

pub mod assign;

use crate::blob::{BlobFeatures, BlobFlags};
use assign::{Assigner, Prediction};

/// Tracker settings; [`TrackerConfig::jiang2019`] gives the paper's camera (Table 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct TrackerConfig {
    /// g in 1/65536 px per frame^2, downward positive: 9.81 m/s^2 * scale / rate^2
    /// (730 for 28.4 px/mm at 5000 fps).
    pub gravity_q16: i32,
    /// Search radius around the prediction of a track with a velocity (1/256 px).
    pub search_radius_q8: u32,
    /// Search radius of a track seen once (velocity unknown).
    pub birth_radius_q8: u32,
    /// Frames a track may go unmatched (coasting on its prediction) before it dies.
    pub max_coast: u8,
    /// A track that lost its blob to another track counts as merged when that blob's area is at
    /// least this fraction (1/256) of the two tracks' areas together.
    pub merge_area_ratio_q8: u16,
}

impl TrackerConfig {
    /// 28.4 px/mm, 5000 fps; particles of ~0.64 m/s move ~3.6 px per frame. At an impact the
    /// prediction (still falling) misses by up to |v1| + |v2| (< 8 px/frame for v1 < 0.8 m/s),
    /// hence the radius of 8 px; at most 50 particles in 384 x 384 px are ~50 px apart.
    pub const fn jiang2019() -> Self {
        Self {
            gravity_q16: 730,
            search_radius_q8: 8 * 256,
            birth_radius_q8: 10 * 256,
            max_coast: 2,
            merge_area_ratio_q8: 192,
        }
    }
}

impl Default for TrackerConfig {
    fn default() -> Self {
        Self::jiang2019()
    }
}

/// A blob as the tracker sees it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Observation {
    pub features: BlobFeatures,
    pub flags: BlobFlags,
}

/// What happened to a track slot in a step, in this order per step: deaths, points of matched
/// tracks, coasts, births (each followed by its first point).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum TrackEvent {
    Born {
        slot: u16,
        id: u32,
    },
    /// A measured point; `ambiguous` when the match was chosen among several or the track was in
    /// a merge this frame.
    Point {
        slot: u16,
        id: u32,
        frame: u32,
        obs: Observation,
        ambiguous: bool,
    },
    /// No blob this frame; the track coasts on its prediction.
    Coast {
        slot: u16,
        id: u32,
        frame: u32,
    },
    /// The track ended (coasted too long); its slot is free from now on.
    Died {
        slot: u16,
        id: u32,
        last_frame: u32,
    },
}

/// Counters of one step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct StepStats {
    pub live: u16,
    pub births: u16,
    pub deaths: u16,
    pub births_dropped: u16,
    pub ambiguous: u16,
    pub merges: u16,
    pub group_overflow: u16,
    /// Observations beyond the tracker's capacity `T` per frame (not tracked).
    pub blobs_unprocessed: u32,
}

#[derive(Clone, Copy, Debug, Default)]
struct Track {
    id: u32,
    x_q8: i32,
    y_q8: i32,
    vx_q16: i32,
    vy_q16: i32,
    frame: u32,
    area: u32,
    coast: u8,
    has_velocity: bool,
}

/// Tracker for at most `T` (at most [`assign::MAX_TRACKS`]) simultaneous tracks and `T` blobs per
/// frame.
#[derive(Debug)]
pub struct Tracker<const T: usize> {
    cfg: TrackerConfig,
    tracks: [Option<Track>; T],
    next_id: u32,
    assigner: Assigner<T>,
    preds: [Option<Prediction>; T],
    matched: [Option<u16>; T],
    positions: [(i32, i32); T],
}

fn round_shift(v: i64, bits: u32) -> i64 {
    (v + (1 << (bits - 1))) >> bits
}

impl<const T: usize> Tracker<T> {
    pub fn new(cfg: TrackerConfig) -> Self {
        Self {
            cfg,
            tracks: [None; T],
            next_id: 0,
            assigner: Assigner::new(),
            preds: [None; T],
            matched: [None; T],
            positions: [(0, 0); T],
        }
    }

    pub fn config(&self) -> &TrackerConfig {
        &self.cfg
    }

    /// Live tracks.
    pub fn live(&self) -> usize {
        self.tracks.iter().flatten().count()
    }

    /// Predicted centroid (q8) of a track at `frame`.
    fn predict(&self, t: &Track, frame: u32) -> (i32, i32) {
        // A track is matched or dies within a few frames; the clamp only bounds the arithmetic
        // when frame numbers jump.
        let dt = i64::from(frame.saturating_sub(t.frame).min(1 << 16));
        let g = i64::from(self.cfg.gravity_q16);
        let dx = i64::from(t.vx_q16) * dt;
        let dy = i64::from(t.vy_q16) * dt + g * dt * dt / 2;
        let x = i64::from(t.x_q8) + round_shift(dx, 8);
        let y = i64::from(t.y_q8) + round_shift(dy, 8);
        (clamp_i32(x), clamp_i32(y))
    }

    /// Match the blobs of `frame` (frames must increase) to the live tracks.
    // Slots index several parallel arrays (tracks, predictions, matches, flags).
    #[allow(clippy::needless_range_loop)]
    pub fn step(
        &mut self,
        frame: u32,
        blobs: &[Observation],
        sink: &mut impl FnMut(TrackEvent),
    ) -> StepStats {
        let mut stats = StepStats {
            blobs_unprocessed: blobs.len().saturating_sub(T) as u32,
            ..StepStats::default()
        };
        let blobs = blobs.get(..blobs.len().min(T)).unwrap_or(&[]);
        for (pos, b) in self.positions.iter_mut().zip(blobs) {
            *pos = (b.features.cx_q8, b.features.cy_q8);
        }
        for i in 0..T {
            self.preds[i] = self.tracks[i].map(|t| {
                let (x_q8, y_q8) = self.predict(&t, frame);
                let radius_q8 = if t.has_velocity {
                    self.cfg.search_radius_q8
                } else {
                    self.cfg.birth_radius_q8
                };
                Prediction {
                    x_q8,
                    y_q8,
                    radius_q8,
                }
            });
        }
        let a = self.assigner.assign(
            &self.preds,
            &self.positions[..blobs.len()],
            &mut self.matched,
        );
        stats.ambiguous = a.ambiguous;
        stats.group_overflow = a.overflow;

        // Merges: an unmatched track whose candidate went to another track, and that blob is
        // about as large as both tracks' blobs together.
        let mut claims = [0u8; T];
        for t in 0..T {
            for b in self.assigner.candidates(t).iter().map(|c| c.blob()) {
                if let Some(c) = claims.get_mut(usize::from(b)) {
                    *c = c.saturating_add(1);
                }
            }
        }
        let mut flagged = [false; T];
        for t in 0..T {
            let Some(track) = self.tracks[t] else {
                continue;
            };
            if let Some(b) = self.matched[t] {
                flagged[t] |= self.assigner.candidates(t).len() > 1
                    || claims.get(usize::from(b)).is_some_and(|&c| c > 1);
                continue;
            }
            for b in self.assigner.candidates(t).iter().map(|c| c.blob()) {
                let owner = usize::from(self.assigner.blob_track[usize::from(b)]);
                let (Some(other), Some(obs)) = (
                    self.tracks.get(owner).copied().flatten(),
                    blobs.get(usize::from(b)),
                ) else {
                    continue;
                };
                let both = u64::from(track.area) + u64::from(other.area);
                if u64::from(obs.features.area) * 256
                    >= both * u64::from(self.cfg.merge_area_ratio_q8)
                {
                    stats.merges = stats.merges.saturating_add(1);
                    flagged[t] = true;
                    flagged[owner] = true;
                    break;
                }
            }
        }

        // Deaths first, so a freed slot can take a birth in the same frame.
        for t in 0..T {
            let Some(track) = self.tracks[t] else {
                continue;
            };
            if self.matched[t].is_none() && track.coast >= self.cfg.max_coast {
                self.tracks[t] = None;
                stats.deaths = stats.deaths.saturating_add(1);
                sink(TrackEvent::Died {
                    slot: t as u16,
                    id: track.id,
                    last_frame: track.frame,
                });
            }
        }
        let g = i64::from(self.cfg.gravity_q16);
        for t in 0..T {
            let Some(mut track) = self.tracks[t] else {
                continue;
            };
            if let Some(obs) = self.matched[t].and_then(|b| blobs.get(usize::from(b))) {
                // The last interval's mean velocity plus g dt / 2 is the velocity at its end.
                let dt = i64::from(frame.saturating_sub(track.frame).clamp(1, 1 << 16));
                let (x, y) = (obs.features.cx_q8, obs.features.cy_q8);
                // Coasting leaves x, y and frame at the last measurement.
                let last = (track.x_q8, track.y_q8);
                let vx = (i64::from(x) - i64::from(last.0)) * 256 / dt;
                let vy = (i64::from(y) - i64::from(last.1)) * 256 / dt + g * dt / 2;
                track = Track {
                    x_q8: x,
                    y_q8: y,
                    vx_q16: clamp_i32(vx),
                    vy_q16: clamp_i32(vy),
                    frame,
                    area: obs.features.area,
                    coast: 0,
                    has_velocity: true,
                    ..track
                };
                self.tracks[t] = Some(track);
                sink(TrackEvent::Point {
                    slot: t as u16,
                    id: track.id,
                    frame,
                    obs: *obs,
                    ambiguous: flagged[t],
                });
            } else {
                track.coast = track.coast.saturating_add(1);
                self.tracks[t] = Some(track);
                sink(TrackEvent::Coast {
                    slot: t as u16,
                    id: track.id,
                    frame,
                });
            }
        }
        // Births from unmatched blobs, each into the lowest free slot (slots below `free_from`
        // are taken: births only fill slots, so the search goes on where the last one stopped).
        let mut free_from = 0;
        for (b, obs) in blobs.iter().enumerate() {
            if self
                .assigner
                .blob_track
                .get(b)
                .is_some_and(|&t| usize::from(t) < T)
            {
                continue;
            }
            let free = self.tracks.iter().skip(free_from).position(Option::is_none);
            let Some(slot) = free.map(|i| i + free_from) else {
                free_from = T;
                stats.births_dropped = stats.births_dropped.saturating_add(1);
                continue;
            };
            free_from = slot + 1;
            let id = self.next_id;
            self.next_id = self.next_id.wrapping_add(1);
            self.tracks[slot] = Some(Track {
                id,
                x_q8: obs.features.cx_q8,
                y_q8: obs.features.cy_q8,
                vx_q16: 0,
                vy_q16: 0,
                frame,
                area: obs.features.area,
                coast: 0,
                has_velocity: false,
            });
            stats.births = stats.births.saturating_add(1);
            sink(TrackEvent::Born {
                slot: slot as u16,
                id,
            });
            sink(TrackEvent::Point {
                slot: slot as u16,
                id,
                frame,
                obs: *obs,
                ambiguous: false,
            });
        }
        stats.live = self.live() as u16;
        stats
    }

    /// End every live track (end of the sequence), emitting `Died` for each.
    pub fn finish(&mut self, sink: &mut impl FnMut(TrackEvent)) -> u16 {
        let mut n = 0u16;
        for t in 0..T {
            if let Some(track) = self.tracks[t].take() {
                n = n.saturating_add(1);
                sink(TrackEvent::Died {
                    slot: t as u16,
                    id: track.id,
                    last_frame: track.frame,
                });
            }
        }
        n
    }
}

fn clamp_i32(v: i64) -> i32 {
    v.clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32
}

#[cfg(test)]
mod tests {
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
        let mut tr = Tracker::<8>::new(TrackerConfig::jiang2019());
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
        let mut tr = Tracker::<8>::new(TrackerConfig::jiang2019());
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
                let mut tr = Tracker::<8>::new(TrackerConfig::jiang2019());
                let mut ia = ImpactAnalyser::<8>::new(ImpactConfig::jiang2019()).unwrap();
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
}
