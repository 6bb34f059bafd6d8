//! DEM verification against analytical solutions and the Chung & Ooi (2011) benchmark tests.

use nalgebra::{UnitQuaternion, Vector3};
use rebound_host::dem::contact::hertz;
use rebound_host::dem::drop::{ImpactOutcome, ImpactStart, Impactor, impact};
use rebound_host::dem::material::{ContactMaterial, DampingMass, Elastic, NormalForce};
use rebound_host::dem::shape::{Clump, Shape, Sphere, Superquadric};

const RIGID: Elastic = Elastic {
    youngs: f64::INFINITY,
    poisson: 0.0,
};

fn hit(imp: &Impactor, v: Vector3<f64>) -> ImpactOutcome {
    let o = impact(
        imp,
        &ImpactStart {
            orientation: UnitQuaternion::identity(),
            velocity: v,
            spin: Vector3::zeros(),
        },
    );
    assert!(o.finished);
    o
}

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

/// Chung & Ooi Test 2: elastic normal impact of an aluminium alloy sphere on a rigid plane.
fn al_alloy() -> ContactMaterial {
    ContactMaterial {
        particle: Elastic {
            youngs: 70e9,
            poisson: 0.3,
        },
        wall: RIGID,
        friction: 0.0,
        cor: 1.0,
        density: 2699.0,
        normal_force: NormalForce::Tensile,
        damping_mass: DampingMass::Body,
    }
}

#[test]
fn undamped_hertz_contact_time_overlap_and_force() {
    // Chung & Ooi Test 2: t_c = 732 us, F_max = 11.37 kN.
    let mut imp = Impactor::new(Shape::Sphere(Sphere { radius: 0.1 }), al_alloy()).unwrap();
    imp.steps_per_contact = 400.0;
    let o = hit(&imp, Vector3::new(0.0, -0.2, 0.0));
    assert!(rel(o.contact_time, 732e-6) < 0.01, "t_c {}", o.contact_time);
    assert!(rel(o.peak_force, 11.37e3) < 0.01, "F {}", o.peak_force);
    let (m, e) = (imp.mass, imp.law.e_star);
    assert!(rel(o.max_overlap, hertz::max_overlap(m, 0.1, e, 0.2)) < 0.01);
    assert!(rel(o.contact_time, hertz::contact_time(m, 0.1, e, 0.2)) < 0.01);
    assert!(rel(o.v2.y, 0.2) < 1e-3);
    // The paper's particle (d = 137 um, Table 1 material, both sides maltodextrin).
    let seed = ContactMaterial {
        cor: 1.0,
        ..ContactMaterial::default()
    };
    seed.validate().unwrap();
    let mut imp = Impactor::new(Shape::Sphere(Sphere { radius: 68.5e-6 }), seed).unwrap();
    imp.steps_per_contact = 400.0;
    let o = hit(&imp, Vector3::new(0.0, -0.635, 0.0));
    assert!(
        o.contact_time > 14.5e-6 && o.contact_time < 15.1e-6,
        "{}",
        o.contact_time
    );
    let d_ref = hertz::max_overlap(imp.mass, 68.5e-6, imp.law.e_star, 0.635);
    assert!(rel(o.max_overlap, d_ref) < 0.01 && (o.max_overlap - 3.15e-6).abs() < 0.1e-6);
    let f_ref = 4.0 / 3.0 * imp.law.e_star * 68.5e-6f64.sqrt() * d_ref.powf(1.5);
    assert!(rel(o.peak_force, f_ref) < 0.01);
}

#[test]
fn chung_ooi_test3_tensile_law_returns_the_input_restitution() {
    for k in 2..=10 {
        let e_in = f64::from(k) / 10.0;
        let m = ContactMaterial {
            cor: e_in,
            ..al_alloy()
        };
        let imp = Impactor::new(Shape::Sphere(Sphere { radius: 0.1 }), m).unwrap();
        let o = hit(&imp, Vector3::new(0.0, -0.2, 0.0));
        let e_out = o.v2.y / 0.2;
        assert!((e_out - e_in).abs() < 0.005 * e_in, "{e_in} -> {e_out}");
    }
}

fn alumina() -> Impactor {
    let m = ContactMaterial {
        particle: Elastic {
            youngs: 380e9,
            poisson: 0.23,
        },
        wall: RIGID,
        friction: 0.092,
        cor: 0.98,
        density: 4000.0,
        normal_force: NormalForce::Tensile,
        damping_mass: DampingMass::Body,
    };
    Impactor::new(Shape::Sphere(Sphere { radius: 2.5e-3 }), m).unwrap()
}

fn oblique(imp: &Impactor, speed: f64, deg: f64) -> ImpactOutcome {
    let th = deg.to_radians();
    hit(imp, Vector3::new(speed * th.sin(), -speed * th.cos(), 0.0))
}

#[test]
fn chung_ooi_test4_oblique_alumina_sphere() {
    let imp = alumina();
    // (incidence deg, tangential COR, rebound spin rad/s or NaN where none is published)
    let published = [
        (5.0, 0.948, f64::NAN),
        (20.0, 0.616, f64::NAN),
        (30.0, 0.684, -617.0),
        (50.0, 0.845, -457.0),
        (85.0, 0.983, -63.0),
    ];
    for (deg, et, spin) in published {
        let o = oblique(&imp, 3.9, deg);
        let et_sim = o.v2.x / o.v1.x;
        assert!(rel(et_sim, et) < 0.03, "{deg} deg: et {et_sim} vs {et}");
        if spin.is_finite() {
            assert!(
                rel(o.w2.z, spin) < 0.03,
                "{deg} deg: spin {} vs {spin}",
                o.w2.z
            );
        }
    }
}

#[test]
fn gross_sliding_limit_of_a_solid_sphere() {
    let imp = alumina();
    let (mu, e) = (0.092, 0.98);
    for deg in [45.0f64, 60.0, 75.0] {
        let o = oblique(&imp, 3.9, deg);
        let (vt1, vn1) = (o.v1.x, -o.v1.y);
        assert!(vt1 / vn1 > 3.5 * mu * (1.0 + e));
        let vt2 = vt1 - mu * (1.0 + e) * vn1;
        let r_omega = 2.5 * mu * (1.0 + e) * vn1;
        assert!(rel(o.v2.x, vt2) < 0.01, "{deg}: {} vs {vt2}", o.v2.x);
        assert!(rel(-o.w2.z * 2.5e-3, r_omega) < 0.01, "{deg}: spin");
    }
}

fn paper_sphere(nf: NormalForce) -> Impactor {
    let m = ContactMaterial {
        normal_force: nf,
        ..ContactMaterial::default()
    };
    Impactor::new(Shape::Sphere(Sphere { radius: 68.5e-6 }), m).unwrap()
}

#[test]
fn normal_force_variants_give_the_documented_sphere_restitution() {
    let v = Vector3::new(0.0, -0.635, 0.0);
    let e = |nf| {
        let o = hit(&paper_sphere(nf), v);
        o.v2.y / 0.635
    };
    let tensile = e(NormalForce::Tensile);
    assert!((tensile - 0.536).abs() < 0.002, "{tensile}");
    let clamped = e(NormalForce::Clamped);
    assert!((clamped - 0.579).abs() < 0.003, "{clamped}");
    let corrected = e(NormalForce::ClampedCorrected);
    assert!((corrected - 0.536).abs() < 0.002, "{corrected}");
}

#[test]
fn one_sphere_clump_and_spherical_superquadric_equal_the_sphere() {
    let r = 68.5e-6;
    let m = ContactMaterial::default();
    let v = Vector3::new(0.07, -0.635, 0.01);
    let sphere = hit(
        &Impactor::new(Shape::Sphere(Sphere { radius: r }), m).unwrap(),
        v,
    );
    let clump = Clump::new(&[(Vector3::new(1e-3, 2e-3, -5e-4), r)]).unwrap();
    let sq = Superquadric::new(r, r, r, 2.0, 2.0).unwrap();
    for shape in [Shape::Clump(clump), Shape::Superquadric(sq)] {
        let o = hit(&Impactor::new(shape.clone(), m).unwrap(), v);
        assert!(
            (o.v2 - sphere.v2).norm() < 1e-9 * sphere.v2.norm(),
            "{shape:?}"
        );
        assert!(
            (o.w2 - sphere.w2).norm() < 1e-7 * sphere.w2.norm(),
            "{shape:?}"
        );
    }
    assert!(sphere.w2.z < 0.0 && sphere.v2.x < 0.07);
}

#[test]
fn elastic_frictionless_impacts_of_irregular_bodies_keep_their_energy() {
    use crate::support::builtin;
    use rebound_host::dem::shape::Model;
    let m = ContactMaterial {
        cor: 1.0,
        friction: 0.0,
        ..ContactMaterial::default()
    };
    for model in [Model::MultiSphere, Model::Superquadric] {
        let imp = Impactor::new(builtin("P1", model), m).unwrap();
        // Clumps: a conservative force field, so only the integrator's error remains. The
        // superquadric's R* follows the curvature at the moving contact point, which makes its
        // Hertz force non-conservative (the same holds for LIGGGHTS' superquadrics); a finer step
        // does not change that part (checked: 800 steps per contact give the same energy).
        let tolerance = match model {
            Model::MultiSphere => 2e-3,
            Model::Superquadric => 1.5e-2,
        };
        for k in 0..5 {
            let q = UnitQuaternion::from_euler_angles(
                0.4 * f64::from(k) + 0.3,
                1.1,
                0.2 - 0.3 * f64::from(k),
            );
            let o = impact(
                &imp,
                &ImpactStart {
                    orientation: q,
                    velocity: Vector3::new(0.05, -0.635, 0.0),
                    spin: Vector3::zeros(),
                },
            );
            let ke1 = 0.5 * imp.mass * o.v1.norm_squared();
            let rot = o.final_orientation.to_rotation_matrix();
            let i_world = rot.matrix()
                * nalgebra::Matrix3::from_diagonal(&imp.inertia)
                * rot.matrix().transpose();
            let ke2 = 0.5 * imp.mass * o.v2.norm_squared() + 0.5 * o.w2.dot(&(i_world * o.w2));
            assert!(rel(ke2, ke1) < tolerance, "{model:?} {k}: {ke2} vs {ke1}");
            // Not trivial: the off-centre contact turned part of the energy into spin.
            assert!(o.w2.norm() > 10.0, "{model:?} {k}: spin {}", o.w2.norm());
        }
    }
}
