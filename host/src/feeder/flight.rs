//! Vertical flight with air drag: the numbers behind the kinematic stand-in of the feeder model.
//!
//! Drag on the volume-equivalent sphere is the flights' law ([`Air`], Schiller-Naumann, air at
//! 20 C, defined once in `dem::drag`); explicit midpoint steps of 10 us. The stand-in takes from here the fall time from the channel tip to the view, the speed on
//! entering it, and the dwell in view: down to the substrate, then the first two rebound flights
//! (normal restitution e, then e^2) after which the particle has left the analysed track (it
//! rolls or bounces out of the view, or the track's windows are complete).

use nalgebra::Vector3;

use super::scenario::Flight;
use crate::dem::air::Air;
pub use crate::dem::air::GRAVITY as G;

const DT: f64 = 1e-5;

fn mass(f: &Flight) -> f64 {
    f.density_kg_m3 * std::f64::consts::PI / 6.0 * f.diameter_m.powi(3)
}

/// Acceleration (downward positive) of a particle moving down at `v` (m/s, negative = up).
fn accel(f: &Flight, v: f64) -> f64 {
    // World y points up: moving down at v is a velocity of -v along y.
    -Air::default()
        .acceleration(mass(f), f.diameter_m, &Vector3::new(0.0, -v, 0.0))
        .y
}

fn step(f: &Flight, y: f64, v: f64) -> (f64, f64) {
    let vm = v + 0.5 * DT * accel(f, v);
    (y + DT * vm, v + DT * accel(f, vm))
}

/// Time (s) and downward speed (m/s) after falling `h` metres from speed `v0`.
pub fn fall(f: &Flight, h: f64, v0: f64) -> (f64, f64) {
    let (mut y, mut v, mut t) = (0.0, v0, 0.0);
    while y < h && t < 10.0 {
        (y, v) = step(f, y, v);
        t += DT;
    }
    (t, v)
}

/// Time of a rebound flight launched upward at `v_up` until it is back at the launch height.
pub fn rebound_flight(f: &Flight, v_up: f64) -> f64 {
    let (mut y, mut v, mut t) = (0.0, -v_up, 0.0);
    loop {
        (y, v) = step(f, y, v);
        t += DT;
        if (v > 0.0 && y >= 0.0) || t > 10.0 {
            return t;
        }
    }
}

/// Terminal speed (m/s): where drag balances gravity.
pub fn terminal_speed(f: &Flight) -> f64 {
    Air::default().terminal_velocity(mass(f), f.diameter_m)
}

/// What the stand-in needs from the flight.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kinematics {
    /// From the channel tip to the top of the view (s).
    pub fall_time_s: f64,
    /// Downward speed entering the view and at the substrate (m/s).
    pub entry_speed: f64,
    pub impact_speed: f64,
    /// Mean time a particle's track lasts in the view (s).
    pub dwell_s: f64,
}

impl Kinematics {
    pub fn of(f: &Flight) -> Self {
        let (fall_time_s, entry_speed) = fall(f, f.drop_height_m, 0.0);
        let (t_down, impact_speed) = fall(f, f.substrate_depth_m, entry_speed);
        let e = f.restitution;
        let dwell_s =
            t_down + rebound_flight(f, e * impact_speed) + rebound_flight(f, e * e * impact_speed);
        Self {
            fall_time_s,
            entry_speed,
            impact_speed,
            dwell_s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_particles_enter_the_view_near_the_measured_speed() {
        let k = Kinematics::of(&Flight::default());
        // Table 4: v1 = 0.64 m/s measured at impact.
        assert!((k.impact_speed - 0.64).abs() < 0.064, "{k:?}");
        assert!(k.fall_time_s > 0.25 && k.fall_time_s < 0.35, "{k:?}");
        assert!(k.dwell_s > 0.04 && k.dwell_s < 0.2, "{k:?}");
        // Close to terminal speed, as the paper says.
        let vt = terminal_speed(&Flight::default());
        assert!(
            k.entry_speed > 0.9 * vt && k.entry_speed <= vt * 1.001,
            "{vt} {k:?}"
        );
    }

    /// The stand-in against the simulated camera's flights (`dem::flight`): the same sphere
    /// released from the tip reaches the substrate at the same time and speed.
    #[test]
    fn stand_in_matches_the_dem_flight_of_the_same_sphere() {
        use crate::dem::body::RigidBody;
        use crate::dem::drop::Impactor;
        use crate::dem::flight::Flyer;
        use crate::dem::material::ContactMaterial;
        use crate::dem::shape::{Shape, Sphere};
        let f = Flight::default();
        let material = ContactMaterial {
            density: f.density_kg_m3,
            ..ContactMaterial::default()
        };
        let shape = Shape::Sphere(Sphere {
            radius: f.diameter_m / 2.0,
        });
        let imp = Impactor::new(shape, material).unwrap();
        let fl = Flyer::new(&imp, Air::default());
        let h = f.drop_height_m + f.substrate_depth_m;
        let mut b = RigidBody::new(imp.mass, imp.inertia);
        b.x = Vector3::new(0.0, h + f.diameter_m / 2.0, 0.0);
        let times: Vec<f64> = (1..=4000).map(|i| f64::from(i) * 2e-4).collect();
        let flight = fl.fly(b, 0.0, &times, &|_, n| n >= 1);
        let hit = &flight.impacts[0];
        let k = Kinematics::of(&f);
        let (t_stand_in, _) = fall(&f, h, 0.0);
        assert!((hit.outcome.v1.norm() - k.impact_speed).abs() / k.impact_speed < 0.01);
        let t = hit.touch.t;
        assert!((t - t_stand_in).abs() < 2e-3, "{t} vs {t_stand_in}");
    }

    #[test]
    fn without_drag_the_fall_is_free_fall() {
        let f = Flight {
            density_kg_m3: 1e12,
            ..Flight::default()
        };
        let (t, v) = fall(&f, 0.15, 0.0);
        assert!((t - (2.0 * 0.15 / G).sqrt()).abs() < 1e-4);
        assert!((v - (2.0 * G * 0.15).sqrt()).abs() < 1e-3);
        assert!((rebound_flight(&f, 1.0) - 2.0 / G).abs() < 1e-4);
    }
}
