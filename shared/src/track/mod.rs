//! Tracking (Section 2.3.2 of the seed): blobs of frame k+1 are matched to the live tracks of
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

/// Tracker settings; [`TrackerConfig::seed_camera`] gives the seed's camera (Table 1).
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
    pub const fn seed_camera() -> Self {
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
        Self::seed_camera()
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
        slot: u8,
        id: u32,
    },
    /// A measured point; `ambiguous` when the match was chosen among several or the track was in
    /// a merge this frame.
    Point {
        slot: u8,
        id: u32,
        frame: u32,
        obs: Observation,
        ambiguous: bool,
    },
    /// No blob this frame; the track coasts on its prediction.
    Coast {
        slot: u8,
        id: u32,
        frame: u32,
    },
    /// The track ended (coasted too long); its slot is free from now on.
    Died {
        slot: u8,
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

/// Tracker for at most `T` (< 255) simultaneous tracks and `T` blobs per frame.
#[derive(Debug)]
pub struct Tracker<const T: usize> {
    cfg: TrackerConfig,
    tracks: [Option<Track>; T],
    next_id: u32,
    assigner: Assigner<T>,
    preds: [Option<Prediction>; T],
    matched: [Option<u8>; T],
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
                    slot: t as u8,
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
                    slot: t as u8,
                    id: track.id,
                    frame,
                    obs: *obs,
                    ambiguous: flagged[t],
                });
            } else {
                track.coast = track.coast.saturating_add(1);
                self.tracks[t] = Some(track);
                sink(TrackEvent::Coast {
                    slot: t as u8,
                    id: track.id,
                    frame,
                });
            }
        }
        // Births from unmatched blobs.
        for (b, obs) in blobs.iter().enumerate() {
            if self
                .assigner
                .blob_track
                .get(b)
                .is_some_and(|&t| usize::from(t) < T)
            {
                continue;
            }
            let Some(slot) = self.tracks.iter().position(Option::is_none) else {
                stats.births_dropped = stats.births_dropped.saturating_add(1);
                continue;
            };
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
                slot: slot as u8,
                id,
            });
            sink(TrackEvent::Point {
                slot: slot as u8,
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
                    slot: t as u8,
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
#[path = "../../unit_tests/track.rs"]
mod tests;
