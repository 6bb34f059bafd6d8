//! The library's layers as `host/src/lib.rs` states them: a module imports only from its own layer
//! or the layers below, and `dem` from nothing else of the crate. Read from the sources, so a new
//! import that breaks the layering fails here rather than in a reader's head.

use std::path::Path;

/// Each top-level module and its layer (lib.rs); the modules beside the stack take the layer of
/// what they may use: `image` and `limits` are leaves, `synthetic` sits on the vocabulary, `bench` on top.
const LAYERS: [(&str, u8); 18] = [
    ("dem", 1),
    ("limits", 1),
    ("image", 1),
    ("experiment", 2),
    ("collisions", 2),
    ("columns", 2),
    ("file_error", 2),
    ("report", 2),
    ("synthetic", 2),
    ("particle", 3),
    ("effects", 3),
    ("analysis", 3),
    ("camera", 4),
    ("simulation", 5),
    ("diagnose", 6),
    ("feeder", 6),
    ("bench", 7),
    ("lib", 7),
];

fn layer(module: &str) -> Option<u8> {
    LAYERS.iter().find(|(m, _)| *m == module).map(|l| l.1)
}

/// The top-level modules a source file names through `crate::` (in `use` trees and in paths).
fn imports(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (i, _) in text.match_indices("crate::") {
        let rest = &text[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            // `use crate::{a::{b, c}, d}`: the first name of every item at the group's top level.
            let (mut depth, mut start) = (0usize, true);
            for (k, ch) in group.char_indices() {
                match ch {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => start = true,
                    c if start && (c.is_alphanumeric() || c == '_') => {
                        let name: String = group[k..]
                            .chars()
                            .take_while(|c| c.is_alphanumeric() || *c == '_')
                            .collect();
                        out.push(name);
                        start = false;
                    }
                    _ => {}
                }
            }
        } else {
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            out.push(name);
        }
    }
    out
}

fn visit(dir: &Path, files: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            visit(&path, files);
        } else if path.extension().is_some_and(|e| e == "rs") {
            files.push(path);
        }
    }
}

#[test]
fn every_module_imports_only_from_its_layer_or_below() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    visit(&src, &mut files);
    let mut checked = 0;
    let mut wrong = Vec::new();
    for file in files {
        let rel = file.strip_prefix(&src).unwrap();
        let top = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy()
            .trim_end_matches(".rs")
            .to_string();
        if top == "bin" {
            continue; // the command line is above every layer
        }
        let own = layer(&top).unwrap_or_else(|| panic!("{top} has no layer in LAYERS"));
        let text = std::fs::read_to_string(&file).unwrap();
        for name in imports(&text) {
            if name == top {
                continue;
            }
            let theirs = layer(&name).unwrap_or_else(|| panic!("{name} has no layer in LAYERS"));
            if theirs > own || (top == "dem" && name != "dem") {
                wrong.push(format!("{} imports crate::{name}", rel.display()));
            }
            checked += 1;
        }
    }
    assert!(
        checked > 100,
        "only {checked} imports found: the scan is broken"
    );
    assert!(
        wrong.is_empty(),
        "imports against the layers:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn the_scan_reads_use_groups_and_paths() {
    let names =
        imports("use crate::{camera::{Observation, lens}, dem};\nlet x = crate::report::stats::x;");
    assert_eq!(names, ["camera", "dem", "report"]);
}
