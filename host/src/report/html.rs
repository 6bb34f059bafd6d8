//! `report.html`: one self-contained file to share a run (frames, records, simulate, diagnose):
//! the result summary and tables, every figure as inline SVG, and the run's provenance when the
//! result has one. No external reference of any kind (no CSS, script, font or image file), so it
//! opens in a browser without a network and survives being mailed.
//!
//! The page is built from the result value the command writes as JSON (summary.json,
//! diagnosis.json), so the two cannot disagree.

use std::fmt::Write;

use serde_json::Value;

/// One block of a report section.
#[derive(Clone, Debug, PartialEq)]
pub enum Block {
    /// A paragraph of plain text.
    Text(String),
    /// Preformatted text (a printed report).
    Pre(String),
    Table {
        header: Vec<String>,
        rows: Vec<Vec<String>>,
    },
    /// An SVG figure (its text, from plotters) with a caption.
    Figure { caption: String, svg: String },
    /// Lines of a list (notes, warnings).
    List(Vec<String>),
}

/// A section: heading and blocks.
#[derive(Clone, Debug, PartialEq)]
pub struct Section {
    pub heading: String,
    pub blocks: Vec<Block>,
}

impl Section {
    pub fn new(heading: &str, blocks: Vec<Block>) -> Self {
        Self {
            heading: heading.to_string(),
            blocks,
        }
    }
}

const STYLE: &str = "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#111}\
table{border-collapse:collapse;margin:0.5em 0 1.5em}th,td{border:1px solid #bbb;padding:0.2em 0.6em;text-align:right}\
th{background:#eee}td:first-child,th:first-child{text-align:left}pre{background:#f6f6f6;padding:0.8em;overflow-x:auto}\
figure{margin:1em 0 2em}figure svg{max-width:100%;height:auto;border:1px solid #ddd}figcaption{color:#444;font-size:0.9em}";

/// HTML text with `<`, `>`, `&` and quotes escaped.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// An SVG document as inline markup: the XML declaration and the namespace URL dropped (HTML
/// parsers put an inline `<svg>` in the SVG namespace themselves), so the page holds no URL.
pub fn inline_svg(svg: &str) -> String {
    let start = svg.find("<svg").unwrap_or(0);
    svg[start..]
        .replace(" xmlns=\"http://www.w3.org/2000/svg\"", "")
        .replace(" xmlns:xlink=\"http://www.w3.org/1999/xlink\"", "")
}

/// A JSON value as short text for a table cell.
pub fn cell(v: &Value) -> String {
    match v {
        Value::Null => "-".into(),
        Value::String(s) => s.clone(),
        Value::Number(n) => match n.as_f64() {
            Some(x) if n.is_f64() => crate::report::table::sig(x, 4),
            _ => n.to_string(),
        },
        other => other.to_string(),
    }
}

/// A table of an object of objects (e.g. observables -> statistics): one row per key, one
/// column per inner key (in first-seen order); `None` when `v` is not of that form.
pub fn object_table(v: &Value, first: &str) -> Option<Block> {
    let obj = v.as_object()?;
    let mut cols: Vec<String> = Vec::new();
    for inner in obj.values() {
        if let Some(o) = inner.as_object() {
            for k in o.keys() {
                if !cols.contains(k) {
                    cols.push(k.clone());
                }
            }
        } else if !inner.is_null() {
            return None;
        }
    }
    let rows = obj
        .iter()
        .map(|(k, inner)| {
            std::iter::once(k.clone())
                .chain(cols.iter().map(|c| inner.get(c).map_or("-".into(), cell)))
                .collect()
        })
        .collect();
    Some(Block::Table {
        header: std::iter::once(first.to_string()).chain(cols).collect(),
        rows,
    })
}

/// A two-column table of an object's scalar entries (nested values as JSON text).
pub fn key_value_table(v: &Value) -> Option<Block> {
    let obj = v.as_object()?;
    Some(Block::Table {
        header: vec!["key".into(), "value".into()],
        rows: obj.iter().map(|(k, v)| vec![k.clone(), cell(v)]).collect(),
    })
}

/// The provenance section of a result, when it has a `provenance` object: tool, version, git,
/// command and seed, then every setting.
pub fn provenance(result: &Value) -> Option<Section> {
    let p = result.get("provenance")?.as_object()?;
    let mut rows: Vec<Vec<String>> = p
        .iter()
        .filter(|(k, _)| k.as_str() != "settings")
        .map(|(k, v)| vec![k.clone(), cell(v)])
        .collect();
    if let Some(settings) = p.get("settings").and_then(Value::as_object) {
        rows.extend(
            settings
                .iter()
                .map(|(k, v)| vec![format!("settings.{k}"), cell(v)]),
        );
    }
    Some(Section::new(
        "Provenance",
        vec![Block::Table {
            header: vec!["what".into(), "value".into()],
            rows,
        }],
    ))
}

/// The whole page: `title`, the result's provenance (if any) and `sections`.
pub fn render(title: &str, result: &Value, sections: &[Section]) -> String {
    let mut out = String::new();
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{}</h1>\n",
        escape(title),
        escape(title)
    );
    let prov = provenance(result);
    for s in sections.iter().chain(prov.as_ref()) {
        let _ = writeln!(out, "<section>\n<h2>{}</h2>", escape(&s.heading));
        for b in &s.blocks {
            match b {
                Block::Text(t) => {
                    let _ = writeln!(out, "<p>{}</p>", escape(t));
                }
                Block::Pre(t) => {
                    let _ = writeln!(out, "<pre>{}</pre>", escape(t));
                }
                Block::List(items) => {
                    out.push_str("<ul>\n");
                    for i in items {
                        let _ = writeln!(out, "<li>{}</li>", escape(i));
                    }
                    out.push_str("</ul>\n");
                }
                Block::Table { header, rows } => {
                    out.push_str("<table>\n<thead><tr>");
                    for h in header {
                        let _ = write!(out, "<th>{}</th>", escape(h));
                    }
                    out.push_str("</tr></thead>\n<tbody>\n");
                    for r in rows {
                        out.push_str("<tr>");
                        for c in r {
                            let _ = write!(out, "<td>{}</td>", escape(c));
                        }
                        out.push_str("</tr>\n");
                    }
                    out.push_str("</tbody>\n</table>\n");
                }
                Block::Figure { caption, svg } => {
                    let _ = writeln!(
                        out,
                        "<figure>\n{}\n<figcaption>{}</figcaption>\n</figure>",
                        inline_svg(svg),
                        escape(caption)
                    );
                }
            }
        }
        out.push_str("</section>\n");
    }
    out.push_str("</body>\n</html>\n");
    out
}

/// The sections every statistics report shares (frames, records, simulate): the statistics of
/// `result["observables"]`, the counts, the printed report, the figures and why any is missing.
pub fn statistics_sections(
    result: &Value,
    printed: &str,
    figures: &crate::report::Drawn,
) -> Vec<Section> {
    let mut out = Vec::new();
    let mut stats = Vec::new();
    if let Some(t) = result
        .get("observables")
        .and_then(|v| object_table(v, "observable"))
    {
        stats.push(t);
    }
    if let Some(t) = result.get("counts").and_then(key_value_table) {
        stats.push(Block::Text("Counts:".into()));
        stats.push(t);
    }
    out.push(Section::new("Result", stats));
    if !printed.is_empty() {
        out.push(Section::new(
            "Report",
            vec![Block::Pre(printed.to_string())],
        ));
    }
    let mut figs: Vec<Block> = figures
        .svgs
        .iter()
        .map(|(stem, svg)| Block::Figure {
            caption: format!(
                "{stem} (also {stem}.svg / {stem}.png beside this file when drawn to files)"
            ),
            svg: svg.clone(),
        })
        .collect();
    if !figures.not_drawn.is_empty() {
        figs.push(Block::Text("Not drawn:".into()));
        figs.push(Block::List(figures.not_drawn.clone()));
    }
    out.push(Section::new("Figures", figs));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn page_is_escaped_and_holds_provenance_and_no_url() {
        let result = serde_json::json!({
            "observables": {"e": {"mean": 0.5, "n": 3}, "en": null},
            "provenance": {"tool": "analyse", "version": "0.1.0", "settings": {"frame_rate": 5000}}
        });
        let svg = "<?xml version=\"1.0\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"10\"><text>a&lt;b</text></svg>";
        let page = render(
            "run <1>",
            &result,
            &[Section::new(
                "Figures",
                vec![Block::Figure {
                    caption: "c".into(),
                    svg: svg.into(),
                }],
            )],
        );
        assert!(page.contains("<title>run &lt;1&gt;</title>"));
        assert!(page.contains("<h2>Provenance</h2>") && page.contains("settings.frame_rate"));
        assert!(!page.contains("http") && !page.contains("<?xml"));
        assert!(page.contains("<svg width=\"10\">"));
        let t = object_table(&result["observables"], "observable").unwrap();
        let Block::Table { header, rows } = t else {
            panic!()
        };
        assert_eq!(header, ["observable", "mean", "n"]);
        assert_eq!(rows[1], ["en", "-", "-"]);
        assert!(
            render("x", &serde_json::json!({}), &[])
                .find("Provenance")
                .is_none()
        );
    }
}
