//! report.html of frames, simulate and diagnose: one self-contained file (no URL, no external
//! CSS, script, font or image; every figure inline SVG; tables present), and, when a browser is
//! installed, rendered headless to a screenshot that shows the page.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::support::{analyse_ok, scratch};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The report.html of a small run of each command (folder name, page text).
fn pages(tag: &str) -> (PathBuf, Vec<(String, String)>) {
    let d = scratch(tag);
    let (sim, lens, ren, fr, diag) = (
        d.join("sim"),
        d.join("lens"),
        d.join("ren"),
        d.join("fr"),
        d.join("diag"),
    );
    analyse_ok(&[
        "simulate",
        "--model",
        "ms",
        "--shape",
        "P1",
        "--n",
        "60",
        "--out",
        s(&sim),
    ]);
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
        s(&lens),
    ]);
    analyse_ok(&["render", "--frames", "120", "--out", s(&ren)]);
    analyse_ok(&["frames", s(&ren), "--out", s(&fr)]);
    let measured = lens.join("collisions.csv");
    analyse_ok(&[
        "diagnose",
        "--measured",
        s(&measured),
        "--n-sim",
        "100",
        "--boot",
        "20",
        "--candidates",
        "drag",
        "--dpi",
        "60",
        "--out",
        s(&diag),
    ]);
    let pages = [("sim", &sim), ("fr", &fr), ("diag", &diag)]
        .iter()
        .map(|(n, dir)| {
            let text = std::fs::read_to_string(dir.join("report.html")).unwrap();
            (n.to_string(), text)
        })
        .collect();
    (d, pages)
}

fn count(text: &str, what: &str) -> usize {
    text.matches(what).count()
}

/// The structural checks: a whole document, nothing fetched, figures inline, tags balanced.
fn self_contained(name: &str, page: &str) {
    assert!(page.starts_with("<!DOCTYPE html>"), "{name}");
    for tag in [
        "<html", "<head>", "<title>", "<style>", "<body>", "</body>", "</html>",
    ] {
        assert_eq!(count(page, tag), 1, "{name}: {tag}");
    }
    let lower = page.to_ascii_lowercase();
    for external in [
        "http://", "https://", "<script", "<link", "<img", "<iframe", "@import", "url(", " src=",
        " href=",
    ] {
        assert!(
            !lower.contains(external),
            "{name}: `{external}` refers outside the file"
        );
    }
    for tag in [
        "table", "tr", "section", "figure", "ul", "pre", "svg", "thead", "tbody",
    ] {
        assert_eq!(
            count(page, &format!("<{tag}>")) + count(page, &format!("<{tag} ")),
            count(page, &format!("</{tag}>")),
            "{name}: <{tag}> not balanced"
        );
    }
    assert!(
        count(page, "<table>") >= 1 && count(page, "<td>") > 4,
        "{name}: no table"
    );
    // Every figure is an inline SVG.
    for fig in page.split("<figure>").skip(1) {
        let body = &fig[..fig.find("</figure>").unwrap()];
        assert!(
            body.trim_start().starts_with("<svg"),
            "{name}: a figure without its SVG"
        );
    }
}

#[test]
fn report_html_is_self_contained_and_renders_headless() {
    let (d, pages) = pages("html");
    for (name, page) in &pages {
        self_contained(name, page);
    }
    let page = |n: &str| &pages.iter().find(|p| p.0 == n).unwrap().1;
    // simulate and diagnose have figures; frames with nothing qualified says why it has none.
    assert!(
        count(page("sim"), "<figure>") >= 3,
        "simulate's page has no figures"
    );
    assert!(
        count(page("diag"), "<figure>") >= 4,
        "diagnose's page has no figures"
    );
    assert!(page("fr").contains("no impact qualified"), "{}", page("fr"));
    assert!(page("sim").contains("Contacts") && page("diag").contains("verdict"));
    // Provenance: rendered from the result's `provenance` object (summary.json, diagnosis.json).
    for (name, page) in &pages {
        assert!(
            page.contains("<h2>Provenance</h2>")
                && page.contains("settings.")
                && page.contains("analyse"),
            "{name}: no provenance section"
        );
    }

    let browser = ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|b| {
            Command::new("sh")
                .args(["-c", &format!("command -v {b}")])
                .output()
                .is_ok_and(|o| o.status.success())
        });
    let Some(browser) = browser else {
        println!(
            "SKIPPED the headless render of report.html: no chromium, chromium-browser or \
             google-chrome on PATH (the self-containment checks above ran)"
        );
        return;
    };
    for (name, _) in &pages {
        let html = d.join(name).join("report.html");
        let shot = d.join(format!("{name}.png"));
        let profile = d.join(format!("profile-{name}"));
        let out = Command::new(browser)
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-dev-shm-usage",
                // Nothing may be fetched: any network access fails.
                "--proxy-server=127.0.0.1:9",
                "--hide-scrollbars",
                "--window-size=1200,1600",
                &format!("--user-data-dir={}", profile.display()),
                &format!("--screenshot={}", shot.display()),
                &format!("file://{}", html.display()),
            ])
            .output()
            .unwrap();
        assert!(
            shot.exists(),
            "{browser} wrote no screenshot of {name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let file = std::fs::File::open(&shot).unwrap();
        let mut reader = png::Decoder::new(std::io::BufReader::new(file))
            .read_info()
            .unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        let bpp = info.color_type.samples();
        let px = buf[..info.buffer_size()].chunks_exact(bpp);
        let dark = px
            .clone()
            .filter(|p| p[..3].iter().all(|&c| c < 80))
            .count();
        let colour = px
            .filter(|p| p[..3].iter().max().unwrap() - p[..3].iter().min().unwrap() > 80)
            .count();
        assert!(
            dark > 500,
            "{name}: the screenshot shows no text ({dark} dark pixels)"
        );
        if *name != "fr" {
            assert!(
                colour > 500,
                "{name}: the screenshot shows no figure ({colour} coloured pixels)"
            );
        }
    }
}
