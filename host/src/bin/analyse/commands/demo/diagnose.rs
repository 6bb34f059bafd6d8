//! The demo's last step: a short sim-to-real diagnosis of the paper's Table 4 tablet measurement
//! (summary mode) against the multi-sphere P1 model observed through the lens stand-in.

use rebound_host::camera::Observation;
use rebound_host::dem::shape::{ClumpMass, Model};
use rebound_host::diagnose::Options;
use rebound_host::diagnose::measured::load;
use rebound_host::diagnose::report::short;
use rebound_host::diagnose::run::diagnose_counted;
use rebound_host::particle::resolve::resolve_shape;
use rebound_host::simulation::effects::Setup;

pub fn run() -> anyhow::Result<()> {
    println!(
        "\n== sim-to-real diagnosis: the paper's Table 4 (tablet) against ms P1 through the lens =="
    );
    // The paper's table is built into the binary (`--measured paper:tablet`).
    let m = load(std::path::Path::new("paper:tablet"), None)?;
    let shape = resolve_shape("P1", Model::MultiSphere, ClumpMass::SumOfSpheres)?.0;
    let setup = Setup::jiang2019(shape, Observation::StandIn);
    let opt = Options {
        n_sim: 300,
        boot: 50,
        perms: 99,
        grid: 4,
        refine: 3,
        pairs: false,
        ..Options::default()
    };
    let bar = crate::args::progress::labelled(
        opt.candidates.len() as u64,
        "candidates fitted",
        "diagnosis",
    );
    let d = diagnose_counted(&setup, &m, &opt, &|| bar.inc(1));
    bar.finish_and_clear();
    let (d, _) = d?;
    print!("{}", short(&d));
    println!("(full run: analyse diagnose --measured paper:tablet --out DIR)");
    Ok(())
}
