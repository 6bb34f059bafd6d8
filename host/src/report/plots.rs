//! SVG and PNG plots: cumulative distributions (Figure 5 style) and binned trends with their fits
//! (Figures 7 and 9). Text in PNGs is drawn with the DejaVu Sans font shipped in `host/assets/`.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use thiserror::Error;

use super::{Summary, Trend, cumulative};
use crate::collisions::CollisionTable;

static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

const SIZE: (u32, u32) = (800, 600);
const COLOURS: [RGBColor; 3] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
];

#[derive(Debug, Error)]
#[error("{path}: cannot draw plot: {message}")]
pub struct PlotError {
    pub path: String,
    pub message: String,
}

fn register_font() {
    REGISTER.call_once(|| {
        // The font is compiled in, so this cannot fail at run time unless the asset is replaced
        // by something that is not a font; text then falls back to nothing rather than panicking.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// A plot that can be drawn on any backend.
enum Plot<'a> {
    Cdf {
        title: &'a str,
        x_label: &'a str,
        series: Vec<(&'a str, Vec<(f64, f64)>)>,
    },
    Trend {
        title: &'a str,
        x_label: &'a str,
        trends: Vec<(&'a str, &'a Trend)>,
    },
}

fn range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo > hi {
        return None;
    }
    let pad = if hi > lo {
        (hi - lo) * 0.05
    } else {
        lo.abs().max(1.0) * 0.1
    };
    Some((lo - pad, hi + pad))
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

impl Plot<'_> {
    fn has_data(&self) -> bool {
        match self {
            Plot::Cdf { series, .. } => series.iter().any(|s| !s.1.is_empty()),
            Plot::Trend { trends, .. } => trends.iter().any(|t| !t.1.bins.is_empty()),
        }
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        match self {
            Plot::Cdf {
                title,
                x_label,
                series,
            } => {
                let (x0, x1) = range(series.iter().flat_map(|s| s.1.iter().map(|p| p.0)))
                    .unwrap_or((0.0, 1.0));
                let mut chart = ChartBuilder::on(root)
                    .caption(*title, ("sans-serif", 22))
                    .margin(15)
                    .x_label_area_size(45)
                    .y_label_area_size(60)
                    .build_cartesian_2d(x0..x1, 0.0..1.0)?;
                chart
                    .configure_mesh()
                    .x_desc(*x_label)
                    .y_desc("cumulative fraction Q")
                    .draw()?;
                for (i, (name, pts)) in series.iter().enumerate() {
                    let colour = COLOURS[i % COLOURS.len()];
                    // A step function: the fraction jumps at each sorted value.
                    let mut steps = Vec::with_capacity(pts.len() * 2);
                    let mut last = 0.0;
                    for &(x, q) in pts {
                        steps.push((x, last));
                        steps.push((x, q));
                        last = q;
                    }
                    chart
                        .draw_series(LineSeries::new(steps, colour.stroke_width(2)))?
                        .label(format!("{name} (n = {})", pts.len()))
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                        });
                }
                chart
                    .configure_series_labels()
                    .position(SeriesLabelPosition::LowerRight)
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .draw()?;
            }
            Plot::Trend {
                title,
                x_label,
                trends,
            } => {
                let bins = || trends.iter().flat_map(|t| t.1.bins.iter());
                let (x0, x1) = range(bins().flat_map(|b| [b.x_lo, b.x_hi])).unwrap_or((0.0, 1.0));
                let (y0, y1) = range(bins().flat_map(|b| [b.y_mean - b.y_sd, b.y_mean + b.y_sd]))
                    .unwrap_or((0.0, 1.0));
                let mut chart = ChartBuilder::on(root)
                    .caption(*title, ("sans-serif", 22))
                    .margin(15)
                    .x_label_area_size(45)
                    .y_label_area_size(60)
                    .build_cartesian_2d(x0..x1, y0..y1)?;
                chart
                    .configure_mesh()
                    .x_desc(*x_label)
                    .y_desc("COR (bin mean ± sd)")
                    .draw()?;
                for (i, (name, t)) in trends.iter().enumerate() {
                    let colour = COLOURS[i % COLOURS.len()];
                    chart.draw_series(t.bins.iter().map(|b| {
                        PathElement::new(
                            vec![(b.x_mean, b.y_mean - b.y_sd), (b.x_mean, b.y_mean + b.y_sd)],
                            colour.stroke_width(1),
                        )
                    }))?;
                    let label = match t.fit {
                        Some(f) => format!(
                            "{name}: k1 = {:.3e}, k2 = {:.3}, R² = {:.3}",
                            f.k1, f.k2, f.r2
                        ),
                        None => format!("{name}: no fit"),
                    };
                    chart
                        .draw_series(
                            t.bins
                                .iter()
                                .map(|b| Circle::new((b.x_mean, b.y_mean), 5, colour.filled())),
                        )?
                        .label(label)
                        .legend(move |(x, y)| Circle::new((x + 10, y), 5, colour.filled()));
                    if let Some(f) = t.fit {
                        chart.draw_series(LineSeries::new(
                            [x0, x1].map(|x| (x, f.k1 * x + f.k2)),
                            colour.stroke_width(2),
                        ))?;
                    }
                }
                chart
                    .configure_series_labels()
                    .position(SeriesLabelPosition::UpperRight)
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .draw()?;
            }
        }
        root.present()
    }

    /// Write `<stem>.svg` and `<stem>.png` into `dir`.
    fn save(&self, dir: &Path, stem: &str) -> Result<Vec<PathBuf>, PlotError> {
        let svg = dir.join(format!("{stem}.svg"));
        let png = dir.join(format!("{stem}.png"));
        let err = |p: &Path| {
            let path = p.display().to_string();
            move |e: String| PlotError { path, message: e }
        };
        {
            let root = SVGBackend::new(&svg, SIZE).into_drawing_area();
            self.draw(&root).map_err(|e| err(&svg)(e.to_string()))?;
        }
        {
            let root = BitMapBackend::new(&png, SIZE).into_drawing_area();
            self.draw(&root).map_err(|e| err(&png)(e.to_string()))?;
        }
        Ok(vec![svg, png])
    }
}

/// Draw every plot that has data into `dir` (SVG and PNG each); the files written.
///
/// - `cdf_cor`: e and en (Figure 5); `cdf_omega2` (Figure 6); `cdf_dtheta` (Figure 8);
/// - `trend_omega2`: en and e against omega2 (Figure 7); `trend_dtheta` (Figure 9).
pub fn write_plots(
    table: &CollisionTable,
    summary: &Summary,
    dir: &Path,
) -> Result<Vec<PathBuf>, PlotError> {
    register_font();
    let q = |name: &str| cumulative(table.qualified().filter_map(|r| r.get(name)));
    let trend = |name: &str| summary.trends.get(name);
    let mut plots = vec![
        (
            "cdf_cor",
            Plot::Cdf {
                title: "Coefficients of restitution",
                x_label: "e, en",
                series: vec![("e", q("e")), ("en", q("en"))],
            },
        ),
        (
            "cdf_omega2",
            Plot::Cdf {
                title: "Rotational speed after impact",
                x_label: "ω2 = ω/2π [1/s]",
                series: vec![("omega2", q("omega2"))],
            },
        ),
        (
            "cdf_dtheta",
            Plot::Cdf {
                title: "Change of angle",
                x_label: "Δθ = |θ2 - θ1| [deg]",
                series: vec![("dtheta", q("dtheta"))],
            },
        ),
    ];
    for (stem, title, x_label, en, e) in [
        (
            "trend_omega2",
            "COR against rotational speed after impact",
            "ω2 [1/s]",
            "en_vs_omega2",
            "e_vs_omega2",
        ),
        (
            "trend_dtheta",
            "COR against change of angle",
            "Δθ [deg]",
            "en_vs_dtheta",
            "e_vs_dtheta",
        ),
    ] {
        let trends: Vec<(&str, &Trend)> = [("en", trend(en)), ("e", trend(e))]
            .into_iter()
            .filter_map(|(n, t)| Some((n, t?)))
            .collect();
        plots.push((
            stem,
            Plot::Trend {
                title,
                x_label,
                trends,
            },
        ));
    }
    let mut written = Vec::new();
    for (stem, plot) in &plots {
        if plot.has_data() {
            written.extend(plot.save(dir, stem)?);
        }
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::super::tests::sample_table;
    use super::super::{Counts, TrendConfig, summarise};
    use super::*;

    #[test]
    fn plots_are_written_with_text_and_data() {
        let dir = std::env::var_os("REBOUND_KEEP_PLOTS").map_or_else(
            || std::env::temp_dir().join(format!("rebound-plots-{}", std::process::id())),
            std::path::PathBuf::from,
        );
        std::fs::create_dir_all(&dir).unwrap();
        let t = sample_table();
        let s = summarise(&t, Counts::default(), &TrendConfig::default());
        let files = write_plots(&t, &s, &dir).unwrap();
        assert_eq!(files.len(), 10, "{files:?}");
        let svg = std::fs::read_to_string(dir.join("trend_omega2.svg")).unwrap();
        assert!(
            svg.contains("k1 = ") && svg.contains("<circle"),
            "svg lacks fit label or points"
        );
        // The PNG decodes, is the right size and has dark (text, axes) and coloured pixels.
        let png = crate::image::read_png(&dir.join("cdf_cor.png"));
        // read_png refuses colour images, which a plot is: decode it directly instead.
        assert!(png.is_err());
        let file = std::fs::File::open(dir.join("cdf_cor.png")).unwrap();
        let mut reader = png::Decoder::new(std::io::BufReader::new(file))
            .read_info()
            .unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), SIZE);
        let px = buf.chunks_exact(3);
        let dark = px.clone().filter(|p| p.iter().all(|&c| c < 60)).count();
        let blue = px.filter(|p| p[2] > 150 && p[0] < 60).count();
        assert!(dark > 2000 && blue > 200, "dark {dark}, blue {blue}");
        if std::env::var_os("REBOUND_KEEP_PLOTS").is_none() {
            std::fs::remove_dir_all(&dir).ok();
        }
    }

    #[test]
    fn no_data_no_plots() {
        let dir = std::env::temp_dir().join(format!("rebound-noplots-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let t = CollisionTable::default();
        let s = summarise(&t, Counts::default(), &TrendConfig::default());
        assert!(write_plots(&t, &s, &dir).unwrap().is_empty());
        std::fs::remove_dir_all(&dir).ok();
    }
}
