//! `analyse`: the rebound command line. One module per subcommand; each parses its flags, calls the
//! library, and prints.

mod records;
mod report_args;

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
    /// Decode a record stream (firmware serial capture, file or `-` for stdin) into the analysis
    /// folder: collisions.csv, tracks.csv, frames.csv, summary.json, report.txt, plots.
    Records(records::RecordsArgs),
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Records(args) => records::run(&args),
    }
}
