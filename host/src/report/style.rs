//! One look for every figure the tools draw: each observable's colour and line style, the axis
//! labels with their units, the PNG resolution, and a legend beside the plot (never on the data).
//!
//! Figures are laid out at 100 dpi (the SVG's user units); a PNG at `dpi` is the same layout scaled
//! by dpi/100, text and lines included, so a 200-dpi PNG is the SVG drawn twice as fine.

use plotters::coord::Shift;
use plotters::prelude::*;

/// PNG resolution when `--dpi` is not given.
pub const DEFAULT_DPI: u32 = 200;
/// Lowest and highest `--dpi` (below 50 text is unreadable; above 600 a figure is tens of MB).
pub const DPI_RANGE: (u32, u32) = (50, 600);
/// Trends are fitted from this many bins or more; fewer are drawn as points only.
pub const MIN_FIT_BINS: usize = 3;

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Look {
    pub colour: RGBColor,
    pub dashed: bool,
}

/// The colour and line of an observable, the same in every figure (CDFs, trends, diagnosis).
pub fn observable(name: &str) -> Look {
    let (colour, dashed) = match name {
        "e" => (RGBColor(31, 119, 180), false),
        "en" => (RGBColor(214, 39, 40), true),
        "et" => (RGBColor(255, 127, 14), true),
        "omega2" | "omega1" => (RGBColor(44, 160, 44), false),
        "dtheta" => (RGBColor(148, 103, 189), false),
        "theta1" | "theta2" => (RGBColor(140, 86, 75), false),
        _ => (RGBColor(90, 90, 90), false),
    };
    Look { colour, dashed }
}

/// The measurement in a comparison (diagnosis): black, solid.
pub const MEASURED: Look = Look {
    colour: RGBColor(0, 0, 0),
    dashed: false,
};

/// A neutral reference line (a fixed setpoint, a ceiling).
pub const REFERENCE: Look = Look {
    colour: RGBColor(120, 120, 120),
    dashed: true,
};

/// The axis label of an observable, with its unit.
pub fn axis_label(name: &str) -> String {
    match name {
        "e" => "e = |v2|/|v1| (-)".into(),
        "en" => "en = v2n/v1n (-)".into(),
        "et" => "et = |v2t|/|v1t| (-)".into(),
        "omega2" => "ω2 = ω/2π after impact (rev/s)".into(),
        "omega1" => "ω1 = ω/2π before impact (rev/s)".into(),
        "dtheta" => "Δθ = |θ2 - θ1| (deg)".into(),
        "theta1" => "θ1, impact angle (deg)".into(),
        "theta2" => "θ2, rebound angle (deg)".into(),
        "v1" | "v1n" | "v1t" | "v2" | "v2n" | "v2t" => format!("{name} (m/s)"),
        "aspect" => "aspect ratio (-)".into(),
        other => other.into(),
    }
}

/// The figure scale of a PNG at `dpi` (1 for the SVG).
pub fn scale(dpi: u32) -> f64 {
    f64::from(dpi) / 100.0
}

/// `v` layout pixels at scale `k`.
pub fn px(v: f64, k: f64) -> u32 {
    (v * k).round().max(1.0) as u32
}

/// A font of `size` layout pixels at scale `k`.
pub fn font(size: f64, k: f64) -> (&'static str, f64) {
    ("sans-serif", size * k)
}

/// The title of a figure: `what`, and the run's label when there is one.
pub fn title(what: &str, label: Option<&str>) -> String {
    match label.filter(|l| !l.is_empty()) {
        Some(l) => format!("{what} ({l})"),
        None => what.to_string(),
    }
}

/// What a legend entry shows beside its text.
#[derive(Clone, Copy, Debug)]
pub enum Mark {
    Line(Look),
    Dot(RGBColor),
    /// A vertical bar (an interval).
    Bar(RGBColor),
}

/// A plot area and the legend strip beside it.
pub type PlotAndLegend<DB> = (DrawingArea<DB, Shift>, DrawingArea<DB, Shift>);

/// `area` under `title` (font `size`, `top` px of margin above it), split into the plot and a
/// `legend_w` px strip on its right for [`legend`]: legends sit beside the data, never on it.
pub fn titled_with_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    size: f64,
    top: f64,
    legend_w: f64,
    k: f64,
) -> Result<PlotAndLegend<DB>, DrawingAreaErrorKind<DB::ErrorType>> {
    let area = area
        .margin((top * k) as i32, 0, 0, 0)
        .titled(title, font(size, k))?;
    let (w, _) = area.dim_in_pixel();
    Ok(area.split_horizontally(w.saturating_sub(px(legend_w, k))))
}

/// Draw `entries` as a legend in `area` (a strip beside the plot), top to bottom.
pub fn legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(String, Mark)],
    k: f64,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let row = 22.0 * k;
    let x0 = (6.0 * k) as i32;
    let len = (26.0 * k) as i32;
    let style = TextStyle::from(font(13.0, k)).color(&BLACK);
    let top = (40.0 * k) as i32;
    let line_h = 16.0 * k;
    let mut y = top;
    for (text, mark) in entries {
        match *mark {
            Mark::Line(l) => {
                let w = px(2.0, k);
                if l.dashed {
                    let seg = len / 4;
                    for s in [0, 2] {
                        area.draw(&PathElement::new(
                            [(x0 + s * seg, y), (x0 + (s + 1) * seg + seg / 2, y)],
                            l.colour.stroke_width(w),
                        ))?;
                    }
                } else {
                    area.draw(&PathElement::new(
                        [(x0, y), (x0 + len, y)],
                        l.colour.stroke_width(w),
                    ))?;
                }
            }
            Mark::Dot(c) => {
                area.draw(&Circle::new((x0 + len / 2, y), px(4.0, k), c.filled()))?;
            }
            Mark::Bar(c) => {
                let h = (7.0 * k) as i32;
                area.draw(&PathElement::new(
                    [(x0 + len / 2, y - h), (x0 + len / 2, y + h)],
                    c.stroke_width(px(2.0, k)),
                ))?;
            }
        }
        // An entry may have several lines (`\n`); the mark sits beside the first.
        let mut lines = 0;
        for (j, part) in text.split('\n').enumerate() {
            area.draw(&Text::new(
                part.to_string(),
                (
                    x0 + len + (8.0 * k) as i32,
                    y - (7.0 * k) as i32 + (j as f64 * line_h) as i32,
                ),
                style.clone(),
            ))?;
            lines = j;
        }
        y += (row + lines as f64 * line_h) as i32;
    }
    Ok(())
}

/// Points of a line series; dashed ones as separate dash segments (plotters' dashed series
/// does not follow a curve's corners, a step CDF has many).
pub fn draw_line<DB: DrawingBackend, X, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
    points: Vec<(f64, f64)>,
    look: Look,
    k: f64,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
{
    let style = look.colour.stroke_width(px(2.0, k));
    if !look.dashed {
        chart.draw_series(LineSeries::new(points, style))?;
        return Ok(());
    }
    // Dashes in pixel space: walk the polyline in backend coordinates.
    let pix: Vec<(i32, i32)> = points.iter().map(|p| chart.backend_coord(p)).collect();
    let (on, off) = (8.0 * k, 5.0 * k);
    let mut segs: Vec<Vec<(i32, i32)>> = Vec::new();
    let mut cur: Vec<(i32, i32)> = Vec::new();
    let mut phase = 0.0f64;
    for w in pix.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (dx, dy) = (f64::from(b.0 - a.0), f64::from(b.1 - a.1));
        let len = dx.hypot(dy);
        let mut t = 0.0;
        while t < len {
            let drawing = phase < on;
            let left = if drawing {
                on - phase
            } else {
                on + off - phase
            };
            let step = left.min(len - t);
            let p = |s: f64| {
                (
                    a.0 + (dx * s / len.max(1e-9)).round() as i32,
                    a.1 + (dy * s / len.max(1e-9)).round() as i32,
                )
            };
            if drawing {
                if cur.is_empty() {
                    cur.push(p(t));
                }
                cur.push(p(t + step));
            } else if !cur.is_empty() {
                segs.push(std::mem::take(&mut cur));
            }
            t += step;
            phase = (phase + step) % (on + off);
        }
    }
    if !cur.is_empty() {
        segs.push(cur);
    }
    let area = chart.plotting_area().strip_coord_spec();
    let offset = chart.plotting_area().get_base_pixel();
    for s in segs {
        let s: Vec<(i32, i32)> = s.iter().map(|p| (p.0 - offset.0, p.1 - offset.1)).collect();
        area.draw(&PathElement::new(s, style))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_observable_has_its_own_look_and_a_unit() {
        let names = ["e", "en", "omega2", "dtheta"];
        for (i, a) in names.iter().enumerate() {
            for b in &names[i + 1..] {
                assert_ne!(observable(a), observable(b), "{a} {b}");
            }
            assert!(axis_label(a).contains('('), "{a}: {}", axis_label(a));
        }
        assert_eq!(title("CDF of e", Some("sim_ms")), "CDF of e (sim_ms)");
        assert_eq!(title("CDF of e", None), "CDF of e");
        assert_eq!(px(2.0, 2.0), 4);
    }
}
