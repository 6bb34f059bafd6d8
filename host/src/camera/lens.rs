//! The measurement lens: what the camera and the shared analyser would report of one simulated
//! impact.
//!
//! The DEM drop experiment starts touching the wall; the lens puts that start at (x, z) of the
//! view (focal plane by default), integrates the approach backwards in free flight with gravity
//! and drag (`Flyer::back_trace`) for `frames_before` frames, then flies the body forward through
//! the impact (the DEM contact again) and `frames_after` frames of rebound. Only a window around
//! the particle is rendered: the rectangle bounding its silhouette over the whole flight plus a
//! margin, fixed for the flight (a moving window would move the image coordinates the tracker
//! predicts in), with the very noise the full frame would have at those pixels. The window's rows
//! stream through the shared analyser (`frames::HostAnalyser`, the configuration of
//! `analyse frames` with the substrate line known), and the impact record nearest the touch is
//! the measurement, or its absence/rejection the reason.

use rebound_shared::record::Record;

use super::optics::Prim;
use super::render::{Item, Rect, Scratch, Sensor};
use super::scenario::Camera;
use crate::collisions::CollisionRow;
use crate::dem::body::RigidBody;
use crate::dem::drag::Air;
use crate::dem::drop::{ImpactStart, Impactor};
use crate::dem::flight::{Flyer, Pose};
use crate::dem::observe::observe;
use crate::dem::shape::ShapeGeometry;
use crate::frames::{FramesOptions, HostAnalyser};
use crate::image::FrameFormat;
use crate::records::{RecordRows, Units, collision_row, reject_reasons};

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
    /// The analysis (`analyse frames` options; the substrate line is set by the lens).
    pub options: FramesOptions,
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
            margin_px: 8,
            full_frame: false,
            options: FramesOptions::default(),
            seed: 1,
        }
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
    pub window: Rect,
    pub frames: u32,
}

#[derive(Debug)]
pub struct Lens {
    pub cfg: LensConfig,
    sensor: Sensor,
}

impl Lens {
    pub fn new(cfg: LensConfig) -> Self {
        let sensor = Sensor::new(&cfg.camera, cfg.seed);
        Self { cfg, sensor }
    }

    /// Observe particle `index` of a batch: `start` is its DEM drop start (touching the wall).
    pub fn observe(&self, imp: &Impactor, start: &ImpactStart, index: u64) -> LensResult {
        let c = &self.cfg;
        let view = &self.sensor.view;
        let dt = 1.0 / view.frame_rate;
        let flyer = Flyer {
            max_impacts: 1,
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
        };
        let Some(window) = self.window(imp, &frames) else {
            result.reason = "not_in_view".into();
            return result;
        };
        result.window = window;
        let wall_row = view.to_px(0.0, 0.0).1 - f64::from(window.y0);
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
            width: window.w,
            height: window.h,
            bit_depth: c.camera.bit_depth,
        };
        let analyser = opts
            .analyser_config(format)
            .map_err(|e| e.to_string())
            .and_then(|cfg| HostAnalyser::new(cfg).map_err(|e| format!("{e:?}")));
        let mut analyser = match analyser {
            Ok(a) => Box::new(a),
            Err(e) => {
                result.reason = format!("analyser: {e}");
                return result;
            }
        };
        let mut rows = RecordRows::default();
        let mut sink = |r: &Record| rows.push(r);
        let mut scratch = Scratch::default();
        let mut buf = vec![0u16; (window.w * window.h) as usize];
        // Distinct noise per particle: its frames are numbered from index * 2^16 for the sensor.
        let noise_base = (index as u32).wrapping_mul(1 << 16);
        for (k, poses) in frames.iter().enumerate() {
            let items = [Item {
                shape: &imp.shape,
                poses,
            }];
            self.sensor.render(
                noise_base.wrapping_add(k as u32),
                window,
                &items,
                &mut scratch,
                &mut buf,
            );
            analyser.begin_frame(k as u32);
            for row in buf.chunks_exact(window.w as usize) {
                if analyser.push_row(row, &mut sink).is_err() {
                    result.reason = "analyser row error".into();
                    return result;
                }
            }
            analyser.end_frame(&mut sink);
        }
        analyser.finish(&mut sink);
        let touch = i64::from(c.frames_before);
        let best = rows
            .impacts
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

    /// The rectangle bounding the flight's primitives plus the margin (None: outside the sensor).
    fn window(&self, imp: &Impactor, frames: &[[Pose; 3]]) -> Option<Rect> {
        if self.cfg.full_frame {
            return Some(self.sensor.full());
        }
        let view = &self.sensor.view;
        let mut prims: Vec<Prim> = Vec::new();
        let mut bb = [f32::MAX, f32::MAX, f32::MIN, f32::MIN];
        for poses in frames {
            for p in poses {
                prims.clear();
                super::optics::project(&imp.shape, p, view, &mut prims);
                for q in &prims {
                    let b = q.bounds();
                    bb = [
                        bb[0].min(b[0]),
                        bb[1].min(b[1]),
                        bb[2].max(b[2]),
                        bb[3].max(b[3]),
                    ];
                }
            }
        }
        let m = self.cfg.margin_px as f32;
        let x0 = (bb[0] - m).floor().max(0.0);
        let y0 = (bb[1] - m).floor().max(0.0);
        let x1 = (bb[2] + m).ceil().min(view.width as f32 - 1.0);
        let y1 = (bb[3] + m).ceil().min(view.height as f32 - 1.0);
        (x1 > x0 && y1 > y0).then(|| Rect {
            x0: x0 as u32,
            y0: y0 as u32,
            w: (x1 - x0) as u32 + 1,
            h: (y1 - y0) as u32 + 1,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dem::drop::{VN_DEFAULT, VT_DEFAULT, draw_start};
    use crate::dem::material::ContactMaterial;
    use crate::dem::shape::{Model, Shape, Superquadric};

    fn impactor() -> Impactor {
        let sq = Superquadric::seed_ellipsoid(150e-6, 98e-6).unwrap();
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
        let mut compared = 0;
        for i in 0..6 {
            let s = draw_start(3, i, VN_DEFAULT, VT_DEFAULT);
            let a = window.observe(&imp, &s, i);
            let b = full.observe(&imp, &s, i);
            assert!(a.window.w < 120 && a.window.h < 384, "{:?}", a.window);
            assert_eq!(a.frames, 75);
            // Same physics on both paths.
            assert!((a.ideal.e - b.ideal.e).abs() < 1e-12);
            if let (Some(ma), Some(mb)) = (&a.measured, &b.measured) {
                compared += 1;
                assert!((ma.e - mb.e).abs() < 0.02, "{} {}", ma.e, mb.e);
                assert!((ma.en - mb.en).abs() < 0.02, "{} {}", ma.en, mb.en);
                assert_eq!(ma.qualified, mb.qualified);
                // The 25-frame mean near terminal velocity reads low, by ~5-30 %.
                assert!(
                    ma.e < a.ideal.e && ma.e > 0.6 * a.ideal.e,
                    "{} {}",
                    ma.e,
                    a.ideal.e
                );
            } else {
                assert_eq!(
                    a.measured.is_some(),
                    b.measured.is_some(),
                    "{} / {}",
                    a.reason,
                    b.reason
                );
            }
        }
        assert!(compared >= 4, "only {compared} measured");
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
