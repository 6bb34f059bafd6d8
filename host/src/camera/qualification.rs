//! Why impacts fail qualification, per batch: each impact's analyser reasons (the reject bits, or
//! why nothing was measured) grouped as the paper's filters and the camera's limits, beside the
//! focus of its flight (the depth of field against its distance from the focal plane at the touch
//! and over the 25-frame windows). An impact can fail for several reasons; each is counted once
//! per reason it has.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::Serialize;

use super::population::Population;
use crate::experiment::JIANG2019;

/// The groups of reasons, in the order they are printed.
pub const GROUPS: [(&str, &str); 7] = [
    ("blur", "out of the depth of field already at the touch"),
    (
        "depth_of_field",
        "in focus at the touch, out of the depth of field within the windows",
    ),
    (
        "window",
        "the 25-frame windows not complete (left the view, faded, cut by the border, not found)",
    ),
    ("area_cv", "cv(area) >= 10 %"),
    ("aspect_cv", "cv(aspect) >= 10 %"),
    ("pre_rotation", "rotating before the impact"),
    (
        "other",
        "merged, ambiguous, above the substrate or degenerate",
    ),
];

/// The group of one analyser reason name (`Reject::NAMES`, or the lens's own).
fn group(reason: &str) -> &'static str {
    match reason {
        "area_cv" => "area_cv",
        "aspect_cv" => "aspect_cv",
        "pre_rotation" => "pre_rotation",
        "short_before" | "short_after" | "gap" | "border" | "not_in_view" | "no_impact_found"
        | "no_frames" | "not_measured" => "window",
        "screened_out_of_focus" => "depth_of_field",
        _ => "other",
    }
}

/// Qualification of a batch.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Tally {
    /// The depth of field (mm) the focus groups compare with.
    pub depth_of_field_mm: f64,
    pub impacts: usize,
    /// Impacts whose touch lies inside the image (the ones the camera could measure).
    pub in_view: usize,
    pub qualified: usize,
    /// Impacts per group of reasons (not qualified only).
    pub reasons: BTreeMap<&'static str, usize>,
    /// The lens's screen: flights it would not render, those of them rendered anyway (the
    /// audit) and how many of these qualified.
    pub screened: usize,
    pub audited: usize,
    pub audited_qualified: usize,
}

impl Tally {
    pub fn new(depth_of_field_mm: f64) -> Self {
        Self {
            depth_of_field_mm,
            ..Self::default()
        }
    }

    /// One impact: in view or not, its reasons (`;`-separated names, empty when qualified) and
    /// its distance from the focal plane (mm) at the touch and at most over the windows.
    pub fn add(&mut self, in_view: bool, reasons: &str, dz_touch_mm: f64, dz_max_mm: f64) {
        self.impacts += 1;
        self.in_view += usize::from(in_view);
        let names: Vec<&str> = reasons.split(';').filter(|r| !r.is_empty()).collect();
        if in_view && names.is_empty() {
            self.qualified += 1;
            return;
        }
        let half = 0.5 * self.depth_of_field_mm;
        let mut groups: Vec<&'static str> = names.iter().map(|r| group(r)).collect();
        if !in_view {
            groups.push("window");
        }
        if dz_touch_mm > half {
            groups.push("blur");
        } else if dz_max_mm > half {
            groups.push("depth_of_field");
        }
        groups.sort_unstable();
        groups.dedup();
        for g in groups {
            *self.reasons.entry(g).or_default() += 1;
        }
    }

    /// The group that fails the most impacts, with its count.
    pub fn dominant(&self) -> Option<(&'static str, usize)> {
        GROUPS
            .iter()
            .filter_map(|(g, _)| self.reasons.get(g).map(|&n| (*g, n)))
            .max_by_key(|&(g, n)| (n, std::cmp::Reverse(g)))
    }

    /// Share qualified of all impacts and of those in view.
    pub fn shares(&self) -> (f64, f64) {
        let share = |n: usize, d: usize| n as f64 / d.max(1) as f64;
        (
            share(self.qualified, self.impacts),
            share(self.qualified, self.in_view),
        )
    }

    /// One flight the screen would skip: rendered anyway (`audited`) and qualified or not.
    pub fn add_screened(&mut self, audited: bool, qualified: bool) {
        self.screened += 1;
        self.audited += usize::from(audited);
        self.audited_qualified += usize::from(audited && qualified);
    }

    /// The printed lines: the shares, then one line per group that failed an impact.
    pub fn describe(&self) -> String {
        let (all, seen) = self.shares();
        let mut out = format!(
            "qualified {} of {} impacts ({:.1} %); {} in view ({:.1} %), of which {:.1} % qualified \
             (depth of field {:.2} mm)\n",
            self.qualified,
            self.impacts,
            100.0 * all,
            self.in_view,
            100.0 * self.in_view as f64 / self.impacts.max(1) as f64,
            100.0 * seen,
            self.depth_of_field_mm,
        );
        for (g, meaning) in GROUPS {
            if let Some(n) = self.reasons.get(g) {
                let _ = writeln!(out, "  not qualified, {g:<14} {n:>6}  ({meaning})");
            }
        }
        if self.screened > 0 {
            let missed =
                self.audited_qualified as f64 * self.screened as f64 / self.audited.max(1) as f64;
            let _ = writeln!(
                out,
                "  screen: {} flights not rendered (strayed beyond the screen's depths of field); \
                 audit: {} of them rendered, {} qualified, so about {missed:.0} qualified impacts \
                 ({:.1} % of those counted) are missing from the table",
                self.screened - self.audited,
                self.audited,
                self.audited_qualified,
                100.0 * missed / self.qualified.max(1) as f64
            );
        }
        out
    }

    /// The warning for a batch in which nothing qualified, naming the dominant reason.
    pub fn warning(&self) -> Option<String> {
        if self.qualified > 0 || self.impacts == 0 {
            return None;
        }
        let (g, n) = self.dominant()?;
        let meaning = GROUPS.iter().find(|(k, _)| *k == g).map_or("", |(_, m)| *m);
        Some(format!(
            "warning: no impact qualified of {}; the dominant reason is {g} ({n} impacts: {meaning})",
            self.impacts
        ))
    }
}

/// The focus of a rendered scene's impacts (in view, inside the frames): how many are out of the
/// depth of field at the touch, how many leave it within the 25-frame windows, and how many stay
/// in it (only these can pass cv(area)).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct SceneFocus {
    pub impacts: usize,
    pub blurred_at_touch: usize,
    pub leave_in_windows: usize,
    pub in_focus: usize,
}

impl SceneFocus {
    pub fn of(pop: &Population, depth_of_field_mm: f64) -> Self {
        let half = 0.5e-3 * depth_of_field_mm;
        let view = &pop.view;
        let w = JIANG2019.window_frames;
        let mut f = Self::default();
        for p in &pop.particles {
            for hit in &p.impacts {
                let k = (hit.touch.t * view.frame_rate).round();
                let (c, _) = view.to_px(hit.touch.x.x, hit.touch.x.y);
                if k < 0.0 || k >= f64::from(pop.frames) || c < 0.0 || c > f64::from(view.width) {
                    continue;
                }
                f.impacts += 1;
                let k = k as u32;
                let dz = |z: f64| (z - view.focus_z).abs();
                let far = (k.saturating_sub(w)..=k + w)
                    .filter_map(|j| p.frame(j))
                    .any(|poses| dz(poses[1].x.z) > half);
                if dz(hit.touch.x.z) > half {
                    f.blurred_at_touch += 1;
                } else if far {
                    f.leave_in_windows += 1;
                } else {
                    f.in_focus += 1;
                }
            }
        }
        f
    }

    /// The warning for a scene in which no impact can qualify, naming the dominant reason.
    pub fn warning(&self, depth_of_field_mm: f64) -> Option<String> {
        if self.in_focus > 0 || self.impacts == 0 {
            return None;
        }
        let (n, why) = if self.blurred_at_touch >= self.leave_in_windows {
            (
                self.blurred_at_touch,
                "out of the depth of field at the touch",
            )
        } else {
            (
                self.leave_in_windows,
                "leave the depth of field within the 25-frame windows",
            )
        };
        Some(format!(
            "warning: no impact of {} can qualify: {n} are {why} ({depth_of_field_mm:.2} mm; see camera.depth_of_field_mm, feeder.spread_along_mm)",
            self.impacts
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_shares_and_the_warning() {
        let mut t = Tally::new(0.5);
        t.add(true, "", 0.1, 0.2);
        t.add(true, "area_cv;aspect_cv", 0.1, 0.4);
        t.add(true, "area_cv;short_after", 0.6, 0.9);
        t.add(false, "not_in_view", 0.0, 0.0);
        assert_eq!((t.impacts, t.in_view, t.qualified), (4, 3, 1));
        t.add_screened(false, false);
        t.add_screened(true, false);
        assert!(
            t.describe().contains("1 flights not rendered"),
            "{}",
            t.describe()
        );
        assert_eq!(t.reasons["area_cv"], 2);
        assert_eq!(t.reasons["window"], 2);
        assert_eq!(t.reasons["depth_of_field"], 1);
        assert_eq!(t.reasons["blur"], 1);
        assert_eq!(t.shares(), (0.25, 1.0 / 3.0));
        assert!(t.warning().is_none());
        assert!(t.describe().contains("qualified 1 of 4 impacts (25.0 %)"));
        let mut none = Tally::new(0.1);
        none.add(true, "area_cv", 0.3, 0.4);
        none.add(true, "area_cv;pre_rotation", 0.0, 0.4);
        let w = none.warning().unwrap();
        assert!(w.contains("dominant reason is area_cv (2 impacts"), "{w}");
    }

    /// cv(area) and cv(aspect) of a sharp, still ellipse of `area_px` and `aspect` at 75 random
    /// sub-pixel positions: pixels more than half covered (8 x 8 samples each), the analyser's
    /// own binary moments (Eq. 4-10). Medians over 12 orientations.
    fn quantisation_cvs(area_px: f64, aspect: f64) -> (f64, f64) {
        use rand::RngExt;
        use rebound_shared::{Blob, RawMoments};
        let b = (area_px / (std::f64::consts::PI * aspect)).sqrt();
        let a = aspect * b;
        let n = a.ceil() as i64 + 2;
        let mut rng = rand_pcg::Pcg64::new(17, 0);
        let cv = |v: &[f64]| {
            let m = v.iter().sum::<f64>() / v.len() as f64;
            (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt() / m
        };
        let (mut cv_area, mut cv_aspect) = (Vec::new(), Vec::new());
        for k in 0..12 {
            let (s, c) = (f64::from(k) * std::f64::consts::PI / 12.0).sin_cos();
            let (mut areas, mut aspects) = (Vec::new(), Vec::new());
            for _ in 0..75 {
                let (cx, cy) = (rng.random::<f64>(), rng.random::<f64>());
                let mut m = RawMoments::default();
                for py in -n..n {
                    for px in -n..n {
                        let mut inside = 0;
                        for j in 0..8 {
                            let y = py as f64 + (f64::from(j) + 0.5) / 8.0 - cy;
                            for i in 0..8 {
                                let x = px as f64 + (f64::from(i) + 0.5) / 8.0 - cx;
                                let (u, v) = (x * c + y * s, -x * s + y * c);
                                inside += u32::from((u / a).powi(2) + (v / b).powi(2) <= 1.0);
                            }
                        }
                        if inside > 32 {
                            m.add_pixel((px + n) as u64, (py + n) as u64);
                        }
                    }
                }
                let f = Blob {
                    moments: m,
                    ..Blob::default()
                }
                .features();
                areas.push(f64::from(f.area));
                aspects.push(f64::from(f.aspect()));
            }
            cv_area.push(cv(&areas));
            cv_aspect.push(cv(&aspects));
        }
        let median = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        (median(&mut cv_area), median(&mut cv_aspect))
    }

    /// Why P2 rarely qualifies: at 28.4 px/mm its silhouette (Figure 3's 150 x 98 um) is a 9 px
    /// blob whose pixels alone, sharp, still and without noise, give cv(aspect) above the 10 %
    /// limit; the seed's qualified sample particle (53 px) gets about the paper's 3 %.
    #[test]
    fn a_p2_sized_blob_fails_cv_aspect_on_its_pixels_alone() {
        let t = crate::particle::builtin::target("P2").unwrap();
        let px_per_um = JIANG2019.scale_px_per_mm * 1e-3;
        let area = std::f64::consts::PI / 4.0 * t.major_um * t.minor_um * px_per_um * px_per_um;
        assert!((area - 9.3).abs() < 0.1, "{area}");
        let (_, cv_aspect) = quantisation_cvs(area, t.aspect);
        assert!(cv_aspect > 0.10, "P2: cv(aspect) {cv_aspect}");
        let (cv_area, cv_aspect) = quantisation_cvs(53.07, 1.38);
        assert!(
            cv_area < 0.05 && cv_aspect < 0.05,
            "53 px: {cv_area} {cv_aspect}"
        );
    }
}
