//! `analyse records FILE|- --out DIR`: decode a record stream and write the analysis folder.

use std::io::{BufReader, Read};
use std::path::PathBuf;

use anyhow::{Context, Result};
use rebound_host::analysis::output::write_outputs;
use rebound_host::analysis::record_stream::{decode_stream, describe_stats, stream_drops};

use crate::args::out::check_out_dir;
use crate::args::report::{ReportArgs, UnitArgs};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The record stream: a file, or `-` for standard input.
    pub input: PathBuf,
    #[command(flatten)]
    pub units: UnitArgs,
    #[command(flatten)]
    pub report: ReportArgs,
}

pub fn run(args: Args) -> Result<()> {
    let units = args.units.units()?;
    let opts = args.report.options()?;
    check_out_dir(&args.report.out)?;
    let name = args.input.display().to_string();
    let input: Box<dyn Read> = if name == "-" {
        Box::new(std::io::stdin().lock())
    } else {
        let file =
            std::fs::File::open(&args.input).with_context(|| format!("{name}: cannot open"))?;
        Box::new(BufReader::new(file))
    };
    let decoded = decode_stream(input, &name)?;
    eprintln!("{name}: {}", describe_stats(&decoded.stats, decoded.bytes));
    if decoded.stats.records == 0 {
        eprintln!("{name}: warning: no record decoded (is this a record stream?)");
    }
    let written = write_outputs(
        &decoded.rows,
        &units,
        &stream_drops(&decoded.stats),
        &args.report.out,
        &opts,
    )?;
    args.report.print(&written);
    Ok(())
}
