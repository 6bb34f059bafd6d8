//! The lens over a DEM batch (`analyse simulate --observe camera`): every particle's drop start
//! observed through the camera and the analyser, as a collisions.csv table of the measured
//! records (a particle the analyser did not measure gets a row of NaN, not qualified), with the
//! reason and the ideal camera-plane values as extra columns.

use rayon::prelude::*;

use super::lens::{Lens, LensResult};
use super::qualification::Tally;
use crate::collisions::{CollisionRow, CollisionTable, format_value};
use crate::dem::drop::{Impactor, Spread, draw_start};

/// Extra columns of the measured table, in order.
pub const LENS_COLUMNS: [&str; 14] = [
    "reject_reason",
    "omega1_rev_s",
    "aspect",
    "e_ideal",
    "en_ideal",
    "omega2_ideal_rev_s",
    "dtheta_ideal_deg",
    "v1_ideal_m_s",
    "window_w_px",
    "window_h_px",
    "dz_touch_mm",
    "dz_max_mm",
    "shape_area_cv",
    "shape_aspect_cv",
];

/// Observe particles `range` of the batch seeded `seed` (each as `dem::drop::draw_start` draws
/// it); rayon across particles, results in index order.
pub fn observe_batch(
    lens: &Lens,
    imp: &Impactor,
    seed: u64,
    range: std::ops::Range<u64>,
    vn: Spread,
    vt: Spread,
    done: &(dyn Fn() + Sync),
) -> Vec<LensResult> {
    range
        .into_par_iter()
        .map(|i| {
            let r = lens.observe(imp, &draw_start(seed, i, vn, vt), i);
            done();
            r
        })
        .collect()
}

/// The measured table of `results`.
pub fn table(results: &[LensResult]) -> CollisionTable {
    let (rows, extra) = results
        .iter()
        .map(|r| {
            let row = r
                .measured
                .clone()
                .unwrap_or_else(|| CollisionRow::undefined(r.ideal.track));
            let row = CollisionRow {
                track: r.ideal.track,
                ..row
            };
            let extra = vec![
                r.reason.clone(),
                format_value(row.omega1),
                format_value(row.aspect),
                format_value(r.ideal.e),
                format_value(r.ideal.en),
                format_value(r.ideal.omega2),
                format_value(r.ideal.dtheta),
                format_value(r.ideal.v1),
                r.window.w.to_string(),
                r.window.h.to_string(),
                format_value(r.dz_touch_mm),
                format_value(r.dz_max_mm),
                format_value(r.shape_area_cv),
                format_value(r.shape_aspect_cv),
            ];
            (row, extra)
        })
        .unzip();
    CollisionTable {
        rows,
        extra_columns: LENS_COLUMNS.iter().map(|s| s.to_string()).collect(),
        extra,
        ..Default::default()
    }
}

/// Why the impacts of `results` failed qualification, against the depth of field `dof_mm`.
pub fn tally(results: &[LensResult], dof_mm: f64) -> Tally {
    let mut t = Tally::new(dof_mm);
    for r in results {
        let reason = if r.measured.is_none() && r.reason.is_empty() {
            "not_measured"
        } else {
            &r.reason
        };
        t.add(
            r.reason != "not_in_view",
            reason,
            r.dz_touch_mm,
            r.dz_max_mm,
        );
        if r.screened {
            t.add_screened(r.audited, r.measured.as_ref().is_some_and(|m| m.qualified));
        }
    }
    t
}
