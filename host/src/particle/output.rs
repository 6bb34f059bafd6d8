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

/// Overlay as SVG: silhouette outline (boundary pixel centres) and the spheres' circles.
pub fn overlay_svg(model: &ShapeModel) -> String {
    let m = &model.silhouette;
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {w} {h}\" width=\"{w2}\" height=\"{h2}\">\n\
         <rect width=\"{w}\" height=\"{h}\" fill=\"white\"/>\n",
        w = m.width,
        h = m.height,
        w2 = m.width.max(400),
        h2 = m.height * m.width.max(400) / m.width
    );
    if let Some(c) = Contour::trace(m) {
        let pts: Vec<String> = c
            .points()
            .iter()
            .map(|p| format!("{:.1},{:.1}", p[0], p[1]))
            .collect();
        s.push_str(&format!(
            "<polygon points=\"{}\" fill=\"#d8d8d8\" stroke=\"black\" stroke-width=\"0.5\"/>\n",
            pts.join(" ")
        ));
    }
    for (i, p) in model.spheres_px.iter().enumerate() {
        let colour = if i == 0 { "#c00000" } else { "#0040c0" };
        s.push_str(&format!(
            "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"{:.2}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"0.6\"/>\n",
            p.centre[0], p.centre[1], p.radius
        ));
    }
    s.push_str("</svg>\n");
    s
}

/// Overlay as an RGB raster (scaled up so the long side has at least 400 px), PNG encoded.
pub fn overlay_png(model: &ShapeModel, path: &Path) -> Result<(), ParticleError> {
    let m = &model.silhouette;
    let k = 400usize.div_ceil(m.width.max(m.height)).max(1);
    let (w, h) = (m.width * k, m.height * k);
    let mut rgb = vec![255u8; w * h * 3];
    for y in 0..h {
        for x in 0..w {
            if m.data[(y / k) * m.width + x / k] {
                rgb[(y * w + x) * 3..(y * w + x) * 3 + 3].copy_from_slice(&[200, 200, 200]);
            }
        }
    }
    for (i, p) in model.spheres_px.iter().enumerate() {
        let colour = if i == 0 { [192, 0, 0] } else { [0, 64, 192] };
        let r = p.radius * k as f64;
        let steps = (r * 8.0).ceil().max(16.0) as usize;
        for t in 0..steps {
            let a = t as f64 / steps as f64 * std::f64::consts::TAU;
            let x = (p.centre[0] * k as f64 + r * a.cos()).floor();
            let y = (p.centre[1] * k as f64 + r * a.sin()).floor();
            if x >= 0.0 && y >= 0.0 && (x as usize) < w && (y as usize) < h {
                let i = (y as usize * w + x as usize) * 3;
                rgb[i..i + 3].copy_from_slice(&colour);
            }
        }
    }
    let file = std::fs::File::create(path).map_err(|e| file_err(path, e))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w as u32, h as u32);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header().map_err(|e| file_err(path, e))?;
    writer
        .write_image_data(&rgb)
        .map_err(|e| file_err(path, e))?;
    writer.finish().map_err(|e| file_err(path, e))
}

/// Write every output into `dir` (created if missing).
pub fn write_all(
    model: &ShapeModel,
    dir: &Path,
    reference: Option<&super::builtin::Target>,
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
    overlay_png(model, &dir.join("overlay.png"))
}

fn to_json(v: &impl serde::Serialize, dir: &Path) -> Result<String, ParticleError> {
    serde_json::to_string_pretty(v)
        .map(|s| s + "\n")
        .map_err(|e| file_err(dir, e))
}
