//! What `analyse diagnose` writes: `diagnosis.json`, a readable `report.md` and the plots.

use std::fmt::Write as _;
use std::path::Path;

use super::DiagnoseError;
use super::plot::plots;
use super::{Diagnosis, Samples};
use crate::file_error::FileError;
use crate::report::FigureOptions;
use crate::report::html::{self, Block, Section};
use crate::report::style;

/// Write `diagnosis.json`, `report.md`, `report.html` and the plots into `dir` (created if
/// missing), with the default figure options.
pub fn write_outputs(dir: &Path, d: &Diagnosis, s: &Samples) -> Result<(), DiagnoseError> {
    write_outputs_with(dir, d, s, &FigureOptions::default())
}

/// [`write_outputs`] with the figures' resolution and label.
pub fn write_outputs_with(
    dir: &Path,
    d: &Diagnosis,
    s: &Samples,
    fig: &FigureOptions,
) -> Result<(), DiagnoseError> {
    let io = FileError::io;
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let path = dir.join("diagnosis.json");
    let json = serde_json::to_string_pretty(d).map_err(FileError::json(&path))?;
    std::fs::write(&path, json).map_err(io(&path))?;
    let x50: Vec<(String, f64)> = d
        .where_
        .iter()
        .filter(|w| w.condition == "statistic x50")
        .filter_map(|w| w.measured.map(|m| (w.observable.clone(), m)))
        .collect();
    let figures = plots(dir, d, s, &x50, fig)?;
    let path = dir.join("report.md");
    let md = markdown(d, &figures);
    std::fs::write(&path, &md).map_err(io(&path))?;
    let path = dir.join("report.html");
    let value = serde_json::to_value(d).map_err(FileError::json(&path))?;
    let page = html_page(dir, d, &value, &md, &figures, fig.label.as_deref())?;
    std::fs::write(&path, page).map_err(io(&path))?;
    Ok(())
}

/// report.html of a diagnosis: the verdict, the gap per observable, the figures inline, the
/// readable report and the provenance of `value` (the diagnosis.json value) when it has one.
fn html_page(
    dir: &Path,
    d: &Diagnosis,
    value: &serde_json::Value,
    md: &str,
    figures: &[String],
    label: Option<&str>,
) -> Result<String, DiagnoseError> {
    let mut result = vec![Block::Pre(short(d))];
    if let Some(t) = value
        .pointer("/gap/per_observable")
        .and_then(|v| html::object_table(v, "observable"))
    {
        result.push(Block::Text("Gap per observable:".into()));
        result.push(t);
    }
    let mut figs = Vec::new();
    for f in figures.iter().filter(|f| f.ends_with(".svg")) {
        let path = dir.join(f);
        let svg = std::fs::read_to_string(&path).map_err(FileError::io(&path))?;
        figs.push(Block::Figure {
            caption: f.clone(),
            svg,
        });
    }
    if figs.is_empty() {
        figs.push(Block::Text(
            "No figure could be drawn (no finite values).".into(),
        ));
    }
    Ok(html::render(
        &style::title("Sim-to-real diagnosis", label),
        value,
        &[
            Section::new("Result", result),
            Section::new("Figures", figs),
            Section::new("Report", vec![Block::Pre(md.to_string())]),
        ],
    ))
}

fn pct(x: f64) -> String {
    if x.is_finite() {
        format!("{:.0} %", 100.0 * x)
    } else {
        "-".into()
    }
}

/// A few lines for the terminal.
pub fn short(d: &Diagnosis) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "gap ({}): total {:.3} (noise floor {:.3}; held out {:.3}), p = {:.3}",
        d.mode, d.gap.total, d.gap.noise_floor, d.gap.holdout_noise_floor, d.gap.p_value
    );
    for (k, g) in &d.gap.per_observable {
        let _ = writeln!(
            s,
            "  {k:7} {:.3}{}",
            g.gap,
            g.p_value.map_or(String::new(), |p| format!("  p {p:.3}"))
        );
    }
    if let Some(c) = &d.calibration {
        let _ = writeln!(
            s,
            "calibration: gap {:.3} -> {:.3}, shrink {} (above the floor {} [{}, {}]), left p = {:.3}",
            c.gap_before,
            c.gap_after,
            pct(c.shrink),
            pct(c.excess_shrink),
            pct(c.excess_interval[0]),
            pct(c.excess_interval[1]),
            c.p_value
        );
        for p in &c.parameters {
            let _ = writeln!(s, "  {}", super::calibrate::words(p));
        }
    }
    for c in d.candidates.iter().take(4) {
        let _ = writeln!(
            s,
            "  {:20} {:28} gap {:.3} -> {:.3}  shrink {} [{}, {}]; above the floor {} [{}, {}]",
            c.effect,
            strength_text(c),
            c.gap_before,
            c.gap_after,
            pct(c.shrink),
            pct(c.interval[0]),
            pct(c.interval[1]),
            pct(c.excess_shrink),
            pct(c.excess_interval[0]),
            pct(c.excess_interval[1])
        );
    }
    if let Some(t) = &d.truth {
        let _ = writeln!(
            s,
            "  truth: {} at {:.4} {} shrinks the gap {} (above the floor {})",
            t.effect,
            t.strength,
            t.unit,
            pct(t.shrink),
            pct(t.excess_shrink)
        );
    }
    let _ = writeln!(s, "verdict: {} ({})", d.verdict.effect, d.verdict.reason);
    if let Some(c) = &d.camera {
        let _ = writeln!(s, "{}", camera_line(c));
    }
    s
}

/// One line on the held-out check through the rendered lens.
pub fn camera_line(c: &super::camera::CameraCheck) -> String {
    let mut s = format!(
        "rendered lens ({} particles per batch, {:.0} s): baseline {} qualified, held-out gap {:.3}",
        c.particles, c.seconds, c.baseline_qualified, c.gap_before
    );
    if let (Some(e), Some(st)) = (&c.effect, c.strength) {
        let _ = write!(
            s,
            "; {e} at {st:.4}: {} qualified, gap {} (shrink {})",
            c.qualified.unwrap_or(0),
            c.gap_after.map_or("-".into(), |g| format!("{g:.3}")),
            c.shrink.map_or("-".into(), pct)
        );
    }
    for n in &c.notes {
        let _ = write!(s, "; {n}");
    }
    s
}

/// A candidate's fitted strength, or its model-form variant, with the base fitted jointly.
fn strength_text(c: &super::Candidate) -> String {
    let mut s = match &c.variant {
        Some(v) => v.clone(),
        None => format!("{:.4} {}", c.strength, c.unit),
    };
    let moved: Vec<String> = c
        .parameters
        .iter()
        .map(|p| match &p.value {
            super::Value::Number(x) if p.parameter == "modulus" => {
                format!("{} {x:.3e}", p.parameter)
            }
            super::Value::Number(x) => format!("{} {x:.3}", p.parameter),
            super::Value::Name(n) => format!("{} {n}", p.parameter),
        })
        .collect();
    if !moved.is_empty() {
        s += &format!(" (with {})", moved.join(", "));
    }
    s
}

/// What calibration closes, in words and per observable.
fn calibration_section(c: &super::CalibrationReport, mode: &str) -> String {
    let mut s = String::from("\n## Calibration of the base\n\n");
    let moved: Vec<String> = c
        .parameters
        .iter()
        .filter(|p| p.moved || p.at_bound)
        .map(super::calibrate::words)
        .collect();
    let sample = if mode == "summary" {
        "in-sample (summary mode: fitted and measured on the same published statistics)"
    } else {
        "on the held-out part"
    };
    let _ = writeln!(
        s,
        "{} closes {} [{}, {}] of the gap above the noise floor ({} of the raw gap, {:.3} -> {:.3}), {sample}; what is left is {} above the floor (p = {:.3}).\n",
        if moved.is_empty() {
            "Calibration (no parameter moved significantly)".to_string()
        } else {
            moved.join(", ")
        },
        pct(c.excess_shrink),
        pct(c.excess_interval[0]),
        pct(c.excess_interval[1]),
        pct(c.shrink),
        c.gap_before,
        c.gap_after,
        if c.closes_gap {
            "not significantly"
        } else {
            "significantly"
        },
        c.p_value
    );
    s += "| parameter | value | 90 % interval | default | moved | at a bound |\n|---|---|---|---|---|---|\n";
    let v = |x: &super::Value| match x {
        super::Value::Number(n) => format!("{n:.4}"),
        super::Value::Name(n) => n.clone(),
    };
    for p in &c.parameters {
        let iv = p.interval.map_or_else(
            || {
                p.share.map_or("-".into(), |sh| {
                    format!("better in {} of resamples", pct(sh))
                })
            },
            |[lo, hi]| format!("[{lo:.4}, {hi:.4}]"),
        );
        let _ = writeln!(
            s,
            "| {} | {} | {iv} | {} | {} | {} |",
            p.parameter,
            v(&p.value),
            v(&p.default),
            if p.moved { "yes" } else { "no" },
            if p.at_bound {
                "**yes: not a fit**"
            } else {
                "no"
            }
        );
    }
    s += "\n| observable | gap before | after calibration | shrink [90 % CI] | shrink above the floor [90 % CI] |\n|---|---|---|---|---|\n";
    for (k, o) in &c.per_observable {
        let ci = |x: f64, i: [f64; 2]| format!("{} [{}, {}]", pct(x), pct(i[0]), pct(i[1]));
        let above = match (o.shrink.excess_shrink, o.shrink.excess_interval) {
            (Some(x), Some(i)) => ci(x, i),
            _ => "- (at the floor)".into(),
        };
        let _ = writeln!(
            s,
            "| {k} | {:.3} | {:.3} | {} | {above} |",
            o.before,
            o.after,
            ci(o.shrink.shrink, o.shrink.interval)
        );
    }
    s
}

/// The readable report.
pub fn markdown(d: &Diagnosis, figures: &[String]) -> String {
    let mut s = String::from("# Sim-to-real diagnosis\n\n");
    let _ = writeln!(
        s,
        "Mode: **{}**; {} measured impacts ({} for calibration, {} held out); {:.1} s.\n",
        d.mode, d.measured_n, d.calibration_n, d.holdout_n, d.seconds
    );
    for n in &d.notes {
        let _ = writeln!(s, "> {n}\n");
    }
    let _ = writeln!(
        s,
        "## Verdict\n\n**{}** — {} (confidence {:.2}).\n",
        d.verdict.effect, d.verdict.reason, d.verdict.confidence
    );
    if let Some(c) = &d.camera {
        let _ = writeln!(
            s,
            "## Held-out check through the rendered lens\n\nStrengths were fitted through the statistical stand-in; {}.\n",
            camera_line(c)
        );
    }
    let _ = writeln!(
        s,
        "## Gap of the baseline\n\nTotal {:.3} (mean of the per-observable distances in units of the measured spread; two samples of one distribution show {:.3} on average, the noise floor), p = {:.3}. On the held-out part the floor is {:.3}: no model can close it, so the shrinks below are given of the raw gap and of its part above the floor.\n",
        d.gap.total, d.gap.noise_floor, d.gap.p_value, d.gap.holdout_noise_floor
    );
    let unit = if d.mode == "summary" {
        "distance of matched normals"
    } else {
        "scaled W1"
    };
    let _ = writeln!(
        s,
        "| observable | {unit} | KS | p (KS, permutation) | held-out floor |\n|---|---|---|---|---|"
    );
    for (k, g) in &d.gap.per_observable {
        let f = |x: Option<f64>| x.map_or("-".into(), |v| format!("{v:.3}"));
        let _ = writeln!(
            s,
            "| {k} | {:.3} | {} | {} | {:.3} |",
            g.gap,
            f(g.ks),
            f(g.p_value),
            g.holdout_floor
        );
    }
    s += "\n## Where it lies\n\n| observable | condition | gap | p | measured | simulated | shift (deciles 1, 5, 9: sim - meas [90 % CI]) |\n|---|---|---|---|---|---|---|\n";
    for w in d.where_.iter().take(16) {
        let f = |x: Option<f64>| x.map_or("-".into(), |v| format!("{v:.4}"));
        let shift = [0usize, 4, 8]
            .iter()
            .filter_map(|&k| w.shift.get(k))
            .map(|x| format!("{:.3} [{:.3}, {:.3}]", x.diff, x.lo, x.hi))
            .collect::<Vec<_>>()
            .join("; ");
        let _ = writeln!(
            s,
            "| {} | {} | {:.3} | {} | {} | {} | {} |",
            w.observable,
            w.condition,
            w.gap,
            f(w.p_value),
            f(w.measured),
            f(w.simulated),
            shift
        );
    }
    if let Some(c) = &d.calibration {
        s += &calibration_section(c, &d.mode);
    }
    s += "\n## Candidates (held-out shrink beyond the calibrated base, best first)\n\n| candidate | fitted strength or variant | gap before | gap after | shrink [90 % CI] | above the floor: before, after | shrink above the floor [90 % CI] |\n|---|---|---|---|---|---|---|\n";
    for c in d.candidates.iter().chain(&d.truth) {
        let _ = writeln!(
            s,
            "| {}{} | {} | {:.3} | {:.3} | {} [{}, {}] | {:.3}, {:.3} | {} [{}, {}] |",
            c.effect,
            if d.truth.as_ref() == Some(c) {
                " (the truth, not ranked)"
            } else {
                ""
            },
            strength_text(c),
            c.gap_before,
            c.gap_after,
            pct(c.shrink),
            pct(c.interval[0]),
            pct(c.interval[1]),
            c.excess_before,
            c.excess_after,
            pct(c.excess_shrink),
            pct(c.excess_interval[0]),
            pct(c.excess_interval[1])
        );
    }
    if let Some(best) = d.candidates.first() {
        let _ = writeln!(
            s,
            "\n### How far the best candidate shrinks the gap, per observable\n\n| observable | before | after | shrink [90 % CI] | held-out floor | shrink above the floor [90 % CI] |\n|---|---|---|---|---|---|"
        );
        for (k, [b, a]) in &best.per_observable {
            let fl = d
                .gap
                .per_observable
                .get(k)
                .map_or(f64::NAN, |g| g.holdout_floor);
            let (raw, above) = best.per_observable_shrink.get(k).map_or_else(
                || ("-".to_string(), "-".to_string()),
                |o| {
                    let ci =
                        |x: f64, i: [f64; 2]| format!("{} [{}, {}]", pct(x), pct(i[0]), pct(i[1]));
                    let above = match (o.excess_shrink, o.excess_interval) {
                        (Some(x), Some(i)) => ci(x, i),
                        _ => "- (at the floor)".into(),
                    };
                    (ci(o.shrink, o.interval), above)
                },
            );
            let _ = writeln!(s, "| {k} | {b:.3} | {a:.3} | {raw} | {fl:.3} | {above} |");
        }
    }
    if !d.pairs.is_empty() {
        s += "\n## Pairs of the top effects\n\n| effects | strengths | shrink [90 % CI] | above the floor | gain over the better single [90 % CI] |\n|---|---|---|---|---|\n";
        for p in &d.pairs {
            let _ = writeln!(
                s,
                "| {} + {} | {:.4}, {:.4} | {} [{}, {}] | {} | {} [{}, {}] |",
                p.effects[0],
                p.effects[1],
                p.strengths[0],
                p.strengths[1],
                pct(p.shrink),
                pct(p.interval[0]),
                pct(p.interval[1]),
                pct(p.excess_shrink),
                pct(p.gain),
                pct(p.gain_interval[0]),
                pct(p.gain_interval[1])
            );
        }
    }
    if !figures.is_empty() {
        s += "\n## Figures\n\n";
        s += "Black: measured; red: baseline; blue: baseline with the best candidate.\n\n";
        for f in figures.iter().filter(|f| f.ends_with(".svg")) {
            let _ = writeln!(s, "![{f}]({f})");
        }
    }
    s
}
