//! SVG and PNG plots: cumulative distributions (Figure 5 style) and binned trends with their fits
//! (Figures 7 and 9). Text in PNGs is drawn with the DejaVu Sans font shipped in `host/assets/`.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use thiserror::Error;

use super::style::{self, Mark};
use super::{Summary, Trend, cumulative};
use crate::collisions::CollisionTable;

static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// Figure size in layout pixels (100 dpi): the plot, then the legend strip beside it.
const SIZE: (u32, u32) = (900, 560);
const LEGEND_W: f64 = 270.0;

#[derive(Debug, Error)]
#[error("{path}: cannot draw plot: {message}")]
pub struct PlotError {
    pub path: String,
    pub message: String,
}

/// How figures are written: PNG resolution and the run's label (in every title).
#[derive(Clone, Debug, PartialEq)]
pub struct FigureOptions {
    pub dpi: u32,
    pub label: Option<String>,
}

impl Default for FigureOptions {
    fn default() -> Self {
        Self {
            dpi: style::DEFAULT_DPI,
            label: None,
        }
    }
}

/// What [`write_plots`] drew: the files, each figure's SVG text (for report.html), and why each
/// figure that was not drawn could not be.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Drawn {
    pub files: Vec<PathBuf>,
    pub svgs: Vec<(String, String)>,
    pub not_drawn: Vec<String>,
}

/// Registers the shipped font for PNG text (idempotent; also used by the feeder plots).
pub fn register_font() {
    REGISTER.call_once(|| {
        // The font is compiled in, so this cannot fail at run time unless the asset is replaced
        // by something that is not a font; text then falls back to nothing rather than panicking.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// A plot that can be drawn on any backend.
enum Plot {
    Cdf {
        title: String,
        x_label: String,
        series: Vec<(&'static str, Vec<(f64, f64)>)>,
    },
    Trend {
        title: String,
        x_label: String,
        trends: Vec<(&'static str, Trend)>,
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

/// The legend text of a trend: its fit, or why it has none.
pub fn trend_label(name: &str, t: &Trend) -> String {
    match t.fit {
        Some(f) if t.bins.len() >= style::MIN_FIT_BINS => format!(
            "{name}: fit y = k1 x + k2\nk1 = {:.3e}, k2 = {:.3}\nR² = {:.3} ({} bins)",
            f.k1,
            f.k2,
            f.r2,
            t.bins.len()
        ),
        _ => format!(
            "{name}: bin means; {} bin(s), too\nfew for a fit (needs {}): no line",
            t.bins.len(),
            style::MIN_FIT_BINS
        ),
    }
}

impl Plot {
    /// Why this plot has nothing to draw (`None` when it has data).
    fn why_empty(&self) -> Option<String> {
        match self {
            Plot::Cdf { series, .. } if series.iter().all(|s| s.1.is_empty()) => Some(format!(
                "no qualified impact with a finite {}",
                series.iter().map(|s| s.0).collect::<Vec<_>>().join(" or ")
            )),
            Plot::Trend { trends, .. } if trends.iter().all(|t| t.1.bins.is_empty()) => {
                Some("no trend bin holds enough qualified impacts (--min-bin-count)".to_string())
            }
            _ => None,
        }
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, k: f64) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        let title = match self {
            Plot::Cdf { title, .. } | Plot::Trend { title, .. } => title,
        };
        let (plot, side) = style::titled_with_legend(root, title, 20.0, 8.0, LEGEND_W, k)?;
        let mut entries: Vec<(String, Mark)> = Vec::new();
        match self {
            Plot::Cdf {
                x_label, series, ..
            } => {
                let (x0, x1) = range(series.iter().flat_map(|s| s.1.iter().map(|p| p.0)))
                    .unwrap_or((0.0, 1.0));
                let mut chart = ChartBuilder::on(&plot)
                    .margin(style::px(12.0, k))
                    .x_label_area_size(style::px(48.0, k))
                    .y_label_area_size(style::px(62.0, k))
                    .build_cartesian_2d(x0..x1, 0.0..1.0)?;
                chart
                    .configure_mesh()
                    .x_desc(x_label.as_str())
                    .y_desc("cumulative fraction Q (-)")
                    .label_style(style::font(13.0, k))
                    .axis_desc_style(style::font(15.0, k))
                    .draw()?;
                for (name, pts) in series {
                    let look = style::observable(name);
                    // A step function: the fraction jumps at each sorted value.
                    let mut steps = Vec::with_capacity(pts.len() * 2);
                    let mut last = 0.0;
                    for &(x, q) in pts {
                        steps.push((x, last));
                        steps.push((x, q));
                        last = q;
                    }
                    style::draw_line(&mut chart, steps, look, k)?;
                    entries.push((format!("{name} (n = {})", pts.len()), Mark::Line(look)));
                }
            }
            Plot::Trend {
                x_label, trends, ..
            } => {
                let bins = || trends.iter().flat_map(|t| t.1.bins.iter());
                let (x0, x1) = range(bins().flat_map(|b| [b.x_lo, b.x_hi])).unwrap_or((0.0, 1.0));
                let (y0, y1) = range(bins().flat_map(|b| [b.y_mean - b.y_sd, b.y_mean + b.y_sd]))
                    .unwrap_or((0.0, 1.0));
                let mut chart = ChartBuilder::on(&plot)
                    .margin(style::px(12.0, k))
                    .x_label_area_size(style::px(48.0, k))
                    .y_label_area_size(style::px(62.0, k))
                    .build_cartesian_2d(x0..x1, y0..y1)?;
                chart
                    .configure_mesh()
                    .x_desc(x_label.as_str())
                    .y_desc("COR, bin mean ± 1 sd (-)")
                    .label_style(style::font(13.0, k))
                    .axis_desc_style(style::font(15.0, k))
                    .draw()?;
                for (name, t) in trends {
                    let look = style::observable(name);
                    let c = look.colour;
                    chart.draw_series(t.bins.iter().map(|b| {
                        PathElement::new(
                            vec![(b.x_mean, b.y_mean - b.y_sd), (b.x_mean, b.y_mean + b.y_sd)],
                            c.stroke_width(style::px(1.0, k)),
                        )
                    }))?;
                    chart.draw_series(t.bins.iter().map(|b| {
                        Circle::new((b.x_mean, b.y_mean), style::px(5.0, k), c.filled())
                    }))?;
                    match t.fit {
                        Some(f) if t.bins.len() >= style::MIN_FIT_BINS => {
                            entries.push((format!("{name}: bin means"), Mark::Dot(c)));
                            style::draw_line(
                                &mut chart,
                                vec![(x0, f.k1 * x0 + f.k2), (x1, f.k1 * x1 + f.k2)],
                                look,
                                k,
                            )?;
                            entries.push((trend_label(name, t), Mark::Line(look)));
                        }
                        _ => entries.push((trend_label(name, t), Mark::Dot(c))),
                    }
                }
                entries.push(("bars: ± 1 sd of the bin".into(), Mark::Bar(BLACK)));
            }
        }
        style::legend(&side, &entries, k)?;
        root.present()
    }

    fn svg(&self) -> Result<String, String> {
        let mut text = String::new();
        {
            let root = SVGBackend::with_string(&mut text, SIZE).into_drawing_area();
            self.draw(&root, 1.0).map_err(|e| e.to_string())?;
        }
        Ok(text)
    }

    /// Write `<stem>.svg` and `<stem>.png` into `dir`; the SVG's text.
    fn save(
        &self,
        dir: &Path,
        stem: &str,
        dpi: u32,
        files: &mut Vec<PathBuf>,
    ) -> Result<String, PlotError> {
        let svg = dir.join(format!("{stem}.svg"));
        let png = dir.join(format!("{stem}.png"));
        let err = |p: &Path| {
            let path = p.display().to_string();
            move |e: String| PlotError { path, message: e }
        };
        let text = self.svg().map_err(err(&svg))?;
        std::fs::write(&svg, &text).map_err(|e| err(&svg)(e.to_string()))?;
        {
            let k = style::scale(dpi);
            let size = (
                style::px(f64::from(SIZE.0), k),
                style::px(f64::from(SIZE.1), k),
            );
            let root = BitMapBackend::new(&png, size).into_drawing_area();
            self.draw(&root, k).map_err(|e| err(&png)(e.to_string()))?;
        }
        files.extend([svg, png]);
        Ok(text)
    }
}

fn plots_of(
    table: &CollisionTable,
    summary: &Summary,
    label: Option<&str>,
) -> Vec<(&'static str, Plot)> {
    let q = |name: &str| cumulative(table.qualified().filter_map(|r| r.get(name)));
    let trend = |name: &str| summary.trends.get(name).cloned();
    let t = |what: &str| style::title(what, label);
    let mut plots = vec![
        (
            "cdf_cor",
            Plot::Cdf {
                title: t("Coefficients of restitution e and en"),
                x_label: "e = |v2|/|v1|, en = v2n/v1n (-)".into(),
                series: vec![("e", q("e")), ("en", q("en"))],
            },
        ),
        (
            "cdf_omega2",
            Plot::Cdf {
                title: t("Rotational speed after impact"),
                x_label: style::axis_label("omega2"),
                series: vec![("omega2", q("omega2"))],
            },
        ),
        (
            "cdf_dtheta",
            Plot::Cdf {
                title: t("Change of angle"),
                x_label: style::axis_label("dtheta"),
                series: vec![("dtheta", q("dtheta"))],
            },
        ),
    ];
    for (stem, title, x, en, e) in [
        (
            "trend_omega2",
            "COR against rotational speed after impact",
            "omega2",
            "en_vs_omega2",
            "e_vs_omega2",
        ),
        (
            "trend_dtheta",
            "COR against change of angle",
            "dtheta",
            "en_vs_dtheta",
            "e_vs_dtheta",
        ),
    ] {
        let trends: Vec<(&'static str, Trend)> = [("e", trend(e)), ("en", trend(en))]
            .into_iter()
            .filter_map(|(n, t)| Some((n, t?)))
            .collect();
        plots.push((
            stem,
            Plot::Trend {
                title: t(title),
                x_label: style::axis_label(x),
                trends,
            },
        ));
    }
    plots
}

/// `why`, or that no impact qualified at all when none did.
fn qualified_note(table: &CollisionTable, why: String) -> String {
    if table.rows.is_empty() {
        "no impact was found".to_string()
    } else if table.qualified().next().is_none() {
        format!(
            "no impact qualified (0 of {}; the rejection reasons are in report.txt)",
            table.rows.len()
        )
    } else {
        why
    }
}

/// Every plot that has data as SVG text (for report.html, nothing written), and why the others
/// could not be drawn.
pub fn plot_svgs(
    table: &CollisionTable,
    summary: &Summary,
    label: Option<&str>,
) -> Result<Drawn, PlotError> {
    register_font();
    let mut drawn = Drawn::default();
    for (stem, plot) in plots_of(table, summary, label) {
        match plot.why_empty() {
            Some(why) => drawn
                .not_drawn
                .push(format!("{stem}: {}", qualified_note(table, why))),
            None => {
                let svg = plot.svg().map_err(|message| PlotError {
                    path: format!("{stem}.svg"),
                    message,
                })?;
                drawn.svgs.push((stem.to_string(), svg));
            }
        }
    }
    Ok(drawn)
}

/// Draw every plot that has data into `dir` (SVG and PNG each at `opts.dpi`); what was drawn and
/// why any plot was not.
///
/// - `cdf_cor`: e and en (Figure 5); `cdf_omega2` (Figure 6); `cdf_dtheta` (Figure 8);
/// - `trend_omega2`: e and en against omega2 (Figure 7); `trend_dtheta` (Figure 9).
pub fn write_plots(
    table: &CollisionTable,
    summary: &Summary,
    dir: &Path,
    opts: &FigureOptions,
) -> Result<Drawn, PlotError> {
    register_font();
    let mut drawn = Drawn::default();
    for (stem, plot) in plots_of(table, summary, opts.label.as_deref()) {
        match plot.why_empty() {
            Some(why) => drawn
                .not_drawn
                .push(format!("{stem}: {}", qualified_note(table, why))),
            None => {
                let svg = plot.save(dir, stem, opts.dpi, &mut drawn.files)?;
                drawn.svgs.push((stem.to_string(), svg));
            }
        }
    }
    Ok(drawn)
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
        let opts = FigureOptions {
            dpi: 100,
            label: Some("sample run".into()),
        };
        let drawn = write_plots(&t, &s, &dir, &opts).unwrap();
        assert_eq!(drawn.files.len(), 10, "{:?}", drawn.files);
        assert!(drawn.not_drawn.is_empty());
        let svg = std::fs::read_to_string(dir.join("trend_omega2.svg")).unwrap();
        assert!(
            svg.contains("k1 = ") && svg.contains("<circle"),
            "svg lacks fit label or points"
        );
        // Titles carry the label, axes their units.
        assert!(
            svg.contains("(sample run)") && svg.contains("(rev/s)"),
            "{svg}"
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
        assert_eq!((info.width, info.height), SIZE, "at 100 dpi");
        let px = buf.chunks_exact(3);
        let dark = px.clone().filter(|p| p.iter().all(|&c| c < 60)).count();
        let blue = px.filter(|p| p[2] > 150 && p[0] < 60).count();
        assert!(dark > 2000 && blue > 200, "dark {dark}, blue {blue}");
        if std::env::var_os("REBOUND_KEEP_PLOTS").is_none() {
            std::fs::remove_dir_all(&dir).ok();
        }
    }

    fn png_size(path: &Path) -> (u32, u32) {
        let file = std::fs::File::open(path).unwrap();
        let reader = png::Decoder::new(std::io::BufReader::new(file))
            .read_info()
            .unwrap();
        let info = reader.info();
        (info.width, info.height)
    }

    #[test]
    fn trends_from_fewer_than_three_bins_are_points_without_a_fit() {
        let dir = std::env::temp_dir().join(format!("rebound-fewbins-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let t = sample_table();
        let cfg = TrendConfig {
            bins: 2,
            min_count: 1,
        };
        let s = summarise(&t, Counts::default(), &cfg);
        for (name, trend) in &s.trends {
            assert_eq!(trend.bins.len(), 2, "{name}");
            assert!(
                trend.fit.is_none() && s.fits[name].is_none(),
                "{name}: fitted from 2 bins"
            );
        }
        write_plots(&t, &s, &dir, &FigureOptions::default()).unwrap();
        let svg = std::fs::read_to_string(dir.join("trend_omega2.svg")).unwrap();
        assert!(
            svg.contains("few for a fit") && !svg.contains("R²"),
            "{svg}"
        );
        // Three bins are fitted and drawn as a line with its R².
        let cfg = TrendConfig {
            bins: 3,
            min_count: 1,
        };
        let s = summarise(&t, Counts::default(), &cfg);
        assert!(s.fits.values().all(Option::is_some));
        write_plots(&t, &s, &dir, &FigureOptions::default()).unwrap();
        let svg = std::fs::read_to_string(dir.join("trend_omega2.svg")).unwrap();
        assert!(svg.contains("R²") && !svg.contains("few for a fit"));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn dpi_scales_the_png_not_the_svg() {
        let dir = std::env::temp_dir().join(format!("rebound-dpi-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let t = sample_table();
        let s = summarise(&t, Counts::default(), &TrendConfig::default());
        let mut sizes = Vec::new();
        let mut svgs = Vec::new();
        for dpi in [100, 200] {
            let opts = FigureOptions { dpi, label: None };
            write_plots(&t, &s, &dir, &opts).unwrap();
            sizes.push(png_size(&dir.join("cdf_cor.png")));
            svgs.push(std::fs::read_to_string(dir.join("cdf_cor.svg")).unwrap());
        }
        assert_eq!(sizes[0], SIZE);
        assert_eq!(sizes[1], (2 * SIZE.0, 2 * SIZE.1));
        assert_eq!(svgs[0], svgs[1]);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn no_data_no_plots() {
        let dir = std::env::temp_dir().join(format!("rebound-noplots-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let t = CollisionTable::default();
        let s = summarise(&t, Counts::default(), &TrendConfig::default());
        let drawn = write_plots(&t, &s, &dir, &FigureOptions::default()).unwrap();
        assert!(drawn.files.is_empty());
        assert_eq!(drawn.not_drawn.len(), 5);
        assert!(
            drawn.not_drawn[0].contains("no impact was found"),
            "{:?}",
            drawn.not_drawn
        );
        std::fs::remove_dir_all(&dir).ok();
    }
}
