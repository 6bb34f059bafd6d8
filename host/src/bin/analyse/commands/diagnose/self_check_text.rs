//! What `analyse diagnose --self-check` prints before its summary line.

use rebound_host::diagnose::selfcheck::{SelfCheck, confusion_text};

/// A value to `digits` decimals, `-` when there is none.
fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "-".to_string(), |x| format!("{x:.digits$}"))
}

/// A share as a percentage, `-` when no trial counted (0 of 0 is no share, not NaN %).
fn pct(x: f64) -> String {
    if x.is_finite() {
        format!("{:.0} %", 100.0 * x)
    } else {
        "- (no such trials)".to_string()
    }
}

pub fn print(s: &SelfCheck) {
    let id = &s.identifiability;
    println!(
        "identifiability at {} measured / {} simulated qualified impacts (gap-test critical value {:.3}):",
        id.n_measured, id.n_simulated, id.critical
    );
    for e in &id.effects {
        println!("  {:>20}: {}", e.effect, e.reason);
        println!(
            "  {:>20}  without the joint gap (critical {:.3}): {} {:.3} vs {:.3} needed",
            "", id.critical_marginal, e.marginal.0, e.marginal.1, e.marginal.2
        );
    }
    for t in &s.trials {
        println!(
            "trial {:>3}/{} hidden {:>20} {:>9.4}{} -> verdict {:>20}{}  top {:>20}  rank {}  fitted {}  shrink {} (truth {}; above the floor {})  p {:.3}",
            t.index + 1,
            s.planned_trials,
            t.hidden,
            t.strength,
            if t.identifiable { " " } else { "*" },
            t.verdict,
            if t.rivals.is_empty() {
                String::new()
            } else {
                format!(" (rivals {})", t.rivals.join(", "))
            },
            t.top,
            opt(t.rank.map(|r| r as f64), 0),
            opt(t.fitted, 4),
            opt(t.shrink, 3),
            opt(t.truth_shrink, 3),
            opt(t.excess_shrink, 3),
            t.p_value
        );
    }
    println!("(* not identifiable at these sizes)");
    print!("{}", confusion_text(s));
    println!(
        "ranked first (upper half) {} (or a rival the verdict names: {}), identified {}, none on no-effect trials {}, median held-out shrink of the gap above the noise floor {} (the true effect at its true strength: {}); of the raw gap {} (true effect: {}), {:.1} s",
        pct(s.ranked_first_upper),
        pct(s.first_or_rival_upper),
        pct(s.identified),
        pct(s.none_correct),
        pct(s.median_excess_shrink),
        pct(s.median_truth_excess_shrink),
        pct(s.median_shrink),
        pct(s.median_truth_shrink),
        s.seconds
    );
    let i = &s.identifiable;
    println!(
        "over the {} identifiable effects ({}; the others are listed above as not identifiable from these observables): ranked first in {} of {} upper-half trials ({} counting a confusable partner as its class), identified {}, median held-out shrink above the noise floor {}, of the raw gap {} (true effect: {})",
        i.effects.len(),
        i.effects.join(", "),
        pct(i.ranked_first_upper),
        i.upper_trials,
        pct(i.class_first_upper),
        pct(i.identified),
        pct(i.median_excess_shrink),
        pct(i.median_shrink),
        pct(i.median_truth_shrink)
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_share_of_no_trials_is_a_dash_not_nan() {
        assert_eq!(pct(0.875), "88 %");
        assert_eq!(pct(f64::NAN), "- (no such trials)");
        assert_eq!(opt(None, 3), "-");
        assert_eq!(opt(Some(0.88249), 3), "0.882");
    }
}
