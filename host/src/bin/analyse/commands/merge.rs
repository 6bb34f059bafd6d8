//! `analyse merge`: join sharded `simulate` outputs.

use std::path::PathBuf;

use anyhow::Context;
use rebound_host::simulation::output::{merge, write};

use crate::args::out::OutDir;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output directories of `simulate --shard K/N`, all N of them, any order.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    #[arg(long)]
    out: PathBuf,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let mut out = OutDir::prepare(&a.out, "merge", &a.dirs)?;
    let dirs: Vec<&std::path::Path> = a.dirs.iter().map(PathBuf::as_path).collect();
    let (table, summary) = merge(&dirs)?;
    for d in &dirs {
        if let Some(note) = rebound_host::columns::legacy_note(&d.join("collisions.csv")) {
            eprintln!("{note}");
        }
    }
    write(
        out.path()?,
        &table,
        &summary,
        Some(&crate::args::out::label_of(&a.out)),
    )
    .with_context(|| format!("writing {}", a.out.display()))?;
    out.commit()?;
    println!(
        "merged {} shard(s): {} impacts -> {}",
        dirs.len(),
        summary.impacts,
        a.out.display()
    );
    Ok(())
}
