//! Plots of a diagnosis as SVG: per observable the CDFs of the measured, the baseline and the
//! baseline-plus-best-effect impacts, and the shift function of the observable with the largest
//! gap, as SVG and PNG. Text needs a font for its layout: DejaVu Sans from host/assets (or the
//! system's copy) is registered once; without one the plots are drawn without text.

use std::path::Path;

use plotters::prelude::*;

use super::DiagnoseError;
use super::distance::Decile;
use super::measured::value;
use super::{Diagnosis, Samples};
use crate::collisions::CollisionRow;
use crate::report::stats::sorted_finite;

type PlotResult = Result<(), Box<dyn std::error::Error>>;
type Series<'a> = (&'a str, Vec<(f64, f64)>, RGBColor);

/// Register DejaVu Sans as "sans-serif" once; false when no font file is found.
pub fn font_available() -> bool {
    static FONT: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *FONT.get_or_init(|| {
        let candidates = [
            concat!(env!("CARGO_MANIFEST_DIR"), "/assets/DejaVuSans.ttf"),
            "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
        ];
        candidates.iter().any(|p| match std::fs::read(p) {
            Ok(bytes) => {
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok()
            }
            Err(_) => false,
        })
    })
}

fn cdf(rows: &[CollisionRow], name: &str) -> Vec<(f64, f64)> {
    let v = sorted_finite(rows.iter().map(|r| value(r, name)));
    let n = v.len() as f64;
    v.iter()
        .enumerate()
        .map(|(i, x)| (*x, (i + 1) as f64 / n))
        .collect()
}

/// CDF plot of observable `name` into `path`.
pub fn cdf_plot(path: &Path, name: &str, s: &Samples, measured_x50: Option<f64>) -> PlotResult {
    if path.extension().is_some_and(|e| e == "png") {
        cdf_on(
            BitMapBackend::new(path, (640, 420)).into_drawing_area(),
            name,
            s,
            measured_x50,
        )
    } else {
        cdf_on(
            SVGBackend::new(path, (640, 420)).into_drawing_area(),
            name,
            s,
            measured_x50,
        )
    }
}

fn cdf_on<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    name: &str,
    s: &Samples,
    measured_x50: Option<f64>,
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    let text = font_available();
    let series: Vec<Series<'_>> = [
        ("measured", cdf(&s.measured, name), BLACK),
        ("baseline", cdf(&s.baseline, name), RGBColor(200, 60, 40)),
        (
            s.best_label.as_str(),
            cdf(&s.best, name),
            RGBColor(40, 90, 200),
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
    let mut builder = ChartBuilder::on(&root);
    builder.margin(10);
    if text {
        builder
            .caption(format!("CDF of {name}"), ("sans-serif", 20))
            .x_label_area_size(35)
            .y_label_area_size(45);
    }
    let mut chart = builder.build_cartesian_2d(lo..hi, 0.0..1.0)?;
    if text {
        chart.configure_mesh().x_desc(name).y_desc("F").draw()?;
    } else {
        chart.configure_mesh().x_labels(0).y_labels(0).draw()?;
    }
    for (label, pts, color) in series {
        chart
            .draw_series(LineSeries::new(pts, color.stroke_width(2)))?
            .label(label.to_string())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    if let Some(x) = measured_x50 {
        chart
            .draw_series(std::iter::once(Circle::new((x, 0.5), 5, BLACK.filled())))?
            .label("measured x50")
            .legend(|(x, y)| Circle::new((x + 10, y), 4, BLACK.filled()));
    }
    if text {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
    }
    root.present()?;
    Ok(())
}

/// Shift function (simulated minus measured deciles with intervals) into `path`.
pub fn shift_plot(path: &Path, name: &str, d: &[Decile]) -> PlotResult {
    if path.extension().is_some_and(|e| e == "png") {
        shift_on(
            BitMapBackend::new(path, (640, 420)).into_drawing_area(),
            name,
            d,
        )
    } else {
        shift_on(
            SVGBackend::new(path, (640, 420)).into_drawing_area(),
            name,
            d,
        )
    }
}

fn shift_on<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    name: &str,
    d: &[Decile],
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    if d.is_empty() {
        return Ok(());
    }
    let text = font_available();
    let lo = d.iter().map(|x| x.lo).fold(0.0f64, f64::min);
    let hi = d.iter().map(|x| x.hi).fold(0.0f64, f64::max);
    let pad = 0.1 * (hi - lo).max(1e-9);
    root.fill(&WHITE)?;
    let mut builder = ChartBuilder::on(&root);
    builder.margin(10);
    if text {
        builder
            .caption(
                format!("shift function of {name} (baseline - measured)"),
                ("sans-serif", 18),
            )
            .x_label_area_size(35)
            .y_label_area_size(55);
    }
    let mut chart = builder.build_cartesian_2d(0.0..1.0, (lo - pad)..(hi + pad))?;
    if text {
        chart
            .configure_mesh()
            .x_desc("decile")
            .y_desc("difference")
            .draw()?;
    } else {
        chart.configure_mesh().x_labels(0).y_labels(0).draw()?;
    }
    chart.draw_series(LineSeries::new([(0.0, 0.0), (1.0, 0.0)], BLACK.mix(0.5)))?;
    chart.draw_series(d.iter().map(|x| {
        PathElement::new(
            vec![(x.q, x.lo), (x.q, x.hi)],
            RGBColor(200, 60, 40).stroke_width(2),
        )
    }))?;
    chart.draw_series(
        d.iter()
            .map(|x| Circle::new((x.q, x.diff), 4, RGBColor(200, 60, 40).filled())),
    )?;
    root.present()?;
    Ok(())
}

/// All plots of a diagnosis into `dir`; returns the file names written.
pub fn plots(
    dir: &Path,
    d: &Diagnosis,
    s: &Samples,
    summary_x50: &[(String, f64)],
) -> Result<Vec<String>, DiagnoseError> {
    let mut names = Vec::new();
    let exts: &[&str] = if font_available() {
        &["svg", "png"]
    } else {
        &["svg"]
    };
    for ext in exts {
        for o in &d.observables {
            let f = format!("cdf_{o}.{ext}");
            let x50 = summary_x50.iter().find(|x| &x.0 == o).map(|x| x.1);
            cdf_plot(&dir.join(&f), o, s, x50).map_err(|e| DiagnoseError::Plot {
                file: f.clone(),
                message: e.to_string(),
            })?;
            names.push(f);
        }
        if let Some(w) = d.where_.iter().find(|w| !w.shift.is_empty()) {
            let f = format!("shift_{}.{ext}", w.observable);
            shift_plot(&dir.join(&f), &w.observable, &w.shift).map_err(|e| {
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
