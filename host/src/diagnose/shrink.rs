//! How far a candidate shrinks the held-out gap: of the raw total gap, and of its part above the
//! noise floor (the gap two samples of these sizes from one distribution show on average, which
//! no model can close), each with a 90 % bootstrap interval.

use std::collections::BTreeMap;

use super::Candidate;
use super::null::{floor_for, interval};

/// The baseline's side of every comparison on the held-out part.
pub(super) struct Judge<'a> {
    /// Bootstrap totals per batch (0 = the baseline), resampling the held-out impacts, centred on
    /// the point estimates.
    pub boots: &'a [Vec<f64>],
    pub before: f64,
    pub before_per: &'a [f64],
    /// Held-out noise floor of the baseline batch.
    pub floor: f64,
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
        let raw: Vec<f64> = self.boots[0]
            .iter()
            .zip(&self.boots[k])
            .map(|(b, a)| 1.0 - a / b)
            .collect();
        let above: Vec<f64> = self.boots[0]
            .iter()
            .zip(&self.boots[k])
            .map(|(b, a)| 1.0 - (a - floor_after) / (b - self.floor))
            .collect();
        let per_observable: BTreeMap<String, [f64; 2]> = names
            .iter()
            .enumerate()
            .map(|(j, name)| (name.to_string(), [self.before_per[j], after.1[j]]))
            .collect();
        Candidate {
            effect,
            strength,
            unit: unit.into(),
            gap_before: self.before,
            gap_after: after.0,
            shrink: 1.0 - after.0 / self.before,
            excess_before,
            excess_after,
            excess_shrink: 1.0 - excess_after / excess_before,
            interval: interval(raw, self.alpha2),
            excess_interval: interval(above, self.alpha2),
            per_observable,
            calibration,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn judge(boots: &[Vec<f64>]) -> Judge<'_> {
        Judge {
            boots,
            before: 0.3,
            before_per: &[0.5, 0.1],
            floor: 0.1,
            n_hold: 300,
            n_base: 1000,
            alpha2: 0.05,
        }
    }

    #[test]
    fn a_model_at_the_floor_closes_all_of_the_excess_and_part_of_the_raw_gap() {
        let boots = vec![vec![0.32, 0.30, 0.28, 0.30], vec![0.11, 0.09, 0.10, 0.10]];
        let c = judge(&boots).candidate(
            1,
            &["e", "en"],
            1000,
            (0.1, &[0.1, 0.1]),
            "drag".into(),
            1.0,
            "1",
            [0.0; 2],
        );
        assert!((c.shrink - 2.0 / 3.0).abs() < 1e-12);
        assert!(c.excess_shrink.abs() > 0.999 && c.excess_after.abs() < 1e-12);
        assert!((c.excess_before - 0.2).abs() < 1e-12);
        assert_eq!(c.per_observable["e"], [0.5, 0.1]);
        assert!(
            c.excess_interval[0] <= c.excess_shrink
                && c.excess_shrink <= c.excess_interval[1] + 1e-12
        );
    }

    #[test]
    fn a_smaller_batch_has_a_higher_floor() {
        let boots = vec![vec![0.3; 4], vec![0.2; 4]];
        let big = judge(&boots).candidate(
            1,
            &["e", "en"],
            1000,
            (0.2, &[0.2, 0.2]),
            "x".into(),
            1.0,
            "1",
            [0.0; 2],
        );
        let small = judge(&boots).candidate(
            1,
            &["e", "en"],
            250,
            (0.2, &[0.2, 0.2]),
            "x".into(),
            1.0,
            "1",
            [0.0; 2],
        );
        assert!(small.excess_after < big.excess_after);
        assert!((big.excess_after - 0.1).abs() < 1e-12);
        // sqrt((1/300 + 1/250) / (1/300 + 1/1000)) = 1.3009
        assert!((0.2 - small.excess_after - 0.1 * 1.30089).abs() < 1e-4);
    }
}
