//! `analyse bench NAME`: benchmarks; the last line of output is JSON with the figures.

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Which benchmark.
    #[arg(value_enum)]
    name: Name,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum Name {
    /// 1000 impacts of the 51-sphere clump and of the superquadric.
    Dem,
    /// Full-frame rendering of the simulated camera (about 40 particles in view).
    Render,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    match args.name {
        Name::Dem => super::bench_dem::run(),
        Name::Render => super::bench_render::run(),
    }
}
