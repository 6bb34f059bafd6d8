//! What `analyse diagnose --self-check` prints before its summary line.

use rebound_host::diagnose::selfcheck::{SelfCheck, confusion_text};

/// A value to `digits` decimals, `-` when there is none.
fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "-".to_string(), |x| format!("{x:.digits$}"))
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
        "ranked first (upper half) {:.0} % (or a rival the verdict names: {:.0} %), identified {:.0} %, none on no-effect trials {:.0} %, median held-out shrink of the gap above the noise floor {:.0} % (the true effect at its true strength: {:.0} %); of the raw gap {:.0} % (true effect: {:.0} %), {:.1} s",
        100.0 * s.ranked_first_upper,
        100.0 * s.first_or_rival_upper,
        100.0 * s.identified,
        100.0 * s.none_correct,
        100.0 * s.median_excess_shrink,
        100.0 * s.median_truth_excess_shrink,
        100.0 * s.median_shrink,
        100.0 * s.median_truth_shrink,
        s.seconds
    );
    let i = &s.identifiable;
    println!(
        "over the {} identifiable effects ({}; the others are listed above as not identifiable from these observables): ranked first in {:.0} % of {} upper-half trials ({:.0} % counting a confusable partner as its class), identified {:.0} %, median held-out shrink above the noise floor {:.0} %, of the raw gap {:.0} % (true effect: {:.0} %)",
        i.effects.len(),
        i.effects.join(", "),
        100.0 * i.ranked_first_upper,
        i.upper_trials,
        100.0 * i.class_first_upper,
        100.0 * i.identified,
        100.0 * i.median_excess_shrink,
        100.0 * i.median_shrink,
        100.0 * i.median_truth_shrink
    );
}
