//! Plots of a closed-loop run: setpoint, particles in view (and the controller's target), qualified
//! impacts per second and ambiguity over time, as SVG and PNG (text in the shipped font).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::sim::Sample;

#[derive(Debug, thiserror::Error)]
#[error("{path}: cannot draw plot: {message}")]
pub struct PlotError {
    pub path: String,
    pub message: String,
}

type Series<'a> = (&'a str, RGBColor, Box<dyn Fn(&Sample) -> f64 + 'a>);

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    samples: &[Sample],
    y_label: &str,
    series: &[Series<'_>],
    fixed: &[(&str, f64)],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let t1 = samples.last().map_or(1.0, |s| s.t_s).max(1e-3);
    let mut hi = fixed.iter().map(|f| f.1).fold(0.0f64, f64::max);
    let mut lo = f64::INFINITY;
    for (_, _, f) in series {
        for s in samples {
            let v = f(s);
            if v.is_finite() {
                hi = hi.max(v);
                lo = lo.min(v);
            }
        }
    }
    let lo = if lo.is_finite() && lo > 0.5 * hi {
        lo * 0.95
    } else {
        0.0
    };
    let hi = if hi > lo { hi * 1.05 } else { lo + 1.0 };
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .x_label_area_size(32)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..t1, lo..hi)?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc(y_label)
        .draw()?;
    for (name, colour, f) in series {
        let c = *colour;
        chart
            .draw_series(LineSeries::new(samples.iter().map(|s| (s.t_s, f(s))), c))?
            .label(*name)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 16, y)], c));
    }
    for (name, v) in fixed {
        chart
            .draw_series(LineSeries::new([(0.0, *v), (t1, *v)], BLACK.mix(0.5)))?
            .label(*name)
            .legend(|(x, y)| PathElement::new([(x, y), (x + 16, y)], BLACK.mix(0.5)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    ctrl: &[Sample],
    best: Option<(f64, f64)>,
    ceiling: f64,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let areas = root.split_evenly((4, 1));
    let blue = RGBColor(31, 119, 180);
    let red = RGBColor(214, 39, 40);
    if let [a, b, c, d] = areas.as_slice() {
        panel(
            a,
            ctrl,
            "setpoint (Hz)",
            &[("controller", blue, Box::new(|s| s.setpoint_hz))],
            &best.map(|b| [("best fixed", b.0)]).unwrap_or_default()[..],
        )?;
        panel(
            b,
            ctrl,
            "in view",
            &[
                ("particles in view (10 ms)", blue, Box::new(|s| s.in_view)),
                ("target", red, Box::new(|s| s.target_in_view)),
            ],
            &[],
        )?;
        let qf = |s: &Sample| s.qualified_per_s;
        panel(
            c,
            ctrl,
            "qualified / s (1 s)",
            &[("controller", blue, Box::new(qf))],
            &best
                .map(|b| [("best fixed (run mean)", b.1)])
                .unwrap_or_default()[..],
        )?;
        panel(
            d,
            ctrl,
            "ambiguity / track (1 s)",
            &[("controller", blue, Box::new(|s| s.ambiguity))],
            &[("ceiling", ceiling)],
        )?;
    }
    root.present()
}

/// Writes `NAME.svg` and `NAME.png` into `dir`; `best` = (frequency, qualified/s) of the best
/// fixed frequency, drawn as reference lines.
pub fn write(
    dir: &Path,
    name: &str,
    ctrl: &[Sample],
    best: Option<(f64, f64)>,
    ceiling: f64,
) -> Result<(), PlotError> {
    crate::report::register_font();
    let err = |p: &Path, e: String| PlotError {
        path: p.display().to_string(),
        message: e,
    };
    let size = (1000, 1200);
    let svg = dir.join(format!("{name}.svg"));
    draw(
        SVGBackend::new(&svg, size).into_drawing_area(),
        ctrl,
        best,
        ceiling,
    )
    .map_err(|e| err(&svg, e.to_string()))?;
    let png = dir.join(format!("{name}.png"));
    draw(
        BitMapBackend::new(&png, size).into_drawing_area(),
        ctrl,
        best,
        ceiling,
    )
    .map_err(|e| err(&png, e.to_string()))?;
    Ok(())
}
