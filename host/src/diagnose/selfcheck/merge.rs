//! `analyse merge` of a sharded self-check: the shards' trials joined into the unsharded
//! `selfcheck.json` (the shares recomputed from the trials, never averaged).

use std::path::Path;

use serde::Deserialize;

use super::{SELF_CHECK_FILE, SelfCheck, Trial, summarise};
use crate::diagnose::DiagnoseError;
use crate::diagnose::identify::IdentifiabilityReport;
use crate::file_error::FileError;
use crate::report::provenance::Provenance;
use crate::simulation::output::Shard;

/// What `merge` reads of a shard's `selfcheck.json` (the shares are recomputed).
#[derive(Deserialize)]
struct ShardFile {
    provenance: Option<Provenance>,
    planned_trials: usize,
    shard: Option<Shard>,
    alpha: f64,
    base: String,
    identifiability: IdentifiabilityReport,
    trials: Vec<Trial>,
    seconds: f64,
}

/// Join the `selfcheck.json` of shards `dirs` (all N, any order) into the unsharded self-check:
/// the trials in order, the shares recomputed, `seconds` the shards' sum, the provenance the
/// shards' with `command` and `out` the merge's (`Provenance::merged`).
pub fn merge(dirs: &[&Path], command: &[String], out: &str) -> Result<SelfCheck, DiagnoseError> {
    let bad = |m: String| DiagnoseError::Options(format!("cannot merge: {m}"));
    let mut parts = Vec::new();
    for d in dirs {
        let path = d.join(SELF_CHECK_FILE);
        let text = std::fs::read_to_string(&path).map_err(FileError::io(&path))?;
        let f: ShardFile = serde_json::from_str(&text).map_err(FileError::json(&path))?;
        parts.push((d, f));
    }
    let Some((_, first)) = parts.first() else {
        return Err(bad("no folders given".into()));
    };
    let (planned, alpha, of) = (
        first.planned_trials,
        first.alpha,
        first.shard.map_or(1, |s| s.of),
    );
    let mut seen = vec![false; of as usize];
    for (d, f) in &parts {
        if f.planned_trials != planned
            || f.alpha != alpha
            || f.base != first.base
            || f.identifiability != first.identifiability
        {
            return Err(bad(format!(
                "{} belongs to a different self-check (trials, set-up, base or seed differ)",
                d.display()
            )));
        }
        let shard = f.shard.unwrap_or(Shard { k: 1, of: 1 });
        if shard.of != of || shard.k == 0 || shard.k > of {
            return Err(bad(format!(
                "{}: shard {}/{} does not fit a self-check of {of} shards",
                d.display(),
                shard.k,
                shard.of
            )));
        }
        if std::mem::replace(&mut seen[(shard.k - 1) as usize], true) {
            return Err(bad(format!("shard {}/{of} given twice", shard.k)));
        }
    }
    if let Some(k) = seen.iter().position(|s| !s) {
        return Err(bad(format!("shard {}/{of} is missing", k + 1)));
    }
    let provenances: Vec<&Provenance> = parts
        .iter()
        .filter_map(|(_, f)| f.provenance.as_ref())
        .collect();
    let provenance = match provenances.len() {
        0 => None,
        n if n == parts.len() => Some(Provenance::merged(&provenances, command, out).map_err(bad)?),
        _ => {
            return Err(bad(
                "some shards record their provenance and some do not".into()
            ));
        }
    };
    let seconds = parts.iter().map(|(_, f)| f.seconds).sum();
    let ident = first.identifiability.clone();
    let base = first.base.clone();
    let mut trials: Vec<Trial> = parts.into_iter().flat_map(|(_, f)| f.trials).collect();
    trials.sort_by_key(|t| t.index);
    if trials.len() != planned || trials.iter().enumerate().any(|(i, t)| t.index != i) {
        return Err(bad(format!(
            "the shards hold {} trials, not trials 0..{planned} once each",
            trials.len()
        )));
    }
    let mut s = summarise(ident, trials, planned, None, alpha, base);
    s.provenance = provenance;
    s.seconds = seconds;
    Ok(s)
}
