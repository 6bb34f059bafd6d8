//! The measurement lens: what the camera and the shared analyser would report of one simulated
//! impact.
//!
//! The DEM drop experiment starts touching the wall; the lens puts that start at (x, z) of the
//! view (focal plane by default), integrates the approach backwards in free flight with gravity
//! and drag (`Flyer::back_trace`) for `frames_before` frames, then flies the body forward through
//! the impact (the DEM contact again) and `frames_after` frames of rebound. Only a small window
//! that follows the particle is rendered (a region-of-interest readout): its size is the largest
//! silhouette of the flight plus a margin on every side, its position per frame centred on that
//! frame's silhouette and kept inside the sensor, with the very noise the full frame has at those
//! pixels. The window's rows stream through the shared analyser (`frames::HostAnalyser`, the
//! configuration of `analyse frames` with the substrate line known) with the window's sensor
//! position (`Analyser::begin_window`), so centroids, tracks and the substrate line are in sensor
//! pixels as in the full frame; the impact record nearest the touch is the measurement, or its
//! absence/rejection the reason.
//!
//! Speed: every exposure sample is projected once, for the window's size and for rendering, and
//! the frames after the analyser has emitted a record at the touching frame are not rendered
//! (the first record nearest the touch is picked, so later ones cannot change the result).

use nalgebra::UnitQuaternion;
use rebound_shared::analyser::AnalyserConfig;
use rebound_shared::record::{ImpactRecord, Record};
use rebound_shared::threshold::{Histogram, PolarityMode};

use super::optics::Prim;
use super::scenario::Camera;
use super::sensor::{Rect, Scratch, Sensor};
use super::thin_lens::Optics;
use crate::analysis::frames::{FramesOptions, HostAnalyser};
use crate::analysis::rows::{Units, collision_row, reject_reasons};
use crate::camera::ideal::observe;
use crate::collisions::CollisionRow;
use crate::dem::air::Air;
use crate::dem::body::RigidBody;
use crate::dem::drop::{ImpactStart, Impactor};
use crate::dem::flight::{Flyer, Pose};
use crate::dem::shape::ShapeGeometry;
use crate::experiment::JIANG2019;
use crate::image::FrameFormat;

#[derive(Clone, Debug)]
pub struct LensConfig {
    pub camera: Camera,
    pub air: Air,
    /// Frames rendered before the touching instant and after it.
    pub frames_before: u32,
    pub frames_after: u32,
    /// Where the impact happens (mm, world x across and z along the optical axis).
    pub x_mm: f64,
    pub z_mm: f64,
    /// Pixels around the flight's silhouette.
    pub margin_px: u32,
    /// Render the whole sensor instead of the window (validation).
    pub full_frame: bool,
    /// Segment every frame at the threshold of the first one (the particle in focus on its
    /// approach), as a full frame's in-focus particles hold it; else each frame's own threshold,
    /// which a window holding one particle lets follow that particle: once it drifts out of focus
    /// its faint shadow pulls the threshold up towards the back-light and its blob grows.
    pub hold_threshold: bool,
    /// The analysis (`analyse frames` options; the substrate line is set by the lens).
    pub options: FramesOptions,
    /// Screen: a flight that strays more than this many depths of field from the focal plane
    /// within the 25-frame windows is not rendered (it cannot keep cv(area) < 10 %; 0 renders
    /// every one). Every AUDIT_EVERY-th particle is rendered anyway, to measure what the screen
    /// would have lost.
    pub screen_depths_of_field: f64,
    pub seed: u64,
}

impl Default for LensConfig {
    fn default() -> Self {
        let camera = Camera::default();
        Self {
            x_mm: camera.view_centre_mm[0],
            camera,
            air: Air::default(),
            frames_before: 34,
            frames_after: 40,
            z_mm: 0.0,
            margin_px: 4,
            full_frame: false,
            hold_threshold: true,
            options: FramesOptions::default(),
            screen_depths_of_field: SCREEN_DEPTHS_OF_FIELD,
            seed: 1,
        }
    }
}

/// The screen's default: two depths of field (1.09 mm with Table 1's optics, 4 px of blur, where
/// the renderer draws a clump as one featureless disc). No qualified impact of 4000 P1 or P2
/// (multi-sphere) strayed beyond 0.78 mm; the screen skips some 15 % of the flights.
pub const SCREEN_DEPTHS_OF_FIELD: f64 = 2.0;

/// Every this-th particle (by index) is rendered even when the screen would skip it: the audit.
pub const AUDIT_EVERY: u64 = 8;

/// Coverage below which a pixel is left out of the window's box: a 5 % shadow darkens the
/// back-light by ~35 grey (5 noise sd), far above the held threshold's ~35 % coverage, so such a
/// pixel is background in the full frame as well; leaving it out keeps a fading rebound's window
/// from growing with its blur.
const VISIBLE_COVERAGE: f32 = 0.05;

/// Set `cfg` to segment at the threshold (and polarity) the shared rule gives for `first` (one
/// frame's pixels) and to keep it: no later frame's split is accepted.
fn hold_first_threshold(cfg: &mut AnalyserConfig, first: &[u16]) {
    let fe = &mut cfg.frontend;
    let mut hist = Histogram::new(fe.bit_depth);
    hist.add_row(first);
    if let Some((t, p)) = hist.threshold(fe.initial, fe.polarity) {
        fe.first_threshold = Some(t);
        fe.polarity = PolarityMode::Fixed(p);
        fe.min_contrast = u16::MAX;
    }
}

/// One particle as the camera saw it.
#[derive(Clone, Debug)]
pub struct LensResult {
    /// The ideal camera-plane values of the flight's impact (as `analyse simulate` reports).
    pub ideal: CollisionRow,
    /// The analyser's record of the impact, if it found one (qualified or not).
    pub measured: Option<CollisionRow>,
    /// Empty when measured and qualified; else the rejection reasons or why nothing was measured.
    pub reason: String,
    /// The window's size and its position in the frame of the touch.
    pub window: Rect,
    pub frames: u32,
    /// Distance from the focal plane (mm): at the touch, and the largest over the 25-frame
    /// windows before and after it (what the depth of field is compared with).
    pub dz_touch_mm: f64,
    pub dz_max_mm: f64,
    /// cv of the projected area and aspect of the body's second moments over the flight's
    /// frames ([`shape_cvs`]): how much its tumbling alone changes the silhouette.
    pub shape_area_cv: f64,
    pub shape_aspect_cv: f64,
    /// Whether the screen would skip the flight, and whether it was rendered anyway (audit).
    pub screened: bool,
    pub audited: bool,
}

#[derive(Debug)]
pub struct Lens {
    pub cfg: LensConfig,
    sensor: Sensor,
    /// The screen's limit (m from the focal plane; infinite: no screen).
    screen_m: f64,
}

impl Lens {
    pub fn new(cfg: LensConfig) -> Self {
        let sensor = Sensor::new(&cfg.camera, cfg.seed);
        let dof_m = Optics::of(&cfg.camera).map_or(f64::NAN, |o| o.depth_of_field_mm * 1e-3);
        let screen_m = if cfg.screen_depths_of_field > 0.0 && dof_m.is_finite() {
            cfg.screen_depths_of_field * dof_m
        } else {
            f64::INFINITY
        };
        Self {
            cfg,
            sensor,
            screen_m,
        }
    }

    /// Observe particle `index` of a batch: `start` is its DEM drop start (touching the wall).
    pub fn observe(&self, imp: &Impactor, start: &ImpactStart, index: u64) -> LensResult {
        self.observe_on(imp, start, index, UnitQuaternion::identity())
    }

    /// [`Lens::observe`] on a rough wall whose facet at the contact is turned by `tilt` (facet
    /// frame to world, `effects::start::wall_tilt`): the flight is the same, its contact the
    /// tilted one (`Flyer::wall_tilt`).
    pub fn observe_on(
        &self,
        imp: &Impactor,
        start: &ImpactStart,
        index: u64,
        tilt: UnitQuaternion<f64>,
    ) -> LensResult {
        let c = &self.cfg;
        let view = &self.sensor.view;
        let dt = 1.0 / view.frame_rate;
        let flyer = Flyer {
            max_impacts: 1,
            wall_tilt: tilt,
            ..Flyer::new(imp, c.air)
        };
        let mut b = RigidBody::new(imp.mass, imp.inertia);
        b.q = start.orientation;
        b.v = start.velocity;
        b.set_omega(start.spin);
        let low = imp.shape.lowest_offset(&b.rotation());
        b.x = nalgebra::Vector3::new(c.x_mm * 1e-3, -low, c.z_mm * 1e-3);
        let t_pre = f64::from(c.frames_before) * dt + view.exposure;
        let b0 = flyer.back_trace(b, t_pre);
        let n = c.frames_before + c.frames_after + 1;
        let t_first = -f64::from(c.frames_before) * dt;
        let times: Vec<f64> = (0..n)
            .flat_map(|k| view.exposure_times(k).map(|t| t + t_first))
            .collect();
        let flight = flyer.fly(b0, -t_pre, &times, &|_, _| false);
        let frames: Vec<[Pose; 3]> = flight
            .samples
            .chunks_exact(3)
            .map(|s| [s[0], s[1], s[2]])
            .collect();
        let ideal = match flight.impacts.first() {
            Some(hit) => observe(index, start, &hit.outcome).0,
            None => observe(index, start, &crate::dem::drop::impact(imp, start)).0,
        };
        let touch_k = c.frames_before as usize;
        let w = JIANG2019.window_frames as usize;
        let dz = |p: &[Pose; 3]| (p[1].x.z - view.focus_z).abs() * 1e3;
        let mut result = LensResult {
            ideal,
            measured: None,
            reason: String::new(),
            window: Rect {
                x0: 0,
                y0: 0,
                w: 0,
                h: 0,
            },
            frames: frames.len() as u32,
            dz_touch_mm: frames.get(touch_k).map_or(f64::NAN, dz),
            dz_max_mm: frames
                .iter()
                .skip(touch_k.saturating_sub(w))
                .take(2 * w + 1)
                .map(dz)
                .fold(0.0, f64::max),
            shape_area_cv: f64::NAN,
            shape_aspect_cv: f64::NAN,
            screened: false,
            audited: false,
        };
        (result.shape_area_cv, result.shape_aspect_cv) = shape_cvs(imp, &frames);
        if result.dz_max_mm * 1e-3 > self.screen_m {
            result.screened = true;
            result.audited = index.is_multiple_of(AUDIT_EVERY);
            if !result.audited {
                result.reason = "screened_out_of_focus".into();
                return result;
            }
        }
        let Some((size, origins, proj)) = self.windows(imp, &frames) else {
            result.reason = "not_in_view".into();
            return result;
        };
        let (x0, y0) = origins
            .get(c.frames_before as usize)
            .copied()
            .unwrap_or_default();
        result.window = Rect {
            x0,
            y0,
            w: size.0,
            h: size.1,
        };
        let wall_row = view.to_px(0.0, 0.0).1;
        let opts = FramesOptions {
            substrate_y_px: Some(wall_row),
            units: Units {
                frame_rate_hz: view.frame_rate,
                scale_px_per_mm: view.scale * 1e-3,
            },
            track_points: false,
            ..c.options
        };
        let format = FrameFormat {
            width: size.0,
            height: size.1,
            bit_depth: c.camera.bit_depth,
        };
        let mut cfg = match opts.analyser_config(format) {
            Ok(cfg) => cfg,
            Err(e) => {
                result.reason = format!("analyser: {e}");
                return result;
            }
        };
        let mut analyser: Option<Box<HostAnalyser>> = None;
        let touch = i64::from(c.frames_before);
        // Only impact records matter here. Once one at the touching frame itself is out, the
        // pick below cannot change (it takes the first of the nearest), so the rest of the
        // flight is left unrendered.
        let mut impacts: Vec<ImpactRecord> = Vec::new();
        let keep = |impacts: &mut Vec<ImpactRecord>, r: &Record| {
            if let Record::Impact(i) = r {
                impacts.push(*i);
            }
        };
        let settled =
            |impacts: &[ImpactRecord]| impacts.iter().any(|r| i64::from(r.impact_frame) == touch);
        let mut scratch = Scratch::default();
        let mut buf = vec![0u16; (size.0 * size.1) as usize];
        // Distinct noise per particle: its frames are numbered from index * 2^16 for the sensor.
        let noise_base = (index as u32).wrapping_mul(1 << 16);
        let mut done = false;
        for (k, &(x0, y0)) in origins.iter().enumerate() {
            let rect = Rect {
                x0,
                y0,
                w: size.0,
                h: size.1,
            };
            self.sensor.render_projected(
                noise_base.wrapping_add(k as u32),
                rect,
                proj.samples(k),
                &mut scratch,
                &mut buf,
            );
            let a = match &mut analyser {
                Some(a) => a,
                None => {
                    if c.hold_threshold {
                        hold_first_threshold(&mut cfg, &buf);
                    }
                    match HostAnalyser::new(cfg) {
                        Ok(a) => analyser.insert(Box::new(a)),
                        Err(e) => {
                            result.reason = format!("analyser: {e}");
                            return result;
                        }
                    }
                }
            };
            a.begin_window(k as u32, x0 as i32, y0 as i32);
            for row in buf.chunks_exact(size.0 as usize) {
                if a.push_row(row, &mut |r| keep(&mut impacts, r)).is_err() {
                    result.reason = "analyser row error".into();
                    return result;
                }
            }
            a.end_frame(&mut |r| keep(&mut impacts, r));
            if settled(&impacts) {
                done = true;
                break;
            }
        }
        let Some(analyser) = analyser.as_mut() else {
            result.reason = "no_frames".into();
            return result;
        };
        if !done {
            analyser.finish(&mut |r| keep(&mut impacts, r));
        }
        let best = impacts
            .iter()
            .min_by_key(|r| (i64::from(r.impact_frame) - touch).abs());
        match best {
            Some(r) if (i64::from(r.impact_frame) - touch).abs() <= 3 => {
                result.reason = reject_reasons(r.reject);
                result.measured = Some(collision_row(r, &opts.units));
            }
            _ => result.reason = "no_impact_found".into(),
        }
        result
    }

    /// The window size (px), its top-left pixel in each frame and the frames' primitives: the
    /// largest bounding box of a frame's primitives (its three exposure samples; where their
    /// coverage reaches VISIBLE_COVERAGE) plus the margin on every side, centred on each frame's
    /// box and kept inside the sensor; the whole sensor under `full_frame`. None when the flight
    /// never reaches the sensor.
    #[allow(clippy::type_complexity)]
    fn windows(
        &self,
        imp: &Impactor,
        frames: &[[Pose; 3]],
    ) -> Option<((u32, u32), Vec<(u32, u32)>, Projected)> {
        let view = &self.sensor.view;
        let (sw, sh) = (view.width as f32, view.height as f32);
        // Sized at once: a clump's flight is some 10^4 discs, whose doubling copies would cost
        // more than the projection's arithmetic.
        let mut proj = Projected {
            prims: Vec::with_capacity(3 * frames.len() * super::optics::max_prims(&imp.shape)),
            ends: Vec::with_capacity(3 * frames.len()),
        };
        let mut boxes = Vec::with_capacity(frames.len());
        let (mut bw, mut bh) = (0f32, 0f32);
        let mut seen = false;
        for poses in frames {
            let first = proj.prims.len();
            for p in poses {
                super::optics::project(&imp.shape, p, view, &mut proj.prims);
                proj.ends.push(proj.prims.len());
            }
            let bb = super::optics::union_bounds(&proj.prims[first..], |q| {
                q.bounds_above(VISIBLE_COVERAGE)
            });
            seen |= bb[2] >= 0.0 && bb[3] >= 0.0 && bb[0] <= sw - 1.0 && bb[1] <= sh - 1.0;
            bw = bw.max(bb[2] - bb[0]);
            bh = bh.max(bb[3] - bb[1]);
            boxes.push(bb);
        }
        if !seen {
            return None;
        }
        if self.cfg.full_frame {
            return Some(((view.width, view.height), vec![(0, 0); frames.len()], proj));
        }
        let m = 2.0 * self.cfg.margin_px as f32;
        let w = ((bw + m).ceil() as u32 + 1).min(view.width);
        let h = ((bh + m).ceil() as u32 + 1).min(view.height);
        let place = |centre: f32, size: u32, sensor: u32| {
            let x0 = (centre - 0.5 * size as f32).round();
            x0.clamp(0.0, (sensor - size) as f32) as u32
        };
        let origins = boxes
            .iter()
            .map(|bb| {
                (
                    place(0.5 * (bb[0] + bb[2]), w, view.width),
                    place(0.5 * (bb[1] + bb[3]), h, view.height),
                )
            })
            .collect();
        Some(((w, h), origins, proj))
    }
}

/// The cv (fractions) over `frames` of the area and the aspect ratio of the body's second
/// moments projected along the optical axis (mid-exposure poses): the projected covariance
/// R C R^T (its x-y block) of the principal covariances C_i = (I_j + I_k - I_i) / 2m. For an
/// ellipsoid it is the silhouette's shape exactly (the silhouette of x^T A x <= 1 has the
/// covariance of the x-y block of A^-1); for a clump an approximation (overlaps counted twice).
pub fn shape_cvs(imp: &Impactor, frames: &[[Pose; 3]]) -> (f64, f64) {
    let i = imp.inertia;
    let c = nalgebra::Vector3::new(
        (i.y + i.z - i.x) / (2.0 * imp.mass),
        (i.z + i.x - i.y) / (2.0 * imp.mass),
        (i.x + i.y - i.z) / (2.0 * imp.mass),
    )
    .map(|v| v.max(1e-30));
    let (mut areas, mut aspects) = (Vec::new(), Vec::new());
    for p in frames {
        let r = p[1].q.to_rotation_matrix();
        let m = r.matrix() * nalgebra::Matrix3::from_diagonal(&c) * r.matrix().transpose();
        let (a, b, d) = (m[(0, 0)], m[(0, 1)], m[(1, 1)]);
        let det = (a * d - b * b).max(1e-300);
        let half = 0.5 * (a + d);
        let root = (0.25 * (a - d) * (a - d) + b * b).sqrt();
        areas.push(det.sqrt());
        aspects.push(((half + root) / (half - root).max(1e-300)).sqrt());
    }
    (cv(&areas), cv(&aspects))
}

/// Coefficient of variation (population sd over mean) of `v` (NaN when empty).
fn cv(v: &[f64]) -> f64 {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n;
    var.sqrt() / mean
}

/// The primitives of every exposure sample of a flight, projected once (to size the window and
/// to render it): sample j's are `prims[ends[j - 1]..ends[j]]`.
#[derive(Debug)]
struct Projected {
    prims: Vec<Prim>,
    ends: Vec<usize>,
}

impl Projected {
    /// Frame `k`'s three samples.
    fn samples(&self, k: usize) -> [&[Prim]; 3] {
        let range = |j: usize| {
            let start = if j == 0 { 0 } else { self.ends[j - 1] };
            &self.prims[start..self.ends[j]]
        };
        [range(3 * k), range(3 * k + 1), range(3 * k + 2)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::drop::{VN_DEFAULT, VT_DEFAULT, draw_start};
    use crate::dem::material::ContactMaterial;
    use crate::dem::shape::{Model, Shape, Superquadric};

    fn impactor() -> Impactor {
        let sq = Superquadric::spheroid(150e-6, 98e-6).unwrap();
        let _ = Model::Superquadric;
        Impactor::new(Shape::Superquadric(sq), ContactMaterial::default()).unwrap()
    }

    #[test]
    fn window_and_full_frame_give_the_same_record() {
        let imp = impactor();
        let window = Lens::new(LensConfig::default());
        let full = Lens::new(LensConfig {
            full_frame: true,
            ..LensConfig::default()
        });
        let (mut compared, mut complete) = (0, 0);
        for i in 0..40 {
            let s = draw_start(3, i, VN_DEFAULT, VT_DEFAULT);
            let a = window.observe(&imp, &s, i);
            assert!(a.window.w < 48 && a.window.h < 48, "{:?}", a.window);
            assert_eq!(a.frames, 75);
            // Both windows filled: the particle stayed in view and visible for 25 frames after.
            let filled = |m: &CollisionRow| m.v2 > 0.0 && m.e.is_finite();
            if i >= 8 && !a.measured.as_ref().is_some_and(filled) {
                continue;
            }
            let b = full.observe(&imp, &s, i);
            // Same physics on both paths.
            assert!((a.ideal.e - b.ideal.e).abs() < 1e-12);
            let (ma, mb) = match (&a.measured, &b.measured) {
                (Some(ma), Some(mb)) => (ma, mb),
                (None, None) => continue,
                _ => panic!("{i}: {} / {}", a.reason, b.reason),
            };
            compared += 1;
            assert_eq!(
                ma.qualified, mb.qualified,
                "{i}: {} / {}",
                a.reason, b.reason
            );
            // cv(area) agrees where it decides (near the 10 % limit); a fading rebound's large
            // cv depends on where each threshold cuts its faint shadow.
            assert!(
                ma.area_cv.min(mb.area_cv) > 0.15 || (ma.area_cv - mb.area_cv).abs() < 0.05,
                "{i}: {} {} / {} {}",
                ma.area_cv,
                a.reason,
                mb.area_cv,
                b.reason
            );
            // A rejected rebound's faint end may be coasted in one and measured in the other
            // (the full frame sets its own threshold): only a qualified one must agree.
            if ma.qualified {
                assert_eq!(filled(ma), filled(mb), "{i}: {} / {}", a.reason, b.reason);
            }
            if !(filled(ma) && filled(mb)) {
                continue;
            }
            complete += 1;
            assert!((ma.e - mb.e).abs() < 0.02, "{} {}", ma.e, mb.e);
            assert!((ma.en - mb.en).abs() < 0.02, "{} {}", ma.en, mb.en);
            // The 25-frame mean near terminal velocity reads low, by ~5-30 %.
            assert!(
                ma.e < a.ideal.e && ma.e > 0.6 * a.ideal.e,
                "{} {}",
                ma.e,
                a.ideal.e
            );
        }
        assert!(
            compared >= 10 && complete >= 3,
            "{compared} compared, {complete} complete"
        );
    }

    #[test]
    fn far_out_of_focus_flights_are_screened_but_audited() {
        let imp = impactor();
        let lens = Lens::new(LensConfig {
            z_mm: 1.5,
            ..LensConfig::default()
        });
        let s = draw_start(3, 1, VN_DEFAULT, VT_DEFAULT);
        let skipped = lens.observe(&imp, &s, 1);
        assert!(skipped.screened && !skipped.audited && skipped.measured.is_none());
        assert_eq!(skipped.reason, "screened_out_of_focus");
        let audited = lens.observe(&imp, &s, AUDIT_EVERY);
        assert!(audited.screened && audited.audited);
        assert_ne!(audited.reason, "screened_out_of_focus");
        let all = Lens::new(LensConfig {
            z_mm: 1.5,
            screen_depths_of_field: 0.0,
            ..LensConfig::default()
        });
        assert!(!all.observe(&imp, &s, 1).screened);
    }

    #[test]
    fn out_of_focus_is_not_qualified() {
        let imp = impactor();
        let lens = Lens::new(LensConfig {
            z_mm: 0.6,
            ..LensConfig::default()
        });
        let s = draw_start(3, 0, VN_DEFAULT, VT_DEFAULT);
        let r = lens.observe(&imp, &s, 0);
        assert!(
            r.measured.as_ref().is_none_or(|m| !m.qualified),
            "{}",
            r.reason
        );
        assert!(!r.reason.is_empty());
    }
}
