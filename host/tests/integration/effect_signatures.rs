//! Each unmodelled effect's signature on the paper's drop experiment: hundreds of simulated impacts
//! of the built-in multi-sphere P1 with and without the effect (common random numbers: the same
//! seed with and without it).

use rebound_host::camera::Observation;
use rebound_host::collisions::CollisionRow;
use rebound_host::dem::drop::{Spread, VN_DEFAULT};
use rebound_host::dem::shape::Model;
use rebound_host::effects::{Effect, Effects};
use rebound_host::simulation::effects::{Setup, qualified_rows, simulate};

use crate::support::builtin;

fn setup(vn: Spread, lens: bool) -> Setup {
    let observation = if lens {
        Observation::StandIn
    } else {
        Observation::Ideal
    };
    Setup {
        vn,
        ..Setup::jiang2019(builtin("P1", Model::MultiSphere), observation)
    }
}

fn rows(s: &Setup, fx: Effects) -> Vec<CollisionRow> {
    qualified_rows(&simulate(s, &fx, 11, 0..300).unwrap())
}

fn mean(r: &[CollisionRow], f: fn(&CollisionRow) -> f64) -> f64 {
    r.iter().map(f).sum::<f64>() / r.len() as f64
}

fn sd(r: &[CollisionRow], f: fn(&CollisionRow) -> f64) -> f64 {
    let m = mean(r, f);
    (r.iter().map(|x| (f(x) - m).powi(2)).sum::<f64>() / (r.len() - 1) as f64).sqrt()
}

fn off() -> Effects {
    Effects::default()
}

#[test]
fn roughness_widens_dtheta() {
    let s = setup(VN_DEFAULT, false);
    let (a, b) = (
        rows(&s, off()),
        rows(&s, off().with(Effect::SubstrateRoughness, 15.0)),
    );
    assert!(
        mean(&b, |r| r.dtheta) > 1.1 * mean(&a, |r| r.dtheta),
        "{} {}",
        mean(&a, |r| r.dtheta),
        mean(&b, |r| r.dtheta)
    );
    assert!(sd(&b, |r| r.dtheta) > sd(&a, |r| r.dtheta));
}

#[test]
fn adhesion_lowers_en_most_at_low_impact_speed() {
    let drop = |v: f64| {
        let s = setup(Spread { mean: v, sd: 0.0 }, false);
        let a = mean(&rows(&s, off()), |r| r.en);
        let b = mean(&rows(&s, off().with(Effect::Adhesion, 0.2)), |r| r.en);
        1.0 - b / a
    };
    let (slow, fast) = (drop(0.3), drop(1.0));
    assert!(fast > 0.01, "adhesion must lower en: {fast}");
    assert!(slow > 1.3 * fast, "slow {slow} fast {fast}");
}

#[test]
fn plasticity_lowers_en_most_at_high_impact_speed() {
    let drop = |v: f64| {
        let s = setup(Spread { mean: v, sd: 0.0 }, false);
        let a = mean(&rows(&s, off()), |r| r.en);
        let b = mean(&rows(&s, off().with(Effect::Plasticity, 10.0)), |r| r.en);
        1.0 - b / a
    };
    let (slow, fast) = (drop(0.3), drop(1.0));
    assert!(slow > 0.05 && fast > slow, "slow {slow} fast {fast}");
}

#[test]
fn rolling_resistance_lowers_spin() {
    let s = setup(VN_DEFAULT, false);
    let a = mean(&rows(&s, off()), |r| r.omega2);
    let b = mean(&rows(&s, off().with(Effect::RollingResistance, 0.2)), |r| {
        r.omega2
    });
    assert!(b < 0.9 * a, "{a} {b}");
}

#[test]
fn initial_spin_is_mostly_forgotten_but_trips_the_tumbling_filter() {
    // Spin about z lies in the wall's tangent plane: friction (mu = 0.5) brings the contact to
    // rolling, so the rebound spin hardly remembers it; the pre-impact tumbling shows in the lens.
    let s = setup(VN_DEFAULT, false);
    let a = rows(&s, off());
    let b = rows(&s, off().with(Effect::InitialSpin, 50.0));
    let (ma, mb) = (mean(&a, |r| r.omega2), mean(&b, |r| r.omega2));
    assert!((mb / ma - 1.0).abs() < 0.15, "{ma} {mb}");
    let lensed = setup(VN_DEFAULT, true);
    let (qa, qb) = (
        rows(&lensed, off()).len(),
        rows(&lensed, off().with(Effect::InitialSpin, 60.0)).len(),
    );
    assert!((qb as f64) < 0.95 * qa as f64, "{qa} {qb}");
    // What is left after the filter shows as net spin before impact, well above the lens's
    // 10 rev/s of jitter: 30 rev/s RMS is ~17 rev/s about the optical axis.
    let rms = |r: &[CollisionRow]| mean(r, |x| x.omega1 * x.omega1).sqrt();
    let (wa, wb) = (
        rms(&rows(&lensed, off())),
        rms(&rows(&lensed, off().with(Effect::InitialSpin, 30.0))),
    );
    assert!(wa < 13.0 && wb > 1.4 * wa, "{wa} {wb}");
}

#[test]
fn shape_population_widens_e_en_and_the_blob_aspect() {
    // With the 48-sphere P1 the stretch widens e by 7-15 % and en by 1-4 % (seeds 11-13, 300 and
    // 1000 particles); the 30-sphere P1 of the 1 um grid widened en by more than 5 %.
    let s = setup(VN_DEFAULT, false);
    let a = rows(&s, off());
    let c = rows(&s, off().with(Effect::ShapePopulation, 0.4));
    assert!(
        sd(&c, |r| r.e) > 1.05 * sd(&a, |r| r.e),
        "{} {}",
        sd(&a, |r| r.e),
        sd(&c, |r| r.e)
    );
    assert!(
        sd(&c, |r| r.en) > sd(&a, |r| r.en),
        "{} {}",
        sd(&a, |r| r.en),
        sd(&c, |r| r.en)
    );
    // The camera sees the stretched shapes directly: the blobs' aspect spreads.
    let lensed = setup(VN_DEFAULT, true);
    let (a, c) = (
        rows(&lensed, off()),
        rows(&lensed, off().with(Effect::ShapePopulation, 0.2)),
    );
    assert!(
        sd(&c, |r| r.aspect) > 1.3 * sd(&a, |r| r.aspect),
        "{} {}",
        sd(&a, |r| r.aspect),
        sd(&c, |r| r.aspect)
    );
}

#[test]
fn drag_and_lens_change_what_the_camera_reports() {
    let s = setup(VN_DEFAULT, false);
    let a = rows(&s, off());
    let d = rows(&s, off().with(Effect::Drag, 1.0));
    assert!(mean(&d, |r| r.en) < 0.97 * mean(&a, |r| r.en));
    // Same physics, the lens adds spin jitter and rejects tumbling / defocused particles.
    let l = simulate(&s, &off().with(Effect::Lens, 1.0), 11, 0..300).unwrap();
    let q = qualified_rows(&l);
    assert!(q.len() < 300 && q.len() > 30, "{}", q.len());
    let lensed = setup(VN_DEFAULT, true);
    let key = |r: &[CollisionRow]| -> Vec<(u64, f64, f64)> {
        r.iter().map(|x| (x.track, x.e, x.omega2)).collect()
    };
    assert_eq!(key(&rows(&lensed, off())), key(&q));
}
