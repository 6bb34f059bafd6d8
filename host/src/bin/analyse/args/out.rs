//! The output folder: checked before anything runs, created when the results are written.

use std::path::Path;

use anyhow::bail;

/// Fails unless `dir` is a folder or could be created as one: the nearest of it and its ancestors
/// that exists must be a folder. Creates nothing (so permissions are only known when writing).
pub fn check_out_dir(dir: &Path) -> anyhow::Result<()> {
    let mut at = dir;
    loop {
        match std::fs::metadata(at) {
            Ok(m) if !m.is_dir() => {
                bail!(
                    "{}: cannot create the output folder: {} is not a folder",
                    dir.display(),
                    at.display()
                )
            }
            Ok(_) => return Ok(()),
            Err(_) => match at.parent() {
                Some(p) if !p.as_os_str().is_empty() => at = p,
                // A relative path whose first component is missing: created in the current folder.
                _ => return Ok(()),
            },
        }
    }
}

/// Fails unless file `path` could be created: its folder must exist (a file is not created with
/// its folders) and `path` must not be a folder. Creates nothing.
pub fn check_out_file(path: &Path) -> anyhow::Result<()> {
    if path.is_dir() {
        bail!("{}: cannot create: it is a folder", path.display());
    }
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() && !p.is_dir() => {
            bail!(
                "{}: cannot create: no folder {}",
                path.display(),
                p.display()
            )
        }
        _ => Ok(()),
    }
}
