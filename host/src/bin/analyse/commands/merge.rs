//! `analyse merge`: join sharded `simulate` outputs, or sharded self-checks
//! (`diagnose --self-check --shard K/N`), into what one run would have written.

use std::path::PathBuf;

use anyhow::Context;
use rebound_host::diagnose::selfcheck::{SELF_CHECK_FILE, merge as merge_self_check};
use rebound_host::report::provenance::Provenance;
use rebound_host::simulation::output::{merge, write};

use crate::args::out::OutDir;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output folders of `simulate --shard K/N` (or of `diagnose --self-check --shard K/N`), all
    /// N of them, in any order.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Output folder of the merged run: collisions.csv and summary.json (or selfcheck.json), as
    /// one unsharded run writes them.
    #[arg(long)]
    out: PathBuf,
}

pub fn run(a: Args, provenance: Provenance) -> anyhow::Result<()> {
    let mut out = OutDir::prepare(&a.out, "merge", &a.dirs)?;
    let dirs: Vec<&std::path::Path> = a.dirs.iter().map(PathBuf::as_path).collect();
    let out_text = a.out.display().to_string();
    if dirs
        .first()
        .is_some_and(|d| d.join(SELF_CHECK_FILE).exists())
    {
        let merged = merge_self_check(&dirs, &provenance.command, &out_text)?;
        let path = out.path()?.join(SELF_CHECK_FILE);
        merged
            .write(&path)
            .with_context(|| format!("writing {}", a.out.display()))?;
        out.commit()?;
        println!(
            "merged {} self-check shard(s): {} trials -> {}",
            dirs.len(),
            merged.trials.len(),
            a.out.display()
        );
        return Ok(());
    }
    let (table, summary) = merge(&dirs, &provenance.command, &out_text)?;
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
