//! Instruction counts from valgrind's callgrind: a program run under
//! `valgrind --tool=callgrind --collect-atstart=no --toggle-collect=PATTERN...` (so only the
//! functions whose names match are counted, with everything they call), its profile read back with
//! `callgrind_annotate --inclusive=yes`, and the parser of that listing.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// Why a count could not be taken.
#[derive(Debug, thiserror::Error)]
pub enum CallgrindError {
    #[error("running {program}: {source}")]
    Spawn {
        program: &'static str,
        #[source]
        source: std::io::Error,
    },
    #[error("valgrind on {what} failed: {status}")]
    Failed {
        what: String,
        status: std::process::ExitStatus,
    },
    #[error("callgrind_annotate failed on {file}: {status}")]
    AnnotateFailed {
        file: PathBuf,
        status: std::process::ExitStatus,
    },
    #[error("callgrind_annotate gave no cost for {missing} (is the symbol still named so?)")]
    Missing { missing: String },
}

/// Whether `valgrind` and `callgrind_annotate` can be run.
pub fn available() -> bool {
    Command::new("valgrind")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
        && Command::new("callgrind_annotate")
            .arg("--version")
            .output()
            .is_ok()
}

/// The `--toggle-collect` pattern of the function at `path` (as `std::any::type_name` spells it,
/// e.g. `rebound_host::bench::firmware::step_row`): the demangled symbol with its hash or generic
/// arguments.
pub fn toggle(path: &str) -> String {
    format!("--toggle-collect=*{path}*")
}

/// Runs `program args` under callgrind, collecting only inside the functions named by `toggles`
/// (`--toggle-collect` patterns, see [`toggle`]), and returns `callgrind_annotate --inclusive=yes`
/// of the profile. `tag` names the run in the profile's file name and in errors. The program's own
/// output is discarded.
pub fn annotate_run(
    program: &Path,
    args: &[&str],
    toggles: &[String],
    tag: &str,
) -> Result<String, CallgrindError> {
    let file =
        std::env::temp_dir().join(format!("rebound-callgrind-{}-{tag}.cg", std::process::id()));
    let status = Command::new("valgrind")
        .args(["--tool=callgrind", "--collect-atstart=no"])
        .args(toggles)
        .arg(format!("--callgrind-out-file={}", file.display()))
        .arg(program)
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .map_err(|source| CallgrindError::Spawn {
            program: "valgrind",
            source,
        })?;
    if !status.success() {
        let _ = std::fs::remove_file(&file);
        return Err(CallgrindError::Failed {
            what: tag.to_string(),
            status,
        });
    }
    let text = annotate(&file);
    let _ = std::fs::remove_file(&file);
    text
}

/// `callgrind_annotate --inclusive=yes --threshold=100 FILE`: every function with its inclusive
/// cost.
pub fn annotate(file: &Path) -> Result<String, CallgrindError> {
    let out = Command::new("callgrind_annotate")
        .args(["--inclusive=yes", "--threshold=100"])
        .arg(file)
        .output()
        .map_err(|source| CallgrindError::Spawn {
            program: "callgrind_annotate",
            source,
        })?;
    if !out.status.success() {
        return Err(CallgrindError::AnnotateFailed {
            file: file.to_path_buf(),
            status: out.status,
        });
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// The cost lines of a `callgrind_annotate` listing: `(instructions, rest of the line)`, the rest
/// holding `file:function` and, for inclusive listings, maybe a `[binary]` suffix. Lines that do not
/// start with a count (headers, the legend, separators) are skipped.
pub fn cost_lines(listing: &str) -> impl Iterator<Item = (u64, &str)> {
    listing.lines().filter_map(|line| {
        let (num, rest) = line.trim_start().split_once(' ')?;
        let ir = num.replace(',', "").parse::<u64>().ok()?;
        Some((ir, rest))
    })
}

/// The inclusive cost of the function whose line matches `is_it`: the largest count of the lines
/// that match (a function called from several places is listed once per caller context in some
/// versions; the first, largest entry is its total), or `None` when no line matches.
pub fn inclusive(listing: &str, is_it: impl Fn(&str) -> bool) -> Option<u64> {
    cost_lines(listing)
        .filter(|(_, rest)| is_it(rest))
        .map(|(ir, _)| ir)
        .max()
}
