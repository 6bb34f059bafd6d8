//! The demo's DEM part: a short batch for P1 with both shape models, printed beside the paper's
//! Table 5 / Table 7 values (reference/paper.toml, `simulated.ms.P1` and `simulated.sq.P1`).

use rebound_host::dem::drop::{VN_DEFAULT, VT_DEFAULT};
use rebound_host::dem::material::ContactMaterial;
use rebound_host::dem::shape::{ClumpMass, Model};
use rebound_host::particle::resolve::resolve_shape;
use rebound_host::simulation::batch::Batch;

const IMPACTS: u64 = 200;

/// The paper's Table 5/7, P1, 1000 particles: (observable, [mean, cv %, x50, span]) for ms and sq.
const PAPER_P1: [(&str, [f64; 4], [f64; 4]); 4] = [
    (
        "e",
        [0.488, 14.79, 0.496, 0.323],
        [0.531, 5.48, 0.526, 0.072],
    ),
    (
        "en",
        [0.311, 41.44, 0.315, 1.116],
        [0.423, 23.09, 0.437, 0.563],
    ),
    (
        "omega2",
        [343.0, 42.98, 223.0, 1.293],
        [154.0, 54.74, 143.0, 1.577],
    ),
    (
        "dtheta",
        [29.96, 42.36, 29.38, 1.182],
        [10.88, 86.76, 8.59, 2.554],
    ),
];

pub fn run() -> anyhow::Result<()> {
    println!(
        "DEM: {IMPACTS} impacts of P1 per model (the paper's Table 1 material, Table 4 velocities)"
    );
    for model in [Model::MultiSphere, Model::Superquadric] {
        let (shape, shape_note) = resolve_shape("P1", model, ClumpMass::SumOfSpheres)?;
        let batch = Batch {
            model,
            shape_name: "P1".into(),
            shape,
            shape_note,
            clump_mass: ClumpMass::SumOfSpheres,
            material: ContactMaterial::default(),
            seed: 1,
            n: IMPACTS,
            vn: VN_DEFAULT,
            vt: VT_DEFAULT,
            shard: None,
        };
        let bar = crate::args::progress::labelled(IMPACTS, "impacts", model.name());
        let run = batch.run(&|| bar.inc(1));
        bar.finish_and_clear();
        let (_, s) = run?;
        println!(
            "\n{} P1: {} impacts in {:.2} s{}",
            model.name(),
            s.finished,
            s.wall_time_s,
            batch
                .shape_note
                .as_deref()
                .map_or(String::new(), |n| format!("\n  note: {n}"))
        );
        println!(
            "  observable   mean (paper)       cv % (paper)     x50 (paper)        span (paper)"
        );
        for (name, ms, sq) in PAPER_P1 {
            let paper = if model == Model::MultiSphere { ms } else { sq };
            if let Some(Some(d)) = s.observables.get(name) {
                println!(
                    "  {name:9} {:8.3} ({:7.3})  {:6.2} ({:6.2})  {:8.3} ({:7.3})  {:6.3} ({:6.3})",
                    d.mean, paper[0], d.cv, paper[1], d.x50, paper[2], d.span, paper[3]
                );
            }
        }
        if let (Some(Some(ns)), Some(Some(rs))) =
            (s.contacts.get("ns_c"), s.contacts.get("rs_c_um"))
        {
            println!(
                "  contacts: ns_c mean {:.3} (paper P1 1.506), rs_c mean {:.1} um (paper P1 21.6)",
                ns.mean, rs.mean
            );
        }
    }
    Ok(())
}
