extern crate std;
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

fn value(tracks: &[Option<Prediction>], blobs: &[(i32, i32)], out: &[Option<u8>]) -> (u32, u64) {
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
        (0i32..12 * 256, 0i32..12 * 256, 2u32 * 256..6 * 256).prop_map(|(x, y, r)| Prediction {
            x_q8: x,
            y_q8: y,
            radius_q8: r,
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
