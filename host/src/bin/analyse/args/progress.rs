//! The progress bars of long work, one style: n/N, the unit, the time so far and the ETA, on
//! stderr, and nothing at all when stderr is not a terminal (logs and tests see no bar text).

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// A bar over `len` items of `unit` (e.g. "impacts", "trials"), hidden off a terminal.
pub fn bar(len: u64, unit: &str) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    let template = format!("{{msg}}{{bar:40}} {{pos}}/{{len}} {unit}  {{elapsed}} (eta {{eta}})");
    bar.set_style(
        ProgressStyle::with_template(&template).unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

/// A bar with a label before it (`label: `).
pub fn labelled(len: u64, unit: &str, label: &str) -> ProgressBar {
    let b = bar(len, unit);
    b.set_message(format!("{label}: "));
    b
}
