//! The assignment as it was before the banded candidate search: every track against every blob.
//! Test-only reference that [`super::Assigner`] must agree with exactly.
//!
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

pub use super::{AssignStats, Prediction};

/// Largest group (tracks and blobs each) solved exactly.
pub const GROUP_MAX: usize = 6;
const MASKS: usize = 1 << GROUP_MAX;
/// Candidates kept per track (the nearest ones; more are counted as an overflow).
pub const CANDIDATES: usize = 8;
const NONE: u8 = u8::MAX;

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
