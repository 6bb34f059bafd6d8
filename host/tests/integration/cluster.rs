//! The job scripts of docs/cluster.md run on one machine: `--shard auto` with Slurm's array
//! variables set per process, then `analyse merge`, against one unsharded run (small sizes).

use std::path::{Path, PathBuf};

use crate::support::{analyse_env, analyse_ok, json, scratch};

/// `v` without the fields that differ between a merged result and the one-run result by design
/// (docs/cluster.md): the timing field and the provenance's command and output folder.
fn comparable(mut v: serde_json::Value, timing: &str) -> serde_json::Value {
    let o = v.as_object_mut().unwrap();
    o.remove(timing);
    let p = o.get_mut("provenance").unwrap().as_object_mut().unwrap();
    p.remove("command");
    p["settings"].as_object_mut().unwrap().remove("out");
    v
}

/// Run `args` + `--shard auto --out DIR/shard-ID` as tasks `min..min + count` of a Slurm array.
fn array(args: &[&str], dir: &Path, min: u64, count: u64) -> Vec<PathBuf> {
    (min..min + count)
        .map(|id| {
            let out = dir.join(format!("shard-{id}"));
            let mut a = args.to_vec();
            a.extend(["--shard", "auto", "--out", out.to_str().unwrap()]);
            let (id, min, count) = (id.to_string(), min.to_string(), count.to_string());
            let run = analyse_env(
                &a,
                &[
                    ("SLURM_ARRAY_TASK_ID", &id),
                    ("SLURM_ARRAY_TASK_MIN", &min),
                    ("SLURM_ARRAY_TASK_COUNT", &count),
                ],
            );
            assert!(run.ok, "task {id}: {}", run.stderr);
            out
        })
        .collect()
}

fn merge(shards: &[PathBuf], out: &Path) {
    let mut a = vec!["merge"];
    a.extend(shards.iter().rev().map(|p| p.to_str().unwrap()));
    a.extend(["--out", out.to_str().unwrap()]);
    analyse_ok(&a);
}

#[test]
fn shard_auto_names_what_is_missing() {
    let d = scratch("shard-auto-errors");
    let out = d.join("o");
    let base = ["simulate", "--model", "ms", "--shape", "P3", "--n", "4"];
    let with = |extra: &[(&str, &str)]| {
        let mut a = base.to_vec();
        a.extend(["--shard", "auto", "--out", out.to_str().unwrap()]);
        analyse_env(&a, extra)
    };
    let run = with(&[]);
    assert!(
        !run.ok && run.stderr.contains("SLURM_ARRAY_TASK_ID is not set"),
        "{}",
        run.stderr
    );
    let run = with(&[("SLURM_ARRAY_TASK_ID", "2")]);
    assert!(
        run.stderr.contains("SLURM_ARRAY_TASK_COUNT is not set"),
        "{}",
        run.stderr
    );
    let run = with(&[
        ("SLURM_ARRAY_TASK_ID", "9"),
        ("SLURM_ARRAY_TASK_COUNT", "3"),
    ]);
    assert!(
        run.stderr.contains("task 9 is not one of the 3"),
        "{}",
        run.stderr
    );
    assert!(!out.exists());
    // The self-check's shards need a folder to merge.
    let run = analyse_env(&["diagnose", "--self-check", "--shard", "1/2"], &[]);
    assert!(!run.ok && run.stderr.contains("--out"), "{}", run.stderr);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn cluster_scripts_run_locally() {
    let d = scratch("cluster");
    // simulate.sbatch: an array 1-3 (Slurm's task ids start at the --array offset).
    let sim = [
        "simulate", "--model", "ms", "--shape", "P3", "--n", "11", "--seed", "5",
    ];
    let whole = d.join("sim-whole");
    let mut a = sim.to_vec();
    a.extend(["--out", whole.to_str().unwrap()]);
    analyse_ok(&a);
    let shards = array(&sim, &d.join("sim"), 1, 3);
    assert_eq!(json(&shards[1], "summary.json")["shard"]["k"], 2);
    let merged = d.join("sim-all");
    merge(&shards, &merged);
    let csv = |p: &Path| std::fs::read(p.join("collisions.csv")).unwrap();
    assert_eq!(csv(&whole), csv(&merged));
    let (w, m) = (json(&whole, "summary.json"), json(&merged, "summary.json"));
    assert_eq!(
        comparable(w.clone(), "wall_time_s"),
        comparable(m.clone(), "wall_time_s")
    );
    assert_eq!(m["provenance"]["settings"]["out"], merged.to_str().unwrap());
    assert_eq!(m["provenance"]["command"][1], "merge");

    // selfcheck.sbatch: 3 trials over an array 0-1 (a zero-based array).
    let check = [
        "diagnose",
        "--self-check",
        "--trials",
        "3",
        "--n-meas",
        "70",
        "--n-sim",
        "50",
        "--boot",
        "20",
        "--candidates",
        "substrate_roughness",
        "--observe",
        "none",
        "--seed",
        "3",
    ];
    let whole = d.join("check-whole");
    let mut a = check.to_vec();
    a.extend(["--out", whole.to_str().unwrap()]);
    analyse_ok(&a);
    let shards = array(&check, &d.join("check"), 0, 2);
    assert_eq!(
        json(&shards[0], "selfcheck.json")["trials"]
            .as_array()
            .unwrap()
            .len(),
        1
    );
    let merged = d.join("check-all");
    merge(&shards, &merged);
    let (w, m) = (
        json(&whole, "selfcheck.json"),
        json(&merged, "selfcheck.json"),
    );
    assert_eq!(m["trials"].as_array().unwrap().len(), 3);
    assert_eq!(comparable(w, "seconds"), comparable(m, "seconds"));
    // A shard missing is an error, not a short self-check.
    let run = analyse_env(
        &[
            "merge",
            shards[0].to_str().unwrap(),
            "--out",
            d.join("short").to_str().unwrap(),
        ],
        &[],
    );
    assert!(
        !run.ok && run.stderr.contains("shard 2/2 is missing"),
        "{}",
        run.stderr
    );
    let _ = std::fs::remove_dir_all(&d);
}
