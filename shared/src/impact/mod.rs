//! Per-track impact analysis (Section 2.4 of the paper), streaming, with a bounded ring per track.
//!
//! * Impact frame: the frame of largest y (lowest in the image) of a fall of at least `fall_min`
//!   followed by a rise of at least `rise_min`. Under gravity a falling particle only turns upward
//!   by a collision, so this is a collision with the substrate or with another particle.
//! * Substrate: a fixed line, or (`Substrate::Auto`) the lowest turning point seen so far over all
//!   tracks. A turning point more than `substrate_tolerance` above the line is rejected as
//!   `ABOVE_SUBSTRATE` (a collision in the air). In `Auto` mode an air collision that comes before
//!   any substrate impact passes, so give the line when the first impacts matter.
//! * Windows: `window` velocity segments before and after; the `guard` segments next to the impact
//!   frame on each side are left out (guard 1 drops just the two segments touching it). Before:
//!   positions at t = -guard-window ..= -guard; after: t = guard ..= guard+window (t in frames
//!   from the impact frame).
//! * Velocities by both estimators of [`window`] (mean and fit); `estimator` picks the one the
//!   derived values (e, en, et, theta, dtheta; Eq. 13-14, 16) use. Both are in the record.
//! * Spin: omega2 = mean |Eq. 15| over the window after impact.
//! * Qualification: cv(area) and cv(aspect) over the whole track (running sums of the points not
//!   touching the border) below their limits, and no rotation before impact: the NET rotation rate
//!   over the window before impact (unwrapped orientation change / frames) at most
//!   `pre_spin_max`. The net rate is used, not the mean |Eq. 15|, because orientation jitter of
//!   small blobs (3-7 px: ~100 rev/s of |Eq. 15|) averages out of a net change (to ~2 sigma /
//!   window) while a real spin accumulates. The mean |Eq. 15| before impact is reported as well.
//!
//! An impact's record is emitted when its track ends (so cv covers the whole track), or when the
//! same track impacts again (cv up to then).

pub mod derive;
mod slot;
pub mod window;

use crate::blob::BlobFlags;
use crate::record::{Estimator, ImpactRecord, Reject, Velocities};
use crate::track::TrackEvent;
use slot::{Active, Phase, Slot};
use window::{AMBIGUOUS, BORDER, Entry, MEASURED, WindowSums};

/// Frames of history kept per track: the window before impact plus the guard plus the frames it
/// takes to see the rise (`window + guard + 1 + detection delay`).
pub const RING: usize = 32;

/// Where the substrate is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Substrate {
    /// The lowest turning point seen so far.
    Auto,
    /// A horizontal line at image y (1/256 px).
    Line { y_q8: i32 },
}

/// Impact analysis settings ([`ImpactConfig::jiang2019`] gives the paper's).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ImpactConfig {
    /// Velocity segments averaged/fitted before and after (the paper's: 25).
    pub window: u8,
    /// Segments left out next to the impact frame on each side (>= 1).
    pub guard: u8,
    pub estimator: Estimator,
    pub substrate: Substrate,
    pub substrate_tolerance_q8: u32,
    /// Rise after the lowest point that confirms an impact (1/256 px).
    pub rise_min_q8: u32,
    /// Fall before the lowest point needed for an impact (1/256 px).
    pub fall_min_q8: u32,
    /// cv limits as fractions in 1/65536 (the paper's: 0.10).
    pub area_cv_max_q16: u32,
    pub aspect_cv_max_q16: u32,
    /// Largest |net rotation rate| before impact, 1/256 mdeg per frame.
    pub pre_spin_max_q8: u32,
}

impl ImpactConfig {
    /// The paper's values; `pre_spin_max` = 3.6 deg/frame = 50 rev/s at 5000 fps.
    pub const fn jiang2019() -> Self {
        Self {
            window: 25,
            guard: 1,
            estimator: Estimator::WindowMean,
            substrate: Substrate::Auto,
            substrate_tolerance_q8: 8 * 256,
            rise_min_q8: 256,
            fall_min_q8: 8 * 256,
            area_cv_max_q16: 6554,
            aspect_cv_max_q16: 6554,
            pre_spin_max_q8: 3600 * 256,
        }
    }

    /// Check that the window before impact fits the ring.
    pub fn validate(&self) -> Result<(), ImpactConfigError> {
        if self.window < 2 {
            return Err(ImpactConfigError::WindowTooShort);
        }
        if self.guard < 1 {
            return Err(ImpactConfigError::GuardZero);
        }
        if usize::from(self.window) + usize::from(self.guard) + 2 > RING {
            return Err(ImpactConfigError::WindowTooLong);
        }
        Ok(())
    }
}

impl Default for ImpactConfig {
    fn default() -> Self {
        Self::jiang2019()
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum ImpactConfigError {
    WindowTooShort,
    GuardZero,
    /// `window + guard + 2` exceeds [`RING`].
    WindowTooLong,
}

impl core::fmt::Display for ImpactConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::WindowTooShort => {
                f.write_str("the impact window is below 2 segments; it must be at least 2")
            }
            Self::GuardZero => f.write_str("the impact guard is 0 segments; it must be at least 1"),
            Self::WindowTooLong => write!(
                f,
                "the impact window plus guard exceeds the per-track ring: window + guard must be \
                 at most {}",
                RING - 2
            ),
        }
    }
}

impl core::error::Error for ImpactConfigError {}

/// Impact analysis of up to `T` tracks (slot numbers as the tracker gives them).
#[derive(Debug)]
pub struct ImpactAnalyser<const T: usize> {
    cfg: ImpactConfig,
    slots: [Option<Slot>; T],
    substrate_y_q8: Option<i32>,
}

impl<const T: usize> ImpactAnalyser<T> {
    pub fn new(cfg: ImpactConfig) -> Result<Self, ImpactConfigError> {
        cfg.validate()?;
        Ok(Self {
            cfg,
            slots: [None; T],
            substrate_y_q8: match cfg.substrate {
                Substrate::Auto => None,
                Substrate::Line { y_q8 } => Some(y_q8),
            },
        })
    }

    pub fn config(&self) -> &ImpactConfig {
        &self.cfg
    }

    /// The substrate line in use (None in `Auto` mode before the first turning point).
    pub fn substrate_y_q8(&self) -> Option<i32> {
        self.substrate_y_q8
    }

    /// Feed one tracker event; impact records that are complete go to `sink`. Returns how many.
    pub fn on_event(&mut self, ev: &TrackEvent, sink: &mut impl FnMut(&ImpactRecord)) -> u16 {
        match *ev {
            TrackEvent::Born { slot, id } => {
                if let Some(s) = self.slots.get_mut(usize::from(slot)) {
                    *s = Some(Slot::new(id));
                }
                0
            }
            TrackEvent::Point {
                slot,
                frame,
                obs,
                ambiguous,
                ..
            } => {
                let border =
                    obs.flags.touches_border() || obs.flags.contains(BlobFlags::INCOMPLETE);
                let flags = MEASURED
                    | if border { BORDER } else { 0 }
                    | if ambiguous { AMBIGUOUS } else { 0 };
                let f = &obs.features;
                let e = Entry::new(f.cx_q8, f.cy_q8, f.orientation_mdeg, flags);
                let Some(Some(s)) = self.slots.get_mut(usize::from(slot)) else {
                    return 0;
                };
                if !border {
                    s.cv.add(f.area, f.aspect_q16);
                }
                let first = s.len == 0;
                s.push(frame, e);
                self.after_point(usize::from(slot), frame, f.cy_q8, first, sink)
            }
            TrackEvent::Coast { slot, frame, .. } => {
                let Some(Some(s)) = self.slots.get_mut(usize::from(slot)) else {
                    return 0;
                };
                s.push(frame, Entry::missing());
                self.advance_post(usize::from(slot), frame);
                0
            }
            TrackEvent::Died { slot, .. } => {
                let Some(s) = self.slots.get_mut(usize::from(slot)).and_then(Option::take) else {
                    return 0;
                };
                match close(&self.cfg, &s) {
                    Some(rec) => {
                        sink(&rec);
                        1
                    }
                    None => 0,
                }
            }
        }
    }

    fn after_point(
        &mut self,
        slot: usize,
        frame: u32,
        y: i32,
        first: bool,
        sink: &mut impl FnMut(&ImpactRecord),
    ) -> u16 {
        self.advance_post(slot, frame);
        let mut n = 0;
        let cfg = self.cfg;
        let Some(Some(s)) = self.slots.get_mut(slot) else {
            return n;
        };
        if first {
            (s.top_y, s.low_y, s.low_frame) = (y, y, frame);
            return n;
        }
        if y > s.low_y {
            (s.low_y, s.low_frame) = (y, frame);
            return n;
        }
        if i64::from(s.low_y) - i64::from(y) < i64::from(cfg.rise_min_q8) {
            return n;
        }
        let impact = i64::from(s.low_y) - i64::from(s.top_y) >= i64::from(cfg.fall_min_q8);
        let (low_y, low_frame) = (s.low_y, s.low_frame);
        (s.top_y, s.low_y, s.low_frame) = (y, y, frame);
        if impact {
            n += self.start_impact(slot, low_frame, low_y, sink);
        }
        n
    }

    /// A turning point at `k` was confirmed: close what the slot had, measure the window before.
    fn start_impact(
        &mut self,
        slot: usize,
        k: u32,
        low_y: i32,
        sink: &mut impl FnMut(&ImpactRecord),
    ) -> u16 {
        let substrate = match (self.cfg.substrate, self.substrate_y_q8) {
            (Substrate::Auto, Some(y)) => y.max(low_y),
            (Substrate::Auto, None) => low_y,
            (Substrate::Line { y_q8 }, _) => y_q8,
        };
        self.substrate_y_q8 = Some(substrate);
        let cfg = self.cfg;
        let Some(Some(s)) = self.slots.get_mut(slot) else {
            return 0;
        };
        let mut n = 0;
        if let Some(rec) = close(&cfg, s) {
            sink(&rec);
            n += 1;
        }
        let (w, g) = (i32::from(cfg.window), i32::from(cfg.guard));
        let mut pre = WindowSums::new(-g - w, -g);
        let mut reject = 0u16;
        for t in -g - w..=-g {
            match k.checked_add_signed(t).and_then(|f| s.at(f)) {
                Some(e) => pre.add(t, &e),
                None => reject |= Reject::SHORT_BEFORE,
            }
        }
        if i64::from(low_y) + i64::from(cfg.substrate_tolerance_q8) < i64::from(substrate) {
            reject |= Reject::ABOVE_SUBSTRATE;
        }
        if i64::from(pre.spin_net_q8().unsigned_abs()) > i64::from(cfg.pre_spin_max_q8) {
            reject |= Reject::PRE_ROTATION;
        }
        let rec = derive::start_record(s.id, k, &cfg, substrate, &pre, reject);
        let mut post = WindowSums::new(g, g + w);
        for t in g..=g + w {
            if let Some(e) = k.checked_add_signed(t).and_then(|f| s.at(f)) {
                post.add(t, &e);
            }
        }
        let a = Active { rec, post };
        let last_t = i64::from(s.last_frame) - i64::from(k);
        s.phase = if last_t >= i64::from(g + w) {
            Phase::Pending(finish(&cfg, &a, &s.cv))
        } else {
            Phase::Active(a)
        };
        n
    }

    /// Add the newest frame to an active window after impact; close the window when complete.
    fn advance_post(&mut self, slot: usize, frame: u32) {
        let cfg = self.cfg;
        let Some(Some(s)) = self.slots.get_mut(slot) else {
            return;
        };
        let Phase::Active(mut a) = s.phase else {
            return;
        };
        let t = i64::from(frame) - i64::from(a.rec.impact_frame);
        let t = t.clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32;
        if let Some(e) = s.at(frame) {
            a.post.add(t, &e);
        }
        s.phase = if a.post.complete(t) {
            Phase::Pending(finish(&cfg, &a, &s.cv))
        } else {
            Phase::Active(a)
        };
    }

    /// End of the sequence: every pending or active impact is emitted.
    pub fn finish(&mut self, sink: &mut impl FnMut(&ImpactRecord)) -> u16 {
        let mut n = 0u16;
        for slot in 0..T {
            let id = self.slots.get(slot).and_then(|s| s.map(|s| s.id));
            if let Some(id) = id {
                let ev = TrackEvent::Died {
                    slot: slot as u16,
                    id,
                    last_frame: 0,
                };
                n = n.saturating_add(self.on_event(&ev, sink));
            }
        }
        n
    }
}

/// Close the window after impact: velocities after, derived values, qualification so far.
fn finish(cfg: &ImpactConfig, a: &Active, cv: &derive::CvSums) -> ImpactRecord {
    let mut rec = derive::finish_record(a.rec, &a.post, cfg);
    derive::qualify(&mut rec, cv, cfg);
    rec
}

/// The record of a slot's open impact, if any, with the final qualification.
fn close(cfg: &ImpactConfig, s: &Slot) -> Option<ImpactRecord> {
    match s.phase {
        Phase::Idle => None,
        Phase::Active(a) => {
            let mut rec = finish(cfg, &a, &s.cv);
            rec.reject.0 |= Reject::SHORT_AFTER;
            Some(rec)
        }
        Phase::Pending(mut rec) => {
            derive::qualify(&mut rec, &s.cv, cfg);
            Some(rec)
        }
    }
}

/// Velocities of the chosen estimator.
pub fn chosen(rec: &ImpactRecord) -> &Velocities {
    match rec.estimator {
        Estimator::WindowMean => &rec.mean,
        Estimator::Fit => &rec.fit,
    }
}

#[cfg(test)]
mod tests {
    //! Synthetic trajectories with known impact and rebound through tracker + impact analysis.

    use std::vec::Vec;

    use super::*;
    use crate::blob::BlobFeatures;
    use crate::record::RATIO_UNDEFINED;
    use crate::track::{Observation, Tracker, TrackerConfig};

    const G: f64 = 730.0 / 65536.0;

    /// A particle's motion in frames (continuous time `s` = frame - contact time).
    #[derive(Clone, Copy)]
    struct Motion {
        contact: f64,
        x_s: f64,
        y_s: f64,
        v1: (f64, f64),
        v2: (f64, f64),
        /// Drag time constant after impact in frames (None: gravity only).
        drag: Option<f64>,
        spin_pre_deg: f64,
        spin_post_deg: f64,
    }

    impl Motion {
        fn pos(&self, frame: f64) -> (f64, f64) {
            let s = frame - self.contact;
            if s <= 0.0 {
                (
                    self.x_s + self.v1.0 * s,
                    self.y_s + self.v1.1 * s + 0.5 * G * s * s,
                )
            } else if let Some(td) = self.drag {
                let f = td * (1.0 - (-s / td).exp());
                (
                    self.x_s + self.v2.0 * f,
                    self.y_s + self.v2.1 * f + 0.5 * G * s * s,
                )
            } else {
                (
                    self.x_s + self.v2.0 * s,
                    self.y_s + self.v2.1 * s + 0.5 * G * s * s,
                )
            }
        }
        fn orientation_mdeg(&self, frame: f64) -> i32 {
            let s = frame - self.contact;
            let deg = 20.0
                + if s <= 0.0 {
                    self.spin_pre_deg * s
                } else {
                    self.spin_post_deg * s
                };
            let wrapped = (deg + 90.0).rem_euclid(180.0) - 90.0;
            (wrapped * 1000.0).round() as i32
        }
    }

    fn blob(x: f64, y: f64, area: u32, orientation_mdeg: i32) -> Observation {
        Observation {
            features: BlobFeatures {
                area,
                cx_q8: (x * 256.0).round() as i32,
                cy_q8: (y * 256.0).round() as i32,
                major_q8: 5 * 256,
                minor_q8: 3 * 256,
                orientation_mdeg,
                aspect_q16: 65536 * 138 / 100,
            },
            flags: crate::blob::BlobFlags::default(),
        }
    }

    fn paper_motion() -> Motion {
        // v1 = 0.64 m/s ~ 3.6 px/frame down with a little drift; en 0.42, some tangential gain.
        Motion {
            contact: 60.3,
            x_s: 150.0,
            y_s: 330.0,
            v1: (0.2, 3.6),
            v2: (0.9, -1.5),
            drag: None,
            spin_pre_deg: 0.0,
            spin_post_deg: 18.0, // 250 rev/s at 5000 fps
        }
    }

    fn frames_of(m: &Motion, n: u32, area: impl Fn(u32) -> u32) -> Vec<Vec<Observation>> {
        (0..n)
            .map(|k| {
                let (x, y) = m.pos(f64::from(k));
                if (0.0..383.0).contains(&y) {
                    std::vec![blob(x, y, area(k), m.orientation_mdeg(f64::from(k)))]
                } else {
                    Vec::new()
                }
            })
            .collect()
    }

    fn analyse(frames: &[Vec<Observation>], cfg: ImpactConfig) -> (Vec<ImpactRecord>, u32) {
        let mut tr = Tracker::<8>::new(TrackerConfig::jiang2019());
        let mut ia = ImpactAnalyser::<8>::new(cfg).unwrap();
        let mut out = Vec::new();
        let mut ids = std::collections::BTreeSet::new();
        for (k, blobs) in frames.iter().enumerate() {
            tr.step(k as u32, blobs, &mut |e| {
                if let TrackEvent::Born { id, .. } = e {
                    ids.insert(id);
                }
                ia.on_event(&e, &mut |r| out.push(*r));
            });
        }
        tr.finish(&mut |e| {
            ia.on_event(&e, &mut |r| out.push(*r));
        });
        ia.finish(&mut |r| out.push(*r));
        (out, ids.len() as u32)
    }

    /// What an estimator should give on the exact (unrounded) positions: mean or quadratic fit.
    fn reference(m: &Motion, k: u32, cfg: &ImpactConfig) -> [(f64, f64); 2] {
        let (w, g) = (i32::from(cfg.window), i32::from(cfg.guard));
        let win = |a: i32, b: i32| -> (f64, f64) {
            let p = |t: i32| m.pos(f64::from(k as i32 + t));
            match cfg.estimator {
                Estimator::WindowMean => {
                    let (p0, p1) = (p(a), p(b));
                    ((p1.0 - p0.0) / f64::from(w), (p1.1 - p0.1) / f64::from(w))
                }
                Estimator::Fit => (fit_b(a, b, |t| p(t).0), fit_b(a, b, |t| p(t).1)),
            }
        };
        [win(-g - w, -g), win(g, g + w)]
    }

    #[allow(clippy::needless_range_loop)] // a 3x4 matrix, clearer with indices
    /// Slope at t = 0 of the least-squares quadratic through (t, f(t)), t = a..=b (f64 reference).
    fn fit_b(a: i32, b: i32, f: impl Fn(i32) -> f64) -> f64 {
        let mut m = [[0.0f64; 4]; 3];
        for t in a..=b {
            let (t, y) = (f64::from(t), f(t));
            let row = [1.0, t, t * t];
            for i in 0..3 {
                for j in 0..3 {
                    m[i][j] += row[i] * row[j];
                }
                m[i][3] += row[i] * y;
            }
        }
        // Gauss-Jordan.
        for c in 0..3 {
            let p = m[c][c];
            for j in 0..4 {
                m[c][j] /= p;
            }
            for r in 0..3 {
                if r != c {
                    let f = m[r][c];
                    for j in 0..4 {
                        m[r][j] -= f * m[c][j];
                    }
                }
            }
        }
        m[1][3]
    }

    fn ratio(q: u32) -> f64 {
        f64::from(q) / 65536.0
    }

    fn check_against_reference(m: &Motion, estimator: Estimator) -> ImpactRecord {
        let cfg = ImpactConfig {
            estimator,
            ..ImpactConfig::jiang2019()
        };
        let frames = frames_of(m, 130, |_| 53);
        let (recs, tracks) = analyse(&frames, cfg);
        assert_eq!(tracks, 1, "one track through the impact");
        assert_eq!(recs.len(), 1, "{recs:?}");
        let r = recs[0];
        // The impact frame is the sampled frame of largest y.
        let k = (0..130u32)
            .max_by(|&a, &b| m.pos(f64::from(a)).1.total_cmp(&m.pos(f64::from(b)).1))
            .unwrap();
        assert_eq!(r.impact_frame, k);
        let [v1, v2] = reference(m, k, &cfg);
        let e = v2.0.hypot(v2.1) / v1.0.hypot(v1.1);
        let en = v2.1.abs() / v1.1.abs();
        assert!(
            (ratio(r.e_q16) - e).abs() < 0.01,
            "e {} vs {e}",
            ratio(r.e_q16)
        );
        assert!(
            (ratio(r.en_q16) - en).abs() < 0.01,
            "en {} vs {en}",
            ratio(r.en_q16)
        );
        let theta2 = (v2.0.abs() / v2.1.abs()).atan().to_degrees();
        assert!((f64::from(r.theta2_mdeg) / 1000.0 - theta2).abs() < 0.5);
        r
    }

    #[test]
    fn impact_with_known_e_and_spin_both_estimators() {
        let m = paper_motion();
        let mean = check_against_reference(&m, Estimator::WindowMean);
        let fit = check_against_reference(&m, Estimator::Fit);
        assert!(mean.reject.is_qualified(), "{:?}", mean.reject);
        assert!(fit.reject.is_qualified());
        // Gravity only: the fit gives the velocities at the impact frame (true e within rounding).
        let true_e = (0.9f64.hypot(1.5 - 0.3 * G)) / (0.2f64.hypot(3.6 - 0.3 * G));
        assert!(
            (ratio(fit.e_q16) - true_e).abs() < 0.005,
            "{}",
            ratio(fit.e_q16)
        );
        // Spin after impact 18 deg/frame = 250 rev/s; none before.
        let rev_s = f64::from(fit.omega2_q8) / 256.0 / 1000.0 * 5000.0 / 360.0;
        assert!((rev_s - 250.0).abs() < 1.0, "{rev_s}");
        assert_eq!(fit.spin_pre_net_q8, 0);
        assert_eq!(fit.area_cv_q16, 0);
        assert!(fit.samples > 100);
        // Both estimators are in every record.
        assert_eq!(mean.fit, fit.fit);
        assert_eq!(mean.mean, fit.mean);
    }

    #[test]
    fn drag_after_impact_makes_the_mean_read_low_and_the_fit_recovers() {
        let m = Motion {
            drag: Some(30.0),
            ..paper_motion()
        };
        let mean = check_against_reference(&m, Estimator::WindowMean);
        let fit = check_against_reference(&m, Estimator::Fit);
        let true_en = (1.5 - 0.3 * G) / (3.6 + 0.3 * G);
        let (en_mean, en_fit) = (ratio(mean.en_q16), ratio(fit.en_q16));
        assert!(en_mean < 0.9 * true_en, "{en_mean} {true_en}");
        assert!(
            (en_fit - true_en).abs() < (en_mean - true_en).abs() / 3.0,
            "{en_fit} {true_en}"
        );
    }

    #[test]
    fn out_of_focus_rotation_before_and_short_tracks_are_rejected_with_reasons() {
        let cfg = ImpactConfig::jiang2019();
        // Area drifting from 40 to 80 px (out-of-plane motion).
        let m = paper_motion();
        let (r, _) = analyse(&frames_of(&m, 130, |k| 40 + k * 40 / 130), cfg);
        assert_eq!(r.len(), 1);
        assert!(r[0].reject.contains(Reject::AREA_CV) && !r[0].reject.contains(Reject::ASPECT_CV));
        // Spinning at 100 rev/s (7.2 deg/frame) before impact.
        let spin = Motion {
            spin_pre_deg: 7.2,
            ..paper_motion()
        };
        let (r, _) = analyse(&frames_of(&spin, 130, |_| 53), cfg);
        assert_eq!(r[0].reject, Reject(Reject::PRE_ROTATION));
        // Leaves the view 10 frames after impact.
        let mut frames = frames_of(&m, 130, |_| 53);
        for f in &mut frames[72..] {
            f.clear();
        }
        let (r, _) = analyse(&frames, cfg);
        assert_eq!(r.len(), 1);
        assert!(r[0].reject.contains(Reject::SHORT_AFTER));
        // The window after impact is incomplete, so it gives no velocity: e, en and et are
        // undefined, not 0 (which would read as a dead stop).
        assert!(!r[0].reject.is_qualified());
        assert_eq!([r[0].e_q16, r[0].en_q16, r[0].et_q16], [RATIO_UNDEFINED; 3]);
        // Born 10 frames before impact: not enough history.
        let mut frames = frames_of(&m, 130, |_| 53);
        for f in &mut frames[..50] {
            f.clear();
        }
        let (r, _) = analyse(&frames, cfg);
        assert_eq!(r.len(), 1);
        assert!(r[0].reject.contains(Reject::SHORT_BEFORE));
    }

    #[test]
    fn orientation_jitter_is_not_rotation() {
        // +-12 deg pseudo-random jitter on a non-spinning particle: |Eq. 15| is large, the net small.
        let m = Motion {
            spin_post_deg: 0.0,
            ..paper_motion()
        };
        let mut frames = frames_of(&m, 130, |_| 53);
        let mut state = 12345u32;
        for f in frames.iter_mut().flatten() {
            state = state.wrapping_mul(1_103_515_245).wrapping_add(12345);
            let j = i32::from((state >> 16) as u16 % 24_001) - 12_000;
            f.features.orientation_mdeg += j;
        }
        let (r, _) = analyse(&frames, ImpactConfig::jiang2019());
        let pre_abs_rev_s = f64::from(r[0].spin_pre_abs_q8) / 256e3 * 5000.0 / 360.0;
        assert!(pre_abs_rev_s > 60.0, "{pre_abs_rev_s}");
        assert!(r[0].reject.is_qualified(), "{:?}", r[0].reject);
    }

    #[test]
    fn fixed_substrate_line_rejects_a_turn_in_the_air() {
        let cfg = ImpactConfig {
            substrate: Substrate::Line { y_q8: 360 * 256 },
            ..ImpactConfig::jiang2019()
        };
        let (r, _) = analyse(&frames_of(&paper_motion(), 130, |_| 53), cfg);
        assert!(r[0].reject.contains(Reject::ABOVE_SUBSTRATE));
        assert_eq!(r[0].substrate_y_q8, 360 * 256);
        let bad = ImpactConfig {
            window: 40,
            ..ImpactConfig::jiang2019()
        };
        assert_eq!(
            ImpactAnalyser::<4>::new(bad).err(),
            Some(ImpactConfigError::WindowTooLong)
        );
        assert_ne!(r[0].et_q16, RATIO_UNDEFINED);
    }

    #[test]
    fn auto_substrate_rejects_a_later_turn_in_the_air() {
        // A impacts the substrate (y 330) at frame 60; B, to its right, turns 30 px higher at frame
        // 100 (a collision with something in the air) and is rejected; a third impact at the
        // substrate line passes.
        let a = paper_motion();
        let b = Motion {
            contact: 100.3,
            x_s: 250.0,
            y_s: 300.0,
            ..paper_motion()
        };
        let c = Motion {
            contact: 140.3,
            x_s: 50.0,
            y_s: 331.0,
            ..paper_motion()
        };
        let frames: Vec<Vec<Observation>> = (0..200u32)
            .map(|k| {
                let kf = f64::from(k);
                [a, b, c]
                    .iter()
                    .filter(|m| (kf - m.contact).abs() < 40.0)
                    .map(|m| {
                        let (x, y) = m.pos(kf);
                        blob(x, y, 53, m.orientation_mdeg(kf))
                    })
                    .collect()
            })
            .collect();
        let (mut r, _) = analyse(&frames, ImpactConfig::jiang2019());
        r.sort_by_key(|r| r.impact_frame);
        assert_eq!(r.len(), 3, "{r:?}");
        assert!(r[0].reject.is_qualified(), "{:?}", r[0].reject);
        assert_eq!(r[1].reject, Reject(Reject::ABOVE_SUBSTRATE));
        assert!(r[2].reject.is_qualified(), "{:?}", r[2].reject);
        // The line is the lowest sampled turning point (~1 px above the contact position).
        assert!(r[2].substrate_y_q8 >= 328 * 256);
    }

    #[test]
    fn a_particle_crossing_inside_the_window_makes_the_impact_ambiguous() {
        // B flies left to right 3 px beside A's path at frame 45, inside A's window before impact.
        let a = paper_motion();
        let frames: Vec<Vec<Observation>> = (0..130u32)
            .map(|k| {
                let kf = f64::from(k);
                let (ax, ay) = a.pos(kf);
                let mut v = std::vec![blob(ax, ay, 53, a.orientation_mdeg(kf))];
                let (bx, by) = (a.pos(45.0).0 + 3.0 + 2.5 * (kf - 45.0), a.pos(45.0).1);
                if (0.0..383.0).contains(&bx) {
                    v.push(blob(bx, by + 0.2 * (kf - 45.0), 53, 0));
                }
                v
            })
            .collect();
        let (r, tracks) = analyse(&frames, ImpactConfig::jiang2019());
        assert_eq!(tracks, 2);
        assert_eq!(r.len(), 1, "{r:?}");
        assert!(r[0].reject.contains(Reject::AMBIGUOUS), "{:?}", r[0].reject);
    }
}
