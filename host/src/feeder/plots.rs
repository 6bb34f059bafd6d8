//! Plots of a closed-loop run: setpoint, particles in view (and the controller's target), qualified
//! impacts per second and ambiguity over time, as SVG and PNG (text in the shipped font).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::sim::Sample;
use crate::report::FigureOptions;
use crate::report::style::{self, Look, Mark};

#[derive(Debug, thiserror::Error)]
#[error("{path}: cannot draw plot: {message}")]
pub struct PlotError {
    pub path: String,
    pub message: String,
}

type Series<'a> = (&'a str, Look, Box<dyn Fn(&Sample) -> f64 + 'a>);

/// Figure size in layout pixels (100 dpi): four panels, each with its legend beside it.
const SIZE: (u32, u32) = (1000, 1240);
const LEGEND_W: f64 = 230.0;

/// The controller's own series: blue, solid; what it aims at: red, dashed (as e and en elsewhere,
/// one look per quantity in every panel).
const CONTROLLER: Look = Look {
    colour: RGBColor(31, 119, 180),
    dashed: false,
};
const TARGET: Look = Look {
    colour: RGBColor(214, 39, 40),
    dashed: true,
};

#[allow(clippy::too_many_arguments)]
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    samples: &[Sample],
    title: &str,
    y_label: &str,
    series: &[Series<'_>],
    fixed: &[(&str, f64)],
    k: f64,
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
    let (plot, side) = style::titled_with_legend(area, title, 16.0, 6.0, LEGEND_W, k)?;
    let mut chart = ChartBuilder::on(&plot)
        .margin(style::px(8.0, k))
        .x_label_area_size(style::px(36.0, k))
        .y_label_area_size(style::px(60.0, k))
        .build_cartesian_2d(0.0..t1, lo..hi)?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc(y_label)
        .label_style(style::font(12.0, k))
        .axis_desc_style(style::font(13.0, k))
        .draw()?;
    let mut entries = Vec::new();
    for (name, look, f) in series {
        style::draw_line(
            &mut chart,
            samples.iter().map(|s| (s.t_s, f(s))).collect(),
            *look,
            k,
        )?;
        entries.push((name.to_string(), Mark::Line(*look)));
    }
    for (name, v) in fixed {
        style::draw_line(&mut chart, vec![(0.0, *v), (t1, *v)], style::REFERENCE, k)?;
        entries.push((name.to_string(), Mark::Line(style::REFERENCE)));
    }
    style::legend(&side, &entries, k)
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    ctrl: &[Sample],
    best: Option<(f64, f64)>,
    ceiling: f64,
    title: &str,
    k: f64,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let root = root
        .margin((8.0 * k) as i32, 0, 0, 0)
        .titled(title, style::font(20.0, k))?;
    let areas = root.split_evenly((4, 1));
    if let [a, b, c, d] = areas.as_slice() {
        panel(
            a,
            ctrl,
            "Feeder setpoint",
            "setpoint (Hz)",
            &[("controller", CONTROLLER, Box::new(|s| s.setpoint_hz))],
            &best
                .map(|b| [("best fixed frequency", b.0)])
                .unwrap_or_default()[..],
            k,
        )?;
        panel(
            b,
            ctrl,
            "Particles in view (10 ms mean)",
            "particles in view (-)",
            &[
                ("in view", CONTROLLER, Box::new(|s| s.in_view)),
                (
                    "controller's target",
                    TARGET,
                    Box::new(|s| s.target_in_view),
                ),
            ],
            &[],
            k,
        )?;
        let qf = |s: &Sample| s.qualified_per_s;
        panel(
            c,
            ctrl,
            "Qualified impacts (1 s mean)",
            "qualified impacts (1/s)",
            &[("controller", CONTROLLER, Box::new(qf))],
            &best
                .map(|b| [("best fixed (run mean)", b.1)])
                .unwrap_or_default()[..],
            k,
        )?;
        panel(
            d,
            ctrl,
            "Ambiguous matches per track (1 s mean)",
            "ambiguity (per track, -)",
            &[("controller", CONTROLLER, Box::new(|s| s.ambiguity))],
            &[("ceiling", ceiling)],
            k,
        )?;
    }
    root.present()
}

/// Writes `NAME.svg` and `NAME.png` (at `fig.dpi`) into `dir`; `best` = (frequency,
/// qualified/s) of the best fixed frequency, drawn as reference lines; `what` names the run in
/// the title (with `fig.label`).
pub fn write(
    dir: &Path,
    name: &str,
    what: &str,
    ctrl: &[Sample],
    best: Option<(f64, f64)>,
    ceiling: f64,
    fig: &FigureOptions,
) -> Result<(), PlotError> {
    crate::report::register_font();
    let err = |p: &Path, e: String| PlotError {
        path: p.display().to_string(),
        message: e,
    };
    let title = style::title(&format!("Closed-loop feeder: {what}"), fig.label.as_deref());
    let svg = dir.join(format!("{name}.svg"));
    draw(
        SVGBackend::new(&svg, SIZE).into_drawing_area(),
        ctrl,
        best,
        ceiling,
        &title,
        1.0,
    )
    .map_err(|e| err(&svg, e.to_string()))?;
    let png = dir.join(format!("{name}.png"));
    let k = style::scale(fig.dpi);
    let size = (
        style::px(f64::from(SIZE.0), k),
        style::px(f64::from(SIZE.1), k),
    );
    draw(
        BitMapBackend::new(&png, size).into_drawing_area(),
        ctrl,
        best,
        ceiling,
        &title,
        k,
    )
    .map_err(|e| err(&png, e.to_string()))?;
    Ok(())
}
