//! The output folder of every command, one scheme: checked before any work, written into a fresh
//! folder beside it, and renamed into place only when the run is complete.
//!
//! - `--out` may be new, an empty folder, or the output of an earlier run of the same command (it
//!   holds the marker file [`MARKER`] naming the command); anything else is refused before any
//!   work is done, and so is an `--out` that is, or holds, one of the run's inputs. Reusing an
//!   earlier output is said on stderr before the work starts.
//! - The run writes into `.NAME.partial-PID` beside `--out`. [`OutDir::commit`] swaps it into
//!   place: the earlier run's files go with the old folder, so no file of an earlier run is left
//!   beside the new ones. A failed run (an error, a panic) removes the partial folder, so it
//!   leaves no partial file; `--out` is untouched until the commit.
//! - Single output files (`frames --records FILE`) are written the same way: a temporary file
//!   beside them, renamed at the commit, and never onto an input.

use std::path::{Component, Path, PathBuf};

use anyhow::{Context, Result, bail};

/// The file that marks a folder as an `analyse` output; it holds `analyse COMMAND`.
pub const MARKER: &str = ".rebound-output";

/// `p` as an absolute path with `.` and `..` resolved and symbolic links of its existing part
/// followed (so two spellings of one file compare equal; `p` need not exist).
pub fn resolved(p: &Path) -> PathBuf {
    let abs = if p.is_absolute() {
        p.to_path_buf()
    } else {
        std::env::current_dir().unwrap_or_default().join(p)
    };
    let mut out = PathBuf::new();
    for c in abs.components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            other => out.push(other),
        }
    }
    // Follow links in the longest existing prefix.
    let mut existing = out.clone();
    let mut rest = Vec::new();
    while !existing.exists() {
        match existing.file_name() {
            Some(n) => {
                rest.push(n.to_os_string());
                existing.pop();
            }
            None => break,
        }
    }
    let mut base = std::fs::canonicalize(&existing).unwrap_or(existing);
    for n in rest.iter().rev() {
        base.push(n);
    }
    base
}

/// The name a run writing into `out` goes by (its folder's name), for titles.
pub fn label_of(out: &Path) -> String {
    resolved(out)
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Fails when output `out` (a folder or file) is one of `inputs` or would hold one of them.
pub fn check_not_input(out: &Path, inputs: &[PathBuf]) -> Result<()> {
    let o = resolved(out);
    for input in inputs {
        let i = resolved(input);
        if i == o {
            bail!(
                "{}: this output is also an input of the run ({}); choose another path",
                out.display(),
                input.display()
            );
        }
        if i.starts_with(&o) {
            bail!(
                "{}: this output folder holds an input of the run ({}), which writing it would \
                 destroy; choose another folder",
                out.display(),
                input.display()
            );
        }
    }
    Ok(())
}

/// An output folder being written (see the module's text).
#[derive(Debug)]
pub struct OutDir {
    target: PathBuf,
    partial: PathBuf,
    command: &'static str,
    /// Output files outside the folder: (temporary, final).
    files: Vec<(PathBuf, PathBuf)>,
    started: bool,
    committed: bool,
}

impl OutDir {
    /// Check `dir` for a run of `command` reading `inputs`; creates nothing.
    pub fn prepare(dir: &Path, command: &'static str, inputs: &[PathBuf]) -> Result<Self> {
        if dir.as_os_str().is_empty() {
            bail!("--out is empty: give a folder");
        }
        check_not_input(dir, inputs)?;
        match std::fs::metadata(dir) {
            Ok(m) if !m.is_dir() => bail!(
                "{}: --out must be a folder, but this is a file (give a new or empty folder, or \
                 the output of an earlier `analyse {command}`)",
                dir.display()
            ),
            Ok(_) => check_reusable(dir, command)?,
            Err(_) => check_creatable(dir)?,
        }
        let target = resolved(dir);
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .context("--out needs a folder name")?;
        let parent = target.parent().map(Path::to_path_buf).unwrap_or_default();
        let partial = parent.join(format!(".{name}.partial-{}", std::process::id()));
        Ok(Self {
            target,
            partial,
            command,
            files: Vec::new(),
            started: false,
            committed: false,
        })
    }

    /// The folder to write into (created now, with the missing folders above `--out`).
    pub fn path(&mut self) -> Result<&Path> {
        if !self.started {
            if self.partial.exists() {
                std::fs::remove_dir_all(&self.partial)
                    .with_context(|| format!("{}: cannot remove", self.partial.display()))?;
            }
            std::fs::create_dir_all(&self.partial).with_context(|| {
                format!("{}: cannot create the output folder", self.target.display())
            })?;
            self.started = true;
        }
        Ok(&self.partial)
    }

    /// Where to write output file `file` of this run: inside the partial folder when `file` is
    /// inside `--out`, otherwise a temporary file beside it, renamed at the commit. `file` must
    /// not be an input (check with [`check_not_input`] before any work).
    pub fn file(&mut self, file: &Path) -> Result<PathBuf> {
        let f = resolved(file);
        if let Ok(rel) = f.strip_prefix(&self.target) {
            let p = self.path()?.join(rel);
            if let Some(parent) = p.parent() {
                std::fs::create_dir_all(parent)
                    .with_context(|| format!("{}: cannot create", file.display()))?;
            }
            return Ok(p);
        }
        let name = f
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .with_context(|| format!("{}: not a file name", file.display()))?;
        let tmp = f.with_file_name(format!(".{name}.partial-{}", std::process::id()));
        self.files.push((tmp.clone(), f));
        Ok(tmp)
    }

    /// Put the finished output in place of `--out` (and the output files in place of theirs).
    pub fn commit(mut self) -> Result<()> {
        let partial = self.path()?.to_path_buf();
        std::fs::write(partial.join(MARKER), format!("analyse {}\n", self.command))
            .with_context(|| format!("{}: cannot write", self.target.display()))?;
        for (tmp, file) in &self.files {
            if tmp.exists() {
                std::fs::rename(tmp, file)
                    .with_context(|| format!("{}: cannot create", file.display()))?;
            }
        }
        let old = self.partial.with_file_name(format!(
            ".{}.old-{}",
            self.target
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
            std::process::id()
        ));
        let had_old = self.target.exists();
        if had_old {
            std::fs::rename(&self.target, &old)
                .with_context(|| format!("{}: cannot replace", self.target.display()))?;
        }
        if let Err(e) = std::fs::rename(&partial, &self.target) {
            if had_old {
                let _ = std::fs::rename(&old, &self.target);
            }
            return Err(e).with_context(|| format!("{}: cannot create", self.target.display()));
        }
        self.committed = true;
        if had_old {
            std::fs::remove_dir_all(&old)
                .with_context(|| format!("{}: cannot remove the earlier run", old.display()))?;
        }
        Ok(())
    }
}

impl Drop for OutDir {
    fn drop(&mut self) {
        if !self.committed {
            // A failed run leaves nothing behind.
            if self.started {
                let _ = std::fs::remove_dir_all(&self.partial);
            }
            for (tmp, _) in &self.files {
                let _ = std::fs::remove_file(tmp);
            }
        }
    }
}

/// An existing `--out` folder is reused only when empty or an earlier output of `command`.
fn check_reusable(dir: &Path, command: &str) -> Result<()> {
    let mut entries = std::fs::read_dir(dir)
        .with_context(|| format!("{}: cannot read the output folder", dir.display()))?;
    if entries.next().is_none() {
        return Ok(());
    }
    let marker = std::fs::read_to_string(dir.join(MARKER)).unwrap_or_default();
    let want = format!("analyse {command}");
    if marker.trim() == want {
        // Said before any work, so a run started on the wrong folder can still be stopped.
        eprintln!(
            "note: {}: the earlier output of `{want}` there is replaced when this run completes",
            dir.display()
        );
        return Ok(());
    }
    let what = match marker.trim() {
        "" => "files that no `analyse` run wrote".to_string(),
        other => format!("the output of `{other}`"),
    };
    bail!(
        "{}: --out holds {what}; give a new or empty folder, or the output of an earlier \
         `{want}` (which is replaced)",
        dir.display()
    )
}

/// A missing `--out`: the nearest existing ancestor must be a folder.
fn check_creatable(dir: &Path) -> Result<()> {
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

/// Fails unless file `path` could be created: its folder must exist or be inside `--out` (a file
/// is not created with its folders otherwise) and `path` must not be a folder. Creates nothing.
pub fn check_out_file(path: &Path, out: &Path) -> Result<()> {
    if path.is_dir() {
        bail!("{}: cannot create: it is a folder", path.display());
    }
    if resolved(path).starts_with(resolved(out)) {
        return Ok(());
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
