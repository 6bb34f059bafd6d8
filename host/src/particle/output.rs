//! The files `analyse shape` writes: clump CSV (`x_m,y_m,z_m,r_m`, metres, about the centre of mass),
//! superquadric TOML/JSON, report JSON/Markdown, overlay SVG/PNG (silhouette with the circles of the
//! spheres seen along z).

use super::ParticleError;
use super::contour::Contour;
use super::pipeline::ShapeModel;
use std::path::Path;

fn file_err(path: &Path, e: impl std::fmt::Display) -> ParticleError {
    ParticleError::File {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

fn write(path: &Path, text: &str) -> Result<(), ParticleError> {
    std::fs::write(path, text).map_err(|e| file_err(path, e))
}

/// The clump CSV the DEM reads: header `x_m,y_m,z_m,r_m`, one sphere a line, metres.
pub fn clump_csv(model: &ShapeModel) -> String {
    let mut s = String::from("x_m,y_m,z_m,r_m\n");
    for p in &model.spheres {
        s.push_str(&format!(
            "{:e},{:e},{:e},{:e}\n",
            p.centre[0], p.centre[1], p.centre[2], p.radius
        ));
    }
    s
}

/// Markdown report with the paper's Figure 3 figures; `reference` adds the paper's values beside.
pub fn report_md(model: &ShapeModel, reference: Option<&super::builtin::Target>) -> String {
    let r = &model.report;
    let paper = |f: &dyn Fn(&super::builtin::Target) -> String| reference.map(f);
    let rows: Vec<(&str, String, Option<String>)> = vec![
        (
            "major axis (um)",
            format!("{:.1}", r.major_um),
            paper(&|t| format!("{:.1}", t.major_um)),
        ),
        (
            "minor axis (um)",
            format!("{:.1}", r.minor_um),
            paper(&|t| format!("{:.1}", t.minor_um)),
        ),
        (
            "aspect ratio",
            format!("{:.3}", r.aspect),
            paper(&|t| format!("{:.2}", t.aspect)),
        ),
        (
            "sphericity 4 pi A / C^2",
            format!("{:.3}", r.sphericity),
            paper(&|t| format!("{:.2}", t.sphericity)),
        ),
        (
            "spheres",
            r.n_spheres.to_string(),
            paper(&|t| t.n_spheres.to_string()),
        ),
        (
            "d_min / d_max",
            format!("{:.3}", r.dmin_over_dmax),
            paper(&|t| format!("{:.3}", t.dmin_over_dmax)),
        ),
        (
            "porosity of the clump",
            format!("{:.3}", r.porosity),
            paper(&|t| format!("{:.3}", t.porosity)),
        ),
        (
            "sphere radius mean (um; paper: Table 6 r_s,c of wall contacts)",
            r.radius_um.map_or(String::new(), |d| {
                format!("{:.1} (cv {:.0} %)", d.mean, d.cv)
            }),
            paper(&|t| format!("{:.1}", t.rs_c_mean_um)),
        ),
        (
            "d_min, d_max (um)",
            format!("{:.1}, {:.1}", r.d_min_um, r.d_max_um),
            None,
        ),
        ("depth d(S1) (um)", format!("{:.1}", r.depth_um), None),
        (
            "centroid offset S1 - G_c / Lmajor",
            format!("{:.3}", r.centroid_offset_rel),
            paper(&|_| "< 0.05".to_string()),
        ),
        ("stop", r.stop.to_string(), None),
    ];
    // "How close": (this - paper) / paper per figure, in the order of `compare::compare`.
    let rel: Vec<String> = reference.map_or_else(Vec::new, |t| {
        super::compare::compare(r, t)
            .iter()
            .map(|c| format!("{:+.1} %", 100.0 * c.rel_diff))
            .collect()
    });
    let mut s = format!(
        "# Shape {}\n\nPixel size {} um. Axes are full axes (twice Eq. 8-9); perimeter by the \
         Vossepoel-Smeulders chain length + pi px.\n\n| figure | this | paper | (this - paper) / paper |\n\
         |---|---|---|---|\n",
        r.source, r.um_per_px
    );
    for (i, (name, value, paper)) in rows.into_iter().enumerate() {
        let diff = rel.get(i).filter(|_| paper.is_some()).cloned();
        let (paper, diff) = (paper.unwrap_or_default(), diff.unwrap_or_default());
        s.push_str(&format!("| {name} | {value} | {paper} | {diff} |\n"));
    }
    if reference.is_some() {
        let ok = r.centroid_offset_rel < super::compare::PAPER_CENTROID_OFFSET_MAX;
        s.push_str(&format!(
            "\nCentroid offset {} the paper's 5 % bound.\n",
            if ok { "within" } else { "OUTSIDE" }
        ));
    }
    let q = &model.superquadric;
    s.push_str(&format!(
        "\nSuperquadric: a = b = {:.2} um, c = {:.2} um, n1 = {}, n2 = {}\n",
        q.a * 1e6,
        q.c * 1e6,
        q.n1,
        q.n2
    ));
    s
}

/// A scale bar of about a quarter of `width_um`, as a round length (1, 2 or 5 times a power of
/// ten) in micrometres.
pub fn scale_bar_um(width_um: f64) -> f64 {
    let target = (width_um / 4.0).max(1e-9);
    let p = 10f64.powf(target.log10().floor());
    [5.0, 2.0, 1.0]
        .into_iter()
        .map(|m| m * p)
        .find(|l| *l <= target)
        .unwrap_or(p)
}

fn scale_text(um: f64) -> String {
    if um >= 1000.0 {
        format!("{} mm", um / 1000.0)
    } else {
        format!("{um} µm")
    }
}

/// Layout of the overlay figure: the silhouette scaled so its long side is about 400 px, a
/// margin for the title and the scale bar below.
struct OverlayLayout {
    /// Layout pixels per source pixel.
    zoom: f64,
    w: f64,
    h: f64,
    top: f64,
    bottom: f64,
}

fn overlay_layout(model: &ShapeModel) -> OverlayLayout {
    let m = &model.silhouette;
    let zoom = 400.0 / m.width.max(m.height).max(1) as f64;
    OverlayLayout {
        zoom,
        w: (m.width as f64 * zoom).max(400.0),
        h: m.height as f64 * zoom,
        top: 34.0,
        bottom: 44.0,
    }
}

/// Overlay as SVG: silhouette outline (boundary pixel centres), the spheres' circles (the first,
/// largest, red), a scale bar and a title.
pub fn overlay_svg(model: &ShapeModel) -> String {
    let m = &model.silhouette;
    let l = overlay_layout(model);
    let (tw, th) = (l.w, l.top + l.h + l.bottom);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {tw:.0} {th:.0}\" width=\"{tw:.0}\" height=\"{th:.0}\" font-family=\"sans-serif\">\n\
         <rect width=\"{tw:.0}\" height=\"{th:.0}\" fill=\"white\"/>\n\
         <text x=\"{:.1}\" y=\"22\" font-size=\"16\" text-anchor=\"middle\">{}: silhouette and {} spheres</text>\n\
         <g transform=\"translate(0 {:.1}) scale({:.6})\">\n",
        tw / 2.0,
        crate::report::html::escape(&model.report.source),
        model.spheres_px.len(),
        l.top,
        l.zoom
    );
    if let Some(c) = Contour::trace(m) {
        let pts: Vec<String> = c
            .points()
            .iter()
            .map(|p| format!("{:.1},{:.1}", p[0], p[1]))
            .collect();
        s.push_str(&format!(
            "<polygon points=\"{}\" fill=\"#d8d8d8\" stroke=\"black\" stroke-width=\"{:.3}\"/>\n",
            pts.join(" "),
            0.5 / l.zoom * 2.0
        ));
    }
    for (i, p) in model.spheres_px.iter().enumerate() {
        let colour = if i == 0 { "#c00000" } else { "#0040c0" };
        s.push_str(&format!(
            "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"{:.2}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"{:.3}\"/>\n",
            p.centre[0], p.centre[1], p.radius, 1.2 / l.zoom
        ));
    }
    s.push_str("</g>\n");
    let um = scale_bar_um(m.width as f64 * model.report.um_per_px);
    let bar = um / model.report.um_per_px * l.zoom;
    let y = l.top + l.h + 18.0;
    s.push_str(&format!(
        "<rect x=\"12\" y=\"{y:.1}\" width=\"{bar:.2}\" height=\"5\" fill=\"black\"/>\n\
         <text x=\"{:.1}\" y=\"{:.1}\" font-size=\"14\">{}</text>\n</svg>\n",
        18.0 + bar,
        y + 6.0,
        scale_text(um)
    ));
    s
}

/// Overlay as a PNG at `dpi` (the SVG's layout at dpi/100): silhouette, spheres, scale bar, title.
pub fn overlay_png(model: &ShapeModel, path: &Path, dpi: u32) -> Result<(), ParticleError> {
    use crate::report::style;
    use plotters::prelude::*;
    crate::report::register_font();
    let m = &model.silhouette;
    let l = overlay_layout(model);
    let k = style::scale(dpi);
    let size = (style::px(l.w, k), style::px(l.top + l.h + l.bottom, k));
    let draw = || -> Result<(), Box<dyn std::error::Error>> {
        let root = BitMapBackend::new(path, size).into_drawing_area();
        root.fill(&WHITE)?;
        let z = l.zoom * k;
        let top = l.top * k;
        let grey = RGBColor(200, 200, 200);
        // The silhouette, one filled square per source pixel.
        for y in 0..m.height {
            for x in 0..m.width {
                if m.data[y * m.width + x] {
                    let (x0, y0) = ((x as f64 * z) as i32, (top + y as f64 * z) as i32);
                    let (x1, y1) = (
                        ((x + 1) as f64 * z).ceil() as i32,
                        (top + (y + 1) as f64 * z).ceil() as i32,
                    );
                    root.draw(&Rectangle::new([(x0, y0), (x1, y1)], grey.filled()))?;
                }
            }
        }
        for (i, p) in model.spheres_px.iter().enumerate() {
            let colour = if i == 0 {
                RGBColor(192, 0, 0)
            } else {
                RGBColor(0, 64, 192)
            };
            root.draw(&Circle::new(
                ((p.centre[0] * z) as i32, (top + p.centre[1] * z) as i32),
                (p.radius * z).round() as i32,
                colour.stroke_width(style::px(1.2, k)),
            ))?;
        }
        let um = scale_bar_um(m.width as f64 * model.report.um_per_px);
        let bar = um / model.report.um_per_px * z;
        let y = top + l.h * k + 18.0 * k;
        root.draw(&Rectangle::new(
            [
                ((12.0 * k) as i32, y as i32),
                ((12.0 * k + bar) as i32, (y + 5.0 * k) as i32),
            ],
            BLACK.filled(),
        ))?;
        root.draw(&Text::new(
            scale_text(um),
            ((18.0 * k + bar) as i32, (y - 6.0 * k) as i32),
            style::font(14.0, k),
        ))?;
        let title = format!(
            "{}: silhouette and {} spheres",
            model.report.source,
            model.spheres_px.len()
        );
        root.draw(&Text::new(
            title,
            ((l.w * k / 2.0) as i32, (8.0 * k) as i32),
            TextStyle::from(style::font(16.0, k)).pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Top,
            )),
        ))?;
        root.present()?;
        Ok(())
    };
    draw().map_err(|e| ParticleError::File {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// Write every output into `dir` (created if missing).
pub fn write_all(
    model: &ShapeModel,
    dir: &Path,
    reference: Option<&super::builtin::Target>,
) -> Result<(), ParticleError> {
    write_all_with(model, dir, reference, crate::report::style::DEFAULT_DPI)
}

/// [`write_all`] with the overlay PNG at `dpi`.
pub fn write_all_with(
    model: &ShapeModel,
    dir: &Path,
    reference: Option<&super::builtin::Target>,
    dpi: u32,
) -> Result<(), ParticleError> {
    // What `simulate --shape` will read back must be a body the DEM takes: finite numbers within
    // its size limits, checked before anything is written.
    let members: Vec<(nalgebra::Vector3<f64>, f64)> = model
        .spheres
        .iter()
        .map(|s| (nalgebra::Vector3::from(s.centre), s.radius))
        .collect();
    crate::dem::shape::Clump::new(&members).map_err(|e| ParticleError::File {
        path: dir.join("clump.csv").display().to_string(),
        message: format!("the clump would not be a valid DEM body: {e}"),
    })?;
    std::fs::create_dir_all(dir).map_err(|e| file_err(dir, e))?;
    write(&dir.join("clump.csv"), &clump_csv(model))?;
    let sq = toml::to_string(&model.superquadric).map_err(|e| file_err(dir, e))?;
    write(
        &dir.join("superquadric.toml"),
        &format!(
            "# Eq. 24: half-lengths a, b, c in metres (c along the body z axis), blockiness n1, n2\n{sq}"
        ),
    )?;
    write(
        &dir.join("superquadric.json"),
        &to_json(&model.superquadric, dir)?,
    )?;
    let json = match reference {
        Some(t) => to_json(&super::compare::report_vs_paper(&model.report, t), dir)?,
        None => to_json(&model.report, dir)?,
    };
    write(&dir.join("report.json"), &json)?;
    write(&dir.join("report.md"), &report_md(model, reference))?;
    write(&dir.join("overlay.svg"), &overlay_svg(model))?;
    overlay_png(model, &dir.join("overlay.png"), dpi)
}

fn to_json(v: &impl serde::Serialize, dir: &Path) -> Result<String, ParticleError> {
    serde_json::to_string_pretty(v)
        .map(|s| s + "\n")
        .map_err(|e| file_err(dir, e))
}
