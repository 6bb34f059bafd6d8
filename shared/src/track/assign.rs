//! Frame-to-frame assignment (Eq. 12 of the paper): inside each track's search circle, match as
//! many blobs as possible and, among those assignments, minimise the sum of Euclidean distances
//! between predicted and measured centroids.
//!
//! Tracks that share a candidate blob form a group; groups are independent, so the global optimum
//! is the union of the groups' optima. Each group of at most [`GROUP_MAX`] tracks and blobs is
//! solved exactly by a dynamic programme over subsets of its blobs; a larger group (rare: it needs
//! many particles within one search radius) is matched greedily, nearest pair first, and counted.
//! Distances are integer (1/256 px, rounded down), so the optimum is exact and reproducible.

use heapless::Vec;

/// Largest group (tracks and blobs each) solved exactly.
pub const GROUP_MAX: usize = 6;
const MASKS: usize = 1 << GROUP_MAX;
/// Candidates kept per track (the nearest ones; more are counted as an overflow).
pub const CANDIDATES: usize = 8;
const NONE: u8 = u8::MAX;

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
    let dx = i128::from(x_q8) - i128::from(p.x_q8);
    let dy = i128::from(y_q8) - i128::from(p.y_q8);
    let d2 = dx * dx + dy * dy;
    let r = i128::from(p.radius_q8);
    // d <= radius < 2^32, so the root fits u32.
    (d2 <= r * r).then(|| d2.isqrt() as u32)
}

/// A candidate: blob index in the low 8 bits, distance (1/256 px, saturated at 2^24 - 1) above.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Cand(u32);

impl Cand {
    fn new(blob: u8, dist_q8: u32) -> Self {
        Self((dist_q8.min((1 << 24) - 1) << 8) | u32::from(blob))
    }
    pub fn blob(self) -> u8 {
        (self.0 & 0xff) as u8
    }
    pub fn dist_q8(self) -> u32 {
        self.0 >> 8
    }
    fn pair(&self) -> (u8, u32) {
        (self.blob(), self.dist_q8())
    }
}

/// Working memory of [`Assigner::assign`] (kept in the tracker so the stack stays small).
#[derive(Debug)]
pub struct Assigner<const T: usize> {
    /// Per track: (blob, distance) candidates, nearest kept.
    cand: [Vec<Cand, CANDIDATES>; T],
    parent: [u8; T],
    blob_owner: [u8; T],
    /// Track matched to each blob (NONE if unmatched), after `assign`.
    pub blob_track: [u8; T],
}

impl<const T: usize> Default for Assigner<T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const T: usize> Assigner<T> {
    const FITS: () = assert!(T < NONE as usize, "track capacity must be below 255");

    pub fn new() -> Self {
        let () = Self::FITS;
        Self {
            cand: core::array::from_fn(|_| Vec::new()),
            parent: [0; T],
            blob_owner: [NONE; T],
            blob_track: [NONE; T],
        }
    }

    /// Candidate blobs of track `t` from the last `assign` (blob index, distance q8).
    pub fn candidates(&self, t: usize) -> &[Cand] {
        self.cand.get(t).map_or(&[], |c| c.as_slice())
    }

    fn find(&mut self, mut t: u8) -> u8 {
        while let Some(&p) = self.parent.get(usize::from(t)) {
            if p == t {
                break;
            }
            t = p;
        }
        t
    }

    /// Match `tracks[i]` (None = slot not live) to `blobs` (centroids q8; only the first `T`
    /// are considered). Writes the matched blob of each track into `out` (None = unmatched) and
    /// fills [`Self::blob_track`].
    pub fn assign(
        &mut self,
        tracks: &[Option<Prediction>],
        blobs: &[(i32, i32)],
        out: &mut [Option<u8>],
    ) -> AssignStats {
        let mut stats = AssignStats::default();
        let nt = tracks.len().min(T);
        let nb = blobs.len().min(T);
        self.blob_owner = [NONE; T];
        self.blob_track = [NONE; T];
        for o in out.iter_mut() {
            *o = None;
        }
        for c in self.cand.iter_mut() {
            c.clear();
        }
        for t in 0..nt {
            let c = &mut self.cand[t];
            if let Some(Some(p)) = tracks.get(t) {
                for (b, &(x, y)) in blobs.iter().take(nb).enumerate() {
                    let Some(d) = distance_q8(p, x, y) else {
                        continue;
                    };
                    if c.push(Cand::new(b as u8, d)).is_err() {
                        stats.overflow = stats.overflow.saturating_add(1);
                        // Keep the nearest: replace the farthest if this one is nearer.
                        if let Some(far) = c.iter_mut().max_by_key(|e| e.dist_q8())
                            && far.dist_q8() > d
                        {
                            *far = Cand::new(b as u8, d);
                        }
                    }
                }
            }
            self.parent[t] = t as u8;
        }
        // Union tracks that share a blob.
        for t in 0..nt {
            for k in 0..self.cand[t].len() {
                let b = usize::from(self.cand[t][k].blob());
                let owner = self.blob_owner[b];
                if owner == NONE {
                    self.blob_owner[b] = t as u8;
                } else {
                    let (ra, rb) = (self.find(owner), self.find(t as u8));
                    if ra != rb {
                        self.parent[usize::from(ra.max(rb))] = ra.min(rb);
                    }
                }
            }
        }
        for t in 0..nt {
            self.parent[t] = self.find(t as u8);
        }
        // Solve each group once, from its root (the group's lowest track index).
        for root in 0..nt {
            if self.cand[root].is_empty() || self.find(root as u8) != root as u8 {
                continue;
            }
            let mut gt: Vec<u8, GROUP_MAX> = Vec::new();
            let mut gb: Vec<u8, GROUP_MAX> = Vec::new();
            let mut fits = true;
            for t in root..nt {
                if self.cand[t].is_empty() || self.find(t as u8) != root as u8 {
                    continue;
                }
                fits &= gt.push(t as u8).is_ok();
                for b in self.cand[t].iter().map(|c| c.blob()) {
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
                self.solve_greedy(root as u8, nt, out);
            }
        }
        stats
    }

    fn solve_exact(&mut self, gt: &[u8], gb: &[u8], out: &mut [Option<u8>]) {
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
        let mut cur = [invalid; MASKS];
        cur[0].valid = true;
        let mut choice = [[NONE; MASKS]; GROUP_MAX];
        for (i, &t) in gt.iter().enumerate() {
            let mut next = [invalid; MASKS];
            for mask in 0..MASKS {
                let here = cur[mask];
                if !here.valid {
                    continue;
                }
                if better(here, next[mask]) {
                    next[mask] = here;
                    choice[i][mask] = NONE;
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
        for m in 1..MASKS {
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

    fn solve_greedy(&mut self, root: u8, nt: usize, out: &mut [Option<u8>]) {
        loop {
            let mut best: Option<(u8, u8, u32)> = None;
            for t in 0..nt {
                if self.find(t as u8) != root || out.get(t).is_none_or(|o| o.is_some()) {
                    continue;
                }
                for (b, d) in self.cand[t].iter().map(Cand::pair) {
                    if self.blob_track[usize::from(b)] == NONE && best.is_none_or(|x| d < x.2) {
                        best = Some((t as u8, b, d));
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
        out: &[Option<u8>],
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
                    prop_assert_eq!(out[usize::from(t)], Some(b as u8));
                }
            }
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
