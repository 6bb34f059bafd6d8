//! `analyse`: the rebound command line. One module per subcommand; each parses its flags, calls the
//! library, and prints.

mod bench;
mod bench_dem;
mod bench_render;
mod demo;
mod demo_dem;
mod merge;
mod records;
mod render;
mod report_args;
mod simulate;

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
    /// Join the outputs of `simulate --shard K/N` runs into what one run would have written.
    Merge(merge::Args),
    /// Decode a record stream (firmware serial capture, file or `-` for stdin) into the analysis
    /// folder: collisions.csv, tracks.csv, frames.csv, summary.json, report.txt, plots.
    Records(records::RecordsArgs),
    /// Simulated camera frames of a scenario (16-bit PGM) with ground truth.
    Render(render::Args),
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Demo(a) => demo::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Merge(a) => merge::run(a),
        Command::Records(args) => records::run(&args),
        Command::Render(a) => render::run(a),
    }
}
