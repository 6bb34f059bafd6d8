//! Derived values of an impact (Eq. 13, 14, 16) and the qualification by cv (Section 2.3.2).
//!
//! Integer arithmetic except the two arctangents of Eq. 16 (`libm`, once per impact).

use super::ImpactConfig;
use super::window::{AMBIGUOUS, BORDER, VelError, WindowSums};
use crate::record::{Estimator, ImpactRecord, RATIO_UNDEFINED, Reject, Velocities};

/// Running sums of area and aspect ratio over a track (no stored samples).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CvSums {
    n: u32,
    area: u64,
    area_sq: u64,
    aspect: u64,
    aspect_sq: u64,
}

impl CvSums {
    pub const fn new() -> Self {
        Self {
            n: 0,
            area: 0,
            area_sq: 0,
            aspect: 0,
            aspect_sq: 0,
        }
    }

    pub fn add(&mut self, area: u32, aspect_q16: u32) {
        let (a, r) = (u64::from(area), u64::from(aspect_q16));
        self.n = self.n.saturating_add(1);
        self.area = self.area.saturating_add(a);
        self.area_sq = self.area_sq.saturating_add(a * a);
        self.aspect = self.aspect.saturating_add(r);
        self.aspect_sq = self.aspect_sq.saturating_add(r * r);
    }

    pub fn samples(&self) -> u32 {
        self.n
    }
}

/// Sample cv (std with n - 1 over the mean) in 1/65536; None below two samples or a zero mean.
pub fn cv_q16(n: u32, sum: u64, sum_sq: u64) -> Option<u32> {
    if n < 2 || sum == 0 {
        return None;
    }
    let (n, s, q) = (u128::from(n), u128::from(sum), u128::from(sum_sq));
    // cv = sqrt((n q - s^2) n / (n - 1)) / s.
    let var = (n * q).saturating_sub(s * s).saturating_mul(n) / (n - 1);
    let cv = var.saturating_mul(1 << 32).isqrt() / s;
    Some(cv.min(u128::from(RATIO_UNDEFINED - 1)) as u32)
}

fn magnitude(x: i32, y: i32) -> u64 {
    let (x, y) = (i128::from(x), i128::from(y));
    (x * x + y * y).isqrt() as u64
}

/// a / b in 1/65536, `RATIO_UNDEFINED` when b is zero.
fn ratio_q16(a: u64, b: u64) -> u32 {
    if b == 0 {
        return RATIO_UNDEFINED;
    }
    (u128::from(a) * 65536 / u128::from(b)).min(u128::from(RATIO_UNDEFINED - 1)) as u32
}

/// Eq. 16: arctan(|vt| / |vn|) in milli-degrees (0..=90000).
fn incidence_mdeg(vt: i32, vn: i32) -> i32 {
    let a = libm::atan2(f64::from(vt.unsigned_abs()), f64::from(vn.unsigned_abs()));
    libm::round(a.to_degrees() * 1000.0) as i32
}

fn vel_reject(e: VelError) -> u16 {
    match e {
        VelError::Gap => Reject::GAP,
        VelError::Singular => Reject::DEGENERATE,
    }
}

fn flag_rejects(w: &WindowSums) -> u16 {
    let mut r = 0;
    if w.flags & BORDER != 0 {
        r |= Reject::BORDER;
    }
    if w.flags & AMBIGUOUS != 0 {
        r |= Reject::AMBIGUOUS;
    }
    r
}

/// The record as far as the window before impact tells.
pub fn start_record(
    track: u32,
    impact_frame: u32,
    cfg: &ImpactConfig,
    substrate_y_q8: i32,
    pre: &WindowSums,
    mut reject: u16,
) -> ImpactRecord {
    let mean = pre.mean_velocity();
    let fit = pre.fit_velocity();
    let chosen = match cfg.estimator {
        Estimator::WindowMean => mean,
        Estimator::Fit => fit,
    };
    if let Err(e) = chosen {
        reject |= vel_reject(e);
    }
    reject |= flag_rejects(pre);
    let (m, f) = (mean.unwrap_or_default(), fit.unwrap_or_default());
    ImpactRecord {
        track,
        impact_frame,
        estimator: cfg.estimator,
        window: cfg.window,
        guard: cfg.guard,
        reject: Reject(reject),
        substrate_y_q8,
        mean: Velocities {
            v1x_q16: m.0,
            v1y_q16: m.1,
            ..Velocities::default()
        },
        fit: Velocities {
            v1x_q16: f.0,
            v1y_q16: f.1,
            ..Velocities::default()
        },
        spin_pre_abs_q8: pre.spin_abs_q8(),
        spin_pre_net_q8: pre.spin_net_q8(),
        fit_points: pre.points().min(0xffff),
        ..ImpactRecord::default()
    }
}

/// Add the window after impact and the derived values of the chosen estimator.
pub fn finish_record(mut rec: ImpactRecord, post: &WindowSums, cfg: &ImpactConfig) -> ImpactRecord {
    let mean = post.mean_velocity();
    let fit = post.fit_velocity();
    let chosen = match cfg.estimator {
        Estimator::WindowMean => mean,
        Estimator::Fit => fit,
    };
    if let Err(e) = chosen {
        rec.reject.0 |= vel_reject(e);
    }
    rec.reject.0 |= flag_rejects(post);
    let (m, f) = (mean.unwrap_or_default(), fit.unwrap_or_default());
    (rec.mean.v2x_q16, rec.mean.v2y_q16) = m;
    (rec.fit.v2x_q16, rec.fit.v2y_q16) = f;
    rec.omega2_q8 = post.spin_abs_q8();
    rec.fit_points |= post.points().min(0xffff) << 16;
    let v = *super::chosen(&rec);
    let v1 = magnitude(v.v1x_q16, v.v1y_q16);
    let v2 = magnitude(v.v2x_q16, v.v2y_q16);
    let n = |q: i32| u64::from(q.unsigned_abs());
    if chosen.is_ok() {
        rec.e_q16 = ratio_q16(v2, v1);
        rec.en_q16 = ratio_q16(n(v.v2y_q16), n(v.v1y_q16));
        rec.et_q16 = ratio_q16(n(v.v2x_q16), n(v.v1x_q16));
    } else {
        // No velocity after impact: a ratio of 0 would read as a dead stop.
        (rec.e_q16, rec.en_q16, rec.et_q16) = (RATIO_UNDEFINED, RATIO_UNDEFINED, RATIO_UNDEFINED);
    }
    if v1 == 0 || v.v1y_q16 == 0 {
        rec.reject.0 |= Reject::DEGENERATE;
    }
    rec.theta1_mdeg = incidence_mdeg(v.v1x_q16, v.v1y_q16);
    rec.theta2_mdeg = incidence_mdeg(v.v2x_q16, v.v2y_q16);
    rec.dtheta_mdeg = (rec.theta2_mdeg - rec.theta1_mdeg).abs();
    rec
}

/// Fill the cv fields from the track's sums and set or clear the cv rejections.
pub fn qualify(rec: &mut ImpactRecord, cv: &CvSums, cfg: &ImpactConfig) {
    let area_cv = cv_q16(cv.n, cv.area, cv.area_sq);
    let aspect_cv = cv_q16(cv.n, cv.aspect, cv.aspect_sq);
    rec.area_cv_q16 = area_cv.unwrap_or(RATIO_UNDEFINED);
    rec.aspect_cv_q16 = aspect_cv.unwrap_or(RATIO_UNDEFINED);
    rec.samples = cv.n;
    let mean = |s: u64, scale: u64| {
        if cv.n == 0 {
            0
        } else {
            (u128::from(s) * u128::from(scale) / u128::from(cv.n)).min(u128::from(u32::MAX)) as u32
        }
    };
    rec.area_mean_q8 = mean(cv.area, 256);
    rec.aspect_mean_q16 = mean(cv.aspect, 1);
    rec.reject.0 &= !(Reject::AREA_CV | Reject::ASPECT_CV);
    if area_cv.is_none_or(|c| c >= cfg.area_cv_max_q16) {
        rec.reject.0 |= Reject::AREA_CV;
    }
    if aspect_cv.is_none_or(|c| c >= cfg.aspect_cv_max_q16) {
        rec.reject.0 |= Reject::ASPECT_CV;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cv_matches_the_sample_formula() {
        let xs = [50u32, 53, 55, 52, 56, 51];
        let mut s = CvSums::new();
        for &x in &xs {
            s.add(x, 65536);
        }
        let n = xs.len() as f64;
        let mean = xs.iter().map(|&x| f64::from(x)).sum::<f64>() / n;
        let var = xs
            .iter()
            .map(|&x| (f64::from(x) - mean).powi(2))
            .sum::<f64>()
            / (n - 1.0);
        let want = var.sqrt() / mean;
        let got = f64::from(cv_q16(s.n, s.area, s.area_sq).unwrap()) / 65536.0;
        assert!((got - want).abs() < 1e-4, "{got} {want}");
        assert_eq!(cv_q16(s.n, s.aspect, s.aspect_sq), Some(0));
        assert_eq!(cv_q16(1, 5, 25), None);
    }

    #[test]
    fn angles_and_ratios() {
        assert_eq!(incidence_mdeg(1, 1), 45_000);
        assert_eq!(incidence_mdeg(0, -5), 0);
        assert_eq!(ratio_q16(1, 2), 32768);
        assert_eq!(ratio_q16(1, 0), RATIO_UNDEFINED);
    }
}
