//! `analyse`: the rebound command line. One module per subcommand; each parses its flags, calls the
//! library, and prints.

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
enum Command {}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {}
}
