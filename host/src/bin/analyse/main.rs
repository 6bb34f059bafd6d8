//! `analyse`: the rebound command line. One module per subcommand; each parses its flags, calls the
//! library, and prints.

mod bench;
mod demo;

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
    /// The whole chain on built-in defaults (grows with each capability).
    Demo,
    /// Benchmarks; the last line of output is JSON with the figures.
    Bench {
        #[command(subcommand)]
        which: bench::Which,
    },
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Demo => demo::run(),
        Command::Bench { which } => bench::run(which),
    }
}
