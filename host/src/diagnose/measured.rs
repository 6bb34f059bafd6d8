//! The measurement a diagnosis starts from: impacts (a `collisions.csv`) or, when only published
//! statistics exist, a summary (`summary.json` layout, or a `[measured.X]` table as in the
//! seed's `paper.toml`).

use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;
use thiserror::Error;

use crate::collisions::{CollisionRow, CollisionTable, CollisionsError};
use crate::file_error::FileError;

/// The observables the diagnosis compares, in report order.
pub const OBSERVABLES: [&str; 6] = ["e", "en", "omega2", "dtheta", "theta1", "theta2"];
/// Observables compared when the impacts carry them (`analyse frames` and the lens do; ideal DEM
/// records and older files do not): the net spin before impact, which sees the spin a particle
/// brings to the wall, and the blob's aspect ratio, which sees the shape population.
pub const OPTIONAL_OBSERVABLES: [&str; 2] = ["omega1", "aspect"];

/// The observables of `rows`: every one of [`OBSERVABLES`], and those of
/// [`OPTIONAL_OBSERVABLES`] that at least 90 % of the rows (and 20) have.
pub fn observables_of(rows: &[CollisionRow]) -> Vec<&'static str> {
    let mut names = OBSERVABLES.to_vec();
    for o in OPTIONAL_OBSERVABLES {
        let finite = rows.iter().filter(|r| value(r, o).is_finite()).count();
        if finite >= 20 && finite as f64 >= 0.9 * rows.len() as f64 {
            names.push(o);
        }
    }
    names
}
/// The ones the paper's Table 4 reports (summary mode).
pub const SUMMARY_OBSERVABLES: [&str; 4] = ["e", "en", "omega2", "dtheta"];

/// Published statistics of one observable (Table 4 convention: cv in percent).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Stats {
    pub mean: f64,
    pub cv: f64,
    pub x50: f64,
}

impl Stats {
    pub fn sd(&self) -> f64 {
        self.cv / 100.0 * self.mean.abs()
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum Measured {
    /// Qualified impacts.
    Impacts(Vec<CollisionRow>),
    /// Statistics per observable and the number of impacts behind them.
    Summary {
        n: usize,
        stats: BTreeMap<String, Stats>,
    },
}

#[derive(Debug, Error)]
pub enum MeasuredError {
    #[error(transparent)]
    Collisions(#[from] CollisionsError),
    #[error(transparent)]
    File(#[from] FileError),
    #[error("{0}: {1}")]
    Format(String, String),
}

/// The value of observable `name` of a row.
pub fn value(r: &CollisionRow, name: &str) -> f64 {
    r.get(name).unwrap_or(f64::NAN)
}

fn stats_of(v: &serde_json::Value) -> Option<Stats> {
    let f = |k: &str| v.get(k).and_then(serde_json::Value::as_f64);
    Some(Stats {
        mean: f("mean")?,
        cv: f("cv")?,
        x50: f("x50")?,
    })
}

fn summary_from(v: &serde_json::Value, path: &str) -> Result<Measured, MeasuredError> {
    let obs = v.get("observables").unwrap_or(v);
    let mut stats = BTreeMap::new();
    for name in SUMMARY_OBSERVABLES {
        if let Some(s) = obs.get(name).and_then(stats_of) {
            if !(s.mean.is_finite() && s.cv > 0.0 && s.cv.is_finite() && s.x50.is_finite()) {
                return Err(MeasuredError::Format(
                    path.into(),
                    format!("{name}: need finite mean and x50 and cv > 0"),
                ));
            }
            stats.insert(name.to_string(), s);
        }
    }
    if stats.is_empty() {
        return Err(MeasuredError::Format(
            path.into(),
            "no observable with mean, cv and x50 (e, en, omega2, dtheta)".into(),
        ));
    }
    let n = v
        .get("n")
        .or_else(|| v.get("qualified"))
        .and_then(serde_json::Value::as_u64)
        .or_else(|| {
            obs.get("e")
                .and_then(|e| e.get("n"))
                .and_then(serde_json::Value::as_u64)
        })
        .unwrap_or(0);
    // The permutation null draws `n` impacts per permutation: the count is bounded first.
    crate::limits::check(
        "the number of impacts `n`",
        n,
        crate::limits::MAX_DIAGNOSIS_IMPACTS,
    )
    .map_err(|e| MeasuredError::Format(path.into(), e.to_string()))?;
    let n = n as usize;
    if n < 2 {
        return Err(MeasuredError::Format(
            path.into(),
            "the number of impacts behind the statistics (`n`) is missing".into(),
        ));
    }
    Ok(Measured::Summary { n, stats })
}

/// The qualified impacts of a measured `collisions.csv` left out because an observable is not a
/// finite number, counted per observable (a row may count in several).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Dropped {
    pub qualified: usize,
    pub dropped: usize,
    pub per_column: BTreeMap<String, usize>,
}

impl std::fmt::Display for Dropped {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} qualified impacts, {} left out for a non-finite value",
            self.qualified, self.dropped
        )?;
        if !self.per_column.is_empty() {
            let cols: Vec<String> = self
                .per_column
                .iter()
                .map(|(k, v)| format!("{k}: {v}"))
                .collect();
            write!(f, " ({})", cols.join(", "))?;
        }
        write!(f, ", {} used", self.qualified - self.dropped)
    }
}

/// The seed paper's measured Table 4 (tablet and glass) and trends, built into the binary: what
/// `paper:tablet` and `paper:glass` name in place of a file.
pub const PAPER_TABLE4: &str = include_str!("../../assets/jiang2019_table4.toml");

/// The prefix of the built-in tables' names (`paper:tablet`).
pub const PAPER_PREFIX: &str = "paper:";

/// Read the measurement: `.csv` as impacts (qualified rows), `.json` as a summary, `.toml` as the
/// `[measured.TABLE]` table (`table` may be left out when the file holds one); `paper:TABLE` is
/// table TABLE of the built-in [`PAPER_TABLE4`].
pub fn load(path: &Path, table: Option<&str>) -> Result<Measured, MeasuredError> {
    load_counted(path, table, super::Options::default().holdout).map(|(m, _)| m)
}

/// [`load`], with the impacts left out for non-finite values counted per observable; fewer
/// impacts than a diagnosis with held-out share `holdout` takes ([`super::min_measured`]) is an
/// error naming the file and the counts.
pub fn load_counted(
    path: &Path,
    table: Option<&str>,
    holdout: f64,
) -> Result<(Measured, Option<Dropped>), MeasuredError> {
    let name = path.display().to_string();
    let builtin = name.strip_prefix(PAPER_PREFIX);
    let table = builtin.or(table);
    let ext = match builtin {
        Some(_) => "toml",
        None => path.extension().and_then(|e| e.to_str()).unwrap_or(""),
    };
    match ext {
        "json" | "toml" => {
            let text = match builtin {
                Some(_) => PAPER_TABLE4.to_string(),
                None => std::fs::read_to_string(path).map_err(FileError::io(path))?,
            };
            let v: serde_json::Value = if ext == "json" {
                serde_json::from_str(&text)
                    .map_err(|e| MeasuredError::Format(name.clone(), e.to_string()))?
            } else {
                let t: toml::Value = toml::from_str(&text)
                    .map_err(|e| MeasuredError::Format(name.clone(), e.to_string()))?;
                let j = serde_json::to_value(t)
                    .map_err(|e| MeasuredError::Format(name.clone(), e.to_string()))?;
                let tables = j.get("measured").cloned().unwrap_or(j);
                match table {
                    Some(t) => tables.get(t).cloned().ok_or_else(|| {
                        MeasuredError::Format(name.clone(), format!("no table [measured.{t}]"))
                    })?,
                    None => match tables.as_object() {
                        Some(o) if o.values().all(|t| t.get("e").is_some()) && o.len() > 1 => {
                            let names: Vec<&str> = o.keys().map(String::as_str).collect();
                            return Err(MeasuredError::Format(
                                name.clone(),
                                format!(
                                    "several [measured.X] tables ({}): choose one with --table",
                                    names.join(", ")
                                ),
                            ));
                        }
                        Some(o) if o.len() == 1 && o.values().all(|t| t.get("e").is_some()) => {
                            o.values().next().cloned().unwrap_or_default()
                        }
                        _ => tables,
                    },
                }
            };
            summary_from(&v, &name).map(|m| (m, None))
        }
        _ => {
            let t = CollisionTable::read(path)?;
            let mut drops = Dropped::default();
            let mut rows = Vec::new();
            for r in t.qualified() {
                drops.qualified += 1;
                let bad: Vec<&str> = OBSERVABLES
                    .iter()
                    .copied()
                    .filter(|o| !value(r, o).is_finite())
                    .collect();
                if bad.is_empty() {
                    rows.push(r.clone());
                } else {
                    drops.dropped += 1;
                    for o in bad {
                        *drops.per_column.entry(o.to_string()).or_default() += 1;
                    }
                }
            }
            let need = super::min_measured(holdout);
            if rows.len() < need {
                return Err(MeasuredError::Format(
                    name,
                    format!(
                        "{drops}; a diagnosis with a held-out share of {holdout} needs at least \
                         {need} (the calibration and held-out parts {} each)",
                        super::frame::MIN_ROWS
                    ),
                ));
            }
            Ok((Measured::Impacts(rows), Some(drops)))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_seed_tables_and_rejects_incomplete_summaries() {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/jiang2019_table4.toml");
        let Ok(Measured::Summary { n, stats }) = load(&p, Some("glass")) else {
            panic!("seed table not read");
        };
        assert_eq!(n, 395);
        assert_eq!(stats["dtheta"].x50, 17.69);
        assert!(load(&p, None).unwrap_err().to_string().contains("--table"));
        let Ok(Measured::Summary { n, .. }) = load(&p, Some("tablet")) else {
            panic!("tablet table not read");
        };
        assert_eq!(n, 808);
        // The same tables built in, by name.
        let Ok(Measured::Summary { n, .. }) = load(Path::new("paper:glass"), None) else {
            panic!("built-in glass table not read");
        };
        assert_eq!(n, 395);
        assert!(load(Path::new("paper:steel"), None).is_err());
        let dir = std::env::temp_dir().join(format!("rebound_measured_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("s.json");
        std::fs::write(
            &f,
            r#"{"observables": {"e": {"mean": 0.5, "cv": 10.0, "x50": 0.5}}}"#,
        )
        .unwrap();
        assert!(load(&f, None).unwrap_err().to_string().contains("`n`"));
        std::fs::write(
            &f,
            r#"{"n": 100, "e": {"mean": 0.5, "cv": 10.0, "x50": 0.49}}"#,
        )
        .unwrap();
        assert!(matches!(
            load(&f, None),
            Ok(Measured::Summary { n: 100, .. })
        ));
        std::fs::write(&f, "{").unwrap();
        assert!(load(&f, None).is_err());
    }
}
