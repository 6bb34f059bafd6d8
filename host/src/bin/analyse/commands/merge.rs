//! `analyse merge`: join sharded `simulate` outputs.

use std::path::PathBuf;

use anyhow::Context;
use rebound_host::simulation::output::{merge, write};

use crate::args::out::check_out_dir;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output directories of `simulate --shard K/N`, all N of them, any order.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    #[arg(long)]
    out: PathBuf,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    check_out_dir(&a.out)?;
    let dirs: Vec<&std::path::Path> = a.dirs.iter().map(PathBuf::as_path).collect();
    let (table, summary) = merge(&dirs)?;
    write(&a.out, &table, &summary).with_context(|| format!("writing {}", a.out.display()))?;
    println!(
        "merged {} shard(s): {} impacts -> {}",
        dirs.len(),
        summary.impacts,
        a.out.display()
    );
    Ok(())
}
