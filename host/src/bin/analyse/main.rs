//! `analyse`: the rebound command line. One module per subcommand; each parses its flags, calls the
//! library, and prints.

mod bench;
mod bench_dem;
mod demo;
mod demo_dem;
mod diagnose;
mod merge;
mod model_args;
mod simulate;
mod simulate_effects;

use clap::{Parser, Subcommand};

#[derive(Debug, Parser)]
#[command(
    name = "analyse",
    version,
    about = "Coefficient of restitution of irregular particles: PTV analyser, DEM, simulated camera"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// The whole chain on built-in defaults.
    Demo(demo::Args),
    /// Benchmarks; the last line of output is JSON with the figures.
    Bench(bench::Args),
    /// DEM batch of the seed's drop experiment: writes collisions.csv and summary.json.
    Simulate(simulate::Args),
    /// Sim-to-real gap: where it lies, which unmodelled effect explains it, how far it shrinks.
    Diagnose(diagnose::Args),
    /// Join the outputs of `simulate --shard K/N` runs into what one run would have written.
    Merge(merge::Args),
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Demo(a) => demo::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Merge(a) => merge::run(a),
        Command::Diagnose(a) => diagnose::run(a),
    }
}
