//! The command line as users meet it: every command's `--help` against the files in
//! `tests/golden/help/`, and options checked before anything is written.

use std::path::Path;

use crate::support::{Run, analyse, scratch};

/// Every command and benchmark whose `--help` is kept in `tests/golden/help/NAME.txt`.
const HELP: [&str; 21] = [
    "",
    "demo",
    "bench",
    "simulate",
    "diagnose",
    "merge",
    "frames",
    "records",
    "feeder",
    "shape",
    "render",
    "bench frontend",
    "bench dem",
    "bench firmware",
    "bench tracker",
    "bench frames",
    "bench feeder",
    "bench shape",
    "bench render",
    "bench lens",
    "bench diagnose",
];

/// `analyse CMD --help` is the golden file. With `REBOUND_UPDATE_GOLDEN=1` the files are written
/// instead (then review the diff).
#[test]
fn help_of_every_command_is_the_golden_one() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/help");
    let update = std::env::var_os("REBOUND_UPDATE_GOLDEN").is_some();
    let mut stale = Vec::new();
    for cmd in HELP {
        let mut args: Vec<&str> = cmd.split_whitespace().collect();
        args.push("--help");
        let Run { ok, stdout, stderr } = analyse(&args);
        assert!(ok, "analyse {cmd} --help: {stderr}");
        let file = dir.join(format!(
            "{}.txt",
            if cmd.is_empty() { "top" } else { cmd }.replace(' ', "_")
        ));
        if update {
            std::fs::write(&file, &stdout).unwrap();
        } else if std::fs::read_to_string(&file).ok().as_deref() != Some(stdout.as_str()) {
            stale.push(file.display().to_string());
        }
    }
    assert!(
        stale.is_empty(),
        "--help differs from {stale:?} (REBOUND_UPDATE_GOLDEN=1 cargo test -p rebound-host help_of \
         rewrites them)"
    );
}

/// The commands each `--help` lists (its "Commands:" section, without `help`).
fn listed_commands(help: &str) -> Vec<String> {
    help.lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .map(str::to_string)
        .collect()
}

/// [`HELP`] holds every command and every benchmark, so each has its golden `--help`.
#[test]
fn every_command_has_a_golden_help() {
    let top = listed_commands(&analyse(&["--help"]).stdout);
    let bench = listed_commands(&analyse(&["bench", "--help"]).stdout);
    assert!(top.len() >= 10 && bench.len() >= 10, "{top:?} {bench:?}");
    for cmd in top
        .iter()
        .cloned()
        .chain(bench.iter().map(|b| format!("bench {b}")))
    {
        assert!(
            HELP.contains(&cmd.as_str()),
            "no golden --help for `analyse {cmd}`"
        );
    }
}

/// `analyse ARGS` fails with an error naming `needle`, and `out` is not created.
fn refused_without_writing(args: &[&str], out: &Path, needle: &str) {
    let Run { ok, stderr, .. } = analyse(args);
    assert!(!ok, "{args:?} succeeded");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(
        stderr.contains(needle),
        "{args:?}: `{needle}` not in: {stderr}"
    );
    assert!(!out.exists(), "{args:?} created {}", out.display());
}

#[test]
fn options_are_checked_before_anything_is_written() {
    let d = scratch("cli-options");
    let set = d.join("set");
    std::fs::create_dir_all(&set).unwrap();
    std::fs::write(set.join("a.csv"), "x,y,z,r\n0,0,0,1e-4\n").unwrap();
    let out = d.join("out");
    let o = out.to_str().unwrap();
    let s = set.to_str().unwrap();

    // simulate: combinations the batch cannot run.
    let base = ["simulate", "--model", "ms", "--shape-set", s, "--out", o];
    let with = |extra: &[&'static str]| {
        let mut v = base.to_vec();
        v.extend_from_slice(extra);
        v
    };
    refused_without_writing(
        &with(&["--observe", "camera"]),
        &out,
        "--observe camera takes one shape",
    );
    refused_without_writing(&with(&["--observe", "lens"]), &out, "--shape-set");
    refused_without_writing(&with(&["--effect", "adhesion=0.1"]), &out, "--shape-set");
    refused_without_writing(
        &[
            "simulate", "--model", "ms", "--shape", "P1", "--n", "0", "--out", o,
        ],
        &out,
        "--n",
    );
    refused_without_writing(
        &[
            "simulate", "--model", "ms", "--shape", "P1", "--n", "4", "--cor", "1.5", "--out", o,
        ],
        &out,
        "COR",
    );
    // An output folder that cannot be created is refused before the batch runs.
    let file = d.join("file");
    std::fs::write(&file, "").unwrap();
    let under = file.join("out");
    refused_without_writing(
        &[
            "simulate",
            "--model",
            "ms",
            "--shape",
            "P1",
            "--n",
            "4",
            "--out",
            under.to_str().unwrap(),
        ],
        &under,
        "not a folder",
    );

    // frames: no frames; neither the analysis folder nor the record stream appears.
    let empty = d.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let rec = d.join("frames.rec");
    refused_without_writing(
        &[
            "frames",
            empty.to_str().unwrap(),
            "--out",
            o,
            "--records",
            rec.to_str().unwrap(),
        ],
        &out,
        "no frames",
    );
    assert!(!rec.exists());
    let nowhere = d.join("missing").join("frames.rec");
    refused_without_writing(
        &[
            "frames",
            empty.to_str().unwrap(),
            "--out",
            o,
            "--records",
            nowhere.to_str().unwrap(),
        ],
        &out,
        "cannot create",
    );

    // feeder, shape, diagnose, records: bad options.
    refused_without_writing(
        &[
            "feeder",
            "--controller",
            "off",
            "--fixed",
            "1000",
            "--out",
            o,
        ],
        &out,
        "--fixed",
    );
    refused_without_writing(
        &["feeder", "--duration", "0.5", "--out", o],
        &out,
        "--duration",
    );
    let img = d.join("p.pgm");
    std::fs::write(&img, b"P5 2 2 255\n\0\0\0\0").unwrap();
    refused_without_writing(
        &["shape", img.to_str().unwrap(), "--out", o],
        &out,
        "--um-per-px",
    );
    refused_without_writing(
        &["diagnose", "--measured", s, "--holdout", "1.5", "--out", o],
        &out,
        "--holdout",
    );
    refused_without_writing(&["diagnose", "--out", o], &out, "--measured");
    refused_without_writing(&["records", "-", "--out", o, "--bins", "0"], &out, "--bins");
    refused_without_writing(
        &["records", "-", "--out", o, "--reference", "steel"],
        &out,
        "possible values: tablet, glass, none",
    );
    let _ = std::fs::remove_dir_all(&d);
}
