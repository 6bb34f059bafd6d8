//! `analyse`: the rebound command line, in cargo's layout: this file holds the command tree and the
//! dispatch, `args/` the flags several commands share (declared once), `commands/` one module per
//! command (`bench/` and `demo/` one per part). Each command is an `Args` and a `run` that checks
//! the flags, calls `rebound_host` and prints; everything else is in the library.
//!
//! `analyse diagnose` keeps its three modes as flags (`--measured F --out D`, `--self-check`,
//! `--list-effects`): scripts and the documentation use them, and the modes share the model flags.

mod args;
mod commands;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use rebound_host::report::provenance::Provenance;

use commands::{bench, demo, diagnose, feeder, frames, merge, records, render, shape, simulate};

/// `analyse --version`: the package version and the commit of the build.
const VERSION_TEXT: &str = concat!(
    env!("CARGO_PKG_VERSION"),
    " (git ",
    env!("REBOUND_GIT"),
    ")"
);

#[derive(Debug, Parser)]
#[command(
    name = "analyse",
    version = VERSION_TEXT,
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
    /// DEM batch of the paper's drop experiment: writes collisions.csv and summary.json.
    Simulate(simulate::Args),
    /// Sim-to-real gap: where it lies, which unmodelled effect explains it, how far it shrinks.
    Diagnose(diagnose::Args),
    /// Join the outputs of `simulate --shard K/N` (or `diagnose --self-check --shard K/N`) runs
    /// into what one run would have written.
    Merge(merge::Args),
    /// Run the shared analyser on recorded frames (PGM/TIFF/PNG folders, multi-page TIFF) and
    /// write the analysis folder: collisions.csv, tracks.csv, frames.csv, summary.json, report.txt,
    /// plots.
    Frames(frames::Args),
    /// Decode a record stream (firmware serial capture, file or `-` for stdin) into the analysis
    /// folder: collisions.csv, tracks.csv, frames.csv, summary.json, report.txt, plots.
    Records(records::Args),
    /// Closed-loop feeder-rate tuning in simulation: the controller against fixed frequencies;
    /// writes feeder.json and plots.
    Feeder(feeder::Args),
    /// Silhouette (image, CT stack or built-in P1-P3) -> multi-sphere clump and superquadric.
    Shape(shape::Args),
    /// Simulated camera frames of a scenario (16-bit PGM) with ground truth.
    Render(render::Args),
}

/// Errors are printed as one line of text (each cause once: the library's messages already hold
/// the text of their source), never as Rust Debug text or a backtrace.
fn main() -> std::process::ExitCode {
    // A closed stdout (`analyse ... | head`) ends the process quietly, as it does other Unix
    // tools, instead of panicking in `println!`; `--out` is then either as it was or complete
    // (the run's folder is renamed into place whole).
    sigpipe::reset();
    let definition = Cli::command();
    let matches = definition.clone().get_matches();
    let cli = Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    let provenance = args::provenance::of(&definition, &matches);
    match run(cli.command, provenance) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("Error: {}", message(&e));
            std::process::ExitCode::FAILURE
        }
    }
}

/// The error and those of its causes whose text it does not already hold.
fn message(e: &anyhow::Error) -> String {
    let mut text = e.to_string();
    for cause in e.chain().skip(1) {
        let c = cause.to_string();
        if !text.contains(&c) {
            text.push_str(": ");
            text.push_str(&c);
        }
    }
    text
}

/// Each command with the provenance of its results (the commands that write no result file
/// ignore it).
fn run(command: Command, p: Provenance) -> anyhow::Result<()> {
    match command {
        Command::Demo => demo::run(),
        Command::Bench { which } => bench::run(which),
        Command::Simulate(a) => simulate::run(a, p),
        Command::Merge(a) => merge::run(a, p),
        Command::Diagnose(a) => diagnose::run(a, p),
        Command::Frames(a) => frames::run(a, p),
        Command::Records(a) => records::run(a, p),
        Command::Feeder(a) => feeder::run(a, p),
        Command::Shape(a) => shape::run(a, p),
        Command::Render(a) => render::run(a, p),
    }
}

/// `analyse ARGS` parsed as the command line would be (for the commands' tests).
#[cfg(test)]
fn parse(args: &[&str]) -> Result<Command, clap::Error> {
    Cli::try_parse_from(std::iter::once("analyse").chain(args.iter().copied())).map(|c| c.command)
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    #[test]
    fn an_error_is_printed_once_with_the_causes_it_lacks() {
        let io = std::io::Error::from(std::io::ErrorKind::NotFound);
        let text = io.to_string();
        let e = anyhow::Error::new(io).context(format!("a.csv: {text}"));
        assert_eq!(super::message(&e), format!("a.csv: {text}"));
        let e = anyhow::anyhow!("inner").context("writing out");
        assert_eq!(super::message(&e), "writing out: inner");
    }

    /// Every option of every command and benchmark says what it is (and so its unit).
    #[test]
    fn every_option_has_help_text() {
        fn walk(c: &clap::Command, path: &str, missing: &mut Vec<String>) {
            for a in c.get_arguments() {
                let id = a.get_id().as_str();
                if !matches!(id, "help" | "version") && !a.is_hide_set() && a.get_help().is_none() {
                    missing.push(format!("{path} {id}"));
                }
            }
            for sub in c.get_subcommands() {
                walk(sub, &format!("{path} {}", sub.get_name()), missing);
            }
        }
        let mut missing = Vec::new();
        walk(&super::Cli::command(), "analyse", &mut missing);
        assert!(missing.is_empty(), "options without help: {missing:?}");
    }

    #[test]
    fn the_command_line_is_consistent() {
        // clap's own checks: every `mut_arg` names a flag that exists, no clashing names, ...
        super::Cli::command().debug_assert();
    }
}
