//! What `analyse simulate` writes (`collisions.csv`, `summary.json`) and `analyse merge` joins.
//! The summary is a function of the table and the run description only (plus the wall time), so
//! merged shards give exactly the files one run writes.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::camera::ideal::{EXTRA_COLUMNS, observe};
use crate::collisions::{CollisionTable, CollisionsError};
use crate::dem::drop::{ImpactOutcome, ImpactStart, Spread};
use crate::dem::material::ContactMaterial;
use crate::dem::shape::ClumpMass;
use crate::file_error::FileError;
use crate::report::provenance::Provenance;
use crate::report::stats::{Describe, describe};

/// Everything that defines a batch (identical in all its shards).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunInfo {
    pub model: String,
    pub shape: String,
    /// Set when the shape is a stand-in (see `shape::STAND_IN_NOTE`).
    pub shape_note: Option<String>,
    /// Multi-sphere only: Eq. 20-22 sums or the voxel union.
    pub clump_mass: Option<ClumpMass>,
    pub seed: u64,
    /// Particles in the whole batch (all shards).
    pub n: u64,
    pub vn: Spread,
    pub vt: Spread,
    pub material: ContactMaterial,
    pub steps_per_contact: f64,
    pub time_step_rule: String,
}

/// A shard: the K-th (1-based) of N contiguous slices of the batch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub k: u64,
    pub of: u64,
}

impl Shard {
    /// Particle indices of this shard among `n`.
    pub fn range(self, n: u64) -> std::ops::Range<u64> {
        let at = |k: u64| (u128::from(k) * u128::from(n) / u128::from(self.of)) as u64;
        at(self.k - 1)..at(self.k)
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub tool: String,
    /// How the batch was run (`report::provenance`); set by `analyse`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub provenance: Option<Provenance>,
    pub run: RunInfo,
    pub shard: Option<Shard>,
    pub impacts: usize,
    pub finished: usize,
    pub unfinished: usize,
    /// Impacts that gained kinetic energy even at the finest time step (flagged in the
    /// `energy_gain` column of collisions.csv and not qualified).
    #[serde(default)]
    pub energy_gain: usize,
    /// Finished impacts that rebound faster than they came (e > 1).
    #[serde(default)]
    pub e_above_1: usize,
    /// Table 4/5/7 statistics over the finished impacts.
    pub observables: BTreeMap<String, Option<Describe>>,
    /// Table 6: ns_c (parts touching per impact), rs_c_um (radii of those parts, pooled).
    pub contacts: BTreeMap<String, Option<Describe>>,
    pub wall_time_s: f64,
}

#[derive(Debug, Error)]
pub enum OutputError {
    #[error(transparent)]
    Collisions(#[from] CollisionsError),
    #[error(transparent)]
    File(#[from] FileError),
    #[error("cannot merge: {0}")]
    Merge(String),
}

/// The table of a batch's results (rows in particle order).
/// An impact that gains energy is flagged (`energy_gain` = 1) and not qualified: its rebound is an
/// artefact of the time step, not physics.
pub fn table(results: &[(u64, ImpactStart, ImpactOutcome)]) -> CollisionTable {
    let (rows, extra): (Vec<_>, Vec<_>) = results
        .iter()
        .map(|(i, s, o)| {
            let (mut row, mut extra) = observe(*i, s, o);
            let gain = o.gains_energy();
            row.qualified &= !gain;
            extra.push(u8::from(gain).to_string());
            (row, extra)
        })
        .unzip();
    CollisionTable {
        rows,
        extra_columns: EXTRA_COLUMNS
            .iter()
            .chain(&["energy_gain"])
            .map(|s| s.to_string())
            .collect(),
        extra,
        ..Default::default()
    }
}

const OBSERVABLES: [&str; 12] = [
    "e", "en", "et", "omega2", "theta1", "theta2", "dtheta", "v1", "v1n", "v1t", "v2", "v2n",
];

/// The summary of `table` for `run`.
pub fn summarise(
    table: &CollisionTable,
    run: &RunInfo,
    shard: Option<Shard>,
    wall_time_s: f64,
) -> Summary {
    let keep: Vec<bool> = table.rows.iter().map(|r| r.qualified).collect();
    let finished = keep.iter().filter(|k| **k).count();
    let mut observables = BTreeMap::new();
    for name in OBSERVABLES.iter().chain(&["v2t"]) {
        let v = table.qualified().filter_map(|r| r.get(name));
        observables.insert(name.to_string(), describe(v));
    }
    let extra_stat = |name: &str| {
        table.extra_f64(name).and_then(|v| {
            describe(
                v.into_iter()
                    .zip(&keep)
                    .filter(|(_, k)| **k)
                    .map(|(x, _)| x),
            )
        })
    };
    for name in ["e_3d", "spin_3d_rev_s"] {
        let key = crate::columns::column(name)
            .and_then(|c| c.old.first())
            .unwrap_or(&name);
        observables.insert(key.to_string(), extra_stat(name));
    }
    let mut contacts = BTreeMap::new();
    contacts.insert("ns_c".to_string(), extra_stat("contact_spheres"));
    contacts.insert(
        "max_simultaneous".to_string(),
        extra_stat("max_simultaneous"),
    );
    contacts.insert("episodes".to_string(), extra_stat("contact_episodes"));
    contacts.insert("contact_time_us".to_string(), extra_stat("contact_time_us"));
    contacts.insert("dt_us".to_string(), extra_stat("dt_us"));
    let radii_col = table
        .extra_columns
        .iter()
        .position(|c| c == "contact_radii_um");
    let radii = radii_col.map(|i| {
        table
            .extra
            .iter()
            .zip(&keep)
            .filter(|(_, k)| **k)
            .flat_map(|(row, _)| {
                row[i]
                    .split(';')
                    .filter(|s| !s.is_empty())
                    .map(|s| s.parse::<f64>().unwrap_or(f64::NAN))
                    .collect::<Vec<_>>()
            })
            .collect::<Vec<f64>>()
    });
    contacts.insert("rs_c_um".to_string(), radii.and_then(describe));
    let energy_gain = table
        .extra_f64("energy_gain")
        .map_or(0, |v| v.iter().filter(|x| **x == 1.0).count());
    let e_above_1 = table.qualified().filter(|r| r.e > 1.0).count();
    Summary {
        energy_gain,
        e_above_1,
        tool: "analyse simulate".into(),
        provenance: None,
        run: run.clone(),
        shard,
        impacts: table.rows.len(),
        finished,
        unfinished: (table.rows.len() - finished).saturating_sub(energy_gain),
        observables,
        contacts,
        wall_time_s,
    }
}

/// Write `collisions.csv` (and `contacts.csv`), `summary.json` and `report.html` into `dir`
/// (created if missing); `label` names the run in report.html.
pub fn write(
    dir: &Path,
    table: &CollisionTable,
    summary: &Summary,
    label: Option<&str>,
) -> Result<(), OutputError> {
    std::fs::create_dir_all(dir).map_err(FileError::io(dir))?;
    table.write(&dir.join("collisions.csv"))?;
    let path = dir.join("summary.json");
    let text = serde_json::to_string_pretty(summary).map_err(FileError::json(&path))?;
    std::fs::write(&path, text + "\n").map_err(FileError::io(&path))?;
    let path = dir.join("report.html");
    let value = serde_json::to_value(summary).map_err(FileError::json(&path))?;
    let page = report_html(table, summary, &value, label).map_err(|e| FileError::Io {
        path: path.display().to_string(),
        source: std::io::Error::other(e.to_string()),
    })?;
    std::fs::write(&path, page).map_err(FileError::io(&path))?;
    Ok(())
}

/// report.html of a batch: the statistics of `value` (the summary.json value), the contact
/// statistics, the batch, the figures of the qualified impacts (CDFs and trends, as `frames`
/// draws them) and the provenance when the summary has one.
fn report_html(
    table: &CollisionTable,
    summary: &Summary,
    value: &serde_json::Value,
    label: Option<&str>,
) -> Result<String, crate::report::PlotError> {
    use crate::report::html::{self, Block, Section};
    let stats = crate::report::summarise(
        table,
        crate::report::Counts::default(),
        &crate::report::TrendConfig::default(),
    );
    let drawn = crate::report::plot_svgs(table, &stats, label)?;
    let mut result = vec![Block::Text(format!(
        "{} impacts, {} finished and qualified, {} unfinished, {} gained energy; statistics over the qualified impacts.",
        summary.impacts, summary.finished, summary.unfinished, summary.energy_gain
    ))];
    result.extend(
        value
            .get("observables")
            .and_then(|v| html::object_table(v, "observable")),
    );
    let mut contacts = Vec::new();
    contacts.extend(
        value
            .get("contacts")
            .and_then(|v| html::object_table(v, "contact")),
    );
    let run = value.get("run").and_then(html::key_value_table);
    let mut sections = vec![
        Section::new("Result", result),
        Section::new("Contacts (Table 6)", contacts),
    ];
    sections.extend(run.map(|t| Section::new("Batch", vec![t])));
    let mut figs: Vec<Block> = drawn
        .svgs
        .iter()
        .map(|(stem, svg)| Block::Figure {
            caption: stem.clone(),
            svg: svg.clone(),
        })
        .collect();
    if !drawn.not_drawn.is_empty() {
        figs.push(Block::Text("Not drawn:".into()));
        figs.push(Block::List(drawn.not_drawn.clone()));
    }
    sections.push(Section::new("Figures", figs));
    let what = format!("DEM batch: {} {}", summary.run.model, summary.run.shape);
    Ok(html::render(
        &crate::report::style::title(&what, label),
        value,
        &sections,
    ))
}

/// Read the output of one run or shard.
pub fn read(dir: &Path) -> Result<(CollisionTable, Summary), OutputError> {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(FileError::io(&path))?;
    let summary: Summary = serde_json::from_str(&text).map_err(FileError::json(&path))?;
    let table = CollisionTable::read(&dir.join("collisions.csv"))?;
    Ok((table, summary))
}

/// Join shard outputs into what one run would have written; the wall time is the shards' sum.
/// The shards' provenance must agree but for the shard and its folder; the merged one is theirs
/// with `shard` unset, `out` = `out` and `command` = `command` (`Provenance::merged`).
pub fn merge(
    dirs: &[&Path],
    command: &[String],
    out: &str,
) -> Result<(CollisionTable, Summary), OutputError> {
    let parts: Vec<(CollisionTable, Summary)> =
        dirs.iter().map(|d| read(d)).collect::<Result<_, _>>()?;
    let Some(first) = parts.first() else {
        return Err(OutputError::Merge("no directories given".into()));
    };
    let run = first.1.run.clone();
    let of = first.1.shard.map_or(1, |s| s.of);
    let mut seen = vec![false; of as usize];
    for ((t, s), d) in parts.iter().zip(dirs) {
        if s.run != run {
            return Err(OutputError::Merge(format!(
                "{} belongs to a different batch (model, shape, seed, n or parameters differ)",
                d.display()
            )));
        }
        let shard = s.shard.unwrap_or(Shard { k: 1, of: 1 });
        if shard.of != of || shard.k == 0 || shard.k > of {
            return Err(OutputError::Merge(format!(
                "{}: shard {}/{} does not fit a batch of {of} shards",
                d.display(),
                shard.k,
                shard.of
            )));
        }
        if std::mem::replace(&mut seen[(shard.k - 1) as usize], true) {
            return Err(OutputError::Merge(format!(
                "shard {}/{of} given twice",
                shard.k
            )));
        }
        if t.extra_columns != first.0.extra_columns {
            return Err(OutputError::Merge(format!(
                "{}: different columns",
                d.display()
            )));
        }
    }
    if let Some(k) = seen.iter().position(|s| !s) {
        return Err(OutputError::Merge(format!(
            "shard {}/{of} is missing",
            k + 1
        )));
    }
    let mut rows: Vec<_> = parts
        .iter()
        .flat_map(|(t, _)| t.rows.iter().cloned().zip(t.extra.iter().cloned()))
        .collect();
    rows.sort_by_key(|(r, _)| r.track);
    if rows.len() as u64 != run.n
        || rows
            .iter()
            .enumerate()
            .any(|(i, (r, _))| r.track != i as u64)
    {
        return Err(OutputError::Merge(format!(
            "the shards hold {} rows, not particles 0..{} once each",
            rows.len(),
            run.n
        )));
    }
    let (rows, extra) = rows.into_iter().unzip();
    let table = CollisionTable {
        rows,
        extra_columns: first.0.extra_columns.clone(),
        extra,
        ..Default::default()
    };
    let wall: f64 = parts.iter().map(|(_, s)| s.wall_time_s).sum();
    let mut summary = summarise(&table, &run, None, wall);
    let provenances: Vec<&Provenance> = parts
        .iter()
        .filter_map(|(_, s)| s.provenance.as_ref())
        .collect();
    if !provenances.is_empty() {
        if provenances.len() != parts.len() {
            return Err(OutputError::Merge(
                "some shards record their provenance and some do not (made by different \
                 versions of analyse)"
                    .into(),
            ));
        }
        summary.provenance =
            Some(Provenance::merged(&provenances, command, out).map_err(OutputError::Merge)?);
    }
    Ok((table, summary))
}
