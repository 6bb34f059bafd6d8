//! `analyse`: the rebound command line. One module per subcommand; each parses its flags, calls the
//! library, and prints.

mod bench;
mod bench_shape;
mod shape;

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
    /// Silhouette (image, CT stack or built-in P1-P3) -> multi-sphere clump and superquadric.
    Shape(shape::ShapeArgs),
    /// Benchmarks (last output line: JSON with the figures).
    Bench(bench::Args),
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Shape(args) => shape::run(args),
        Command::Bench(args) => bench::run(args),
    }
}
