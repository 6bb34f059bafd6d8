//! Every result file says how it was made (docs/provenance.md); `--version` names the commit;
//! no progress bar text reaches a stderr that is not a terminal; `render --print-default` and the
//! built-in tables need nothing else.

use std::path::Path;

use crate::support::{analyse, analyse_ok, json, scratch};

/// The commit `--version` prints: `analyse VERSION (git COMMIT)`.
fn version_git() -> String {
    let run = analyse_ok(&["--version"]);
    let text = run.stdout.trim();
    assert!(
        text.starts_with(&format!("analyse {} (git ", env!("CARGO_PKG_VERSION"))),
        "{text}"
    );
    text.rsplit("(git ")
        .next()
        .unwrap()
        .trim_end_matches(')')
        .to_string()
}

/// `p` is a complete provenance of `tool` with these settings, seed `seed`.
fn check(
    p: &serde_json::Value,
    tool: &str,
    settings: &[(&str, serde_json::Value)],
    seed: Option<u64>,
) {
    assert_eq!(p["tool"], tool, "{p}");
    assert_eq!(p["version"], env!("CARGO_PKG_VERSION"));
    let git = version_git();
    assert!(!git.is_empty());
    assert_eq!(p["git"], git.as_str());
    let cmd = p["command"].as_array().unwrap();
    assert_eq!(cmd[1], tool.trim_start_matches("analyse "), "{p}");
    for (k, v) in settings {
        assert_eq!(&p["settings"][*k], v, "setting {k} in {p}");
    }
    assert_eq!(
        p["seed"],
        seed.map_or(serde_json::Value::Null, |s| s.into()),
        "{p}"
    );
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn every_result_records_its_provenance() {
    use serde_json::json as j;
    let d = scratch("provenance");
    // simulate: options given, defaults (clap's and the paper's) and unset options.
    let sim = d.join("sim");
    let run = analyse_ok(&[
        "simulate",
        "--model",
        "ms",
        "--shape",
        "P3",
        "--n",
        "4",
        "--seed",
        "7",
        "--out",
        s(&sim),
    ]);
    let p = &json(&sim, "summary.json")["provenance"];
    check(
        p,
        "analyse simulate",
        &[
            ("n", j!("4")),
            ("normal-force", j!("tensile")),
            ("vn", j!("0.635,0.0211455")),
            ("observe", j!("none")),
            ("effect", j!([])),
            ("shard", j!(null)),
            ("out", j!(s(&sim))),
        ],
        Some(7),
    );
    assert_eq!(p["command"].as_array().unwrap().len(), 12);
    // No bar text when stderr is a pipe.
    assert!(
        !run.stderr.contains("eta") && !run.stderr.contains("impacts  "),
        "{}",
        run.stderr
    );

    // render -> scenario.toml, then frames on its output -> summary.json.
    let r = d.join("render");
    analyse_ok(&["render", "--frames", "5", "--out", s(&r)]);
    let toml = std::fs::read_to_string(r.join("scenario.toml")).unwrap();
    assert!(
        toml.contains("[provenance]") && toml.contains("tool = \"analyse render\""),
        "{toml}"
    );
    assert!(
        toml.contains("print-default = false") && toml.contains("seed = 1"),
        "{toml}"
    );
    // The scenario reads back (its provenance is ignored).
    analyse_ok(&[
        "render",
        "--scenario",
        s(&r.join("scenario.toml")),
        "--frames",
        "5",
        "--out",
        s(&d.join("again")),
    ]);
    let f = d.join("frames");
    let run = analyse_ok(&["frames", s(&r), "--no-plots", "--out", s(&f)]);
    check(
        &json(&f, "summary.json")["provenance"],
        "analyse frames",
        &[
            ("window", j!("25")),
            ("frame-rate", j!("5000")),
            ("estimator", j!(null)),
            ("no-plots", j!(true)),
            ("detections", j!(false)),
            ("paths", j!([s(&r)])),
        ],
        None,
    );
    assert!(!run.stderr.contains("eta"), "{}", run.stderr);

    // shape's report.json.
    let sh = d.join("shape");
    analyse_ok(&["shape", "--builtin", "P1", "--out", s(&sh)]);
    check(
        &json(&sh, "report.json")["provenance"],
        "analyse shape",
        &[("fill", j!("0.6")), ("builtin", j!("P1"))],
        None,
    );

    // feeder.json: the scenario's seed, and the warning that short runs do not rank.
    let fe = d.join("feeder");
    let run = analyse_ok(&[
        "feeder",
        "--duration",
        "5",
        "--sweep-step",
        "10",
        "--step-runs",
        "0",
        "--out",
        s(&fe),
    ]);
    let fj = json(&fe, "feeder.json");
    check(
        &fj["provenance"],
        "analyse feeder",
        &[("duration", j!("5")), ("seed", j!(null))],
        Some(1),
    );
    assert!(
        fj["warnings"].to_string().contains("too short to rank"),
        "{fj}"
    );
    assert!(
        run.stderr
            .contains("warning: runs of 5 s are too short to rank"),
        "{}",
        run.stderr
    );

    // diagnosis.json, from the paper's table built into the binary.
    let dg = d.join("diagnose");
    let run = analyse_ok(&[
        "diagnose",
        "--measured",
        "paper:tablet",
        "--n-sim",
        "60",
        "--boot",
        "20",
        "--candidates",
        "drag",
        "--observe",
        "none",
        "--out",
        s(&dg),
    ]);
    assert!(run.stdout.contains("verdict"), "{}", run.stdout);
    let dj = json(&dg, "diagnosis.json");
    assert_eq!(dj["measured_n"], 808);
    check(
        &dj["provenance"],
        "analyse diagnose",
        &[
            ("measured", j!("paper:tablet")),
            ("perms", j!("199")),
            ("self-check", j!(false)),
            ("candidates", j!(["drag"])),
        ],
        Some(1),
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn print_default_works_alone_and_a_missing_table_is_named() {
    let run = analyse_ok(&["render", "--print-default"]);
    assert!(run.stdout.contains("[camera]"), "{}", run.stdout);
    let run = analyse(&["render", "--print-default", "--out", "x"]);
    assert!(
        !run.ok && run.stderr.contains("cannot be used with"),
        "{}",
        run.stderr
    );
    let run = analyse(&["render"]);
    assert!(!run.ok && run.stderr.contains("--out"), "{}", run.stderr);
    let run = analyse(&["diagnose", "--measured", "paper:steel", "--out", "x"]);
    assert!(
        !run.ok && run.stderr.contains("no table [measured.steel]"),
        "{}",
        run.stderr
    );
    assert!(!Path::new("x").exists());
    // diagnose names its modes; --measured needs --out.
    let run = analyse(&["diagnose", "--measured", "paper:tablet"]);
    assert!(!run.ok && run.stderr.contains("--out"), "{}", run.stderr);
}
