//! One vocabulary across files: every column of every CSV the commands write is in the table of
//! `rebound_host::columns` (docs/columns.md) for that file, missing values are NaN (never 0), no
//! field packs a list, and what the commands print or write for people holds no Rust Debug text.

use std::path::{Path, PathBuf};

use rebound_host::columns::column;

use crate::support::{Run, analyse_ok, scratch};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Small runs of every command that writes CSV files (the outputs and what they printed).
struct Outputs {
    dir: PathBuf,
    runs: Vec<(String, Run)>,
}

fn outputs(tag: &str) -> Outputs {
    let d = scratch(tag);
    let mut runs = Vec::new();
    let mut run = |args: Vec<&str>| {
        let r = analyse_ok(&args);
        runs.push((args.join(" "), r));
    };
    let (sim, lens, fx, ren, fr, shp, fd) = (
        d.join("sim"),
        d.join("lens"),
        d.join("fx"),
        d.join("ren"),
        d.join("fr"),
        d.join("shp"),
        d.join("fd"),
    );
    let truth = ren.join("gt_particles.csv");
    run(vec![
        "simulate",
        "--model",
        "ms",
        "--shape",
        "P1",
        "--n",
        "24",
        "--out",
        s(&sim),
    ]);
    run(vec![
        "simulate",
        "--model",
        "ms",
        "--shape",
        "P1",
        "--n",
        "24",
        "--observe",
        "lens",
        "--out",
        s(&lens),
    ]);
    run(vec![
        "simulate",
        "--model",
        "ms",
        "--shape",
        "P1",
        "--n",
        "16",
        "--effect",
        "adhesion=0.3",
        "--out",
        s(&fx),
    ]);
    run(vec!["render", "--frames", "200", "--out", s(&ren)]);
    run(vec![
        "frames",
        s(&ren),
        "--truth",
        s(&truth),
        "--detections",
        "--out",
        s(&fr),
    ]);
    run(vec![
        "shape",
        "--builtin",
        "P1",
        "--dpi",
        "60",
        "--out",
        s(&shp),
    ]);
    run(vec![
        "feeder",
        "--duration",
        "2",
        "--dpi",
        "60",
        "--out",
        s(&fd),
    ]);
    Outputs { dir: d, runs }
}

/// The file kind a column's `files` entry names.
fn kind(name: &str) -> &'static str {
    match name {
        n if n.starts_with("collisions") => "collisions",
        n if n.contains("contacts") => "contacts",
        "gt_particles.csv" => "gt_particles",
        "gt_frames.csv" => "gt_frames",
        "tracks.csv" => "tracks",
        "frames.csv" => "frames",
        "detections.csv" => "detections",
        "clump.csv" => "clump",
        other => panic!("{other}: a CSV file the vocabulary does not know"),
    }
}

fn csv_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            csv_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "csv") {
            out.push(p);
        }
    }
}

fn read_table(p: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    // A plain reader, as pandas' read_csv without options: no comment lines, one header row,
    // every row as long as the header.
    let mut r = csv::Reader::from_path(p).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|x| {
            x.unwrap_or_else(|e| panic!("{}: {e}", p.display()))
                .iter()
                .map(String::from)
                .collect()
        })
        .collect();
    (header, rows)
}

#[test]
fn every_csv_column_is_in_the_vocabulary_and_missing_is_nan() {
    let o = outputs("vocab");
    let mut files = Vec::new();
    csv_files(&o.dir, &mut files);
    let names: Vec<String> = files
        .iter()
        .map(|f| f.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    for want in [
        "collisions.csv",
        "contacts.csv",
        "gt_particles.csv",
        "gt_contacts.csv",
        "gt_frames.csv",
        "tracks.csv",
        "frames.csv",
        "detections.csv",
        "clump.csv",
    ] {
        assert!(
            names.iter().any(|n| n == want),
            "{want} not written: {names:?}"
        );
    }
    for f in &files {
        let name = f.file_name().unwrap().to_string_lossy().into_owned();
        let (header, rows) = read_table(f);
        assert!(!header[0].starts_with('#'), "{}: comment line", f.display());
        for h in &header {
            let c = column(h).unwrap_or_else(|| {
                panic!("{}: column `{h}` is not in docs/columns.md", f.display())
            });
            assert!(
                c.files.contains(kind(&name)),
                "{}: column `{h}` is listed for {} only",
                f.display(),
                c.files
            );
        }
        for (i, row) in rows.iter().enumerate() {
            for (h, v) in header.iter().zip(row) {
                // A list packed into one field (reject_reason is a set of flag names).
                assert!(
                    !v.contains(';') || h == "reject_reason",
                    "{}: row {i}, `{h}` packs a list: {v}",
                    f.display()
                );
            }
        }
    }
    // Missing is NaN, never 0: in frames' collisions.csv, impacts whose window before or after
    // gave no velocity have NaN in what that window would have measured.
    let (header, rows) = read_table(&o.dir.join("fr/collisions.csv"));
    let at = |n: &str| header.iter().position(|h| h == n).unwrap();
    let undefined: Vec<&Vec<String>> = rows.iter().filter(|r| r[at("e")] == "NaN").collect();
    assert!(
        !undefined.is_empty(),
        "the scenario has no impact with an undefined e"
    );
    for r in &undefined {
        for c in ["e_mean", "en_mean"] {
            assert_ne!(r[at(c)], "0", "{c} is 0 where e is NaN: {r:?}");
        }
    }
    for r in &rows {
        for c in ["v1_m_s", "v1n_m_s", "v2_m_s", "v2n_m_s"] {
            assert_ne!(r[at(c)], "0", "{c} is 0 (a missing speed): {r:?}");
        }
    }
    // The lists' file joins back: every contact row belongs to an impact with that many parts.
    let (ch, crow) = read_table(&o.dir.join("sim/contacts.csv"));
    let (sh, srow) = read_table(&o.dir.join("sim/collisions.csv"));
    let sat = |n: &str| sh.iter().position(|h| h == n).unwrap();
    let parts: u64 = srow
        .iter()
        .map(|r| r[sat("contact_spheres")].parse::<u64>().unwrap())
        .sum();
    assert_eq!(crow.len() as u64, parts, "{ch:?}");
}

/// Rust Debug text a person should never read.
const DEBUG_TEXT: [&str; 12] = [
    "Some(",
    "None",
    "[(",
    "NaN %",
    "FillReached",
    "MaxSpheres",
    "MinRadius",
    "DarkOnBright",
    "BrightOnDark",
    "WindowMean",
    "Adhesion",
    "unexplaine ",
];

fn no_debug_text(what: &str, text: &str) {
    for d in DEBUG_TEXT {
        assert!(!text.contains(d), "{what} holds Debug text `{d}`:\n{text}");
    }
}

#[test]
fn what_people_read_holds_no_debug_text() {
    let o = outputs("nodebug");
    for (cmd, r) in &o.runs {
        no_debug_text(&format!("stdout of {cmd}"), &r.stdout);
        no_debug_text(&format!("stderr of {cmd}"), &r.stderr);
    }
    let mut files = Vec::new();
    fn reports(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            let n = p.file_name().unwrap().to_string_lossy().into_owned();
            if p.is_dir() {
                reports(&p, out);
            } else if n.starts_with("report.") || n.ends_with(".svg") {
                out.push(p);
            }
        }
    }
    reports(&o.dir, &mut files);
    assert!(files.len() >= 6, "{files:?}");
    for f in files {
        no_debug_text(
            &f.display().to_string(),
            &std::fs::read_to_string(&f).unwrap(),
        );
    }
    // The reject reasons and estimators in the CSVs are names too.
    let text = std::fs::read_to_string(o.dir.join("fr/collisions.csv")).unwrap();
    no_debug_text("fr/collisions.csv", &text);
}

#[test]
fn files_of_an_earlier_version_are_read_with_a_note() {
    let d = scratch("vocab-old");
    let sim = d.join("sim");
    analyse_ok(&[
        "simulate",
        "--model",
        "ms",
        "--shape",
        "P1",
        "--n",
        "80",
        "--observe",
        "lens",
        "--out",
        s(&sim),
    ]);
    // The same file with an earlier version's names.
    let text = std::fs::read_to_string(sim.join("collisions.csv")).unwrap();
    let (head, body) = text.split_once('\n').unwrap();
    let old: Vec<String> = head
        .split(',')
        .map(|h| match column(h).and_then(|c| c.old.first()) {
            Some(o) => o.to_string(),
            None => h.to_string(),
        })
        .collect();
    assert!(old.iter().any(|h| h == "omega2") && old.iter().any(|h| h == "track"));
    let legacy = d.join("old.csv");
    std::fs::write(&legacy, old.join(",") + "\n" + body).unwrap();
    let new = rebound_host::collisions::CollisionTable::read(&sim.join("collisions.csv")).unwrap();
    let back = rebound_host::collisions::CollisionTable::read(&legacy).unwrap();
    assert_eq!(new.rows.len(), back.rows.len());
    for (a, b) in new.rows.iter().zip(&back.rows) {
        assert_eq!(a.track, b.track);
        assert!(a.omega2 == b.omega2 && a.v1 == b.v1 && a.dtheta == b.dtheta);
        assert!(a.omega1 == b.omega1 || (a.omega1.is_nan() && b.omega1.is_nan()));
    }
    assert!(
        back.legacy_names
            .iter()
            .any(|n| n == "omega2 -> omega2_rev_s")
    );
    let note = rebound_host::columns::legacy_note(&legacy).unwrap();
    assert!(note.contains("track -> particle"), "{note}");
    assert!(rebound_host::columns::legacy_note(&sim.join("collisions.csv")).is_none());
    // Through the command line: `merge` of that folder says so and writes the current names.
    std::fs::copy(&legacy, sim.join("collisions.csv")).unwrap();
    let merged = d.join("merged");
    let run = analyse_ok(&["merge", s(&sim), "--out", s(&merged)]);
    assert!(
        run.stderr.contains("earlier version's column names"),
        "{}",
        run.stderr
    );
    let again = std::fs::read_to_string(merged.join("collisions.csv")).unwrap();
    assert_eq!(again, text);
}

fn png_size(p: &Path) -> (u32, u32) {
    let file = std::fs::File::open(p).unwrap();
    let r = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap();
    (r.info().width, r.info().height)
}

#[test]
fn dpi_sets_the_png_size() {
    let d = scratch("dpi");
    let mut sizes = Vec::new();
    for dpi in ["60", "120"] {
        let out = d.join(format!("shp{dpi}"));
        analyse_ok(&["shape", "--builtin", "P2", "--dpi", dpi, "--out", s(&out)]);
        sizes.push(png_size(&out.join("overlay.png")));
    }
    let (a, b) = (sizes[0], sizes[1]);
    assert!(
        b.0.abs_diff(2 * a.0) <= 1 && b.1.abs_diff(2 * a.1) <= 1,
        "{sizes:?}"
    );
    let out = d.join("bad");
    let r = crate::support::analyse(&["shape", "--builtin", "P2", "--dpi", "5", "--out", s(&out)]);
    assert!(!r.ok && r.stderr.contains("--dpi 5"), "{}", r.stderr);
    assert!(!out.exists());
}
