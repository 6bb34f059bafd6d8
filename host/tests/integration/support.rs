//! What the integration tests share: fresh scratch folders, the `analyse` binary, and the shapes
//! users get.

use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Stdio};

use rebound_host::dem::shape::{ClumpMass, Model, Shape};
use rebound_host::particle::resolve::resolve_shape;

/// An empty folder of this test process, named by `tag` (an earlier one of that name is removed).
pub fn scratch(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rebound-test-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// What a run of `analyse` gave.
#[derive(Debug)]
pub struct Run {
    pub ok: bool,
    pub stdout: String,
    pub stderr: String,
}

/// Run `analyse ARGS` with no input.
pub fn analyse(args: &[&str]) -> Run {
    analyse_with(args, None)
}

/// Run `analyse ARGS` with `stdin` on its standard input (none: no input at all).
pub fn analyse_with(args: &[&str], stdin: Option<&[u8]>) -> Run {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_analyse"));
    cmd.args(args).stdout(Stdio::piped()).stderr(Stdio::piped());
    cmd.stdin(if stdin.is_some() {
        Stdio::piped()
    } else {
        Stdio::null()
    });
    let mut child = cmd.spawn().unwrap();
    if let Some(data) = stdin {
        child.stdin.take().unwrap().write_all(data).unwrap();
    }
    let out = child.wait_with_output().unwrap();
    Run {
        ok: out.status.success(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// [`analyse`], failing the test with its error output unless it succeeds.
pub fn analyse_ok(args: &[&str]) -> Run {
    let run = analyse(args);
    assert!(run.ok, "analyse {args:?}: {}", run.stderr);
    run
}

/// The built-in shape `name` (P1-P3) as `analyse simulate --shape NAME` gets it.
pub fn builtin(name: &str, model: Model) -> Shape {
    resolve_shape(name, model, ClumpMass::SumOfSpheres)
        .unwrap()
        .0
}

/// [`analyse`] with environment variables `env` set for the child only (and the scheduler's
/// array variables of the test's own environment removed, so a test run inside a job array sees
/// only what it sets).
pub fn analyse_env(args: &[&str], env: &[(&str, &str)]) -> Run {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_analyse"));
    cmd.args(args).stdin(Stdio::null());
    for (k, _) in std::env::vars() {
        if k.starts_with("SLURM_ARRAY_") {
            cmd.env_remove(k);
        }
    }
    cmd.envs(env.iter().copied());
    let out = cmd.output().unwrap();
    Run {
        ok: out.status.success(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// The JSON file `name` of folder `dir`.
pub fn json(dir: &std::path::Path, name: &str) -> serde_json::Value {
    let path = dir.join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}
