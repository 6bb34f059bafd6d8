//! The statistical stand-in of the camera against the rendered lens it stands in for, on the same
//! kind of particles (hundreds of rendered impacts).

use rebound_host::camera::Observation;
use rebound_host::camera::lens::{Lens, LensConfig};
use rebound_host::collisions::CollisionRow;
use rebound_host::dem::shape::Model;
use rebound_host::effects::Effects;
use rebound_host::simulation::effects::{Setup, qualified_rows, simulate};
use rebound_host::simulation::rendered::camera_rows;

use crate::support::builtin;

/// The stand-in's net spin before impact and blob aspect follow the rendered lens on the same
/// kind of particles (the stand-in's NET_SPIN_JITTER_REV_S is calibrated on it).
#[test]
fn stand_in_matches_the_rendered_lens() {
    let setup = Setup::jiang2019(builtin("P1", Model::Superquadric), Observation::StandIn);
    let lens = Lens::new(LensConfig::default());
    let rendered = camera_rows(&setup, &Effects::default(), 5, 0..400, &lens).unwrap();
    let stand_in = qualified_rows(&simulate(&setup, &Effects::default(), 5, 0..400).unwrap());
    assert!(
        rendered.len() >= 30 && stand_in.len() >= 30,
        "{} rendered, {} stand-in qualified",
        rendered.len(),
        stand_in.len()
    );
    let mean = |r: &[CollisionRow], f: fn(&CollisionRow) -> f64| {
        r.iter().map(f).sum::<f64>() / r.len() as f64
    };
    let rms = |r: &[CollisionRow]| mean(r, |x| x.omega1 * x.omega1).sqrt();
    let (a, b) = (rms(&rendered), rms(&stand_in));
    assert!(
        b / a > 0.7 && b / a < 1.4,
        "net spin RMS {a} rendered vs {b} stand-in"
    );
    let (a, b) = (mean(&rendered, |x| x.aspect), mean(&stand_in, |x| x.aspect));
    assert!(
        (b / a - 1.0).abs() < 0.05,
        "aspect {a} rendered vs {b} stand-in"
    );
}
