//! `analyse records FILE|- --out DIR`: decode a record stream and write the analysis folder.

use std::io::{BufReader, Read};
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use rebound_host::analysis::output::write_outputs;
use rebound_host::analysis::record_stream::{decode_stream, describe_stats, stream_drops};

use rebound_host::report::provenance::Provenance;

use crate::args::out::OutDir;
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

pub fn run(args: Args, provenance: Provenance) -> Result<()> {
    let units = args.units.units()?;
    let opts = args.report.options(provenance)?;
    let name = args.input.display().to_string();
    let inputs = if name == "-" {
        Vec::new()
    } else {
        vec![args.input.clone()]
    };
    let mut out = OutDir::prepare(&args.report.out, "records", &inputs)?;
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
        // Nothing to analyse: an empty-looking analysis folder would read as "no impacts".
        bail!(
            "{name}: no record decoded from {} bytes: this is not a record stream (COBS frames \
             with CRC-32, as `frames --records` and the firmware write); nothing was written",
            decoded.bytes
        );
    }
    let written = write_outputs(
        &decoded.rows,
        &units,
        &stream_drops(&decoded.stats),
        out.path()?,
        &opts,
    )?;
    out.commit()?;
    args.report.print(&written);
    Ok(())
}
