//! Frame-to-frame assignment (Eq. 12 of the paper): inside each track's search circle, match as
//! many blobs as possible and, among those assignments, minimise the sum of Euclidean distances
//! between predicted and measured centroids.
//!
//! Tracks that share a candidate blob form a group; groups are independent, so the global optimum
//! is the union of the groups' optima. Each group of at most [`GROUP_MAX`] tracks and blobs is
//! solved exactly by a dynamic programme over subsets of its blobs; a larger group (rare: it needs
//! many particles within one search radius) is matched greedily, nearest pair first, and counted.
//! Distances are integer (1/256 px, rounded down), so the optimum is exact and reproducible.
//!
//! Cost: the blobs are sorted by row once per frame and each track looks only at the band of rows
//! its search circle covers (a bisection and a few blobs), not at every blob; groups are read off
//! the tracks sorted by group. The work per frame is O((tracks + blobs) log blobs) for scenes whose
//! search circles hold a few blobs, instead of tracks x blobs, with exactly the same result (the
//! candidates of a track are still taken in blob order; a test holds it to the all-pairs search).

use heapless::Vec;

/// Largest group (tracks and blobs each) solved exactly.
pub const GROUP_MAX: usize = 6;
const MASKS: usize = 1 << GROUP_MAX;
/// Candidates kept per track (the nearest ones; more are counted as an overflow).
pub const CANDIDATES: usize = 8;
/// Blobs inside one search circle that the banded search sorts on the stack; a track with more
/// (an adversarial scene) is searched over every blob instead, with the same result.
const BAND_HITS: usize = 32;
/// Bits of a candidate's blob index: the track and blob capacity is below 2^12 - 1.
const BLOB_BITS: u32 = 12;
/// Largest capacity `T` of an [`Assigner`].
pub const MAX_TRACKS: usize = (1 << BLOB_BITS) - 2;
const NONE: u16 = u16::MAX;

/// A live track's predicted centroid and search radius, 1/256 px.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Prediction {
    pub x_q8: i32,
    pub y_q8: i32,
    pub radius_q8: u32,
}

/// Counters of one assignment.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AssignStats {
    /// Groups with more than one track or more than one blob.
    pub ambiguous: u16,
    /// Groups matched greedily (too large) plus tracks that had more than [`CANDIDATES`] blobs.
    pub overflow: u16,
}

/// Euclidean distance in 1/256 px, rounded down; `None` beyond `radius_q8`.
pub fn distance_q8(p: &Prediction, x_q8: i32, y_q8: i32) -> Option<u32> {
    let dx = (i64::from(x_q8) - i64::from(p.x_q8)).unsigned_abs();
    let dy = (i64::from(y_q8) - i64::from(p.y_q8)).unsigned_abs();
    let r = u64::from(p.radius_q8);
    if dx > r || dy > r {
        return None;
    }
    // dx, dy <= r < 2^32: d2 < 2^65 only for radii above 2^31.5; those take u128.
    let d2 = u128::from(dx * dx) + u128::from(dy * dy);
    (d2 <= u128::from(r * r)).then(|| d2.isqrt() as u32)
}

/// A candidate: blob index in the low [`BLOB_BITS`] bits, distance (1/256 px, saturated at
/// 2^20 - 1, i.e. 4096 px, far beyond any search radius) above.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Cand(u32);

impl Cand {
    const DIST_MAX: u32 = (1 << (32 - BLOB_BITS)) - 1;
    fn new(blob: u16, dist_q8: u32) -> Self {
        Self((dist_q8.min(Self::DIST_MAX) << BLOB_BITS) | u32::from(blob))
    }
    pub fn blob(self) -> u16 {
        (self.0 & ((1 << BLOB_BITS) - 1)) as u16
    }
    pub fn dist_q8(self) -> u32 {
        self.0 >> BLOB_BITS
    }
    fn pair(&self) -> (u16, u32) {
        (self.blob(), self.dist_q8())
    }
}

/// Working memory of [`Assigner::assign`] (kept in the tracker so the stack stays small).
#[derive(Debug)]
pub struct Assigner<const T: usize> {
    /// Per track: (blob, distance) candidates, nearest kept.
    cand: [Vec<Cand, CANDIDATES>; T],
    parent: [u16; T],
    blob_owner: [u16; T],
    /// Blob indices by row (then index) during the candidate search; track indices by group
    /// (then index) during the solve.
    order: [u16; T],
    /// Track matched to each blob (NONE if unmatched), after `assign`.
    pub blob_track: [u16; T],
}

impl<const T: usize> Default for Assigner<T> {
    fn default() -> Self {
        Self::new()
    }
}

/// Sorts `v` by `key` (distinct keys): by insertion while it is nearly sorted, as the blobs are
/// (the front end emits them row by row) and the tracks by group are (most groups are one track),
/// else by `sort_unstable_by_key` once the insertions have moved more than 8 places per element.
fn sort_nearly_sorted<K: Ord>(v: &mut [u16], key: impl Fn(&u16) -> K) {
    let budget = 8 * v.len();
    let mut moves = 0;
    for i in 1..v.len() {
        let mut j = i;
        while j > 0 && key(&v[j - 1]) > key(&v[j]) {
            v.swap(j - 1, j);
            j -= 1;
            moves += 1;
            if moves > budget {
                v.sort_unstable_by_key(key);
                return;
            }
        }
    }
}

/// Pushes candidate `b` at distance `d`, keeping the nearest [`CANDIDATES`].
fn push_cand(c: &mut Vec<Cand, CANDIDATES>, b: u16, d: u32, stats: &mut AssignStats) {
    if c.push(Cand::new(b, d)).is_err() {
        stats.overflow = stats.overflow.saturating_add(1);
        // Keep the nearest: replace the farthest if this one is nearer.
        if let Some(far) = c.iter_mut().max_by_key(|e| e.dist_q8())
            && far.dist_q8() > d
        {
            *far = Cand::new(b, d);
        }
    }
}

impl<const T: usize> Assigner<T> {
    const FITS: () = assert!(T <= MAX_TRACKS, "track capacity must be below 4095");

    pub fn new() -> Self {
        let () = Self::FITS;
        Self {
            cand: core::array::from_fn(|_| Vec::new()),
            parent: [0; T],
            blob_owner: [NONE; T],
            order: [0; T],
            blob_track: [NONE; T],
        }
    }

    /// Candidate blobs of track `t` from the last `assign` (blob index, distance q8).
    pub fn candidates(&self, t: usize) -> &[Cand] {
        self.cand.get(t).map_or(&[], |c| c.as_slice())
    }

    fn find(&self, mut t: u16) -> u16 {
        while let Some(&p) = self.parent.get(usize::from(t)) {
            if p == t {
                break;
            }
            t = p;
        }
        t
    }

    /// The candidates of track `t`: the blobs of the row band of its circle (`order` sorted by
    /// row), taken in blob order; every blob when the band holds more than [`BAND_HITS`].
    fn search(&mut self, t: usize, p: &Prediction, blobs: &[(i32, i32)], stats: &mut AssignStats) {
        let nb = blobs.len();
        let r = i64::from(p.radius_q8);
        let y_of = |b: &u16| blobs.get(usize::from(*b)).map_or(0, |q| i64::from(q.1));
        let order = self.order.get(..nb).unwrap_or(&[]);
        let first = order.partition_point(|b| y_of(b) < i64::from(p.y_q8) - r);
        let mut hits: Vec<Cand, BAND_HITS> = Vec::new();
        let mut fits = true;
        for b in order.iter().skip(first) {
            let Some(&(x, y)) = blobs.get(usize::from(*b)) else {
                continue;
            };
            if i64::from(y) > i64::from(p.y_q8) + r {
                break;
            }
            if let Some(d) = distance_q8(p, x, y)
                && hits.push(Cand::new(*b, d)).is_err()
            {
                fits = false;
                break;
            }
        }
        let Some(c) = self.cand.get_mut(t) else {
            return;
        };
        if fits {
            hits.sort_unstable_by_key(|h| h.blob());
            for h in &hits {
                push_cand(c, h.blob(), h.dist_q8(), stats);
            }
        } else {
            for (b, &(x, y)) in blobs.iter().enumerate() {
                if let Some(d) = distance_q8(p, x, y) {
                    push_cand(c, b as u16, d, stats);
                }
            }
        }
    }

    /// Match `tracks[i]` (None = slot not live) to `blobs` (centroids q8; only the first `T`
    /// are considered). Writes the matched blob of each track into `out` (None = unmatched) and
    /// fills [`Self::blob_track`].
    pub fn assign(
        &mut self,
        tracks: &[Option<Prediction>],
        blobs: &[(i32, i32)],
        out: &mut [Option<u16>],
    ) -> AssignStats {
        let mut stats = AssignStats::default();
        let nt = tracks.len().min(T);
        let blobs = blobs.get(..blobs.len().min(T)).unwrap_or(blobs);
        let nb = blobs.len();
        self.blob_owner = [NONE; T];
        self.blob_track = [NONE; T];
        for o in out.iter_mut() {
            *o = None;
        }
        for c in self.cand.iter_mut() {
            c.clear();
        }
        for (i, o) in self.order.iter_mut().enumerate().take(nb) {
            *o = i as u16;
        }
        if let Some(order) = self.order.get_mut(..nb) {
            sort_nearly_sorted(order, |&b| {
                (blobs.get(usize::from(b)).map_or(0, |q| q.1), b)
            });
        }
        for t in 0..nt {
            if let Some(Some(p)) = tracks.get(t) {
                self.search(t, p, blobs, &mut stats);
            }
            self.parent[t] = t as u16;
        }
        // Union tracks that share a blob.
        for t in 0..nt {
            for k in 0..self.cand[t].len() {
                let b = usize::from(self.cand[t][k].blob());
                let owner = self.blob_owner[b];
                if owner == NONE {
                    self.blob_owner[b] = t as u16;
                } else {
                    let (ra, rb) = (self.find(owner), self.find(t as u16));
                    if ra != rb {
                        self.parent[usize::from(ra.max(rb))] = ra.min(rb);
                    }
                }
            }
        }
        for t in 0..nt {
            self.parent[t] = self.find(t as u16);
        }
        // The tracks with candidates, by group (root) and within a group in track order; each
        // group is solved once, its root (lowest track index) first in its stretch.
        let mut n = 0;
        for t in 0..nt {
            if !self.cand[t].is_empty() {
                self.order[n] = t as u16;
                n += 1;
            }
        }
        let parent = &self.parent;
        if let Some(order) = self.order.get_mut(..n) {
            sort_nearly_sorted(order, |&t| (parent.get(usize::from(t)).copied(), t));
        }
        let mut start = 0;
        while start < n {
            let root = self.parent[usize::from(self.order[start])];
            let mut end = start;
            while end < n && self.parent[usize::from(self.order[end])] == root {
                end += 1;
            }
            let mut gt: Vec<u16, GROUP_MAX> = Vec::new();
            let mut gb: Vec<u16, GROUP_MAX> = Vec::new();
            let mut fits = true;
            for &t in self.order.get(start..end).unwrap_or(&[]) {
                fits &= gt.push(t).is_ok();
                for b in self.cand[usize::from(t)].iter().map(|c| c.blob()) {
                    if !gb.contains(&b) {
                        fits &= gb.push(b).is_ok();
                    }
                }
            }
            let members = if fits { gt.len() } else { GROUP_MAX + 1 };
            if members > 1 || gb.len() > 1 || !fits {
                stats.ambiguous = stats.ambiguous.saturating_add(1);
            }
            if fits {
                self.solve_exact(&gt, &gb, out);
            } else {
                stats.overflow = stats.overflow.saturating_add(1);
                self.solve_greedy(start, end, out);
            }
            start = end;
        }
        stats
    }

    fn solve_exact(&mut self, gt: &[u16], gb: &[u16], out: &mut [Option<u16>]) {
        // One track with one candidate (the common group): it takes the blob, as the programme
        // below would (one match beats none).
        if let ([t], [b]) = (gt, gb) {
            if let Some(o) = out.get_mut(usize::from(*t)) {
                *o = Some(*b);
            }
            self.blob_track[usize::from(*b)] = *t;
            return;
        }
        // Only the subsets of the group's own blobs are reachable.
        let masks = 1usize << gb.len();
        #[derive(Clone, Copy)]
        struct Best {
            matches: u8,
            cost: u32,
            valid: bool,
        }
        let better = |a: Best, b: Best| {
            a.valid
                && (!b.valid
                    || a.matches > b.matches
                    || (a.matches == b.matches && a.cost < b.cost))
        };
        let invalid = Best {
            matches: 0,
            cost: 0,
            valid: false,
        };
        const NO_CHOICE: u8 = u8::MAX;
        let mut cur = [invalid; MASKS];
        cur[0].valid = true;
        let mut choice = [[NO_CHOICE; MASKS]; GROUP_MAX];
        for (i, &t) in gt.iter().enumerate() {
            let mut next = [invalid; MASKS];
            for mask in 0..masks {
                let here = cur[mask];
                if !here.valid {
                    continue;
                }
                if better(here, next[mask]) {
                    next[mask] = here;
                    choice[i][mask] = NO_CHOICE;
                }
                for (b, d) in self.cand[usize::from(t)].iter().map(Cand::pair) {
                    let Some(j) = gb.iter().position(|&x| x == b) else {
                        continue;
                    };
                    let bit = 1usize << j;
                    if mask & bit != 0 {
                        continue;
                    }
                    let cand = Best {
                        matches: here.matches + 1,
                        cost: here.cost.saturating_add(d),
                        valid: true,
                    };
                    if better(cand, next[mask | bit]) {
                        next[mask | bit] = cand;
                        choice[i][mask | bit] = j as u8;
                    }
                }
            }
            cur = next;
        }
        let mut mask = 0;
        for m in 1..masks {
            if better(cur[m], cur[mask]) {
                mask = m;
            }
        }
        for (i, &t) in gt.iter().enumerate().rev() {
            let j = choice[i][mask];
            if let Some(&b) = gb.get(usize::from(j)) {
                mask &= !(1usize << j);
                if let Some(o) = out.get_mut(usize::from(t)) {
                    *o = Some(b);
                }
                self.blob_track[usize::from(b)] = t;
            }
        }
    }

    /// Greedy matching of the group whose tracks are `order[start..end]`, nearest pair first
    /// (ties: the lower track, then its earlier candidate).
    fn solve_greedy(&mut self, start: usize, end: usize, out: &mut [Option<u16>]) {
        loop {
            let mut best: Option<(u16, u16, u32)> = None;
            for &t in self.order.get(start..end).unwrap_or(&[]) {
                if out.get(usize::from(t)).is_none_or(|o| o.is_some()) {
                    continue;
                }
                for (b, d) in self.cand[usize::from(t)].iter().map(Cand::pair) {
                    if self.blob_track[usize::from(b)] == NONE && best.is_none_or(|x| d < x.2) {
                        best = Some((t, b, d));
                    }
                }
            }
            let Some((t, b, _)) = best else {
                return;
            };
            if let Some(o) = out.get_mut(usize::from(t)) {
                *o = Some(b);
            }
            self.blob_track[usize::from(b)] = t;
        }
    }
}

#[cfg(test)]
#[path = "assign_reference.rs"]
mod reference;

#[cfg(test)]
mod tests {
    use std::vec::Vec;

    use super::*;
    use proptest::prelude::*;

    /// Best (matches, cost) over every partial injective assignment, by enumeration.
    fn brute_force(tracks: &[Option<Prediction>], blobs: &[(i32, i32)]) -> (u32, u64) {
        fn go(
            t: usize,
            used: &mut Vec<bool>,
            tracks: &[Option<Prediction>],
            blobs: &[(i32, i32)],
            acc: (u32, u64),
            best: &mut (u32, u64),
        ) {
            if t == tracks.len() {
                if acc.0 > best.0 || (acc.0 == best.0 && acc.1 < best.1) {
                    *best = acc;
                }
                return;
            }
            go(t + 1, used, tracks, blobs, acc, best);
            let Some(p) = tracks[t] else { return };
            for (b, &(x, y)) in blobs.iter().enumerate() {
                if used[b] {
                    continue;
                }
                if let Some(d) = distance_q8(&p, x, y) {
                    used[b] = true;
                    go(
                        t + 1,
                        used,
                        tracks,
                        blobs,
                        (acc.0 + 1, acc.1 + u64::from(d)),
                        best,
                    );
                    used[b] = false;
                }
            }
        }
        let mut best = (0, 0);
        go(
            0,
            &mut std::vec![false; blobs.len()],
            tracks,
            blobs,
            (0, 0),
            &mut best,
        );
        best
    }

    fn value(
        tracks: &[Option<Prediction>],
        blobs: &[(i32, i32)],
        out: &[Option<u16>],
    ) -> (u32, u64) {
        let mut seen = std::collections::BTreeSet::new();
        let mut v = (0, 0);
        for (t, o) in out.iter().enumerate() {
            if let Some(b) = o {
                assert!(seen.insert(*b), "blob {b} matched twice");
                let p = tracks[t].expect("only live tracks match");
                let (x, y) = blobs[usize::from(*b)];
                let d = distance_q8(&p, x, y).expect("match inside the search circle");
                v = (v.0 + 1, v.1 + u64::from(d));
            }
        }
        v
    }

    fn arb_scene() -> impl Strategy<Value = (Vec<Option<Prediction>>, Vec<(i32, i32)>)> {
        // A small area so that groups form; radius 2..6 px.
        let track = proptest::option::weighted(
            0.85,
            (0i32..12 * 256, 0i32..12 * 256, 2u32 * 256..6 * 256).prop_map(|(x, y, r)| {
                Prediction {
                    x_q8: x,
                    y_q8: y,
                    radius_q8: r,
                }
            }),
        );
        (
            proptest::collection::vec(track, 0..7),
            proptest::collection::vec((0i32..12 * 256, 0i32..12 * 256), 0..7),
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]

        /// Within the exact bound the decomposition into groups finds the global optimum.
        #[test]
        fn matches_brute_force((tracks, blobs) in arb_scene()) {
            let mut a = Assigner::<16>::new();
            let mut out = [None; 16];
            let stats = a.assign(&tracks, &blobs, &mut out[..tracks.len()]);
            let got = value(&tracks, &blobs, &out[..tracks.len()]);
            let want = brute_force(&tracks, &blobs);
            // Groups bigger than GROUP_MAX fall back to greedy (counted): only then may it differ.
            if stats.overflow == 0 {
                prop_assert_eq!(got, want);
            } else {
                prop_assert!(got.0 <= want.0);
            }
            for (b, &t) in a.blob_track.iter().enumerate().take(blobs.len()) {
                if t != NONE {
                    prop_assert_eq!(out[usize::from(t)], Some(b as u16));
                }
            }
        }
    }

    /// Scenes of many tracks and blobs over a field of 64 x 64 px: bands of a few blobs, dense
    /// corners that overflow the candidates, groups beyond the exact bound, and circles holding
    /// more blobs than the banded search sorts (its fallback).
    fn arb_crowd() -> impl Strategy<Value = (Vec<Option<Prediction>>, Vec<(i32, i32)>)> {
        let track = proptest::option::weighted(
            0.9,
            (0i32..64 * 256, 0i32..64 * 256, 256u32..40 * 256).prop_map(|(x, y, r)| Prediction {
                x_q8: x,
                y_q8: y,
                radius_q8: r,
            }),
        );
        let coord = prop_oneof![0i32..64 * 256, 0i32..4 * 256];
        (
            proptest::collection::vec(track, 0..60),
            proptest::collection::vec((coord.clone(), coord), 0..70),
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]

        /// The banded search and the grouping by sorting give exactly what the all-pairs
        /// assignment gave: the same candidates in the same order, matches and counters.
        #[test]
        fn same_as_all_pairs((tracks, blobs) in arb_crowd()) {
            let mut a = Assigner::<64>::new();
            let mut r = reference::Assigner::<64>::new();
            let (mut out, mut want) = ([None; 64], [None; 64]);
            let n = tracks.len();
            let got = a.assign(&tracks, &blobs, &mut out[..n]);
            let stats = r.assign(&tracks, &blobs, &mut want[..n]);
            prop_assert_eq!(got, stats);
            for t in 0..n {
                prop_assert_eq!(out[t], want[t].map(u16::from));
                let c: Vec<(u16, u32)> = a.candidates(t).iter().map(Cand::pair).collect();
                let w: Vec<(u16, u32)> = r
                    .candidates(t)
                    .iter()
                    .map(|c| (u16::from(c.blob()), c.dist_q8()))
                    .collect();
                prop_assert_eq!(c, w);
            }
            for b in 0..blobs.len().min(64) {
                let w = r.blob_track[b];
                prop_assert_eq!(a.blob_track[b], if w == u8::MAX { NONE } else { u16::from(w) });
            }
        }
    }

    #[test]
    fn capacities_beyond_255_tracks_work() {
        // 600 tracks on a grid 20 px apart, each with its blob 1 px off: all matched, none shared.
        let tracks: Vec<Option<Prediction>> = (0..600)
            .map(|i| {
                Some(Prediction {
                    x_q8: (i % 30) * 20 * 256,
                    y_q8: (i / 30) * 20 * 256,
                    radius_q8: 8 * 256,
                })
            })
            .collect();
        let blobs: Vec<(i32, i32)> = (0..600)
            .rev()
            .map(|i| ((i % 30) * 20 * 256 + 256, (i / 30) * 20 * 256))
            .collect();
        let mut a = Box::new(Assigner::<1024>::new());
        let mut out = std::vec![None; 600];
        let stats = a.assign(&tracks, &blobs, &mut out);
        assert_eq!(stats, AssignStats::default());
        for (t, o) in out.iter().enumerate() {
            assert_eq!(*o, Some(599 - t as u16));
        }
    }

    #[test]
    fn crossing_pair_prefers_more_matches_then_less_displacement() {
        let p = |x: i32, y: i32| {
            Some(Prediction {
                x_q8: x * 256,
                y_q8: y * 256,
                radius_q8: 5 * 256,
            })
        };
        // Track 0 is nearest blob 0, but taking it leaves track 1 with nothing: the maximum matching
        // gives track 0 blob 1 and track 1 blob 0.
        let tracks = [p(0, 0), p(6, 0)];
        let blobs = [(2 * 256, 0), (-3 * 256, 0)];
        let mut a = Assigner::<4>::new();
        let mut out = [None; 2];
        let stats = a.assign(&tracks, &blobs, &mut out);
        assert_eq!(out, [Some(1), Some(0)]);
        assert_eq!(stats.ambiguous, 1);
        // Equal counts: the smaller sum wins.
        let blobs = [(256, 0), (5 * 256, 0)];
        a.assign(&tracks, &blobs, &mut out);
        assert_eq!(out, [Some(0), Some(1)]);
    }

    #[test]
    fn large_group_is_counted_and_still_matched() {
        let tracks: Vec<Option<Prediction>> = (0..10)
            .map(|i| {
                Some(Prediction {
                    x_q8: i * 256,
                    y_q8: 0,
                    radius_q8: 20 * 256,
                })
            })
            .collect();
        let blobs: Vec<(i32, i32)> = (0..10).map(|i| (i * 256 + 64, 0)).collect();
        let mut a = Assigner::<16>::new();
        let mut out = [None; 10];
        let stats = a.assign(&tracks, &blobs, &mut out);
        assert!(stats.overflow >= 1);
        assert!(out.iter().all(Option::is_some));
    }
}
