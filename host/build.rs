//! The commit the `analyse` binary is built from, as `REBOUND_GIT` for the library's provenance
//! (`report::provenance`): `git describe --always --dirty` of the workspace, or `unknown` where
//! there is no git (a source archive). Re-run when HEAD moves, the branch it names moves, the
//! index changes, or a source file changes (so `-dirty` follows the edits that change the binary).

use std::path::{Path, PathBuf};
use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .args(args)
        // `git describe --dirty` may refresh the index; a build must not write into the repository.
        .env("GIT_OPTIONAL_LOCKS", "0")
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    let text = String::from_utf8(out.stdout).ok()?.trim().to_string();
    (!text.is_empty()).then_some(text)
}

fn main() {
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    let root = manifest.parent().map(Path::to_path_buf).unwrap_or_default();
    for dir in ["host/src", "shared/src", "firmware/src"] {
        println!("cargo:rerun-if-changed={}", root.join(dir).display());
    }
    println!(
        "cargo:rerun-if-changed={}",
        root.join("Cargo.lock").display()
    );
    // HEAD, the ref it names and the index live in the git folder (a worktree's own HEAD and
    // index, the refs in the common folder).
    if let Some(dir) = git(&["rev-parse", "--absolute-git-dir"]) {
        let dir = PathBuf::from(dir);
        println!("cargo:rerun-if-changed={}", dir.join("HEAD").display());
        println!("cargo:rerun-if-changed={}", dir.join("index").display());
        let common = git(&["rev-parse", "--path-format=absolute", "--git-common-dir"])
            .map_or(dir.clone(), PathBuf::from);
        println!(
            "cargo:rerun-if-changed={}",
            common.join("packed-refs").display()
        );
        if let Some(head_ref) = git(&["symbolic-ref", "-q", "HEAD"]) {
            println!("cargo:rerun-if-changed={}", common.join(head_ref).display());
        }
    }
    let describe = git(&["describe", "--always", "--dirty", "--abbrev=12"])
        .unwrap_or_else(|| "unknown".to_string());
    println!("cargo:rustc-env=REBOUND_GIT={describe}");
}
