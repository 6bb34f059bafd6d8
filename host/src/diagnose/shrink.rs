//! How far a candidate shrinks the held-out gap: of the raw total gap, and of its part above the
//! noise floor (the gap two samples of these sizes from one distribution show on average, which
//! no model can close), each with a 90 % bootstrap interval.

use std::collections::BTreeMap;

use super::null::{Boot, floor_for, interval};
use super::{Candidate, ObservableShrink, Rival};

/// The baseline's side of every comparison on the held-out part.
pub(super) struct Judge<'a> {
    /// Bootstrap resamples per batch, resampling the held-out impacts, centred on the point
    /// estimates.
    pub boots: &'a Boot,
    /// The batch compared against (the default base, or the calibrated one).
    pub base: usize,
    pub before: f64,
    pub before_per: &'a [f64],
    /// Held-out noise floor of the baseline batch, in total and per observable.
    pub floor: f64,
    pub floor_per: &'a [f64],
    pub n_hold: usize,
    pub n_base: usize,
    /// One-sided tail of the intervals.
    pub alpha2: f64,
}

impl Judge<'_> {
    /// Candidate `k` (its batch's index in `boots`) with `n` simulated impacts and held-out gap
    /// `after` (total, per observable).
    #[allow(clippy::too_many_arguments)]
    pub fn candidate(
        &self,
        k: usize,
        names: &[&str],
        n: usize,
        after: (f64, &[f64]),
        effect: String,
        strength: f64,
        unit: &str,
        calibration: [f64; 2],
    ) -> Candidate {
        let floor_after = floor_for(self.floor, self.n_hold, self.n_base, n);
        let (excess_before, excess_after) = (self.before - self.floor, after.0 - floor_after);
        let total = &self.boots.total;
        let shrinks = |fb: f64, fa: f64, pick: &dyn Fn(usize, usize) -> f64| -> Vec<f64> {
            (0..total[0].len())
                .map(|b| 1.0 - (pick(k, b) - fa) / (pick(self.base, b) - fb))
                .collect()
        };
        let raw = shrinks(0.0, 0.0, &|i, b| total[i][b]);
        let above = shrinks(self.floor, floor_after, &|i, b| total[i][b]);
        let per_observable: BTreeMap<String, [f64; 2]> = names
            .iter()
            .enumerate()
            .map(|(j, name)| (name.to_string(), [self.before_per[j], after.1[j]]))
            .collect();
        let per_observable_shrink = names
            .iter()
            .enumerate()
            .map(|(j, name)| {
                let (b, a) = (self.before_per[j], after.1[j]);
                let fb = self.floor_per[j];
                let fa = floor_for(fb, self.n_hold, self.n_base, n);
                let pick = |i: usize, r: usize| self.boots.per[i][r][j];
                let above = b > fb;
                let s = ObservableShrink {
                    shrink: 1.0 - a / b,
                    interval: interval(shrinks(0.0, 0.0, &pick), self.alpha2),
                    excess_shrink: above.then(|| 1.0 - (a - fa) / (b - fb)),
                    excess_interval: above.then(|| interval(shrinks(fb, fa, &pick), self.alpha2)),
                };
                (name.to_string(), s)
            })
            .collect();
        Candidate {
            effect,
            kind: "effect".into(),
            variant: None,
            strength,
            unit: unit.into(),
            parameters: Vec::new(),
            gap_before: self.before,
            gap_after: after.0,
            shrink: 1.0 - after.0 / self.before,
            excess_before,
            excess_after,
            excess_shrink: 1.0 - excess_after / excess_before,
            interval: interval(raw, self.alpha2),
            excess_interval: interval(above, self.alpha2),
            per_observable,
            per_observable_shrink,
            calibration,
        }
    }
}

/// For each candidate (in rank order), the share of the `boot` resamples in which it shrinks the
/// total gap most (`total[k]` are the resamples of batch k, `base` the one compared against; ties
/// go to the earlier-ranked candidate).
pub(super) fn first_shares(
    candidates: &[(Candidate, usize)],
    total: &[Vec<f64>],
    base: usize,
    boot: usize,
) -> Vec<f64> {
    let mut wins = vec![0usize; candidates.len()];
    for (b, &base) in total[base].iter().enumerate().take(boot) {
        let shrink = |k: usize| 1.0 - total[k][b] / base;
        let mut best: Option<(usize, f64)> = None;
        for (i, (_, k)) in candidates.iter().enumerate() {
            let s = shrink(*k);
            if best.is_none_or(|(_, v)| s > v) {
                best = Some((i, s));
            }
        }
        if let Some((i, _)) = best {
            wins[i] += 1;
        }
    }
    wins.iter()
        .map(|&w| w as f64 / boot.max(1) as f64)
        .collect()
}

/// The verdict's words on its rivals (empty without any).
pub(super) fn rivals_text(rivals: &[Rival], confidence: f64) -> String {
    if rivals.is_empty() {
        return String::new();
    }
    let names: Vec<String> = rivals
        .iter()
        .map(|r| format!("{} ({:.0} %)", r.effect, 100.0 * r.share))
        .collect();
    format!(
        "; the held-out data hardly separate it ({:.0} % of resamples rank it first) from {}",
        100.0 * confidence,
        names.join(", ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Resamples whose two observables both equal the total.
    fn boot(total: Vec<Vec<f64>>) -> Boot {
        let per = total
            .iter()
            .map(|batch| batch.iter().map(|&x| vec![x, x]).collect())
            .collect();
        Boot { total, per }
    }

    fn judge(boots: &Boot) -> Judge<'_> {
        Judge {
            boots,
            base: 0,
            before: 0.3,
            before_per: &[0.5, 0.1],
            floor: 0.1,
            floor_per: &[0.1, 0.1],
            n_hold: 300,
            n_base: 1000,
            alpha2: 0.05,
        }
    }

    /// Candidate 1 with `n` impacts whose held-out gap is `after` in total and per observable.
    fn at(boots: &Boot, n: usize, after: f64) -> Candidate {
        let per = [after; 2];
        judge(boots).candidate(
            1,
            &["e", "en"],
            n,
            (after, &per),
            "x".into(),
            1.0,
            "1",
            [0.0; 2],
        )
    }

    #[test]
    fn a_model_at_the_floor_closes_all_of_the_excess_and_part_of_the_raw_gap() {
        let boots = boot(vec![
            vec![0.32, 0.30, 0.28, 0.30],
            vec![0.11, 0.09, 0.10, 0.10],
        ]);
        let c = at(&boots, 1000, 0.1);
        assert!((c.shrink - 2.0 / 3.0).abs() < 1e-12);
        assert!(c.excess_shrink.abs() > 0.999 && c.excess_after.abs() < 1e-12);
        assert!((c.excess_before - 0.2).abs() < 1e-12);
        assert_eq!(c.per_observable["e"], [0.5, 0.1]);
        // e closes from 0.5 to its floor; en was at its floor already, so it has no excess.
        let (e, en) = (
            &c.per_observable_shrink["e"],
            &c.per_observable_shrink["en"],
        );
        assert!((e.shrink - 0.8).abs() < 1e-12 && (e.excess_shrink.unwrap() - 1.0).abs() < 1e-12);
        assert!(e.interval[0] <= e.interval[1]);
        assert!(en.excess_shrink.is_none() && en.excess_interval.is_none());
        assert!(
            c.excess_interval[0] <= c.excess_shrink
                && c.excess_shrink <= c.excess_interval[1] + 1e-12
        );
    }

    #[test]
    fn shares_of_first_rank_split_between_close_candidates() {
        // Batch 1 and 2 shrink the gap alike (they swap the lead), batch 3 never leads.
        let total = vec![
            vec![1.0; 4],
            vec![0.4, 0.5, 0.4, 0.5],
            vec![0.5, 0.4, 0.45, 0.45],
            vec![0.9; 4],
        ];
        let boots = boot(vec![vec![0.3; 4], vec![0.2; 4]]);
        let c = at(&boots, 1000, 0.2);
        let cands = vec![(c.clone(), 1), (c.clone(), 2), (c, 3)];
        let shares = first_shares(&cands, &total, 0, 4);
        assert_eq!(shares, vec![0.5, 0.5, 0.0]);
        let r = Rival {
            effect: "adhesion".into(),
            strength: 0.3,
            shrink: 0.7,
            share: 0.5,
        };
        assert!(rivals_text(&[r], 0.5).contains("adhesion (50 %)"));
        assert!(rivals_text(&[], 1.0).is_empty());
    }

    #[test]
    fn a_smaller_batch_has_a_higher_floor() {
        let boots = boot(vec![vec![0.3; 4], vec![0.2; 4]]);
        let big = at(&boots, 1000, 0.2);
        let small = at(&boots, 250, 0.2);
        assert!(small.excess_after < big.excess_after);
        assert!((big.excess_after - 0.1).abs() < 1e-12);
        // sqrt((1/300 + 1/250) / (1/300 + 1/1000)) = 1.3009
        assert!((0.2 - small.excess_after - 0.1 * 1.30089).abs() < 1e-4);
    }
}
