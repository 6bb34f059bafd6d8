//! Per-track impact analysis (Section 2.4 of the seed), streaming, with a bounded ring per track.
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

/// Impact analysis settings ([`ImpactConfig::seed`] gives the seed's).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ImpactConfig {
    /// Velocity segments averaged/fitted before and after (seed: 25).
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
    /// cv limits as fractions in 1/65536 (seed: 0.10).
    pub area_cv_max_q16: u32,
    pub aspect_cv_max_q16: u32,
    /// Largest |net rotation rate| before impact, 1/256 mdeg per frame.
    pub pre_spin_max_q8: u32,
}

impl ImpactConfig {
    /// Seed values; `pre_spin_max` = 3.6 deg/frame = 50 rev/s at 5000 fps.
    pub const fn seed() -> Self {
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
        Self::seed()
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
                    slot: slot as u8,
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
#[path = "../../unit_tests/impact.rs"]
mod tests;
