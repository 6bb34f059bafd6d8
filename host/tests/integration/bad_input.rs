//! Bad input by class, end to end through `analyse`: hostile sizes, degenerate bodies, outputs
//! that would destroy inputs or mix runs, statistics that cannot answer, frames at their true bit
//! depth, and messages. One test per class; each class tries several members.

use std::path::{Path, PathBuf};

use rebound_host::image::{GrayImage, write_pgm, write_tiff_gray16};

use crate::frames_cli::{scene, write_frames};
use crate::support::{Run, analyse, analyse_ok, scratch};

/// `analyse ARGS` fails quickly with an error naming `needle`, never a panic or Debug text, and
/// writes nothing at `out` (nor a partial folder beside it).
fn refused(args: &[&str], out: &Path, needle: &str) -> String {
    refused_run(analyse(args), args, out, needle)
}

/// [`refused`] with the address space capped at 1 GB (`ulimit -v`, as the user who found the
/// allocation aborts ran): a size check that came after an allocation would abort here.
fn refused_capped(args: &[&str], out: &Path, needle: &str) -> String {
    let o = std::process::Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 1000000; exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_analyse"))
        .args(args)
        .stdin(std::process::Stdio::null())
        .output()
        .unwrap();
    let run = Run {
        ok: o.status.success(),
        stdout: String::from_utf8_lossy(&o.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&o.stderr).into_owned(),
    };
    refused_run(run, args, out, needle)
}

fn refused_run(run: Run, args: &[&str], out: &Path, needle: &str) -> String {
    let Run { ok, stderr, .. } = run;
    assert!(!ok, "{args:?} succeeded");
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    assert!(!stderr.contains("memory allocation"), "{args:?}: {stderr}");
    assert!(
        stderr.contains(needle),
        "{args:?}: `{needle}` not in: {stderr}"
    );
    // Rust Debug text of an error: `Name(Variant)` or `Name { field: .. }`.
    for debug in [
        "Error(",
        "Impact(",
        "FrontEnd(",
        "Elastic {",
        "Some(",
        "\"}",
    ] {
        assert!(!stderr.contains(debug), "{args:?}: Debug text in: {stderr}");
    }
    assert!(!out.exists(), "{args:?} created {}", out.display());
    if let Some(parent) = out.parent() {
        let partial = std::fs::read_dir(parent)
            .unwrap()
            .filter_map(|e| e.ok())
            .any(|e| e.file_name().to_string_lossy().contains(".partial-"));
        assert!(
            !partial,
            "{args:?} left a partial folder in {}",
            parent.display()
        );
    }
    stderr
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A PNG whose header claims `w` x `h` (CRC fixed) over a tiny IDAT.
fn hostile_png(path: &Path, w: u32, h: u32) {
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, 4, 4);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Sixteen);
        enc.write_header()
            .unwrap()
            .write_image_data(&[0; 32])
            .unwrap();
    }
    bytes[16..20].copy_from_slice(&w.to_be_bytes());
    bytes[20..24].copy_from_slice(&h.to_be_bytes());
    let mut c = 0xffff_ffffu32;
    for &b in &bytes[12..29] {
        c ^= u32::from(b);
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xedb8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    bytes[29..33].copy_from_slice(&(!c).to_be_bytes());
    std::fs::write(path, bytes).unwrap();
}

/// A little-endian TIFF whose one page claims `w` x `h` 16-bit pixels over 4 bytes of data.
fn hostile_tiff(path: &Path, w: u32, h: u32) {
    let entries: [(u16, u16, u32); 9] = [
        (256, 4, w),
        (257, 4, h),
        (258, 3, 16),
        (259, 3, 1),
        (262, 3, 1),
        (273, 4, 8 + 2 + 12 * 9 + 4),
        (277, 3, 1),
        (278, 4, h),
        (279, 4, 4),
    ];
    let mut b = b"II*\0".to_vec();
    b.extend(8u32.to_le_bytes());
    b.extend((entries.len() as u16).to_le_bytes());
    for (tag, ty, v) in entries {
        b.extend(tag.to_le_bytes());
        b.extend(ty.to_le_bytes());
        b.extend(1u32.to_le_bytes());
        if ty == 3 {
            b.extend((v as u16).to_le_bytes());
            b.extend([0, 0]);
        } else {
            b.extend(v.to_le_bytes());
        }
    }
    b.extend([0; 8]);
    std::fs::write(path, b).unwrap();
}

#[test]
fn sizes_and_counts_above_the_limits_are_refused_before_any_work() {
    let d = scratch("bad-sizes");
    let out = d.join("out");
    let o = s(&out);
    // Image headers: PNG, PGM (binary and ASCII), each side and the pixel count.
    for (name, w, h) in [
        ("a.png", 100_000, 100_000),
        ("b.png", 65_536, 65_536),
        ("c.png", 30_000, 30_000),
    ] {
        let dir = d.join(name.replace('.', "_"));
        std::fs::create_dir_all(&dir).unwrap();
        hostile_png(&dir.join(name), w, h);
        refused_capped(&["frames", s(&dir), "--out", o], &out, "limit");
    }
    for (w, h) in [(100_000, 100_000), (60_000, 60_000)] {
        let tif = d.join("big.tif");
        hostile_tiff(&tif, w, h);
        refused_capped(&["frames", s(&tif), "--out", o], &out, "big.tif (page 0)");
        refused(
            &["shape", s(&tif), "--um-per-px", "1", "--out", o],
            &out,
            "limit",
        );
    }
    for header in ["P5 100000 100000 65535\n", "P2 9000 9000 255\n"] {
        let dir = d.join("pgm");
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("f.pgm"), header).unwrap();
        refused_capped(&["frames", s(&dir), "--out", o], &out, "limit");
    }
    // Counts of the command line.
    let huge = "1000000000000";
    for args in [
        vec!["simulate", "--model", "ms", "--shape", "P1", "--n", huge],
        vec![
            "simulate",
            "--model",
            "ms",
            "--shape",
            "P1",
            "--n",
            "18446744073709551615",
        ],
        vec!["diagnose", "--measured", "m.csv", "--n-sim", huge],
        vec!["diagnose", "--self-check", "--n-meas", huge],
        vec!["diagnose", "--self-check", "--trials", huge],
        vec!["diagnose", "--self-check", "--perms", huge],
        vec!["render", "--frames", "1000000000"],
        vec!["feeder", "--sweep-step=1e-9"],
        vec!["feeder", "--step-runs", "1000000000"],
        vec!["frames", s(&d.join("pgm")), "--bins", "1000000000"],
    ] {
        let mut a = args.clone();
        a.extend(["--out", o]);
        refused_capped(&a, &out, "limit");
    }
    // The benchmarks draw their synthetic frames from counts too (they take no --out).
    for args in [
        vec!["bench", "frontend", "--blobs", huge],
        vec!["bench", "frontend", "--width", "60000", "--frames", "100"],
        vec!["bench", "frontend", "--width", "4096", "--frames", "10000"],
        vec!["bench", "frames", "--frames", huge],
        vec!["bench", "frames", "--dense", "100000"],
    ] {
        refused_capped(&args, &out, "limit");
    }
    for args in [
        ["bench", "frontend", "--repeats", "0"],
        ["bench", "frames", "--every", "0"],
    ] {
        refused(&args, &out, "at least 1");
    }
    // Counts and rates of the scenario files.
    let m = d.join("m.toml");
    std::fs::write(
        &m,
        "[measured.t]\nn = 1000000000000\ne = { mean = 0.5, cv = 10.0, x50 = 0.5 }\n",
    )
    .unwrap();
    refused(
        &["diagnose", "--measured", s(&m), "--out", o],
        &out,
        "limit",
    );
    for (text, cmd) in [
        ("[feeder]\nrelease_rate_hz = 1e9\n", "render"),
        ("frames = 4000000000\n", "render"),
        ("[release]\nsaturation_per_s = 1e12\n", "feeder"),
        ("[flight]\nfall_time_sd_s = 1e9\n", "feeder"),
        ("[camera]\nwidth = 16384\nheight = 16384\n", "render"),
    ] {
        let sc = d.join("sc.toml");
        std::fs::write(&sc, text).unwrap();
        refused_capped(&[cmd, "--scenario", s(&sc), "--out", o], &out, "sc.toml");
    }
}

#[test]
fn degenerate_bodies_are_refused_and_unphysical_impacts_flagged() {
    let d = scratch("bad-dem");
    let out = d.join("out");
    let o = s(&out);
    // Radii that would take the time step to nothing (or overflow), in a clump file.
    for r in ["1e-70", "0", "1e300", "nan", "-1e-4"] {
        let clump = d.join("t.csv");
        std::fs::write(&clump, format!("x,y,z,r\n0,0,0,{r}\n")).unwrap();
        let shape = s(&clump);
        refused(
            &[
                "simulate", "--model", "ms", "--shape", shape, "--n", "1", "--out", o,
            ],
            &out,
            "t.csv",
        );
    }
    // ... and pixel sizes that would write such a clump (or NaN) from an image.
    let mut disc = GrayImage::new(40, 40, 8);
    for y in 0..40 {
        for x in 0..40 {
            let inside = (x as i32 - 20).pow(2) + (y as i32 - 20).pow(2) < 150;
            disc.set(x, y, if inside { 0 } else { 255 });
        }
    }
    let img = d.join("disc.pgm");
    write_pgm(&disc, &img).unwrap();
    for um in ["1e300", "1e-300", "inf", "0"] {
        let flag = format!("--um-per-px={um}");
        refused(&["shape", s(&img), &flag, "--out", o], &out, "--um-per-px");
    }
    // Speeds beyond the contact law: a warning, counts in summary.json, no NaN or inf written.
    let run = analyse_ok(&[
        "simulate", "--model", "ms", "--shape", "P1", "--n", "12", "--vn", "1000,0", "--out", o,
    ]);
    assert!(run.stderr.contains("validity"), "{}", run.stderr);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(summary["energy_gain"].is_u64() && summary["e_above_1"].is_u64());
    let table =
        rebound_host::collisions::CollisionTable::read(&out.join("collisions.csv")).unwrap();
    for r in table.qualified() {
        assert!(r.e.is_finite() && r.e <= 1.0 + 1e-9, "e = {}", r.e);
    }
    assert!(table.extra_columns.iter().any(|c| c == "energy_gain"));
}

#[test]
fn outputs_never_destroy_inputs_nor_mix_runs() {
    let d = scratch("bad-outputs");
    let rec = d.join("rec");
    std::fs::create_dir_all(&rec).unwrap();
    write_frames(&scene(), &rec, 60);
    let last = rec.join("frame_0059.pgm");
    let before = std::fs::read(&last).unwrap();
    let out = d.join("S");
    let o = s(&out);
    // An output onto an input, or a folder holding one, is refused before any work.
    refused(
        &["frames", s(&rec), "--records", s(&last), "--out", o],
        &out,
        "input",
    );
    assert_eq!(
        std::fs::read(&last).unwrap(),
        before,
        "the input frame changed"
    );
    let inside = rec.join("result");
    refused(&["frames", s(&rec), "--out", s(&rec)], &inside, "input");
    let file = d.join("file.txt");
    std::fs::write(&file, "mine").unwrap();
    let st = analyse(&["frames", s(&rec), "--out", s(&file)]);
    assert!(!st.ok && st.stderr.contains("is a file"), "{}", st.stderr);
    let other = d.join("other");
    std::fs::create_dir_all(&other).unwrap();
    std::fs::write(other.join("notes.txt"), "mine").unwrap();
    let st = analyse(&["frames", s(&rec), "--out", s(&other)]);
    assert!(!st.ok && st.stderr.contains("holds files"), "{}", st.stderr);
    assert_eq!(
        std::fs::read_to_string(other.join("notes.txt")).unwrap(),
        "mine"
    );

    // A re-run replaces the earlier run whole: no file of it is left.
    analyse_ok(&["frames", s(&rec), "--out", o, "--no-plots"]);
    std::fs::write(out.join("cdf_e.svg"), "an earlier run's plot").unwrap();
    analyse_ok(&[
        "frames",
        s(&rec),
        "--out",
        o,
        "--no-plots",
        "--records",
        s(&out.join("r.bin")),
    ]);
    assert!(!out.join("cdf_e.svg").exists());
    assert!(out.join("r.bin").exists() && out.join("collisions.csv").exists());

    // A failed run leaves the earlier output as it was and no partial file.
    let broken = d.join("broken");
    std::fs::create_dir_all(&broken).unwrap();
    write_frames(&scene(), &broken, 3);
    std::fs::write(broken.join("frame_0003.pgm"), b"P5 384 384 1023\n\x00\x01").unwrap();
    let earlier = std::fs::read(out.join("collisions.csv")).unwrap();
    let st = analyse(&["frames", s(&broken), "--out", o]);
    assert!(
        !st.ok && st.stderr.contains("frame_0003.pgm"),
        "{}",
        st.stderr
    );
    assert_eq!(std::fs::read(out.join("collisions.csv")).unwrap(), earlier);
    let leftovers: Vec<PathBuf> = std::fs::read_dir(&d)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.to_string_lossy().contains(".partial-"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");

    // Renders: a shorter re-render leaves none of the longer one's frames.
    let r = d.join("R");
    analyse_ok(&["render", "--frames", "12", "--out", s(&r)]);
    analyse_ok(&["render", "--frames", "5", "--out", s(&r)]);
    let frames = std::fs::read_dir(&r)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "pgm")
        })
        .count();
    assert_eq!(frames, 5);
    // Another command's output is not overwritten.
    let st = analyse(&["frames", s(&rec), "--out", s(&r)]);
    assert!(
        !st.ok && st.stderr.contains("analyse render"),
        "{}",
        st.stderr
    );

    // merge: the output may not be one of the shards.
    let (s1, s2) = (d.join("s1"), d.join("s2"));
    for (k, dir) in [("1/2", &s1), ("2/2", &s2)] {
        analyse_ok(&[
            "simulate",
            "--model",
            "ms",
            "--shape",
            "P1",
            "--n",
            "4",
            "--shard",
            k,
            "--out",
            s(dir),
        ]);
    }
    let shard1 = std::fs::read(s1.join("collisions.csv")).unwrap();
    let st = analyse(&["merge", s(&s1), s(&s2), "--out", s(&s1)]);
    assert!(!st.ok && st.stderr.contains("input"), "{}", st.stderr);
    assert_eq!(std::fs::read(s1.join("collisions.csv")).unwrap(), shard1);
}

#[test]
fn sixteen_bit_files_are_read_at_their_significant_bits() {
    let d = scratch("bad-depth");
    let (pgm, tif) = (d.join("pgm"), d.join("tif"));
    std::fs::create_dir_all(&pgm).unwrap();
    std::fs::create_dir_all(&tif).unwrap();
    // The same 10-bit pixels as 10-bit PGMs (maxval 1023) and as one 16-bit multi-page TIFF.
    write_frames(&scene(), &pgm, 120);
    let mut pages = Vec::new();
    for k in 0..120 {
        let mut img =
            rebound_host::image::read_pgm(&pgm.join(format!("frame_{k:04}.pgm"))).unwrap();
        assert_eq!(img.bit_depth, 10);
        img.bit_depth = 16;
        pages.push(img);
    }
    write_tiff_gray16(&pages, &tif.join("rec.tif")).unwrap();
    let (a, b) = (d.join("a"), d.join("b"));
    let ra = analyse_ok(&[
        "frames",
        s(&pgm),
        "--out",
        s(&a),
        "--no-plots",
        "--records",
        s(&a.join("r.bin")),
    ]);
    let rb = analyse_ok(&[
        "frames",
        s(&tif),
        "--out",
        s(&b),
        "--no-plots",
        "--records",
        s(&b.join("r.bin")),
    ]);
    assert!(rb.stderr.contains("from the data"), "{}", rb.stderr);
    // One sentence, not a source line's indentation carried into the message.
    assert!(!rb.stderr.contains("  "), "{}", rb.stderr);
    for f in ["r.bin", "collisions.csv", "frames.csv", "tracks.csv"] {
        let (x, y) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        assert!(
            x == y,
            "{f} differs between the 10-bit PGM and the 16-bit TIFF"
        );
    }
    assert_eq!(ra.stdout, rb.stdout);
    // --bit-depth sets them; a pixel above them is an error naming it, and more bits than the
    // samples hold is refused.
    let c = d.join("c");
    analyse_ok(&[
        "frames",
        s(&tif),
        "--bit-depth",
        "10",
        "--out",
        s(&c),
        "--no-plots",
    ]);
    assert_eq!(
        std::fs::read(c.join("frames.csv")).unwrap(),
        std::fs::read(a.join("frames.csv")).unwrap()
    );
    let e = d.join("e");
    refused(
        &["frames", s(&tif), "--bit-depth", "8", "--out", s(&e)],
        &e,
        "8 significant bits",
    );
    refused(
        &["frames", s(&pgm), "--bit-depth", "12", "--out", s(&e)],
        &e,
        "more than",
    );
    refused(
        &["frames", s(&pgm), "--bit-depth", "17", "--out", s(&e)],
        &e,
        "17",
    );
}

/// A measured collisions.csv of `n` qualified impacts from a simulated lens batch, with `edit`
/// applied to every row's cells.
/// An edit of row `i`'s cells, given the header.
type RowEdit = dyn Fn(usize, &mut [String], &[String]);

fn measured(d: &Path, name: &str, edit: &RowEdit) -> PathBuf {
    let sim = d.join("sim");
    if !sim.exists() {
        analyse_ok(&[
            "simulate",
            "--model",
            "ms",
            "--shape",
            "P1",
            "--n",
            "400",
            "--observe",
            "lens",
            "--out",
            s(&sim),
        ]);
    }
    let text = std::fs::read_to_string(sim.join("collisions.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let mut out = header.join(",") + "\n";
    for (i, l) in lines.enumerate() {
        let mut cells: Vec<String> = l.split(',').map(String::from).collect();
        edit(i, &mut cells, &header);
        out += &(cells.join(",") + "\n");
    }
    let p = d.join(name);
    std::fs::write(&p, out).unwrap();
    p
}

fn col(header: &[String], name: &str) -> usize {
    header.iter().position(|h| h == name).unwrap()
}

#[test]
fn statistics_refuse_what_cannot_answer_and_count_what_they_drop() {
    let d = scratch("bad-stats");
    let out = d.join("out");
    let o = s(&out);
    let plain = measured(&d, "plain.csv", &|_, _, _| {});
    let quick = ["--n-sim", "100", "--boot", "20", "--candidates", "drag"];
    // A permutation count whose smallest p-value cannot reach alpha.
    for perms in ["19", "50", "0"] {
        let mut a = vec![
            "diagnose",
            "--measured",
            s(&plain),
            "--perms",
            perms,
            "--out",
            o,
        ];
        a.extend(quick);
        refused(&a, &out, "--perms");
    }
    // A count of zero is refused, never quietly raised to one.
    refused(
        &["diagnose", "--self-check", "--trials", "0", "--out", o],
        &out,
        "--trials",
    );
    // Non-finite values: counted per column with the file's name; one stated minimum.
    let nan = measured(&d, "nan.csv", &|i, c, h| {
        if i % 2 == 0 {
            c[col(h, "en")] = "inf".into();
        }
        if i % 3 == 0 {
            c[col(h, "dtheta_deg")] = "NaN".into();
        }
    });
    let e = refused(
        &["diagnose", "--measured", s(&nan), "--out", o],
        &out,
        "nan.csv",
    );
    assert!(
        e.contains("en:") && e.contains("dtheta:") && e.contains("needs at least"),
        "{e}"
    );
    let need = rebound_host::diagnose::min_measured(0.3);
    assert!(e.contains(&format!("at least {need}")), "{e}");
    // Degenerate data: every e the same gives a gap measured in the baseline's spread, on purpose.
    let flat = measured(&d, "flat.csv", &|_, c, h| c[col(h, "e")] = "0.5".into());
    let mut a = vec!["diagnose", "--measured", s(&flat), "--out", o];
    a.extend(quick);
    let run = analyse_ok(&a);
    assert!(!run.stdout.contains("verdict: none"), "{}", run.stdout);
    let dj: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("diagnosis.json")).unwrap())
            .unwrap();
    assert!(dj["notes"].to_string().contains("zero spread"), "{dj}");
    // A feeder scenario's number that is no number.
    for text in [
        "[release]\nthreshold_hz = nan\n",
        "[flight]\ndrop_height_m = inf\n",
    ] {
        let sc = d.join("f.toml");
        std::fs::write(&sc, text).unwrap();
        let f = d.join("f");
        refused(
            &["feeder", "--scenario", s(&sc), "--out", s(&f)],
            &f,
            "finite",
        );
    }
}

#[test]
fn messages_name_the_file_and_what_is_valid() {
    let d = scratch("bad-messages");
    let out = d.join("out");
    let o = s(&out);
    refused(
        &[
            "simulate",
            "--model",
            "ms",
            "--shape",
            "/nonexistent.csv",
            "--out",
            o,
        ],
        &out,
        "no such file",
    );
    refused(
        &["frames", "/nonexistent", "--out", o],
        &out,
        "no such file or folder",
    );
    let rec = d.join("rec");
    std::fs::create_dir_all(&rec).unwrap();
    write_frames(&scene(), &rec, 3);
    refused(
        &["frames", s(&rec), "--window", "0", "--out", o],
        &out,
        "at least 2",
    );
    // A truncated TIFF names its page.
    let tif = d.join("cut.tif");
    let page = GrayImage::new(64, 64, 16);
    write_tiff_gray16(&[page.clone(), page], &tif).unwrap();
    let bytes = std::fs::read(&tif).unwrap();
    for cut in [bytes.len() / 3, bytes.len() - 20, 12] {
        std::fs::write(&tif, &bytes[..cut]).unwrap();
        refused(&["frames", s(&tif), "--out", o], &out, "cut.tif (page");
    }
    // Bytes that hold no record are not an analysis.
    let junk = d.join("junk.bin");
    std::fs::write(
        &junk,
        (0..3000u32)
            .map(|i| (i * 7919 % 251) as u8)
            .collect::<Vec<_>>(),
    )
    .unwrap();
    refused(
        &["records", s(&junk), "--out", o],
        &out,
        "not a record stream",
    );
}

/// A reader that stops early (`analyse ... | head`) ends the run quietly: no panic text, and the
/// output folder is either absent or complete.
#[test]
fn a_closed_stdout_ends_the_run_quietly() {
    use std::process::{Command, Stdio};
    let dir = scratch("closed-stdout");
    let out = dir.join("R");
    let mut child = Command::new(env!("CARGO_BIN_EXE_analyse"))
        .args(["render", "--frames", "20", "--out"])
        .arg(&out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Close the read end before the render has printed anything.
    drop(child.stdout.take());
    let done = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&done.stderr);
    assert!(
        !stderr.contains("panicked") && !stderr.contains("Broken pipe"),
        "{stderr}"
    );
    if out.exists() {
        assert!(
            out.join("frame_000019.pgm").exists(),
            "an incomplete render"
        );
    }
}
