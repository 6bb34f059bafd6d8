//! The output folder of an analysis (`analyse frames`, `analyse records`): `collisions.csv`,
//! `tracks.csv`, `frames.csv`, `detections.csv` (if listed), `summary.json`, `report.txt` and the
//! plots, from the records the shared analyser emitted (directly or through a record stream).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::analysis::rows::{FrameRow, FrameTotals, RecordRows, Units, write_tracks};
use crate::collisions::{CollisionTable, CollisionsError};
use crate::file_error::FileError;
use crate::report::html;
use crate::report::truth::{compare, format_truth};
use crate::report::{
    Counts, Drawn, FigureOptions, Reference, ReportError, Summary, TrendConfig, format_table,
    plot_svgs, summarise, write_plots, write_summary,
};

/// How the report is made.
#[derive(Clone, Debug, Default)]
pub struct ReportOptions {
    pub trend: TrendConfig,
    /// Published figures printed beside ours.
    pub reference: Option<&'static Reference>,
    /// Skip the plot files (faster; the numbers are the same; report.html still has its figures).
    pub no_plots: bool,
    /// PNG resolution and the run's label for the titles.
    pub figures: FigureOptions,
    /// How the analysis was run, recorded in `summary.json`.
    pub provenance: Option<crate::report::provenance::Provenance>,
}

#[derive(Debug, Error)]
pub enum OutputError {
    #[error(transparent)]
    File(#[from] FileError),
    #[error(transparent)]
    Collisions(#[from] CollisionsError),
    #[error(transparent)]
    Report(#[from] ReportError),
}

/// What was written.
#[derive(Clone, Debug)]
pub struct Written {
    pub summary: Summary,
    /// The printed report (also in `report.txt`).
    pub table: String,
    pub files: Vec<PathBuf>,
    /// Why plots that could not be drawn were not (also in report.txt and report.html).
    pub not_drawn: Vec<String>,
}

/// The counts of `summary.json` from the frame totals, plus `extra_dropped` (e.g. a stream's
/// corrupt frames).
pub fn counts_from_totals(t: &FrameTotals, extra_dropped: &BTreeMap<String, u64>) -> Counts {
    let mut dropped: BTreeMap<String, u64> = [
        ("runs", t.runs_dropped),
        ("blobs", t.blobs_dropped),
        ("blobs_unprocessed", t.blobs_unprocessed),
        ("births", t.births_dropped),
        ("bad_pixels", t.bad_pixels),
        ("rejected_rows", t.rejected_rows),
        ("abandoned_blobs", t.abandoned_blobs),
        ("link_dropped_track_points", t.link_dropped_track_points),
        ("link_dropped_impacts", t.link_dropped_impacts),
        ("link_dropped_frames", t.link_dropped_frames),
    ]
    .into_iter()
    .filter(|(_, v)| *v > 0)
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    dropped.extend(extra_dropped.iter().map(|(k, v)| (k.clone(), *v)));
    let events = [
        ("ambiguous", t.ambiguous),
        ("merges", t.merges),
        ("group_overflow", t.group_overflow),
    ]
    .into_iter()
    .filter(|(_, v)| *v > 0)
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    Counts {
        frames: t.frames,
        detected: t.blobs,
        tracked: t.births,
        dropped,
        events,
        ..Default::default()
    }
}

/// Write every output of `rows` into `dir` (created if missing).
pub fn write_outputs(
    rows: &RecordRows,
    units: &Units,
    extra_dropped: &BTreeMap<String, u64>,
    dir: &Path,
    opts: &ReportOptions,
) -> Result<Written, OutputError> {
    write_outputs_with_truth(rows, units, extra_dropped, dir, opts, None)
}

/// [`write_outputs`], plus, given the truth of a rendered scenario (`gt_particles.csv`), the
/// "measured against truth" section in `summary.json` and the printed report.
pub fn write_outputs_with_truth(
    rows: &RecordRows,
    units: &Units,
    extra_dropped: &BTreeMap<String, u64>,
    dir: &Path,
    opts: &ReportOptions,
    truth: Option<&CollisionTable>,
) -> Result<Written, OutputError> {
    let io = FileError::io;
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let mut files = Vec::new();

    let table = rows.collision_table(units)?;
    let path = dir.join("collisions.csv");
    table.write(&path)?;
    files.push(path);

    let path = dir.join("tracks.csv");
    let file = File::create(&path).map_err(io(&path))?;
    write_tracks(&rows.tracks, BufWriter::new(file)).map_err(FileError::csv(&path))?;
    files.push(path);

    let path = dir.join("frames.csv");
    let csv_err = FileError::csv(&path);
    let mut w = csv::Writer::from_path(&path).map_err(&csv_err)?;
    if rows.frames.is_empty() {
        // serde writes the header with the first row; an empty file still gets its header.
        w.write_record(frame_columns()).map_err(&csv_err)?;
    }
    for f in &rows.frames {
        w.serialize(f).map_err(&csv_err)?;
    }
    w.flush().map_err(io(&path))?;
    files.push(path.clone());

    if let Some(d) = &rows.detections {
        let path = dir.join("detections.csv");
        let file = File::create(&path).map_err(io(&path))?;
        d.write(BufWriter::new(file)).map_err(io(&path))?;
        files.push(path);
    }

    let counts = counts_from_totals(&rows.totals, extra_dropped);
    let mut summary = summarise(&table, counts, &opts.trend);
    summary.truth = truth.map(|t| compare(&table, t));
    summary.provenance.clone_from(&opts.provenance);
    write_summary(&summary, dir)?;
    files.push(dir.join("summary.json"));

    let mut text = format_table(&summary, opts.reference);
    if let Some(c) = &summary.truth {
        text.push_str(&format_truth(c));
    }
    let label = opts.figures.label.as_deref();
    let drawn = if opts.no_plots {
        plot_svgs(&table, &summary, label).map_err(ReportError::from)?
    } else {
        write_plots(&table, &summary, dir, &opts.figures).map_err(ReportError::from)?
    };
    text.push_str(&not_drawn_text(&drawn));
    let path = dir.join("report.txt");
    std::fs::write(&path, &text).map_err(io(&path))?;
    files.push(path);
    files.extend(drawn.files.iter().cloned());

    let path = dir.join("report.html");
    let value = serde_json::to_value(&summary).map_err(FileError::json(&path))?;
    let page = html::render(
        &crate::report::style::title("Coefficient of restitution", label),
        &value,
        &html::statistics_sections(&value, &text, &drawn),
    );
    std::fs::write(&path, page).map_err(io(&path))?;
    files.push(path);
    Ok(Written {
        summary,
        table: text,
        files,
        not_drawn: drawn.not_drawn,
    })
}

/// The lines of report.txt saying which plots could not be drawn and why (empty when all were).
pub fn not_drawn_text(drawn: &Drawn) -> String {
    if drawn.not_drawn.is_empty() {
        return String::new();
    }
    let mut s = String::from("\nplots not drawn:\n");
    for w in &drawn.not_drawn {
        s.push_str(&format!("  {w}\n"));
    }
    s
}

/// Header of `frames.csv`: the field names of [`FrameRow`], as serde writes them.
fn frame_columns() -> Vec<String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let _ = w.serialize(FrameRow::default());
    let bytes = w.into_inner().unwrap_or_default();
    let text = String::from_utf8_lossy(&bytes);
    text.lines()
        .next()
        .unwrap_or("")
        .split(',')
        .map(str::to_string)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_columns_are_the_frame_row_fields() {
        let cols = frame_columns();
        assert_eq!(cols.first().map(String::as_str), Some("frame"));
        assert!(cols.iter().any(|c| c == "blobs") && cols.iter().any(|c| c == "impacts"));
    }

    #[test]
    fn counts_keep_only_what_happened() {
        let t = FrameTotals {
            frames: 3,
            blobs: 10,
            births: 2,
            bad_pixels: 4,
            merges: 1,
            link_dropped_impacts: 5,
            ..Default::default()
        };
        let extra = [("stream_frames".to_string(), 2u64)].into_iter().collect();
        let c = counts_from_totals(&t, &extra);
        assert_eq!((c.frames, c.detected, c.tracked), (3, 10, 2));
        assert_eq!(c.dropped.len(), 3);
        assert_eq!(c.dropped["link_dropped_impacts"], 5);
        assert_eq!(c.dropped["bad_pixels"], 4);
        assert_eq!(c.dropped["stream_frames"], 2);
        assert_eq!(c.events.len(), 1);
    }
}
