//! Camera-plane observables of a simulated impact (docs/architecture.md, "Coordinates and units"; camera along z): the camera sees
//! (x, y) and the spin about z. e and en from the (x, y) velocity, omega2 = |omega_z|/(2 pi),
//! theta = atan(|v_t|/|v_n|) and dtheta = |theta2 - theta1| with unsigned angles (Eq. 16).
//! The full 3-D values go into extra columns.

use crate::collisions::{CollisionRow, format_value};

use crate::dem::drop::{ImpactOutcome, ImpactStart};

/// Extra columns `analyse simulate` appends after the base ones, in this order.
pub const EXTRA_COLUMNS: [&str; 14] = [
    "e_3d",
    "spin_3d_rev_s",
    "omega2_x_rev_s",
    "omega2_y_rev_s",
    "omega2_z_rev_s",
    "v1z_m_s",
    "v2z_m_s",
    "contact_spheres",
    "contact_radii_um",
    "max_simultaneous",
    "contact_episodes",
    "contact_time_us",
    "finished",
    "dt_us",
];

fn angle_deg(vt: f64, vn: f64) -> f64 {
    vt.abs().atan2(vn.abs()).to_degrees()
}

/// The row and extra fields of particle `index`. Rows of unfinished impacts are not qualified.
pub fn observe(index: u64, _start: &ImpactStart, o: &ImpactOutcome) -> (CollisionRow, Vec<String>) {
    let tau = std::f64::consts::TAU;
    let (v1t, v1n) = (o.v1.x, o.v1.y.abs());
    let (v2t, v2n) = (o.v2.x, o.v2.y.abs());
    let v1 = v1t.hypot(v1n);
    let v2 = v2t.hypot(v2n);
    let theta1 = angle_deg(v1t, v1n);
    let theta2 = angle_deg(v2t, v2n);
    let row = CollisionRow {
        track: index,
        impact_frame: 0,
        e: v2 / v1,
        en: v2n / v1n,
        et: if v1t != 0.0 {
            v2t.abs() / v1t.abs()
        } else {
            f64::NAN
        },
        omega2: o.w2.z.abs() / tau,
        theta1,
        theta2,
        dtheta: (theta2 - theta1).abs(),
        v1,
        v1n,
        v1t,
        v2,
        v2n,
        v2t,
        // Not measured: the DEM truth has no silhouette; `qualified` says the impact finished.
        area_cv: f64::NAN,
        aspect_cv: f64::NAN,
        qualified: o.finished,
        // The ideal camera sees the spin about its axis before impact exactly.
        omega1: o.w1.z.abs() / tau,
        aspect: f64::NAN,
    };
    let radii: Vec<String> = o
        .contact_radii
        .iter()
        .map(|r| format_value(r * 1e6))
        .collect();
    let extra = vec![
        format_value(o.v2.norm() / o.v1.norm()),
        format_value(o.w2.norm() / tau),
        format_value(o.w2.x / tau),
        format_value(o.w2.y / tau),
        format_value(o.w2.z / tau),
        format_value(o.v1.z),
        format_value(o.v2.z),
        o.contact_radii.len().to_string(),
        radii.join(";"),
        o.max_simultaneous.to_string(),
        o.episodes.to_string(),
        format_value(o.contact_time * 1e6),
        u8::from(o.finished).to_string(),
        format_value(o.dt * 1e6),
    ];
    (row, extra)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{UnitQuaternion, Vector3};

    #[test]
    fn camera_plane_values_follow_design() {
        let o = ImpactOutcome {
            v1: Vector3::new(0.1, -0.6, 0.05),
            w1: Vector3::zeros(),
            v2: Vector3::new(-0.2, 0.3, 0.0),
            w2: Vector3::new(0.0, 10.0, -std::f64::consts::TAU * 250.0),
            contact_radii: vec![2e-5, 3.2e-5],
            max_simultaneous: 2,
            episodes: 2,
            contact_time: 3e-5,
            max_overlap: 1e-6,
            peak_force: 1e-3,
            dt: 1e-7,
            steps: 10,
            finished: true,
            energy_ratio: 0.5,
            final_orientation: UnitQuaternion::identity(),
        };
        let s = ImpactStart {
            orientation: UnitQuaternion::identity(),
            velocity: o.v1,
            spin: Vector3::zeros(),
        };
        let (r, extra) = observe(7, &s, &o);
        assert!((r.e - (0.2f64.hypot(0.3) / 0.1f64.hypot(0.6))).abs() < 1e-15);
        assert!((r.en - 0.5).abs() < 1e-15);
        assert!((r.et - 2.0).abs() < 1e-15);
        assert!((r.omega2 - 250.0).abs() < 1e-9);
        assert_eq!(r.omega1, 0.0);
        let th1 = (0.1f64 / 0.6).atan().to_degrees();
        let th2 = (0.2f64 / 0.3).atan().to_degrees();
        assert!((r.dtheta - (th2 - th1)).abs() < 1e-12);
        assert_eq!((r.v1t, r.v2t, r.v2n), (0.1, -0.2, 0.3));
        assert_eq!(extra.len(), EXTRA_COLUMNS.len());
        assert_eq!(extra[7], "2");
        assert_eq!(extra[8], format!("{};{}", 2e-5 * 1e6, 3.2e-5 * 1e6));
        assert!(r.qualified);
    }
}
