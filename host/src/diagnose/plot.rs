//! Plots of a diagnosis as SVG and PNG: per observable the CDFs of the measured, the baseline and
//! the baseline-plus-best-effect impacts, and the shift function of the observable with the
//! largest gap. The look (colours, line styles, units, legend beside the plot, PNG resolution) is
//! the one of every figure (`report::style`); text is drawn in the font compiled into the tool.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::DiagnoseError;
use super::distance::Decile;
use super::measured::value;
use super::{Diagnosis, Samples};
use crate::collisions::CollisionRow;
use crate::report::FigureOptions;
use crate::report::stats::sorted_finite;
use crate::report::style::{self, Look, Mark};

type PlotResult = Result<(), Box<dyn std::error::Error>>;
/// A CDF to draw: legend text, points, look.
type Series = (String, Vec<(f64, f64)>, Look);

/// Figure size in layout pixels (100 dpi): plot, then the legend strip.
const SIZE: (u32, u32) = (860, 440);
const LEGEND_W: f64 = 230.0;

fn cdf(rows: &[CollisionRow], name: &str) -> Vec<(f64, f64)> {
    let v = sorted_finite(rows.iter().map(|r| value(r, name)));
    let n = v.len() as f64;
    v.iter()
        .enumerate()
        .map(|(i, x)| (*x, (i + 1) as f64 / n))
        .collect()
}

/// Draw `draw` into `path` (SVG, or PNG at `dpi`); the SVG's text when `path` is an SVG.
fn save(
    path: &Path,
    dpi: u32,
    draw: &dyn Fn(&DrawingArea<SVGBackend<'_>, Shift>, f64) -> PlotResult,
    draw_png: &dyn Fn(&DrawingArea<BitMapBackend<'_>, Shift>, f64) -> PlotResult,
) -> PlotResult {
    if path.extension().is_some_and(|e| e == "png") {
        let k = style::scale(dpi);
        let size = (
            style::px(f64::from(SIZE.0), k),
            style::px(f64::from(SIZE.1), k),
        );
        draw_png(&BitMapBackend::new(path, size).into_drawing_area(), k)
    } else {
        draw(&SVGBackend::new(path, SIZE).into_drawing_area(), 1.0)
    }
}

/// CDF plot of observable `name` into `path` (`.svg` or `.png`).
pub fn cdf_plot(
    path: &Path,
    name: &str,
    s: &Samples,
    measured_x50: Option<f64>,
    fig: &FigureOptions,
) -> PlotResult {
    let label = fig.label.as_deref();
    save(
        path,
        fig.dpi,
        &|root, k| cdf_on(root, name, s, measured_x50, label, k),
        &|root, k| cdf_on(root, name, s, measured_x50, label, k),
    )
}

fn cdf_on<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    name: &str,
    s: &Samples,
    measured_x50: Option<f64>,
    label: Option<&str>,
    k: f64,
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    crate::report::register_font();
    let obs = style::observable(name);
    let baseline = Look {
        dashed: true,
        ..obs
    };
    let best = Look {
        dashed: false,
        ..obs
    };
    let series: Vec<Series> = [
        (
            "measured".to_string(),
            cdf(&s.measured, name),
            style::MEASURED,
        ),
        (
            "baseline (simulated)".to_string(),
            cdf(&s.baseline, name),
            baseline,
        ),
        (
            format!("baseline + {}", s.best_label),
            cdf(&s.best, name),
            best,
        ),
    ]
    .into_iter()
    .filter(|x| !x.1.is_empty())
    .collect();
    let xs: Vec<f64> = series
        .iter()
        .flat_map(|s| s.1.iter().map(|p| p.0))
        .collect();
    let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !(lo.is_finite() && hi > lo) {
        return Ok(());
    }
    root.fill(&WHITE)?;
    let (plot, side) = style::titled_with_legend(
        root,
        &style::title(&format!("CDF of {name}"), label),
        19.0,
        8.0,
        LEGEND_W,
        k,
    )?;
    let mut chart = ChartBuilder::on(&plot)
        .margin(style::px(10.0, k))
        .x_label_area_size(style::px(44.0, k))
        .y_label_area_size(style::px(58.0, k))
        .build_cartesian_2d(lo..hi, 0.0..1.0)?;
    chart
        .configure_mesh()
        .x_desc(style::axis_label(name))
        .y_desc("cumulative fraction F (-)")
        .label_style(style::font(12.0, k))
        .axis_desc_style(style::font(14.0, k))
        .draw()?;
    let mut entries = Vec::new();
    for (text, pts, look) in series {
        entries.push((format!("{text}\n(n = {})", pts.len()), Mark::Line(look)));
        style::draw_line(&mut chart, pts, look, k)?;
    }
    if let Some(x) = measured_x50 {
        chart.draw_series(std::iter::once(Circle::new(
            (x, 0.5),
            style::px(5.0, k),
            BLACK.filled(),
        )))?;
        entries.push(("measured x50 (summary)".into(), Mark::Dot(BLACK)));
    }
    style::legend(&side, &entries, k)?;
    root.present()?;
    Ok(())
}

/// Shift function (simulated minus measured deciles with their 90 % bootstrap intervals).
pub fn shift_plot(path: &Path, name: &str, d: &[Decile], fig: &FigureOptions) -> PlotResult {
    let label = fig.label.as_deref();
    save(
        path,
        fig.dpi,
        &|root, k| shift_on(root, name, d, label, k),
        &|root, k| shift_on(root, name, d, label, k),
    )
}

/// The unit of an observable's axis label ("rev/s" of "... (rev/s)").
fn unit_of(name: &str) -> String {
    let l = style::axis_label(name);
    l.rfind('(')
        .map_or("-".into(), |i| l[i + 1..].trim_end_matches(')').to_string())
}

fn shift_on<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    name: &str,
    d: &[Decile],
    label: Option<&str>,
    k: f64,
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    if d.is_empty() {
        return Ok(());
    }
    crate::report::register_font();
    let colour = style::observable(name).colour;
    let lo = d.iter().map(|x| x.lo).fold(0.0f64, f64::min);
    let hi = d.iter().map(|x| x.hi).fold(0.0f64, f64::max);
    let pad = 0.1 * (hi - lo).max(1e-9);
    root.fill(&WHITE)?;
    let (plot, side) = style::titled_with_legend(
        root,
        &style::title(&format!("Shift function of {name}"), label),
        19.0,
        8.0,
        LEGEND_W,
        k,
    )?;
    let mut chart = ChartBuilder::on(&plot)
        .margin(style::px(10.0, k))
        .x_label_area_size(style::px(44.0, k))
        .y_label_area_size(style::px(66.0, k))
        .build_cartesian_2d(0.0..1.0, (lo - pad)..(hi + pad))?;
    chart
        .configure_mesh()
        .x_desc("quantile of the measured distribution (-)")
        .y_desc(format!("baseline - measured ({})", unit_of(name)))
        .label_style(style::font(12.0, k))
        .axis_desc_style(style::font(14.0, k))
        .draw()?;
    chart.draw_series(LineSeries::new(
        [(0.0, 0.0), (1.0, 0.0)],
        BLACK.mix(0.5).stroke_width(style::px(1.0, k)),
    ))?;
    chart.draw_series(d.iter().map(|x| {
        PathElement::new(
            vec![(x.q, x.lo), (x.q, x.hi)],
            colour.stroke_width(style::px(2.0, k)),
        )
    }))?;
    chart.draw_series(
        d.iter()
            .map(|x| Circle::new((x.q, x.diff), style::px(4.0, k), colour.filled())),
    )?;
    style::legend(
        &side,
        &[
            ("decile difference".into(), Mark::Dot(colour)),
            ("90 % bootstrap interval".into(), Mark::Bar(colour)),
        ],
        k,
    )?;
    root.present()?;
    Ok(())
}

/// All plots of a diagnosis into `dir` (SVG and PNG); returns the file names written.
pub fn plots(
    dir: &Path,
    d: &Diagnosis,
    s: &Samples,
    summary_x50: &[(String, f64)],
    fig: &FigureOptions,
) -> Result<Vec<String>, DiagnoseError> {
    let mut names = Vec::new();
    for ext in ["svg", "png"] {
        for o in &d.observables {
            let f = format!("cdf_{o}.{ext}");
            let x50 = summary_x50.iter().find(|x| &x.0 == o).map(|x| x.1);
            cdf_plot(&dir.join(&f), o, s, x50, fig).map_err(|e| DiagnoseError::Plot {
                file: f.clone(),
                message: e.to_string(),
            })?;
            names.push(f);
        }
        if let Some(w) = d.where_.iter().find(|w| !w.shift.is_empty()) {
            let f = format!("shift_{}.{ext}", w.observable);
            shift_plot(&dir.join(&f), &w.observable, &w.shift, fig).map_err(|e| {
                DiagnoseError::Plot {
                    file: f.clone(),
                    message: e.to_string(),
                }
            })?;
            names.push(f);
        }
    }
    Ok(names)
}
