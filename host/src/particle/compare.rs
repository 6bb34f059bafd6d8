//! "How close": the figures of a built-in shape beside the paper's Figure 3 / Table 6 values, with the
//! relative difference (here - paper) / paper of each.

use super::builtin::Target;
use super::pipeline::ShapeReport;
use serde::Serialize;

/// The paper states the centroid of S1 lies within 5 % of the clump's centre of gravity.
pub const PAPER_CENTROID_OFFSET_MAX: f64 = 0.05;

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FigureComparison {
    pub figure: &'static str,
    pub here: f64,
    pub paper: f64,
    /// (here - paper) / paper.
    pub rel_diff: f64,
}

/// Everything `report.json` holds for a built-in shape.
#[derive(Clone, Debug, Serialize)]
pub struct ReportVsPaper<'a> {
    #[serde(flatten)]
    pub report: &'a ShapeReport,
    pub paper: &'a Target,
    pub vs_paper: Vec<FigureComparison>,
    /// centroid_offset_rel below the paper's 5 %.
    pub centroid_offset_within_paper_bound: bool,
}

/// The figures the paper reports for its three particles, here against there. The mean sphere radius
/// stands beside Table 6's mean radius of the spheres in wall contact (not the same population).
pub fn compare(r: &ShapeReport, t: &Target) -> Vec<FigureComparison> {
    let mean_radius = r.radius_um.as_ref().map_or(f64::NAN, |d| d.mean);
    [
        ("major_um", r.major_um, t.major_um),
        ("minor_um", r.minor_um, t.minor_um),
        ("aspect", r.aspect, t.aspect),
        ("sphericity", r.sphericity, t.sphericity),
        ("n_spheres", r.n_spheres as f64, t.n_spheres as f64),
        ("dmin_over_dmax", r.dmin_over_dmax, t.dmin_over_dmax),
        ("porosity", r.porosity, t.porosity),
        ("mean_radius_um_vs_rs_c", mean_radius, t.rs_c_mean_um),
    ]
    .into_iter()
    .map(|(figure, here, paper)| FigureComparison {
        figure,
        here,
        paper,
        rel_diff: (here - paper) / paper,
    })
    .collect()
}

pub fn report_vs_paper<'a>(r: &'a ShapeReport, t: &'a Target) -> ReportVsPaper<'a> {
    ReportVsPaper {
        report: r,
        paper: t,
        vs_paper: compare(r, t),
        centroid_offset_within_paper_bound: r.centroid_offset_rel < PAPER_CENTROID_OFFSET_MAX,
    }
}

#[cfg(test)]
mod tests {
    use super::super::builtin::{target, targets};

    #[test]
    fn paper_figures_parse_from_the_asset() {
        assert_eq!(targets().len(), 3);
        let p1 = target("p1").unwrap();
        assert_eq!(
            (p1.n_spheres, p1.dmin_over_dmax, p1.porosity),
            (51, 0.092, 0.395)
        );
        let p2 = target("P2").unwrap();
        assert_eq!((p2.major_um, p2.minor_um, p2.aspect), (150.0, 98.0, 1.53));
        assert_eq!(target("P3").unwrap().rs_c_mean_um, 11.5);
    }
}
