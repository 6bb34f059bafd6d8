//! What the camera reports of a simulated impact: a documented statistical stand-in for the
//! measurement lens until the rendered lens is available, plus the flight in the measurement
//! windows (gravity, and air drag as the `drag` effect).
//!
//! - Windowed means (the paper's estimator): v1 and v2 are the mean velocities over the 25 frames
//!   (5 ms) before and after the impact, i.e. displacement over time of a particle that keeps
//!   falling and decelerating. The flight is integrated from the DEM's velocities at the impact
//!   (backwards for the pre-impact window) under gravity and k_drag times Schiller-Naumann drag on
//!   the volume-equivalent sphere (C_d = 24/Re (1 + 0.15 Re^0.687), air at 20 C).
//! - Jitter: centroid noise of 0.15 px per frame (a sqrt2 sigma / T error on each windowed
//!   velocity component) and the spin from frame-to-frame orientation of 3-7 px blobs, whose
//!   jitter gives about 100 rev/s RMS on omega2; both scale with the jitter factor.
//! - Qualification (cv(area) and cv(aspect) < 10 %): a particle drifting out of the focal plane by
//!   more than FOCUS_TOLERANCE within the windows ((|v1z| + |v2z|) T) blurs, and one turning about
//!   an in-plane axis by more than TUMBLE_LIMIT_RAD within a window changes its silhouette; both
//!   are rejected. Both limits are stand-in assumptions (the tolerance of the cv filter to defocus
//!   blur is taken as 10 times the 0.1 mm depth of field), to be replaced by the rendered lens.
//! - Spin before impact: the analyser's net rotation rate over the window before impact (the
//!   unwrapped orientation change over the window's length) is the spin about the optical axis
//!   plus NET_SPIN_JITTER_REV_S of noise (calibrated on the rendered lens); above the shared
//!   analyser's limit (50 rev/s) the impact is rejected (`pre_rotation`), as the analyser does.
//! - Aspect: the blob's aspect ratio is that of the pixels whose centre lies inside the sharp
//!   silhouette (camera scale), averaged over ASPECT_POSES random sub-pixel positions of the pose
//!   before impact and as many poses spread over the window after it (the body turning with its
//!   rebound spin); the analyser takes the same pixel-centre moments of the thresholded blob over
//!   the track (a stand-in: no blur, the threshold taken at the outline). Only qualified impacts
//!   get one (NaN otherwise): the diagnosis compares those, and the silhouettes would otherwise
//!   cost a fifth of a simulated batch.

use nalgebra::{UnitQuaternion, Vector3};
use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};
use rebound_shared::impact::ImpactConfig;

use crate::analysis::rows::Units;
use crate::camera::ideal::observe;
use crate::camera::optics::View;
use crate::camera::scenario::Camera;
use crate::camera::silhouette::pixel_aspect;
use crate::collisions::CollisionRow;
use crate::dem::drop::{ImpactOutcome, ImpactStart, particle_rng};
use crate::dem::shape::Shape;
use crate::experiment::JIANG2019;

pub use crate::experiment::GRAVITY;
/// Nominal segmentation jitter: centroid (px) and spin (rev/s RMS).
pub const CENTROID_JITTER_PX: f64 = 0.15;
pub const SPIN_JITTER_REV_S: f64 = 100.0;
/// RMS error of the net spin before impact (rev/s) on a particle that does not spin. White
/// orientation jitter would give SPIN_JITTER_REV_S / 25 frames = 4 rev/s; the rendered lens
/// reads 10-11 rev/s RMS on non-spinning P1 particles (multi-sphere and superquadric; the
/// `stand_in_matches_the_rendered_lens` test re-measures it): the orientation errors of successive
/// frames are correlated, as a blob's pixelation changes slowly while it moves by a fraction of a
/// pixel per frame.
pub const NET_SPIN_JITTER_REV_S: f64 = 10.0;
/// Blob aspects averaged before impact (the one orientation at random sub-pixel positions, as the
/// falling particle crosses pixels) and after it (poses spread over the window, the body turning
/// with its rebound spin).
const ASPECT_POSES: usize = 4;
/// Out-of-plane drift the cv(area) filter tolerates (stand-in: 10 depths of field).
pub const FOCUS_TOLERANCE: f64 = 10.0 * JIANG2019.depth_of_field_m;
/// Largest in-plane-axis rotation within one window that keeps cv(area) under 10 % (stand-in).
pub const TUMBLE_LIMIT_RAD: f64 = 3.0;

const TAG_LENS: u64 = 10;

/// The particle as air sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DragBody {
    pub mass: f64,
    /// Volume-equivalent sphere diameter (m).
    pub diameter: f64,
}

/// What the stand-in adds to the ideal record: the segmentation jitter as a multiple of the
/// nominal one (0: the ideal camera, no windows, no qualification; 1: the camera of the paper) and
/// the drag on the windowed flights as a multiple of Schiller-Naumann (0: none). The diagnosis's
/// `lens` and `drag` effects raise them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StandIn {
    pub jitter: f64,
    pub drag: f64,
}

/// Why the lens rejected an impact.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rejection {
    Unfinished,
    OutOfFocus,
    Tumbling,
    PreRotation,
}

impl Rejection {
    /// The name `collisions.csv` gives the reason.
    pub fn name(self) -> &'static str {
        match self {
            Rejection::Unfinished => "unfinished",
            Rejection::OutOfFocus => "out_of_focus",
            Rejection::Tumbling => "tumbling",
            Rejection::PreRotation => "pre_rotation",
        }
    }
}

/// The shared analyser's largest |net spin before impact| (rev/s) at the camera's frame rate.
pub fn pre_spin_max_rev_s() -> f64 {
    let units = Units {
        frame_rate_hz: JIANG2019.frame_rate_hz,
        scale_px_per_mm: JIANG2019.scale_px_per_mm,
    };
    units.rev_per_s(f64::from(ImpactConfig::default().pre_spin_max_q8))
}

/// Drag deceleration (m/s^2, world) at velocity `v`, times `k`: the flights' law
/// ([`Air`](crate::dem::air::Air), Schiller-Naumann in still air at 20 C).
pub fn drag_acceleration(v: &Vector3<f64>, p: &DragBody, k: f64) -> Vector3<f64> {
    if k <= 0.0 {
        return Vector3::zeros();
    }
    crate::dem::air::Air::default().drag_force(p.diameter, v) * (k / p.mass)
}

/// Mean velocity over a window of `t` seconds starting (`dir` = 1) or ending (`dir` = -1) at the
/// impact with velocity `v0` there.
pub fn window_mean(
    v0: &Vector3<f64>,
    p: &DragBody,
    gravity: bool,
    k: f64,
    t: f64,
    dir: f64,
) -> Vector3<f64> {
    let steps = 50;
    let h = t / steps as f64;
    let g = if gravity { -GRAVITY } else { 0.0 };
    let acc = |v: &Vector3<f64>| Vector3::new(0.0, g, 0.0) + drag_acceleration(v, p, k);
    let mut v = *v0;
    let mut sum = Vector3::zeros();
    for _ in 0..steps {
        // Midpoint rule over each sub-interval (time runs backwards for dir = -1).
        let mid = v + acc(&v) * (0.5 * h * dir);
        let next = v + acc(&mid) * (h * dir);
        sum += (v + next) * 0.5;
        v = next;
    }
    sum / steps as f64
}

/// The camera-plane record of impact `index` of a body of `shape` as the configured measurement
/// reports it.
#[allow(clippy::too_many_arguments)]
pub fn measure(
    index: u64,
    seed: u64,
    start: &ImpactStart,
    o: &ImpactOutcome,
    p: &DragBody,
    shape: &Shape,
    m: StandIn,
) -> (CollisionRow, Option<Rejection>) {
    let jitter = m.jitter;
    let lens_on = jitter > 0.0;
    let windowed = lens_on || m.drag > 0.0;
    let t = JIANG2019.window_s();
    let mut seen = o.clone();
    if windowed {
        seen.v1 = window_mean(&o.v1, p, lens_on, m.drag, t, -1.0);
        seen.v2 = window_mean(&o.v2, p, lens_on, m.drag, t, 1.0);
    }
    let (mut spin_noise, mut net_noise) = (0.0, 0.0);
    let mut phases = [[0.0; 2]; 2 * ASPECT_POSES];
    if lens_on {
        let mut rng = particle_rng(seed, index, TAG_LENS);
        let mut n = || -> f64 { StandardNormal.sample(&mut rng) };
        let sv = std::f64::consts::SQRT_2 * jitter * CENTROID_JITTER_PX / JIANG2019.px_per_m() / t;
        seen.v1 += Vector3::new(n(), n(), 0.0) * sv;
        seen.v2 += Vector3::new(n(), n(), 0.0) * sv;
        spin_noise = n() * jitter * SPIN_JITTER_REV_S;
        net_noise = n() * jitter * NET_SPIN_JITTER_REV_S;
        for p in &mut phases {
            *p = [rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5];
        }
    }
    let (mut row, _) = observe(index, start, &seen);
    let tau = std::f64::consts::TAU;
    if lens_on {
        row.omega2 = (o.w2.z / tau + spin_noise).abs();
        row.omega1 = (o.w1.z / tau + net_noise).abs();
    }
    let mut reject = (!o.finished).then_some(Rejection::Unfinished);
    if lens_on && reject.is_none() {
        let in_plane = |w: &Vector3<f64>| w.x.hypot(w.y);
        if (o.v1.z.abs() + o.v2.z.abs()) * t > FOCUS_TOLERANCE {
            reject = Some(Rejection::OutOfFocus);
        } else if in_plane(&o.w1).max(in_plane(&o.w2)) * t > TUMBLE_LIMIT_RAD {
            reject = Some(Rejection::Tumbling);
        } else if row.omega1 > pre_spin_max_rev_s() {
            reject = Some(Rejection::PreRotation);
        }
    }
    // The blob aspect only of qualified impacts (the diagnosis compares those; the silhouettes
    // cost more than the rest of the stand-in).
    if lens_on && reject.is_none() {
        let view = View::new(&Camera::default());
        let (pre, post) = phases.split_at(ASPECT_POSES);
        let before = pre
            .iter()
            .map(|ph| pixel_aspect(shape, &start.orientation, &view, *ph))
            .sum::<f64>();
        let after = post
            .iter()
            .enumerate()
            .map(|(k, ph)| {
                let dt = (k as f64 + 0.5) / ASPECT_POSES as f64 * t;
                let q = UnitQuaternion::from_scaled_axis(o.w2 * dt) * o.final_orientation;
                pixel_aspect(shape, &q, &view, *ph)
            })
            .sum::<f64>();
        row.aspect = (before + after) / (2 * ASPECT_POSES) as f64;
    }
    row.qualified = reject.is_none();
    (row, reject)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flyer() -> DragBody {
        // 150 um sphere of density 900: its terminal velocity is close to the paper's 0.64 m/s.
        let d = 150e-6;
        DragBody {
            mass: 900.0 * std::f64::consts::PI / 6.0 * d * d * d,
            diameter: d,
        }
    }

    #[test]
    fn drag_balances_gravity_near_the_measured_terminal_velocity() {
        let p = flyer();
        let a = drag_acceleration(&Vector3::new(0.0, -0.64, 0.0), &p, 1.0);
        // Stokes alone would give a terminal velocity of 0.61 m/s; the finite-Re correction makes
        // drag at 0.64 m/s somewhat exceed gravity for this sphere.
        assert!(a.y > 0.8 * GRAVITY && a.y < 2.0 * GRAVITY, "{}", a.y);
    }

    #[test]
    fn windowed_mean_of_a_decelerating_particle_lowers_en() {
        let p = flyer();
        let t = JIANG2019.window_s();
        let v1 = Vector3::new(0.0, -0.635, 0.0);
        let v2 = Vector3::new(0.0, 0.25, 0.0);
        let en = |g: bool, k: f64| {
            window_mean(&v2, &p, g, k, t, 1.0).y / -window_mean(&v1, &p, g, k, t, -1.0).y
        };
        let ideal = 0.25 / 0.635;
        // Gravity alone: both windows lose g T / 2.
        let g_only = (0.25 - GRAVITY * t / 2.0) / (0.635 - GRAVITY * t / 2.0);
        assert!((en(true, 0.0) - g_only).abs() < 1e-6);
        assert!(en(true, 0.0) < ideal);
        // Drag decelerates the rebound further and holds the falling particle near terminal speed.
        assert!(en(true, 1.0) < en(true, 0.0));
        assert!(en(false, 1.0) < ideal);
        assert!((en(false, 0.0) - ideal).abs() < 1e-12);
    }
}
